#include "uvms/nav/nav_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "uvms/common/euler_jacobian.h"
#include "uvms/common/rotation.h"

namespace uvms::nav {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Quaternion of the rotation vector @p theta [rad] (the exponential map).
Eigen::Quaterniond QuaternionExp(const Vector3d& theta) {
  const double angle = theta.norm();
  if (angle < 1e-12) {
    // Second-order accurate; normalised by the caller.
    return Eigen::Quaterniond(1.0, 0.5 * theta.x(), 0.5 * theta.y(), 0.5 * theta.z());
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / angle));
}

/// Covariance of the body-frame attitude error of an rpy measurement with independent
/// per-angle noise: E diag(s_r^2, s_p^2, s_y^2) E^T, E the Euler-rate -> body-rate map (a small
/// rpy perturbation d gives R(rpy + d) = R(rpy) Exp(E d)).
Matrix3d RpyNoiseInBody(const Vector3d& rpy, double roll_pitch_sigma, double heading_sigma) {
  const Matrix3d E = math::EulerRateJacobianBodyInverse(rpy);
  const Vector3d var(roll_pitch_sigma * roll_pitch_sigma, roll_pitch_sigma * roll_pitch_sigma,
                     heading_sigma * heading_sigma);
  return E * var.asDiagonal() * E.transpose();
}

bool Finite(double t) { return std::isfinite(t); }

}  // namespace

NavFilter::NavFilter(const NavFilterConfig& config) : config_(config) {
  ValidateNavFilterConfig(config_);
}

void NavFilter::Initialize(double t, const Vector3d& p_W, const Vector3d& rpy,
                           const Vector3d& v_W, const Matrix15d& P0) {
  core_.t = t;
  core_.initialised = true;
  core_.x = NominalState{};
  core_.x.p_W = p_W;
  core_.x.v_W = v_W;
  core_.x.q_WB = math::QuaternionFromRpy(rpy).normalized();
  core_.P = 0.5 * (P0 + P0.transpose());
  core_.health.initialised = true;
  history_.clear();
  t_initialised_ = t;
}

// ---------------------------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------------------------

UpdateResult NavFilter::AddImu(const sensors::ImuSample& imu) {
  if (!core_.initialised) {
    // Before initialisation only the held sample (for the first propagation and w_WB_B).
    if (imu.valid && Finite(imu.t) && imu.specific_force_B.allFinite() &&
        imu.angular_rate_B.allFinite()) {
      core_.last_imu = imu;
      core_.have_imu = true;
      return UpdateResult::kNotInitialised;
    }
    ++core_.health.imu_rejected;
    return UpdateResult::kRejectedInvalid;
  }
  return Apply(imu, true);
}

UpdateResult NavFilter::AddDvl(const sensors::DvlSample& dvl) {
  if (!core_.initialised) return OfferForInit(&dvl, nullptr, nullptr, nullptr);
  return Apply(dvl, true);
}

UpdateResult NavFilter::AddDepth(const sensors::DepthSample& depth) {
  if (!core_.initialised) return OfferForInit(nullptr, &depth, nullptr, nullptr);
  return Apply(depth, true);
}

UpdateResult NavFilter::AddAhrs(const sensors::AhrsSample& ahrs) {
  if (!core_.initialised) return OfferForInit(nullptr, nullptr, &ahrs, nullptr);
  return Apply(ahrs, true);
}

UpdateResult NavFilter::AddUsbl(const sensors::UsblFix& fix) {
  if (!core_.initialised) return OfferForInit(nullptr, nullptr, nullptr, &fix);
  using Mode = UsblApplication::Mode;
  const bool valid = fix.valid && Finite(fix.t_measured) && fix.p_W.allFinite() &&
                     !std::isnan(fix.sigma_m) && !std::isinf(fix.sigma_m);
  if (!valid) return Apply(UsblApplication{fix, Mode::kInvalid}, true);
  if (fix.t_measured >= core_.t) return Apply(UsblApplication{fix, Mode::kAtMeasurement}, true);
  if (config_.apply_late_fixes_at_arrival) {
    return Apply(UsblApplication{fix, Mode::kAtFilterTime}, true);
  }
  return ReplayLateFix(fix);
}

