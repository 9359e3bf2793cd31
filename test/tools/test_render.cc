// uvms_render: the scene model (render_scene.h: config, OctoMap leaves, interpolation, cameras)
// and the edge smoothing (render_video.h) as libraries, and the real binary end to end: a
// synthetic log of two vehicles written with lcm::LogFile -> a 320x180 MP4 of 10 frames, read
// back with cv::VideoCapture; the same log twice gives the same bytes; bad inputs exit 2;
// --live renders what arrives over UDP multicast and stops on its idle timeout.
//
// LCM port (README: one per test): 17730 (--live).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <octomap/OcTree.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "render_scene.h"
#include "render_video.h"
#include "uvms/common/constants.h"
#include "uvms/truth_t.hpp"

#ifndef UVMS_RENDER_PATH
#error "UVMS_RENDER_PATH (the uvms_render binary) must be defined by CMake"
#endif
#ifndef UVMS_SOURCE_DIR
#error "UVMS_SOURCE_DIR (the repository root) must be defined by CMake"
#endif

namespace uvms::tools::render {
namespace {

namespace fs = std::filesystem;

using ::uvms::math::kPi;

// $UVMS_RENDER overrides the binary built with the tests.
std::string RenderPath() {
  const char* env = std::getenv("UVMS_RENDER");
  return env != nullptr && *env != '\0' ? env : UVMS_RENDER_PATH;
}

std::string Scratch(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("uvms_render_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

struct RunResult {
  int code = -1;
  std::string err;
};

RunResult RunRender(const std::string& args, const std::string& scratch) {
  const std::string e = scratch + "/render.stderr";
  const std::string cmd = Quote(RenderPath()) + " " + args + " >" + Quote(scratch + "/render.stdout") +
                          " 2>" + Quote(e);
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = ReadFile(e);
  return r;
}

// A truth sample of two vehicles carrying an object north at 0.5 m/s, at time t [s].
uvms::truth_t MakeTruth(double t) {
  uvms::truth_t m{};
  m.utime = static_cast<int64_t>(std::llround(t * 1e6));
  m.tick = static_cast<int64_t>(std::llround(t * 10));
  m.has_object = 1;
  const double x = 0.5 * t;
  m.object_position[0] = x;
  m.object_position[1] = 0.0;
  m.object_position[2] = 10.0;
  m.object_rpy[2] = 0.1 * t;
  m.object_velocity[0] = 0.5;
  m.num_vehicles = 2;
  m.num_joints = 4;
  m.vehicle_name = {"UVMS0", "UVMS1"};
  m.vehicle_position = {{x + 1.0, 0.0, 9.9}, {x - 1.0, 0.0, 9.9}};
  m.vehicle_rpy = {{0.0, 0.0, kPi}, {0.0, 0.0, 0.0}};
  m.vehicle_velocity = {{0.5, 0.0, 0.0}, {0.5, 0.0, 0.0}};
  m.joint_position = {{0.0, 2.5, 1.5, 0.0}, {0.0, 2.5, 1.5, 0.0}};
  m.num_thrusters = 8;
  m.thrust = {std::vector<double>(8, 0.0), std::vector<double>(8, 0.0)};
  m.current_velocity[0] = 0.3 * std::sin(kPi * t / 15.0);
  m.current_velocity[1] = 0.3 * std::cos(kPi * t / 15.0);
  m.min_clearance = 3.0 - 0.1 * t;
  m.vehicle_clearance = {3.0, 3.2};
  m.object_clearance = 3.1;
  m.collision_count = 0;
  return m;
}

void WriteEvent(lcm::LogFile* log, const std::string& channel, const std::vector<uint8_t>& data,
                int64_t utime) {
  lcm::LogEvent ev{};
  ev.eventnum = 0;
  ev.timestamp = utime;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(data.size());
  ev.data = const_cast<uint8_t*>(data.data());
  ASSERT_EQ(log->writeEvent(&ev), 0);
}

std::vector<uint8_t> Encode(const uvms::truth_t& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_GT(m.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  return buf;
}

// A log of `n` truth samples at 30 Hz from t = 0, with a few other events in between.
void WriteTruthLog(const std::string& path, int n) {
  lcm::LogFile log(path, "w");
  ASSERT_TRUE(log.good());
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    WriteEvent(&log, "SIM_TRUTH", Encode(MakeTruth(t)), static_cast<int64_t>(t * 1e6));
    if (i % 3 == 0) WriteEvent(&log, "UVMS0_CTRL", {1, 2, 3, 4}, static_cast<int64_t>(t * 1e6));
  }
}

struct VideoStats {
  int frames = 0;
  int width = 0, height = 0;
  double reported_frames = 0;
  std::vector<double> stddev;      // of each frame's grey levels
  std::vector<int> yellow_pixels;  // object-coloured pixels above the legend
  cv::Mat first, last;
};

VideoStats ReadVideo(const std::string& path) {
  VideoStats s;
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) return s;
  s.reported_frames = cap.get(cv::CAP_PROP_FRAME_COUNT);
  cv::Mat f;
  while (cap.read(f)) {
    ++s.frames;
    s.width = f.cols;
    s.height = f.rows;
    cv::Mat grey;
    cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, sd;
    cv::meanStdDev(grey, mean, sd);
    s.stddev.push_back(sd[0]);
    cv::Mat mask;
    cv::inRange(f(cv::Rect(0, 0, f.cols, f.rows * 8 / 10)), cv::Scalar(0, 110, 140),
                cv::Scalar(110, 255, 255), mask);  // BGR: the object's yellow, lit or shaded
    s.yellow_pixels.push_back(cv::countNonZero(mask));
    if (s.first.empty()) s.first = f.clone();
    s.last = f.clone();
  }
  return s;
}

// ---- the scene model ----------------------------------------------------------------------

// A dark half-plane below the line y = y0 + slope * x on a light background, each pixel's
// coverage computed on a 16 x 16 grid of sub-samples (the anti-aliased truth) or at its centre
// only (the aliased staircase that rasterising without multisampling gives).
cv::Mat HalfPlane(int w, int h, double slope, bool antialiased) {
  cv::Mat img(h, w, CV_8UC4);
  const int n = antialiased ? 16 : 1;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int inside = 0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const double px = x + (i + 0.5) / n, py = y + (j + 0.5) / n;
          if (py > 0.5 * h + slope * (px - 0.5 * w)) ++inside;
        }
      }
      const double c = static_cast<double>(inside) / (n * n);
      const auto v = static_cast<uint8_t>(std::lround(220.0 - 180.0 * c));
      img.at<cv::Vec4b>(y, x) = cv::Vec4b(v, v, v, 255);
    }
  }
  return img;
}

