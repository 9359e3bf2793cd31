// uvms_render's command line: the options, their parsing and checks, and the usage text
// (`uvms_render --help`).
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "render_scene.h"
#include "uvms/bus/channels.h"
#include "uvms/common/progress.h"

namespace uvms::tools {

using render::CameraMode;

// The text of `uvms_render --help`.
extern const char kUsage[];

// A bad command line: the message names the option; uvms_render exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string log;
  std::string out;
  std::string config;
  std::string world;
  std::string channel = bus::kTruthChannel;
  std::string lcm_url;
  std::string snapshot;
  std::string raw_frames;  ///< --raw-frames FILE: the frames as given to the encoder (I420)
  std::string x264_preset = "veryfast";
  bool benchmark = false;
  int width = 1280;
  int height = 720;
  double fps = 30.0;
  CameraMode camera = CameraMode::kChase;
  std::optional<double> from_s, to_s;
  bool live = false;
  double idle_timeout_s = 10.0;
  size_t max_voxels = 200000;
  int msaa = 4;         // samples with aa == kMsaa
  enum class Aa { kFxaa, kMsaa, kNone } aa = Aa::kFxaa;
  bool quiet = false;
  /// --jobs N: render the frames in N contiguous segments, each by a process of its own, and
  /// join them without re-encoding (1, the default: one process, one stream; 0: one per core).
  /// On the 2-core machine one process already keeps both cores busy (llvmpipe's threads, the
  /// sink's, x264's), so the default stays 1 (docs/PERFORMANCE.md, "Results now").
  int jobs = 1;
  /// --segment K0:K1 (internal, set by the parent of --jobs): render only frames [K0, K1) of
  /// the range, after stepping the camera and the trail through the frames before K0.
  std::optional<std::pair<long, long>> segment;
  int progress_fd = -1;  ///< --progress-fd FD (internal): a byte per frame written
  uvms::progress::Mode progress = uvms::progress::AutoMode();  ///< --progress
  bool help = false;
};

// Parses argv; throws UsageError naming the option at fault (also when --out's directory does
// not exist).
Options ParseArgs(int argc, char** argv);

}  // namespace uvms::tools
