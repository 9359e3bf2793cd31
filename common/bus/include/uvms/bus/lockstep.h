#pragma once
/// The lockstep protocol (docs/ICD.md, "Lockstep protocol"), with no knowledge of physics or
/// control law.
///
/// Plant side (LockstepServer): wait for every controller's hello (a <V>_CMD with tick -1),
/// then for each tick k: publish the sensors due at k (a callback), publish SIM_TICK k, wait
/// until a <V>_CMD with tick k has arrived from every vehicle. A tick whose answers are late is
/// re-published (sensors included) after `retransmit_timeout_s` of wall-clock time; a vehicle
/// silent for `lost_limit_s` is declared lost with a SIM_EVENT; with `rejoin` a lost vehicle
/// that speaks again (a restarted controller's hello, or any command) is waited for again from
/// the next tick on. The last tick carries the end flag. In real-time mode the server waits at
/// most `realtime_command_wait_s` of wall time for the commands of tick k (never re-publishes),
/// then hands over the newest command of each vehicle and reports its age. A vehicle that has
/// answered none of the ticks published over `lost_limit_s` of wall time (counted from the
/// first tick it left unanswered, so that a plant that stalled does not take everyone for
/// dead) is declared lost as in lockstep: `on_lost` abort ends the run, failsafe drops its
/// command (the plant zeroes its actuators), and with `rejoin` it is taken back when it speaks
/// again.
///
/// Controller side (LockstepClient): subscribes to SIM_TICK and its own <V>_NAV, <V>_FT,
/// <V>_JOINTS only; on each new tick calls the step function once with the newest sensor
/// messages, publishes the command with the tick echoed; answers a re-published tick with the
/// command it already computed (the step function runs exactly once per tick). It steps only
/// once it holds the sensor messages the tick names (tick_t.nav_utime, ...): in lockstep a lost
/// sensor datagram is recovered by the re-publication, so a lossy bus gives the same run; in
/// real time the tick is skipped (never stepped on an old reading as if it were new). A received
/// message that fails validation (validate.h) is ignored: the last valid one is kept, the
/// rejection is counted (rejected_messages()) and logged to stderr.
///
/// Both sides receive through a FaultyLink (link_faults.h): UVMS_BUS_DROP / UVMS_BUS_DELAY_MS
/// in the environment make the link lossy and slow, as a test option. In uvms_plant and uvms_ctrl
/// the link reads the bus itself, in the protocol's thread (ReceiveInline, udpm_receiver.h).
///
/// Wall-clock time is used only for the protocol's timeouts, never for control.
#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "uvms/actuator_cmd_t.hpp"
#include "uvms/bus/link_faults.h"
#include "uvms/bus/lockstep_defaults.h"
#include "uvms/bus/validate.h"
#include "uvms/event_t.hpp"
#include "uvms/joint_state_t.hpp"
#include "uvms/modem_packet_t.hpp"
#include "uvms/nav_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/wrench_t.hpp"

