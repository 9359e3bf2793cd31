/// Robustness of the navigation filter: USBL outliers (5 m off) and non-finite samples are
/// rejected and counted, and never change the state.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "nav/nav_filter_test_generator.h"

namespace uvms::nav::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void ExpectSameState(const NavFilter& a, const NavFilter& b, double tol) {
  EXPECT_LE((a.State().p_W - b.State().p_W).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE((a.State().v_W - b.State().v_W).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE(a.State().q_WB.angularDistance(b.State().q_WB), tol);
  EXPECT_LE((a.State().accel_bias_B - b.State().accel_bias_B).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE((a.State().gyro_bias_B - b.State().gyro_bias_B).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE((a.Covariance() - b.Covariance()).cwiseAbs().maxCoeff(), tol);
}

TEST(NavFilterRobustnessTest, OutlierFixesAreRejectedCountedAndDoNotMoveTheState) {
  ScenarioParams sp;
  sp.seed = 31;
  sp.duration_s = 100.0;
  const std::vector<Event> events = GenerateScenario(sp);
  const std::vector<double> outlier_times = {30.0, 50.0, 70.0};
  const std::vector<Eigen::Vector3d> offsets = {
      {5.0, 0.0, 0.0}, {0.0, -5.0, 0.0}, {3.0, 3.0, 2.5}};  // |offset| ~5 m
  NavFilter with_outliers(TestConfig(sp));
  NavFilter without(TestConfig(sp));  // the same stream with those fixes left out
  double max_jump = 0.0;
  int outliers_fed = 0;
  for (const Event& e : events) {
    if (e.kind == Kind::kUsbl) {
      bool is_outlier = false;
      for (size_t i = 0; i < outlier_times.size(); ++i) {
        if (e.usbl.t_measured != outlier_times[i]) continue;
        is_outlier = true;
        sensors::UsblFix bad = e.usbl;
        bad.p_W += offsets[i];
        const Eigen::Vector3d p_before = with_outliers.State().p_W;
        EXPECT_EQ(with_outliers.AddUsbl(bad), UpdateResult::kRejectedGate);
        max_jump = std::max(max_jump, (with_outliers.State().p_W - p_before).norm());
        EXPECT_GT(with_outliers.Health().usbl.last_nis, kChi2Gate3Dof);
        ++outliers_fed;
      }
      if (is_outlier) continue;
    }
    Feed(with_outliers, e);
    Feed(without, e);
  }
  const NavHealth h = with_outliers.Health();
  std::printf("outliers fed %d: USBL rejected by the gate %d (without outliers: %d), largest "
              "position change at an outlier %.3g m\n",
              outliers_fed, h.usbl.rejected_gate, without.Health().usbl.rejected_gate, max_jump);
  EXPECT_EQ(outliers_fed, 3);
  EXPECT_EQ(h.usbl.rejected_gate, without.Health().usbl.rejected_gate + 3);
  EXPECT_EQ(h.usbl.rejected, h.usbl.rejected_gate);
  EXPECT_LE(max_jump, 1e-12);
  // A rejected fix leaves no trace: the run equals the run without it.
  ExpectSameState(with_outliers, without, 1e-9);
}

TEST(NavFilterRobustnessTest, NonFiniteAndInvalidSamplesAreRejectedCountedAndIgnored) {
  ScenarioParams sp;
  sp.seed = 32;
  sp.duration_s = 60.0;
  const std::vector<Event> events = GenerateScenario(sp);
  NavFilter dirty(TestConfig(sp));
  NavFilter clean(TestConfig(sp));
  int injected_at = 0;
  for (const Event& e : events) {
    Feed(dirty, e);
    Feed(clean, e);
    // Every 5 s, after an IMU sample: one bad sample of each kind.
    if (e.kind != Kind::kImu || e.imu.t < 5.0 || !AtPeriod(e, 5.0)) continue;
    const double t = e.imu.t;
    const Eigen::Vector3d p_before = dirty.State().p_W;
    const Matrix15d P_before = dirty.Covariance();
    sensors::ImuSample imu = e.imu;
    imu.specific_force_B.x() = kInf;
    EXPECT_EQ(dirty.AddImu(imu), UpdateResult::kRejectedInvalid);
    sensors::DvlSample dvl;
    dvl.t = t;
    dvl.valid = true;
    dvl.velocity_B = Eigen::Vector3d(0.1, kNaN, 0.0);
    EXPECT_EQ(dirty.AddDvl(dvl), UpdateResult::kRejectedInvalid);
    sensors::DepthSample depth;
    depth.t = t;
    depth.depth_m = kNaN;
    EXPECT_EQ(dirty.AddDepth(depth), UpdateResult::kRejectedInvalid);
    sensors::AhrsSample ahrs;
    ahrs.t = t;
    ahrs.rpy = Eigen::Vector3d(0.0, 0.0, kInf);
    EXPECT_EQ(dirty.AddAhrs(ahrs), UpdateResult::kRejectedInvalid);
    sensors::UsblFix fix;
    fix.t_measured = t - 0.3;  // late and NaN: must not trigger a replay either
    fix.t_delivered = t;
    fix.p_W = Eigen::Vector3d(kNaN, 0.0, 0.0);
    fix.sigma_m = 0.3;
    EXPECT_EQ(dirty.AddUsbl(fix), UpdateResult::kRejectedInvalid);
    sensors::UsblFix flagged = fix;
    flagged.p_W = e.truth.p_W;
    flagged.valid = false;
    EXPECT_EQ(dirty.AddUsbl(flagged), UpdateResult::kRejectedInvalid);
    EXPECT_EQ(dirty.State().p_W, p_before);
    EXPECT_EQ(dirty.Covariance(), P_before);
    ++injected_at;
  }
  const NavHealth h = dirty.Health();
  std::printf("bad samples injected at %d times: rejected invalid IMU %d, DVL %d, depth %d, "
              "AHRS %d, USBL %d\n",
              injected_at, h.imu_rejected, h.dvl.rejected_invalid, h.depth.rejected_invalid,
              h.ahrs.rejected_invalid, h.usbl.rejected_invalid);
  EXPECT_EQ(injected_at, 12);  // 5, 10, ..., 60 s
  EXPECT_EQ(h.imu_rejected, injected_at);
  EXPECT_EQ(h.dvl.rejected_invalid, injected_at);
  EXPECT_EQ(h.depth.rejected_invalid, injected_at);
  EXPECT_EQ(h.ahrs.rejected_invalid, injected_at);
  EXPECT_EQ(h.usbl.rejected_invalid, 2 * injected_at);
  EXPECT_EQ(clean.Health().usbl.rejected_invalid, 0);
  ExpectSameState(dirty, clean, 1e-12);
  EXPECT_TRUE(dirty.Estimate().p_W.allFinite());
  EXPECT_TRUE(dirty.Estimate().covariance.allFinite());
}

}  // namespace
}  // namespace uvms::nav::test