UpdateResult NavFilter::ReplayLateFix(const sensors::UsblFix& fix) {
  using Mode = UsblApplication::Mode;
  const double t_m = fix.t_measured;
  // The first entry applied after t_m; the core just before it is at or before t_m.
  auto it = std::find_if(history_.begin(), history_.end(),
                         [t_m](const HistoryEntry& e) { return e.t_apply > t_m; });
  if (it == history_.end() || it->before.t > t_m) {
    return Apply(UsblApplication{fix, Mode::kTooLate}, true);
  }
  std::vector<HistoryEntry> later(std::make_move_iterator(it),
                                  std::make_move_iterator(history_.end()));
  history_.erase(it, history_.end());
  core_ = later.front().before;
  const UpdateResult result = Apply(UsblApplication{fix, Mode::kAtMeasurement}, true);
  ++late_fixes_replayed_;
  for (const HistoryEntry& e : later) Apply(e.input, true);
  return result;
}

UpdateResult NavFilter::Apply(const Input& input, bool record) {
  if (record) {
    double t_apply = core_.t;
    std::visit(
        [&](const auto& in) {
          using T = std::decay_t<decltype(in)>;
          if constexpr (std::is_same_v<T, UsblApplication>) {
            if (in.mode == UsblApplication::Mode::kAtMeasurement) {
              t_apply = std::max(t_apply, in.fix.t_measured);
            }
          } else {
            if (Finite(in.t)) t_apply = std::max(t_apply, in.t);
          }
        },
        input);
    history_.push_back(HistoryEntry{t_apply, input, core_});
  }
  UpdateResult result = UpdateResult::kRejectedInvalid;
  std::visit(
      [&](const auto& in) {
        using T = std::decay_t<decltype(in)>;
        if constexpr (std::is_same_v<T, sensors::ImuSample>) {
          result = ApplyImu(in);
        } else if constexpr (std::is_same_v<T, sensors::DvlSample>) {
          result = ApplyDvl(in);
        } else if constexpr (std::is_same_v<T, sensors::DepthSample>) {
          result = ApplyDepth(in);
        } else if constexpr (std::is_same_v<T, sensors::AhrsSample>) {
          result = ApplyAhrs(in);
        } else {
          result = ApplyUsbl(in);
        }
      },
      input);
  if (record) TrimHistory();
  return result;
}

void NavFilter::TrimHistory() {
  const double oldest = core_.t - config_.history_s;
  while (!history_.empty() && history_.front().t_apply < oldest) history_.pop_front();
}

// ---------------------------------------------------------------------------------------------
// Propagation
// ---------------------------------------------------------------------------------------------

UpdateResult NavFilter::ApplyImu(const sensors::ImuSample& imu) {
  if (!imu.valid || !Finite(imu.t) || !imu.specific_force_B.allFinite() ||
      !imu.angular_rate_B.allFinite()) {
    ++core_.health.imu_rejected;
    return UpdateResult::kRejectedInvalid;
  }
  PropagateTo(imu.t);
  core_.last_imu = imu;
  core_.have_imu = true;
  ++core_.health.imu_accepted;
  return UpdateResult::kAccepted;
}

