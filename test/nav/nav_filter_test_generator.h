#pragma once
/// @file
/// A synthetic truth trajectory and raw sensor streams for the navigation filter's tests,
/// generated exactly by the filter's noise model (white noise with the configured densities,
/// random-walk biases, least-squares DVL velocity from noisy beams, per-angle AHRS noise, USBL
/// fixes with their stated sigma and a latency) from seeded uvms::random::Gaussian streams.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "uvms/common/euler_jacobian.h"
#include "uvms/common/random.h"
#include "uvms/common/rotation.h"
#include "uvms/common/sensor_samples.h"
#include "uvms/nav/nav_filter.h"
#include "uvms/nav/nav_filter_config.h"

namespace uvms::nav::test {

/// A smooth 3D trajectory: sinusoids in position (speed ~0.1-0.3 m/s), small roll and pitch
/// oscillations, a yaw that oscillates and turns steadily (crossing +-pi).
struct TrajectoryParams {
  Eigen::Vector3d p0{5.0, -4.0, 20.0};                 ///< [m]
  Eigen::Vector3d amplitude{8.0, 6.0, 2.0};            ///< [m]
  Eigen::Vector3d omega{0.025, 0.035, 0.02};           ///< [rad/s]
  double roll_amp = 0.05, roll_omega = 0.3;            ///< [rad], [rad/s]
  double pitch_amp = 0.04, pitch_omega = 0.2;          ///< [rad], [rad/s]
  double yaw0 = 3.0, yaw_amp = 0.8, yaw_omega = 0.05;  ///< [rad], [rad], [rad/s]
  double yaw_rate = 0.02;                              ///< steady turn [rad/s]
};

struct Truth {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero(), v_W = Eigen::Vector3d::Zero(),
                  a_W = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero(),
                  w_B = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
};

inline Truth TruthAt(const TrajectoryParams& tp, double t) {
  Truth s;
  const Eigen::Vector3d& A = tp.amplitude;
  const Eigen::Vector3d& w = tp.omega;
  s.p_W = tp.p0 + Eigen::Vector3d(A.x() * std::sin(w.x() * t), A.y() * (1.0 - std::cos(w.y() * t)),
                                  A.z() * std::sin(w.z() * t));
  s.v_W = Eigen::Vector3d(A.x() * w.x() * std::cos(w.x() * t), A.y() * w.y() * std::sin(w.y() * t),
                          A.z() * w.z() * std::cos(w.z() * t));
  s.a_W = Eigen::Vector3d(-A.x() * w.x() * w.x() * std::sin(w.x() * t),
                          A.y() * w.y() * w.y() * std::cos(w.y() * t),
                          -A.z() * w.z() * w.z() * std::sin(w.z() * t));
  const Eigen::Vector3d rpy(tp.roll_amp * std::sin(tp.roll_omega * t),
                            tp.pitch_amp * std::sin(tp.pitch_omega * t),
                            tp.yaw0 + tp.yaw_amp * std::sin(tp.yaw_omega * t) + tp.yaw_rate * t);
  const Eigen::Vector3d rpy_dot(tp.roll_amp * tp.roll_omega * std::cos(tp.roll_omega * t),
                                tp.pitch_amp * tp.pitch_omega * std::cos(tp.pitch_omega * t),
                                tp.yaw_amp * tp.yaw_omega * std::cos(tp.yaw_omega * t) +
                                    tp.yaw_rate);
  s.rpy = math::WrapRpy(rpy);
  s.R_WB = math::RotationFromRpy(rpy);
  s.w_B = math::EulerRateJacobianBodyInverse(rpy) * rpy_dot;
  return s;
}

/// The sensor suite of the tests: the spec defaults with turn-on biases, a USBL transceiver
/// near the work site.
inline sensors::SensorSuiteSpec TestSpec() {
  sensors::SensorSuiteSpec spec;
  spec.imu.accel_turn_on_bias_std = 0.01;
  spec.imu.gyro_turn_on_bias_std = 2e-4;
  spec.usbl.transceiver_p_W = Eigen::Vector3d(0.0, 0.0, 0.0);
  return spec;
}

inline constexpr double kGravity = 9.81;

struct ScenarioParams {
  TrajectoryParams trajectory;
  sensors::SensorSuiteSpec spec = TestSpec();
  double duration_s = 120.0;
  uint64_t seed = 1;
  double usbl_latency_min_s = 0.2, usbl_latency_max_s = 0.5;
  /// Windows [t0, t1) of measurement time without USBL fixes (the fix at t = 0 always exists).
  std::vector<std::pair<double, double>> usbl_off;
  /// Windows [t0, t1) where the DVL has no bottom lock (valid = false).
  std::vector<std::pair<double, double>> dvl_off;
  /// Windows [t0, t1) without any DVL, depth or AHRS sample (IMU only, USBL as usual).
  std::vector<std::pair<double, double>> aiding_off;
};

enum class Kind { kImu = 0, kDvl = 1, kDepth = 2, kAhrs = 3, kUsbl = 4 };

/// One sample as it arrives on the vehicle.
struct Event {
  double t_arrival = 0.0;
  Kind kind = Kind::kImu;
  sensors::ImuSample imu;
  sensors::DvlSample dvl;
  sensors::DepthSample depth;
  sensors::AhrsSample ahrs;
  sensors::UsblFix usbl;
  /// Truth at the sample time (IMU events), biases included.
  Truth truth;
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero(), gyro_bias = Eigen::Vector3d::Zero();
};

inline bool InWindows(const std::vector<std::pair<double, double>>& w, double t) {
  for (const auto& [t0, t1] : w) {
    if (t >= t0 && t < t1) return true;
  }
  return false;
}

/// Every sample of the scenario in arrival order (IMU first among equal times).
inline std::vector<Event> GenerateScenario(const ScenarioParams& sp) {
  using random::Gaussian;
  using random::MixSeed;
  const sensors::SensorSuiteSpec& spec = sp.spec;
  Gaussian g_imu(MixSeed(sp.seed, 0, 1)), g_dvl(MixSeed(sp.seed, 0, 2)),
      g_depth(MixSeed(sp.seed, 0, 3)), g_ahrs(MixSeed(sp.seed, 0, 4)),
      g_usbl(MixSeed(sp.seed, 0, 5));
  std::vector<Event> events;
  const Eigen::Vector3d g_W(0.0, 0.0, kGravity);

  // IMU.
  const double dt = 1.0 / spec.imu.rate_hz;
  Eigen::Vector3d ba = g_imu.Vec(spec.imu.accel_turn_on_bias_std);
  Eigen::Vector3d bg = g_imu.Vec(spec.imu.gyro_turn_on_bias_std);
  const int n_imu = static_cast<int>(std::lround(sp.duration_s * spec.imu.rate_hz));
  for (int k = 0; k <= n_imu; ++k) {
    const double t = k * dt;
    if (k > 0) {
      ba += g_imu.Vec(spec.imu.accel_bias_walk * std::sqrt(dt));
      bg += g_imu.Vec(spec.imu.gyro_bias_walk * std::sqrt(dt));
    }
    Event e;
    e.kind = Kind::kImu;
    e.t_arrival = t;
    e.truth = TruthAt(sp.trajectory, t);
    e.accel_bias = ba;
    e.gyro_bias = bg;
    e.imu.t = t;
    e.imu.specific_force_B = e.truth.R_WB.transpose() * (e.truth.a_W - g_W) + ba +
                             g_imu.Vec(spec.imu.accel_noise_density / std::sqrt(dt));
    e.imu.angular_rate_B =
        e.truth.w_B + bg + g_imu.Vec(spec.imu.gyro_noise_density / std::sqrt(dt));
    events.push_back(e);
  }

  // DVL: noisy beams, least-squares velocity.
  Eigen::Matrix<double, 4, 3> A;
  for (int j = 0; j < 4; ++j) A.row(j) = DvlBeamDirection(spec.dvl, j);
  const Eigen::Matrix<double, 3, 4> A_pinv = (A.transpose() * A).inverse() * A.transpose();
  const int n_dvl = static_cast<int>(std::lround(sp.duration_s * spec.dvl.rate_hz));
  for (int k = 0; k <= n_dvl; ++k) {
    const double t = k / spec.dvl.rate_hz;
    if (InWindows(sp.aiding_off, t)) continue;
    const Truth s = TruthAt(sp.trajectory, t);
    const Eigen::Vector3d v_B = s.R_WB.transpose() * s.v_W;
    Event e;
    e.kind = Kind::kDvl;
    e.t_arrival = t;
    e.dvl.t = t;
    Eigen::Vector4d r;
    for (int j = 0; j < 4; ++j) r(j) = A.row(j).dot(v_B) + g_dvl(spec.dvl.beam_velocity_noise_m_s);
    const bool lock = !InWindows(sp.dvl_off, t);
    e.dvl.valid = lock;
    e.dvl.velocity_B = lock ? Eigen::Vector3d(A_pinv * r) : Eigen::Vector3d::Zero();
    e.dvl.altitude_m = lock ? 10.0 : -1.0;
    for (int j = 0; j < 4; ++j) {
      e.dvl.beam_valid[j] = lock;
      e.dvl.beam_velocity_m_s[j] = lock ? r(j) : 0.0;
      e.dvl.beam_range_m[j] = lock ? 10.8 : -1.0;
    }
    events.push_back(e);
  }

  // Depth.
  const int n_depth = static_cast<int>(std::lround(sp.duration_s * spec.depth.rate_hz));
  for (int k = 0; k <= n_depth; ++k) {
    const double t = k / spec.depth.rate_hz;
    if (InWindows(sp.aiding_off, t)) continue;
    Event e;
    e.kind = Kind::kDepth;
    e.t_arrival = t;
    e.depth.t = t;
    e.depth.depth_m = TruthAt(sp.trajectory, t).p_W.z() + g_depth(spec.depth.noise_m);
    events.push_back(e);
  }

  // AHRS.
  const int n_ahrs = static_cast<int>(std::lround(sp.duration_s * spec.ahrs.rate_hz));
  for (int k = 0; k <= n_ahrs; ++k) {
    const double t = k / spec.ahrs.rate_hz;
    if (InWindows(sp.aiding_off, t)) continue;
    Event e;
    e.kind = Kind::kAhrs;
    e.t_arrival = t;
    e.ahrs.t = t;
    const Eigen::Vector3d noise(g_ahrs(spec.ahrs.roll_pitch_noise_rad),
                                g_ahrs(spec.ahrs.roll_pitch_noise_rad),
                                g_ahrs(spec.ahrs.heading_noise_rad));
    e.ahrs.rpy = math::WrapRpy(TruthAt(sp.trajectory, t).rpy + noise);
    events.push_back(e);
  }

  // USBL: measured at whole periods, delivered after a latency (none for the initial fix).
  const int n_usbl = static_cast<int>(std::floor(sp.duration_s * spec.usbl.rate_hz));
  for (int k = 0; k <= n_usbl; ++k) {
    const double t = k / spec.usbl.rate_hz;
    const double latency =
        k == 0 ? 0.0
               : sp.usbl_latency_min_s +
                     (sp.usbl_latency_max_s - sp.usbl_latency_min_s) * g_usbl.Uniform();
    const Truth s = TruthAt(sp.trajectory, t);
    const double range = (s.p_W - spec.usbl.transceiver_p_W).norm();
    const double sigma = spec.usbl.noise_floor_m + spec.usbl.noise_fraction_of_range * range;
    const Eigen::Vector3d noise = g_usbl.Vec(sigma);
    if (k > 0 && InWindows(sp.usbl_off, t)) continue;
    Event e;
    e.kind = Kind::kUsbl;
    e.usbl.t_measured = t;
    e.usbl.t_delivered = t + latency;
    e.t_arrival = e.usbl.t_delivered;
    e.usbl.p_W = s.p_W + noise;
    e.usbl.slant_range_m = range;
    e.usbl.sigma_m = sigma;
    events.push_back(e);
  }

  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    if (a.t_arrival != b.t_arrival) return a.t_arrival < b.t_arrival;
    return static_cast<int>(a.kind) < static_cast<int>(b.kind);
  });
  return events;
}

