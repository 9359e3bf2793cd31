// The lockstep protocol over memq:// in one process and over UDP multicast between two
// processes on loopback: every tick reaches the step function exactly once and in order; with
// the first publication of some ticks (and commands) dropped on purpose the run completes
// identically, and so with sensor messages dropped (recovered by the re-publication); a silent
// controller is declared lost within the limit, with a SIM_EVENT; the lossy-link test option
// drops and delays what it should.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "uvms/bus/channels.h"
#include "uvms/bus/command_messages.h"
#include "uvms/bus/lcm_open.h"
#include "uvms/bus/lockstep.h"
#include "uvms/bus/plant_messages.h"

namespace uvms::bus {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int64_t kDtUs = 100000;  // 0.1 s control period

// Sensors due at tick k: a nav message whose x position encodes k and the vehicle index.
void PublishSensors(lcm::LCM* lcm, const std::vector<std::string>& vehicles, int64_t k) {
  for (size_t i = 0; i < vehicles.size(); ++i) {
    nav_t nav{};
    nav.utime = k * kDtUs;
    nav.position[0] = static_cast<double>(k) + 0.25 * static_cast<double>(i);
    lcm->publish(NavChannel(vehicles[i]), &nav);
  }
}

// A deterministic "control law": thrust[0] = k, thrust[1] = newest nav x, thrust[2] = number of
// steps taken so far (tests the exactly-once and in-order properties from the command alone).
// The rest is zero: a valid command of 8 thrusters and 4 joints (the server checks it,
// validate.h).
actuator_cmd_t Command(int64_t tick, const SensorSnapshot& s, double steps) {
  actuator_cmd_t cmd{};
  cmd.num_thrusters = 8;
  cmd.thrust.assign(8, 0.0);
  cmd.thrust[0] = static_cast<double>(tick);
  cmd.thrust[1] = s.nav ? s.nav->position[0] : -1.0;
  cmd.thrust[2] = steps;
  cmd.num_joints = 4;
  cmd.joint_torque.assign(4, 0.0);
  return cmd;
}

struct Recorder {
  std::vector<int64_t> ticks;
  actuator_cmd_t Step(const tick_t& tick, const SensorSnapshot& s) {
    ticks.push_back(tick.tick);
    return Command(tick.tick, s, static_cast<double>(ticks.size()));
  }
};

struct EventLog {
  std::vector<event_t> events;
  void Handle(const lcm::ReceiveBuffer*, const std::string&, const event_t* e) {
    events.push_back(*e);
  }
};

// The server's config of a two-vehicle team (UVMS0, UVMS1; 8 thrusters, 4 joints each).
LockstepServerConfig TwoVehicleConfig() {
  LockstepServerConfig cfg;
  cfg.vehicles = {"UVMS0", "UVMS1"};
  for (const auto& name : cfg.vehicles) cfg.counts[name] = ActuatorCounts{8, 4};
  return cfg;
}

// The two clients of that team on `lcm`, each stepping its own Recorder; Hello() says hello
// for both.
struct TwoRecordedClients {
  Recorder ra, rb;
  LockstepClient a, b;
  explicit TwoRecordedClients(lcm::LCM* lcm)
      : a(lcm, "UVMS0", 4, [this](const tick_t& t, const SensorSnapshot& s) { return ra.Step(t, s); }),
        b(lcm, "UVMS1", 4, [this](const tick_t& t, const SensorSnapshot& s) { return rb.Step(t, s); }) {}
  void Hello() {
    a.SendHello();
    b.SendHello();
  }
};

using Run = std::vector<std::vector<double>>;  // per tick, per vehicle: thrust values

struct MemqRun {
  Run commands;
  std::vector<std::vector<int64_t>> stepped;  // per vehicle: ticks seen by the step function
  int republications = 0;
  int client_republished = 0;
  std::vector<double> round_trips_s;  // LockstepServer::round_trips_s()
  int sensor_waits = 0;
};

// Ticks named by the server carry the nav utime (tick_t.nav_utime); drop_nav_of_b: ticks whose
// first <UVMS1>_NAV publication is dropped.
MemqRun RunMemq(int ticks, const std::set<int64_t>& drop_ticks,
                const std::set<int64_t>& drop_cmds_of_b,
                const std::set<int64_t>& drop_nav_of_b = {}) {
  lcm::LCM lcm("memq://");
  EXPECT_TRUE(lcm.good());
  LockstepServerConfig cfg = TwoVehicleConfig();
  const std::vector<std::string> vehicles = cfg.vehicles;
  cfg.retransmit_timeout_s = 0.02;
  cfg.lost_limit_s = 2.0;
  LockstepServer server(&lcm, cfg);
  server.drop_tick_filter = [&](int64_t k, int attempt) {
    return attempt == 0 && drop_ticks.count(k) != 0;
  };
  std::vector<Recorder> rec(2);
  LockstepClient a(&lcm, "UVMS0", 4, [&](const tick_t& t, const SensorSnapshot& s) {
    return rec[0].Step(t, s);
  });
  LockstepClient b(&lcm, "UVMS1", 4, [&](const tick_t& t, const SensorSnapshot& s) {
    return rec[1].Step(t, s);
  });
  b.drop_command_filter = [&](int64_t k, int attempt) {
    return attempt == 0 && drop_cmds_of_b.count(k) != 0;
  };
  a.SendHello();
  b.SendHello();
  EXPECT_TRUE(server.WaitForHellos().empty());
  MemqRun out;
  for (int64_t k = 0; k < ticks; ++k) {
    int publications = 0;
    SensorStamps stamps;
    stamps.nav = k * kDtUs;
    const TickResult r = server.RunTick(
        k, k * kDtUs, false,
        [&] {
          const bool drop_b = publications++ == 0 && drop_nav_of_b.count(k) != 0;
          PublishSensors(&lcm, drop_b ? std::vector<std::string>{vehicles[0]} : vehicles, k);
        },
        stamps);
    EXPECT_EQ(r.status, TickResult::Status::kOk) << "tick " << k;
    out.republications += r.republications;
    std::vector<double> row;
    for (const auto& v : vehicles) {
      const auto& c = r.commands.at(v);
      EXPECT_EQ(c.tick, k);
      EXPECT_EQ(c.utime, k * kDtUs);
      row.insert(row.end(), c.thrust.begin(), c.thrust.end());
    }
    out.commands.push_back(row);
  }
  server.RunTick(ticks, ticks * kDtUs, true, nullptr);
  // handleTimeout dispatches one message per call: drain the memq queue.
  while (lcm.handleTimeout(0) > 0) {
  }
  EXPECT_TRUE(a.finished());
  EXPECT_TRUE(b.finished());
  out.stepped = {rec[0].ticks, rec[1].ticks};
  out.client_republished = b.republished_commands();
  out.round_trips_s = server.round_trips_s();
  out.sensor_waits = b.sensor_waits();
  return out;
}

void ExpectEveryTickOnceInOrder(const std::vector<int64_t>& stepped, int ticks) {
  ASSERT_EQ(static_cast<int>(stepped.size()), ticks);
  for (int k = 0; k < ticks; ++k) EXPECT_EQ(stepped[k], k) << "step call " << k;
}

TEST(LockstepMemq, EveryTickReachesTheStepFunctionOnceInOrder) {
  const int ticks = 60;
  const MemqRun run = RunMemq(ticks, {}, {});
  for (const auto& s : run.stepped) ExpectEveryTickOnceInOrder(s, ticks);
  EXPECT_EQ(run.republications, 0);
  // One round trip per answered tick (the end tick awaits nothing).
  ASSERT_EQ(static_cast<int>(run.round_trips_s.size()), ticks);
  for (double rt : run.round_trips_s) EXPECT_TRUE(std::isfinite(rt) && rt >= 0.0) << rt;
  for (int k = 0; k < ticks; ++k) {
    // Vehicle 0: [k, nav x = k, steps = k+1, 0...]; vehicle 1: [k, k + 0.25, k+1, 0...].
    EXPECT_EQ(run.commands[k][0], k);
    EXPECT_EQ(run.commands[k][1], k);  // the sensors of tick k arrived before tick k
    EXPECT_EQ(run.commands[k][2], k + 1);
    EXPECT_EQ(run.commands[k][8 + 1], k + 0.25);  // vehicle 1 starts after 8 thrusters
  }
}

TEST(LockstepMemq, DroppedTicksAndCommandsCompleteIdentically) {
  const int ticks = 60;
  const MemqRun clean = RunMemq(ticks, {}, {});
  const MemqRun lossy = RunMemq(ticks, {0, 3, 7, 20, 59}, {5, 11, 20});
  EXPECT_EQ(lossy.commands, clean.commands);
  for (const auto& s : lossy.stepped) ExpectEveryTickOnceInOrder(s, ticks);
  // 5 dropped ticks + 3 dropped commands, each costing exactly one re-publication.
  EXPECT_EQ(lossy.republications, 8);
  // Vehicle 1 answered the re-published ticks 5 and 11 (and 20) with its cached command.
  EXPECT_GE(lossy.client_republished, 3);
  // A round trip counts from the tick's first publication: a tick answered only after its
  // re-publication took at least the re-transmit timeout (0.02 s).
  ASSERT_EQ(lossy.round_trips_s.size(), static_cast<size_t>(ticks));
  for (int k : {0, 3, 5, 7, 11, 20, 59}) EXPECT_GE(lossy.round_trips_s[k], 0.02) << "tick " << k;
}

TEST(LockstepMemq, DroppedSensorMessagesAreRecoveredByTheRepublication) {
  const int ticks = 40;
  const MemqRun clean = RunMemq(ticks, {}, {});
  const MemqRun lossy = RunMemq(ticks, {}, {}, {2, 9, 30});
  // Every step saw its own tick's reading (thrust[1] of UVMS1 is the nav x of tick k).
  EXPECT_EQ(lossy.commands, clean.commands);
  for (const auto& s : lossy.stepped) ExpectEveryTickOnceInOrder(s, ticks);
  EXPECT_EQ(lossy.sensor_waits, 3);      // UVMS1 waited at the three ticks
  EXPECT_EQ(lossy.republications, 3);    // each recovered by one re-publication
  EXPECT_EQ(clean.sensor_waits, 0);
}

struct NavCount {
  int n = 0;
  void Handle(const lcm::ReceiveBuffer*, const std::string&) { ++n; }
};

TEST(FaultyLink, DropsTheConfiguredFractionReproducibly) {
  auto run = [](uint64_t seed) {
    lcm::LCM lcm("memq://");
    LinkFaultConfig cfg;
    cfg.drop = 0.3;
    cfg.seed = seed;
    FaultyLink link(&lcm, cfg, "test");
    NavCount count;
    link.Subscribe("NAV", &NavCount::Handle, &count);
    nav_t nav{};
    for (int i = 0; i < 2000; ++i) {
      lcm.publish("NAV", &nav);
      link.HandleTimeout(0);
    }
    EXPECT_EQ(link.received(), 2000);
    EXPECT_EQ(link.dropped() + count.n, 2000);
    return count.n;
  };
  const int kept = run(7);
  // Binomial(2000, 0.7): mean 1400, standard deviation 20.5.
  EXPECT_NEAR(kept, 1400, 80);
  EXPECT_EQ(run(7), kept);   // same seed, same drops
  EXPECT_NE(run(8), kept);   // another seed, other drops (mt19937_64: the same on every machine)
}

TEST(FaultyLink, DelaysDeliveryUntilDue) {
  lcm::LCM lcm("memq://");
  LinkFaultConfig cfg;
  cfg.delay_s = 0.03;
  FaultyLink link(&lcm, cfg, "test");
  NavCount count;
  link.Subscribe("NAV", &NavCount::Handle, &count);
  nav_t nav{};
  lcm.publish("NAV", &nav);
  link.HandleTimeout(0);  // received and queued, not delivered
  EXPECT_EQ(count.n, 0);
  const auto t0 = Clock::now();
  while (count.n == 0 && Clock::now() - t0 < std::chrono::seconds(2)) link.HandleTimeout(50);
  EXPECT_EQ(count.n, 1);
  EXPECT_GE(Clock::now() - t0, std::chrono::milliseconds(25));
}

TEST(FaultyLink, PerfectLinkByDefault) {
  EXPECT_FALSE(LinkFaultConfig{}.active());
}

TEST(LockstepMemq, SilentControllerIsDeclaredLostWithinTheLimit) {
  for (LostPolicy policy : {LostPolicy::kAbort, LostPolicy::kFailsafe}) {
    lcm::LCM lcm("memq://");
    EventLog log;
    lcm.subscribe(kEventChannel, &EventLog::Handle, &log);
    LockstepServerConfig cfg = TwoVehicleConfig();
    cfg.retransmit_timeout_s = 0.02;
    cfg.lost_limit_s = 0.3;
    cfg.lost_policy = policy;
    LockstepServer server(&lcm, cfg);
    TwoRecordedClients team(&lcm);
    const Recorder& ra = team.ra;
    team.b.answer_filter = [](int64_t k) { return k < 5; };  // silent from tick 5 on
    team.Hello();
    ASSERT_TRUE(server.WaitForHellos().empty());
    for (int64_t k = 0; k < 10; ++k) {
      const auto t0 = Clock::now();
      const TickResult r = server.RunTick(k, k * kDtUs, false, nullptr);
      const double took = std::chrono::duration<double>(Clock::now() - t0).count();
      if (k < 5) {
        ASSERT_EQ(r.status, TickResult::Status::kOk);
        EXPECT_LT(took, 0.1);
        continue;
      }
      if (k == 5) {
        EXPECT_GE(took, 0.3);
        EXPECT_LT(took, 0.3 + 0.4) << "lost detection overshoots the limit";
        ASSERT_EQ(r.missing, std::vector<std::string>{"UVMS1"});
      }
      if (policy == LostPolicy::kAbort) {
        EXPECT_EQ(r.status, TickResult::Status::kLost);
        break;
      }
      // Failsafe: the run goes on without waiting for the lost vehicle.
      EXPECT_EQ(r.status, TickResult::Status::kOk);
      EXPECT_EQ(r.commands.count("UVMS0"), 1u);
      EXPECT_EQ(r.missing, std::vector<std::string>{"UVMS1"});
      if (k > 5) {
        EXPECT_LT(took, 0.1);
      }
    }
    while (lcm.handleTimeout(0) > 0) {
    }
    ASSERT_EQ(log.events.size(), 1u);
    EXPECT_EQ(log.events[0].code, "VEHICLE_LOST");
    EXPECT_EQ(log.events[0].vehicle, "UVMS1");
    EXPECT_EQ(log.events[0].severity, event_t::SEVERITY_ERROR);
    EXPECT_EQ(log.events[0].utime, 5 * kDtUs);
    EXPECT_EQ(ra.ticks.size(), policy == LostPolicy::kAbort ? 6u : 10u);
  }
}

// Real time (issue 23): a vehicle that answers none of the ticks published over lost_limit_s of
// wall time is lost as in lockstep (abort: kLost; failsafe: left out, then taken back when it
// speaks again); a plant that stalls for longer than the limit takes nobody for dead.
TEST(LockstepMemq, RealTimeSilentControllerIsLostAndAStalledPlantIsNot) {
  for (LostPolicy policy : {LostPolicy::kAbort, LostPolicy::kFailsafe}) {
    lcm::LCM lcm("memq://");
    EventLog log;
    lcm.subscribe(kEventChannel, &EventLog::Handle, &log);
    LockstepServerConfig cfg = TwoVehicleConfig();
    cfg.lockstep = false;
    cfg.realtime_command_wait_s = 0.01;
    cfg.lost_limit_s = 0.3;
    cfg.lost_policy = policy;
    LockstepServer server(&lcm, cfg);
    TwoRecordedClients team(&lcm);
    const Recorder& rb = team.rb;
    bool b_answers = true;
    team.b.answer_filter = [&](int64_t) { return b_answers; };
    team.Hello();
    ASSERT_TRUE(server.WaitForHellos().empty());
    int64_t lost_at = -1, rejoined_at = -1;
    for (int64_t k = 0; k < 40; ++k) {
      if (k == 3) std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the plant stalls
      if (k == 5) b_answers = false;                                             // UVMS1 goes silent
      if (k == 20) b_answers = true;                                             // and comes back
      const TickResult r = server.RunTick(k, k * kDtUs, false, nullptr);
      server.Pump(0.04);
      if (r.status == TickResult::Status::kLost) {
        ASSERT_EQ(policy, LostPolicy::kAbort);
        EXPECT_EQ(r.missing, std::vector<std::string>{"UVMS1"});
        lost_at = k;
        break;
      }
      if (lost_at < 0 && !server.lost().empty()) lost_at = k;
      if (lost_at >= 0 && rejoined_at < 0 && server.lost().empty()) rejoined_at = k;
      if (lost_at >= 0 && rejoined_at < 0) {
        EXPECT_EQ(r.commands.count("UVMS1"), 0u) << "tick " << k << ": a lost vehicle's command was handed over";
      }
    }
    while (lcm.handleTimeout(0) > 0) {
    }
    // Silent from tick 5, ~0.05 s per tick: lost once 0.3 s have passed since the first
    // unanswered tick, i.e. at tick 10-12; never at the stall before tick 3.
    EXPECT_GE(lost_at, 10) << "declared lost too early (the stall counted?)";
    EXPECT_LE(lost_at, 12);
    std::vector<std::string> codes;
    for (const auto& e : log.events) codes.push_back(e.code);
    ASSERT_GE(codes.size(), 1u);
    EXPECT_EQ(codes[0], "VEHICLE_LOST");
    EXPECT_EQ(log.events[0].vehicle, "UVMS1");
    if (policy == LostPolicy::kFailsafe) {
      EXPECT_GE(rejoined_at, 20);
      EXPECT_LE(rejoined_at, 22);
      EXPECT_EQ(codes, (std::vector<std::string>{"VEHICLE_LOST", "VEHICLE_REJOINED"}));
      EXPECT_GT(rb.ticks.size(), 20u) << "UVMS1 stepped only " << rb.ticks.size() << " ticks";
    } else {
      EXPECT_EQ(codes, std::vector<std::string>{"VEHICLE_LOST"});
    }
  }
}

// ---- two processes over UDP multicast on loopback -----------------------------------------

// Child process: one controller; exits with Run()'s code, or 10 + the number of ordering
// violations seen by its step function.
// With `inline_receive` it reads the bus as uvms_ctrl does (LockstepClient::ReceiveInline;
// exit code 20 if that did not work).
[[noreturn]] void ChildController(const std::string& url, const std::string& vehicle,
                                  int silent_from, const std::set<int64_t>& drop_cmds,
                                  bool inline_receive = false) {
  auto lcm = OpenLcm(url);
  int64_t expected = 0;
  int violations = 0;
  int count = 0;
  LockstepClient client(lcm.get(), vehicle, 4, [&](const tick_t& t, const SensorSnapshot& s) {
    if (t.tick != expected) ++violations;
    expected = t.tick + 1;
    ++count;
    return Command(t.tick, s, static_cast<double>(count));
  });
  if (silent_from >= 0) client.answer_filter = [=](int64_t k) { return k < silent_from; };
  client.drop_command_filter = [&](int64_t k, int attempt) {
    return attempt == 0 && drop_cmds.count(k) != 0;
  };
  if (inline_receive && (!client.ReceiveInline().empty() || !client.link().inline_receive())) {
    ::_exit(20);
  }
  const int rc = client.Run(10.0);
  ::_exit(rc != 0 ? rc : (violations > 0 ? 10 + violations : 0));
}

int WaitChild(pid_t pid) {
  int status = 0;
  for (int i = 0; i < 200; ++i) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    ::usleep(50000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return -1;
}

// Both sides read the bus through LCM's receive thread, or (as uvms_plant and uvms_ctrl do)
// inline through sockets of their own with kernel filters.
void TwoProcessesWithDrops(const std::string& url, bool inline_receive) {
  const int ticks = 100;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) ChildController(url, "UVMS1", -1, {4, 50}, inline_receive);

  auto lcm = OpenLcm(url);
  LockstepServerConfig cfg;
  cfg.vehicles = {"UVMS1"};
  for (const auto& name : cfg.vehicles) cfg.counts[name] = ActuatorCounts{8, 4};
  cfg.retransmit_timeout_s = 0.03;
  cfg.lost_limit_s = 5.0;
  cfg.hello_timeout_s = 10.0;
  LockstepServer server(lcm.get(), cfg);
  if (inline_receive) {
    ASSERT_EQ(server.ReceiveInline(), "");
    ASSERT_TRUE(server.link().inline_receive());
  }
  const std::set<int64_t> drops = {0, 9, 10, 33, 99};
  server.drop_tick_filter = [&](int64_t k, int attempt) {
    return attempt == 0 && drops.count(k) != 0;
  };
  ASSERT_TRUE(server.WaitForHellos().empty());
  int republications = 0;
  for (int64_t k = 0; k < ticks; ++k) {
    const TickResult r =
        server.RunTick(k, k * kDtUs, false, [&] { PublishSensors(lcm.get(), {"UVMS1"}, k); });
    ASSERT_EQ(r.status, TickResult::Status::kOk) << "tick " << k;
    republications += r.republications;
    const auto& c = r.commands.at("UVMS1");
    ASSERT_EQ(c.tick, k);
    ASSERT_EQ(c.num_thrusters, 8);
    EXPECT_EQ(c.thrust[0], k);
    EXPECT_EQ(c.thrust[1], k);      // sensors of tick k were seen at tick k
    EXPECT_EQ(c.thrust[2], k + 1);  // exactly one step per tick so far
  }
  EXPECT_GE(republications, 7);  // 5 dropped ticks + 2 dropped commands
  server.RunTick(ticks, ticks * kDtUs, true, nullptr);
  EXPECT_EQ(WaitChild(pid), 0) << "controller exit code (10+n: n ordering violations)";
}

TEST(LockstepUdp, TwoProcessesWithDropsCompleteInOrder) {
  TwoProcessesWithDrops("udpm://239.255.76.67:17701?ttl=0", false);
}

TEST(LockstepUdp, TwoProcessesReadingInlineWithDropsCompleteInOrder) {
  TwoProcessesWithDrops("udpm://239.255.76.67:17705?ttl=0", true);
}

TEST(LockstepUdp, SilentControllerProcessIsDeclaredLost) {
  const std::string url = "udpm://239.255.76.67:17702?ttl=0";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) ChildController(url, "UVMS3", 10, {});

