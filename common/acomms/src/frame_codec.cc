#include "uvms/acomms/frame_codec.h"
#include "uvms/common/constants.h"

#include <algorithm>
#include <cmath>

namespace uvms::acomms {
namespace {

using uvms::math::kPi;

int64_t Quantise(double v, double resolution, int64_t lo, int64_t hi) {
  if (!std::isfinite(v)) return 0;
  const double q = std::round(v / resolution);
  return static_cast<int64_t>(std::clamp(q, static_cast<double>(lo), static_cast<double>(hi)));
}

void Put(std::vector<uint8_t>* out, int64_t v, int bytes) {
  const uint64_t u = static_cast<uint64_t>(v);
  for (int i = bytes - 1; i >= 0; --i) out->push_back(static_cast<uint8_t>((u >> (8 * i)) & 0xFF));
}

int64_t Get(const std::vector<uint8_t>& b, size_t* at, int bytes, bool is_signed) {
  uint64_t u = 0;
  for (int i = 0; i < bytes; ++i) u = (u << 8) | b[(*at)++];
  if (is_signed && (u >> (8 * bytes - 1)) != 0) {
    return static_cast<int64_t>(u) - (int64_t{1} << (8 * bytes));
  }
  return static_cast<int64_t>(u);
}

double WrapPi(double a) {
  if (!std::isfinite(a)) return 0.0;
  double w = std::fmod(a + kPi, 2.0 * kPi);
  if (w < 0) w += 2.0 * kPi;
  return w - kPi;
}

}  // namespace

std::vector<uint8_t> EncodeTrajectoryState(const TrajectoryState& s) {
  std::vector<uint8_t> out;
  out.reserve(kTrajectoryFrameBytes);
  out.push_back(kTrajectoryTag);
  Put(&out, Quantise(s.t, kTimeResolutionS, 0, 0xFFFFFFFFLL), 4);
  constexpr int64_t k24 = (int64_t{1} << 23) - 1, k16 = 32767;
  for (int i = 0; i < 3; ++i) Put(&out, Quantise(s.x(i), kPositionResolutionM, -k24, k24), 3);
  for (int i = 3; i < 6; ++i) {
    Put(&out, Quantise(WrapPi(s.x(i)), kAngleResolutionRad, -32768, k16), 2);
  }
  for (int i = 0; i < 6; ++i) Put(&out, Quantise(s.xdot(i), kVelocityResolution, -k16, k16), 2);
  return out;
}

bool DecodeTrajectoryState(const std::vector<uint8_t>& b, TrajectoryState* out) {
  if (static_cast<int>(b.size()) != kTrajectoryFrameBytes || b[0] != kTrajectoryTag) return false;
  TrajectoryState s;
  size_t at = 1;
  s.t = static_cast<double>(Get(b, &at, 4, false)) * kTimeResolutionS;
  for (int i = 0; i < 3; ++i) s.x(i) = static_cast<double>(Get(b, &at, 3, true)) * kPositionResolutionM;
  for (int i = 3; i < 6; ++i) s.x(i) = static_cast<double>(Get(b, &at, 2, true)) * kAngleResolutionRad;
  for (int i = 0; i < 6; ++i) s.xdot(i) = static_cast<double>(Get(b, &at, 2, true)) * kVelocityResolution;
  *out = s;
  return true;
}

}  // namespace uvms::acomms