inline UpdateResult Feed(NavFilter& filter, const Event& e) {
  switch (e.kind) {
    case Kind::kImu: return filter.AddImu(e.imu);
    case Kind::kDvl: return filter.AddDvl(e.dvl);
    case Kind::kDepth: return filter.AddDepth(e.depth);
    case Kind::kAhrs: return filter.AddAhrs(e.ahrs);
    case Kind::kUsbl: return filter.AddUsbl(e.usbl);
  }
  return UpdateResult::kRejectedInvalid;
}

/// Feeds every event to @p filter; calls on_imu(event) after each IMU event.
template <class OnImu>
void RunEvents(NavFilter& filter, const std::vector<Event>& events, OnImu on_imu) {
  for (const Event& e : events) {
    Feed(filter, e);
    if (e.kind == Kind::kImu) on_imu(e);
  }
}

/// Is the IMU event at a whole multiple of @p period_s (to 1e-9 s)?
inline bool AtPeriod(const Event& e, double period_s) {
  const double r = e.imu.t / period_s;
  return std::abs(r - std::round(r)) < 1e-9 / period_s;
}

/// Squared horizontal error over the filter's horizontal variance P_xx + P_yy.
inline double HorizontalErrorRatio2(const NavFilter& filter, const Event& imu_event) {
  const Eigen::Vector2d e = (imu_event.truth.p_W - filter.State().p_W).head<2>();
  const Matrix15d& P = filter.Covariance();
  return e.squaredNorm() / (P(0, 0) + P(1, 1));
}

