#pragma once
/// @file
/// The onboard navigation filter: an error-state (multiplicative) extended Kalman filter in the
/// style of J. Sola, "Quaternion kinematics for the error-state Kalman filter" (arXiv:1711.02508,
/// 2017). Eigen only: no LCM, no clock, no globals; the caller feeds the raw sensor samples of
/// common/include/uvms/common/sensor_samples.h in their order of arrival.
///
/// Frames: W is NED (z down = depth), B the body frame (x forward, y starboard, z down). All
/// sensors sit at the body origin with axes along B.
///
/// Nominal state x = (p_W [m], v_W [m/s], q_WB, b_a [m/s^2], b_g [rad/s]); error state (15)
///   dx = (dp_W, dv_W, dtheta_B, db_a, db_g),
/// true = nominal + error, except q_true = q ⊗ Exp(dtheta) (the attitude error is a small
/// rotation vector in the body frame). The covariance P is that of dx.
///
/// Time: the filter time is the time of the last sample applied. IMU samples propagate the
/// state (each sample's rate and force held until the next sample); every aiding measurement is
/// applied at its own time (propagating to it with the last IMU sample). A measurement older
/// than the filter time is applied at the filter time, except a late USBL fix, which is
/// applied at its t_measured by re-propagating the kept history (see AddUsbl).
#include <deque>
#include <variant>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "uvms/common/sensor_samples.h"
#include "uvms/nav/nav_filter_config.h"

namespace uvms::nav {

/// Error-state indices (each block 3 wide).
inline constexpr int kErrorDim = 15;
inline constexpr int kIdxP = 0;    ///< position error dp_W [m]
inline constexpr int kIdxV = 3;    ///< velocity error dv_W [m/s]
inline constexpr int kIdxTh = 6;   ///< attitude error dtheta_B [rad]
inline constexpr int kIdxBa = 9;   ///< accel bias error [m/s^2]
inline constexpr int kIdxBg = 12;  ///< gyro bias error [rad/s]

using Matrix15d = Eigen::Matrix<double, kErrorDim, kErrorDim>;
using Vector15d = Eigen::Matrix<double, kErrorDim, 1>;

/// The filter's nominal state.
struct NominalState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< body origin in W [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< velocity of B in W, expressed in W [m/s]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< attitude, p_W = q_WB * p_B
  Eigen::Vector3d accel_bias_B = Eigen::Vector3d::Zero();    ///< [m/s^2]
  Eigen::Vector3d gyro_bias_B = Eigen::Vector3d::Zero();     ///< [rad/s]
};

/// What the filter outputs.
struct NavEstimate {
  double t = 0.0;                                   ///< filter time [s]
  bool initialised = false;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    ///< [m]
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();    ///< roll, pitch, yaw of R_WB, ZYX [rad]
  Eigen::Vector3d v_WB_B = Eigen::Vector3d::Zero(); ///< velocity in the body frame [m/s]
  Eigen::Vector3d w_WB_B = Eigen::Vector3d::Zero(); ///< last gyro sample minus gyro bias [rad/s]
  Matrix15d covariance = Matrix15d::Zero();         ///< of the error state (order above)
};

/// Bookkeeping of one aiding sensor.
struct SensorHealth {
  int accepted = 0;
  int rejected = 0;           ///< all rejections: = invalid + gated + too_late
  int rejected_invalid = 0;   ///< invalid flag, NaN / inf entries, or before initialisation
  int rejected_gate = 0;      ///< normalised innovation squared above the gate
  int rejected_too_late = 0;  ///< (USBL) older than the kept history
  /// Last innovation (measured - predicted) of a gated measurement, accepted or not; its
  /// first `last_innovation_dim` entries are used. DVL [m/s, B], depth [m], AHRS attitude
  /// error rotation vector [rad, B], USBL [m, W].
  Eigen::Vector3d last_innovation = Eigen::Vector3d::Zero();
  int last_innovation_dim = 0;
  double last_nis = 0.0;             ///< its normalised innovation squared [-]
  double t_last_accepted = -1.0;     ///< time of the last accepted update, -1: never [s]
};

struct NavHealth {
  bool initialised = false;
  int imu_accepted = 0;
  int imu_rejected = 0;    ///< invalid flag or non-finite entries (the sample is skipped)
  SensorHealth dvl, depth, ahrs, usbl;
  int late_fixes_replayed = 0;   ///< USBL fixes applied at their measurement time by replay
  /// No USBL fix accepted for more than config.dead_reckoning_after_s.
  bool dead_reckoning = false;
  Eigen::Vector3d position_std_m = Eigen::Vector3d::Zero();  ///< sqrt(diag P_pp) [m]
  double horizontal_position_std_m = 0.0;  ///< sqrt(P_xx + P_yy) [m]
};

/// What happened to one sample.
enum class UpdateResult {
  kAccepted,          ///< applied (or, for samples before initialisation, stored)
  kRejectedInvalid,   ///< invalid flag or non-finite entries
  kRejectedGate,      ///< innovation outside the gate
  kRejectedTooLate,   ///< late USBL fix older than the history
  kNotInitialised,    ///< aiding sample before initialisation: kept for initialisation only
};

class NavFilter {
 public:
  /// @throws std::invalid_argument if the config is invalid (ValidateNavFilterConfig).
  explicit NavFilter(const NavFilterConfig& config);