void NavFilter::PropagateTo(double t) {
  const double dt = t - core_.t;
  if (!(dt > 0.0)) return;
  NominalState& x = core_.x;
  const Matrix3d R = x.q_WB.toRotationMatrix();
  const Vector3d g_W(0.0, 0.0, config_.gravity_m_s2);
  // Without any IMU sample yet: hold the velocity (the force that cancels gravity).
  const Vector3d f_m = core_.have_imu ? core_.last_imu.specific_force_B
                                      : Vector3d(R.transpose() * (-g_W) + x.accel_bias_B);
  const Vector3d w_m = core_.have_imu ? core_.last_imu.angular_rate_B : x.gyro_bias_B;
  const Vector3d f = f_m - x.accel_bias_B;  // specific force, bias removed [m/s^2, B]
  const Vector3d w = w_m - x.gyro_bias_B;   // angular rate, bias removed [rad/s, B]
  const Vector3d a_W = R * f + g_W;

  // Nominal state (biases constant).
  x.p_W += x.v_W * dt + 0.5 * a_W * dt * dt;
  x.v_W += a_W * dt;
  x.q_WB = (x.q_WB * QuaternionExp(w * dt)).normalized();

  // Error state: P <- F P F^T + Q, F = d(dx_{k+1})/d(dx_k), which is the identity but for
  //   F(p, v) = I dt, F(v, th) = -R [f]x dt, F(v, ba) = -R dt, F(th, th) = Exp(w dt)^T,
  //   F(th, bg) = -I dt.
  // F X only mixes block rows of X, so F P F^T = F (F P)^T (P symmetric) is two such row
  // operations: ~1/7 of the multiplications of the dense products, which for 15x15 also go
  // through Eigen's blocked matrix product.
  const Matrix3d F_vth = -R * math::Skew(f) * dt;
  const Matrix3d F_vba = -R * dt;
  const Matrix3d F_thth = math::ExpSO3(w * dt).transpose();
  auto apply_F = [&](const Matrix15d& X) {
    Matrix15d Y = X;
    Y.middleRows<3>(kIdxP) += dt * X.middleRows<3>(kIdxV);
    Y.middleRows<3>(kIdxV).noalias() += F_vth.lazyProduct(X.middleRows<3>(kIdxTh));
    Y.middleRows<3>(kIdxV).noalias() += F_vba.lazyProduct(X.middleRows<3>(kIdxBa));
    Y.middleRows<3>(kIdxTh).noalias() = F_thth.lazyProduct(X.middleRows<3>(kIdxTh));
    Y.middleRows<3>(kIdxTh) -= dt * X.middleRows<3>(kIdxBg);
    return Y;
  };
  const Matrix15d FP = apply_F(core_.P);
  Matrix15d P = apply_F(FP.transpose());  // F (F P)^T = F P F^T
  const double qv = config_.accel_noise_density * config_.accel_noise_density * dt;
  const double qth = config_.gyro_noise_density * config_.gyro_noise_density * dt;
  const double qba = config_.accel_bias_walk * config_.accel_bias_walk * dt;
  const double qbg = config_.gyro_bias_walk * config_.gyro_bias_walk * dt;
  for (int i = 0; i < 3; ++i) {
    P(kIdxV + i, kIdxV + i) += qv;
    P(kIdxTh + i, kIdxTh + i) += qth;
    P(kIdxBa + i, kIdxBa + i) += qba;
    P(kIdxBg + i, kIdxBg + i) += qbg;
  }
  core_.P = 0.5 * (P + P.transpose());
  core_.t = t;
}

// ---------------------------------------------------------------------------------------------
// Updates
// ---------------------------------------------------------------------------------------------

template <int N>
UpdateResult NavFilter::Update(const Eigen::Matrix<double, N, 1>& y,
                               const Eigen::Matrix<double, N, kErrorDim>& H,
                               const Eigen::Matrix<double, N, N>& R, double gate, double t,
                               SensorHealth& health) {
  using MatN = Eigen::Matrix<double, N, N>;
  const Matrix15d& P = core_.P;
  // Coefficient-wise (lazy) products throughout: at these sizes Eigen's blocked product costs
  // more in packing than it saves.
  const Eigen::Matrix<double, kErrorDim, N> PHt = P.lazyProduct(H.transpose());
  const MatN S = H.lazyProduct(PHt) + R;
  const Eigen::LLT<MatN> llt(S);
  health.last_innovation.setZero();
  health.last_innovation.template head<N>() = y;
  health.last_innovation_dim = N;
  const double nis =
      llt.info() == Eigen::Success ? y.dot(llt.solve(y)) : std::numeric_limits<double>::infinity();
  health.last_nis = nis;
  if (!std::isfinite(nis) || nis > gate) {
    ++health.rejected;
    ++health.rejected_gate;
    return UpdateResult::kRejectedGate;
  }
  // K = P H^T S^-1.
  const Eigen::Matrix<double, kErrorDim, N> K = llt.solve(PHt.transpose()).transpose();
  const Vector15d dx = K * y;
  const Matrix15d IKH = Matrix15d::Identity() - K.lazyProduct(H);
  const Matrix15d IKH_P = IKH.lazyProduct(P);
  const Eigen::Matrix<double, kErrorDim, N> KR = K.lazyProduct(R);
  Matrix15d P_new = IKH_P.lazyProduct(IKH.transpose());  // Joseph form
  P_new.noalias() += KR.lazyProduct(K.transpose());
  core_.P = 0.5 * (P_new + P_new.transpose());
  Inject(dx);
  ++health.accepted;
  health.t_last_accepted = t;
  return UpdateResult::kAccepted;
}