// Sum of |a - b| over the red channel [grey levels].
double L1(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ca, cb;
  cv::extractChannel(a, ca, 0);
  cv::extractChannel(b, cb, 0);
  return cv::norm(ca, cb, cv::NORM_L1);
}

TEST(RenderVideo, SmoothEdgesBringsAStaircaseCloserToTheAntialiasedEdge) {
  for (const double slope : {0.125, -0.3, 3.0}) {  // near-horizontal, diagonal, near-vertical
    const cv::Mat truth = HalfPlane(96, 64, slope, true);
    const cv::Mat aliased = HalfPlane(96, 64, slope, false);
    cv::Mat img = aliased.clone();
    EdgeScratch scratch;
    SmoothEdges(&img, &scratch);
    const double before = L1(aliased, truth), after = L1(img, truth);
    EXPECT_GT(before, 1000.0) << "slope " << slope << ": the staircase should be far off";
    EXPECT_LT(after, 0.7 * before) << "slope " << slope << ": " << before << " -> " << after;
    // Flat areas are left alone: the top left corner, far from the edge, does not change.
    const cv::Rect corner(0, 0, 12, 4);
    EXPECT_EQ(L1(img(corner), aliased(corner)), 0.0) << "slope " << slope;
    cv::Mat again = aliased.clone();
    SmoothEdges(&again, &scratch);
    EXPECT_EQ(L1(again, img), 0.0) << "slope " << slope << ": not deterministic";
  }
}

