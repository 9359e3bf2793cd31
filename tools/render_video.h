#pragma once
/// @file
/// The 2-D part of a rendered frame and its file: the HUD (OpenCV text over the GL picture)
/// and an MP4 writer (OpenCV's FFmpeg backend, H.264 'avc1', else MPEG-4 Part 2 'mp4v').
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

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

/// Draws the HUD onto a BGR frame: a translucent panel top left with sim time, the object's
/// distance to the goal, the min clearance, the collision count (red when > 0) and the
/// current; the camera and title top right; a colour legend bottom left; vehicle labels.
/// Sizes scale with the frame height.
void DrawHud(const HudInfo& hud, cv::Mat* bgr);

/// An MP4 file being written. Tries H.264 ('avc1') first; if the backend refuses it, says so
/// on stderr and uses MPEG-4 Part 2 ('mp4v'). Frames are encoded on a worker thread (a queue
/// of a few frames), so that the encoder runs while the next frame is rendered.
class VideoSink {
 public:
  /// @throws std::runtime_error when no codec can be opened for `path`.
  VideoSink(const std::string& path, double fps, int width, int height);
  ~VideoSink();
  VideoSink(const VideoSink&) = delete;
  VideoSink& operator=(const VideoSink&) = delete;
  /// Queues a copy of the frame (blocks while the queue is full).
  void Write(const cv::Mat& bgr);
  /// Encodes what is queued and finalises the file (idempotent; also done by the destructor).
  void Close();
  const std::string& codec() const { return codec_; }  ///< "H.264 (avc1)" or "MPEG-4 (mp4v)"
  long frames() const { return frames_; }  ///< frames written (queued)
  double encode_seconds() const;           ///< wall time the worker spent encoding [s]

 private:
  void Work();
  cv::VideoWriter writer_;
  std::string codec_;
  long frames_ = 0;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<cv::Mat> queue_;  // guarded by mu_
  bool closing_ = false;       // guarded by mu_
  double encode_s_ = 0.0;      // guarded by mu_
  std::thread worker_;
};

}  // namespace uvms::tools::render