void NavFilter::Inject(const Vector15d& dx) {
  NominalState& x = core_.x;
  x.p_W += dx.segment<3>(kIdxP);
  x.v_W += dx.segment<3>(kIdxV);
  const Vector3d dtheta = dx.segment<3>(kIdxTh);
  x.q_WB = (x.q_WB * QuaternionExp(dtheta)).normalized();
  x.accel_bias_B += dx.segment<3>(kIdxBa);
  x.gyro_bias_B += dx.segment<3>(kIdxBg);
  // Reset of the error state to zero: P <- G P G^T, G = d(dx+)/d(dx) (identity except the
  // attitude block I - [dtheta/2]x, Sola section 6.3).
  // G X changes only the attitude rows of X, so G P G^T = G (G P)^T as two row operations.
  const Matrix3d G_thth = Matrix3d::Identity() - math::Skew(0.5 * dtheta);
  auto apply_G = [&](const Matrix15d& X) {
    Matrix15d Y = X;
    Y.middleRows<3>(kIdxTh).noalias() = G_thth.lazyProduct(X.middleRows<3>(kIdxTh));
    return Y;
  };
  const Matrix15d GP = apply_G(core_.P);
  const Matrix15d P = apply_G(GP.transpose());
  core_.P = 0.5 * (P + P.transpose());
}

UpdateResult NavFilter::ApplyDvl(const sensors::DvlSample& dvl) {
  SensorHealth& h = core_.health.dvl;
  if (!dvl.valid || !Finite(dvl.t) || !dvl.velocity_B.allFinite()) {
    ++h.rejected;
    ++h.rejected_invalid;
    return UpdateResult::kRejectedInvalid;
  }
  PropagateTo(dvl.t);
  const Matrix3d R_WB = core_.x.q_WB.toRotationMatrix();
  const Vector3d v_B = R_WB.transpose() * core_.x.v_W;
  Eigen::Matrix<double, 3, kErrorDim> H = Eigen::Matrix<double, 3, kErrorDim>::Zero();
  H.block<3, 3>(0, kIdxV) = R_WB.transpose();
  H.block<3, 3>(0, kIdxTh) = math::Skew(v_B);
  Matrix3d Rn = config_.dvl_velocity_cov_B;
  const double floor2 = config_.dvl_velocity_sigma_floor_m_s * config_.dvl_velocity_sigma_floor_m_s;
  for (int i = 0; i < 3; ++i) {
    const double scale = config_.dvl_scale_error_std * dvl.velocity_B(i);
    Rn(i, i) = std::max(Rn(i, i), floor2) + scale * scale;
  }
  const Vector3d y = dvl.velocity_B - v_B;
  return Update<3>(y, H, Rn, config_.gate_dvl, core_.t, h);
}

UpdateResult NavFilter::ApplyDepth(const sensors::DepthSample& depth) {
  SensorHealth& h = core_.health.depth;
  if (!depth.valid || !Finite(depth.t) || !Finite(depth.depth_m)) {
    ++h.rejected;
    ++h.rejected_invalid;
    return UpdateResult::kRejectedInvalid;
  }
  PropagateTo(depth.t);
  Eigen::Matrix<double, 1, kErrorDim> H = Eigen::Matrix<double, 1, kErrorDim>::Zero();
  H(0, kIdxP + 2) = 1.0;
  const Eigen::Matrix<double, 1, 1> y(depth.depth_m - core_.x.p_W.z());
  const Eigen::Matrix<double, 1, 1> Rn(config_.depth_sigma_m * config_.depth_sigma_m);
  return Update<1>(y, H, Rn, config_.gate_depth, core_.t, h);
}

