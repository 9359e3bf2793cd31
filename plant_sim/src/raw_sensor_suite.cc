#include "uvms/plant/raw_sensor_suite.h"

#include <cmath>
#include <utility>

#include "uvms/common/random.h"
#include "uvms/plant/sensors/ahrs_model.h"
#include "uvms/plant/sensors/depth_model.h"
#include "uvms/plant/sensors/dvl_model.h"
#include "uvms/plant/sensors/ft_drift.h"
#include "uvms/plant/sensors/imu_model.h"
#include "uvms/plant/sensors/sensor_streams.h"
#include "uvms/plant/sensors/usbl_model.h"
#include "uvms/plant/sensors/world_ray_cast.h"

namespace uvms::plant {

namespace {
using plant::sensors::SensorSeed;
using plant::sensors::SensorStream;

// A periodic schedule: due at t = n / rate (n = 0, 1, ...), taken at the first sample time at
// or after it (1e-9 s of rounding allowed).
struct Schedule {
  double period = 0.1;
  int64_t n = 0;
  bool Due(double t) {
    if (t + 1e-9 < static_cast<double>(n) * period) return false;
    while (static_cast<double>(n) * period <= t + 1e-9) ++n;  // never bunch missed samples
    return true;
  }
};
}  // namespace

struct RawSensorSuite::Vehicle {
  Vehicle(const uvms::sensors::SensorSuiteSpec& s, const World& world, double g, uint64_t seed, int v)
      : imu(s.imu, g, SensorSeed(seed, v, SensorStream::kImu)),
        dvl(s.dvl, plant::sensors::MakeWorldRayCast(world), SensorSeed(seed, v, SensorStream::kDvl)),
        depth(s.depth, SensorSeed(seed, v, SensorStream::kDepth)),
        ahrs(s.ahrs, SensorSeed(seed, v, SensorStream::kAhrs)),
        usbl(s.usbl, SensorSeed(seed, v, SensorStream::kUsbl)),
        initial_fix_noise(SensorSeed(seed, v, SensorStream::kInitialFix)) {
    imu_at.period = 1.0 / s.imu.rate_hz;
    dvl_at.period = 1.0 / s.dvl.rate_hz;
    depth_at.period = 1.0 / s.depth.rate_hz;
    ahrs_at.period = 1.0 / s.ahrs.rate_hz;
  }
  plant::sensors::ImuModel imu;
  plant::sensors::DvlModel dvl;
  plant::sensors::DepthModel depth;
  plant::sensors::AhrsModel ahrs;
  plant::sensors::UsblModel usbl;
  random::Gaussian initial_fix_noise;
  Schedule imu_at, dvl_at, depth_at, ahrs_at;
  bool started = false;
  double t_prev_imu = 0.0;
  Eigen::Vector3d v_prev_imu = Eigen::Vector3d::Zero();
  VehicleSamples out;
};

RawSensorSuite::RawSensorSuite(const PlantConfig& config, const World& world)
    : spec_(config.sensors.raw), g_(config.water.g) {
  for (size_t v = 0; v < config.vehicles.size(); ++v) {
    vehicles_.push_back(std::make_unique<Vehicle>(spec_, world, g_, config.seed, static_cast<int>(v)));
  }
}

RawSensorSuite::~RawSensorSuite() = default;

void RawSensorSuite::Sample(const Plant& plant) {
  const double t = plant.time();
  for (size_t v = 0; v < vehicles_.size(); ++v) {
    Vehicle& s = *vehicles_[v];
    const Plant::HullKinematics k = plant.Hull(static_cast<int>(v));
    plant::sensors::BodyTruth truth;
    truth.t = t;
    truth.p_WB = k.p_WB;
    truth.R_WB = k.R_WB;
    truth.v_WB_W = k.v_WB_W;
    truth.w_WB_B = k.w_WB_B;
    if (!s.started) {
      // The launch position, surveyed at the surface: a fix with the USBL's accuracy at this
      // range, delivered at once, so that the vehicle's navigation starts where it is.
      const double r = (k.p_WB - spec_.usbl.transceiver_p_W).norm();
      uvms::sensors::UsblFix fix;
      fix.t_measured = fix.t_delivered = t;
      fix.sigma_m = spec_.usbl.noise_floor_m + spec_.usbl.noise_fraction_of_range * r;
      fix.p_W = k.p_WB + s.initial_fix_noise.Vec(fix.sigma_m);
      fix.slant_range_m = (fix.p_W - spec_.usbl.transceiver_p_W).norm();
      s.out.usbl.push_back(fix);
      s.v_prev_imu = k.v_WB_W;
      s.t_prev_imu = t;
      s.started = true;
    }
    if (s.imu_at.Due(t)) {
      const double dt = t - s.t_prev_imu;
      truth.a_WB_W = dt > 0.0 ? Eigen::Vector3d((k.v_WB_W - s.v_prev_imu) / dt)
                              : Eigen::Vector3d::Zero();
      s.v_prev_imu = k.v_WB_W;
      s.t_prev_imu = t;
      s.out.imu.push_back(s.imu.Sample(truth));
    }
    if (s.dvl_at.Due(t)) s.out.dvl.push_back(s.dvl.Sample(truth));
    if (s.depth_at.Due(t)) s.out.depth.push_back(s.depth.Sample(truth));
    if (s.ahrs_at.Due(t)) s.out.ahrs.push_back(s.ahrs.Sample(truth));
    s.usbl.Update(truth);
  }
}

std::vector<RawSensorSuite::VehicleSamples> RawSensorSuite::Take(double t_now) {
  std::vector<VehicleSamples> all;
  for (auto& s : vehicles_) {
    for (auto& f : s->usbl.TakeDelivered(t_now)) s->out.usbl.push_back(f);
    all.push_back(std::move(s->out));
    s->out = VehicleSamples{};
  }
  return all;
}

struct FtDriftSet::Impl {
  std::vector<plant::sensors::FtBiasDrift> drift;
};

FtDriftSet::FtDriftSet(const PlantConfig& config) : impl_(std::make_unique<Impl>()) {
  for (size_t v = 0; v < config.vehicles.size(); ++v) {
    impl_->drift.emplace_back(config.sensors.ft_force_bias_walk, config.sensors.ft_torque_bias_walk,
                              SensorSeed(config.seed, v, SensorStream::kFtDrift));
  }
}
FtDriftSet::~FtDriftSet() = default;

std::pair<Eigen::Vector3d, Eigen::Vector3d> FtDriftSet::Step(int v, double dt) {
  auto& d = impl_->drift.at(static_cast<size_t>(v));
  d.Step(dt);
  return {d.bias_force_n(), d.bias_torque_nm()};
}

}  // namespace uvms::plant
