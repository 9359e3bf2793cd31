// uvms_render LOG --out video.mp4: renders a run (the SIM_TRUTH messages of an LCM log, or of
// the live bus with --live) into an MP4 video, off-screen and without a GPU: OpenGL through
// OSMesa, a HUD with OpenCV, H.264 through libavcodec (libx264). Usage: `--help`.
//
// Frames are sampled at --fps in simulation time: frame k shows t_k = t_from + k / fps, the
// ground truth interpolated between the samples around t_k (render_scene.h). The scene:
// seabed grid, obstacles (config spheres and boxes, or the occupied leaves of an OctoMap),
// every vehicle (hull box + arm through its DH frames), the object and its trail, the goal,
// the current arrow (render_gl.h); the HUD (render_video.h).
//
// Exit codes: 0 written; 1 rendering or encoding failed; 2 bad arguments, log missing or
// unreadable, no SIM_TRUTH in it (or none received live), bad config or world file, --out
// not writable; 3 LCM could not be opened (--live; uvms::bus::OpenLcmOrExit); 130 a log render
// interrupted by SIGINT/SIGTERM (the frames so far are a valid, finalised file; --live exits 0
// then).
#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <opencv2/core.hpp>

#include "render_args.h"
#include "uvms/common/progress.h"
#include "render_gl.h"
#include "render_scene.h"
#include "render_video.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/common/cpu_time.h"
#include "uvms/config/config.h"
#include "uvms/replay/log_reader.h"
#include "uvms/tools/csv_writers.h"  // generated: Decode() with the array counts checked
#include "uvms/bus/plant_messages.h"  // uvms::truth_t

namespace uvms::tools {
namespace {

namespace fs = std::filesystem;
using render::CameraMode;
using render::TruthSample;

constexpr const char* kProcess = "uvms_render";

volatile std::sig_atomic_t g_stop = 0;
std::vector<std::string> g_argv;  // the command line, for the segment processes of --jobs
extern "C" void OnSignal(int) { g_stop = 1; }

TruthSample FromMessage(const uvms::truth_t& m) {
  TruthSample s;
  s.utime = m.utime;
  s.has_object = m.has_object != 0;
  s.p_WO = Eigen::Vector3d(m.object_position[0], m.object_position[1], m.object_position[2]);
  s.rpy_WO = Eigen::Vector3d(m.object_rpy[0], m.object_rpy[1], m.object_rpy[2]);
  s.v_WO = Eigen::Vector3d(m.object_velocity[0], m.object_velocity[1], m.object_velocity[2]);
  s.v_current_W =
      Eigen::Vector3d(m.current_velocity[0], m.current_velocity[1], m.current_velocity[2]);
  s.min_clearance_m = m.min_clearance;
  s.collision_count = m.collision_count;
  s.max_grasp_error_m = m.max_grasp_error;
  const size_t n = static_cast<size_t>(std::max(0, m.num_vehicles));
  s.vehicles.resize(n);
  for (size_t i = 0; i < n; ++i) {
    render::VehicleSample& v = s.vehicles[i];
    v.name = i < m.vehicle_name.size() ? m.vehicle_name[i] : "UVMS" + std::to_string(i);
    if (i < m.vehicle_position.size() && m.vehicle_position[i].size() >= 3) {
      v.p_WB = Eigen::Vector3d(m.vehicle_position[i][0], m.vehicle_position[i][1],
                               m.vehicle_position[i][2]);
    }
    if (i < m.vehicle_rpy.size() && m.vehicle_rpy[i].size() >= 3) {
      v.rpy_WB = Eigen::Vector3d(m.vehicle_rpy[i][0], m.vehicle_rpy[i][1], m.vehicle_rpy[i][2]);
    }
    if (i < m.joint_position.size()) {
      v.q_m = Eigen::Map<const Eigen::VectorXd>(
          m.joint_position[i].data(), static_cast<Eigen::Index>(m.joint_position[i].size()));
    }
    if (i < m.vehicle_clearance.size()) v.clearance_m = m.vehicle_clearance[i];
  }
  return s;
}

std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ldh%02ldm%02lds", t / 3600, (t / 60) % 60, t % 60);
  } else if (t >= 60) {
    std::snprintf(buf, sizeof(buf), "%ldm%02lds", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%lds", t);
  }
  return buf;
}

// The box the fixed camera frames: bodies of the samples in [t0, t1], the goal, the spheres.
void GrowRegion(const TruthSample& s, Eigen::Vector3d* lo, Eigen::Vector3d* hi, bool* any) {
  auto add = [&](const Eigen::Vector3d& p, double r) {
    if (!p.allFinite()) return;
    const Eigen::Vector3d e = Eigen::Vector3d::Constant(r);
    if (!*any) {
      *lo = p - e;
      *hi = p + e;
      *any = true;
    } else {
      *lo = lo->cwiseMin(p - e);
      *hi = hi->cwiseMax(p + e);
    }
  };
  if (s.has_object) add(s.p_WO, 0.8);
  for (const auto& v : s.vehicles) add(v.p_WB, 0.5);
}

void GrowRegion(const render::SceneSpec& scene, Eigen::Vector3d* lo, Eigen::Vector3d* hi,
                bool* any) {
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& e) {
    if (!*any) {
      *lo = p - e;
      *hi = p + e;
      *any = true;
    } else {
      *lo = lo->cwiseMin(p - e);
      *hi = hi->cwiseMax(p + e);
    }
  };
  if (scene.goal_position_W) add(*scene.goal_position_W, 0.5 * scene.object_size_m);
  for (const auto& s : scene.spheres) add(s.center_W, Eigen::Vector3d::Constant(s.radius_m));
  for (const auto& b : scene.boxes) add(b.center_W, 0.5 * b.size_m);
}

