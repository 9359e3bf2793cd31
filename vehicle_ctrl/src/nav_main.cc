// uvms_nav: one vehicle's onboard navigation computer on the LCM bus. A thin front end around
// uvms::nav::NavFilter: it hears SIM_TICK and its own vehicle's raw sensor buses (<V>_IMU,
// <V>_DVL, <V>_DEPTH, <V>_AHRS, <V>_USBL) only, and publishes <V>_NAV (nav_t, what the
// controller reads) and <V>_NAV_STATUS at each tick that names a navigation solution.
// Time comes from the messages; in lockstep it waits until it holds every raw message the
// tick names (docs/ICD.md, "Onboard navigation"), so a lossy bus gives the same run.
#include <algorithm>
#include <cmath>
#include <deque>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/events.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/process_args.h"
#include "uvms/bus/link_faults.h"
#include "uvms/bus/nav_messages.h"
#include "uvms/bus/raw_sensor_sync.h"
#include "uvms/bus/sensor_messages.h"
#include "uvms/bus/tick_watchdog.h"
#include "uvms/bus/validate.h"
#include "uvms/common/cpu_time.h"
#include "uvms/config/config.h"
#include "uvms/config/load_reporting.h"
#include "uvms/config/models.h"
#include "uvms/config/sensor_config.h"
#include "uvms/nav/nav_filter.h"

