// uvms_acomms: the water between the vehicles' acoustic modems (docs/COMMS.md, docs/ICD.md
// "Acoustic communication"). A lockstep client like uvms_nav: it hears SIM_TICK, the modems'
// positions (SIM_MODEM_GEOMETRY, from the plant) and every vehicle's <V>_MODEM_TX, runs the
// channel model (common/acomms, uvms::acomms::AcousticChannel) and publishes every vehicle's
// <V>_MODEM_RX for each tick. Time comes from the messages.
//
// Tick k (lockstep): it steps once it holds SIM_MODEM_GEOMETRY of t_k and, for k >= 1, the
// <V>_MODEM_TX of tick k-1 of every vehicle. It then transmits the frames of tick k-1 with the
// positions at t_{k-1} (held from the previous tick), delivers every reception that ends in
// (t_{k-1}, t_k] and publishes <V>_MODEM_RX (utime t_k) for every vehicle, possibly empty. A
// re-published tick gets the same packets again; a lost <V>_MODEM_TX comes back because a
// controller that cannot step a tick re-sends its newest one. In real time it steps each tick
// at once with what it holds.
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "uvms/acomms/channel.h"
#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/events.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/process_args.h"
#include "uvms/bus/tick_watchdog.h"
#include "uvms/bus/link_faults.h"
#include "uvms/bus/modem_messages.h"
#include "uvms/bus/plant_messages.h"
#include "uvms/bus/validate.h"
#include "uvms/common/cpu_time.h"
#include "uvms/config/config.h"
#include "uvms/config/load_reporting.h"