// The seabed grid from the config (over the world bounds and 30 m beyond: the seabed does not
// end where the OctoMap does), else (without an OctoMap, which holds its own seabed) a
// reference grid 3 m below the deepest body.
render::GridSpec MakeGrid(const render::SceneSpec& scene, bool have_voxels,
                          const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  render::GridSpec g;
  g.min_xy = lo.head<2>() - Eigen::Vector2d::Constant(30.0);
  g.max_xy = hi.head<2>() + Eigen::Vector2d::Constant(30.0);
  if (scene.bounds_W) {
    g.min_xy = g.min_xy.cwiseMin((*scene.bounds_W)[0].head<2>() - Eigen::Vector2d::Constant(30.0));
    g.max_xy = g.max_xy.cwiseMax((*scene.bounds_W)[1].head<2>() + Eigen::Vector2d::Constant(30.0));
  }
  if (scene.seabed_depth_m) {
    g.depth_m = *scene.seabed_depth_m;
    g.is_seabed = true;
  } else {
    g.depth_m = hi.z() + 3.0;
    g.is_seabed = false;
    g.enabled = !have_voxels;
  }
  return g;
}

// Clocks for the figures [s]: wall, this thread's CPU and (Full() only) the whole process's
// CPU, that of llvmpipe's rasteriser threads (named llvmpipe-N, /proc/self/task/*/stat) and
// the machine's busy time (/proc/stat: how much the other processes took).
struct Clocks {
  double wall = 0.0, thread = 0.0, process = 0.0, llvmpipe = 0.0;
  double machine = 0.0;  // Full(): CPU time of all processes, all cores (/proc/stat) [s]

  static Clocks Now() {
    Clocks c;
    c.wall = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
                 .count();
    c.thread = uvms::cpu::ThreadSeconds();
    return c;
  }
  static Clocks Full() {
    Clocks c = Now();
    c.process = uvms::cpu::ClockSeconds(CLOCK_PROCESS_CPUTIME_ID);
    const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
    std::ifstream stat("/proc/stat");
    std::string cpu;
    double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0;
    if (stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq && cpu == "cpu") {
      c.machine = (user + nice + system + irq + softirq) / tick;
    }
    std::error_code ec;
    for (const auto& task : fs::directory_iterator("/proc/self/task", ec)) {
      std::ifstream in(task.path() / "stat");
      std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const size_t open = text.find('('), close = text.rfind(')');
      if (open == std::string::npos || close == std::string::npos) continue;
      if (text.compare(open + 1, 8, "llvmpipe") != 0) continue;
      std::istringstream rest(text.substr(close + 2));  // fields 3.. : state ppid ...
      std::string field;
      double utime = 0, stime = 0;
      for (int i = 3; i <= 15 && rest >> field; ++i) {
        if (i == 14) utime = std::stod(field);
        if (i == 15) stime = std::stod(field);
      }
      c.llvmpipe += (utime + stime) / tick;
    }
    return c;
  }
  Clocks operator-(const Clocks& o) const {
    return {wall - o.wall, thread - o.thread, process - o.process, llvmpipe - o.llvmpipe,
            machine - o.machine};
  }
  Clocks& operator+=(const Clocks& o) {
    wall += o.wall;
    thread += o.thread;
    process += o.process;
    llvmpipe += o.llvmpipe;
    machine += o.machine;
    return *this;
  }
};

long Cores() { return std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)); }

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double l1 = 0, l5 = 0, l15 = 0;
  in >> l1 >> l5 >> l15;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.2f %.2f %.2f", l1, l5, l15);
  return buf;
}