namespace uvms::bus {

/// What the plant does with a controller that has been silent for longer than lost_limit_s.
enum class LostPolicy {
  kAbort,     ///< end the run (RunTick returns kLost)
  kFailsafe,  ///< stop waiting for it and hand a zero command to the plant from then on
};

struct LockstepServerConfig {
  std::vector<std::string> vehicles;   ///< vehicle names; channels <V>_CMD are listened to
  /// Each vehicle's actuator counts (its own thruster layout and arm): its <V>_CMD must carry
  /// exactly these (CheckCommand). Every vehicle needs an entry.
  std::map<std::string, ActuatorCounts> counts;
  double dt = 0.1;                     ///< control period [s]
  bool lockstep = true;                ///< false: real-time mode (no waiting)
  /// wall time before a tick is re-published [s]
  double retransmit_timeout_s = kDefaultRetransmitTimeoutS;
  double lost_limit_s = kDefaultLostLimitS;  ///< wall time of silence: a vehicle is lost [s]
  double hello_timeout_s = kDefaultHelloTimeoutS;  ///< wall time to wait for every hello [s]
  LostPolicy lost_policy = LostPolicy::kAbort;
  bool rejoin = true;                  ///< failsafe: a lost vehicle that speaks again rejoins
  /// Real time: wall time to wait for the commands of tick k before using the newest ones [s]
  /// (0: do not wait, the physics of [t_k, t_k+1) then runs on the commands of tick k-1).
  double realtime_command_wait_s = 0.0;
  std::string source = "uvms_plant";   ///< `source` of the SIM_EVENTs this server publishes
};

/// utime of the sensor messages that go with a tick (tick_t.nav_utime, ...; -1: none).
/// The raw ones (imu ... usbl) are named for uvms_nav in onboard navigation mode.
struct SensorStamps {
  int64_t nav = -1, ft = -1, joints = -1;
  int64_t imu = -1, dvl = -1, depth = -1, ahrs = -1, usbl = -1;
  /// tick_t.modem_utime: t_k on every tick of a scenario with acoustic communication.
  int64_t modem = -1;
};

/// Result of one tick.
struct TickResult {
  enum class Status { kOk, kLost };
  Status status = Status::kOk;
  /// Newest command of each vehicle that answered; in lockstep all of them carry tick k.
  std::map<std::string, actuator_cmd_t> commands;
  /// Vehicles whose command is missing (lost in lockstep; none received yet in real time).
  std::vector<std::string> missing;
  /// Real time: age of each vehicle's newest command, t_k - t(cmd) [s].
  std::map<std::string, double> command_age_s;
  /// Real time: wall time since the newest valid datagram of each vehicle (a command or a
  /// hello) arrived [s]; vehicles never heard are absent.
  std::map<std::string, double> silent_s;
  int republications = 0;  ///< how often tick k was re-published
};

class LockstepServer {
 public:
  /// `lcm` must outlive the server. Subscribes to <V>_CMD of every configured vehicle.
  /// @throws std::invalid_argument if a vehicle name is not a valid channel prefix or repeats,
  /// or a vehicle has no entry in `counts` (thrusters >= 1, joints >= 0).
  LockstepServer(lcm::LCM* lcm, LockstepServerConfig config);
  ~LockstepServer();
  LockstepServer(const LockstepServer&) = delete;
  LockstepServer& operator=(const LockstepServer&) = delete;

  /// Waits until every vehicle has said hello. Returns the names of the vehicles that did not
  /// (empty on success) and publishes a SIM_EVENT for them.
  std::vector<std::string> WaitForHellos();

  /// Publishes sensors (via `publish_sensors`, called again on each re-publication) and
  /// SIM_TICK k at simulation time `utime`, then gathers the commands for tick k.
  /// With `end` set the tick is the last one: it is published kEndRepeats times, nothing is
  /// awaited. `stamps` go into the tick so that a controller knows which sensors to wait for.
  TickResult RunTick(int64_t k, int64_t utime, bool end,
                     const std::function<void()>& publish_sensors,
                     const SensorStamps& stamps = SensorStamps{});
  static constexpr int kEndRepeats = 5;

  /// Handles incoming messages for `seconds` of wall time (real-time pacing between ticks).
  void Pump(double seconds);

  /// Publishes a SIM_EVENT (and prints it to stderr if its severity is ERROR or FATAL).
  void PublishEvent(int64_t utime, int8_t severity, const std::string& code,
                    const std::string& vehicle, const std::string& text);

  /// Test hook: return true to drop (not publish) a publication. `attempt` is 0 for the first
  /// publication of a tick. Only SIM_TICK publications go through the filter.
  std::function<bool(int64_t tick, int attempt)> drop_tick_filter;

  /// Vehicles declared lost so far (failsafe policy keeps running without them).
  const std::vector<std::string>& lost() const { return lost_; }
  /// Number of datagrams received with a tick other than the awaited one (stale duplicates).
  int stale_commands() const { return stale_commands_; }
  /// Lockstep round trip of every tick answered so far: wall time from the first publication of
  /// SIM_TICK k to the arrival of its last awaited command [s] (benchmarks; not for control).
  const std::vector<double>& round_trips_s() const { return round_trips_s_; }
  /// Total re-publications of ticks so far.
  int64_t republications() const { return republications_; }
  const FaultyLink& link() const { return link_; }

