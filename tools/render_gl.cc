#include "render_gl.h"
#include "render_gl_meshes.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "uvms/common/constants.h"
#include "uvms/common/rotation.h"

namespace uvms::tools::render {
namespace {

using ::uvms::math::kPi;

// Colours (linear RGB in [0, 1]).
struct Rgb {
  float r, g, b;
};
constexpr Rgb kLeaderColour{0.15f, 0.42f, 0.95f};    // blue
constexpr Rgb kFollowerColour{0.98f, 0.55f, 0.12f};  // orange
constexpr Rgb kArmColour{0.72f, 0.74f, 0.78f};       // anodised grey
constexpr Rgb kDomeColour{0.85f, 0.92f, 1.0f};       // the hull's front (camera dome)
constexpr Rgb kObjectColour{0.98f, 0.82f, 0.18f};    // yellow
constexpr Rgb kObstacleColour{0.72f, 0.30f, 0.26f};  // muted red
constexpr Rgb kGoalColour{0.25f, 1.0f, 0.45f};       // green
constexpr Rgb kTrailColour{0.70f, 0.97f, 1.0f};      // pale cyan
constexpr Rgb kCurrentColour{0.35f, 0.95f, 0.95f};   // cyan
constexpr Rgb kSeabedColour{0.58f, 0.49f, 0.33f};    // sand
constexpr Rgb kFogColour{0.05f, 0.20f, 0.30f};       // water
constexpr Rgb kSkyTop{0.10f, 0.36f, 0.50f};          // background, top of the picture
constexpr Rgb kSkyBottom{0.02f, 0.08f, 0.14f};       // background, bottom

constexpr double kOcclusionMargin_m = 0.8;  // obstacles this close to the line of sight fade
constexpr double kNear_m = 0.1;
constexpr double kFar_m = 400.0;
constexpr double kCurrentArrowScale_s = 5.0;  // arrow length [m] per [m/s] of current
constexpr double kCurrentArrowAbove_m = 2.0;  // drawn this far above the object [m]

void Colour(const Rgb& c, float alpha = 1.0f) { glColor4f(c.r, c.g, c.b, alpha); }

Rgb Mix(const Rgb& a, const Rgb& b, float s) {
  return {a.r + s * (b.r - a.r), a.g + s * (b.g - a.g), a.b + s * (b.b - a.b)};
}

void MultMatrix(const Eigen::Matrix4d& m) { glMultMatrixd(m.data()); }
}  // namespace

struct SceneRenderer::Impl {
  SceneSpec scene;
  GridSpec grid;
  int width = 0, height = 0;
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;  // RGBA, top row first (OSMESA_Y_UP off): until the first Draw
  int msaa = 0;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  // Display lists.
  GLuint list_cube = 0, list_cube_edges = 0, list_sphere = 0, list_sphere_coarse = 0,
         list_cylinder = 0, list_cone = 0, list_disc = 0, list_grid = 0, list_world = 0;
  GLuint grid_texture = 0;
  GLuint grid_program = 0;  // 0: the grid is textured
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d proj = Eigen::Matrix4d::Identity();
  std::string renderer_name;

  void SetUpMultisampling(int requested);
  void CompileWorld(const VoxelWorld* voxels);
  void DrawGrid(bool filled) const;
  void DrawShadow(const Eigen::Vector3d& p, double radius) const;
  void DrawObstacles(const CameraPose& cam, bool in_the_way_pass) const;
  void DrawBackground() const;
  void WriteFarDepth(int row_lo, int row_hi) const;
  bool SeabedCoveredRows(int* lo, int* hi) const;
  void DrawBox(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, const Eigen::Vector3d& size,
               const Rgb& colour, bool edges) const;
  void DrawSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) const;
  void DrawSphere(const Eigen::Vector3d& c, double r, bool coarse) const;
  void DrawArrow(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double r) const;
  void DrawVehicle(const VehicleSample& v, const Rgb& colour) const;
  // The steps of SceneRenderer::Draw, in its order.
  void SetUpCamera(const CameraPose& camera);
  void DrawShadows(const TruthSample& s) const;
  void DrawObjectAndTrail(const TruthSample& s, const std::vector<Eigen::Vector3d>& trail_W) const;
  void DrawVehiclesAndCurrent(const TruthSample& s) const;
  void DrawGoal() const;
  void ResolveMultisampling() const;
};