// Turns samples into frames of one video: GL scene, HUD, file.
class FrameMaker {
 public:
  FrameMaker(const Options& opt, const render::SceneSpec& scene, const render::VoxelWorld* voxels,
             const Eigen::Vector3d& region_lo, const Eigen::Vector3d& region_hi,
             std::string title)
      : opt_(opt),
        scene_(scene),
        title_(std::move(title)),
        rig_(opt.camera, region_lo, region_hi, scene.goal_position_W,
             static_cast<double>(opt.width) / opt.height) {
    const render::GridSpec grid = MakeGrid(scene, voxels != nullptr, region_lo, region_hi);
    renderer_ = std::make_unique<render::SceneRenderer>(
        scene, voxels, grid, opt.width, opt.height, opt.aa == Options::Aa::kMsaa ? opt.msaa : 0);
    sink_ = std::make_unique<render::VideoSink>(opt.out, opt.fps, opt.width, opt.height,
                                                opt.x264_preset, opt.snapshot,
                                                opt.aa == Options::Aa::kFxaa);
    if (!opt.raw_frames.empty()) sink_->SetRawFrames(opt.raw_frames);
    std::cerr << kProcess << ": " << renderer_->gl_renderer() << ", " << opt.width << "x"
              << opt.height << ", " << AaName() << ", camera "
              << render::CameraModeName(opt.camera) << ", " << sink_->codec() << " -> " << opt.out
              << std::endl;
    if (grid.enabled) {
      std::cerr << kProcess << ": " << (grid.is_seabed ? "seabed" : "reference grid (no seabed "
                                                                   "configured)")
                << " at z = " << grid.depth_m << " m, over x " << grid.min_xy.x() << " .. "
                << grid.max_xy.x() << ", y " << grid.min_xy.y() << " .. " << grid.max_xy.y()
                << " m" << std::endl;
    }
  }

  // The state a frame at t_s leaves behind without drawing it: the trail and the camera rig
  // (--segment: the frames before the segment, so that its first frame is the one a single
  // pass draws).
  void Skip(const std::vector<TruthSample>& samples, double t_s) {
    const TruthSample s = render::SampleAt(samples, t_s, &hint_);
    AdvanceTrail(samples, t_s);
    rig_.Update(t_s, Focus(s), s.v_WO);
  }

  // Renders and writes the frame at t_s from `samples` (sorted by time). The HUD, the colour
  // conversion and the encoding run on the sink's thread while the next frame is drawn.
  void Frame(const std::vector<TruthSample>& samples, double t_s) {
    if (sink_->frames() == 0) start_ = Clocks::Full();
    const Clocks c0 = Clocks::Now();
    const TruthSample s = render::SampleAt(samples, t_s, &hint_);
    AdvanceTrail(samples, t_s);
    if (s.has_object) trail_.push_back(s.p_WO);
    const size_t leader = render::LeaderIndex(s, scene_.leader_name);
    const render::CameraPose cam = rig_.Update(t_s, Focus(s), s.v_WO);
    const Clocks c1 = Clocks::Now();
    cv::Mat frame = sink_->Buffer();  // waits while the encoder is behind
    const Clocks c2 = Clocks::Now();
    renderer_->Draw(s, trail_, cam, &frame);  // OSMesa writes the picture into it
    if (s.has_object) trail_.pop_back();
    const Clocks c3 = Clocks::Now();

    render::HudInfo hud;
    hud.sim_time_s = t_s;
    if (scene_.goal_position_W && s.has_object) {
      hud.goal_error_m = (s.p_WO - *scene_.goal_position_W).norm();
    }
    hud.min_clearance_m = s.min_clearance_m;
    hud.collision_count = s.collision_count;
    hud.current_speed_m_s = s.v_current_W.norm();
    hud.camera = render::CameraModeName(opt_.camera);
    hud.title = title_;
    hud.leader_name = s.vehicles.empty() ? "" : s.vehicles[leader].name;
    for (size_t i = 0; i < s.vehicles.size(); ++i) {
      const auto& v = s.vehicles[i];
      const auto px = renderer_->Project(v.p_WB - 0.5 * scene_.hull_size_m.z() * Eigen::Vector3d::UnitZ());
      if (px) hud.labels.push_back({v.name, *px, i == leader});
    }
    sink_->Write(std::move(frame), std::move(hud));
    const Clocks c5 = Clocks::Now();
    scene_t_ += c1 - c0;
    scene_t_ += c5 - c3;
    wait_t_ += c2 - c1;
    gl_t_ += c3 - c2;
  }