namespace {

constexpr const char* kUsage =
    "usage: uvms_acomms --config SCENARIO.yaml [--lcm-url URL] [--idle-timeout S]\n"
    "       uvms_acomms --config SCENARIO.yaml --check [--key-report FILE]\n"
    "  --config        scenario file with a `comms:` section (comms.modem, comms.loss_rate),\n"
    "                  water.sound_speed_m_s, seed, vehicles\n"
    "  --lcm-url       LCM URL (default $UVMS_LCM_URL or udpm://239.255.76.67:7667?ttl=0)\n"
    "  --idle-timeout S  exit with code 4 when the first SIM_TICK does not arrive within S wall\n"
    "                  seconds (60); after it, sim.lockstep.tick_timeout_s applies\n"
    "  --print-subscriptions  print the channels it listens to and exit\n"
    "  --check         load the comms config and exit (0 = valid)\n"
    "  --bus-key FILE  authenticated bus: sign every message with the run's key (FILE: 32..4096\n"
    "                  bytes, mode 0600) and drop received ones that fail (docs/SECURITY.md)\n"
    "  --bus-allow-sources CH=ADDR[,ADDR][;CH=...]  accept CH only from these IPv4 addresses\n"
    "exit codes: 0 end of run, 2 bad config or arguments, 3 LCM unusable, 4 no SIM_TICK\n"
    "(the plant is gone)\n";

struct AcommsConfig {
  uvms::acomms::ChannelConfig channel;
  std::vector<std::string> vehicles;
  double tick_timeout_s = 5.0;
};

// @throws config::ConfigError naming the file and key.
AcommsConfig LoadAcommsConfig(const uvms::config::Node& root) {
  AcommsConfig c;
  const uvms::config::Node vs = root["vehicles"];
  if (!vs.IsSequence() || vs.size() == 0) vs.Fail("a list of vehicles");
  for (size_t i = 0; i < vs.size(); ++i) c.vehicles.push_back(vs[i].GetString("name", "UVMS" + std::to_string(i)));
  if (!root.Has("comms")) root.Fail("a `comms:` section (uvms_acomms runs the acoustic channel)");
  const uvms::config::Node cm = root["comms"];
  cm.CheckKeys({"enabled", "modem", "loss_rate", "outages_s"});
  auto& ch = c.channel;
  ch.num_modems = static_cast<int>(c.vehicles.size());
  ch.seed = static_cast<uint64_t>(root["seed"].AsInt());
  ch.sound_speed_m_s = root.Has("water.sound_speed_m_s")
                           ? root["water.sound_speed_m_s"].AsPositive("[m/s]")
                           : 1500.0;
  if (cm.Has("loss_rate")) {
    ch.loss_rate = cm["loss_rate"].AsInRange(0.0, 0.99, "(a probability; 0.99 at most)");
  }
  if (cm.Has("outages_s")) {
    const uvms::config::Node o = cm["outages_s"];
    if (!o.IsSequence()) o.Fail("a list of [from, to] simulation times [s]");
    for (size_t i = 0; i < o.size(); ++i) {
      const auto ft = o[i].AsDoubles(2);
      if (!(ft[0] >= 0.0 && ft[1] > ft[0])) o[i].Fail("[from, to] with 0 <= from < to [s]");
      ch.outages.emplace_back(uvms::acomms::ToUtime(ft[0]), uvms::acomms::ToUtime(ft[1]));
    }
  }
  const uvms::config::Node m = cm["modem"];
  m.CheckKeys({"name", "source", "bit_rate_bps", "max_payload_bytes", "header_bytes",
               "overhead_s", "max_range_m", "range_loss_width_m"});
  auto& spec = ch.modem;
  spec.name = m.GetString("name", "modem");
  const std::string source = m.GetString("source", "");  // documentation only (docs/COMMS.md)
  (void)source;
  spec.bit_rate_bps = m["bit_rate_bps"].AsPositive("[bit/s]");
  spec.max_payload_bytes = static_cast<int>(m["max_payload_bytes"].AsInRange(1, 65536, "[bytes]"));
  if (m.Has("header_bytes")) {
    spec.header_bytes = static_cast<int>(m["header_bytes"].AsInRange(0, 4096, "[bytes]"));
  }
  if (m.Has("overhead_s")) spec.overhead_s = m["overhead_s"].AsNonNegative("[s]");
  spec.max_range_m = m["max_range_m"].AsPositive("[m]");
  spec.range_loss_width_m = m.Has("range_loss_width_m") ? m["range_loss_width_m"].AsPositive("[m]")
                                                        : 0.1 * spec.max_range_m;
  if (root.Has("sim.lockstep.tick_timeout_s")) {
    c.tick_timeout_s = root["sim.lockstep.tick_timeout_s"].AsPositive("[s]");
  }
  try {
    uvms::acomms::AcousticChannel probe(ch);
  } catch (const std::invalid_argument& e) {
    cm.Fail(std::string("a valid acoustic channel (") + e.what() + ")");
  }
  return c;
}

class AcommsProcess {
 public:
  AcommsProcess(lcm::LCM* lcm, const AcommsConfig& cfg)
      : lcm_(lcm), cfg_(cfg), channel_(cfg.channel),
        link_(lcm, uvms::bus::LinkFaultConfigFromEnv(), "uvms_acomms") {
    namespace bus = uvms::bus;
    link_.Subscribe(bus::kTickChannel, &AcommsProcess::OnTick, this);
    link_.Subscribe(bus::kModemGeometryChannel, &AcommsProcess::OnGeometry, this);
    for (size_t v = 0; v < cfg_.vehicles.size(); ++v) {
      const std::string ch = bus::ModemTxChannel(cfg_.vehicles[v]);
      vehicle_of_channel_[ch] = static_cast<int>(v);
      link_.Subscribe(ch, &AcommsProcess::OnTx, this);
      rx_channels_.push_back(bus::ModemRxChannel(cfg_.vehicles[v]));
    }
    tx_.resize(cfg_.vehicles.size());
  }

  std::vector<std::string> SubscribedChannels() const { return link_.channels(); }
  std::string ReceiveInline() { return link_.ReceiveInline(); }

  int Run(double first_tick_timeout_s) {
    return watchdog_.Serve(
        link_, [this] { return finished_; }, first_tick_timeout_s, cfg_.tick_timeout_s, "uvms_acomms",
        [this](const std::string& text) { PublishEvent(uvms::bus::kSeverityFatal, "PLANT_LOST", "", text); });
  }

  void PrintSummary(std::ostream& os) const {
    const auto& s = channel_.stats();
    os << "uvms_acomms: " << (finished_ ? "end of run" : "stopped") << " after " << steps_
       << " ticks; modem " << cfg_.channel.modem.name << "; frames_sent " << s.frames_sent
       << " bytes_sent " << s.bytes_sent << " delivered " << s.delivered << " lost_collision "
       << s.lost_collision << " lost_half_duplex " << s.lost_half_duplex << " lost_random "
       << s.lost_random << " lost_outage " << s.lost_outage << " refused " << s.refused << "; " << rejected_
       << " message(s) failed validation, " << waits_ << " tick(s) waited, cpu "
       << uvms::cpu::ProcessSeconds() << " s";
    if (link_.config().active()) {
      os << "; lossy bus: dropped " << link_.dropped() << " of " << link_.received();
    }
    os << std::endl;
  }

