#include <iostream>
#include <sstream>
#include <stdexcept>

#include "uvms/bus/auth.h"
#include "uvms/bus/channels.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/validate.h"

namespace uvms::bus {

LockstepClient::LockstepClient(lcm::LCM* lcm, std::string vehicle, int num_joints,
                               StepFunction step)
    : lcm_(lcm), link_(lcm, LinkFaultConfigFromEnv(), vehicle), vehicle_(std::move(vehicle)),
      num_joints_(num_joints), step_(std::move(step)) {
  if (num_joints_ < 1) {
    throw std::invalid_argument("LockstepClient: num_joints must be >= 1 (the arm's joints), got " +
                                std::to_string(num_joints_));
  }
  if (!IsValidVehicleName(vehicle_)) {
    throw std::invalid_argument("LockstepClient: vehicle name '" + vehicle_ +
                                "' is not a valid channel prefix ([A-Za-z][A-Za-z0-9_]*)");
  }
  if (!step_) throw std::invalid_argument("LockstepClient: step function is empty");
  cmd_channel_ = CmdChannel(vehicle_);
  link_.Subscribe(kTickChannel, &LockstepClient::OnTick, this);
  link_.Subscribe(NavChannel(vehicle_), &LockstepClient::OnNav, this);
  link_.Subscribe(FtChannel(vehicle_), &LockstepClient::OnFt, this);
  link_.Subscribe(JointsChannel(vehicle_), &LockstepClient::OnJoints, this);
}

LockstepClient::~LockstepClient() = default;

std::vector<std::string> LockstepClient::SubscribedChannels() const { return link_.channels(); }

void LockstepClient::SendHello() {
  actuator_cmd_t hello{};
  hello.tick = -1;
  uvms::bus::Publish(lcm_, cmd_channel_, &hello);
}

bool LockstepClient::Reject(const std::string& problem) {
  if (problem.empty()) return false;
  ++rejected_;
  // Every rejection is counted; the log names the first ten and then every hundredth.
  if (rejected_ <= 10 || rejected_ % 100 == 0) {
    std::cerr << "uvms_ctrl[" << vehicle_ << "]: warning: " << problem
              << "; message ignored, the last valid one is kept (" << rejected_
              << " rejected so far)" << std::endl;
  }
  return true;
}

namespace {
std::string Check(const tick_t& m, const std::string& channel) { return CheckTick(m, channel); }
std::string Check(const nav_t& m, const std::string& channel) { return CheckNav(m, channel); }
std::string Check(const wrench_t& m, const std::string& channel) { return CheckWrench(m, channel); }
std::string Check(const modem_packet_t& m, const std::string& channel) {
  return CheckModemPacket(m, channel, true, 0);
}

// Keeps the newest reading: a late duplicate of an older one (a re-publication overtaken on
// a slow link) does not replace it.
template <class Msg>
void KeepNewest(std::optional<Msg>* slot, const Msg& msg) {
  if (!*slot || msg.utime >= (*slot)->utime) *slot = msg;
}

template <class Msg>
bool Holds(const std::optional<Msg>& slot, int64_t stamp) {
  return stamp < 0 || (slot && slot->utime == stamp);
}

}  // namespace

template <typename T>
bool LockstepClient::Accept(const lcm::ReceiveBuffer* rbuf, const std::string& channel, T* out) {
  return !Reject(Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, out)) &&
         !Reject(Check(*out, channel));
}

void LockstepClient::OnNav(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  nav_t m;
  if (Accept(rbuf, channel, &m)) {
    KeepNewest(&sensors_.nav, m);
    StepWaitingTick();
  }
}
void LockstepClient::OnFt(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  wrench_t m;
  if (Accept(rbuf, channel, &m)) {
    KeepNewest(&sensors_.ft, m);
    StepWaitingTick();
  }
}
void LockstepClient::OnJoints(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  joint_state_t m;
  if (!Reject(Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, &m)) &&
      !Reject(CheckJoints(m, channel, num_joints_))) {
    KeepNewest(&sensors_.joints, m);
    StepWaitingTick();
  }
}

void LockstepClient::EnableModem(int num_modems) {
  if (num_modems_ > 0) return;
  num_modems_ = num_modems > 0 ? num_modems : 1;
  link_.Subscribe(ModemRxChannel(vehicle_), &LockstepClient::OnModemRx, this);
}

void LockstepClient::OnModemRx(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  modem_packet_t m;
  if (!Accept(rbuf, channel, &m)) return;
  if (const std::string bad = CheckModemPacket(m, channel, true, num_modems_); Reject(bad)) return;
  KeepNewest(&sensors_.modem_rx, m);
  StepWaitingTick();
}

