"""The controller side of the lockstep protocol (docs/ICD.md), for controllers in Python.

A controller written with it joins a run as vehicle V's controller, in place of uvms_ctrl
(scripts/run_scenario.sh --controller V=COMMAND; docs/PLUGIN.md):

    from uvms_coop.lockstep import LockstepClient

    def step(tick, sensors):          # sensors.nav, .ft, .joints: the newest messages
        cmd = client.command()        # zero thrusts and torques with V's counts
        ...                           # time is tick.utime, never a clock
        return cmd

    client = LockstepClient(lcm_url, "UVMS0", num_thrusters=8, num_joints=4, step=step)
    sys.exit(client.run())

What it does, as uvms_ctrl's C++ client (common/bus/src/lockstep_client.cc) does: it hears
SIM_TICK and V's own <V>_NAV, <V>_FT, <V>_JOINTS only; says hello (<V>_CMD with tick -1) every
0.2 s until the first tick; steps tick k exactly once, only when it holds the sensor messages
the tick names (tick_t.nav_utime, ft_utime, joints_utime: a message that comes after the tick
steps it then); answers a re-published tick with the same command; returns 0 after the end
tick and 4 when no tick comes for `tick_timeout_s` of wall time (the plant is gone).
On an authenticated bus (`bus_key=FILE`, the run's key file; uvms_coop.auth) it signs each
command as `ctrl:<V>` and drops every received message that fails the checks (counted in
`auth.dropped`, said on stderr), as uvms_ctrl does.
Not supported here: acoustic modems (a `comms:` section).
"""

import select
import sys
import time

import uvms


class Sensors:
    """The newest valid sensor messages of the vehicle (None until the first one)."""

    def __init__(self):
        self.nav = None
        self.ft = None
        self.joints = None


def _holds(msg, stamp):
    return stamp < 0 or (msg is not None and msg.utime == stamp)


def _finite(values):
    return all(v == v and abs(v) != float("inf") for v in values)