  // Finalises the file (throws if encoding failed); the figures stop here.
  void Close() {
    sink_->Close();
    end_ = Clocks::Full();
  }
  // Mean wall time per frame of the main thread's stages [ms], for the final line.
  std::string Timing() const {
    const double n = std::max<long>(1, sink_->frames());
    const render::SinkTiming st = sink_->timing();
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "per frame: GL %.1f ms, waiting for the encoder %.1f ms; "
                  "encoder thread: edges %.1f ms, HUD %.1f ms, RGBA -> YUV %.1f ms, encoding %.1f ms",
                  1e3 * gl_t_.wall / n, 1e3 * wait_t_.wall / n,
                  1e3 * st.smooth_s / n, 1e3 * st.hud_s / n, 1e3 * st.convert_s / n, 1e3 * st.encode_s / n);
    return buf;
  }
  // --benchmark: wall and CPU time per frame of every stage, and where the CPU went.
  std::string Benchmark() const {
    const double n = std::max<long>(1, sink_->frames());
    const render::SinkTiming st = sink_->timing();
    const Clocks all = end_ - start_;
    const double gl_workers = all.llvmpipe;
    const double main_cpu = all.thread;
    // What is neither this thread nor llvmpipe's: the sink's thread and x264's threads.
    const double encoder_side = all.process - main_cpu - gl_workers;
    const double x264 = encoder_side - st.smooth_cpu_s - st.hud_cpu_s - st.convert_cpu_s;
    std::string out;
    char line[200];
    auto row = [&](const char* name, double wall_s, double cpu_s) {
      std::snprintf(line, sizeof(line), "  %-44s %7.2f %7.2f\n", name, 1e3 * wall_s / n,
                    1e3 * cpu_s / n);
      out += line;
    };
    std::snprintf(line, sizeof(line),
                  "%s: benchmark: %ld frames %dx%d, %s, x264 %s: %.2f s wall, %.1f "
                  "frames/s; load average %s\n",
                  kProcess, sink_->frames(), opt_.width, opt_.height, AaName().c_str(),
                  opt_.x264_preset.c_str(), all.wall, n / std::max(all.wall, 1e-9),
                  LoadAverage().c_str());
    out += line;
    out += "  per frame [ms]                                  wall     CPU\n";
    row("scene: interpolation, camera, HUD text", scene_t_.wall, scene_t_.thread);
    row("GL: draw calls + glFinish, copy (main thread)", gl_t_.wall, gl_t_.thread);
    row("GL: rasterisation (llvmpipe threads)", 0.0, gl_workers);
    row("waiting for a free buffer (encoder behind)", wait_t_.wall, wait_t_.thread);
    row("edge smoothing (sink thread)", st.smooth_s, st.smooth_cpu_s);
    row("HUD (sink thread)", st.hud_s, st.hud_cpu_s);
    row("RGBA -> YUV 4:2:0, OpenCV (sink thread)", st.convert_s, st.convert_cpu_s);
    row("encode + mux (sink thread + x264 threads)", st.encode_s, x264);
    row("total (wall: elapsed; CPU: whole process)", all.wall, all.process);
    std::snprintf(line, sizeof(line),
                  "  CPU per frame %.1f ms: at most %.1f frames/s on %ld idle cores\n",
                  1e3 * all.process / n, static_cast<double>(Cores()) * n / std::max(all.process, 1e-9),
                  Cores());
    out += line;
    const double wall = std::max(all.wall, 1e-9);
    std::snprintf(line, sizeof(line),
                  "  cores busy on average: %.2f of %ld, %.2f of them this process, %.2f others\n",
                  all.machine / wall, Cores(), all.process / wall,
                  std::max(0.0, all.machine - all.process) / wall);
    out += line;
    return out;
  }
  long frames() const { return sink_->frames(); }
  std::string AaName() const {
    if (renderer_->msaa_samples() > 1) return "msaa " + std::to_string(renderer_->msaa_samples());
    return opt_.aa == Options::Aa::kFxaa ? "fxaa" : "no anti-aliasing";
  }
  const std::string& codec() const { return sink_->codec(); }

 private:
  // The trail: every recorded object position up to t_s, at least 2 cm apart.
  void AdvanceTrail(const std::vector<TruthSample>& samples, double t_s) {
    while (trail_next_ < samples.size() && samples[trail_next_].time_s() <= t_s) {
      const TruthSample& p = samples[trail_next_++];
      if (!p.has_object || !p.p_WO.allFinite()) continue;
      if (trail_.empty() || (trail_.back() - p.p_WO).norm() >= 0.02) trail_.push_back(p.p_WO);
    }
  }
  // What the camera follows: the object, else the leader.
  Eigen::Vector3d Focus(const TruthSample& s) const {
    if (!s.has_object && !s.vehicles.empty()) return s.vehicles[render::LeaderIndex(s, scene_.leader_name)].p_WB;
    return s.p_WO;
  }

  const Options& opt_;
  render::SceneSpec scene_;
  std::string title_;
  render::CameraRig rig_;
  std::unique_ptr<render::SceneRenderer> renderer_;
  std::unique_ptr<render::VideoSink> sink_;
  size_t hint_ = 0;
  size_t trail_next_ = 0;
  std::vector<Eigen::Vector3d> trail_;
  Clocks start_, end_;                        // the first frame, the file finalised
  Clocks scene_t_, gl_t_, wait_t_;  // per stage, summed
};

// The config: --config, else config.yaml next to the log (a run directory), else none.
render::SceneSpec LoadScene(const Options& opt) {
  if (!opt.config.empty()) return render::LoadSceneSpec(opt.config);
  if (!opt.log.empty()) {
    const fs::path candidate = fs::path(opt.log).parent_path() / "config.yaml";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) {
      try {
        render::SceneSpec s = render::LoadSceneSpec(candidate.string());
        std::cerr << kProcess << ": using the run's config " << candidate.string()
                  << " (give --config to choose another)" << std::endl;
        return s;
      } catch (const std::exception& e) {
        std::cerr << kProcess << ": warning: ignoring " << candidate.string() << ": " << e.what()
                  << "; give --config SCENARIO.yaml" << std::endl;
      }
    }
  }
  std::cerr << kProcess << ": no --config: project default geometry, first vehicle as leader, "
            << "no goal, no configured obstacles" << std::endl;
  return render::SceneSpec{};
}

