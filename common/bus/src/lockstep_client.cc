#include <iostream>
#include <stdexcept>

#include "uvms/bus/channels.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/validate.h"

namespace uvms::bus {

LockstepClient::LockstepClient(lcm::LCM* lcm, std::string vehicle, StepFunction step)
    : lcm_(lcm), vehicle_(std::move(vehicle)), step_(std::move(step)) {
  if (lcm_ == nullptr) throw std::invalid_argument("LockstepClient: lcm is null");
  if (!IsValidVehicleName(vehicle_)) {
    throw std::invalid_argument("LockstepClient: vehicle name '" + vehicle_ +
                                "' is not a valid channel prefix ([A-Za-z][A-Za-z0-9_]*)");
  }
  if (!step_) throw std::invalid_argument("LockstepClient: step function is empty");
  cmd_channel_ = CmdChannel(vehicle_);
  channels_ = {kTickChannel, NavChannel(vehicle_), FtChannel(vehicle_), JointsChannel(vehicle_)};
  subs_.push_back(lcm_->subscribe(channels_[0], &LockstepClient::OnTick, this));
  subs_.push_back(lcm_->subscribe(channels_[1], &LockstepClient::OnNav, this));
  subs_.push_back(lcm_->subscribe(channels_[2], &LockstepClient::OnFt, this));
  subs_.push_back(lcm_->subscribe(channels_[3], &LockstepClient::OnJoints, this));
}

LockstepClient::~LockstepClient() {
  for (auto* s : subs_) lcm_->unsubscribe(s);
}

std::vector<std::string> LockstepClient::SubscribedChannels() const { return channels_; }

void LockstepClient::SendHello() {
  actuator_cmd_t hello{};
  hello.tick = -1;
  lcm_->publish(cmd_channel_, &hello);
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
std::string Check(const joint_state_t& m, const std::string& channel) {
  return CheckJoints(m, channel);
}
}  // namespace

template <typename T>
bool LockstepClient::Accept(const lcm::ReceiveBuffer* rbuf, const std::string& channel, T* out) {
  return !Reject(Decode(rbuf->data, static_cast<int>(rbuf->data_size), channel, out)) &&
         !Reject(Check(*out, channel));
}

void LockstepClient::OnNav(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  nav_t m;
  if (Accept(rbuf, channel, &m)) sensors_.nav = m;
}
void LockstepClient::OnFt(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  wrench_t m;
  if (Accept(rbuf, channel, &m)) sensors_.ft = m;
}
void LockstepClient::OnJoints(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  joint_state_t m;
  if (Accept(rbuf, channel, &m)) sensors_.joints = m;
}

void LockstepClient::Publish(int64_t tick, int attempt) {
  if (drop_command_filter && drop_command_filter(tick, attempt)) return;
  lcm_->publish(cmd_channel_, &last_cmd_);
}

void LockstepClient::OnTick(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  if (finished_) return;
  tick_t decoded;
  if (!Accept(rbuf, channel, &decoded)) return;
  const tick_t* msg = &decoded;
  got_tick_ = true;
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
    return;
  }
  if (msg->tick < last_tick_) return;  // a stale duplicate of an older tick
  last_cmd_ = step_(*msg, sensors_);
  last_cmd_.tick = msg->tick;
  last_cmd_.utime = msg->utime;
  last_tick_ = msg->tick;
  last_attempt_ = 0;
  ++steps_;
  Publish(last_tick_, 0);
  if (after_command) after_command(*msg);
}

int LockstepClient::Run(double idle_timeout_s) {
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
    if (since.count() > idle_timeout_s) {
      std::cerr << "uvms_ctrl[" << vehicle_ << "]: error: no " << kTickChannel << " for "
                << idle_timeout_s << " s (last tick " << last_tick_
                << "): the plant is gone or on another LCM URL; exiting" << std::endl;
      return 4;
    }
    if (lcm_->handleTimeout(50) < 0) {
      std::cerr << "uvms_ctrl[" << vehicle_ << "]: error: LCM handle failed; exiting"
                << std::endl;
      return 5;
    }
  }
  return 0;
}

}  // namespace uvms::bus
