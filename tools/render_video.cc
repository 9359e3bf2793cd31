#include "render_video.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iostream>
#include <stdexcept>
#include <tuple>

#include <opencv2/imgproc.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
}

#include "uvms/common/cpu_time.h"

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

// cv::putText, or (with a cache) the same text as a coverage mask rendered once by putText
// and blended onto the frame: putText's anti-aliased strokes are successive "over" blends
// towards the colour, which compose into one blend by the accumulated coverage, so the result
// equals putText's up to rounding (+-1 grey level on the text's edge pixels). A mask is
// reused while its text, font, scale and thickness stay the same (the titles, the legend, the
// vehicle labels, and the HUD rows whose values did not change), so most frames draw no text.
void Text(cv::Mat* img, const std::string& text, cv::Point org, int font, double scale,
          const cv::Scalar& colour, int thick, HudCache* cache) {
  if (cache == nullptr) {
    cv::putText(*img, text, org, font, scale, colour, thick, cv::LINE_AA);
    return;
  }
  HudCache::Key key{text, font, scale, thick};
  auto it = cache->masks.find(key);
  if (it == cache->masks.end()) {
    if (cache->masks.size() >= 512) cache->masks.clear();  // values seen once: start afresh
    int base = 0;
    const cv::Size size = cv::getTextSize(text, font, scale, thick, &base);
    // Generous margins: strokes' round ends and some glyphs reach beyond the text box.
    const int margin = thick + 4 + size.height / 2;
    HudCache::Mask m;
    m.org = cv::Point(margin, margin + size.height);
    m.mask = cv::Mat::zeros(size.height + base + 2 * margin, size.width + 2 * margin, CV_8UC1);
    cv::putText(m.mask, text, m.org, font, scale, cv::Scalar(255), thick, cv::LINE_AA);
    it = cache->masks.emplace(std::move(key), std::move(m)).first;
  }
  const HudCache::Mask& m = it->second;
  const cv::Point at = org - m.org;  // the mask's top left corner in the frame
  const cv::Rect r = cv::Rect(at, m.mask.size()) & cv::Rect(0, 0, img->cols, img->rows);
  if (r.area() <= 0) return;
  const int channels = img->channels();
  const int c[4] = {static_cast<int>(colour[0]), static_cast<int>(colour[1]),
                    static_cast<int>(colour[2]), static_cast<int>(colour[3])};
  const int colour_channels = std::min(channels, 3);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uint8_t* a = m.mask.ptr<uint8_t>(y - at.y) + (r.x - at.x);
    uint8_t* p = img->ptr<uint8_t>(y) + static_cast<ptrdiff_t>(r.x) * channels;
    for (int x = 0; x < r.width; ++x, p += channels) {
      const int ax = a[x];
      if (ax == 0) continue;
      for (int k = 0; k < colour_channels; ++k) {
        p[k] = static_cast<uint8_t>((p[k] * (255 - ax) + c[k] * ax + 127) / 255);
      }
    }
  }
}

}  // namespace

bool HudCache::Key::operator<(const Key& o) const {
  return std::tie(text, font, scale, thick) < std::tie(o.text, o.font, o.scale, o.thick);
}

void DrawHud(const HudInfo& hud, cv::Mat* bgr, bool rgba, HudCache* cache) {
  // The colours above are BGR; an RGBA frame takes them with red and blue swapped.
  const auto C = [rgba](const cv::Scalar& c) { return rgba ? cv::Scalar(c[2], c[1], c[0]) : c; };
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
    Text(bgr, rows[i].text, cv::Point(pad + pad / 2, pad / 2 + (static_cast<int>(i) + 1) * line - line / 4),
         font, scale, C(rows[i].colour), thick, cache);
  }

  // Top right: title and camera.
  const std::string right = (hud.title.empty() ? "" : hud.title + "  ") + "camera: " + hud.camera;
  int base = 0;
  const cv::Size rs = cv::getTextSize(right, font, 0.85 * scale, thick, &base);
  Panel(cv::Rect(bgr->cols - rs.width - 2 * pad - pad / 2, pad / 2, rs.width + 2 * pad, line + pad / 2),
        bgr);
  Text(bgr, right, cv::Point(bgr->cols - rs.width - pad - pad / 2, pad / 2 + line - line / 4),
       font, 0.85 * scale, C(kDim), thick, cache);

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
    cv::rectangle(*bgr, cv::Rect(x, y - box, box, box), C(e.colour), cv::FILLED);
    x += box + pad / 2;
    Text(bgr, e.text, cv::Point(x, y), font, ls, C(kText), thick, cache);
    x += cv::getTextSize(e.text, font, ls, thick, &base).width + pad;
  }

  // Vehicle labels, just above and right of each hull.
  const double lbs = 0.7 * scale;
  for (const HudInfo::Label& l : hud.labels) {
    const cv::Point p(static_cast<int>(l.px.x) + pad / 2, static_cast<int>(l.px.y) - pad / 2);
    Text(bgr, l.text, p, font, lbs, cv::Scalar(0, 0, 0), thick + 2, cache);
    Text(bgr, l.text, p, font, lbs, C(l.is_leader ? kLeader : kFollower), thick, cache);
  }
}