  auto lcm = OpenLcm(url);
  EventLog log;
  lcm->subscribe(kEventChannel, &EventLog::Handle, &log);
  LockstepServerConfig cfg;
  cfg.vehicles = {"UVMS3"};
  for (const auto& name : cfg.vehicles) cfg.counts[name] = ActuatorCounts{8, 4};
  cfg.retransmit_timeout_s = 0.05;
  cfg.lost_limit_s = 0.5;
  LockstepServer server(lcm.get(), cfg);
  ASSERT_TRUE(server.WaitForHellos().empty());
  int64_t lost_at = -1;
  double took = 0.0;
  for (int64_t k = 0; k < 20 && lost_at < 0; ++k) {
    const auto t0 = Clock::now();
    const TickResult r = server.RunTick(k, k * kDtUs, false, nullptr);
    took = std::chrono::duration<double>(Clock::now() - t0).count();
    if (r.status == TickResult::Status::kLost) lost_at = k;
  }
  EXPECT_EQ(lost_at, 10);
  EXPECT_GE(took, 0.5);
  EXPECT_LT(took, 0.5 + 0.5);
  for (int i = 0; i < 100 && log.events.empty(); ++i) lcm->handleTimeout(20);
  ASSERT_FALSE(log.events.empty());
  EXPECT_EQ(log.events.back().code, "VEHICLE_LOST");
  EXPECT_EQ(log.events.back().vehicle, "UVMS3");
  server.RunTick(lost_at + 1, (lost_at + 1) * kDtUs, true, nullptr);
  EXPECT_EQ(WaitChild(pid), 0) << "a silent controller still exits 0 on the end tick";
}

