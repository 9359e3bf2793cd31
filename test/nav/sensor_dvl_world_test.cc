/// DvlModel over a rasterised World through MakeWorldRayCast (World::CastRay): altitude within
/// a voxel of the true height over the seabed, velocity exact without noise, no lock beyond
/// max_altitude_m.
#include <cmath>

#include <gtest/gtest.h>

#include "uvms/common/rotation.h"
#include "uvms/plant/sensors/dvl_model.h"
#include "uvms/plant/sensors/world_ray_cast.h"
#include "uvms/plant/world.h"

namespace uvms::plant::sensors {
namespace {

TEST(SensorDvlWorld, OverRasterisedSeabed) {
  WorldSpec ws;
  ws.resolution_m = 0.1;
  ws.min_W = Eigen::Vector3d(-30, -30, 0);
  ws.max_W = Eigen::Vector3d(30, 30, 25);
  ws.seabed_depth_m = 20.03;
  const World world = World::Rasterize(ws);
  uvms::sensors::DvlSpec spec;
  spec.beam_velocity_noise_m_s = 0.0;
  spec.max_altitude_m = 30.0;
  DvlModel dvl(spec, MakeWorldRayCast(world), 1);
  double worst_alt = 0.0;
  for (double z : {5.2, 12.0, 19.0}) {
    for (double pitch : {-0.2, 0.0, 0.15}) {
      BodyTruth t;
      t.p_WB = Eigen::Vector3d(1.3, -2.1, z);
      t.R_WB = math::RotationFromRpy(Eigen::Vector3d(0.1, pitch, 0.8));
      t.v_WB_W = Eigen::Vector3d(0.5, 0.25, -0.05);
      const uvms::sensors::DvlSample s = dvl.Sample(t);
      ASSERT_TRUE(s.valid) << z << " " << pitch;
      EXPECT_LT((s.velocity_B - t.R_WB.transpose() * t.v_WB_W).norm(), 1e-12);
      worst_alt = std::max(worst_alt, std::abs(s.altitude_m - (20.03 - z)));
    }
  }
  std::printf("[ figures  ] DVL over rasterised seabed (res 0.1 m): worst altitude error %.4f m\n",
              worst_alt);
  EXPECT_LT(worst_alt, 0.1);
  // Higher than max_altitude_m above the seabed: no lock.
  uvms::sensors::DvlSpec short_range = spec;
  short_range.max_altitude_m = 10.0;
  DvlModel blind(short_range, MakeWorldRayCast(world), 1);
  BodyTruth t;
  t.p_WB = Eigen::Vector3d(0, 0, 2.0);
  EXPECT_FALSE(blind.Sample(t).valid);
}

}  // namespace
}  // namespace uvms::plant::sensors