/// The 15-dim error (truth minus estimate, attitude as the body-frame rotation vector
/// Log(R_est^T R_true)) of @p filter against an IMU event's truth.
inline Vector15d ErrorState(const NavFilter& filter, const Event& imu_event) {
  const NominalState& x = filter.State();
  Vector15d e;
  e.segment<3>(kIdxP) = imu_event.truth.p_W - x.p_W;
  e.segment<3>(kIdxV) = imu_event.truth.v_W - x.v_W;
  e.segment<3>(kIdxTh) =
      math::LogSO3(x.q_WB.toRotationMatrix().transpose() * imu_event.truth.R_WB);
  e.segment<3>(kIdxBa) = imu_event.accel_bias - x.accel_bias_B;
  e.segment<3>(kIdxBg) = imu_event.gyro_bias - x.gyro_bias_B;
  return e;
}

inline NavFilterConfig TestConfig(const ScenarioParams& sp) {
  return MakeNavFilterConfig(sp.spec, kGravity);
}

/// Chi-square quantile for `dof` degrees of freedom at the standard normal quantile z
/// (Wilson-Hilferty).
inline double Chi2Quantile(double dof, double z) {
  const double c = 2.0 / (9.0 * dof);
  const double b = 1.0 - c + z * std::sqrt(c);
  return dof * b * b * b;
}

}  // namespace uvms::nav::test