namespace {

constexpr const char* kUsage =
    "usage: uvms_nav --config SCENARIO.yaml --vehicle NAME [--lcm-url URL] [--idle-timeout S]\n"
    "       uvms_nav --config SCENARIO.yaml [--vehicle NAME] --check [--key-report FILE]\n"
    "  --config        scenario file: the sensor specs (sensors.imu, .dvl, .depth, .ahrs, .usbl)\n"
    "                  and sensors.nav.filter; water.gravity_m_s2\n"
    "  --vehicle       vehicle name, e.g. UVMS1 (channel prefix)\n"
    "  --lcm-url       LCM URL (default $UVMS_LCM_URL or udpm://239.255.76.67:7667?ttl=0)\n"
    "  --idle-timeout S  exit with code 4 when the first SIM_TICK does not arrive within S wall\n"
    "                  seconds (60); after it, sim.lockstep.tick_timeout_s applies\n"
    "  --print-subscriptions  print the channels it listens to and exit\n"
    "  --check         load the navigation config and exit (0 = valid)\n"
    "  --bus-key FILE  authenticated bus: sign every message with the run's key (FILE: 32..4096\n"
    "                  bytes, mode 0600) and drop received ones that fail (docs/SECURITY.md)\n"
    "  --bus-allow-sources CH=ADDR[,ADDR][;CH=...]  accept CH only from these IPv4 addresses\n"
    "exit codes: 0 end of run, 2 bad config or arguments, 3 LCM unusable, 4 no SIM_TICK\n"
    "(the plant is gone)\n";

struct NavProcessConfig {
  uvms::nav::NavFilterConfig filter;
  double tick_timeout_s = 5.0;
  /// The angular rate reported in <V>_NAV: the mean of the newest n gyro samples less the
  /// estimated bias (1: the newest sample). Averaging n samples divides the white noise by
  /// sqrt(n) and delays the rate by (n - 1) / 2 sample periods.
  int rate_average_samples = 1;
};

// The filter's config: the sensors' datasheet figures (sensors.*) and the filter's own keys
// (sensors.nav.filter). @throws config::ConfigError naming the file and key.
NavProcessConfig LoadNavProcessConfig(const uvms::config::Node& scenario) {
  // Truth and belief: the filter's sensor figures are the belief (nominal.sensors,
  // nominal.water; by default the same files as the plant's truth; docs/MODEL.md).
  const uvms::config::Node root = uvms::config::WithNominalDefaults(scenario);
  NavProcessConfig c;
  const double g = root["nominal.water.gravity_m_s2"].AsPositive("[m/s^2]");
  const double c_sound = root.Has("nominal.water.sound_speed_m_s")
                             ? root["nominal.water.sound_speed_m_s"].AsPositive("[m/s]")
                             : 1500.0;
  uvms::sensors::SensorSuiteSpec spec;
  if (root.Has("nominal.sensors")) spec = uvms::config::LoadSensorSuite(root["nominal.sensors"], c_sound);
  c.filter = uvms::nav::MakeNavFilterConfig(spec, g);
  if (root.Has("nominal.sensors.nav.filter")) {
    const uvms::config::Node f = root["nominal.sensors.nav.filter"];
    f.CheckKeys({"history_s", "dead_reckoning_after_s", "usbl_sigma_floor_m", "gate_dvl",
                 "gate_depth", "gate_ahrs", "gate_usbl", "late_fixes", "rate_average_samples"});
    auto& o = c.filter;
    if (f.Has("history_s")) o.history_s = f["history_s"].AsPositive("[s]");
    if (f.Has("dead_reckoning_after_s")) {
      o.dead_reckoning_after_s = f["dead_reckoning_after_s"].AsPositive("[s]");
    }
    if (f.Has("usbl_sigma_floor_m")) o.usbl_sigma_floor_m = f["usbl_sigma_floor_m"].AsPositive("[m]");
    if (f.Has("gate_dvl")) o.gate_dvl = f["gate_dvl"].AsPositive("(chi-square, 3 dof)");
    if (f.Has("gate_depth")) o.gate_depth = f["gate_depth"].AsPositive("(chi-square, 1 dof)");
    if (f.Has("gate_ahrs")) o.gate_ahrs = f["gate_ahrs"].AsPositive("(chi-square, 3 dof)");
    if (f.Has("gate_usbl")) o.gate_usbl = f["gate_usbl"].AsPositive("(chi-square, 3 dof)");
    if (f.Has("rate_average_samples")) {
      const double n = f["rate_average_samples"].AsInRange(1, 1000, "(gyro samples)");
      if (n != std::floor(n)) f["rate_average_samples"].Fail("a whole number of gyro samples, 1-1000");
      c.rate_average_samples = static_cast<int>(n);
    }
    if (f.Has("late_fixes")) {
      const std::string how = f["late_fixes"].AsString();
      if (how != "at_measurement" && how != "at_arrival") {
        f["late_fixes"].Fail("'at_measurement' (re-propagate from the fix's time) or "
                             "'at_arrival' (the naive method, for comparison)");
      }
      o.apply_late_fixes_at_arrival = how == "at_arrival";
    }
  }
  if (root.Has("sim.lockstep.tick_timeout_s")) {
    c.tick_timeout_s = root["sim.lockstep.tick_timeout_s"].AsPositive("[s]");
  }
  uvms::nav::ValidateNavFilterConfig(c.filter);
  return c;
}

// One raw sample of a tick, for applying them in time order.
struct Pending {
  double t;
  int kind;  // 0 IMU, 1 DVL, 2 depth, 3 AHRS, 4 USBL: the order at equal times
  size_t index;
};

class NavProcess {
 public:
  NavProcess(lcm::LCM* lcm, std::string vehicle, const NavProcessConfig& cfg)
      : lcm_(lcm), vehicle_(std::move(vehicle)), who_("uvms_nav[" + vehicle_ + "]"),
        cfg_(cfg), filter_(cfg.filter),
        link_(lcm, uvms::bus::LinkFaultConfigFromEnv(), "uvms_nav:" + vehicle_) {
    namespace bus = uvms::bus;
    link_.Subscribe(bus::kTickChannel, &NavProcess::OnTick, this);
    link_.Subscribe(bus::ImuChannel(vehicle_), &NavProcess::OnRaw<uvms::imu_t>, this);
    link_.Subscribe(bus::DvlChannel(vehicle_), &NavProcess::OnRaw<uvms::dvl_t>, this);
    link_.Subscribe(bus::DepthChannel(vehicle_), &NavProcess::OnRaw<uvms::depth_t>, this);
    link_.Subscribe(bus::AhrsChannel(vehicle_), &NavProcess::OnRaw<uvms::ahrs_t>, this);
    link_.Subscribe(bus::UsblChannel(vehicle_), &NavProcess::OnRaw<uvms::usbl_t>, this);
    nav_channel_ = bus::NavChannel(vehicle_);
    status_channel_ = bus::NavStatusChannel(vehicle_);
  }

  std::vector<std::string> SubscribedChannels() const { return link_.channels(); }
  std::string ReceiveInline() { return link_.ReceiveInline(); }

  int Run(double first_tick_timeout_s) {
    return watchdog_.Serve(
        link_, [this] { return finished_; }, first_tick_timeout_s, cfg_.tick_timeout_s, who_,
        [this](const std::string& text) { PublishEvent(uvms::bus::kSeverityFatal, "PLANT_LOST", text); });
  }