std::unique_ptr<render::VoxelWorld> LoadWorld(const Options& opt) {
  if (opt.world.empty()) return nullptr;
  std::error_code ec;
  if (!fs::is_regular_file(opt.world, ec)) {
    throw std::runtime_error("--world " + opt.world + ": no such file");
  }
  auto w = std::make_unique<render::VoxelWorld>(render::LoadVoxelWorld(opt.world, opt.max_voxels));
  std::cerr << kProcess << ": world " << opt.world << ": " << w->occupied_leaves
            << " occupied leaves at depth " << w->depth << " (cube >= " << w->cube_size_min_m
            << " m), " << w->cubes.size() << " with a visible face" << std::endl;
  return w;
}

// The fewest frames a segment of --jobs gets (below that, the processes' start-up, the log's
// loading and the shaders' compilation would cost more than they save).
constexpr long kMinSegmentFrames = 60;

// --jobs: `jobs` processes of this program (the same command line plus --segment K0:K1 --out
// PART), each with its own encoder (so each part starts with a keyframe), then the parts joined
// without re-encoding (render::ConcatMp4). Every frame is the one a single pass draws: each
// process steps the camera and the trail through the frames before its segment. The parts
// are in OUT.parts/ (removed at the end); a failing process's log is shown.
int RunSegments(const Options& opt, long total, int jobs) {
  const fs::path out(opt.out);
  const fs::path dir = fs::path(opt.out + ".parts");
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << kProcess << ": error: --out: cannot create " << dir << ": " << ec.message() << std::endl;
    return 2;
  }
  struct Part {
    long first = 0, end = 0;
    std::string file, log;
    pid_t pid = -1;
    int fd = -1;  // read end of its progress pipe
    long frames = 0;
  };
  std::vector<Part> parts(jobs);
  for (int i = 0; i < jobs; ++i) {
    Part& p = parts[i];
    p.first = total * i / jobs;
    p.end = total * (i + 1) / jobs;
    p.file = (dir / ("part" + std::to_string(i) + ".mp4")).string();
    p.log = (dir / ("part" + std::to_string(i) + ".log")).string();
    int fds[2];
    if (::pipe(fds) != 0) {
      std::cerr << kProcess << ": error: pipe: " << std::strerror(errno) << std::endl;
      return 1;
    }
    std::vector<std::string> args = g_argv;
    for (const std::string& a : {std::string("--jobs"), std::string("1"), std::string("--segment"),
                                 std::to_string(p.first) + ":" + std::to_string(p.end), std::string("--out"), p.file,
                                 std::string("--quiet"), std::string("--progress-fd"), std::to_string(fds[1])}) {
      args.push_back(a);
    }
    const pid_t pid = ::fork();
    if (pid < 0) {
      std::cerr << kProcess << ": error: fork: " << std::strerror(errno) << std::endl;
      return 1;
    }
    if (pid == 0) {
      ::close(fds[0]);
      const int log = ::open(p.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log >= 0) {
        ::dup2(log, 1);
        ::dup2(log, 2);
      }
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv("/proc/self/exe", argv.data());
      std::fprintf(stderr, "%s: error: exec: %s\n", kProcess, std::strerror(errno));
      ::_exit(127);
    }
    ::close(fds[1]);
    p.pid = pid;
    p.fd = fds[0];
  }
  std::cerr << kProcess << ": rendering " << total << " frames in " << jobs << " segments, one process each"
            << std::endl;
  uvms::progress::Progress progress(kProcess, static_cast<double>(total), "frames",
                                    opt.quiet ? uvms::progress::Mode::kNone : opt.progress);
  long done = 0;
  int open_pipes = jobs;
  bool stopped = false;
  while (open_pipes > 0) {
    std::vector<pollfd> pfd;
    for (const Part& p : parts) {
      if (p.fd >= 0) pfd.push_back({p.fd, POLLIN, 0});
    }
    const int n = ::poll(pfd.data(), pfd.size(), 200);
    if (g_stop && !stopped) {
      for (const Part& p : parts) ::kill(p.pid, SIGINT);
      stopped = true;
    }
    if (n <= 0) continue;
    for (Part& p : parts) {
      if (p.fd < 0) continue;
      for (const pollfd& f : pfd) {
        if (f.fd != p.fd || !(f.revents & (POLLIN | POLLHUP | POLLERR))) continue;
        char buf[256];
        const ssize_t r = ::read(p.fd, buf, sizeof(buf));
        if (r > 0) {
          p.frames += r;
          done += r;
        } else if (r == 0 || errno != EINTR) {
          ::close(p.fd);
          p.fd = -1;
          --open_pipes;
        }
      }
    }
    const double elapsed = progress.Elapsed();
    char extra[64];
    std::snprintf(extra, sizeof(extra), ", %.1f frames/s", elapsed > 0 ? done / elapsed : 0.0);
    progress.Update(static_cast<double>(done), extra);
  }
  int rc = 0;
  for (Part& p : parts) {
    int status = 0;
    while (::waitpid(p.pid, &status, 0) < 0 && errno == EINTR) {
    }
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code != 0 && rc == 0) {
      rc = code;
      std::cerr << kProcess << ": error: the segment of frames " << p.first << " .. " << p.end - 1
                << " failed (exit " << code << "); its log " << p.log << ":" << std::endl;
      std::ifstream in(p.log);
      std::cerr << in.rdbuf() << std::endl;
    }
  }
  if (rc != 0 || g_stop) {
    if (g_stop) std::cerr << kProcess << ": interrupted: no video written" << std::endl;
    fs::remove_all(dir, ec);
    return g_stop ? 130 : rc;
  }
  std::vector<std::string> files;
  std::vector<long> firsts;
  for (const Part& p : parts) {
    files.push_back(p.file);
    firsts.push_back(p.first);
  }
  try {
    render::ConcatMp4(files, firsts, opt.fps, opt.out);
  } catch (const std::exception& e) {
    std::cerr << kProcess << ": error: joining the segments: " << e.what() << " (the parts are in " << dir << ")"
              << std::endl;
    return 1;
  }
  fs::remove_all(dir, ec);
  const double wall = progress.Elapsed();
  progress.Done();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s: wrote %s: %ld frames %dx%d at %.4g fps in %d segments joined without "
                "re-encoding, in %.1f s (%.1f frames/s)",
                kProcess, opt.out.c_str(), total, opt.width, opt.height, opt.fps, jobs, wall,
                wall > 0 ? total / wall : 0.0);
  std::cerr << buf << std::endl;
  return 0;
}