// ---- edge smoothing ------------------------------------------------------------------------

namespace {

// Search steps along an edge [px] (cumulative offsets 1, 2, 4, 6, 8, 12, 20): fine near the
// pixel, coarser beyond, as in FXAA's quality presets.
constexpr int kEdgeSteps[] = {1, 1, 2, 2, 2, 4, 8};
constexpr float kEdgeThresholdRel = 0.125f;        // local contrast below this x max: no edge
constexpr double kEdgeThresholdAbs = 24;            // ... or below this [grey levels]
constexpr float kSubpixel = 0.75f;                  // weight of the sub-pixel aliasing term

// One row of SmoothEdges' candidate test: out[i] = 255 where max - min of the cross around
// m[i] (n above, s below, m[i - 1], m[i + 1]) is at least max(round(max / 8), 24) (rounding half
// to even, as cv::saturate_cast), else 0. Plain byte arithmetic: GCC vectorises it.
void CandidateRow(const uint8_t* __restrict n, const uint8_t* __restrict m,
                  const uint8_t* __restrict s, uint8_t* __restrict out, int count) {
  static_assert(kEdgeThresholdRel == 0.125f, "the relative threshold is hi / 8");
  // (Ternaries, not std::max/std::min on references, which GCC 12 does not vectorise here.)
  for (int i = 0; i < count; ++i) {
    const uint8_t a = n[i], b = s[i], w = m[i - 1], e = m[i + 1], c = m[i];
    const uint8_t hv = a > b ? a : b, lv = a < b ? a : b;
    const uint8_t hh = w > e ? w : e, lh = w < e ? w : e;
    uint8_t hi = hv > hh ? hv : hh, lo = lv < lh ? lv : lh;
    hi = hi > c ? hi : c;
    lo = lo < c ? lo : c;
    const uint8_t q = static_cast<uint8_t>(hi >> 3);
    // round(hi / 8), half to even: up when the remainder plus q's parity exceeds 4
    const uint8_t up = static_cast<uint8_t>(((hi & 7) + (q & 1) + 3) >> 3);
    const uint8_t rel = static_cast<uint8_t>(q + up);
    constexpr uint8_t kAbs = static_cast<uint8_t>(kEdgeThresholdAbs);
    const uint8_t threshold = rel > kAbs ? rel : kAbs;
    const uint8_t range = static_cast<uint8_t>(hi - lo);
    out[i] = range >= threshold ? 255 : 0;
  }
}

}  // namespace