  /// A command refused on arrival and not taken as an answer: one that fails CheckCommand
  /// (validate.h: wrong array lengths, non-finite numbers), or whose tick is neither the awaited
  /// one nor an earlier one (a controller confused about time; an earlier one is a late
  /// duplicate and only counted in stale_commands()). Collected for the plant to report.
  struct RejectedCommand {
    std::string vehicle;
    int64_t tick = 0;
    std::string reason;  ///< names the channel and the field
  };
  /// Returns and forgets the commands rejected so far.
  std::vector<RejectedCommand> TakeRejectedCommands();

  /// The channels it subscribes to (<V>_CMD of every configured vehicle).
  std::vector<std::string> SubscribedChannels() const;

  /// For a process whose only receiver on `lcm` is this server (uvms_plant): reads the bus in
  /// the thread that runs the ticks, through a socket that the kernel hands only the commands
  /// (FaultyLink::ReceiveInline). Returns "" or a note of what could not be done.
  std::string ReceiveInline() { return link_.ReceiveInline(); }

 private:
  // Raw handlers: the datagram is decoded and checked by validate.h's Decode, not by LCM's
  // typed handler (which would allocate whatever array counts a datagram declares).
  void OnCommand(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void PublishTick(int64_t k, int64_t utime, bool end, int attempt, const SensorStamps& stamps);
  bool IsLost(const std::string& v) const;

  lcm::LCM* lcm_;
  LockstepServerConfig config_;
  FaultyLink link_;
  std::map<std::string, std::string> vehicle_of_channel_;
  std::map<std::string, bool> hello_;
  std::map<std::string, actuator_cmd_t> newest_;
  std::vector<std::string> lost_;
  std::vector<std::string> rejoining_;  // lost vehicles heard again; rejoin at the next tick
  // Real time: when each vehicle last sent a valid datagram, and the first publication of a
  // tick it has not answered since (absent: it answered after the newest publication).
  std::map<std::string, std::chrono::steady_clock::time_point> last_heard_;
  std::map<std::string, std::chrono::steady_clock::time_point> unanswered_since_;
  // Real time: declares lost every vehicle that has left the ticks unanswered for lost_limit_s.
  void CheckRealtimeLoss(int64_t k, int64_t utime, TickResult* result);
  int64_t awaited_tick_ = -1;
  int64_t republications_ = 0;
  int stale_commands_ = 0;
  std::vector<double> round_trips_s_;
  std::vector<RejectedCommand> rejected_;
};

/// The newest sensor messages of one vehicle at the time a tick arrives.
struct SensorSnapshot {
  std::optional<nav_t> nav;
  std::optional<wrench_t> ft;
  std::optional<joint_state_t> joints;
  /// <V>_MODEM_RX of the tick (acoustic communication, EnableModem): the frames delivered to
  /// this vehicle's modem in (t_{k-1}, t_k].
  std::optional<modem_packet_t> modem_rx;
};

/// Step function of a controller: computes the command for `tick` (its tick and utime fields
/// are filled in by the client). It must take time from `tick.utime`, never from a clock.
using StepFunction = std::function<actuator_cmd_t(const tick_t& tick, const SensorSnapshot&)>;

class LockstepClient {
 public:
  /// Subscribes to SIM_TICK and the vehicle's own sensor channels; `lcm` must outlive it.
  /// `num_joints` is the vehicle's arm joint count (its arm_model.dh rows): a <V>_JOINTS with
  /// another count is refused (CheckJoints).
  /// @throws std::invalid_argument if `vehicle` is not a valid channel prefix or num_joints < 1.
  LockstepClient(lcm::LCM* lcm, std::string vehicle, int num_joints, StepFunction step);
  ~LockstepClient();
  LockstepClient(const LockstepClient&) = delete;
  LockstepClient& operator=(const LockstepClient&) = delete;

  /// The channels this client listens to (a follower hears nothing else).
  std::vector<std::string> SubscribedChannels() const;