int RunLog(const Options& opt) {
  uvms::replay::LogReader log(opt.log);
  std::vector<TruthSample> samples;
  std::map<std::string, long> channels;
  long bad = 0;
  for (const uvms::replay::LogEvent* ev = log.Next(); ev != nullptr; ev = log.Next()) {
    ++channels[ev->channel];
    if (ev->channel != opt.channel) continue;
    uvms::truth_t msg;
    if (!uvms::csv::Decode(ev->data, ev->datalen, &msg)) {  // counts checked before allocating
      ++bad;
      continue;
    }
    samples.push_back(FromMessage(msg));
  }
  if (!log.error().empty()) {
    std::cerr << kProcess << ": error: log " << log.error() << std::endl;
    return 2;
  }
  if (bad > 0) {
    std::cerr << kProcess << ": error: log " << opt.log << ": " << bad << " " << opt.channel
              << " message(s) do not decode as uvms::truth_t: the log is corrupted or was "
                 "recorded with another version of lcmtypes/truth_t.lcm" << std::endl;
    return 2;
  }
  if (samples.empty()) {
    std::cerr << kProcess << ": error: no " << opt.channel << " (uvms::truth_t) messages in "
              << opt.log << "; channels in the log:";
    if (channels.empty()) std::cerr << " none (empty or not an LCM log)";
    for (const auto& [name, count] : channels) std::cerr << " " << name << " (" << count << ")";
    std::cerr << std::endl;
    return 2;
  }
  std::stable_sort(samples.begin(), samples.end(),
                   [](const TruthSample& a, const TruthSample& b) { return a.utime < b.utime; });
  const double t_first = samples.front().time_s();
  const double t_last = samples.back().time_s();
  const double t0 = opt.from_s ? std::max(*opt.from_s, t_first) : t_first;
  const double t1 = opt.to_s ? std::min(*opt.to_s, t_last) : t_last;
  if (t1 < t0) {
    std::cerr << kProcess << ": error: --from/--to select no time in the log, which covers "
              << t_first << " .. " << t_last << " s of simulation" << std::endl;
    return 2;
  }
  const long total = static_cast<long>(std::floor((t1 - t0) * opt.fps + 1e-6)) + 1;
  // --jobs: the frames in segments, each by a process of its own, joined without re-encoding.
  const long jobs = std::min<long>(opt.jobs > 0 ? opt.jobs : Cores(), total / kMinSegmentFrames);
  if (!opt.segment && jobs > 1 && opt.snapshot.empty() && opt.raw_frames.empty() && !opt.benchmark) {
    return RunSegments(opt, total, static_cast<int>(jobs));
  }
  long first = 0, end = total;  // the frames this process writes
  if (opt.segment) {
    first = std::min(opt.segment->first, total);
    end = std::min(opt.segment->second, total);
  }

  render::SceneSpec scene;
  std::unique_ptr<render::VoxelWorld> world;
  try {
    scene = LoadScene(opt);
    world = LoadWorld(opt);
  } catch (const std::exception& e) {
    std::cerr << kProcess << ": error: " << e.what() << std::endl;
    return 2;
  }
  if (world) {
    scene.spheres.clear();  // the OctoMap holds them
    scene.boxes.clear();
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  bool any = false;
  for (const TruthSample& s : samples) {
    if (s.time_s() >= t0 && s.time_s() <= t1) GrowRegion(s, &lo, &hi, &any);
  }
  GrowRegion(scene, &lo, &hi, &any);
  if (!any) lo = hi = samples.front().p_WO;

  std::unique_ptr<FrameMaker> maker;
  try {
    maker = std::make_unique<FrameMaker>(opt, scene, world.get(), lo, hi,
                                         fs::path(opt.log).filename().string());
  } catch (const render::OutputError& e) {
    std::cerr << kProcess << ": error: --out: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << kProcess << ": error: " << e.what() << std::endl;
    return 1;
  }
  std::cerr << kProcess << ": " << samples.size() << " " << opt.channel << " samples, "
            << t_first << " .. " << t_last << " s; rendering " << total << " frames of " << t0
            << " .. " << t1 << " s at " << opt.fps << " fps" << std::endl;
  uvms::progress::Progress progress(kProcess, static_cast<double>(total), "frames",
                                    opt.quiet ? uvms::progress::Mode::kNone : opt.progress);
  for (long k = 0; k < first && !g_stop; ++k) maker->Skip(samples, t0 + static_cast<double>(k) / opt.fps);
  long done = first;
  for (; done < end && !g_stop; ++done) {
    const double t = t0 + static_cast<double>(done) / opt.fps;
    maker->Frame(samples, t);
    if (opt.progress_fd >= 0 && ::write(opt.progress_fd, "f", 1) < 0) {
      // The parent is gone: finish the segment anyway (it removes the parts if it failed).
    }
    const double elapsed = progress.Elapsed();
    char extra[96];
    std::snprintf(extra, sizeof(extra), ", sim t = %.1f s, %.1f frames/s", t,
                  elapsed > 0 ? (done + 1) / elapsed : 0.0);
    progress.Update(static_cast<double>(done + 1), extra);
  }
  maker->Close();
  const double wall = progress.Elapsed();
  if (!g_stop) progress.Done();
  if (g_stop) {
    std::cerr << kProcess << ": interrupted: " << done << " of " << total << " frames written"
              << std::endl;
  }
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s: wrote %s: %ld frames %dx%d at %.4g fps, %s, in %.1f s (%.1f frames/s)",
                kProcess, opt.out.c_str(), maker->frames(), opt.width, opt.height, opt.fps,
                maker->codec().c_str(), wall, wall > 0 ? maker->frames() / wall : 0.0);
  std::cerr << buf << "; " << maker->Timing() << std::endl;
  if (opt.benchmark) std::cerr << maker->Benchmark();
  return g_stop ? 130 : 0;
}