UpdateResult NavFilter::ApplyAhrs(const sensors::AhrsSample& ahrs) {
  SensorHealth& h = core_.health.ahrs;
  if (!ahrs.valid || !Finite(ahrs.t) || !ahrs.rpy.allFinite()) {
    ++h.rejected;
    ++h.rejected_invalid;
    return UpdateResult::kRejectedInvalid;
  }
  PropagateTo(ahrs.t);
  // Innovation: the measured attitude relative to the nominal one, as a body-frame rotation
  // vector, y = Log(R_WB^T R_meas); it predicts dtheta (H = I on the attitude block). The log
  // wraps every angle: no +-pi discontinuity.
  const Matrix3d R_WB = core_.x.q_WB.toRotationMatrix();
  const Matrix3d R_meas = math::RotationFromRpy(ahrs.rpy);
  const Vector3d y = math::LogSO3(R_WB.transpose() * R_meas);
  Eigen::Matrix<double, 3, kErrorDim> H = Eigen::Matrix<double, 3, kErrorDim>::Zero();
  H.block<3, 3>(0, kIdxTh) = Matrix3d::Identity();
  const Matrix3d Rn = RpyNoiseInBody(ahrs.rpy, config_.ahrs_roll_pitch_sigma_rad,
                                     config_.ahrs_heading_sigma_rad);
  return Update<3>(y, H, Rn, config_.gate_ahrs, core_.t, h);
}

UpdateResult NavFilter::ApplyUsbl(const UsblApplication& app) {
  using Mode = UsblApplication::Mode;
  SensorHealth& h = core_.health.usbl;
  switch (app.mode) {
    case Mode::kInvalid:
      ++h.rejected;
      ++h.rejected_invalid;
      return UpdateResult::kRejectedInvalid;
    case Mode::kTooLate:
      ++h.rejected;
      ++h.rejected_too_late;
      return UpdateResult::kRejectedTooLate;
    case Mode::kAtMeasurement:
      PropagateTo(app.fix.t_measured);
      break;
    case Mode::kAtFilterTime:
      break;
  }
  const double sigma = std::max(app.fix.sigma_m, config_.usbl_sigma_floor_m);
  Eigen::Matrix<double, 3, kErrorDim> H = Eigen::Matrix<double, 3, kErrorDim>::Zero();
  H.block<3, 3>(0, kIdxP) = Matrix3d::Identity();
  const Vector3d y = app.fix.p_W - core_.x.p_W;
  const Matrix3d Rn = Matrix3d::Identity() * sigma * sigma;
  return Update<3>(y, H, Rn, config_.gate_usbl, core_.t, h);
}

// ---------------------------------------------------------------------------------------------
// Automatic initialisation
// ---------------------------------------------------------------------------------------------

UpdateResult NavFilter::OfferForInit(const sensors::DvlSample* dvl,
                                     const sensors::DepthSample* depth,
                                     const sensors::AhrsSample* ahrs,
                                     const sensors::UsblFix* usbl) {
  if (!config_.auto_initialise) return UpdateResult::kNotInitialised;
  if (dvl && dvl->valid && Finite(dvl->t) && dvl->velocity_B.allFinite()) {
    init_.dvl = *dvl;
    init_.have_dvl = true;
  } else if (depth && depth->valid && Finite(depth->t) && Finite(depth->depth_m)) {
    init_.depth = *depth;
    init_.have_depth = true;
  } else if (ahrs && ahrs->valid && Finite(ahrs->t) && ahrs->rpy.allFinite()) {
    init_.ahrs = *ahrs;
    init_.have_ahrs = true;
  } else if (usbl && usbl->valid && Finite(usbl->t_measured) && usbl->p_W.allFinite() &&
             std::isfinite(usbl->sigma_m)) {
    init_.usbl = *usbl;
    init_.have_usbl = true;
  } else {
    return UpdateResult::kRejectedInvalid;
  }
  if (init_.have_ahrs && init_.have_usbl) {
    InitialiseFromBuffer();
    return UpdateResult::kAccepted;
  }
  return UpdateResult::kNotInitialised;
}