  /// For a process whose only receiver on `lcm` is this client (uvms_ctrl): reads the bus in
  /// the thread that calls Run, through a socket that the kernel hands only the subscribed
  /// channels (FaultyLink::ReceiveInline). Returns "" or a note of what could not be done.
  std::string ReceiveInline() { return link_.ReceiveInline(); }

  /// Publishes the hello (<V>_CMD with tick -1).
  void SendHello();

  /// Acoustic communication (a `comms:` section): also listens to <V>_MODEM_RX and steps a
  /// tick only once it holds the packet the tick names (tick_t.modem_utime). Call before Run.
  void EnableModem(int num_modems);

  /// Blocking loop for a controller process: says hello every 0.2 s until the first tick,
  /// then serves ticks until the end flag. Returns 0 after the end tick, 4 when no tick has
  /// arrived within `first_tick_timeout_s` of the start or, after the first tick, for
  /// `tick_timeout_s` of wall time (the plant is gone; a SIM_EVENT PLANT_LOST says so).
  int Run(double first_tick_timeout_s, double tick_timeout_s);
  int Run(double idle_timeout_s) { return Run(idle_timeout_s, idle_timeout_s); }

  bool finished() const { return finished_; }
  int64_t last_tick() const { return last_tick_; }
  int steps() const { return steps_; }
  int republished_commands() const { return republished_; }
  /// SIM_TICK / sensor messages ignored so far because they failed validation.
  int rejected_messages() const { return rejected_; }
  /// Ticks not stepped at first because a sensor message they name had not arrived.
  int sensor_waits() const { return sensor_waits_; }
  /// Real time: ticks never stepped because a newer one was stepped first (its tick or one of
  /// its sensor messages was lost, or came too late): the controller's deadline misses, as the
  /// tick numbers tell them.
  int64_t skipped_ticks() const { return skipped_; }
  const FaultyLink& link() const { return link_; }

  /// Test hook: return true to drop (not publish) the command for `tick`, `attempt` 0 first.
  std::function<bool(int64_t tick, int attempt)> drop_command_filter;
  /// Called after the command of a new tick has been published (e.g. to publish <V>_CTRL).
  std::function<void(const tick_t& tick)> after_command;
  /// Called when a tick arrives that is not stepped now (it waits for a sensor message, or it
  /// was answered already), after the command is re-sent if it was: e.g. to re-send the newest
  /// <V>_MODEM_TX, which the channel may be waiting for.
  std::function<void(const tick_t& tick)> on_tick_not_stepped;
  /// Test hook: once false, the client stops answering (a silent controller).
  std::function<bool(int64_t tick)> answer_filter;

 private:
  // Raw handlers (decoded by validate.h's Decode, as the server's).
  void OnTick(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnNav(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnFt(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnJoints(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void OnModemRx(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  /// Decodes and validates a datagram; false (counted, logged) if it is refused.
  template <typename T>
  bool Accept(const lcm::ReceiveBuffer* rbuf, const std::string& channel, T* out);
  void Publish(int64_t tick, int attempt);
  bool Reject(const std::string& problem);  // true (and counted, logged) if problem is non-empty
  bool HoldsSensorsOf(const tick_t& tick) const;
  // Steps a new tick whose sensors are all held, publishes the command.
  void StepTick(const tick_t& tick);
  // A sensor message arrived: step the tick that waits for it, if it now holds them all.
  void StepWaitingTick();
  std::optional<tick_t> waiting_;  // the newest tick not stepped yet for a missing sensor

  lcm::LCM* lcm_;
  FaultyLink link_;
  std::string vehicle_;
  int num_joints_ = 0;
  std::string cmd_channel_;
  StepFunction step_;
  SensorSnapshot sensors_;
  int num_modems_ = 0;  // > 0: acoustic communication enabled
  actuator_cmd_t last_cmd_{};
  int64_t last_tick_ = -1;
  int64_t last_utime_ = 0;  // utime of the newest tick heard
  int last_attempt_ = 0;
  int steps_ = 0;
  int republished_ = 0;
  int rejected_ = 0;
  int sensor_waits_ = 0;
  int64_t skipped_ = 0;
  bool got_tick_ = false;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_tick_wall_{};
};

}  // namespace uvms::bus
