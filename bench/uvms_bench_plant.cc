// uvms_bench_plant: wall-clock cost of one physics step of the plant (our hydrodynamics plus
// Bullet's stepSimulation) for the paper's 4-UVMS scene and for generated teams of N UVMSs.
//
// Each scene runs in its own child process (fork), so that its peak RSS is its own. Per scene:
// build the Plant, run `--warmup` steps, then `--repeats` timed blocks of `--steps` steps each;
// the figure is the median over the blocks of (block wall time / steps). The split into
// hydrodynamics, Bullet and bookkeeping comes from Plant's profiling counters
// (Plant::EnableProfiling), summed over the timed blocks.
//
// Commands: every vehicle holds small constant thrusts (2 N forward on each horizontal
// thruster pair, 1 N down on the verticals), so that the team moves and the grasp constraints
// carry load, as in a run.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "uvms/common/cpu_time.h"
#include "uvms/config/config.h"
#include "uvms/plant/plant.h"
#include "uvms/plant/plant_config.h"

namespace {

using uvms::plant::Plant;
using uvms::plant::PlantConfig;

constexpr const char* kUsage =
    "usage: uvms_bench_plant [--config SCENARIO.yaml] [--teams 1,2,4,8,16] [--steps N]\n"
    "                        [--repeats R] [--warmup W] [--solver-iterations K]\n"
    "  --config   the paper's scene (default: config/scenarios/paper_4uvms.yaml of the source\n"
    "             tree); its models, water, current and world are also used for the teams\n"
    "  --teams    team sizes to generate (comma separated; 0 = none)\n"
    "  --steps    physics steps per timed block (default 2000)\n"
    "  --repeats  timed blocks per scene (default 5); the median block is reported\n"
    "  --warmup   untimed steps before the first block (default 500)\n"
    "  --solver-iterations  override sim.solver_iterations (default: the scenario's)\n"
    "  --grasp-solver direct|bullet  override sim.grasp_solver (default: the scenario's)\n";

struct Options {
  std::string config = std::string(UVMS_SOURCE_DIR) + "/config/scenarios/paper_4uvms.yaml";
  std::vector<int> teams = {1, 2, 4, 8, 16};
  int steps = 2000;
  int repeats = 5;
  int warmup = 500;
  int solver_iterations = -1;
  std::string grasp_solver;
};

// A team of n UVMSs around a square object of side L (the paper's frame scaled so that
// neighbouring grasp points are at least 0.8 m apart along the perimeter: L = max(1.2, 0.2 n)
// m), grasp points evenly spaced along the perimeter at mid-height, starting at a corner;
// every vehicle faces the object's centre. Mass, volume, added mass and damping of the object
// scale with its plan area (an open frame of the same construction).
PlantConfig MakeTeam(const PlantConfig& base, int n) {
  PlantConfig c = base;
  c.name = "team_" + std::to_string(n);
  const double L = std::max(1.2, 0.2 * n);
  const double s = (L / 1.2) * (L / 1.2);
  c.object.present = true;
  c.object.size_m = Eigen::Vector3d(L, L, base.object.size_m.z());
  auto& h = c.object.hydro;
  h.mass = base.object.hydro.mass * s;
  h.volume = base.object.hydro.volume * s;
  h.added_mass_diag = base.object.hydro.added_mass_diag * s;
  h.linear_damping = base.object.hydro.linear_damping * s;
  h.quadratic_damping = base.object.hydro.quadratic_damping * s;
  const Eigen::Vector3d& sz = c.object.size_m;
  h.inertia_diag_G = h.mass / 12.0 *
                     Eigen::Vector3d(sz.y() * sz.y() + sz.z() * sz.z(), sz.x() * sz.x() + sz.z() * sz.z(),
                                     sz.x() * sz.x() + sz.y() * sz.y());
  c.vehicles.clear();
  for (int i = 0; i < n; ++i) {
    uvms::plant::VehicleSpec v;
    v.name = "UVMS" + std::to_string(i);
    v.role = i == 0 ? "leader" : "follower";
    v.joints_rad = base.arm.nominal_joints_rad;
    v.heading_rad = std::nan("");  // face the centre
    // Arc length along the perimeter, from the corner (+L/2, +L/2) going toward -y.
    const double u = (n == 1 ? 0.125 : static_cast<double>(i) / n) * 4.0 * L;
    const double side = std::floor(u / L), t = u - side * L, a = 0.5 * L;
    Eigen::Vector3d p;
    if (side == 0) p = Eigen::Vector3d(a, a - t, 0);
    else if (side == 1) p = Eigen::Vector3d(a - t, -a, 0);
    else if (side == 2) p = Eigen::Vector3d(-a, -a + t, 0);
    else p = Eigen::Vector3d(-a + t, a, 0);
    v.grasp_point_O = p;
    c.vehicles.push_back(v);
  }
  return c;
}

using uvms::cpu::ThreadSeconds;

struct Result {
  double us_per_step = 0;      // median over blocks, wall clock
  double cpu_us_per_step = 0;  // median over blocks, this thread's CPU time
  double hydro_us = 0, bullet_us = 0, grasp_us = 0, other_us = 0;
  double build_ms = 0;
  long peak_rss_kb = 0;
  double max_grasp_error_m = 0;
  int bodies = 0;
};

Result RunScene(const PlantConfig& cfg, const Options& o) {
  Result r;
  const auto t0 = std::chrono::steady_clock::now();
  Plant plant(cfg);
  r.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // A steady command: the first four (horizontal) thrusters 2, 2, -2, -2 N, the rest 1 N.
  for (int v = 0; v < plant.num_vehicles(); ++v) {
    Eigen::VectorXd thrust = Eigen::VectorXd::Ones(plant.num_thrusters(v));
    for (int i = 0; i < 4 && i < thrust.size(); ++i) thrust(i) = i < 2 ? 2.0 : -2.0;
    plant.SetCommand(v, thrust, Eigen::VectorXd::Zero(plant.num_joints(v)));
  }
  plant.Advance(o.warmup, nullptr);
  std::vector<double> blocks, cpu_blocks;
  plant.EnableProfiling(true);
  for (int k = 0; k < o.repeats; ++k) {
    const double c0 = ThreadSeconds();
    const auto b0 = std::chrono::steady_clock::now();
    plant.Advance(o.steps, nullptr);
    blocks.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - b0).count() /
                     o.steps);
    cpu_blocks.push_back((ThreadSeconds() - c0) * 1e6 / o.steps);
  }
  const auto prof = plant.Profile();
  std::sort(blocks.begin(), blocks.end());
  std::sort(cpu_blocks.begin(), cpu_blocks.end());
  r.us_per_step = blocks[blocks.size() / 2];
  r.cpu_us_per_step = cpu_blocks[cpu_blocks.size() / 2];
  if (prof.steps > 0) {
    r.hydro_us = prof.hydro_s * 1e6 / prof.steps;
    r.bullet_us = prof.bullet_s * 1e6 / prof.steps;
    r.grasp_us = prof.grasp_s * 1e6 / prof.steps;
    r.other_us = prof.other_s * 1e6 / prof.steps;
  }
  r.max_grasp_error_m = plant.Truth().max_grasp_error;
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  r.peak_rss_kb = ru.ru_maxrss;
  return r;
}

