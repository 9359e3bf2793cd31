#include "render_args.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace uvms::tools {
namespace {

namespace fs = std::filesystem;


double ParseNumber(const std::string& flag, const std::string& text) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v)) {
    throw UsageError(flag + " expects a number, got '" + text + "'");
  }
  return v;
}

int ParseInt(const std::string& flag, const std::string& text, int lo, int hi) {
  const double v = ParseNumber(flag, text);
  if (v != std::floor(v) || v < lo || v > hi) {
    throw UsageError(flag + " expects an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got '" + text + "'");
  }
  return static_cast<int>(v);
}

}  // namespace

const char kUsage[] =
    "usage: uvms_render LOG --out VIDEO.mp4 [options]\n"
    "       uvms_render --live --out VIDEO.mp4 [--lcm-url URL] [--idle-timeout S] [options]\n"
    "\n"
    "Renders the ground truth of a run (SIM_TRUTH, uvms::truth_t) into an MP4 video, off-screen\n"
    "(OpenGL through OSMesa, no display, no GPU), with a HUD. Frames are sampled at --fps in\n"
    "SIMULATION time; the truth is interpolated between the samples around each frame.\n"
    "\n"
    "  --out FILE          the video to write (required); H.264 (libx264), else MPEG-4 Part 2\n"
    "  --width W           frame width [px], even, 16..7680 (default 1280)\n"
    "  --height H          frame height [px], even, 16..4320 (default 720)\n"
    "  --fps F             frames per second of simulation time, 1..240 (default 30)\n"
    "  --camera MODE       chase (default): behind the object's direction of travel, above it;\n"
    "                      orbit: circling the object; top: straight above it, north up;\n"
    "                      fixed: one view framing start, path, goal and obstacles\n"
    "  --from T, --to T    render only simulation times T [s] in [from, to] (default: all)\n"
    "  --config FILE       scenario YAML: seabed, obstacle spheres/boxes, hull size, arm,\n"
    "                      object size, leader, goal. Default: config.yaml in the log's\n"
    "                      directory if there is one (the merged config of a run), else the\n"
    "                      project defaults (BlueROV2 Heavy hull, Reach Alpha 5 arm, 1.2 x 1.2\n"
    "                      x 0.3 m object, first vehicle leads, no goal, no obstacles)\n"
    "  --world FILE.bt     draw the occupied leaves of this OctoMap (uvms_plant --world-out)\n"
    "                      instead of the config's spheres and boxes\n"
    "  --max-voxels N      at most N OctoMap cubes; a bigger map is drawn at a coarser depth\n"
    "                      (default 200000)\n"
    "  --aa MODE           anti-aliasing: fxaa (default): edges smoothed on the finished\n"
    "                      picture; msaa: GL multisampling (--msaa samples), ~1.7x the\n"
    "                      CPU per frame with llvmpipe; none\n"
    "  --msaa N            multisample with N samples (implies --aa msaa; 0 or 1: --aa none)\n"
    "  --channel NAME      the truth channel (default SIM_TRUTH)\n"
    "  --live              render SIM_TRUTH from the bus as it arrives (e.g. from lcm-logplayer)\n"
    "                      instead of reading LOG; stops on SIGINT/SIGTERM (finalising the file)\n"
    "                      or after --idle-timeout seconds without a message (after rendering\n"
    "                      what it received)\n"
    "  --lcm-url URL       with --live (default $UVMS_LCM_URL, else udpm://239.255.76.67:7667?ttl=0)\n"
    "  --idle-timeout S    with --live: wall-clock seconds without SIM_TRUTH before stopping\n"
    "                      (default 10; counts from the start until the first message)\n"
    "  --snapshot FILE     also save the first frame rendered as an image (PNG, JPEG)\n"
    "  --raw-frames FILE   also write every frame as given to the encoder, raw I420 (Y, U, V\n"
    "                      planes of each frame, no header), to compare pictures before\n"
    "                      encoding (e.g. ffmpeg -f rawvideo -pix_fmt yuv420p -s WxH)\n"
    "  --x264-preset P     libx264 speed/size trade-off, ultrafast .. veryslow, at CRF 23\n"
    "                      (default veryfast, with subme 1 and no inter partitions; x264's\n"
    "                      own default, medium, costs ~6x the CPU)\n"
    "  --benchmark         at the end, the time per frame of each stage, wall and CPU, and\n"
    "                      the load average (docs/PERFORMANCE.md, Rendering)\n"
    "  --jobs N            render the frames in N segments, each in a process of its own, and\n"
    "                      join them without re-encoding (each starts with a keyframe; the\n"
    "                      frames are those of one pass), at least 60 frames each. Default\n"
    "                      1: one process (always with --benchmark, --snapshot,\n"
    "                      --raw-frames); 0: per core\n"
    "  --quiet             no progress lines (--progress none)\n"
    "  --progress MODE     auto (default: terminal if stderr is one, else lines), terminal\n"
    "                      (one line rewritten), lines (a line per tenth), none\n"
    "  -h, --help          this text\n"
    "\n"
    "Colours: leader blue, followers orange, object yellow, goal green (wireframe), obstacles\n"
    "red (configured ones turn translucent when they stand between the camera and the\n"
    "object), object trail pale cyan, water current cyan arrow (5 m per m/s, 2 m above the\n"
    "object); soft shadows straight below on the seabed (or on a reference grid 3 m below\n"
    "the deepest body when no seabed is configured).\n"
    "Progress (frames done of total, rendering rate, time left) goes to stderr once a second.\n"
    "\n"
    "Exit codes: 0 written; 1 rendering or encoding failed; 2 bad arguments, log missing or\n"
    "unreadable, no SIM_TRUTH in the log (or none received live), bad config or world file,\n"
    "--out not writable;\n"
    "3 LCM could not be opened (--live); 130 a LOG render interrupted by SIGINT/SIGTERM (the\n"
    "frames so far are a valid file; with --live the signal is the normal stop, exit 0).\n";

