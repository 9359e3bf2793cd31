/// Dead reckoning (no USBL), USBL recovery and DVL dropout of the navigation filter on the
/// synthetic trajectory of nav_filter_test_generator.h.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "nav/nav_filter_test_generator.h"

namespace uvms::nav::test {
namespace {

constexpr double kUsblOffUntil = 120.0;  // only the initial fix before this [s]
constexpr double kEnd = 180.0;           // USBL from kUsblOffUntil to here [s]

struct DeadReckoningRun {
  Eigen::Vector2d error_h1 = Eigen::Vector2d::Zero();  // horizontal error at 1 s [m]
  Eigen::Vector2d error_h_dr_end = Eigen::Vector2d::Zero();  // at kUsblOffUntil [m]
  double std_h_1 = 0.0, std_h_dr_end = 0.0, std_h_end = 0.0;  // [m]
  double distance_m = 0.0;        // horizontal distance travelled during dead reckoning
  double max_ratio2_after = 0.0;  // max |e_h|^2 / (Pxx + Pyy) from kUsblOffUntil + 10 s
  bool dead_reckoning_at_dr_end = false, dead_reckoning_at_end = true;
};

DeadReckoningRun RunDeadReckoning(uint64_t seed) {
  ScenarioParams sp;
  sp.seed = seed;
  sp.duration_s = kEnd;
  sp.usbl_off = {{0.5, kUsblOffUntil}};
  const std::vector<Event> events = GenerateScenario(sp);
  NavFilter filter(TestConfig(sp));
  DeadReckoningRun r;
  Eigen::Vector3d last_p = events.front().truth.p_W;
  RunEvents(filter, events, [&](const Event& e) {
    const double t = e.imu.t;
    if (t > 1.0 && t <= kUsblOffUntil) {
      r.distance_m += (e.truth.p_W - last_p).head<2>().norm();
      last_p = e.truth.p_W;
    }
    if (!AtPeriod(e, 1.0)) return;
    const Eigen::Vector2d err = (e.truth.p_W - filter.State().p_W).head<2>();
    const NavHealth h = filter.Health();
    // (At t = 0 the IMU sample comes before the initial fix: the filter starts after it.)
    if (t == 1.0) {
      r.error_h1 = err;
      r.std_h_1 = h.horizontal_position_std_m;
    }
    if (t == kUsblOffUntil) {
      r.error_h_dr_end = err;
      r.std_h_dr_end = h.horizontal_position_std_m;
      r.dead_reckoning_at_dr_end = h.dead_reckoning;
    }
    if (t >= kUsblOffUntil + 10.0) {
      r.max_ratio2_after = std::max(r.max_ratio2_after, HorizontalErrorRatio2(filter, e));
    }
    if (t == kEnd) {
      r.std_h_end = h.horizontal_position_std_m;
      r.dead_reckoning_at_end = h.dead_reckoning;
    }
  });
  return r;
}

// The drift bound over T = 119 s (from 1 s to 120 s) of DVL + IMU + AHRS + depth: the filtered velocity error has
// the DVL's white velocity noise at DC, so its integral per horizontal axis has
// sigma_v sqrt(T dt_dvl); a heading error psi turns the travelled distance D into a lateral
// error psi D, with |psi| below the AHRS's single-sample heading noise sigma_psi (the filter
// averages many). Bound: 3 sqrt(2) sigma_v sqrt(T dt_dvl) + 3 sigma_psi D.
double DriftBound(const ScenarioParams& sp, double distance_m) {
  const Eigen::Matrix3d cov = DvlVelocityCovariance(sp.spec.dvl);
  const double sigma_v = std::sqrt(std::max(cov(0, 0), cov(1, 1)));
  const double sigma_int = sigma_v * std::sqrt((kUsblOffUntil - 1.0) / sp.spec.dvl.rate_hz);
  return 3.0 * std::sqrt(2.0) * sigma_int + 3.0 * sp.spec.ahrs.heading_noise_rad * distance_m;
}

TEST(NavFilterDeadReckoningTest, DriftWithinDvlAndHeadingNoiseAndCovarianceGrows) {
  for (const uint64_t seed : {11u, 12u, 13u}) {
    const DeadReckoningRun r = RunDeadReckoning(seed);
    const double drift = (r.error_h_dr_end - r.error_h1).norm();
    const double bound = DriftBound(ScenarioParams{}, r.distance_m);
    // The filter's own drift sigma: the growth of its horizontal variance.
    const double growth2 = r.std_h_dr_end * r.std_h_dr_end - r.std_h_1 * r.std_h_1;
    std::printf("seed %llu: horizontal drift 1-%.0f s (%.1f m travelled): %.3f m, bound %.3f m; "
                "horizontal std %.4f m at 1 s -> %.4f m at %.0f s (drift sigma of the filter "
                "sqrt(growth of Pxx+Pyy) = %.3f m)\n",
                static_cast<unsigned long long>(seed), kUsblOffUntil, r.distance_m, drift, bound,
                r.std_h_1, r.std_h_dr_end, kUsblOffUntil, std::sqrt(std::max(growth2, 0.0)));
    EXPECT_LT(drift, bound);
    // The covariance grows, by no more than the noise predicts (bound = 3 sigma).
    EXPECT_GT(growth2, 0.0);
    EXPECT_LT(std::sqrt(growth2), bound / 3.0);
    // The drift is consistent with the filter's own growth.
    EXPECT_LT(drift, 3.0 * std::sqrt(growth2));
    EXPECT_TRUE(r.dead_reckoning_at_dr_end);
  }
}

TEST(NavFilterDeadReckoningTest, UsblResumesAndBoundsTheErrorAgain) {
  for (const uint64_t seed : {11u, 12u, 13u}) {
    const DeadReckoningRun r = RunDeadReckoning(seed);
    std::printf("seed %llu: after USBL resumes: max |e_h|^2/(Pxx+Pyy) from %.0f s = %.2f "
                "(3 sigma: 9); horizontal std %.3f m -> %.3f m\n",
                static_cast<unsigned long long>(seed), kUsblOffUntil + 10.0, r.max_ratio2_after,
                r.std_h_dr_end, r.std_h_end);
    EXPECT_LT(r.max_ratio2_after, 9.0);
    EXPECT_LT(r.std_h_end, 0.5 * r.std_h_dr_end);
    EXPECT_FALSE(r.dead_reckoning_at_end);
  }
}

TEST(NavFilterDeadReckoningTest, DvlDropoutGrowsCovarianceAndRecovers) {
  constexpr double kOff0 = 60.0, kOff1 = 80.0, kRecovery = 5.0;
  ScenarioParams sp;
  sp.seed = 21;
  sp.duration_s = 120.0;
  sp.dvl_off = {{kOff0, kOff1}};
  const std::vector<Event> events = GenerateScenario(sp);
  NavFilter filter(TestConfig(sp));
  double std_v_before = 0.0, std_v_end_off = 0.0, std_p_before = 0.0, std_p_end_off = 0.0;
  double max_v_ratio2_after = 0.0, max_p_ratio2_after = 0.0, max_v_err_after = 0.0;
  RunEvents(filter, events, [&](const Event& e) {
    const double t = e.imu.t;
    const Matrix15d& P = filter.Covariance();
    const double std_v = std::sqrt(P.block<3, 3>(kIdxV, kIdxV).trace());
    const double std_p = std::sqrt(P(0, 0) + P(1, 1));
    if (std::abs(t - (kOff0 - 0.005)) < 1e-9) {
      std_v_before = std_v;
      std_p_before = std_p;
    }
    if (std::abs(t - (kOff1 - 0.005)) < 1e-9) {
      std_v_end_off = std_v;
      std_p_end_off = std_p;
    }
    if (t >= kOff1 + kRecovery && AtPeriod(e, 0.5)) {
      const Eigen::Vector3d ev = e.truth.v_W - filter.State().v_W;
      const Eigen::Matrix3d Pv = P.block<3, 3>(kIdxV, kIdxV);
      max_v_ratio2_after = std::max(max_v_ratio2_after, ev.dot(Pv.ldlt().solve(ev)));
      max_v_err_after = std::max(max_v_err_after, ev.norm());
      max_p_ratio2_after = std::max(max_p_ratio2_after, HorizontalErrorRatio2(filter, e));
    }
  });
  const NavHealth h = filter.Health();
  std::printf("DVL dropout %.0f-%.0f s: velocity std %.4f -> %.4f m/s, horizontal position std "
              "%.3f -> %.3f m; from %.0f s after lock returns: max velocity NEES %.2f "
              "(3-dof 99.9%%: 16.27), max |e_v| %.4f m/s, max |e_h|^2/(Pxx+Pyy) %.2f (< 9); "
              "DVL rejected (invalid) %d\n",
              kOff0, kOff1, std_v_before, std_v_end_off, std_p_before, std_p_end_off, kRecovery,
              max_v_ratio2_after, max_v_err_after, max_p_ratio2_after, h.dvl.rejected_invalid);
  EXPECT_GT(std_v_end_off, 3.0 * std_v_before);
  EXPECT_GT(std_p_end_off, std_p_before);
  EXPECT_LT(max_v_ratio2_after, kChi2Gate3Dof);
  EXPECT_LT(max_p_ratio2_after, 9.0);
  EXPECT_EQ(h.dvl.rejected_invalid, static_cast<int>((kOff1 - kOff0) * sp.spec.dvl.rate_hz));
  // 99.9 % gates: about 1 in 1000 good samples is rejected.
  EXPECT_LE(h.dvl.rejected_gate, 3);
}

}  // namespace
}  // namespace uvms::nav::test