// ---- a tick whose sensor message arrives after it (uvms_nav publishes <V>_NAV once it has the
// tick): the client steps it when the message arrives, without a re-publication ---------------

struct CmdLog {
  std::vector<actuator_cmd_t> cmds;
  void Handle(const lcm::ReceiveBuffer*, const std::string&, const actuator_cmd_t* c) {
    cmds.push_back(*c);
  }
};

tick_t TickNaming(int64_t k, int attempt, int64_t nav_utime, int64_t ft_utime = -1) {
  tick_t t{};
  t.utime = k * kDtUs;
  t.tick = k;
  t.dt = 0.1;
  t.attempt = attempt;
  t.lockstep = true;
  t.nav_utime = nav_utime;
  t.ft_utime = ft_utime;
  t.joints_utime = -1;
  t.imu_utime = t.dvl_utime = t.depth_utime = t.ahrs_utime = t.usbl_utime = -1;
  return t;
}

nav_t NavAt(int64_t utime, double x) {
  nav_t nav{};
  nav.utime = utime;
  nav.position[0] = x;
  return nav;
}

template <class Msg>
void Send(lcm::LCM* lcm, const std::string& channel, const Msg& msg) {
  lcm->publish(channel, &msg);
}

void Drain(lcm::LCM* lcm) {
  while (lcm->handleTimeout(0) > 0) {
  }
}

