#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/validate.h"

namespace uvms::bus {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// handleTimeout takes whole milliseconds; wait at least 1 ms so the loop never spins.
int ToWaitMs(double seconds) {
  return std::max(1, static_cast<int>(std::ceil(seconds * 1e3)));
}

}  // namespace

LockstepServer::LockstepServer(lcm::LCM* lcm, LockstepServerConfig config)
    : lcm_(lcm), config_(std::move(config)), link_(lcm, LinkFaultConfigFromEnv(), config_.source) {
  if (!(config_.dt > 0.0)) {
    throw std::invalid_argument("LockstepServer: dt must be > 0 s, got " +
                                std::to_string(config_.dt));
  }
  for (const auto& v : config_.vehicles) {
    if (!IsValidVehicleName(v)) {
      throw std::invalid_argument("LockstepServer: vehicle name '" + v +
                                  "' is not a valid channel prefix ([A-Za-z][A-Za-z0-9_]*)");
    }
    if (hello_.count(v) != 0) {
      throw std::invalid_argument("LockstepServer: vehicle name '" + v + "' appears twice");
    }
    const auto c = config_.counts.find(v);
    if (c == config_.counts.end() || c->second.thrusters < 1 || c->second.joints < 0) {
      throw std::invalid_argument("LockstepServer: vehicle '" + v +
                                  "' has no thruster (>= 1) and joint (>= 0) counts to check its "
                                  "commands against");
    }
    hello_[v] = false;
    const std::string channel = CmdChannel(v);
    vehicle_of_channel_[channel] = v;
    link_.Subscribe(channel, &LockstepServer::OnCommand, this);
  }
}

LockstepServer::~LockstepServer() = default;

void LockstepServer::OnCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const auto it = vehicle_of_channel_.find(channel);
  if (it == vehicle_of_channel_.end()) return;
  const std::string& v = it->second;
  actuator_cmd_t decoded;
  std::string problem = Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &decoded);
  if (!problem.empty()) {
    rejected_.push_back({v, -1, std::move(problem)});
    return;
  }
  const actuator_cmd_t* msg = &decoded;
  if (IsLost(v)) {
    // A lost controller speaks again (restarted: its hello; or late). It is waited for again
    // from the next tick on, if the config allows; until then its commands are ignored.
    if (config_.rejoin && config_.lost_policy == LostPolicy::kFailsafe &&
        std::find(rejoining_.begin(), rejoining_.end(), v) == rejoining_.end()) {
      rejoining_.push_back(v);
    }
    return;
  }
  last_heard_[v] = Clock::now();
  if (msg->tick < 0) {
    hello_[v] = true;
    return;
  }
  // A bad command is reported whatever its tick and is not an answer: in lockstep the tick
  // waits for a valid one (re-published after retransmit_timeout_s, the sender lost after
  // lost_limit_s); in real time the newest valid command stays in force.
  problem = CheckCommand(*msg, channel, config_.counts.at(v));
  if (!problem.empty()) {
    rejected_.push_back({v, msg->tick, std::move(problem)});
    return;
  }
  if (config_.lockstep && msg->tick < awaited_tick_) {
    ++stale_commands_;
    return;
  }
  if (config_.lockstep && msg->tick > awaited_tick_) {
    rejected_.push_back({v, msg->tick,
                         channel + ": field 'tick' is " + std::to_string(msg->tick) +
                             " while tick " + std::to_string(awaited_tick_) + " is being served"});
    return;
  }
  if (config_.lockstep) {
    newest_[v] = *msg;
  } else {
    unanswered_since_.erase(v);
    const auto n = newest_.find(v);
    if (n == newest_.end() || msg->tick >= n->second.tick) newest_[v] = *msg;
  }
}

std::vector<std::string> LockstepServer::SubscribedChannels() const { return link_.channels(); }

bool LockstepServer::IsLost(const std::string& v) const {
  return std::find(lost_.begin(), lost_.end(), v) != lost_.end();
}

std::vector<LockstepServer::RejectedCommand> LockstepServer::TakeRejectedCommands() {
  std::vector<RejectedCommand> out;
  out.swap(rejected_);
  return out;
}

