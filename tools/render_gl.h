#pragma once
/// @file
/// Off-screen OpenGL drawing of one frame of a run: OSMesa (software rasteriser, no display, no
/// GPU), fixed-function GL with two lights, depth test, optional multisampling (an FBO resolved
/// into the OSMesa buffer), and a read-back into an OpenCV RGBA image (flipped: GL's first row
/// is the bottom one).
///
/// The GL world frame is W itself (NED is right-handed, so nothing is mirrored); the cameras
/// put -z (the surface) up on screen (render_scene.h).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "render_scene.h"

namespace uvms::tools::render {

/// The reference grid: the seabed (a filled plane with a 1 m grid, major lines every 5 m) when
/// the depth is the configured seabed, else only faint grid lines as a depth reference.
struct GridSpec {
  bool enabled = true;     ///< false: no grid at all (e.g. an OctoMap with its own seabed)
  double depth_m = 20.0;                           ///< z of the plane in W [m]
  Eigen::Vector2d min_xy = Eigen::Vector2d(-10, -10);  ///< extent, north and east [m]
  Eigen::Vector2d max_xy = Eigen::Vector2d(10, 10);
  bool is_seabed = false;  ///< true: from world.seabed_depth_m
};

/// Renders scenes into an OSMesa buffer. One instance per process (it owns the GL context,
/// which it makes current on construction); not thread-safe, use it from one thread.
class SceneRenderer {
 public:
  /// @param voxels occupied OctoMap leaves to draw (may be null)
  /// @param msaa_samples 0 or 1: no multisampling; else the requested sample count (lowered
  ///        to what the driver offers; see msaa_samples())
  /// @throws std::runtime_error when OSMesa cannot create or bind a context.
  SceneRenderer(const SceneSpec& scene, const VoxelWorld* voxels, const GridSpec& grid,
                int width, int height, int msaa_samples);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Draws one frame: the static world, the goal, the object and its trail (`trail_W`, past
  /// object positions), every vehicle with its arm, and the current arrow.
  /// The picture goes into `rgba` (8-bit RGBA, width x height, continuous; top row first):
  /// OSMesa copies its colour buffer there at glFinish (no second copy, no flip of ours).
  void Draw(const TruthSample& sample, const std::vector<Eigen::Vector3d>& trail_W,
            const CameraPose& camera, cv::Mat* rgba);
  /// Pixel (x right, y down) of a point in W for the camera of the last Draw; nullopt when
  /// the point is behind the camera or off screen.
  std::optional<cv::Point2f> Project(const Eigen::Vector3d& p_W) const;

  int width() const;
  int height() const;
  int msaa_samples() const;       ///< samples in use (0 = none)
  std::string gl_renderer() const;  ///< GL_RENDERER / GL_VERSION, for the log

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uvms::tools::render
