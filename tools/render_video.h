#pragma once
/// @file
/// The 2-D part of a rendered frame and its file: the HUD (OpenCV text over the GL picture)
/// and an MP4 writer (libavformat + libavcodec directly: H.264 through libx264 with a chosen
/// preset, else MPEG-4 Part 2). OpenCV 4.6's VideoWriter cannot choose the x264 preset (it
/// opens the encoder without options; OPENCV_FFMPEG_WRITER_OPTIONS only reaches its hardware
/// acceleration choice), and x264's default preset cost more CPU per frame than the GL scene.
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

namespace uvms::tools::render {

/// What the HUD shows. Values that are not known are left empty and not printed.
struct HudInfo {
  double sim_time_s = 0.0;                     ///< [s]
  std::optional<double> goal_error_m;          ///< |p_WO - goal| [m]
  double min_clearance_m = 0.0;                ///< [m]
  int collision_count = 0;                     ///< [-]
  double current_speed_m_s = 0.0;              ///< |current| [m/s]
  std::string camera;                          ///< camera mode name
  std::string title;                           ///< e.g. the scenario or log name
  std::string leader_name;                     ///< legend: the leader's name
  /// Vehicle name labels at pixel positions (x right, y down); is_leader picks the colour.
  struct Label {
    std::string text;
    cv::Point2f px;
    bool is_leader = false;
  };
  std::vector<Label> labels;
};

/// Draws the HUD onto a frame (8-bit BGR, or RGBA when `rgba`): a translucent panel top left
/// with sim time, the object's distance to the goal, the min clearance, the collision count
/// (red when > 0) and the current; the camera and title top right; a colour legend bottom
/// left; vehicle labels. Sizes scale with the frame height.
/// `cache` (optional): text rendered once as coverage masks and blended (the same picture up
/// to rounding; most of the HUD's text repeats from frame to frame).
struct HudCache {
  struct Key {
    std::string text;
    int font = 0;
    double scale = 0.0;
    int thick = 0;
    bool operator<(const Key& o) const;
  };
  struct Mask {
    cv::Mat mask;   ///< 8-bit coverage, as putText draws the text in white on black
    cv::Point org;  ///< the text's origin (putText's org) in the mask
  };
  std::map<Key, Mask> masks;
};
void DrawHud(const HudInfo& hud, cv::Mat* frame, bool rgba = false, HudCache* cache = nullptr);

/// Anti-aliasing on the finished picture (after FXAA, T. Lottes, NVIDIA 2009): where the local
/// luma contrast is high, finds the edge's direction, walks along it to both ends of the
/// stair step, and blends each pixel with its neighbour across the edge by its distance to
/// the nearer end (plus a term for single-pixel features). Costs a fraction of llvmpipe's 4x
/// multisampling. `scratch`: images kept between calls (no allocation per frame).
struct EdgeScratch {
  cv::Mat luma;  ///< the frame's luma
  cv::Mat mask;  ///< one row: the candidates of the row being smoothed
  struct Write {
    int x, y;
    uint8_t rgb[3];
  };
  std::vector<Write> writes;
};
void SmoothEdges(cv::Mat* rgba, EdgeScratch* scratch);

/// The output file cannot be created (bad input: exit 2).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Time spent per frame in the sink's worker thread (wall and that thread's CPU) [s], summed.
struct SinkTiming {
  double smooth_s = 0.0, smooth_cpu_s = 0.0;    ///< SmoothEdges
  double hud_s = 0.0, hud_cpu_s = 0.0;          ///< DrawHud
  double convert_s = 0.0, convert_cpu_s = 0.0;  ///< RGBA -> YUV 4:2:0
  double encode_s = 0.0, encode_cpu_s = 0.0;    ///< encoder + muxer (x264's own threads apart)
};

/// An MP4 file being written. Frames (RGBA, top row first, with the HUD to draw on them) are
/// queued to a worker thread that smooths edges, draws the HUD, converts and encodes, so that all of it runs
/// while the next frame is rendered. Buffers circulate: take one with Buffer(), fill it, pass
/// it to Write(); no allocation per frame.
class VideoSink {
 public:
  /// @param x264_preset libx264 preset (ultrafast .. veryslow); CRF 23 in every case.
  /// @param snapshot if not empty, the first frame (with its HUD) is also saved there.
  /// @param smooth_edges run SmoothEdges on each frame before its HUD is drawn.
  /// @throws OutputError when the file cannot be created; std::runtime_error when no encoder
  ///         opens.
  VideoSink(const std::string& path, double fps, int width, int height,
            const std::string& x264_preset, const std::string& snapshot, bool smooth_edges);
  ~VideoSink();
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;
  /// A width x height RGBA buffer to fill (blocks while all buffers are queued).
  cv::Mat Buffer();
  /// Queues a frame taken from Buffer() and its HUD.
  void Write(cv::Mat rgba, HudInfo hud);
  /// Encodes what is queued, flushes the encoder and finalises the file (idempotent; also
  /// done by the destructor). @throws std::runtime_error if encoding or writing failed.
  void Close();
  const std::string& codec() const { return codec_; }  ///< e.g. "H.264 (libx264, veryfast, subme=1:partitions=none)"
  long frames() const { return frames_; }               ///< frames written (queued)
  SinkTiming timing() const;
  /// Also appends every frame, exactly as given to the encoder (I420: Y, U, V planes, no
  /// padding), to `path` (uvms_render --raw-frames: compare pictures before encoding). Call
  /// before the first Write(). @throws std::runtime_error (naming --raw-frames) when the file
  /// cannot be created.
  void SetRawFrames(const std::string& path);

 private:
  struct Encoder;
  void Work();
  std::unique_ptr<Encoder> enc_;
  std::string codec_;
  std::string snapshot_;
  bool smooth_edges_ = false;
  int width_ = 0, height_ = 0;
  long frames_ = 0;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::pair<cv::Mat, HudInfo>> queue_;  // guarded by mu_
  std::vector<cv::Mat> free_;                       // guarded by mu_
  int buffers_ = 0;                                 // guarded by mu_: allocated so far
  bool closing_ = false;                            // guarded by mu_
  bool closed_ = false;                             // guarded by mu_
  std::string error_;                               // guarded by mu_: first failure
  std::FILE* raw_ = nullptr;                        // SetRawFrames (before the first Write)
  SinkTiming timing_;                               // guarded by mu_
  std::thread worker_;
};

/// Joins MP4 files of one H.264 stream each, written by VideoSink with the same size, rate and
/// encoder settings (so the same SPS/PPS), into one MP4 without re-encoding: every part starts
/// with a keyframe (each was its own encoder), and part i's timestamps are moved by
/// first_frame[i] frame periods at `fps`. Throws std::runtime_error naming the part at fault.
void ConcatMp4(const std::vector<std::string>& parts, const std::vector<long>& first_frame, double fps,
               const std::string& path);

}  // namespace uvms::tools::render
