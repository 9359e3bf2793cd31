#include "render_video.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace uvms::tools::render {
namespace {

// BGR colours of the HUD (the GL scene's leader blue and follower orange, text white).
const cv::Scalar kText(245, 245, 245);
const cv::Scalar kDim(200, 215, 220);
const cv::Scalar kAlarm(60, 60, 255);
const cv::Scalar kLeader(242, 107, 38);
const cv::Scalar kFollower(31, 140, 250);
const cv::Scalar kGoal(115, 255, 64);
const cv::Scalar kObject(46, 209, 250);

// Darkens a rectangle of the frame by half (a translucent panel behind text).
void Panel(const cv::Rect& r, cv::Mat* bgr) {
  const cv::Rect clipped = r & cv::Rect(0, 0, bgr->cols, bgr->rows);
  if (clipped.area() <= 0) return;
  cv::Mat roi = (*bgr)(clipped);
  roi.convertTo(roi, -1, 0.45, 0.0);
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

}  // namespace

void DrawHud(const HudInfo& hud, cv::Mat* bgr) {
  const double k = bgr->rows / 720.0;  // 1 at 720p
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double scale = 0.62 * k;
  const int thick = std::max(1, static_cast<int>(std::lround(1.6 * k)));
  const int line = std::max(10, static_cast<int>(std::lround(30 * k)));
  const int pad = std::max(4, static_cast<int>(std::lround(12 * k)));

  struct Row {
    std::string text;
    cv::Scalar colour;
  };
  std::vector<Row> rows;
  rows.push_back({"t = " + Fixed(hud.sim_time_s, 1) + " s", kText});
  if (hud.goal_error_m) rows.push_back({"object to goal: " + Fixed(*hud.goal_error_m, 2) + " m", kText});
  rows.push_back({"min clearance: " + Fixed(hud.min_clearance_m, 2) + " m",
                  hud.min_clearance_m <= 0.0 ? kAlarm : kText});
  rows.push_back({"collisions: " + std::to_string(hud.collision_count),
                  hud.collision_count > 0 ? kAlarm : kText});
  rows.push_back({"current: " + Fixed(hud.current_speed_m_s, 2) + " m/s", kDim});

  int width = 0;
  for (const Row& r : rows) {
    int base = 0;
    width = std::max(width, cv::getTextSize(r.text, font, scale, thick, &base).width);
  }
  Panel(cv::Rect(pad / 2, pad / 2, width + 2 * pad, static_cast<int>(rows.size()) * line + pad),
        bgr);
  for (size_t i = 0; i < rows.size(); ++i) {
    cv::putText(*bgr, rows[i].text, cv::Point(pad + pad / 2, pad / 2 + (static_cast<int>(i) + 1) * line - line / 4),
                font, scale, rows[i].colour, thick, cv::LINE_AA);
  }

  // Top right: title and camera.
  const std::string right = (hud.title.empty() ? "" : hud.title + "  ") + "camera: " + hud.camera;
  int base = 0;
  const cv::Size rs = cv::getTextSize(right, font, 0.85 * scale, thick, &base);
  Panel(cv::Rect(bgr->cols - rs.width - 2 * pad - pad / 2, pad / 2, rs.width + 2 * pad, line + pad / 2),
        bgr);
  cv::putText(*bgr, right, cv::Point(bgr->cols - rs.width - pad - pad / 2, pad / 2 + line - line / 4),
              font, 0.85 * scale, kDim, thick, cv::LINE_AA);

  // Bottom left: legend.
  struct Entry {
    std::string text;
    cv::Scalar colour;
  };
  const std::vector<Entry> legend = {
      {"leader" + (hud.leader_name.empty() ? std::string() : " " + hud.leader_name), kLeader},
      {"followers", kFollower},
      {"object", kObject},
      {"goal", kGoal}};
  const double ls = 0.8 * scale;
  int x = pad;
  const int y = bgr->rows - pad;
  const int box = std::max(6, static_cast<int>(std::lround(14 * k)));
  int total = 0;
  for (const Entry& e : legend) {
    total += box + pad / 2 + cv::getTextSize(e.text, font, ls, thick, &base).width + pad;
  }
  Panel(cv::Rect(pad / 2, y - box - pad / 2 - 2, total + pad, box + pad + 4), bgr);
  for (const Entry& e : legend) {
    cv::rectangle(*bgr, cv::Rect(x, y - box, box, box), e.colour, cv::FILLED);
    x += box + pad / 2;
    cv::putText(*bgr, e.text, cv::Point(x, y), font, ls, kText, thick, cv::LINE_AA);
    x += cv::getTextSize(e.text, font, ls, thick, &base).width + pad;
  }

  // Vehicle labels, just above and right of each hull.
  const double lbs = 0.7 * scale;
  for (const HudInfo::Label& l : hud.labels) {
    const cv::Point p(static_cast<int>(l.px.x) + pad / 2, static_cast<int>(l.px.y) - pad / 2);
    cv::putText(*bgr, l.text, p, font, lbs, cv::Scalar(0, 0, 0), thick + 2, cv::LINE_AA);
    cv::putText(*bgr, l.text, p, font, lbs, l.is_leader ? kLeader : kFollower, thick, cv::LINE_AA);
  }
}

VideoSink::VideoSink(const std::string& path, double fps, int width, int height) {
  const cv::Size size(width, height);
  if (writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size,
                   true)) {
    codec_ = "H.264 (avc1)";
  } else {
    std::cerr << "uvms_render: warning: the FFmpeg backend refused H.264 ('avc1') for " << path
              << "; writing MPEG-4 Part 2 ('mp4v') instead (H.264 needs libavcodec with "
                 "libx264)\n";
    if (!writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                      size, true)) {
      throw std::runtime_error("cannot open " + path + " for writing with OpenCV's FFmpeg "
                               "backend (neither 'avc1' nor 'mp4v'); is libopencv-videoio built "
                               "with FFmpeg, and is the directory writable?");
    }
    codec_ = "MPEG-4 (mp4v)";
  }
  worker_ = std::thread(&VideoSink::Work, this);
}

VideoSink::~VideoSink() { Close(); }

void VideoSink::Work() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return closing_ || !queue_.empty(); });
    if (queue_.empty()) break;  // closing and drained
    cv::Mat frame = std::move(queue_.front());
    queue_.pop_front();
    cv_.notify_all();
    lock.unlock();
    const auto t0 = std::chrono::steady_clock::now();
    writer_.write(frame);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    lock.lock();
    encode_s_ += dt;
  }
}

void VideoSink::Write(const cv::Mat& bgr) {
  constexpr size_t kMaxQueued = 3;
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return queue_.size() < kMaxQueued; });
  queue_.push_back(bgr.clone());
  ++frames_;
  cv_.notify_all();
}

void VideoSink::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (writer_.isOpened()) writer_.release();
}

double VideoSink::encode_seconds() const {
  std::lock_guard<std::mutex> lock(mu_);
  return encode_s_;
}

}  // namespace uvms::tools::render