void SceneRenderer::Impl::SetUpMultisampling(int requested) {
  if (requested <= 1) return;
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  const int samples = std::min(requested, static_cast<int>(max_samples));
  if (samples <= 1) return;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenRenderbuffers(1, &color_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
  glGenRenderbuffers(1, &depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &color_rb);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteFramebuffers(1, &fbo);
    fbo = color_rb = depth_rb = 0;
    return;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  msaa = samples;
}

// The grid plane: the seabed (opaque, sand, lit) or a reference grid (lines only, blended),
// textured with grid lines every 1 m, brighter every 5 m. A mipmapped texture rather than GL
// lines: far lines fade into the plane instead of aliasing (which also keeps the video small
// and the encoder fast), and llvmpipe draws long multisampled lines slowly. The plane lies 2 cm
// above the seabed depth so that it covers the top of an OctoMap's seabed slab.
void SceneRenderer::Impl::DrawGrid(bool filled) const {
  const double z = grid.depth_m - 0.02;
  const double x0 = std::floor(grid.min_xy.x()), x1 = std::ceil(grid.max_xy.x());
  const double y0 = std::floor(grid.min_xy.y()), y1 = std::ceil(grid.max_xy.y());
  // Tessellation: for the texture, 2 m cells (its fog is per vertex, interpolated, and would
  // be wrong on cells clipped at the near plane); the shader takes its fog distance per pixel
  // (gl_FragCoord.w) and the light is the same over the plane (directional lights, one
  // normal, no local viewer), so one quad gives the same picture with far less setup and
  // binning in llvmpipe.
  const double kCell_m = grid_program != 0 ? std::max(x1 - x0, y1 - y0) : 2.0;
  if (grid_program == 0) {
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, grid_texture);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  }
  if (filled) {
    Colour(kSeabedColour);
  } else {
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    Colour(Mix(kFogColour, Rgb{1, 1, 1}, 0.6f));
  }
  glNormal3d(0, 0, -1);  // facing up (towards the surface)
  // One colour over the plane (directional lights, one normal, no local viewer: the same lit
  // colour at every vertex), so flat shading gives the same picture, and llvmpipe need not
  // interpolate the colour at every pixel.
  glShadeModel(GL_FLAT);
  for (double x = x0; x < x1; x += kCell_m) {
    const double xn = std::min(x + kCell_m, x1);
    glBegin(GL_QUAD_STRIP);
    for (double y = y0;; y = std::min(y + kCell_m, y1)) {  // counter-clockwise from above
      glTexCoord2d(xn / kGridRepeat_m, y / kGridRepeat_m);
      glVertex3d(xn, y, z);
      glTexCoord2d(x / kGridRepeat_m, y / kGridRepeat_m);
      glVertex3d(x, y, z);
      if (y >= y1) break;
    }
    glEnd();
  }
  glShadeModel(GL_SMOOTH);
  if (!filled) {
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
  }
  glDisable(GL_TEXTURE_2D);
}