void SmoothEdges(cv::Mat* rgba, EdgeScratch* scratch) {
  CV_Assert(rgba->type() == CV_8UC4);
  const int rows = rgba->rows, cols = rgba->cols;
  if (rows < 3 || cols < 3) return;
  EdgeScratch& sc = *scratch;
  cv::Mat& luma = sc.luma;
  cv::cvtColor(*rgba, luma, cv::COLOR_RGBA2GRAY);
  // Candidates first: the local contrast (max - min over the pixel and its 4 neighbours)
  // against the thresholds, in one pass per row that the compiler vectorises (the same test as
  // OpenCV's dilate/erode/convertTo/compare: threshold = max(round-half-even(hi / 8), 24)).
  // Most pixels stop here.
  sc.mask.create(1, cols, CV_8U);
  uint8_t* candidate = sc.mask.ptr<uint8_t>(0);
  candidate[0] = candidate[cols - 1] = 0;
  // New colours are collected and written at the end: every blend reads unsmoothed pixels.
  sc.writes.clear();
  const size_t step = luma.step[0];
  for (int y = 1; y + 1 < rows; ++y) {
    const uint8_t* ln = luma.ptr<uint8_t>(y - 1);
    const uint8_t* lm = luma.ptr<uint8_t>(y);
    const uint8_t* ls = luma.ptr<uint8_t>(y + 1);
    CandidateRow(ln + 1, lm + 1, ls + 1, candidate + 1, cols - 2);
    for (int x = 1; x + 1 < cols; ++x) {
      if (candidate[x] == 0) {  // skip 8 non-candidates at a time
        uint64_t word = 0;
        while (x + 9 < cols && (std::memcpy(&word, candidate + x, 8), word == 0)) x += 8;
        if (candidate[x] == 0) continue;
      }
      const int m = lm[x], n = ln[x], s = ls[x], w = lm[x - 1], e = lm[x + 1];
      const int hi = std::max({m, n, s, w, e}), lo = std::min({m, n, s, w, e});
      const float range = static_cast<float>(hi - lo);
      const int nw = ln[x - 1], ne = ln[x + 1], sw = ls[x - 1], se = ls[x + 1];
      // Horizontal edge (luma changes along y) or vertical, from second differences.
      const int edge_h = std::abs(nw + sw - 2 * w) + 2 * std::abs(n + s - 2 * m) +
                         std::abs(ne + se - 2 * e);
      const int edge_v = std::abs(nw + ne - 2 * n) + 2 * std::abs(w + e - 2 * m) +
                         std::abs(sw + se - 2 * s);
      const bool horizontal = edge_h >= edge_v;
      // The neighbour across the edge with the steeper step: the edge lies half a pixel
      // towards it.
      const int a = horizontal ? n : w, b = horizontal ? s : e;
      const int side = std::abs(a - m) >= std::abs(b - m) ? -1 : 1;
      const int across = side < 0 ? a : b;
      const int local_sum = m + across;  // twice the luma on the edge
      const int steep = std::max(std::abs(a - m), std::abs(b - m));
      // Sub-pixel aliasing (single-pixel features): how far m is from its 3x3 neighbourhood.
      const float avg = (2.0f * (n + s + w + e) + (nw + ne + sw + se)) / 12.0f;
      const float sub = std::clamp(std::abs(avg - static_cast<float>(m)) / range, 0.0f, 1.0f);
      const float sh = (-2.0f * sub + 3.0f) * sub * sub;
      const float sub_offset = sh * sh * kSubpixel;
      float edge_offset = 0.0f;
      // The edge term is at most 0.5: when the sub-pixel term is at least that, it wins and the
      // walk along the edge is not needed (the same result).
      if (sub_offset < 0.5f) {
        // Walk both ways along the edge until the pair of pixels straddling it changes (their
        // sum departs from local_sum by a quarter of the step, in doubled units: 2|d| >= steep).
        const uint8_t* here = lm + x;
        const ptrdiff_t along = horizontal ? 1 : static_cast<ptrdiff_t>(step);
        const ptrdiff_t over = horizontal ? side * static_cast<ptrdiff_t>(step) : side;
        const int max_neg = horizontal ? x : y;
        const int max_pos = horizontal ? cols - 1 - x : rows - 1 - y;
        const auto pair = [&](int k) {  // sum of the two pixels across the edge, k along it
          const ptrdiff_t o = k * along;
          return static_cast<int>(here[o]) + static_cast<int>(here[o + over]) - local_sum;
        };
        int end_neg = 0, end_pos = 0, d_neg = 0, d_pos = 0;
        bool done_neg = false, done_pos = false;
        for (const int st : kEdgeSteps) {
          if (!done_neg) {
            d_neg = std::min(d_neg + st, max_neg);
            end_neg = pair(-d_neg);
            done_neg = 2 * std::abs(end_neg) >= steep || d_neg == max_neg;
          }
          if (!done_pos) {
            d_pos = std::min(d_pos + st, max_pos);
            end_pos = pair(d_pos);
            done_pos = 2 * std::abs(end_pos) >= steep || d_pos == max_pos;
          }
          if (done_neg && done_pos) break;
        }
        // Blend towards the across pixel by how near this pixel is to the end of the step.
        const int end = d_neg < d_pos ? end_neg : end_pos;
        const int dist = std::min(d_neg, d_pos);
        const bool good = (end < 0) != (m - across < 0);
        edge_offset =
            good && d_neg + d_pos > 0 ? 0.5f - static_cast<float>(dist) / static_cast<float>(d_neg + d_pos)
                                      : 0.0f;
      }
      const float offset = std::max(edge_offset, sub_offset);
      if (offset <= 0.0f) continue;
      const int ox = horizontal ? x : x + side, oy = horizontal ? y + side : y;
      const uint8_t* p0 = rgba->ptr<uint8_t>(y) + 4 * x;
      const uint8_t* p1 = rgba->ptr<uint8_t>(oy) + 4 * ox;
      EdgeScratch::Write wr;
      wr.x = x;
      wr.y = y;
      for (int c = 0; c < 3; ++c) {
        wr.rgb[c] = static_cast<uint8_t>(p0[c] + offset * (p1[c] - p0[c]) + 0.5f);
      }
      sc.writes.push_back(wr);
    }
  }
  for (const EdgeScratch::Write& wr : sc.writes) {
    uint8_t* out = rgba->ptr<uint8_t>(wr.y) + 4 * wr.x;
    out[0] = wr.rgb[0];
    out[1] = wr.rgb[1];
    out[2] = wr.rgb[2];
  }
}