class LockstepClient:
    def __init__(self, lcm_url, vehicle, num_thrusters, num_joints, step,
                 first_tick_timeout_s=60.0, tick_timeout_s=5.0, log=None, bus_key=None):
        import lcm  # LCM's Python module (.venv, scripts/install_deps.sh)
        from uvms_coop import auth as bus_auth

        self.vehicle = vehicle
        self.num_thrusters = int(num_thrusters)
        self.num_joints = int(num_joints)
        self.step_fn = step
        self.first_tick_timeout_s = first_tick_timeout_s
        self.tick_timeout_s = tick_timeout_s
        self.log = log or (lambda text: print("%s: %s" % (vehicle, text), file=sys.stderr))
        self.lc = lcm.LCM(lcm_url)
        self.cmd_channel = vehicle + "_CMD"
        self.sensors = Sensors()
        self.finished = False
        self.got_tick = False
        self.last_tick = -1
        self.last_cmd = None
        self.waiting = None
        self.steps = 0
        self.republished = 0
        self.rejected = 0
        self.last_tick_wall = 0.0
        # bus_key: raises uvms_coop.auth.BusKeyError naming the file and the fix.
        self.auth = (bus_auth.BusAuth(bus_auth.read_bus_key_file(bus_key), bus_auth.ctrl_sender(vehicle))
                     if bus_key else None)
        self.lc.subscribe("SIM_TICK", self._checked(self._on_tick))
        self.lc.subscribe(vehicle + "_NAV", self._checked(self._on_sensor))
        self.lc.subscribe(vehicle + "_FT", self._checked(self._on_sensor))
        self.lc.subscribe(vehicle + "_JOINTS", self._checked(self._on_sensor))

    def _checked(self, handler):
        """The handler behind the bus checks (authenticated bus), or the handler itself."""
        if self.auth is None:
            return handler

        def check(channel, data):
            ok, payload, sender = self.auth.verify(channel, data)
            if not ok:
                n = sum(self.auth.dropped.values())
                if n <= 10 or n % 100 == 0:
                    self.log("warning: BUS_AUTH_DROP %s: dropped a message%s: %s (%d dropped so far)"
                             % (channel, " signed as '%s'" % sender if sender else "", payload, n))
                return None
            return handler(channel, payload)
        return check

    def _publish(self, channel, payload):
        self.lc.publish(channel, self.auth.sign(channel, payload) if self.auth else payload)

    def command(self):
        """A command with this vehicle's counts, all setpoints zero (torque mode)."""
        cmd = uvms.actuator_cmd_t()
        cmd.num_thrusters = self.num_thrusters
        cmd.thrust = [0.0] * self.num_thrusters
        cmd.num_joints = self.num_joints
        cmd.joint_torque = [0.0] * self.num_joints
        cmd.num_joint_refs = 0
        cmd.joint_position = []
        return cmd

    # --- handlers -------------------------------------------------------------------------
    def _reject(self, channel, why):
        self.rejected += 1
        if self.rejected <= 10 or self.rejected % 100 == 0:
            self.log("warning: %s: %s; message ignored (%d rejected so far)"
                     % (channel, why, self.rejected))

    def _on_sensor(self, channel, data):
        kind = channel[len(self.vehicle) + 1:]
        cls = {"NAV": uvms.nav_t, "FT": uvms.wrench_t, "JOINTS": uvms.joint_state_t}[kind]
        try:
            msg = cls.decode(data)
        except Exception as e:  # a malformed datagram must not end the controller
            return self._reject(channel, "does not decode as %s (%s)" % (cls.__name__, e))
        if kind == "JOINTS" and msg.num_joints != self.num_joints:
            return self._reject(channel, "field 'num_joints' is %d, expected %d"
                                % (msg.num_joints, self.num_joints))
        if kind == "NAV" and not _finite(list(msg.position) + list(msg.rpy)
                                         + list(msg.linear_velocity)
                                         + list(msg.angular_velocity)):
            return self._reject(channel, "a field is not finite")
        slot = kind.lower()
        held = getattr(self.sensors, slot)
        if held is None or msg.utime >= held.utime:
            setattr(self.sensors, slot, msg)
        if self.waiting is not None and self._holds_sensors_of(self.waiting):
            self._step(self.waiting)

    def _holds_sensors_of(self, tick):
        s = self.sensors
        return (_holds(s.nav, tick.nav_utime) and _holds(s.ft, tick.ft_utime)
                and _holds(s.joints, tick.joints_utime))

    def _on_tick(self, channel, data):
        if self.finished:
            return
        try:
            tick = uvms.tick_t.decode(data)
        except Exception as e:
            return self._reject(channel, "does not decode as tick_t (%s)" % e)
        self.got_tick = True
        self.last_tick_wall = time.monotonic()
        if tick.end:
            self.finished = True
            return
        if tick.tick == self.last_tick and self.steps > 0:
            self.republished += 1  # our command was lost or late: the same answer again
            self._publish(self.cmd_channel, self.last_cmd.encode())
            return
        if tick.tick < self.last_tick:
            return  # a stale duplicate
        if not self._holds_sensors_of(tick):
            self.waiting = tick  # stepped when the sensor message it names arrives
            return
        self._step(tick)

    def _step(self, tick):
        self.waiting = None
        cmd = self.step_fn(tick, self.sensors)
        cmd.tick = tick.tick
        cmd.utime = tick.utime
        self.last_cmd = cmd
        self.last_tick = tick.tick
        self.steps += 1
        self._publish(self.cmd_channel, cmd.encode())

    # --- the loop -------------------------------------------------------------------------
    def run(self):
        """Serves ticks until the end tick (returns 0) or until the plant is silent (4)."""
        start = time.monotonic()
        next_hello = start
        fd = self.lc.fileno()
        while not self.finished:
            now = time.monotonic()
            if not self.got_tick and now >= next_hello:
                hello = self.command()
                hello.tick = -1
                self._publish(self.cmd_channel, hello.encode())
                next_hello = now + 0.2
            idle = now - (self.last_tick_wall if self.got_tick else start)
            limit = self.tick_timeout_s if self.got_tick else self.first_tick_timeout_s
            if idle > limit:
                self.log("error: no SIM_TICK for %.1f s of wall time: the plant is gone "
                         "(last tick %d)" % (idle, self.last_tick))
                return 4
            ready, _, _ = select.select([fd], [], [], 0.05)
            if ready:
                self.lc.handle()
        return 0