// The configured spheres and boxes: opaque (pass 0), or only those between the camera and its
// target, translucent, so that they never hide the team (pass 1).
void SceneRenderer::Impl::DrawObstacles(const CameraPose& cam, bool in_the_way_pass) const {
  auto in_the_way = [&](const Eigen::Vector3d& c, double r) {
    const Eigen::Vector3d d = cam.target_W - cam.eye_W;
    const double len2 = d.squaredNorm();
    const double s = len2 > 0 ? std::clamp((c - cam.eye_W).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (cam.eye_W + s * d - c).norm() < r + kOcclusionMargin_m;
  };
  if (in_the_way_pass) {
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
  }
  const float alpha = in_the_way_pass ? 0.28f : 1.0f;
  for (const SphereObstacle& o : scene.spheres) {
    if (in_the_way(o.center_W, o.radius_m) != in_the_way_pass) continue;
    Colour(kObstacleColour, alpha);
    DrawSphere(o.center_W, o.radius_m, false);
  }
  for (const BoxObstacle& b : scene.boxes) {
    if (in_the_way(b.center_W, 0.5 * b.size_m.norm()) != in_the_way_pass) continue;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(b.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
    glPushMatrix();
    MultMatrix(PoseScaled(b.center_W, R, b.size_m));
    Colour(kObstacleColour, alpha);
    glCallList(list_cube);
    glPopMatrix();
  }
  if (in_the_way_pass) {
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
}

// A soft shadow straight below a body on the grid plane, so that depth reads from any view.
void SceneRenderer::Impl::DrawShadow(const Eigen::Vector3d& p, double radius) const {
  if (!grid.enabled || !p.allFinite() || p.z() >= grid.depth_m) return;
  glPushMatrix();
  glTranslated(p.x(), p.y(), grid.depth_m - 0.03);
  glScaled(radius, radius, 1.0);
  glCallList(list_disc);
  glPopMatrix();
}

void SceneRenderer::Impl::CompileWorld(const VoxelWorld* voxels) {
  if (grid.enabled) {  // its own list: it is drawn with grid_program bound
    list_grid = glGenLists(1);
    glNewList(list_grid, GL_COMPILE);
    DrawGrid(grid.is_seabed);
    glEndList();
  }
  list_world = glGenLists(1);
  glNewList(list_world, GL_COMPILE);
  // Configured obstacles are drawn per frame (DrawObstacles: see-through when in the way).
  // Their shadows on the grid plane.
  if (grid.enabled) {
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    for (const SphereObstacle& s : scene.spheres) DrawShadow(s.center_W, 1.2 * s.radius_m);
    for (const BoxObstacle& b : scene.boxes) DrawShadow(b.center_W, 0.6 * b.size_m.head<2>().norm());
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
  }
  // OctoMap leaves, shaded from shallow (obstacle red) to deep (sand).
  if (voxels != nullptr && !voxels->cubes.empty()) {
    const float zmin = static_cast<float>(voxels->min_W.z());
    const float zmax = static_cast<float>(voxels->max_W.z());
    const float span = std::max(zmax - zmin, 1e-3f);
    glBegin(GL_QUADS);
    for (const VoxelCube& c : voxels->cubes) {
      const float s = std::clamp((c.center_W.z() - zmin) / span, 0.0f, 1.0f);
      Colour(Mix(kObstacleColour, kSeabedColour, s));
      EmitCubeFaces(c.center_W, c.size_m, c.visible_faces);
    }
    glEnd();
  }
  glEndList();
}

// The window rows (0 = bottom) [lo, hi) that the opaque seabed covers from edge to edge with a
// margin of a pixel in both directions (so the rasteriser certainly covers every pixel of
// them): the seabed plane clipped at the near and far planes, projected, and intersected
// with horizontal lines (a convex polygon: the covered rows are one interval). False if none.
bool SceneRenderer::Impl::SeabedCoveredRows(int* lo, int* hi) const {
  if (!grid.enabled || !grid.is_seabed || list_grid == 0) return false;
  const double z = grid.depth_m - 0.02;  // as DrawGrid
  const double x0 = std::floor(grid.min_xy.x()), x1 = std::ceil(grid.max_xy.x());
  const double y0 = std::floor(grid.min_xy.y()), y1 = std::ceil(grid.max_xy.y());
  std::vector<Eigen::Vector4d> poly;
  for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}) {
    poly.push_back(view * Eigen::Vector4d(x, y, z, 1.0));
  }
  // Sutherland-Hodgman against -z_eye >= near and -z_eye <= far (eye space, w = 1).
  const auto clip = [&poly](double sign, double limit) {  // keep sign * (-z) >= sign * limit
    std::vector<Eigen::Vector4d> out;
    for (size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector4d& a = poly[i];
      const Eigen::Vector4d& b = poly[(i + 1) % poly.size()];
      const double da = sign * (-a.z() - limit), db = sign * (-b.z() - limit);
      if (da >= 0) out.push_back(a);
      if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
    poly = out;
  };
  clip(1.0, kNear_m);
  clip(-1.0, kFar_m);
  if (poly.size() < 3) return false;
  std::vector<Eigen::Vector2d> px;
  for (const Eigen::Vector4d& e : poly) {
    const Eigen::Vector4d c = proj * e;
    px.emplace_back((0.5 * c.x() / c.w() + 0.5) * width, (0.5 * c.y() / c.w() + 0.5) * height);
  }
  // Does the polygon contain the whole line at height v, from x = -1 to width + 1?
  const auto line_covered = [&px, this](double v) {
    double xl = 1e300, xr = -1e300;
    for (size_t i = 0; i < px.size(); ++i) {
      const Eigen::Vector2d& a = px[i];
      const Eigen::Vector2d& b = px[(i + 1) % px.size()];
      if ((a.y() <= v) == (b.y() <= v)) continue;  // the edge does not cross the line
      const double x = a.x() + (b.x() - a.x()) * (v - a.y()) / (b.y() - a.y());
      xl = std::min(xl, x);
      xr = std::max(xr, x);
    }
    return xl <= -1.0 && xr >= width + 1.0;
  };
  // Row r (pixel centres at r + 0.5) counts when the lines 1 px below and above its centre are
  // covered (convexity: so is every line between them).
  int first = -1, last = -1;
  for (int r = 0; r < height; ++r) {
    if (line_covered(r - 0.5) && line_covered(r + 1.5)) {
      if (first < 0) first = r;
      last = r;
    }
  }
  if (first < 0) return false;
  *lo = first;
  *hi = last + 1;
  return true;
}

void SceneRenderer::Impl::DrawBackground() const {
  // A gradient quad on the far plane (depth 1: only where the depth buffer is still clear);
  // then the camera's matrices again. Rows the seabed covers from edge to edge are left out
  // (scissor): the depth test would reject all of their pixels anyway, but costs llvmpipe
  // about a millisecond per 720p frame over the whole picture.
  int covered_lo = 0, covered_hi = 0;
  bool scissor = false;
  if (SeabedCoveredRows(&covered_lo, &covered_hi)) {
    if (covered_lo == 0 && covered_hi >= height) return;  // nothing to draw
    if (covered_lo == 0 || covered_hi >= height) {  // a band at the top or at the bottom
      scissor = true;
      glEnable(GL_SCISSOR_TEST);
      if (covered_lo == 0) {
        glScissor(0, covered_hi, width, height - covered_hi);
      } else {
        glScissor(0, 0, width, covered_lo);
      }
    }
  }
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDepthRange(1.0, 1.0);
  glDepthMask(GL_FALSE);
  glDisable(GL_LIGHTING);
  glDisable(GL_FOG);
  glBegin(GL_QUADS);
  Colour(kSkyBottom);
  glVertex2d(-1, -1);
  glVertex2d(1, -1);
  Colour(kSkyTop);
  glVertex2d(1, 1);
  glVertex2d(-1, 1);
  glEnd();
  glDepthRange(0.0, 1.0);
  glDepthMask(GL_TRUE);
  if (scissor) glDisable(GL_SCISSOR_TEST);
  glEnable(GL_LIGHTING);
  glEnable(GL_FOG);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(proj.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(view.data());
}

// The far plane's depth (1) into the window rows [row_lo, row_hi) (0 = bottom), colour left
// alone: what a depth clear would leave there. Then the camera's matrices again.
void SceneRenderer::Impl::WriteFarDepth(int row_lo, int row_hi) const {
  if (row_hi <= row_lo) return;
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, row_lo, width, row_hi - row_lo);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glDepthFunc(GL_ALWAYS);
  glDepthRange(1.0, 1.0);
  glDisable(GL_LIGHTING);
  glDisable(GL_FOG);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glBegin(GL_QUADS);
  glVertex2d(-1, -1);
  glVertex2d(1, -1);
  glVertex2d(1, 1);
  glVertex2d(-1, 1);
  glEnd();
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(proj.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(view.data());
  glEnable(GL_FOG);
  glEnable(GL_LIGHTING);
  glDepthRange(0.0, 1.0);
  glDepthFunc(GL_LEQUAL);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDisable(GL_SCISSOR_TEST);
}

void SceneRenderer::Impl::DrawBox(const Eigen::Vector3d& p, const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& size, const Rgb& colour,
                                  bool edges) const {
  glPushMatrix();
  MultMatrix(PoseScaled(p, R, size));
  Colour(colour);
  glCallList(list_cube);
  if (edges) {
    glDisable(GL_LIGHTING);
    Colour(Mix(colour, Rgb{0, 0, 0}, 0.6f));
    glCallList(list_cube_edges);
    glEnable(GL_LIGHTING);
  }
  glPopMatrix();
}

void SceneRenderer::Impl::DrawSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      double r) const {
  glPushMatrix();
  MultMatrix(SegmentFrame(a, b, r));
  glCallList(list_cylinder);
  glPopMatrix();
}

void SceneRenderer::Impl::DrawSphere(const Eigen::Vector3d& c, double r, bool coarse) const {
  glPushMatrix();
  glTranslated(c.x(), c.y(), c.z());
  glScaled(r, r, r);
  glCallList(coarse ? list_sphere_coarse : list_sphere);
  glPopMatrix();
}

void SceneRenderer::Impl::DrawArrow(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                    double r) const {
  const Eigen::Vector3d d = to - from;
  const double len = d.norm();
  if (len < 1e-6) return;
  const double head = std::min(0.35 * len, 6.0 * r);
  const Eigen::Vector3d neck = to - head * d / len;
  DrawSegment(from, neck, r);
  glPushMatrix();
  MultMatrix(SegmentFrame(neck, to, 2.5 * r));
  glCallList(list_cone);
  glPopMatrix();
}

void SceneRenderer::Impl::DrawVehicle(const VehicleSample& v, const Rgb& colour) const {
  if (!v.p_WB.allFinite() || !v.rpy_WB.allFinite() || !v.q_m.allFinite()) return;
  const Eigen::Matrix3d R_WB = math::RotationFromRpy(v.rpy_WB);
  const Eigen::Vector3d& hull = scene.HullSize(v.name);
  DrawBox(v.p_WB, R_WB, hull, colour, true);
  // The front: a dome at the bow, so that the heading reads at a glance.
  Colour(kDomeColour);
  const double dome_r = 0.22 * hull.z() + 0.02;
  DrawSphere(v.p_WB + R_WB * Eigen::Vector3d(0.5 * hull.x(), 0.0, 0.0), dome_r,
             true);
  // The arm through the DH frames: mount (frame 0), frames 1..m, end effector (SIM_TRUTH's
  // joint row may be longer, padded for a team with larger arms; missing entries are 0).
  const int m = scene.arm.num_joints();
  math::UvmsVector q = math::UvmsVector::Zero(6 + m);
  q.segment<3>(0) = v.p_WB;
  q.segment<3>(3) = v.rpy_WB;
  for (int j = 0; j < m && j < v.q_m.size(); ++j) q(6 + j) = v.q_m(j);
  math::UvmsFrames frames;
  try {
    frames = math::ForwardKinematicsAllFrames(scene.arm, q);
  } catch (const std::invalid_argument&) {
    return;
  }
  const double r = std::max(scene.arm_link_radius_m, 0.015);
  Colour(kArmColour);
  // A strut from the bow of the hull to the arm base (frame 0), then the links.
  const Eigen::Vector3d p_BM = scene.arm.X_BM.translation();
  const Eigen::Vector3d half = 0.5 * hull;
  const Eigen::Vector3d p_B_strut(std::clamp(p_BM.x(), -half.x(), half.x()) - 0.03,
                                  std::clamp(p_BM.y(), -half.y(), half.y()),
                                  std::clamp(p_BM.z(), -half.z(), half.z()));
  std::vector<Eigen::Vector3d> pts;
  pts.push_back(v.p_WB + R_WB * p_B_strut);
  for (const auto& X : frames.X_Wk) pts.push_back(X.translation());
  pts.push_back(frames.X_WE.translation());
  for (size_t i = 0; i + 1 < pts.size(); ++i) DrawSegment(pts[i], pts[i + 1], r);
  for (size_t i = 1; i < pts.size(); ++i) DrawSphere(pts[i], 1.35 * r, true);
}

SceneRenderer::SceneRenderer(const SceneSpec& scene, const VoxelWorld* voxels,
                             const GridSpec& grid, int width, int height, int msaa_samples)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = scene;
  m.grid = grid;
  m.width = width;
  m.height = height;
  m.ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (m.ctx == nullptr) {
    throw std::runtime_error("OSMesaCreateContextExt failed (is libosmesa6 installed? run "
                             "scripts/install_deps.sh)");
  }
  m.buffer.assign(static_cast<size_t>(width) * static_cast<size_t>(height) * 4u, 0);
  if (!OSMesaMakeCurrent(m.ctx, m.buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(m.ctx);
    m.ctx = nullptr;
    throw std::runtime_error("OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" +
                             std::to_string(height) + " buffer");
  }
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* ver = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  // Rows top first, as OpenCV and the encoder want them: OSMesa's copy into the caller's buffer
  // (at glFinish) then needs no flip of ours.
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  m.renderer_name = std::string(r ? r : "?") + ", OpenGL " + (ver ? ver : "?");
  m.SetUpMultisampling(msaa_samples);

  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_NORMALIZE);
  glEnable(GL_LIGHTING);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat ambient[] = {0.30f, 0.33f, 0.36f, 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  const GLfloat key_diffuse[] = {0.80f, 0.80f, 0.78f, 1.0f};
  const GLfloat fill_diffuse[] = {0.25f, 0.30f, 0.35f, 1.0f};
  const GLfloat specular[] = {0.25f, 0.25f, 0.25f, 1.0f};
  const GLfloat zero[] = {0.0f, 0.0f, 0.0f, 1.0f};
  glEnable(GL_LIGHT0);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, specular);
  glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
  glEnable(GL_LIGHT1);
  glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
  glLightfv(GL_LIGHT1, GL_SPECULAR, zero);
  glLightfv(GL_LIGHT1, GL_AMBIENT, zero);
  const GLfloat mat_specular[] = {0.3f, 0.3f, 0.3f, 1.0f};
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, mat_specular);
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 24.0f);
  glEnable(GL_FOG);
  glFogi(GL_FOG_MODE, GL_LINEAR);
  const GLfloat fog[] = {kFogColour.r, kFogColour.g, kFogColour.b, 1.0f};
  glFogfv(GL_FOG_COLOR, fog);
  glEnable(GL_LINE_SMOOTH);
  glHint(GL_LINE_SMOOTH_HINT, GL_NICEST);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  m.list_cube = glGenLists(1);
  glNewList(m.list_cube, GL_COMPILE);
  CompileUnitCube();
  glEndList();
  m.list_cube_edges = glGenLists(1);
  glNewList(m.list_cube_edges, GL_COMPILE);
  CompileUnitCubeEdges();
  glEndList();
  m.list_sphere = glGenLists(1);
  glNewList(m.list_sphere, GL_COMPILE);
  CompileUnitSphere(40, 24);
  glEndList();
  m.list_sphere_coarse = glGenLists(1);
  glNewList(m.list_sphere_coarse, GL_COMPILE);
  CompileUnitSphere(14, 8);
  glEndList();
  m.list_cylinder = glGenLists(1);
  glNewList(m.list_cylinder, GL_COMPILE);
  CompileUnitCylinder(12);
  glEndList();
  m.list_cone = glGenLists(1);
  glNewList(m.list_cone, GL_COMPILE);
  CompileUnitCone(16);
  glEndList();
  m.grid_program = MakeGridProgram(m.grid.is_seabed);
  if (m.grid_program == 0) m.grid_texture = MakeGridTexture();
  m.list_disc = glGenLists(1);
  glNewList(m.list_disc, GL_COMPILE);
  CompileUnitDisc(24);
  glEndList();
  m.CompileWorld(voxels);
}