 private:
  bool Reject(const std::string& problem) {
    if (problem.empty()) return false;
    ++rejected_;
    if (rejected_ <= 10 || rejected_ % 100 == 0) {
      std::cerr << "uvms_acomms: warning: " << problem << "; message ignored (" << rejected_
                << " rejected so far)" << std::endl;
    }
    return true;
  }

  void OnGeometry(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    uvms::modem_geometry_t m;
    if (Reject(uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &m)) ||
        Reject(uvms::bus::CheckModemGeometry(m, channel))) {
      return;
    }
    if (m.num_modems != cfg_.channel.num_modems) {
      Reject(channel + ": field 'num_modems' is " + std::to_string(m.num_modems) + ", expected " +
             std::to_string(cfg_.channel.num_modems) + " (the scenario's vehicles)");
      return;
    }
    if (m.tick <= last_tick_) return;  // already used
    geometry_[m.tick] = m;
    TryStep();
  }

  void OnTx(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    uvms::modem_packet_t m;
    if (Reject(uvms::bus::Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &m)) ||
        Reject(uvms::bus::CheckModemPacket(m, channel, false, cfg_.channel.num_modems))) {
      return;
    }
    const int v = vehicle_of_channel_.at(channel);
    for (int i = 0; i < m.num_frames; ++i) {
      if (m.src[i] != v) {
        Reject(channel + ": field 'src[" + std::to_string(i) + "]' is " + std::to_string(m.src[i]) +
               ", expected " + std::to_string(v) + " (the channel's own vehicle)");
        return;
      }
    }
    if (m.tick < last_tick_) return;  // frames of tick k-1 are used at tick k
    tx_[static_cast<size_t>(v)].emplace(m.tick, m);
    TryStep();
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
      PublishRx();  // a re-published tick: a controller may have lost its packet
      return;
    }
    if (tick.tick < last_tick_) return;
    if (!waiting_ || waiting_->tick != tick.tick) {
      waiting_ = tick;
      if (!Ready(tick)) ++waits_;
    }
    TryStep();
  }

  bool Ready(const uvms::tick_t& tick) const {
    if (!tick.lockstep) return geometry_.count(tick.tick) > 0;
    if (geometry_.count(tick.tick) == 0) return false;
    if (tick.tick == 0) return true;
    for (const auto& q : tx_) {
      if (q.count(tick.tick - 1) == 0) return false;
    }
    return true;
  }

  void TryStep() {
    if (!waiting_ || !Ready(*waiting_)) return;
    const uvms::tick_t tick = *waiting_;
    waiting_.reset();
    Step(tick);
  }

  void Step(const uvms::tick_t& tick) {
    const int n = cfg_.channel.num_modems;
    // 1. The frames handed over up to tick k-1, sent from where the modems were then.
    if (has_prev_positions_) {
      for (int v = 0; v < n; ++v) {
        auto& q = tx_[static_cast<size_t>(v)];
        for (auto it = q.begin(); it != q.end() && it->first < tick.tick;) {
          Transmit(v, it->second);
          it = q.erase(it);
        }
      }
    }
    // 2. Every reception that ends by t_k.
    const auto deliveries = channel_.DeliverUpTo(tick.utime);
    std::vector<std::vector<uvms::bus::ModemFrame>> received(static_cast<size_t>(n));
    for (const auto& d : deliveries) {
      uvms::bus::ModemFrame f;
      f.src = d.src;
      f.dst = d.dst;
      f.send_utime = d.send_utime;
      f.arrival_utime = d.arrival_utime;
      f.payload = d.payload;
      received[static_cast<size_t>(d.receiver)].push_back(std::move(f));
    }
    rx_.clear();
    for (const auto& frames : received) {
      rx_.push_back(uvms::bus::ToModemPacket(tick.utime, rx_seq_, tick.tick, frames));
    }
    ++rx_seq_;
    // 3. Where the modems are now, for the frames of this tick.
    prev_positions_ = uvms::bus::ModemPositions(geometry_.at(tick.tick));
    has_prev_positions_ = true;
    geometry_.erase(geometry_.begin(), geometry_.upper_bound(tick.tick));
    last_tick_ = tick.tick;
    ++steps_;
    PublishRx();
  }

  void Transmit(int v, const uvms::modem_packet_t& m) {
    for (auto& x : uvms::bus::FramesOf(m)) {
      uvms::acomms::Frame f;
      f.src = v;
      f.dst = x.dst;
      f.hand_utime = x.send_utime;
      f.payload = std::move(x.payload);
      const std::string why = channel_.Transmit(f, prev_positions_);
      if (!why.empty()) {
        const std::string text = cfg_.vehicles[static_cast<size_t>(v)] + ": " + why;
        std::cerr << "uvms_acomms: error: " << text << std::endl;
        PublishEvent(uvms::bus::kSeverityError, "MODEM_FRAME_REFUSED",
                     cfg_.vehicles[static_cast<size_t>(v)], text);
      }
    }
  }

  void PublishRx() {
    for (size_t v = 0; v < rx_.size(); ++v) uvms::bus::Publish(lcm_, rx_channels_[v], &rx_[v]);
  }

  void PublishEvent(int8_t severity, const std::string& code, const std::string& vehicle,
                    const std::string& text) {
    uvms::bus::PublishEvent(lcm_, rx_.empty() ? 0 : rx_[0].utime, severity, "uvms_acomms", code,
                            vehicle, text);
  }

  lcm::LCM* lcm_;
  AcommsConfig cfg_;
  uvms::acomms::AcousticChannel channel_;
  uvms::bus::FaultyLink link_;
  std::map<std::string, int> vehicle_of_channel_;
  std::vector<std::string> rx_channels_;
  std::vector<std::map<int64_t, uvms::modem_packet_t>> tx_;  // per vehicle, by tick
  std::map<int64_t, uvms::modem_geometry_t> geometry_;        // by tick
  std::vector<Eigen::Vector3d> prev_positions_;
  bool has_prev_positions_ = false;
  std::vector<uvms::modem_packet_t> rx_;  // the packets of the last tick stepped
  std::optional<uvms::tick_t> waiting_;
  int64_t rx_seq_ = 0;
  int64_t last_tick_ = -1;
  int64_t steps_ = 0, waits_ = 0;
  int rejected_ = 0;
  bool finished_ = false;
  uvms::bus::TickWatchdog watchdog_;
};

}  // namespace

