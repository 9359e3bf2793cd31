#!/usr/bin/env python3
"""A controller of your own, in Python: one vehicle holding station (docs/PLUGIN.md).

Joins a run as vehicle V's controller, in place of uvms_ctrl:

    scripts/run_scenario.sh examples/station_keeping.yaml --out out/py_station \\
        --controller UVMS0=examples/python_controller/station_keeper.py

scripts/run_scenario.sh runs it with the arguments it gives uvms_ctrl
(--config DIR/belief.json --vehicle V --lcm-url URL), with build/python on PYTHONPATH and
the project's .venv/bin/python as the interpreter of a .py file.

The law: a PID on the pose in the body frame, plus the model's gravity and buoyancy, allocated
to the thrusters by least squares; the arm held where it starts by the arm's own joint servo
(joint references). It reads only its belief (the config it is given) and its own <V>_NAV and
<V>_JOINTS; its time is the tick's.
"""

import argparse
import json
import math
import sys

import numpy as np

from uvms_coop.auth import BusKeyError
from uvms_coop.lockstep import LockstepClient
from uvms_coop import vehicle as vm


def wrap(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class StationKeeper:
    # Gains per axis (surge, sway, heave | roll, pitch, yaw) for a vehicle of about 20-30 kg
    # with added mass and 0.5 kg m^2 of inertia: about 1.5 rad/s translational and 2.8 rad/s
    # rotational bandwidth, well below the 10 Hz control rate and the 0.05 s thruster lag.
    KP = np.array([60.0, 60.0, 60.0, 4.0, 4.0, 4.0])
    KI = np.array([10.0, 10.0, 10.0, 1.0, 1.0, 1.0])
    KD = np.array([60.0, 60.0, 60.0, 2.0, 2.0, 2.0])
    I_LIMIT = np.array([20.0, 20.0, 20.0, 2.0, 2.0, 2.0])  # integral states, in force units

    def __init__(self, model, water, num_joints):
        self.model = model
        self.water = water
        self.B = vm.thruster_matrix(model)
        self.lower, self.upper = vm.thrust_limits(model)
        self.num_joints = num_joints
        self.ref = None          # (position W, yaw) held
        self.q_hold = None       # joint angles held
        self.integral = np.zeros(6)

    def step(self, client, tick, sensors):
        cmd = client.command()
        nav = sensors.nav
        if nav is None:  # nothing to act on yet: zero thrust
            return cmd
        p = np.asarray(nav.position)
        rpy = np.asarray(nav.rpy)
        if self.ref is None:
            self.ref = (p.copy(), rpy[2])
        if self.q_hold is None and sensors.joints is not None:
            self.q_hold = list(sensors.joints.position)
        R = vm.rotation_from_rpy(rpy)
        e = np.concatenate([R.T @ (self.ref[0] - p),
                            [-rpy[0], -rpy[1], wrap(self.ref[1] - rpy[2])]])
        rate = np.concatenate([nav.linear_velocity, nav.angular_velocity])
        dt = tick.dt
        self.integral = np.clip(self.integral + self.KI * e * dt, -self.I_LIMIT, self.I_LIMIT)
        wrench = self.KP * e + self.integral - self.KD * rate
        wrench -= vm.restoring_wrench_B(self.model, self.water, rpy)
        cmd.thrust = [float(t) for t in vm.allocate(self.B, wrench, self.lower, self.upper)]
        if self.q_hold is not None:
            cmd.num_joint_refs = self.num_joints
            cmd.joint_position = self.q_hold
        return cmd


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--config", required=True, help="belief.json (as run_scenario.sh gives)")
    ap.add_argument("--vehicle", required=True)
    ap.add_argument("--lcm-url", required=True)
    ap.add_argument("--bus-key", help="the run's bus key file (an authenticated bus, "
                    "docs/SECURITY.md; run_scenario.sh gives it when the run has one)")
    ap.add_argument("--bus-allow-sources", help="not supported here (see below)")
    args = ap.parse_args()
    if args.bus_allow_sources:
        print("station_keeper: error: --bus-allow-sources: LCM's Python module gives no source "
              "address, so this controller cannot check a source allowlist; run it on an "
              "authenticated bus (--bus-key) instead", file=sys.stderr)
        return 2
    try:
        with open(args.config) as f:
            belief = json.load(f)
        names = [v["name"] for v in belief["vehicles"]]
        i = names.index(args.vehicle)
        model = belief["vehicles"][i].get("nominal", {}).get("vehicle_model") \
            or belief["nominal"]["vehicle_model"]
        water = belief["nominal"]["water"]
        num_joints = len(belief["nominal"]["arm_model"]["dh"])
    except (OSError, ValueError, KeyError) as e:
        print("station_keeper: error: %s: cannot read the vehicle %s's belief (%s: %s); give "
              "the belief.json that scripts/run_scenario.sh writes"
              % (args.config, args.vehicle, type(e).__name__, e), file=sys.stderr)
        return 2
    keeper = StationKeeper(model, water, num_joints)
    try:
        client = LockstepClient(args.lcm_url, args.vehicle, num_thrusters=len(keeper.lower),
                                num_joints=num_joints, bus_key=args.bus_key,
                                step=lambda tick, sensors: keeper.step(client, tick, sensors))
    except BusKeyError as e:
        print("station_keeper: error: --bus-key: %s" % e, file=sys.stderr)
        return 2
    print("station_keeper[%s]: %d thrusters, %d joints, listening on %s"
          % (args.vehicle, len(keeper.lower), num_joints, args.lcm_url), flush=True)
    rc = client.run()
    print("station_keeper[%s]: %d ticks stepped, %d commands re-sent, %d messages rejected, "
          "exit %d" % (args.vehicle, client.steps, client.republished, client.rejected, rc),
          flush=True)
    if client.auth is not None:
        print("station_keeper[%s]: bus checks: %s" % (args.vehicle, client.auth.summary()), flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