TEST(LockstepMemq, TickWaitingForItsNavIsSteppedOnceWhenTheNavArrives) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  CmdLog log;
  lcm.subscribe(CmdChannel("UVMS1"), &CmdLog::Handle, &log);
  Recorder rec;
  std::vector<double> nav_seen;  // nav x handed to each step
  LockstepClient c(&lcm, "UVMS1", 4, [&](const tick_t& t, const SensorSnapshot& s) {
    nav_seen.push_back(s.nav ? s.nav->position[0] : -1.0);
    return rec.Step(t, s);
  });

  // Tick 0 names NAV utime 0, not here yet: not stepped, no command.
  Send(&lcm, kTickChannel, TickNaming(0, 0, 0));
  Drain(&lcm);
  EXPECT_EQ(c.steps(), 0);
  EXPECT_EQ(c.sensor_waits(), 1);
  EXPECT_TRUE(log.cmds.empty());

  // Tick 0's NAV arrives: stepped exactly once, with that NAV, and the command is published.
  Send(&lcm, NavChannel("UVMS1"), NavAt(0, 42.0));
  Drain(&lcm);
  ASSERT_EQ(c.steps(), 1);
  EXPECT_EQ(rec.ticks, std::vector<int64_t>{0});
  EXPECT_EQ(nav_seen, std::vector<double>{42.0});
  ASSERT_EQ(log.cmds.size(), 1u);
  EXPECT_EQ(log.cmds[0].tick, 0);
  EXPECT_EQ(log.cmds[0].utime, 0);
  EXPECT_EQ(c.republished_commands(), 0);
  EXPECT_EQ(c.last_tick(), 0);
}