// ---- the MP4 writer ----------------------------------------------------------------------

namespace {

std::string AvError(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof(buf));
  return buf;
}

using uvms::cpu::ThreadSeconds;

// Writes an RGBA frame as PNG (or JPEG for .jpg/.jpeg) with libavcodec's image encoders, so
// that the binary need not link OpenCV's imgcodecs (with its ~80 further shared libraries:
// ~0.1 s of dynamic loading at every start). False if the format or the file fails.
bool WriteImage(const std::string& path, const cv::Mat& rgba) {
  std::string ext = path.substr(path.find_last_of('.') == std::string::npos ? path.size() : path.find_last_of('.'));
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool jpeg = ext == ".jpg" || ext == ".jpeg";
  if (!jpeg && ext != ".png") return false;
  const AVCodec* codec = avcodec_find_encoder(jpeg ? AV_CODEC_ID_MJPEG : AV_CODEC_ID_PNG);
  if (codec == nullptr) return false;
  AVCodecContext* ctx = avcodec_alloc_context3(codec);
  AVFrame* f = av_frame_alloc();
  AVPacket* pkt = av_packet_alloc();
  bool ok = false;
  const int w = rgba.cols, h = rgba.rows;
  ctx->width = w;
  ctx->height = h;
  ctx->time_base = AVRational{1, 25};
  ctx->pix_fmt = jpeg ? AV_PIX_FMT_YUVJ420P : AV_PIX_FMT_RGB24;
  if (jpeg) {  // quality ~90
    ctx->flags |= AV_CODEC_FLAG_QSCALE;
    ctx->global_quality = FF_QP2LAMBDA * 2;
  }
  f->format = ctx->pix_fmt;
  f->width = w;
  f->height = h;
  if (avcodec_open2(ctx, codec, nullptr) >= 0 && av_frame_get_buffer(f, 0) >= 0) {
    if (jpeg) {  // full-range BT.601 (JFIF), chroma averaged over 2x2
      for (int y = 0; y < h; ++y) {
        const uint8_t* p = rgba.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x, p += 4) {
          f->data[0][y * f->linesize[0] + x] =
              cv::saturate_cast<uint8_t>(0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]);
        }
      }
      for (int y = 0; y < (h + 1) / 2; ++y) {
        for (int x = 0; x < (w + 1) / 2; ++x) {
          double r = 0, g = 0, b = 0;
          int n = 0;
          for (int dy = 0; dy < 2; ++dy) {
            for (int dx = 0; dx < 2; ++dx) {
              if (2 * y + dy >= h || 2 * x + dx >= w) continue;
              const uint8_t* p = rgba.ptr<uint8_t>(2 * y + dy) + 4 * (2 * x + dx);
              r += p[0];
              g += p[1];
              b += p[2];
              ++n;
            }
          }
          r /= n;
          g /= n;
          b /= n;
          f->data[1][y * f->linesize[1] + x] =
              cv::saturate_cast<uint8_t>(128.0 - 0.168736 * r - 0.331264 * g + 0.5 * b);
          f->data[2][y * f->linesize[2] + x] =
              cv::saturate_cast<uint8_t>(128.0 + 0.5 * r - 0.418688 * g - 0.081312 * b);
        }
      }
    } else {
      for (int y = 0; y < h; ++y) {
        const uint8_t* p = rgba.ptr<uint8_t>(y);
        uint8_t* q = f->data[0] + static_cast<ptrdiff_t>(y) * f->linesize[0];
        for (int x = 0; x < w; ++x, p += 4, q += 3) {
          q[0] = p[0];
          q[1] = p[1];
          q[2] = p[2];
        }
      }
    }
    f->pts = 0;
    if (avcodec_send_frame(ctx, f) >= 0 && avcodec_send_frame(ctx, nullptr) >= 0 &&
        avcodec_receive_packet(ctx, pkt) >= 0) {
      if (FILE* out = std::fopen(path.c_str(), "wb")) {
        ok = std::fwrite(pkt->data, 1, static_cast<size_t>(pkt->size), out) == static_cast<size_t>(pkt->size);
        ok = std::fclose(out) == 0 && ok;
      }
    }
  }
  av_packet_free(&pkt);
  av_frame_free(&f);
  avcodec_free_context(&ctx);
  return ok;
}