void NavFilter::InitialiseFromBuffer() {
  const double t = std::max(init_.ahrs.t, init_.usbl.t_measured);
  Matrix15d P0 = Matrix15d::Zero();
  Vector3d p_W = init_.usbl.p_W;
  const double s_usbl = std::max(init_.usbl.sigma_m, config_.usbl_sigma_floor_m);
  P0.block<3, 3>(kIdxP, kIdxP) = Matrix3d::Identity() * s_usbl * s_usbl;
  if (init_.have_depth) {
    p_W.z() = init_.depth.depth_m;
    P0(kIdxP + 2, kIdxP + 2) = config_.depth_sigma_m * config_.depth_sigma_m;
  }
  const Matrix3d R_WB = math::RotationFromRpy(init_.ahrs.rpy);
  Vector3d v_W = Vector3d::Zero();
  if (init_.have_dvl) {
    v_W = R_WB * init_.dvl.velocity_B;
    P0.block<3, 3>(kIdxV, kIdxV) = R_WB * config_.dvl_velocity_cov_B * R_WB.transpose();
  } else {
    const double s = config_.init_velocity_sigma_m_s;
    P0.block<3, 3>(kIdxV, kIdxV) = Matrix3d::Identity() * s * s;
  }
  P0.block<3, 3>(kIdxTh, kIdxTh) = RpyNoiseInBody(
      init_.ahrs.rpy, config_.ahrs_roll_pitch_sigma_rad, config_.ahrs_heading_sigma_rad);
  const double sba = config_.init_accel_bias_sigma_m_s2, sbg = config_.init_gyro_bias_sigma_rad_s;
  P0.block<3, 3>(kIdxBa, kIdxBa) = Matrix3d::Identity() * sba * sba;
  P0.block<3, 3>(kIdxBg, kIdxBg) = Matrix3d::Identity() * sbg * sbg;
  Initialize(t, p_W, init_.ahrs.rpy, v_W, P0);
  NavHealth& hl = core_.health;
  ++hl.ahrs.accepted;
  hl.ahrs.t_last_accepted = t;
  ++hl.usbl.accepted;
  hl.usbl.t_last_accepted = t;
  if (init_.have_depth) {
    ++hl.depth.accepted;
    hl.depth.t_last_accepted = t;
  }
  if (init_.have_dvl) {
    ++hl.dvl.accepted;
    hl.dvl.t_last_accepted = t;
  }
}

// ---------------------------------------------------------------------------------------------
// Outputs
// ---------------------------------------------------------------------------------------------

NavEstimate NavFilter::Estimate() const {
  NavEstimate e;
  e.initialised = core_.initialised;
  if (!core_.initialised) return e;
  e.t = core_.t;
  e.p_W = core_.x.p_W;
  const Matrix3d R_WB = core_.x.q_WB.toRotationMatrix();
  e.rpy = math::RpyFromRotation(R_WB);
  e.v_WB_B = R_WB.transpose() * core_.x.v_W;
  if (core_.have_imu) e.w_WB_B = core_.last_imu.angular_rate_B - core_.x.gyro_bias_B;
  e.covariance = core_.P;
  return e;
}

NavHealth NavFilter::Health() const {
  NavHealth h = core_.health;
  h.initialised = core_.initialised;
  h.late_fixes_replayed = late_fixes_replayed_;
  if (core_.initialised) {
    const double t_usbl = h.usbl.t_last_accepted >= 0.0 ? h.usbl.t_last_accepted : t_initialised_;
    h.dead_reckoning = core_.t - t_usbl > config_.dead_reckoning_after_s;
    for (int i = 0; i < 3; ++i) h.position_std_m(i) = std::sqrt(std::max(0.0, core_.P(i, i)));
    h.horizontal_position_std_m = std::sqrt(std::max(0.0, core_.P(0, 0) + core_.P(1, 1)));
  }
  return h;
}

}  // namespace uvms::nav
