#pragma once
/// The raw sensors of every vehicle (onboard navigation mode, sensors.nav.source: onboard):
/// one IMU, DVL, depth sensor, AHRS and USBL model per vehicle (plant_sim/sensors), sampled
/// after every physics step at their own rates, and the F/T bias drift. No LCM: the front end
/// publishes what Take() hands over (docs/ICD.md, "Onboard navigation").
///
/// Seeds: one stream per sensor and vehicle (sensors/sensor_streams.h), so that adding a
/// sensor never changes another's draws (the plant's own nav, F/T and joint noise use 1..4).
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "uvms/common/sensor_samples.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/plant_config.h"

namespace uvms::plant {

class RawSensorSuite {
 public:
  /// What one vehicle's sensors produced since the last Take().
  struct VehicleSamples {
    std::vector<uvms::sensors::ImuSample> imu;
    std::vector<uvms::sensors::DvlSample> dvl;
    std::vector<uvms::sensors::DepthSample> depth;
    std::vector<uvms::sensors::AhrsSample> ahrs;
    std::vector<uvms::sensors::UsblFix> usbl;  ///< fixes delivered (t_delivered <= the Take time)
  };

  /// `world` must outlive the suite (the DVL's beams are cast in it).
  RawSensorSuite(const PlantConfig& config, const World& world);
  ~RawSensorSuite();
  RawSensorSuite(const RawSensorSuite&) = delete;
  RawSensorSuite& operator=(const RawSensorSuite&) = delete;

  /// Samples every sensor that is due at plant.time(): call once at the start (t = 0, which
  /// also gives each vehicle its initial USBL fix, delivered at once) and after every physics
  /// step. The IMU's specific force uses the mean acceleration over its sample interval (the
  /// velocity change since its previous sample over the interval; a delta-velocity IMU).
  void Sample(const Plant& plant);

  /// The samples of every vehicle since the last call; USBL fixes delivered by `t_now` [s].
  std::vector<VehicleSamples> Take(double t_now);

 private:
  struct Vehicle;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  uvms::sensors::SensorSuiteSpec spec_;
  double g_ = 9.81;
};

/// F/T bias drift of every vehicle (sensors.ft.force_bias_walk_n_per_sqrt_s, ...), stepped at
/// each F/T reading; its own stream per vehicle (SensorStream::kFtDrift).
class FtDriftSet {
 public:
  FtDriftSet(const PlantConfig& config);
  ~FtDriftSet();
  /// Advances vehicle v's drift by dt [s] and returns its force and torque bias [N], [N m].
  std::pair<Eigen::Vector3d, Eigen::Vector3d> Step(int v, double dt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uvms::plant