// x264 options added to the veryfast preset (VideoSink's constructor).
constexpr const char* kVeryfastX264Params = "subme=1:partitions=none";

}  // namespace

// libavformat's MP4 muxer, one video stream, its encoder.
struct VideoSink::Encoder {
  AVFormatContext* fmt = nullptr;
  AVStream* stream = nullptr;
  AVCodecContext* ctx = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  int64_t next_pts = 0;
  bool header_written = false;

  ~Encoder() {
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&ctx);
    if (fmt != nullptr) {
      if (fmt->pb != nullptr) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
    }
  }

  // Sends a frame (nullptr: flush) and writes the packets that come out; false on failure.
  bool Send(const AVFrame* f, std::string* error) {
    int err = avcodec_send_frame(ctx, f);
    if (err < 0) {
      *error = "encoder refused a frame: " + AvError(err);
      return false;
    }
    for (;;) {
      err = avcodec_receive_packet(ctx, packet);
      if (err == AVERROR(EAGAIN) || err == AVERROR_EOF) return true;
      if (err < 0) {
        *error = "encoder failed: " + AvError(err);
        return false;
      }
      av_packet_rescale_ts(packet, ctx->time_base, stream->time_base);
      packet->stream_index = stream->index;
      err = av_interleaved_write_frame(fmt, packet);  // takes the packet's data
      if (err < 0) {
        *error = "writing the file failed: " + AvError(err);
        return false;
      }
    }
  }
};

