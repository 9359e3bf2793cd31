#include "uvms/bus/sensor_messages.h"

#include <cmath>

namespace uvms::bus {
namespace {
void Copy3(double* dst, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) dst[i] = v(i);
}
Eigen::Vector3d Vec3(const double* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }
}  // namespace


imu_t ToImuMessage(const std::vector<sensors::ImuSample>& samples, int64_t seq,
                   int64_t utime_if_empty) {
  imu_t m{};
  m.seq = seq;
  m.status = imu_t::STATUS_OK;
  m.num_samples = static_cast<int32_t>(samples.size());
  m.utime = samples.empty() ? utime_if_empty : ToUtime(samples.back().t);
  for (const auto& s : samples) {
    m.sample_utime.push_back(ToUtime(s.t));
    m.specific_force.push_back(
        {s.specific_force_B.x(), s.specific_force_B.y(), s.specific_force_B.z()});
    m.angular_rate.push_back({s.angular_rate_B.x(), s.angular_rate_B.y(), s.angular_rate_B.z()});
    if (!s.valid) m.status = imu_t::STATUS_FAULT;
  }
  return m;
}

dvl_t ToDvlMessage(const sensors::DvlSample& s, int64_t seq) {
  dvl_t m{};
  m.utime = ToUtime(s.t);
  m.seq = seq;
  m.velocity_valid = s.valid;
  Copy3(m.velocity, s.valid ? s.velocity_B : Eigen::Vector3d::Zero());
  m.altitude = s.altitude_m;
  m.num_beams = sensors::DvlSample::kBeams;
  for (int j = 0; j < sensors::DvlSample::kBeams; ++j) {
    m.beam_range.push_back(s.beam_range_m[j]);
    m.beam_velocity.push_back(s.beam_valid[j] ? s.beam_velocity_m_s[j] : 0.0);
    m.beam_valid.push_back(s.beam_valid[j]);
  }
  return m;
}

depth_t ToDepthMessage(const sensors::DepthSample& s, int64_t seq) {
  depth_t m{};
  m.utime = ToUtime(s.t);
  m.seq = seq;
  m.valid = s.valid;
  m.depth = s.depth_m;
  return m;
}

ahrs_t ToAhrsMessage(const sensors::AhrsSample& s, int64_t seq) {
  ahrs_t m{};
  m.utime = ToUtime(s.t);
  m.seq = seq;
  m.valid = s.valid;
  Copy3(m.rpy, s.rpy);
  return m;
}

usbl_t ToUsblMessage(const std::vector<sensors::UsblFix>& fixes, int64_t seq, int64_t utime) {
  usbl_t m{};
  m.utime = utime;
  m.seq = seq;
  m.num_fixes = static_cast<int32_t>(fixes.size());
  for (const auto& f : fixes) {
    m.fix_utime.push_back(ToUtime(f.t_measured));
    m.fix_delivery_utime.push_back(ToUtime(f.t_delivered));
    m.fix_valid.push_back(f.valid);
    m.position.push_back({f.p_W.x(), f.p_W.y(), f.p_W.z()});
    m.slant_range.push_back(f.slant_range_m);
    m.sigma.push_back(f.sigma_m);
  }
  return m;
}

std::vector<sensors::ImuSample> FromMessage(const imu_t& m) {
  std::vector<sensors::ImuSample> out(static_cast<size_t>(m.num_samples));
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].t = FromUtime(m.sample_utime[i]);
    out[i].specific_force_B = Vec3(m.specific_force[i].data());
    out[i].angular_rate_B = Vec3(m.angular_rate[i].data());
    out[i].valid = m.status == imu_t::STATUS_OK;
  }
  return out;
}

sensors::DvlSample FromMessage(const dvl_t& m) {
  sensors::DvlSample s;
  s.t = FromUtime(m.utime);
  s.valid = m.velocity_valid;
  s.velocity_B = Vec3(m.velocity);
  s.altitude_m = m.altitude;
  for (int j = 0; j < sensors::DvlSample::kBeams && j < m.num_beams; ++j) {
    s.beam_range_m[j] = m.beam_range[j];
    s.beam_velocity_m_s[j] = m.beam_velocity[j];
    s.beam_valid[j] = m.beam_valid[j];
  }
  return s;
}

sensors::DepthSample FromMessage(const depth_t& m) {
  sensors::DepthSample s;
  s.t = FromUtime(m.utime);
  s.depth_m = m.depth;
  s.valid = m.valid;
  return s;
}

sensors::AhrsSample FromMessage(const ahrs_t& m) {
  sensors::AhrsSample s;
  s.t = FromUtime(m.utime);
  s.rpy = Vec3(m.rpy);
  s.valid = m.valid;
  return s;
}

std::vector<sensors::UsblFix> FromMessage(const usbl_t& m) {
  std::vector<sensors::UsblFix> out(static_cast<size_t>(m.num_fixes));
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].t_measured = FromUtime(m.fix_utime[i]);
    out[i].t_delivered = FromUtime(m.fix_delivery_utime[i]);
    out[i].valid = m.fix_valid[i];
    out[i].p_W = Vec3(m.position[i].data());
    out[i].slant_range_m = m.slant_range[i];
    out[i].sigma_m = m.sigma[i];
  }
  return out;
}

nav_t ToNavMessage(int64_t utime, const Eigen::Vector3d& p_WB, const Eigen::Vector3d& rpy,
                   const Eigen::Vector3d& v_WB_B, const Eigen::Vector3d& w_WB_B, double altitude) {
  nav_t m{};
  m.utime = utime;
  Copy3(m.position, p_WB);
  Copy3(m.rpy, rpy);
  Copy3(m.linear_velocity, v_WB_B);
  Copy3(m.angular_velocity, w_WB_B);
  m.altitude = altitude;
  return m;
}

}  // namespace uvms::bus