Options ParseArgs(int argc, char** argv) {
  Options o;
  std::vector<std::string> args(argv + 1, argv + argc);
  for (size_t i = 0; i < args.size(); ++i) {
    std::string a = args[i];
    std::optional<std::string> inline_value;
    if (a.rfind("--", 0) == 0 && a.find('=') != std::string::npos) {
      inline_value = a.substr(a.find('=') + 1);
      a = a.substr(0, a.find('='));
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    auto no_value = [&]() {
      if (inline_value) throw UsageError(a + " takes no value");
    };
    if (a == "-h" || a == "--help") {
      o.help = true;
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--width") {
      o.width = ParseInt(a, value(), 16, 7680);
    } else if (a == "--height") {
      o.height = ParseInt(a, value(), 16, 4320);
    } else if (a == "--fps") {
      o.fps = ParseNumber(a, value());
      if (!(o.fps >= 1.0 && o.fps <= 240.0)) throw UsageError("--fps must be in [1, 240]");
    } else if (a == "--camera") {
      const std::string v = value();
      const auto mode = render::ParseCameraMode(v);
      if (!mode) throw UsageError("--camera must be chase, orbit, top or fixed, got '" + v + "'");
      o.camera = *mode;
    } else if (a == "--from") {
      o.from_s = ParseNumber(a, value());
    } else if (a == "--to") {
      o.to_s = ParseNumber(a, value());
    } else if (a == "--config") {
      o.config = value();
    } else if (a == "--world") {
      o.world = value();
    } else if (a == "--max-voxels") {
      o.max_voxels = static_cast<size_t>(ParseInt(a, value(), 1, 50000000));
    } else if (a == "--msaa") {
      o.msaa = ParseInt(a, value(), 0, 16);
      o.aa = o.msaa > 1 ? Options::Aa::kMsaa : Options::Aa::kNone;
    } else if (a == "--aa") {
      const std::string v = value();
      if (v == "fxaa") {
        o.aa = Options::Aa::kFxaa;
      } else if (v == "msaa") {
        o.aa = Options::Aa::kMsaa;
        if (o.msaa <= 1) o.msaa = 4;
      } else if (v == "none") {
        o.aa = Options::Aa::kNone;
      } else {
        throw UsageError("--aa must be fxaa, msaa or none, got '" + v + "'");
      }
    } else if (a == "--channel") {
      o.channel = value();
      if (o.channel.empty()) throw UsageError("--channel needs a name");
    } else if (a == "--live") {
      no_value();
      o.live = true;
    } else if (a == "--lcm-url") {
      o.lcm_url = value();
    } else if (a == "--idle-timeout") {
      o.idle_timeout_s = ParseNumber(a, value());
      if (!(o.idle_timeout_s > 0.0)) throw UsageError("--idle-timeout must be > 0 [s]");
    } else if (a == "--snapshot") {
      o.snapshot = value();
    } else if (a == "--raw-frames") {
      o.raw_frames = value();
      if (o.raw_frames.empty()) throw UsageError("--raw-frames needs a file name");
    } else if (a == "--x264-preset") {
      o.x264_preset = value();
      static const std::vector<std::string> kPresets = {
          "ultrafast", "superfast", "veryfast", "faster", "fast",
          "medium",    "slow",      "slower",   "veryslow"};
      if (std::find(kPresets.begin(), kPresets.end(), o.x264_preset) == kPresets.end()) {
        throw UsageError("--x264-preset must be one of ultrafast superfast veryfast faster fast "
                         "medium slow slower veryslow, got '" + o.x264_preset + "'");
      }
    } else if (a == "--benchmark") {
      no_value();
      o.benchmark = true;
    } else if (a == "--jobs") {
      o.jobs = ParseInt(a, value(), 0, 64);
    } else if (a == "--segment") {
      const std::string v = value();
      const size_t colon = v.find(':');
      long k0 = -1, k1 = -1;
      try {
        if (colon != std::string::npos) {
          k0 = std::stol(v.substr(0, colon));
          k1 = std::stol(v.substr(colon + 1));
        }
      } catch (const std::exception&) {
        k0 = k1 = -1;
      }
      if (k0 < 0 || k1 <= k0) throw UsageError("--segment expects K0:K1 with 0 <= K0 < K1, got '" + v + "'");
      o.segment = std::make_pair(k0, k1);
    } else if (a == "--progress-fd") {
      o.progress_fd = ParseInt(a, value(), 0, 1 << 20);
    } else if (a == "--quiet") {
      no_value();
      o.quiet = true;
    } else if (a == "--progress") {
      const std::string m = value();
      if (!uvms::progress::ParseMode(m, &o.progress)) {
        throw UsageError("--progress must be auto, terminal, lines or none, got '" + m + "'");
      }
    } else if (a.size() > 1 && a[0] == '-') {
      throw UsageError("unknown option '" + a + "'");
    } else if (o.log.empty()) {
      o.log = a;
    } else {
      throw UsageError("unexpected argument '" + a + "' (one LOG only)");
    }
  }
  if (o.help) return o;
  if (o.out.empty()) throw UsageError("--out VIDEO.mp4 is required");
  if (o.live && !o.log.empty()) throw UsageError("give either LOG or --live, not both");
  if (!o.live && o.log.empty()) throw UsageError("give a LOG file (or --live)");
  if (!o.live && (!o.lcm_url.empty())) throw UsageError("--lcm-url needs --live");
  if (o.width % 2 != 0 || o.height % 2 != 0) {
    throw UsageError("--width and --height must be even (H.264 4:2:0), got " +
                     std::to_string(o.width) + "x" + std::to_string(o.height));
  }
  if (o.from_s && o.to_s && !(*o.from_s < *o.to_s)) {
    throw UsageError("--from must be before --to");
  }
  const fs::path parent = fs::absolute(fs::path(o.out)).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    throw UsageError("--out " + o.out + ": directory " + parent.string() + " does not exist");
  }
  return o;
}

}  // namespace uvms::tools