SceneRenderer::~SceneRenderer() {
  if (impl_ && impl_->ctx != nullptr) {
    // The last frame's buffer belongs to the caller (and may be gone): OSMesa copies into its
    // buffer only at glFinish/glFlush after drawing, but point it at our own before the
    // context goes, in case its teardown flushes.
    OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, impl_->width, impl_->height);
    if (impl_->fbo != 0) {
      glDeleteRenderbuffers(1, &impl_->color_rb);
      glDeleteRenderbuffers(1, &impl_->depth_rb);
      glDeleteFramebuffers(1, &impl_->fbo);
    }
    OSMesaDestroyContext(impl_->ctx);
  }
}

// Projection and view of the camera, the fog for its distance, the lights.
void SceneRenderer::Impl::SetUpCamera(const CameraPose& camera) {
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  proj = Perspective(camera.fov_y_deg, aspect, kNear_m, kFar_m);
  view = LookAt(camera.eye_W, camera.target_W, camera.up_W);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(proj.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(view.data());
  // Water: fog that leaves the subject clear and fades what lies far beyond it.
  const double dist = (camera.target_W - camera.eye_W).norm();
  glFogf(GL_FOG_START, static_cast<GLfloat>(0.5 * dist));
  glFogf(GL_FOG_END, static_cast<GLfloat>(2.5 * dist + 40.0));
  // Lights in W, from the surface: a key light and a weak fill from the other side.
  const GLfloat key_dir[] = {-0.35f, -0.25f, -1.0f, 0.0f};  // towards the light (up = -z)
  const GLfloat fill_dir[] = {0.5f, 0.6f, -0.2f, 0.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, key_dir);
  glLightfv(GL_LIGHT1, GL_POSITION, fill_dir);
}

void SceneRenderer::Impl::DrawShadows(const TruthSample& s) const {
  // Shadows below the object and the vehicles, and a plumb line from the object.
  if (grid.enabled) {
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    if (s.has_object) {
      DrawShadow(s.p_WO, 0.6 * std::max(scene.object_size_m.x(), scene.object_size_m.y()));
    }
    for (const VehicleSample& v : s.vehicles) {
      DrawShadow(v.p_WB, 0.6 * std::max(scene.HullSize(v.name).x(), scene.HullSize(v.name).y()));
    }
    if (s.has_object && s.p_WO.allFinite() && s.p_WO.z() < grid.depth_m) {
      glColor4f(0.85f, 0.95f, 1.0f, 0.35f);
      glBegin(GL_LINES);
      glVertex3d(s.p_WO.x(), s.p_WO.y(), s.p_WO.z());
      glVertex3d(s.p_WO.x(), s.p_WO.y(), grid.depth_m - 0.03);
      glEnd();
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
  }
}

void SceneRenderer::Impl::DrawObjectAndTrail(const TruthSample& s,
                                             const std::vector<Eigen::Vector3d>& trail_W) const {
  // Object and its trail.
  if (s.has_object && s.p_WO.allFinite() && s.rpy_WO.allFinite()) {
    DrawBox(s.p_WO, math::RotationFromRpy(s.rpy_WO), scene.object_size_m, kObjectColour,
              true);
  }
  glDisable(GL_LIGHTING);
  if (trail_W.size() >= 2) {
    glLineWidth(2.0f);
    Colour(kTrailColour);
    glBegin(GL_LINE_STRIP);
    for (const Eigen::Vector3d& p : trail_W) glVertex3d(p.x(), p.y(), p.z());
    glEnd();
    glLineWidth(1.0f);
  }
  glEnable(GL_LIGHTING);
}

// Vehicles, then the water current.
void SceneRenderer::Impl::DrawVehiclesAndCurrent(const TruthSample& s) const {
  // Vehicles.
  const size_t leader = LeaderIndex(s, scene.leader_name);
  for (size_t i = 0; i < s.vehicles.size(); ++i) {
    DrawVehicle(s.vehicles[i], i == leader ? kLeaderColour : kFollowerColour);
  }

  // Water current: an arrow above the object (or above the team without an object).
  Eigen::Vector3d anchor = s.p_WO;
  if (!s.has_object && !s.vehicles.empty()) anchor = s.vehicles[leader].p_WB;
  if (anchor.allFinite() && s.v_current_W.allFinite() && s.v_current_W.norm() > 1e-3) {
    const Eigen::Vector3d from = anchor - kCurrentArrowAbove_m * Eigen::Vector3d::UnitZ();
    Colour(kCurrentColour);
    DrawArrow(from, from + kCurrentArrowScale_s * s.v_current_W, 0.035);
  }
}

// The goal: a wireframe box and a translucent fill.
void SceneRenderer::Impl::DrawGoal() const {
  if (scene.goal_position_W) {
    const Eigen::Matrix3d R = math::RotationFromRpy(scene.goal_rpy);
    glPushMatrix();
    MultMatrix(PoseScaled(*scene.goal_position_W, R, scene.object_size_m));
    glDisable(GL_LIGHTING);
    glLineWidth(2.0f);
    Colour(kGoalColour);
    glCallList(list_cube_edges);
    glLineWidth(1.0f);
    glEnable(GL_BLEND);
    glDepthMask(GL_FALSE);
    glDisable(GL_CULL_FACE);
    Colour(kGoalColour, 0.22f);
    glCallList(list_cube);
    glEnable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
    glPopMatrix();
  }
}

// The multisampled FBO resolved into the OSMesa buffer.
void SceneRenderer::Impl::ResolveMultisampling() const {
  if (fbo != 0) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
}

void SceneRenderer::Draw(const TruthSample& s, const std::vector<Eigen::Vector3d>& trail_W,
                         const CameraPose& camera, cv::Mat* rgba) {
  Impl& m = *impl_;
  // The caller's buffer becomes OSMesa's: glFinish copies the colour buffer into it (rows top
  // first). The same context, size and formats: OSMesa keeps its render target and GL state.
  if (rgba->rows != m.height || rgba->cols != m.width || rgba->type() != CV_8UC4 ||
      !rgba->isContinuous()) {
    rgba->create(m.height, m.width, CV_8UC4);
  }
  if (!OSMesaMakeCurrent(m.ctx, rgba->data, GL_UNSIGNED_BYTE, m.width, m.height)) {
    throw std::runtime_error("OSMesaMakeCurrent failed for the frame's buffer");
  }
  if (m.fbo != 0) glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  m.SetUpCamera(camera);
  // No colour clear over an opaque seabed: every pixel is then the seabed's or, where the
  // depth buffer still holds the far plane, the background's (drawn after the opaque bodies;
  // what blends before it there is overwritten). The reference grid is blended over the clear
  // colour; MSAA is left as it was.
  const bool opaque_seabed = m.grid.enabled && m.grid.is_seabed && m.list_grid != 0 && m.fbo == 0;
  // No depth clear either when the seabed covers whole rows: the far plane's depth is written
  // only in the other rows (a depth-only quad), and the seabed, the first thing drawn, writes
  // its own depth without the test (which a cleared buffer would pass everywhere). The depth
  // buffer is then what a clear and the seabed would leave, at a fraction of the 3.7 MB fill.
  int covered_lo = 0, covered_hi = 0;
  const bool seabed_first = opaque_seabed && m.SeabedCoveredRows(&covered_lo, &covered_hi);
  if (seabed_first) {
    m.WriteFarDepth(0, covered_lo);
    m.WriteFarDepth(covered_hi, m.height);
    glDepthFunc(GL_ALWAYS);
  } else {
    // Depth and stencil together: llvmpipe then fills the Z24S8 buffer with plain stores (a
    // depth-only clear is a read-modify-write of every pixel keeping the stencil bits).
    glClearColor(kFogColour.r, kFogColour.g, kFogColour.b, 1.0f);
    glClear((opaque_seabed ? 0 : GL_COLOR_BUFFER_BIT) | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  }

  if (m.list_grid != 0) {
    if (m.grid_program != 0) glUseProgram(m.grid_program);
    glCallList(m.list_grid);
    if (m.grid_program != 0) glUseProgram(0);
  }
  if (seabed_first) glDepthFunc(GL_LEQUAL);
  glCallList(m.list_world);
  m.DrawObstacles(camera, false);
  m.DrawShadows(s);
  m.DrawObjectAndTrail(s, trail_W);
  m.DrawVehiclesAndCurrent(s);

  // The background where nothing opaque was drawn (last, so that covered pixels cost nothing).
  m.DrawBackground();

  // Translucent last: obstacles in the line of sight, then the goal.
  m.DrawObstacles(camera, true);
  m.DrawGoal();
  m.ResolveMultisampling();
  glFinish();
}

std::optional<cv::Point2f> SceneRenderer::Project(const Eigen::Vector3d& p_W) const {
  const Impl& m = *impl_;
  const Eigen::Vector4d clip = m.proj * m.view * p_W.homogeneous();
  if (!(clip.w() > 1e-6)) return std::nullopt;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  if (std::abs(ndc.x()) > 1.0 || std::abs(ndc.y()) > 1.0) return std::nullopt;
  return cv::Point2f(static_cast<float>((0.5 * ndc.x() + 0.5) * m.width),
                     static_cast<float>((0.5 - 0.5 * ndc.y()) * m.height));
}

int SceneRenderer::width() const { return impl_->width; }
int SceneRenderer::height() const { return impl_->height; }
int SceneRenderer::msaa_samples() const { return impl_->msaa; }
std::string SceneRenderer::gl_renderer() const { return impl_->renderer_name; }

}  // namespace uvms::tools::render