VideoSink::VideoSink(const std::string& path, double fps, int width, int height,
                     const std::string& x264_preset, const std::string& snapshot,
                     bool smooth_edges)
    : enc_(std::make_unique<Encoder>()),
      snapshot_(snapshot),
      smooth_edges_(smooth_edges),
      width_(width),
      height_(height) {
  av_log_set_level(AV_LOG_ERROR);
  Encoder& e = *enc_;
  int err = avformat_alloc_output_context2(&e.fmt, nullptr, "mp4", path.c_str());
  if (err < 0 || e.fmt == nullptr) {
    throw std::runtime_error("libavformat has no MP4 muxer: " + AvError(err));
  }
  // H.264 through libx264 with the preset; else libavcodec's own MPEG-4 Part 2.
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  const bool h264 = codec != nullptr;
  if (!h264) {
    std::cerr << "uvms_render: warning: libavcodec has no libx264 encoder; writing MPEG-4 Part 2 "
                 "instead (install libavcodec with libx264: scripts/install_deps.sh)\n";
    codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    if (codec == nullptr) throw std::runtime_error("libavcodec has neither libx264 nor MPEG-4");
  }
  e.ctx = avcodec_alloc_context3(codec);
  e.ctx->width = width;
  e.ctx->height = height;
  e.ctx->pix_fmt = AV_PIX_FMT_YUV420P;
  const AVRational rate = av_d2q(fps, 100000);
  e.ctx->framerate = rate;
  e.ctx->time_base = av_inv_q(rate);
  if (e.fmt->oformat->flags & AVFMT_GLOBALHEADER) e.ctx->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  // On top of veryfast (the default): subme 1 (SAD mode decision, one qpel iteration, instead
  // of SATD and two) and no partitions of inter macroblocks (intra frames keep theirs). On
  // this scene, at the same CRF: x264's CPU per 720p frame 8.8 -> 5.2 ms, PSNR against the
  // rendered frames 43.08 -> 43.05 dB, the file ~30% larger (docs/PERFORMANCE.md, Rendering).
  const char* tuning = x264_preset == "veryfast" ? kVeryfastX264Params : nullptr;
  if (h264) {
    av_dict_set(&opts, "preset", x264_preset.c_str(), 0);
    av_dict_set(&opts, "crf", "23", 0);
    if (tuning != nullptr) av_dict_set(&opts, "x264-params", tuning, 0);
  } else {
    e.ctx->bit_rate = static_cast<int64_t>(0.15 * width * height * fps);  // ~4 Mbit/s at 720p30
    e.ctx->gop_size = static_cast<int>(std::lround(2 * fps));
  }
  err = avcodec_open2(e.ctx, codec, &opts);
  av_dict_free(&opts);
  if (err < 0) {
    throw std::runtime_error(std::string("cannot open the ") + codec->name + " encoder" +
                             (h264 ? " with preset '" + x264_preset + "'" : std::string()) + ": " +
                             AvError(err));
  }
  codec_ = h264 ? "H.264 (libx264, " + x264_preset + (tuning ? std::string(", ") + tuning : "") + ")"
               : "MPEG-4 Part 2 (libavcodec)";
  e.stream = avformat_new_stream(e.fmt, nullptr);
  e.stream->time_base = e.ctx->time_base;
  e.stream->avg_frame_rate = rate;
  avcodec_parameters_from_context(e.stream->codecpar, e.ctx);
  err = avio_open(&e.fmt->pb, path.c_str(), AVIO_FLAG_WRITE);
  if (err < 0) {
    throw OutputError("cannot create " + path + ": " + AvError(err) +
                      " (is the directory writable?)");
  }
  err = avformat_write_header(e.fmt, nullptr);
  if (err < 0) throw std::runtime_error("cannot write the MP4 header of " + path + ": " + AvError(err));
  e.header_written = true;
  e.frame = av_frame_alloc();
  e.frame->format = AV_PIX_FMT_YUV420P;
  e.frame->width = width;
  e.frame->height = height;
  if (av_frame_get_buffer(e.frame, 0) < 0) throw std::runtime_error("out of memory (AVFrame)");
  e.packet = av_packet_alloc();
  worker_ = std::thread(&VideoSink::Work, this);
}

VideoSink::~VideoSink() {
  try {
    Close();
  } catch (const std::exception& ex) {
    std::cerr << "uvms_render: error: " << ex.what() << std::endl;
  }
}

cv::Mat VideoSink::Buffer() {
  constexpr int kMaxBuffers = 4;  // queued + being encoded + being filled
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return !free_.empty() || buffers_ < kMaxBuffers; });
  if (!free_.empty()) {
    cv::Mat m = free_.back();
    free_.pop_back();
    return m;
  }
  ++buffers_;
  return cv::Mat(height_, width_, CV_8UC4);
}

void VideoSink::Write(cv::Mat rgba, HudInfo hud) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.emplace_back(std::move(rgba), std::move(hud));
  ++frames_;
  cv_.notify_all();
}