std::vector<std::string> LockstepServer::WaitForHellos() {
  const auto t0 = Clock::now();
  auto missing = [this] {
    std::vector<std::string> m;
    for (const auto& [v, ok] : hello_) {
      if (!ok) m.push_back(v);
    }
    return m;
  };
  while (!missing().empty() && SecondsSince(t0) < config_.hello_timeout_s) {
    link_.HandleTimeout(20);
  }
  std::vector<std::string> m = missing();
  for (const auto& v : m) {
    PublishEvent(0, event_t::SEVERITY_FATAL, "NO_HELLO", v,
                 "controller of " + v + " did not say hello (" + CmdChannel(v) +
                     " with tick -1) within " + std::to_string(config_.hello_timeout_s) +
                     " s: start uvms_ctrl --vehicle " + v + " on the same LCM URL");
  }
  return m;
}

void LockstepServer::PublishTick(int64_t k, int64_t utime, bool end, int attempt,
                                 const SensorStamps& stamps) {
  if (drop_tick_filter && drop_tick_filter(k, attempt)) return;
  tick_t tick{};
  tick.utime = utime;
  tick.tick = k;
  tick.dt = config_.dt;
  tick.end = end;
  tick.attempt = attempt;
  tick.lockstep = config_.lockstep;
  tick.nav_utime = stamps.nav;
  tick.ft_utime = stamps.ft;
  tick.joints_utime = stamps.joints;
  tick.imu_utime = stamps.imu;
  tick.dvl_utime = stamps.dvl;
  tick.depth_utime = stamps.depth;
  tick.ahrs_utime = stamps.ahrs;
  tick.usbl_utime = stamps.usbl;
  tick.modem_utime = stamps.modem;
  uvms::bus::Publish(lcm_, kTickChannel, &tick);
}

void LockstepServer::Pump(double seconds) {
  const auto t0 = Clock::now();
  double left = seconds;
  while (left > 0.0) {
    link_.HandleTimeout(ToWaitMs(left));
    left = seconds - SecondsSince(t0);
  }
}

TickResult LockstepServer::RunTick(int64_t k, int64_t utime, bool end,
                                   const std::function<void()>& publish_sensors,
                                   const SensorStamps& stamps) {
  TickResult result;
  awaited_tick_ = k;
  for (const auto& v : rejoining_) {
    lost_.erase(std::find(lost_.begin(), lost_.end(), v));
    unanswered_since_.erase(v);
    PublishEvent(utime, event_t::SEVERITY_INFO, "VEHICLE_REJOINED", v,
                 "controller of " + v + " is back (sim.lockstep.rejoin: true); waited for "
                 "again from tick " + std::to_string(k));
  }
  rejoining_.clear();
  if (config_.lockstep) {
    for (auto it = newest_.begin(); it != newest_.end();) {
      it = it->second.tick == k ? std::next(it) : newest_.erase(it);
    }
  }
  if (publish_sensors) publish_sensors();
  PublishTick(k, utime, end, 0, stamps);
  if (end) {
    // Nothing answers the end tick; repeat it so that a lost datagram does not strand a
    // controller.
    for (int attempt = 1; attempt < kEndRepeats; ++attempt) {
      link_.HandleTimeout(10);
      PublishTick(k, utime, end, attempt, stamps);
    }
    return result;
  }

  if (!config_.lockstep) {
    const auto published = Clock::now();
    for (const auto& v : config_.vehicles) {
      if (!IsLost(v) && unanswered_since_.count(v) == 0) unanswered_since_[v] = published;
    }
    auto all_in = [&] {
      for (const auto& v : config_.vehicles) {
        if (IsLost(v)) continue;  // not waited for (failsafe) until it rejoins
        const auto it = newest_.find(v);
        if (it == newest_.end() || it->second.tick < k) return false;
      }
      return true;
    };
    for (;;) {
      while (link_.HandleTimeout(0) > 0) {
      }
      const double left = config_.realtime_command_wait_s - SecondsSince(published);
      if (all_in() || left <= 0.0) break;
      link_.HandleTimeout(ToWaitMs(std::min(left, 0.005)));
    }
    CheckRealtimeLoss(k, utime, &result);
    if (result.status == TickResult::Status::kLost) return result;
    const auto now = Clock::now();
    for (const auto& v : config_.vehicles) {
      const auto heard = last_heard_.find(v);
      if (heard != last_heard_.end()) {
        result.silent_s[v] = std::chrono::duration<double>(now - heard->second).count();
      }
      const auto it = newest_.find(v);
      if (it == newest_.end() || IsLost(v)) {
        result.missing.push_back(v);
      } else {
        result.commands[v] = it->second;
        result.command_age_s[v] = static_cast<double>(utime - it->second.utime) * 1e-6;
      }
    }
    return result;
  }

  const auto first_pub = Clock::now();
  auto last_pub = first_pub;
  for (;;) {
    std::vector<std::string> pending;
    for (const auto& v : config_.vehicles) {
      if (IsLost(v)) continue;
      if (newest_.count(v) == 0) pending.push_back(v);
    }
    if (pending.empty()) {
      round_trips_s_.push_back(SecondsSince(first_pub));
      break;
    }

    const double since_first = SecondsSince(first_pub);
    if (since_first >= config_.lost_limit_s) {
      for (const auto& v : pending) {
        lost_.push_back(v);
        PublishEvent(utime, event_t::SEVERITY_ERROR, "VEHICLE_LOST", v,
                     "controller of " + v + " did not answer tick " + std::to_string(k) +
                         " within " + std::to_string(config_.lost_limit_s) + " s (" +
                         std::to_string(result.republications) + " re-publications); " +
                         (config_.lost_policy == LostPolicy::kAbort
                              ? "aborting the run"
                              : "failsafe: its actuators are zeroed from now on"));
      }
      if (config_.lost_policy == LostPolicy::kAbort) {
        result.status = TickResult::Status::kLost;
        result.missing = pending;
        break;
      }
      continue;
    }
    const double to_retransmit = config_.retransmit_timeout_s - SecondsSince(last_pub);
    if (to_retransmit <= 0.0) {
      ++result.republications;
      ++republications_;
      if (publish_sensors) publish_sensors();
      PublishTick(k, utime, end, result.republications, stamps);
      last_pub = Clock::now();
      continue;
    }
    link_.HandleTimeout(
        ToWaitMs(std::min(to_retransmit, config_.lost_limit_s - since_first)));
  }
  for (const auto& v : config_.vehicles) {
    const auto it = newest_.find(v);
    if (it != newest_.end()) {
      result.commands[v] = it->second;
      result.command_age_s[v] = 0.0;
    } else if (result.status == TickResult::Status::kOk) {
      result.missing.push_back(v);  // lost earlier under the failsafe policy
    }
  }
  return result;
}

