#pragma once
/// Binds World::CastRay to the DVL's ray-cast function. Header only: a target that uses it
/// links uvms_world; the sensor models themselves do not.
#include <optional>

#include <Eigen/Core>

#include "uvms/plant/sensors/dvl_model.h"
#include "uvms/plant/world.h"

namespace uvms::plant::sensors {

/// A RayCastFn over `world` (World::CastRay: unknown cells free, range to the first occupied
/// voxel's cube). `world` must outlive the returned function.
inline RayCastFn MakeWorldRayCast(const World& world) {
  return [&world](const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W,
                  double max_range) -> std::optional<double> {
    return world.CastRay(origin_W, dir_W, max_range);
  };
}

}  // namespace uvms::plant::sensors