void VideoSink::Work() {
  std::unique_lock<std::mutex> lock(mu_);
  bool first = true;
  EdgeScratch edge_scratch;
  HudCache hud_cache;
  cv::Mat yuv;  // I420: Y, then U, then V
  for (;;) {
    cv_.wait(lock, [this] { return closing_ || !queue_.empty(); });
    if (queue_.empty()) break;  // closing and drained
    auto [rgba, hud] = std::move(queue_.front());
    queue_.pop_front();
    const bool failed = !error_.empty();
    lock.unlock();
    SinkTiming t;
    std::string error;
    if (!failed) {
      const auto ws = std::chrono::steady_clock::now();
      const double cs = ThreadSeconds();
      if (smooth_edges_) SmoothEdges(&rgba, &edge_scratch);
      auto w0 = std::chrono::steady_clock::now();
      double c0 = ThreadSeconds();
      t.smooth_s = std::chrono::duration<double>(w0 - ws).count();
      t.smooth_cpu_s = c0 - cs;
      DrawHud(hud, &rgba, true, &hud_cache);
      auto w1 = std::chrono::steady_clock::now();
      double c1 = ThreadSeconds();
      t.hud_s = std::chrono::duration<double>(w1 - w0).count();
      t.hud_cpu_s = c1 - c0;
      if (first && !snapshot_.empty()) {
        if (!WriteImage(snapshot_, rgba)) {
          std::cerr << "uvms_render: warning: could not write the snapshot " << snapshot_
                    << std::endl;
        }
        w1 = std::chrono::steady_clock::now();
        c1 = ThreadSeconds();
      }
      first = false;
      // RGBA -> I420 with OpenCV (BT.601, limited range, as decoders assume for untagged
      // video; several times faster than libswscale's generic RGBA path), then into the frame.
      Encoder& e = *enc_;
      cv::cvtColor(rgba, yuv, cv::COLOR_RGBA2YUV_I420);
      if (raw_ != nullptr && std::fwrite(yuv.data, 1, yuv.total(), raw_) != yuv.total()) {
        error = "writing the raw frames failed";
      }
      const bool ok = av_frame_make_writable(e.frame) >= 0;
      if (ok) {
        const uint8_t* plane = yuv.data;
        for (int p = 0; p < 3; ++p) {
          const int pw = p == 0 ? width_ : width_ / 2, ph = p == 0 ? height_ : height_ / 2;
          for (int r = 0; r < ph; ++r) {
            std::memcpy(e.frame->data[p] + static_cast<ptrdiff_t>(r) * e.frame->linesize[p],
                        plane + static_cast<ptrdiff_t>(r) * pw, static_cast<size_t>(pw));
          }
          plane += static_cast<ptrdiff_t>(pw) * ph;
        }
      }
      const auto w2 = std::chrono::steady_clock::now();
      const double c2 = ThreadSeconds();
      if (!ok && error.empty()) error = "out of memory for the encoder's frame (av_frame_make_writable)";
      e.frame->pts = e.next_pts++;
      if (ok) e.Send(e.frame, &error);
      t.convert_s = std::chrono::duration<double>(w2 - w1).count();
      t.convert_cpu_s = c2 - c1;
      t.encode_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w2).count();
      t.encode_cpu_s = ThreadSeconds() - c2;
    }
    lock.lock();
    free_.push_back(std::move(rgba));
    if (error_.empty()) error_ = error;
    timing_.smooth_s += t.smooth_s;
    timing_.smooth_cpu_s += t.smooth_cpu_s;
    timing_.hud_s += t.hud_s;
    timing_.hud_cpu_s += t.hud_cpu_s;
    timing_.convert_s += t.convert_s;
    timing_.convert_cpu_s += t.convert_cpu_s;
    timing_.encode_s += t.encode_s;
    timing_.encode_cpu_s += t.encode_cpu_s;
    cv_.notify_all();
  }
}

void VideoSink::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_) return;
    closed_ = true;
    closing_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  std::string error;
  {
    std::lock_guard<std::mutex> lock(mu_);
    error = error_;
  }
  Encoder& e = *enc_;
  if (e.header_written) {
    // The encoder holds frames back (lookahead, B-frames): drain it, then the MP4 index.
    if (error.empty()) e.Send(nullptr, &error);
    const int err = av_write_trailer(e.fmt);
    if (err < 0 && error.empty()) error = "finalising the MP4 failed: " + AvError(err);
  }
  enc_.reset();
  if (raw_ != nullptr) {
    if (std::fclose(raw_) != 0 && error.empty()) error = "writing the raw frames failed";
    raw_ = nullptr;
  }
  if (!error.empty()) throw std::runtime_error(error);
}