void LockstepServer::CheckRealtimeLoss(int64_t k, int64_t utime, TickResult* result) {
  const auto now = Clock::now();
  std::vector<std::string> lost;
  for (const auto& v : config_.vehicles) {
    const auto it = unanswered_since_.find(v);
    if (IsLost(v) || it == unanswered_since_.end()) continue;
    if (std::chrono::duration<double>(now - it->second).count() >= config_.lost_limit_s) {
      lost.push_back(v);
    }
  }
  for (const auto& v : lost) {
    lost_.push_back(v);
    unanswered_since_.erase(v);
    newest_.erase(v);
    const auto heard = last_heard_.find(v);
    const std::string silent =
        heard == last_heard_.end()
            ? std::string("nothing heard from it")
            : "its last datagram, a command or a hello, " +
                  std::to_string(std::chrono::duration<double>(now - heard->second).count()) +
                  " s ago";
    PublishEvent(utime, event_t::SEVERITY_ERROR, "VEHICLE_LOST", v,
                 "controller of " + v + " answered no tick for " +
                     std::to_string(config_.lost_limit_s) + " s of wall time up to tick " +
                     std::to_string(k) + " (real time; " + silent + "); " +
                     (config_.lost_policy == LostPolicy::kAbort
                          ? "aborting the run"
                          : "failsafe: its actuators are zeroed from now on"));
  }
  if (!lost.empty() && config_.lost_policy == LostPolicy::kAbort) {
    result->status = TickResult::Status::kLost;
    result->missing = lost;
  }
}

void LockstepServer::PublishEvent(int64_t utime, int8_t severity, const std::string& code,
                                  const std::string& vehicle, const std::string& text) {
  event_t ev{};
  ev.utime = utime;
  ev.severity = severity;
  ev.source = config_.source;
  ev.code = code;
  ev.vehicle = vehicle;
  ev.text = text;
  uvms::bus::Publish(lcm_, kEventChannel, &ev);
  if (severity >= event_t::SEVERITY_ERROR) {
    std::cerr << config_.source << ": SIM_EVENT " << code << " " << vehicle << " at t = "
              << static_cast<double>(utime) * 1e-6 << " s: " << text << std::endl;
  }
}

}  // namespace uvms::bus