TEST(LockstepMemq, LateNavStepsTheTickOnceAndARepublishedTickGetsTheSameCommand) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  CmdLog log;
  lcm.subscribe(CmdChannel("UVMS1"), &CmdLog::Handle, &log);
  Recorder rec;
  std::vector<double> nav_seen;
  LockstepClient c(&lcm, "UVMS1", 4, [&](const tick_t& t, const SensorSnapshot& s) {
    nav_seen.push_back(s.nav ? s.nav->position[0] : -1.0);
    return rec.Step(t, s);
  });

  for (int64_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const size_t cmds_before = log.cmds.size();
    // The tick first, its NAV after it.
    Send(&lcm, kTickChannel, TickNaming(k, 0, k * kDtUs));
    Drain(&lcm);
    EXPECT_EQ(c.steps(), k) << "stepped before its NAV arrived";
    EXPECT_EQ(log.cmds.size(), cmds_before);
    EXPECT_EQ(c.sensor_waits(), k + 1);

    Send(&lcm, NavChannel("UVMS1"), NavAt(k * kDtUs, 10.0 + static_cast<double>(k)));
    Drain(&lcm);
    ASSERT_EQ(c.steps(), k + 1) << "not stepped when the NAV arrived";
    ASSERT_EQ(nav_seen.size(), static_cast<size_t>(k + 1));
    EXPECT_EQ(nav_seen.back(), 10.0 + static_cast<double>(k));  // with that NAV
    ASSERT_EQ(log.cmds.size(), cmds_before + 1);
    const actuator_cmd_t answer = log.cmds.back();
    EXPECT_EQ(answer.tick, k);
    EXPECT_EQ(answer.thrust[1], 10.0 + static_cast<double>(k));
    EXPECT_EQ(answer.thrust[2], static_cast<double>(k + 1));

    // The NAV re-published (with the tick, by the plant): no second step, no second answer.
    Send(&lcm, NavChannel("UVMS1"), NavAt(k * kDtUs, 10.0 + static_cast<double>(k)));
    Drain(&lcm);
    EXPECT_EQ(c.steps(), k + 1);
    EXPECT_EQ(log.cmds.size(), cmds_before + 1);

    // The tick re-published (the answer was late or lost): the same command, no new step.
    Send(&lcm, kTickChannel, TickNaming(k, 1, k * kDtUs));
    Drain(&lcm);
    EXPECT_EQ(c.steps(), k + 1);
    ASSERT_EQ(log.cmds.size(), cmds_before + 2);
    EXPECT_EQ(log.cmds.back().tick, k);
    EXPECT_EQ(log.cmds.back().thrust, answer.thrust);
    EXPECT_EQ(log.cmds.back().joint_torque, answer.joint_torque);
    EXPECT_EQ(c.republished_commands(), k + 1);
  }
  EXPECT_EQ(rec.ticks, (std::vector<int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(c.rejected_messages(), 0);
}

TEST(LockstepMemq, TickWaitingForTwoSensorsIsSteppedWhenTheLastArrives) {
  lcm::LCM lcm("memq://");
  CmdLog log;
  lcm.subscribe(CmdChannel("UVMS1"), &CmdLog::Handle, &log);
  Recorder rec;
  LockstepClient c(&lcm, "UVMS1", 4, [&](const tick_t& t, const SensorSnapshot& s) {
    EXPECT_TRUE(s.nav && s.ft) << "stepped without both named sensors";
    return rec.Step(t, s);
  });
  Send(&lcm, kTickChannel, TickNaming(0, 0, 0, 0));
  Drain(&lcm);
  Send(&lcm, NavChannel("UVMS1"), NavAt(0, 1.0));
  Drain(&lcm);
  EXPECT_EQ(c.steps(), 0);  // FT still missing
  EXPECT_TRUE(log.cmds.empty());
  wrench_t ft{};
  ft.utime = 0;
  Send(&lcm, FtChannel("UVMS1"), ft);
  Drain(&lcm);
  EXPECT_EQ(c.steps(), 1);
  ASSERT_EQ(log.cmds.size(), 1u);
  EXPECT_EQ(log.cmds[0].tick, 0);
  EXPECT_EQ(c.sensor_waits(), 1);
}

// Each vehicle's <V>_CMD is checked against that vehicle's own counts (a team of a BlueROV2
// Heavy with a 4-joint arm and a 6-thruster BlueROV2 standard with a 5-joint arm): a command
// with another vehicle's counts is refused, and the reason names the channel, the field and
// what was expected; the vehicle's own counts are taken. The client refuses a <V>_JOINTS with
// another joint count than its arm's.
TEST(LockstepMemq, CommandsAreCheckedAgainstEachVehiclesOwnCounts) {
  lcm::LCM lcm("memq://");
  const ActuatorCounts heavy{8, 4}, standard{6, 5};
  LockstepServerConfig cfg;
  cfg.vehicles = {"UVMS0", "UVMS1"};
  cfg.counts = {{"UVMS0", heavy}, {"UVMS1", standard}};
  cfg.retransmit_timeout_s = 0.02;
  LockstepServer server(&lcm, cfg);
  LockstepClient a(&lcm, "UVMS0", heavy.joints,
                   [&](const tick_t&, const SensorSnapshot&) { return OffCommand(heavy); });
  LockstepClient b(&lcm, "UVMS1", standard.joints,
                   [&](const tick_t&, const SensorSnapshot&) { return OffCommand(standard); });
  a.SendHello();
  b.SendHello();
  ASSERT_TRUE(server.WaitForHellos().empty());
  // A command for UVMS1 with the Heavy's counts, queued before the tick.
  actuator_cmd_t wrong = OffCommand(heavy);
  lcm.publish("UVMS1_CMD", &wrong);
  // A joints message of 4 joints for the 5-joint UVMS1.
  const joint_state_t j4 = ToJointStateMessage(0, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4),
                                               Eigen::VectorXd::Zero(4));
  lcm.publish("UVMS1_JOINTS", &j4);
  const TickResult r = server.RunTick(0, 0, false, [] {});
  ASSERT_EQ(r.status, TickResult::Status::kOk);
  EXPECT_EQ(r.commands.at("UVMS0").num_thrusters, 8);
  EXPECT_EQ(r.commands.at("UVMS1").num_thrusters, 6);
  EXPECT_EQ(r.commands.at("UVMS1").num_joints, 5);
  const auto rejected = server.TakeRejectedCommands();
  ASSERT_EQ(rejected.size(), 1u);
  EXPECT_EQ(rejected[0].vehicle, "UVMS1");
  EXPECT_NE(rejected[0].reason.find("UVMS1_CMD: field 'num_thrusters' is 8, expected 6 thruster "
                                    "setpoints (the vehicle's vehicle_model.thrusters.layout)"),
            std::string::npos)
      << rejected[0].reason;
  EXPECT_EQ(b.rejected_messages(), 1);
  EXPECT_EQ(a.rejected_messages(), 0);
  server.RunTick(1, kDtUs, true, nullptr);
  while (lcm.handleTimeout(0) > 0) {
  }
  // No count for a vehicle: the server refuses to start.
  LockstepServerConfig none;
  none.vehicles = {"UVMS2"};
  EXPECT_THROW(LockstepServer(&lcm, none), std::invalid_argument);
}

TEST(LockstepClientApi, SubscribesOnlyToTickAndItsOwnChannels) {
  lcm::LCM lcm("memq://");
  LockstepClient c(&lcm, "UVMS2", 4, [](const tick_t&, const SensorSnapshot&) {
    return actuator_cmd_t{};
  });
  EXPECT_EQ(c.SubscribedChannels(),
            (std::vector<std::string>{"SIM_TICK", "UVMS2_NAV", "UVMS2_FT", "UVMS2_JOINTS"}));
  EXPECT_THROW(LockstepClient(&lcm, "2bad", 4, [](const tick_t&, const SensorSnapshot&) {
                 return actuator_cmd_t{};
               }),
               std::invalid_argument);
}

}  // namespace
}  // namespace uvms::bus