  void PrintSummary(std::ostream& os) const {
    const auto h = filter_.Health();
    os << who_ << ": " << (finished_ ? "end of run" : "stopped") << " after " << solutions_
       << " solutions; accepted/rejected dvl " << h.dvl.accepted << "/" << h.dvl.rejected
       << ", depth " << h.depth.accepted << "/" << h.depth.rejected << ", ahrs "
       << h.ahrs.accepted << "/" << h.ahrs.rejected << ", usbl " << h.usbl.accepted << "/"
       << h.usbl.rejected << " (" << h.late_fixes_replayed << " late fixes re-propagated), "
       << rejected_messages_ << " message(s) failed validation, " << waits_
       << " tick(s) waited for a raw message, cpu " << uvms::cpu::ProcessSeconds() << " s";
    if (link_.config().active()) {
      os << "; lossy bus: dropped " << link_.dropped() << " of " << link_.received();
    }
    os << std::endl;
  }

 private:
  template <class Msg>
  void OnRaw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    Msg m;
    if (Reject(uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &m)) ||
        Reject(Check(m, channel))) {
      return;
    }
    sync_.Add(m);
  }
  static std::string Check(const uvms::imu_t& m, const std::string& c) { return uvms::bus::CheckImu(m, c); }
  static std::string Check(const uvms::dvl_t& m, const std::string& c) { return uvms::bus::CheckDvl(m, c); }
  static std::string Check(const uvms::depth_t& m, const std::string& c) { return uvms::bus::CheckDepth(m, c); }
  static std::string Check(const uvms::ahrs_t& m, const std::string& c) { return uvms::bus::CheckAhrs(m, c); }
  static std::string Check(const uvms::usbl_t& m, const std::string& c) { return uvms::bus::CheckUsbl(m, c); }

  bool Reject(const std::string& problem) {
    if (problem.empty()) return false;
    ++rejected_messages_;
    if (rejected_messages_ <= 10 || rejected_messages_ % 100 == 0) {
      std::cerr << who_ << ": warning: " << problem << "; message ignored ("
                << rejected_messages_ << " rejected so far)" << std::endl;
    }
    return true;
  }

  void OnTick(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    if (finished_) return;
    uvms::tick_t tick;
    if (Reject(uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &tick)) ||
        Reject(uvms::bus::CheckTick(tick, channel))) {
      return;
    }
    watchdog_.Heard();
    if (tick.end) {
      finished_ = true;
      return;
    }
    if (tick.tick == last_tick_) {
      // A re-published tick: the controller may have lost our solution. Send it again.
      if (has_solution_) Publish();
      return;
    }
    if (tick.tick < last_tick_) return;  // a stale duplicate
    const bool lockstep = tick.lockstep;
    if (lockstep && !sync_.Holds(tick)) {
      ++waits_;  // a raw datagram of this tick was lost: the plant re-publishes them
      return;
    }
    Apply(sync_.Take(tick, !lockstep));
    last_tick_ = tick.tick;
    if (tick.nav_utime == tick.utime && filter_.Initialised()) {
      Solution(tick.utime);
      Publish();
    }
  }

  // Feeds one tick's raw samples to the filter in time order (IMU first at equal times, so
  // that an aiding measurement at t is applied after propagating to t).
  void Apply(const uvms::bus::RawSensorSync::Batch& b) {
    std::vector<uvms::sensors::ImuSample> imu;
    for (const auto& m : b.imu) {
      const auto s = uvms::bus::FromMessage(m);
      imu.insert(imu.end(), s.begin(), s.end());
    }
    std::vector<uvms::sensors::UsblFix> usbl;
    for (const auto& m : b.usbl) {
      const auto s = uvms::bus::FromMessage(m);
      usbl.insert(usbl.end(), s.begin(), s.end());
    }
    for (const auto& x : imu) {
      if (!x.valid || !x.angular_rate_B.allFinite()) continue;
      recent_rates_B_.push_back(x.angular_rate_B);
      while (static_cast<int>(recent_rates_B_.size()) > cfg_.rate_average_samples) {
        recent_rates_B_.pop_front();
      }
    }
    std::vector<Pending> order;
    for (size_t i = 0; i < imu.size(); ++i) order.push_back({imu[i].t, 0, i});
    for (size_t i = 0; i < b.dvl.size(); ++i) order.push_back({uvms::bus::FromUtime(b.dvl[i].utime), 1, i});
    for (size_t i = 0; i < b.depth.size(); ++i) order.push_back({uvms::bus::FromUtime(b.depth[i].utime), 2, i});
    for (size_t i = 0; i < b.ahrs.size(); ++i) order.push_back({uvms::bus::FromUtime(b.ahrs[i].utime), 3, i});
    for (size_t i = 0; i < usbl.size(); ++i) order.push_back({usbl[i].t_delivered, 4, i});
    std::stable_sort(order.begin(), order.end(), [](const Pending& a, const Pending& c) {
      return a.t < c.t || (a.t == c.t && a.kind < c.kind);
    });
    for (const auto& p : order) {
      switch (p.kind) {
        case 0: filter_.AddImu(imu[p.index]); break;
        case 1: {
          const auto s = uvms::bus::FromMessage(b.dvl[p.index]);
          if (s.valid && s.altitude_m >= 0.0) altitude_ = s.altitude_m;
          if (!s.valid) altitude_ = -1.0;
          filter_.AddDvl(s);
          break;
        }
        case 2: filter_.AddDepth(uvms::bus::FromMessage(b.depth[p.index])); break;
        case 3: filter_.AddAhrs(uvms::bus::FromMessage(b.ahrs[p.index])); break;
        default: filter_.AddUsbl(usbl[p.index]); break;
      }
    }
  }

  void Solution(int64_t utime) {
    const auto e = filter_.Estimate();
    Eigen::Vector3d w_B = e.w_WB_B;
    if (cfg_.rate_average_samples > 1 && !recent_rates_B_.empty()) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const auto& w : recent_rates_B_) sum += w;
      w_B = sum / static_cast<double>(recent_rates_B_.size()) - filter_.State().gyro_bias_B;
    }
    nav_ = uvms::bus::ToNavMessage(utime, e.p_W, e.rpy, e.v_WB_B, w_B, altitude_);
    const auto h = filter_.Health();
    status_ = uvms::bus::ToNavStatusMessage(utime, StatusValues(e, h));
    has_solution_ = true;
    ++solutions_;
    // Health changes are events for the operator and the logs.
    if (status_.health != last_health_) {
      static const char* kNames[] = {"ok", "dead reckoning (no USBL fix accepted)",
                                     "degraded (no USBL fix and no DVL lock)", "not initialised"};
      const bool worse = status_.health > last_health_;
      PublishEvent(worse ? uvms::bus::kSeverityWarning : uvms::bus::kSeverityInfo,
                   worse ? "NAV_DEGRADED" : "NAV_RECOVERED",
                   vehicle_ + ": navigation " + kNames[status_.health] + " at t = " +
                       std::to_string(e.t) + " s, horizontal position std " +
                       std::to_string(h.horizontal_position_std_m) + " m");
      last_health_ = status_.health;
    }
  }

  // <V>_NAV_STATUS of the estimate `e` with the filter's health `h`.
  uvms::bus::NavStatusValues StatusValues(const uvms::nav::NavEstimate& e,
                                          const uvms::nav::NavHealth& h) const {
    uvms::bus::NavStatusValues st;
    const bool dvl_lost = h.dvl.t_last_accepted < 0.0 ||
                          e.t - h.dvl.t_last_accepted > cfg_.filter.dead_reckoning_after_s;
    st.health = h.dead_reckoning ? (dvl_lost ? uvms::bus::kNavHealthDegraded
                                             : uvms::bus::kNavHealthDeadReckoning)
                                 : uvms::bus::kNavHealthOk;
    const auto& P = e.covariance;
    const Eigen::Matrix3d R_WB =
        Eigen::Matrix3d(filter_.State().q_WB.normalized().toRotationMatrix());
    const Eigen::Matrix3d P_th_W =
        R_WB * P.block<3, 3>(uvms::nav::kIdxTh, uvms::nav::kIdxTh) * R_WB.transpose();
    for (int i = 0; i < 3; ++i) {
      st.position_std(i) = std::sqrt(std::max(0.0, P(uvms::nav::kIdxP + i, uvms::nav::kIdxP + i)));
      st.velocity_std(i) = std::sqrt(std::max(0.0, P(uvms::nav::kIdxV + i, uvms::nav::kIdxV + i)));
      st.attitude_std(i) = std::sqrt(std::max(0.0, P_th_W(i, i)));
      st.accel_bias(i) = filter_.State().accel_bias_B(i);
      st.gyro_bias(i) = filter_.State().gyro_bias_B(i);
    }
    uvms::bus::NavSensorValues imu;
    imu.accepted = h.imu_accepted;
    imu.rejected = h.imu_rejected;
    st.sensors = {imu};
    const uvms::nav::SensorHealth* aiding[4] = {&h.dvl, &h.depth, &h.ahrs, &h.usbl};
    for (const auto* s : aiding) {
      uvms::bus::NavSensorValues x;
      x.accepted = s->accepted;
      x.rejected = s->rejected;
      x.last_nis = s->last_nis;
      for (int i = 0; i < std::min(3, s->last_innovation_dim); ++i) x.last_innovation(i) = s->last_innovation(i);
      st.sensors.push_back(x);
    }
    st.time_since_usbl = h.usbl.t_last_accepted < 0.0 ? -1.0 : e.t - h.usbl.t_last_accepted;
    st.late_fixes = h.late_fixes_replayed;
    return st;
  }

  void Publish() {
    uvms::bus::Publish(lcm_, nav_channel_, &nav_);
    uvms::bus::Publish(lcm_, status_channel_, &status_);
  }

  void PublishEvent(int8_t severity, const std::string& code, const std::string& text) {
    uvms::bus::PublishEvent(lcm_, has_solution_ ? nav_.utime : 0, severity, "uvms_nav:" + vehicle_,
                            code, vehicle_, text);
  }

  lcm::LCM* lcm_;
  std::string vehicle_, who_;
  NavProcessConfig cfg_;
  uvms::nav::NavFilter filter_;
  uvms::bus::FaultyLink link_;
  uvms::bus::RawSensorSync sync_;
  std::string nav_channel_, status_channel_;
  uvms::nav_t nav_{};
  uvms::nav_status_t status_{};
  bool has_solution_ = false;
  int8_t last_health_ = uvms::bus::kNavHealthOk;
  double altitude_ = -1.0;
  std::deque<Eigen::Vector3d> recent_rates_B_;  // the newest gyro samples (rate_average_samples)
  bool finished_ = false;
  uvms::bus::TickWatchdog watchdog_;
  int64_t last_tick_ = -1;
  int64_t solutions_ = 0, waits_ = 0;
  int rejected_messages_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  uvms::bus::ClientArgs args;
  if (const int rc = uvms::bus::ParseClientArgs(argc, argv, "uvms_nav", kUsage, true, &args);
      rc >= 0) {
    return rc;
  }
  const std::string& config_path = args.config;
  const std::string& vehicle = args.vehicle;
  const std::string& url = args.lcm_url;
  const bool check = args.check, print_subscriptions = args.print_subscriptions;
  const double idle_timeout = args.idle_timeout_s;
  if (config_path.empty() || (vehicle.empty() && !check)) {
    std::cerr << "uvms_nav: error: --config and --vehicle are required\n" << kUsage;
    return 2;
  }
  if (!vehicle.empty() && !uvms::bus::IsValidVehicleName(vehicle)) {
    std::cerr << "uvms_nav: error: --vehicle '" << vehicle
              << "' is not a valid channel prefix ([A-Za-z][A-Za-z0-9_]*)\n";
    return 2;
  }
  const std::string who = "uvms_nav[" + (vehicle.empty() ? std::string("*") : vehicle) + "]";
  const auto loaded = uvms::config::LoadReporting<NavProcessConfig>(
      who, config_path, args.key_report, LoadNavProcessConfig);
  if (!loaded) return 2;
  const NavProcessConfig& cfg = *loaded;
  if (check) {
    std::cout << "uvms_nav: " << config_path << ": valid navigation config\n";
    return 0;
  }
  if (!print_subscriptions) {
    uvms::bus::ApplyBusSecurityOrExit(args.bus_key, args.bus_allow_sources,
                                      uvms::bus::NavSender(vehicle), who);
  }
  std::unique_ptr<lcm::LCM> lcm = print_subscriptions ? std::make_unique<lcm::LCM>("memq://")
                                                      : uvms::bus::OpenLcmOrExit(url, who);
  NavProcess nav(lcm.get(), vehicle, cfg);
  if (print_subscriptions) {
    for (const auto& c : nav.SubscribedChannels()) std::cout << c << "\n";
    return 0;
  }
  if (const std::string why = nav.ReceiveInline(); !why.empty()) {
    std::cerr << who << ": note: " << why << std::endl;
  }
  std::cerr << who << ": ready on " << url << std::endl;
  const int rc = nav.Run(idle_timeout);
  nav.PrintSummary(std::cerr);
  return rc;
}