// --live: an LCM thread collects samples; this thread renders each frame once the truth past
// its time has arrived (so it can interpolate), and the rest when the stream goes idle.
class LiveCollector {
 public:
  void OnTruth(const lcm::ReceiveBuffer*, const std::string&, const uvms::truth_t* msg) {
    TruthSample s = FromMessage(*msg);
    std::lock_guard<std::mutex> lock(mu_);
    last_message_ = std::chrono::steady_clock::now();
    ++received_;
    if (!samples_.empty() && s.utime < samples_.back().utime) {
      ++out_of_order_;
      return;
    }
    samples_.push_back(std::move(s));
    cv_.notify_all();
  }
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<TruthSample> samples_;  // guarded by mu_, append only
  std::chrono::steady_clock::time_point last_message_ = std::chrono::steady_clock::now();
  long received_ = 0;
  long out_of_order_ = 0;
};

int RunLive(const Options& opt) {
  render::SceneSpec scene;
  std::unique_ptr<render::VoxelWorld> world;
  try {
    scene = LoadScene(opt);
    world = LoadWorld(opt);
  } catch (const std::exception& e) {
    std::cerr << kProcess << ": error: " << e.what() << std::endl;
    return 2;
  }
  if (world) {
    scene.spheres.clear();
    scene.boxes.clear();
  }
  const std::string url = opt.lcm_url.empty() ? bus::DefaultLcmUrl() : opt.lcm_url;
  std::unique_ptr<lcm::LCM> lcm = bus::OpenLcmOrExit(url, kProcess);
  LiveCollector collector;
  lcm->subscribe(opt.channel, &LiveCollector::OnTruth, &collector);
  std::atomic<bool> quit{false};
  std::thread receiver([&] {
    while (!quit && !g_stop) lcm->handleTimeout(100);
  });
  std::cerr << kProcess << ": live: listening for " << opt.channel << " on " << url
            << " (stop with Ctrl-C, or after " << opt.idle_timeout_s << " s without messages)"
            << std::endl;

  std::unique_ptr<FrameMaker> maker;
  std::vector<TruthSample> local;  // a copy of the samples received so far
  double t0 = 0.0;
  long done = 0;
  int rc = 0;
  bool idle = false;
  bool reached_to = false;
  // Live: no total to reach; a line every 5 s (frames, simulation time, lag behind the truth).
  const auto live_start = std::chrono::steady_clock::now();
  auto live_last = live_start;
  auto live_elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - live_start).count();
  };
  while (!g_stop) {
    {
      std::unique_lock<std::mutex> lock(collector.mu_);
      collector.cv_.wait_for(lock, std::chrono::milliseconds(100));
      for (size_t i = local.size(); i < collector.samples_.size(); ++i) {
        local.push_back(collector.samples_[i]);
      }
      const double silent = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                           collector.last_message_).count();
      idle = silent > opt.idle_timeout_s;
    }
    if (local.empty()) {
      if (idle) break;
      continue;
    }
    if (!maker) {
      t0 = opt.from_s ? std::max(*opt.from_s, local.front().time_s()) : local.front().time_s();
      Eigen::Vector3d lo, hi;
      bool any = false;
      GrowRegion(local.front(), &lo, &hi, &any);
      GrowRegion(scene, &lo, &hi, &any);
      try {
        maker = std::make_unique<FrameMaker>(opt, scene, world.get(), lo, hi, "live");
      } catch (const render::OutputError& e) {
        std::cerr << kProcess << ": error: --out: " << e.what() << std::endl;
        rc = 2;
        break;
      } catch (const std::exception& e) {
        std::cerr << kProcess << ": error: " << e.what() << std::endl;
        rc = 1;
        break;
      }
    }
    // Render every frame whose time the truth has passed (all of them once idle).
    const double t_have = local.back().time_s();
    bool finished = false;
    while (!g_stop) {
      const double t = t0 + static_cast<double>(done) / opt.fps;
      if (opt.to_s && t > *opt.to_s + 1e-9) {
        finished = true;
        break;
      }
      if (t > t_have || (t == t_have && !idle)) break;
      maker->Frame(local, t);
      ++done;
      const auto now = std::chrono::steady_clock::now();
      if (!opt.quiet && opt.progress != uvms::progress::Mode::kNone &&
          std::chrono::duration<double>(now - live_last).count() >= 5.0) {
        live_last = now;
        std::fprintf(stderr, "%s: frame %ld, sim t = %.1f s, %.1f frames/s, %.1f s of truth behind\n",
                     kProcess, done, t, done / live_elapsed(), t_have - t);
      }
    }
    reached_to = finished;
    if (finished || idle) break;
  }
  quit = true;
  receiver.join();
  if (rc != 0) return rc;
  if (!maker || done == 0) {
    if (maker) maker->Close();
    if (local.empty()) {
      std::cerr << kProcess << ": error: no " << opt.channel << " received on " << url
                << (g_stop ? " before the interrupt" : " within the idle timeout")
                << "; nothing written" << std::endl;
    } else {
      std::cerr << kProcess << ": error: " << local.size() << " " << opt.channel
                << " samples received (" << local.front().time_s() << " .. "
                << local.back().time_s() << " s), none in the --from/--to range; nothing written"
                << std::endl;
    }
    if (maker) std::remove(opt.out.c_str());
    return 2;
  }
  maker->Close();
  if (collector.out_of_order_ > 0) {
    std::cerr << kProcess << ": warning: " << collector.out_of_order_
              << " samples older than their predecessor were dropped (a second run on the bus?)"
              << std::endl;
  }
  const double wall = live_elapsed();
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s: wrote %s: %ld frames %dx%d at %.4g fps, %s, from %ld samples (%s)",
                kProcess, opt.out.c_str(), maker->frames(), opt.width, opt.height, opt.fps,
                maker->codec().c_str(), collector.received_,
                reached_to ? "--to reached" : (g_stop ? "interrupted" : "idle timeout"));
  std::cerr << buf << "; " << Duration(wall) << " wall" << std::endl;
  return 0;
}