  /// Explicit initialisation at time @p t [s] with position p_W [m], attitude rpy [rad],
  /// velocity v_W [m/s] and error covariance @p P0 (15x15, order of the error state; must be
  /// symmetric positive semi-definite, not checked). Biases start at zero. Discards the
  /// history. Overrides (and ends) the automatic initialisation.
  void Initialize(double t, const Eigen::Vector3d& p_W, const Eigen::Vector3d& rpy,
                  const Eigen::Vector3d& v_W, const Matrix15d& P0);

  /// Automatic initialisation (when Initialize was not called): the filter starts as soon as
  /// it has both a valid AHRS sample and a valid USBL fix, at the later of their times:
  /// attitude from the latest AHRS sample, position from the latest fix with z replaced by the
  /// latest depth sample if there is one, velocity R_WB v_B from the latest valid DVL sample
  /// (else zero with config.init_velocity_sigma_m_s), biases zero with the configured sigmas;
  /// the covariance from each source's noise. Before that, IMU samples only update the last
  /// gyro / force sample.

  /// One IMU sample: propagates the state and covariance from the filter time to imu.t with
  /// the previous sample, then holds this one.
  UpdateResult AddImu(const sensors::ImuSample& imu);
  /// DVL bottom-track velocity v_WB_B (skipped if !valid, i.e. no bottom lock).
  UpdateResult AddDvl(const sensors::DvlSample& dvl);
  /// Depth p_z.
  UpdateResult AddDepth(const sensors::DepthSample& depth);
  /// AHRS roll, pitch, heading, as an attitude error measurement.
  UpdateResult AddAhrs(const sensors::AhrsSample& ahrs);
  /// A USBL fix, fed at its arrival (t_delivered). If t_measured is not earlier than the filter
  /// time it is applied at t_measured. Otherwise (a late fix) it is applied at t_measured by
  /// restoring the state kept just before t_measured and re-applying every IMU sample and
  /// measurement since (or, with config.apply_late_fixes_at_arrival, at the filter time).
  UpdateResult AddUsbl(const sensors::UsblFix& fix);

  /// The current estimate (zeros and initialised = false before initialisation).
  NavEstimate Estimate() const;
  NavHealth Health() const;
  /// The nominal state and covariance (for tests and diagnostics).
  const NominalState& State() const { return core_.x; }
  const Matrix15d& Covariance() const { return core_.P; }
  double Time() const { return core_.t; }
  bool Initialised() const { return core_.initialised; }
  const NavFilterConfig& Config() const { return config_; }

 private:
  /// Everything that changes when a sample is applied (what a history snapshot restores).
  struct Core {
    double t = 0.0;
    bool initialised = false;
    NominalState x;
    Matrix15d P = Matrix15d::Zero();
    bool have_imu = false;
    sensors::ImuSample last_imu;
    NavHealth health;
  };
  /// A USBL fix as the history keeps it: with how it was applied.
  struct UsblApplication {
    sensors::UsblFix fix;
    enum class Mode { kAtMeasurement, kAtFilterTime, kTooLate, kInvalid } mode;
  };
  using Input = std::variant<sensors::ImuSample, sensors::DvlSample, sensors::DepthSample,
                             sensors::AhrsSample, UsblApplication>;
  /// One applied input with the core just before it was applied.
  struct HistoryEntry {
    double t_apply = 0.0;
    Input input;
    Core before;
  };
  /// Samples kept for the automatic initialisation.
  struct InitBuffer {
    bool have_ahrs = false, have_usbl = false, have_depth = false, have_dvl = false;
    sensors::AhrsSample ahrs;
    sensors::UsblFix usbl;
    sensors::DepthSample depth;
    sensors::DvlSample dvl;
  };

  UpdateResult Apply(const Input& input, bool record);
  UpdateResult ApplyImu(const sensors::ImuSample& imu);
  UpdateResult ApplyDvl(const sensors::DvlSample& dvl);
  UpdateResult ApplyDepth(const sensors::DepthSample& depth);
  UpdateResult ApplyAhrs(const sensors::AhrsSample& ahrs);
  UpdateResult ApplyUsbl(const UsblApplication& app);
  UpdateResult ReplayLateFix(const sensors::UsblFix& fix);
  /// Offers a sample to the automatic initialisation; initialises when it can.
  UpdateResult OfferForInit(const sensors::DvlSample* dvl, const sensors::DepthSample* depth,
                            const sensors::AhrsSample* ahrs, const sensors::UsblFix* usbl);
  void InitialiseFromBuffer();
  /// Propagates nominal state and covariance from core_.t to @p t with the held IMU sample.
  void PropagateTo(double t);
  /// Gated update with innovation y (dim N), Jacobian H (N x 15), noise R (N x N).
  template <int N>
  UpdateResult Update(const Eigen::Matrix<double, N, 1>& y,
                      const Eigen::Matrix<double, N, kErrorDim>& H,
                      const Eigen::Matrix<double, N, N>& R, double gate, double t,
                      SensorHealth& health);
  void Inject(const Vector15d& dx);
  void TrimHistory();

  NavFilterConfig config_;
  Core core_;
  std::deque<HistoryEntry> history_;
  InitBuffer init_;
  double t_initialised_ = 0.0;   ///< [s]
  int late_fixes_replayed_ = 0;  ///< outside Core: a replay must not undo the count
};

}  // namespace uvms::nav