int main(int argc, char** argv) {
  uvms::bus::ClientArgs args;
  if (const int rc = uvms::bus::ParseClientArgs(argc, argv, "uvms_acomms", kUsage, false, &args);
      rc >= 0) {
    return rc;
  }
  if (args.config.empty()) {
    std::cerr << "uvms_acomms: error: --config is required\n" << kUsage;
    return 2;
  }
  const std::string& config_path = args.config;
  const std::string& url = args.lcm_url;
  const bool check = args.check, print_subscriptions = args.print_subscriptions;
  const double idle_timeout = args.idle_timeout_s;
  const auto loaded = uvms::config::LoadReporting<AcommsConfig>(
      "uvms_acomms", config_path, args.key_report, LoadAcommsConfig);
  if (!loaded) return 2;
  const AcommsConfig& cfg = *loaded;
  if (check) {
    std::cout << "uvms_acomms: " << config_path << ": valid comms config (modem "
              << cfg.channel.modem.name << ", " << cfg.channel.num_modems << " modems)\n";
    return 0;
  }
  if (!print_subscriptions) {
    uvms::bus::ApplyBusSecurityOrExit(args.bus_key, args.bus_allow_sources,
                                      uvms::bus::AcommsSender(), "uvms_acomms");
  }
  std::unique_ptr<lcm::LCM> lcm = print_subscriptions ? std::make_unique<lcm::LCM>("memq://")
                                                      : uvms::bus::OpenLcmOrExit(url, "uvms_acomms");
  AcommsProcess proc(lcm.get(), cfg);
  if (print_subscriptions) {
    for (const auto& c : proc.SubscribedChannels()) std::cout << c << "\n";
    return 0;
  }
  if (const std::string why = proc.ReceiveInline(); !why.empty()) {
    std::cerr << "uvms_acomms: note: " << why << std::endl;
  }
  std::cerr << "uvms_acomms: ready on " << url << " (modem " << cfg.channel.modem.name << ", "
            << cfg.channel.modem.bit_rate_bps << " bit/s, " << cfg.channel.modem.max_payload_bytes
            << " B frames, loss rate " << cfg.channel.loss_rate << ")" << std::endl;
  const int rc = proc.Run(idle_timeout);
  proc.PrintSummary(std::cerr);
  return rc;
}