int Main(int argc, char** argv) {
  g_argv.assign(argv, argv + argc);
  Options opt;
  try {
    opt = ParseArgs(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << kProcess << ": error: " << e.what() << "\n(see uvms_render --help)" << std::endl;
    return 2;
  }
  if (opt.help) {
    std::cout << kUsage;
    return 0;
  }
  // OpenCV's own worker threads would only compete with llvmpipe's and x264's for the cores
  // (the frame pipeline is parallel already), and they spin while waiting.
  cv::setNumThreads(0);
  // OpenCV's core links LAPACK, on Debian OpenBLAS, whose worker threads (started when the
  // library is loaded) spin in sched_yield for ~0.1 s of CPU before they sleep, competing with
  // the start-up; nothing here calls BLAS, so stop them (OpenBLAS would start them again if
  // something did). With another BLAS the symbol is absent and nothing happens.
  if (auto* shutdown = reinterpret_cast<int (*)()>(::dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"))) {
    shutdown();
  }
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  try {
    return opt.live ? RunLive(opt) : RunLog(opt);
  } catch (const std::exception& e) {
    std::cerr << kProcess << ": error: " << e.what() << std::endl;
    return 1;
  }
}

}  // namespace
}  // namespace uvms::tools

int main(int argc, char** argv) { return uvms::tools::Main(argc, argv); }