// Runs the scene in a child process; returns false if the child failed.
bool RunIsolated(const PlantConfig& cfg, const Options& o, Result* out) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    close(fd[0]);
    int code = 0;
    try {
      const Result r = RunScene(cfg, o);
      if (write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) code = 1;
    } catch (const std::exception& e) {
      std::cerr << "uvms_bench_plant: " << cfg.name << ": " << e.what() << std::endl;
      code = 1;
    }
    close(fd[1]);
    _exit(code);
  }
  close(fd[1]);
  Result r;
  const ssize_t n = read(fd[0], &r, sizeof r);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (n != static_cast<ssize_t>(sizeof r) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return false;
  *out = r;
  return true;
}

std::string CpuModel() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown";
}

bool ParseInt(const char* s, int lo, int* out) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (*s == '\0' || *end != '\0' || v < lo || v > 100000000) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    auto bad = [&](const std::string& what) {
      std::cerr << "uvms_bench_plant: error: " << what << "\n" << kUsage;
      return 2;
    };
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--config" && has_value) {
      o.config = argv[++i];
    } else if (a == "--teams" && has_value) {
      o.teams.clear();
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) {
        int n = 0;
        if (!ParseInt(item.c_str(), 0, &n) || n > 64) return bad("--teams expects sizes 0..64, got '" + item + "'");
        if (n > 0) o.teams.push_back(n);
      }
    } else if (a == "--steps" && has_value) {
      if (!ParseInt(argv[++i], 1, &o.steps)) return bad("--steps expects an integer >= 1");
    } else if (a == "--repeats" && has_value) {
      if (!ParseInt(argv[++i], 1, &o.repeats)) return bad("--repeats expects an integer >= 1");
    } else if (a == "--warmup" && has_value) {
      if (!ParseInt(argv[++i], 0, &o.warmup)) return bad("--warmup expects an integer >= 0");
    } else if (a == "--grasp-solver" && has_value) {
      o.grasp_solver = argv[++i];
      if (o.grasp_solver != "direct" && o.grasp_solver != "bullet") return bad("--grasp-solver expects direct or bullet");
    } else if (a == "--solver-iterations" && has_value) {
      if (!ParseInt(argv[++i], 1, &o.solver_iterations)) return bad("--solver-iterations expects an integer >= 1");
    } else {
      return bad("unknown or incomplete argument '" + a + "'");
    }
  }

  PlantConfig paper;
  try {
    paper = uvms::plant::LoadPlantConfig(uvms::config::Node::LoadFile(o.config));
  } catch (const std::exception& e) {
    std::cerr << "uvms_bench_plant: config error: " << e.what() << std::endl;
    return 2;
  }
  if (o.solver_iterations > 0) paper.sim.solver_iterations = o.solver_iterations;
  if (!o.grasp_solver.empty()) paper.sim.grasp_solver = o.grasp_solver;

  std::printf("# uvms_bench_plant: %s\n", o.config.c_str());
  std::printf("# machine: %ld cores online, %s\n", sysconf(_SC_NPROCESSORS_ONLN), CpuModel().c_str());
  std::printf("# physics step %.4g s, solver iterations %d, %d warm-up steps, median of %d blocks of %d steps\n",
              paper.sim.physics_step_s, paper.sim.solver_iterations, o.warmup, o.repeats, o.steps);
  std::printf("# grasp solver: %s\n", paper.sim.grasp_solver.c_str());
  std::printf("# us/step: median wall time per step; cpu: median CPU time of the thread per step; hydro, bullet,\n"
              "# grasps, other: wall-time split of the step (Plant::Profile), averaged over the timed blocks\n");
  std::printf("%-14s %6s %10s %9s %9s %9s %9s %9s %9s %10s %12s\n", "scene", "UVMSs", "us/step", "cpu", "hydro",
              "bullet", "grasps", "other", "build_ms", "rss_MB", "grasp_err_m");
  std::vector<std::pair<std::string, PlantConfig>> scenes;
  scenes.emplace_back(paper.name, paper);
  for (int n : o.teams) scenes.emplace_back("team_" + std::to_string(n), MakeTeam(paper, n));
  int failures = 0;
  for (const auto& [name, cfg] : scenes) {
    Result r;
    if (!RunIsolated(cfg, o, &r)) {
      std::printf("%-14s %6zu   FAILED (see stderr)\n", name.c_str(), cfg.vehicles.size());
      ++failures;
      continue;
    }
    std::printf("%-14s %6zu %10.1f %9.1f %9.1f %9.1f %9.1f %9.1f %9.1f %10.1f %12.2e\n", name.c_str(),
                cfg.vehicles.size(), r.us_per_step, r.cpu_us_per_step, r.hydro_us, r.bullet_us, r.grasp_us,
                r.other_us, r.build_ms, r.peak_rss_kb / 1024.0, r.max_grasp_error_m);
    std::fflush(stdout);
  }
  return failures == 0 ? 0 : 1;
}
