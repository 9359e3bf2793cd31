/// Late USBL fixes: applied at their measurement time by replaying the history, they beat the
/// naive application at arrival on a fast-turning trajectory with 0.5 s latency; and, with no
/// other measurement in between, replaying gives exactly the in-order result.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "nav/nav_filter_test_generator.h"

namespace uvms::nav::test {
namespace {

ScenarioParams FastTurning(uint64_t seed) {
  ScenarioParams sp;
  sp.seed = seed;
  sp.duration_s = 150.0;
  sp.trajectory.amplitude = Eigen::Vector3d(10.0, 8.0, 2.0);
  sp.trajectory.omega = Eigen::Vector3d(0.03, 0.035, 0.02);  // ~0.3 m/s
  sp.trajectory.yaw_rate = 0.4;                              // fast turn [rad/s]
  sp.trajectory.yaw_amp = 1.0;
  sp.trajectory.yaw_omega = 0.3;
  sp.usbl_latency_min_s = sp.usbl_latency_max_s = 0.5;
  sp.spec.usbl.noise_fraction_of_range = 0.002;  // a precise USBL: ~0.07 m at 25 m
  return sp;
}

/// RMS horizontal position error from 30 s on.
double RmsHorizontalError(const ScenarioParams& sp, bool at_arrival, NavHealth* health) {
  const std::vector<Event> events = GenerateScenario(sp);
  NavFilterConfig config = TestConfig(sp);
  config.apply_late_fixes_at_arrival = at_arrival;
  // Gates open in both so that the comparison measures the timing alone (the naive filter's
  // lagged fixes would otherwise be partly gated out).
  config.gate_usbl = std::numeric_limits<double>::infinity();
  NavFilter filter(config);
  double sum2 = 0.0;
  int n = 0;
  RunEvents(filter, events, [&](const Event& e) {
    if (e.imu.t < 30.0 || !AtPeriod(e, 0.1)) return;
    sum2 += (e.truth.p_W - filter.State().p_W).head<2>().squaredNorm();
    ++n;
  });
  *health = filter.Health();
  return std::sqrt(sum2 / n);
}

TEST(NavFilterLateFixTest, AtMeasurementTimeBeatsAtArrival) {
  for (const uint64_t seed : {41u, 42u}) {
    const ScenarioParams sp = FastTurning(seed);
    NavHealth h_replay, h_naive;
    const double rms_replay = RmsHorizontalError(sp, false, &h_replay);
    const double rms_naive = RmsHorizontalError(sp, true, &h_naive);
    std::printf("seed %llu, latency 0.5 s, ~0.3 m/s, yaw rate ~0.4 rad/s: RMS horizontal error "
                "at measurement time %.4f m, at arrival (naive) %.4f m; %d fixes replayed\n",
                static_cast<unsigned long long>(seed), rms_replay, rms_naive,
                h_replay.late_fixes_replayed);
    EXPECT_LT(rms_replay, 0.7 * rms_naive);
    EXPECT_GT(h_replay.late_fixes_replayed, 140);
    EXPECT_EQ(h_naive.late_fixes_replayed, 0);
  }
}

TEST(NavFilterLateFixTest, ReplayEqualsInOrderWhenNothingIntervened) {
  constexpr double kFix = 40.0, kLatency = 0.5;
  ScenarioParams sp;
  sp.seed = 43;
  sp.duration_s = 60.0;
  // No DVL, depth or AHRS sample between the fix's measurement and its arrival (IMU only).
  sp.aiding_off = {{kFix + 1e-6, kFix + kLatency + 0.05}};
  std::vector<Event> late = GenerateScenario(sp);
  std::vector<Event> in_order = late;
  for (std::vector<Event>* events : {&late, &in_order}) {
    for (Event& e : *events) {
      if (e.kind == Kind::kUsbl && e.usbl.t_measured == kFix) {
        e.usbl.t_delivered = e.usbl.t_measured + (events == &late ? kLatency : 0.0);
        e.t_arrival = e.usbl.t_delivered;
      }
    }
    std::stable_sort(events->begin(), events->end(), [](const Event& a, const Event& b) {
      if (a.t_arrival != b.t_arrival) return a.t_arrival < b.t_arrival;
      return static_cast<int>(a.kind) < static_cast<int>(b.kind);
    });
  }
  NavFilter a(TestConfig(sp)), b(TestConfig(sp));
  NavFilterConfig naive_config = TestConfig(sp);
  naive_config.apply_late_fixes_at_arrival = true;
  NavFilter naive(naive_config);
  double max_diff_after_arrival = 0.0, max_naive_diff = 0.0;
  auto diff = [](const NavFilter& x, const NavFilter& y) {
    return std::max({(x.State().p_W - y.State().p_W).cwiseAbs().maxCoeff(),
                     (x.State().v_W - y.State().v_W).cwiseAbs().maxCoeff(),
                     x.State().q_WB.angularDistance(y.State().q_WB),
                     (x.State().accel_bias_B - y.State().accel_bias_B).cwiseAbs().maxCoeff(),
                     (x.State().gyro_bias_B - y.State().gyro_bias_B).cwiseAbs().maxCoeff(),
                     (x.Covariance() - y.Covariance()).cwiseAbs().maxCoeff()});
  };
  // Step both streams together, comparing after each IMU sample once the fix has arrived.
  size_t ia = 0, ib = 0;
  while (ia < late.size() && ib < in_order.size()) {
    Feed(a, late[ia]);
    Feed(naive, late[ia]);
    const bool imu_a = late[ia++].kind == Kind::kImu;
    while (ib < in_order.size()) {
      Feed(b, in_order[ib]);
      if (in_order[ib++].kind == Kind::kImu) break;
    }
    if (!imu_a) {  // a's stream: advance to its next IMU sample
      while (ia < late.size()) {
        Feed(a, late[ia]);
        Feed(naive, late[ia]);
        if (late[ia++].kind == Kind::kImu) break;
      }
    }
    ASSERT_EQ(a.Time(), b.Time());
    if (a.Time() > kFix + kLatency + 1e-6) {  // the fix arrives after the IMU at 40.5 s
      max_diff_after_arrival = std::max(max_diff_after_arrival, diff(a, b));
      max_naive_diff = std::max(max_naive_diff, diff(naive, b));
    }
  }
  std::printf("late fix replayed vs in order: max |difference| after arrival %.3g (state and "
              "covariance); naive at arrival vs in order %.3g\n",
              max_diff_after_arrival, max_naive_diff);
  EXPECT_LE(max_diff_after_arrival, 1e-9);
  EXPECT_GT(max_naive_diff, 1e-6);  // the comparison can see a difference
}

TEST(NavFilterLateFixTest, FixOlderThanTheHistoryIsRejectedAsTooLate) {
  ScenarioParams sp;
  sp.seed = 44;
  sp.duration_s = 20.0;
  const std::vector<Event> events = GenerateScenario(sp);
  NavFilter filter(TestConfig(sp));
  for (const Event& e : events) Feed(filter, e);
  sensors::UsblFix old;
  old.t_measured = filter.Time() - filter.Config().history_s - 1.0;
  old.t_delivered = filter.Time();
  old.p_W = filter.State().p_W;
  old.sigma_m = 0.3;
  const Eigen::Vector3d p_before = filter.State().p_W;
  EXPECT_EQ(filter.AddUsbl(old), UpdateResult::kRejectedTooLate);
  EXPECT_EQ(filter.Health().usbl.rejected_too_late, 1);
  EXPECT_EQ(filter.State().p_W, p_before);
}

}  // namespace
}  // namespace uvms::nav::test