void VideoSink::SetRawFrames(const std::string& path) {
  std::lock_guard<std::mutex> lock(mu_);
  if (raw_ != nullptr) std::fclose(raw_);
  errno = 0;
  raw_ = std::fopen(path.c_str(), "wb");
  if (raw_ == nullptr) {
    // Not an OutputError (uvms_render names those as --out's).
    throw std::runtime_error("--raw-frames " + path + ": cannot create it (" +
                             std::strerror(errno) + "); give a writable file path");
  }
}

SinkTiming VideoSink::timing() const {
  std::lock_guard<std::mutex> lock(mu_);
  return timing_;
}

void ConcatMp4(const std::vector<std::string>& parts, const std::vector<long>& first_frame, double fps,
               const std::string& path) {
  if (parts.empty() || parts.size() != first_frame.size()) throw std::runtime_error("ConcatMp4: no parts");
  AVFormatContext* out = nullptr;
  int err = avformat_alloc_output_context2(&out, nullptr, "mp4", path.c_str());
  if (err < 0 || out == nullptr) throw std::runtime_error("libavformat has no MP4 muxer: " + AvError(err));
  struct Closer {
    AVFormatContext*& out;
    AVFormatContext* in = nullptr;
    AVPacket* pkt = av_packet_alloc();
    ~Closer() {
      av_packet_free(&pkt);
      if (in != nullptr) avformat_close_input(&in);
      if (out != nullptr) {
        if (out->pb != nullptr) avio_closep(&out->pb);
        avformat_free_context(out);
      }
    }
  } c{out};
  AVStream* os = nullptr;
  std::vector<uint8_t> extradata;
  const AVRational frame_period = av_inv_q(av_d2q(fps, 100000));
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    err = avformat_open_input(&c.in, part.c_str(), nullptr, nullptr);
    if (err < 0) throw std::runtime_error("cannot open the segment " + part + ": " + AvError(err));
    err = avformat_find_stream_info(c.in, nullptr);
    if (err < 0 || c.in->nb_streams != 1 || c.in->streams[0]->codecpar->codec_type != AVMEDIA_TYPE_VIDEO) {
      throw std::runtime_error("segment " + part + ": not one video stream");
    }
    AVStream* is = c.in->streams[0];
    const std::vector<uint8_t> x(is->codecpar->extradata, is->codecpar->extradata + is->codecpar->extradata_size);
    if (i == 0) {
      extradata = x;
      os = avformat_new_stream(out, nullptr);
      err = avcodec_parameters_copy(os->codecpar, is->codecpar);
      if (err < 0) throw std::runtime_error("cannot copy the stream parameters: " + AvError(err));
      os->codecpar->codec_tag = 0;
      os->time_base = is->time_base;
      os->avg_frame_rate = is->avg_frame_rate;
      err = avio_open(&out->pb, path.c_str(), AVIO_FLAG_WRITE);
      if (err < 0) throw std::runtime_error("cannot create " + path + ": " + AvError(err));
      err = avformat_write_header(out, nullptr);
      if (err < 0) throw std::runtime_error("cannot write the MP4 header of " + path + ": " + AvError(err));
    } else if (x != extradata || is->codecpar->width != os->codecpar->width ||
               is->codecpar->height != os->codecpar->height) {
      throw std::runtime_error("segment " + part + ": another encoder configuration than the first "
                               "(SPS/PPS or size differ); cannot join without re-encoding");
    }
    const int64_t shift = av_rescale_q(first_frame[i], frame_period, os->time_base);
    while ((err = av_read_frame(c.in, c.pkt)) >= 0) {
      av_packet_rescale_ts(c.pkt, is->time_base, os->time_base);
      if (c.pkt->pts != AV_NOPTS_VALUE) c.pkt->pts += shift;
      if (c.pkt->dts != AV_NOPTS_VALUE) c.pkt->dts += shift;
      c.pkt->stream_index = os->index;
      c.pkt->pos = -1;
      err = av_interleaved_write_frame(out, c.pkt);
      if (err < 0) throw std::runtime_error("cannot write " + path + " (segment " + part + "): " + AvError(err));
    }
    if (err != AVERROR_EOF) throw std::runtime_error("cannot read the segment " + part + ": " + AvError(err));
    avformat_close_input(&c.in);
  }
  err = av_write_trailer(out);
  if (err < 0) throw std::runtime_error("cannot finish " + path + ": " + AvError(err));
}

}  // namespace uvms::tools::render

