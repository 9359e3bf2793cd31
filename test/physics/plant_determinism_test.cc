// Determinism (acceptance criterion 8): two Plant runs of one config (the paper's 4-UVMS scene
// with its sensor noise, current and obstacles) give identical truth samples and sensor
// readings, bit for bit. The commands are computed from the (noisy) readings, so any
// difference in a single bit would grow instead of hiding.
#include <cstdint>
#include <cstdio>
#include <cstring>

#include <gtest/gtest.h>

#include "physics_test_util.h"

namespace uvms::plant::test {
namespace {

// Every double of a run, in order.
struct Record {
  std::vector<double> values;
  void Add(double x) { values.push_back(x); }
  template <typename Derived>
  void Add(const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) values.push_back(m(i));
  }
  void Add(const TruthSample& s) {
    Add(s.t);
    Add(s.p_WO);
    Add(s.rpy_WO);
    Add(s.v_WO_W);
    Add(s.w_WO_W);
    for (size_t v = 0; v < s.p_WB.size(); ++v) {
      Add(s.p_WB[v]);
      Add(s.rpy_WB[v]);
      Add(s.v_WB_B[v]);
      Add(s.q_m[v]);
      Add(s.thrust[v]);
      Add(s.vehicle_clearance[v]);
    }
    Add(s.current_W);
    Add(s.object_clearance);
    Add(s.min_clearance);
    Add(static_cast<double>(s.collision_count));
    Add(s.max_grasp_error);
  }
};

Record RunScenario() {
  const PlantConfig c = LoadScenario("paper_4uvms.yaml");
  Plant plant(c);
  Record rec;
  std::vector<TruthSample> truth;
  for (int k = 0; k < 30; ++k) {  // 3 s, 30 control periods
    for (int v = 0; v < plant.num_vehicles(); ++v) {
      const NavReading nav = plant.ReadNav(v);
      const FtReading ft = plant.ReadFt(v);
      const JointReading j = plant.ReadJoints(v);
      rec.Add(nav.p_WB);
      rec.Add(nav.rpy);
      rec.Add(nav.v_WB_B);
      rec.Add(nav.w_WB_B);
      rec.Add(nav.altitude);
      rec.Add(ft.force_E);
      rec.Add(ft.torque_E);
      rec.Add(j.q);
      rec.Add(j.qdot);
      rec.Add(j.tau);
      // A crude reaction to the readings: thrust against the measured velocity and force.
      Eigen::VectorXd thrust(8);
      for (int i = 0; i < 8; ++i) {
        thrust(i) = 5.0 * std::sin(0.7 * k + i + v) - 10.0 * nav.v_WB_B(i % 3) + 0.2 * ft.force_E(i % 3);
      }
      plant.SetCommand(v, thrust, -0.5 * j.qdot);
    }
    truth.clear();
    plant.Advance(100, &truth);
    for (const auto& s : truth) rec.Add(s);
  }
  const EnergySample e = plant.Energy();
  rec.Add(e.kinetic);
  rec.Add(e.potential);
  return rec;
}

TEST(PlantDeterminism, TwoRunsOfOneConfigAreIdenticalBitForBit) {
  const Record a = RunScenario();
  const Record b = RunScenario();
  ASSERT_EQ(a.values.size(), b.values.size());
  size_t first_diff = a.values.size();
  for (size_t i = 0; i < a.values.size(); ++i) {
    uint64_t x, y;
    std::memcpy(&x, &a.values[i], sizeof x);
    std::memcpy(&y, &b.values[i], sizeof y);
    if (x != y) {
      first_diff = i;
      break;
    }
  }
  std::printf("determinism: %zu doubles compared, first difference at %zu (none if equal to the count)\n",
              a.values.size(), first_diff);
  EXPECT_EQ(first_diff, a.values.size()) << "value " << first_diff << ": " << a.values[first_diff] << " vs "
                                         << b.values[first_diff];
}

}  // namespace
}  // namespace uvms::plant::test