bool LockstepClient::HoldsSensorsOf(const tick_t& tick) const {
  return Holds(sensors_.nav, tick.nav_utime) && Holds(sensors_.ft, tick.ft_utime) &&
         Holds(sensors_.joints, tick.joints_utime) &&
         (num_modems_ == 0 || Holds(sensors_.modem_rx, tick.modem_utime));
}

void LockstepClient::Publish(int64_t tick, int attempt) {
  if (drop_command_filter && drop_command_filter(tick, attempt)) return;
  uvms::bus::Publish(lcm_, cmd_channel_, &last_cmd_);
}

void LockstepClient::OnTick(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (finished_) return;
  tick_t decoded;
  if (!Accept(rbuf, channel, &decoded)) return;
  const tick_t* msg = &decoded;
  got_tick_ = true;
  last_utime_ = msg->utime;
  last_tick_wall_ = std::chrono::steady_clock::now();
  if (msg->end) {
    finished_ = true;
    return;
  }
  if (answer_filter && !answer_filter(msg->tick)) return;
  if (msg->tick == last_tick_ && steps_ > 0) {
    // A re-published tick: our command was lost or late. Answer again, do not step again.
    ++republished_;
    Publish(last_tick_, ++last_attempt_);
    if (on_tick_not_stepped) on_tick_not_stepped(*msg);
    return;
  }
  if (msg->tick < last_tick_) return;  // a stale duplicate of an older tick
  if (!HoldsSensorsOf(*msg)) {
    // A sensor message of this tick is missing: stepping now would use an older reading as if
    // it were new (and change the run). Wait for it: it may come after the tick (uvms_nav
    // publishes <V>_NAV once it has the tick), or be lost; then in lockstep the plant
    // re-publishes the tick with its sensors, and in real time it holds the last command and
    // the next tick is stepped over the whole interval.
    if (!waiting_ || waiting_->tick != msg->tick) ++sensor_waits_;
    waiting_ = *msg;
    if (on_tick_not_stepped) on_tick_not_stepped(*msg);
    return;
  }
  StepTick(*msg);
}

void LockstepClient::StepWaitingTick() {
  if (!waiting_ || finished_ || !HoldsSensorsOf(*waiting_)) return;
  const tick_t tick = *waiting_;
  StepTick(tick);
}

void LockstepClient::StepTick(const tick_t& tick) {
  const tick_t* msg = &tick;
  waiting_.reset();
  if (!msg->lockstep && last_tick_ >= 0 && msg->tick > last_tick_ + 1) skipped_ += msg->tick - last_tick_ - 1;
  last_cmd_ = step_(*msg, sensors_);
  last_cmd_.tick = msg->tick;
  last_cmd_.utime = msg->utime;
  last_tick_ = msg->tick;
  last_attempt_ = 0;
  ++steps_;
  Publish(last_tick_, 0);
  if (after_command) after_command(*msg);
}

int LockstepClient::Run(double first_tick_timeout_s, double tick_timeout_s) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto next_hello = start;
  while (!finished_) {
    const auto now = Clock::now();
    if (!got_tick_ && now >= next_hello) {
      SendHello();
      next_hello = now + std::chrono::milliseconds(200);
    }
    const auto since = std::chrono::duration<double>(now - (got_tick_ ? last_tick_wall_ : start));
    const double limit = got_tick_ ? tick_timeout_s : first_tick_timeout_s;
    if (since.count() > limit) {
      std::ostringstream seconds;
      seconds << limit;
      const std::string text =
          "no " + std::string(kTickChannel) + " for " + seconds.str() + " s (" +
          (got_tick_ ? "last tick " + std::to_string(last_tick_) + ", sim.lockstep.tick_timeout_s"
                     : std::string("none since the start")) +
          "): the plant is gone or on another LCM URL; exiting with code 4";
      std::cerr << "uvms_ctrl[" << vehicle_ << "]: error: " << text << std::endl;
      event_t ev{};
      ev.utime = last_utime_;
      ev.severity = event_t::SEVERITY_FATAL;
      ev.source = "uvms_ctrl:" + vehicle_;
      ev.code = "PLANT_LOST";
      ev.vehicle = vehicle_;
      ev.text = text;
      uvms::bus::Publish(lcm_, kEventChannel, &ev);
      return 4;
    }
    if (link_.HandleTimeout(50) < 0) {
      std::cerr << "uvms_ctrl[" << vehicle_ << "]: error: LCM handle failed; exiting"
                << std::endl;
      return 5;
    }
  }
  return 0;
}

}  // namespace uvms::bus