// The HUD through cached coverage masks is putText's picture up to rounding, also when the
// masks are reused (second frame) and when a label is cut by the frame's edge (except in the
// outermost pixels, where putText's clipping of its anti-aliased strokes loses some coverage
// and the mask does not).
TEST(RenderVideo, CachedHudTextMatchesPutText) {
  cv::Mat base(360, 640, CV_8UC4);
  cv::randu(base, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(base, base, cv::Size(0, 0), 4.0);
  HudInfo hud;
  hud.sim_time_s = 12.3;
  hud.goal_error_m = 1.25;
  hud.min_clearance_m = 0.4;
  hud.collision_count = 2;
  hud.camera = "chase";
  hud.title = "run.lcm";
  hud.leader_name = "UVMS0";
  hud.labels = {{"UVMS0", cv::Point2f(300, 200), true}, {"UVMS1", cv::Point2f(630, 10), false}};
  cv::Mat direct = base.clone();
  DrawHud(hud, &direct, true);
  HudCache cache;
  const cv::Rect inner(2, 2, base.cols - 4, base.rows - 4);
  for (int pass = 0; pass < 2; ++pass) {
    cv::Mat cached = base.clone();
    DrawHud(hud, &cached, true, &cache);
    cv::Mat diff, rgb_diff, changed;
    cv::absdiff(direct(inner), cached(inner), diff);
    cv::cvtColor(diff, rgb_diff, cv::COLOR_RGBA2RGB);
    double worst = 0.0;
    cv::minMaxLoc(rgb_diff.reshape(1), nullptr, &worst);
    EXPECT_LE(worst, 8.0) << "pass " << pass;
    cv::cvtColor(rgb_diff, changed, cv::COLOR_RGB2GRAY);
    EXPECT_LT(cv::countNonZero(changed), 0.01 * static_cast<double>(changed.total())) << "pass " << pass;
  }
  EXPECT_FALSE(cache.masks.empty());
}

TEST(RenderScene, InterpolatesPositionsAndAnglesTheShortWay) {
  TruthSample a, b;
  a.utime = 1000000;
  b.utime = 2000000;
  a.p_WO = Eigen::Vector3d(0, 0, 10);
  b.p_WO = Eigen::Vector3d(2, -4, 12);
  a.rpy_WO = Eigen::Vector3d(0, 0, kPi - 0.1);
  b.rpy_WO = Eigen::Vector3d(0, 0, -kPi + 0.1);  // 0.2 rad apart across +-pi
  VehicleSample va, vb;
  va.name = vb.name = "UVMS0";
  va.q_m = Eigen::Vector4d(0, 1, 2, 3);
  vb.q_m = Eigen::Vector4d(1, 2, 3, 4);
  a.vehicles = {va};
  b.vehicles = {vb};
  a.collision_count = 1;
  b.collision_count = 2;
  const TruthSample m = Interpolate(a, b, 1.5);
  EXPECT_EQ(m.utime, 1500000);
  EXPECT_NEAR((m.p_WO - Eigen::Vector3d(1, -2, 11)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(m.rpy_WO.z()), kPi, 1e-9);  // through pi, not through 0
  EXPECT_NEAR((m.vehicles[0].q_m - Eigen::VectorXd(Eigen::Vector4d(0.5, 1.5, 2.5, 3.5))).norm(), 0.0, 1e-12);
  EXPECT_EQ(m.collision_count, 1);  // counters from the earlier sample
  EXPECT_EQ(Interpolate(a, b, 0.0).utime, a.utime);  // clamped
  EXPECT_EQ(Interpolate(a, b, 9.0).utime, b.utime);
}

TEST(RenderScene, SampleAtClampsAndFollowsTime) {
  std::vector<TruthSample> v(3);
  for (int i = 0; i < 3; ++i) {
    v[i].utime = i * 100000;
    v[i].p_WO = Eigen::Vector3d(i, 0, 0);
  }
  size_t hint = 0;
  EXPECT_DOUBLE_EQ(SampleAt(v, -1.0, &hint).p_WO.x(), 0.0);
  EXPECT_NEAR(SampleAt(v, 0.15, &hint).p_WO.x(), 1.5, 1e-12);
  EXPECT_EQ(hint, 1u);
  EXPECT_DOUBLE_EQ(SampleAt(v, 5.0, &hint).p_WO.x(), 2.0);
  EXPECT_NEAR(SampleAt(v, 0.05, &hint).p_WO.x(), 0.5, 1e-12);  // back in time: hint reset
}

TEST(RenderScene, LeaderByNameElseFirst) {
  TruthSample s;
  s.vehicles.resize(3);
  s.vehicles[0].name = "A";
  s.vehicles[1].name = "B";
  s.vehicles[2].name = "C";
  EXPECT_EQ(LeaderIndex(s, "C"), 2u);
  EXPECT_EQ(LeaderIndex(s, ""), 0u);
  EXPECT_EQ(LeaderIndex(s, "nobody"), 0u);
}

TEST(RenderScene, CameraModes) {
  EXPECT_EQ(ParseCameraMode("orbit"), CameraMode::kOrbit);
  EXPECT_FALSE(ParseCameraMode("side").has_value());
  const Eigen::Vector3d lo(0, -5, 8), hi(20, 5, 12);
  const Eigen::Vector3d p(5, 0, 10), v(0.3, 0, 0);
  // Chase: behind the direction of travel (south of an object heading north) and above it.
  CameraRig chase(CameraMode::kChase, lo, hi, Eigen::Vector3d(20, 0, 10), 16.0 / 9.0);
  const CameraPose c = chase.Update(0.0, p, v);
  EXPECT_LT(c.eye_W.x(), p.x() - 1.0);
  EXPECT_LT(c.eye_W.z(), p.z());  // above = smaller depth
  EXPECT_NEAR((c.up_W + Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);  // screen up = -z
  // Top: straight above, north up on screen.
  CameraRig top(CameraMode::kTop, lo, hi, std::nullopt, 16.0 / 9.0);
  const CameraPose t = top.Update(0.0, p, v);
  EXPECT_NEAR((t.eye_W.head<2>() - p.head<2>()).norm(), 0.0, 1e-12);
  EXPECT_LT(t.eye_W.z(), p.z() - 5.0);
  EXPECT_NEAR((t.up_W - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
  // Orbit: at a constant distance, moving round.
  CameraRig orbit(CameraMode::kOrbit, lo, hi, std::nullopt, 16.0 / 9.0);
  const CameraPose o0 = orbit.Update(0.0, p, v);
  const CameraPose o1 = orbit.Update(10.0, p, v);
  EXPECT_NEAR((o0.eye_W - p).norm(), (o1.eye_W - p).norm(), 1e-9);
  EXPECT_GT((o0.eye_W - o1.eye_W).norm(), 1.0);
  // Fixed: every corner of the region in front of the camera and inside the field of view.
  CameraRig fixed(CameraMode::kFixed, lo, hi, std::nullopt, 16.0 / 9.0);
  const CameraPose f = fixed.Update(0.0, p, v);
  EXPECT_EQ((fixed.Update(30.0, Eigen::Vector3d(19, 0, 10), v).eye_W - f.eye_W).norm(), 0.0);
  const Eigen::Vector3d fwd = (f.target_W - f.eye_W).normalized();
  const Eigen::Vector3d right = fwd.cross(f.up_W).normalized();
  const Eigen::Vector3d up = right.cross(fwd);
  const double ty = std::tan(0.5 * f.fov_y_deg * kPi / 180.0);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                                 (k & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d q = corner - f.eye_W;
    const double z = q.dot(fwd);
    ASSERT_GT(z, 0.0) << "corner " << k;
    EXPECT_LE(std::abs(q.dot(up)) / z, ty * 1.0001) << "corner " << k;
    EXPECT_LE(std::abs(q.dot(right)) / z, ty * 16.0 / 9.0 * 1.0001) << "corner " << k;
  }
  // North (the longer extent) runs to the right.
  EXPECT_GT(right.x(), 0.5);
}

TEST(RenderScene, LoadsThePaperScenario) {
  const SceneSpec s =
      LoadSceneSpec(std::string(UVMS_SOURCE_DIR) + "/config/scenarios/paper_4uvms.yaml");
  EXPECT_TRUE(s.has_config);
  ASSERT_TRUE(s.seabed_depth_m.has_value());
  EXPECT_DOUBLE_EQ(*s.seabed_depth_m, 20.0);
  EXPECT_EQ(s.spheres.size(), 3u);
  EXPECT_EQ(s.leader_name, "UVMS0");
  ASSERT_TRUE(s.goal_position_W.has_value());
  EXPECT_NEAR((*s.goal_position_W - Eigen::Vector3d(20, 0, 10)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.object_size_m - Eigen::Vector3d(1.2, 1.2, 0.3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.hull_size_m - Eigen::Vector3d(0.457, 0.575, 0.254)).norm(), 0.0, 1e-12);
}

TEST(RenderScene, VoxelWorldDropsHiddenFacesAndCoarsens) {
  const std::string dir = Scratch("voxels");
  octomap::OcTree tree(0.1);
  // A solid 1 m cube of occupied cells (10 x 10 x 10) at 2..3 m.
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      for (int k = 0; k < 10; ++k) {
        tree.updateNode(octomap::point3d(2.05f + 0.1f * i, 2.05f + 0.1f * j, 2.05f + 0.1f * k),
                        true);
      }
    }
  }
  tree.updateInnerOccupancy();
  const std::string bt = dir + "/cube.bt";
  ASSERT_TRUE(tree.writeBinary(bt));
  const VoxelWorld w = LoadVoxelWorld(bt, 100000);
  EXPECT_EQ(w.depth, 16);
  EXPECT_NEAR(w.resolution_m, 0.1, 1e-9);
  // Every drawn face is on the surface of the 1 m cube: 6 faces of 1 m^2.
  double area = 0.0;
  for (const VoxelCube& c : w.cubes) {
    for (int f = 0; f < 6; ++f) {
      if (c.visible_faces & (1u << f)) area += static_cast<double>(c.size_m) * c.size_m;
    }
  }
  EXPECT_NEAR(area, 6.0, 1e-3);
  EXPECT_NEAR((w.min_W - Eigen::Vector3d(2, 2, 2)).norm(), 0.0, 1e-4);
  EXPECT_NEAR((w.max_W - Eigen::Vector3d(3, 3, 3)).norm(), 0.0, 1e-4);
  // A cap below the leaf count reads the tree at a coarser depth.
  const VoxelWorld coarse = LoadVoxelWorld(bt, 20);
  EXPECT_LT(coarse.depth, 16);
  EXPECT_LE(coarse.occupied_leaves, 20u);
  EXPECT_FALSE(coarse.cubes.empty());
  EXPECT_THROW(LoadVoxelWorld(dir + "/missing.bt", 10), std::runtime_error);
  fs::remove_all(dir);
}

// ---- the binary ---------------------------------------------------------------------------

TEST(RenderBinary, RendersASyntheticLogToMp4) {
  const std::string dir = Scratch("log");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 30);  // 0 .. 0.967 s
  const std::string out = dir + "/video.mp4";
  const std::string png = dir + "/first.png";
  const RunResult r =
      RunRender(Quote(log) + " --out " + Quote(out) + " --width 320 --height 180 --fps 10 --to 0.9" +
              " --config " + Quote(std::string(UVMS_SOURCE_DIR) + "/config/scenarios/paper_4uvms.yaml") +
              " --snapshot " + Quote(png),
          dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("10 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames/s"), std::string::npos) << r.err;
  const VideoStats v = ReadVideo(out);
  EXPECT_EQ(v.frames, 10);
  EXPECT_NEAR(v.reported_frames, 10.0, 0.5);
  EXPECT_EQ(v.width, 320);
  EXPECT_EQ(v.height, 180);
  for (int i = 0; i < v.frames; ++i) {
    EXPECT_GT(v.stddev[i], 8.0) << "frame " << i << " is (nearly) uniform";
    EXPECT_GT(v.yellow_pixels[i], 60) << "frame " << i << ": no object drawn";
  }
  ASSERT_FALSE(v.first.empty());
  cv::Mat diff;
  cv::absdiff(v.first, v.last, diff);
  EXPECT_GT(cv::norm(diff, cv::NORM_L1), 1000.0) << "first and last frames identical";
  EXPECT_TRUE(fs::exists(png));
  fs::remove_all(dir);
}

// The object's centre, projected with the camera the renderer uses for each frame (CameraRig,
// fed the same samples in the same order) through a pinhole camera of that pose, lands on a
// pixel of the object's colour in every frame of the decoded video.
TEST(RenderBinary, PixelAtTheProjectedObjectCentreHasTheObjectsColour) {
  const std::string dir = Scratch("centre");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 30);
  const std::string out = dir + "/video.mp4";
  const int w = 320, h = 180, fps = 10;
  const RunResult r = RunRender(
      Quote(log) + " --out " + Quote(out) + " --width 320 --height 180 --fps 10 --to 0.9" +
          " --camera chase --config " +
          Quote(std::string(UVMS_SOURCE_DIR) + "/config/scenarios/paper_4uvms.yaml"),
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  cv::VideoCapture cap(out, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  // The paper scenario's goal: the chase camera looks towards it at rest (not used here: the
  // object moves).
  CameraRig rig(CameraMode::kChase, Eigen::Vector3d(-5, -5, 5), Eigen::Vector3d(25, 5, 15),
                std::nullopt, static_cast<double>(w) / h);
  cv::Mat f;
  int k = 0;
  for (; cap.read(f); ++k) {
    const double t = static_cast<double>(k) / fps;
    const uvms::truth_t m = MakeTruth(t);
    const Eigen::Vector3d p(m.object_position[0], m.object_position[1], m.object_position[2]);
    const Eigen::Vector3d v(m.object_velocity[0], m.object_velocity[1], m.object_velocity[2]);
    const CameraPose c = rig.Update(t, p, v);
    const Eigen::Vector3d fwd = (c.target_W - c.eye_W).normalized();
    const Eigen::Vector3d right = fwd.cross(c.up_W).normalized();
    const Eigen::Vector3d up = right.cross(fwd);
    const Eigen::Vector3d q = p - c.eye_W;
    const double ty = std::tan(0.5 * c.fov_y_deg * kPi / 180.0);
    const double x_ndc = q.dot(right) / (q.dot(fwd) * ty * w / h);
    const double y_ndc = q.dot(up) / (q.dot(fwd) * ty);
    const int col = static_cast<int>(std::floor(0.5 * (x_ndc + 1.0) * w));
    const int row = static_cast<int>(std::floor(0.5 * (1.0 - y_ndc) * h));
    ASSERT_TRUE(col >= 1 && col < w - 1 && row >= 1 && row < h - 1) << "frame " << k;
    // The median of the 3x3 block around it (H.264 smears single pixels), BGR.
    std::vector<int> b, g, rr;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Vec3b px = f.at<cv::Vec3b>(row + dy, col + dx);
        b.push_back(px[0]);
        g.push_back(px[1]);
        rr.push_back(px[2]);
      }
    }
    for (auto* ch : {&b, &g, &rr}) std::nth_element(ch->begin(), ch->begin() + 4, ch->end());
    // The object's yellow, lit or shaded (the same range ReadVideo counts).
    EXPECT_LE(b[4], 110) << "frame " << k << " at (" << col << ", " << row << ")";
    EXPECT_GE(g[4], 110) << "frame " << k << " at (" << col << ", " << row << ")";
    EXPECT_GE(rr[4], 140) << "frame " << k << " at (" << col << ", " << row << ")";
  }
  EXPECT_EQ(k, 10);
  fs::remove_all(dir);
}

// Same log and options, same file byte for byte (x264's frame threads are deterministic); and
// the 4x multisampled look (--aa msaa) renders too.
TEST(RenderBinary, SameInputSameBytesAndMsaa) {
  const std::string dir = Scratch("same");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 12);
  const std::string args = " --width 320 --height 180 --fps 10 --quiet";
  std::vector<std::string> files;
  for (const char* name : {"a.mp4", "b.mp4"}) {
    files.push_back(dir + "/" + name);
    const RunResult r = RunRender(Quote(log) + " --out " + Quote(files.back()) + args, dir);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const std::string a = ReadFile(files[0]), b = ReadFile(files[1]);
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "two renders of the same log differ";
  const std::string msaa = dir + "/msaa.mp4";
  const RunResult r = RunRender(Quote(log) + " --out " + Quote(msaa) + args + " --aa msaa", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const VideoStats v = ReadVideo(msaa);
  EXPECT_EQ(v.frames, 4);
  for (int i = 0; i < v.frames; ++i) EXPECT_GT(v.yellow_pixels[i], 60) << "frame " << i;
  fs::remove_all(dir);
}

// --raw-frames: every frame as given to the encoder, I420 without padding (frames x W x H x
// 3/2 bytes), the same bytes for the same input, and the picture the MP4 decodes to (up to the
// encoder's loss: luma PSNR well above what another picture would give).
TEST(RenderBinary, RawFramesAreTheEncodersInput) {
  const std::string dir = Scratch("raw");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 12);
  const std::string args = " --width 320 --height 180 --fps 10 --quiet";
  std::vector<std::string> raws;
  for (const char* name : {"a", "b"}) {
    raws.push_back(dir + "/" + name + ".yuv");
    const RunResult r = RunRender(Quote(log) + " --out " + Quote(dir + "/" + name + ".mp4") + args +
                                      " --raw-frames " + Quote(raws.back()),
                                  dir);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const std::string a = ReadFile(raws[0]);
  constexpr size_t kFrame = 320 * 180 * 3 / 2;
  ASSERT_EQ(a.size(), 4 * kFrame);  // 0 .. 0.367 s at 10 frames/s: 4 frames
  EXPECT_TRUE(a == ReadFile(raws[1])) << "two renders of the same log differ";
  cv::VideoCapture cap(dir + "/a.mp4", cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  cv::Mat decoded;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(cap.read(decoded)) << "frame " << i;
    cv::Mat grey;
    cv::cvtColor(decoded, grey, cv::COLOR_BGR2GRAY);  // BT.601 luma, full range
    // The raw frame's Y plane (limited range, 16 .. 235) back to full range.
    const cv::Mat y(180, 320, CV_8UC1, const_cast<char*>(a.data() + i * kFrame));
    cv::Mat y_full;
    y.convertTo(y_full, CV_8U, 255.0 / 219.0, -16.0 * 255.0 / 219.0);
    EXPECT_GT(cv::PSNR(y_full, grey), 30.0) << "frame " << i;
  }
  fs::remove_all(dir);
}

// --jobs 2: two segment processes joined without re-encoding: every frame there, in order,
// the same picture as one pass up to the encoder's rounding (the second segment's encoder
// starts afresh), the parts removed, and the same bytes for the same input.
TEST(RenderBinary, JobsJoinSegmentsIntoTheSameVideo) {
  const std::string dir = Scratch("jobs");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 150);  // 5 s at 30 Hz
  const std::string args = " --width 320 --height 180 --fps 30 --quiet";
  const std::string one = dir + "/one.mp4", two = dir + "/two.mp4", again = dir + "/again.mp4";
  for (const auto& [out, jobs] : {std::pair{one, "1"}, std::pair{two, "2"}, std::pair{again, "2"}}) {
    const RunResult r = RunRender(Quote(log) + " --out " + Quote(out) + args + " --jobs " + jobs, dir);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  EXPECT_FALSE(fs::exists(two + ".parts"));
  EXPECT_TRUE(ReadFile(two) == ReadFile(again)) << "two segmented renders of the same log differ";
  cv::VideoCapture a(one, cv::CAP_FFMPEG), b(two, cv::CAP_FFMPEG);
  ASSERT_TRUE(a.isOpened() && b.isOpened());
  cv::Mat fa, fb;
  int frames = 0;
  double worst_psnr = 1e9;
  while (a.read(fa)) {
    ASSERT_TRUE(b.read(fb)) << "the joined video ends at frame " << frames;
    worst_psnr = std::min(worst_psnr, cv::PSNR(fa, fb));
    ++frames;
  }
  EXPECT_FALSE(b.read(fb)) << "the joined video has more frames than " << frames;
  EXPECT_EQ(frames, 150);
  EXPECT_GT(worst_psnr, 30.0);  // the same picture: x264 at CRF 23 differs by far less
}

TEST(RenderBinary, EveryCameraAndNoConfig) {
  const std::string dir = Scratch("cameras");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 10);
  for (const char* cam : {"chase", "orbit", "top", "fixed"}) {
    const std::string out = dir + "/" + cam + ".mp4";
    const RunResult r = RunRender(Quote(log) + " --out " + Quote(out) +
                                " --width 160 --height 90 --fps 5 --msaa 0 --camera " + cam,
                            dir);
    ASSERT_EQ(r.code, 0) << cam << ": " << r.err;
    const VideoStats v = ReadVideo(out);
    EXPECT_EQ(v.frames, 2) << cam;  // 0 and 0.2 s of 0 .. 0.3 s
    ASSERT_FALSE(v.stddev.empty()) << cam;
    EXPECT_GT(v.stddev[0], 5.0) << cam;
  }
  fs::remove_all(dir);
}

TEST(RenderBinary, LogWithoutTruthExits2) {
  const std::string dir = Scratch("notruth");
  const std::string log = dir + "/run.lcm";
  {
    lcm::LogFile f(log, "w");
    ASSERT_TRUE(f.good());
    WriteEvent(&f, "UVMS0_CMD", {1, 2, 3}, 0);
    WriteEvent(&f, "SIM_TICK", {4, 5, 6}, 1000);
  }
  const std::string out = dir + "/video.mp4";
  const RunResult r = RunRender(Quote(log) + " --out " + Quote(out), dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("no SIM_TRUTH"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("UVMS0_CMD"), std::string::npos) << r.err;  // lists what is there
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(RenderBinary, BadInputsExit2) {
  const std::string dir = Scratch("bad");
  const std::string log = dir + "/run.lcm";
  WriteTruthLog(log, 5);
  const std::string out = Quote(dir + "/v.mp4");
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {Quote(dir + "/missing.lcm") + " --out " + out, "no such file"},
      {Quote(log), "--out"},
      {Quote(log) + " --out " + out + " --camera side", "--camera"},
      {Quote(log) + " --out " + out + " --width 321", "even"},
      {Quote(log) + " --out " + out + " --fps zero", "--fps"},
      {Quote(log) + " --out " + out + " --bogus", "unknown option"},
      {Quote(log) + " --out " + out + " --from 5 --to 6", "no time"},
      {Quote(log) + " --out " + Quote(dir + "/nodir/v.mp4"), "does not exist"},
      {Quote(log) + " --out " + out + " --config " + Quote(dir + "/missing.yaml"), "missing.yaml"},
      {Quote(log) + " --out " + out + " --world " + Quote(dir + "/missing.bt"), "missing.bt"},
      {Quote(dir + "/notalog.txt") + " --out " + out, "not an LCM log"},
      {Quote(log) + " --out " + out + " --aa smooth", "--aa"},
      {Quote(log) + " --out " + out + " --x264-preset quick", "--x264-preset"},
      // The output cannot be created (a directory of that name): named, exit 2.
      {Quote(log) + " --out " + Quote(dir + "/adir.mp4"), "adir.mp4"},
  };
  {
    std::ofstream(dir + "/notalog.txt") << "hello\n";
  }
  fs::create_directories(dir + "/adir.mp4");
  for (const Case& c : cases) {
    const RunResult r = RunRender(c.args, dir);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_EQ(RunRender("--help", dir).code, 0);
  fs::remove_all(dir);
}

TEST(RenderBinary, LiveRendersWhatArrivesAndStopsWhenIdle) {
  const std::string url = "udpm://239.255.76.67:17730?ttl=0";
  const std::string dir = Scratch("live");
  const std::string out = dir + "/live.mp4";
  const std::string err = dir + "/live.stderr";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen((dir + "/live.stdout").c_str(), "w", stdout);
    const std::string bin = RenderPath();
    ::execl(bin.c_str(), bin.c_str(), "--live", "--lcm-url", url.c_str(), "--out", out.c_str(),
            "--width", "160", "--height", "90", "--fps", "10", "--msaa", "0", "--idle-timeout",
            "2", static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // Wait until it listens.
  bool listening = false;
  for (int i = 0; i < 100 && !listening; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    listening = ReadFile(err).find("listening") != std::string::npos;
  }
  if (!listening) ::kill(pid, SIGKILL);
  ASSERT_TRUE(listening) << ReadFile(err);
  lcm::LCM lcm(url);
  ASSERT_TRUE(lcm.good());
  for (int i = 0; i < 30; ++i) {  // 0 .. 0.967 s at 30 Hz, 3x faster than real time
    const uvms::truth_t m = MakeTruth(i / 30.0);
    lcm.publish("SIM_TRUTH", &m);
    std::this_thread::sleep_for(std::chrono::milliseconds(11));
  }
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 200 && !exited; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  ASSERT_TRUE(exited) << "did not stop on its idle timeout\n" << ReadFile(err);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << ReadFile(err);
  const VideoStats v = ReadVideo(out);
  EXPECT_EQ(v.frames, 10) << ReadFile(err);  // 0, 0.1, .., 0.9 s
  EXPECT_EQ(v.width, 160);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uvms::tools::render
