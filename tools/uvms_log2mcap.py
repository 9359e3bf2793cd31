"""uvms_log2mcap RUN.lcm OUT.mcap [--config CONFIG.json]: a recorded run for Foxglove.

Writes an MCAP file with the Foxglove SDK (foxglove-sdk, PyPI; scripts/requirements-pypi.txt):
  /tf           foxglove.FrameTransforms: map -> world (NED shown z up), world -> each hull
                <V> and world -> object, at every SIM_TRUTH message
  /scene        foxglove.SceneUpdate: hulls (boxes of hull_size_m) and the object (a box of
                object.size_m) locked to their frames, once; obstacles (spheres, boxes), the
                goal and the seabed in `world`, once; each arm as a line through its joints, in
                its hull's frame, at every SIM_TRUTH message
  /<CHANNEL>    every channel of the log with a uvms type, JSON-encoded with a JSON schema made
                from its lcm type: each field under its name, for plots (Plot panel:
                `/SIM_TRUTH.object_position[0]`, `/UVMS1_CTRL.estimation_error[2]`, ...)
Log times are simulation time (each message's utime; SIM_EVENT and other types without a
simulation time take the newest one seen). The scene's geometry comes from the run's config
(config.json beside the log, or --config): the truth of what was simulated.
tools/foxglove_layout.json is a Foxglove layout for it (3D scene, the object's path, the
followers' estimation errors, the events).

Exit codes: 0 done, 1 the log or config cannot be read, 2 bad arguments.
"""

import argparse
import json
import math
import os
import sys

import foxglove
from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.messages import (Color, CubePrimitive, FrameTransform, FrameTransforms,
                               LinePrimitive, Point3, Pose, Quaternion, SceneEntity,
                               SceneUpdate, SpherePrimitive, Timestamp, Vector3)

import uvms_coop.log as ulog
from uvms_coop.progress import Progress
from uvms_summary import arm_points_in_body  # the DH chain of the summary (beside this file)

def quat_from_rpy(r, p, y):
    """Unit quaternion (x, y, z, w) of R = Rz(y) Ry(p) Rx(r) (ZYX roll, pitch, yaw)."""
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def pose(pos=(0.0, 0.0, 0.0), quat=(0.0, 0.0, 0.0, 1.0)):
    return Pose(position=Vector3(x=pos[0], y=pos[1], z=pos[2]),
                orientation=Quaternion(x=quat[0], y=quat[1], z=quat[2], w=quat[3]))


def stamp(utime):
    return Timestamp(utime // 1_000_000, (utime % 1_000_000) * 1000)


def _schema_of(value):
    if isinstance(value, bool):
        return {"type": "boolean"}
    if isinstance(value, int):
        return {"type": "integer"}
    if isinstance(value, float):
        return {"type": ["number", "null"]}  # null: a non-finite number (JSON has none)
    if isinstance(value, (str, bytes)):
        return {"type": "string"}
    if isinstance(value, (list, tuple)):
        return {"type": "array", "items": _schema_of(value[0]) if len(value) else {}}
    return {}


def json_schema(msg):
    """A JSON schema of a decoded message's type: each field under its name, its JSON type
    from the field's value (lcm-gen's Python classes carry no type table)."""
    return {"type": "object", "title": "uvms." + type(msg).__name__,
            "properties": {name: _schema_of(getattr(msg, name)) for name in type(msg).__slots__}}


def _jsonable(v):
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    return v


def as_json(msg):
    return {name: _jsonable(getattr(msg, name)) for name in type(msg).__slots__}


def arm_of(cfg, i):
    v = cfg["vehicles"][i]
    return v.get("arm_model") or cfg["arm_model"]


def hull_size(cfg, i):
    v = cfg["vehicles"][i]
    model = v.get("vehicle_model") or cfg["vehicle_model"]
    return model["hull_size_m"]


def static_scene(cfg, t0):
    """The entities that do not move: hulls and object (locked to their frames), obstacles,
    goal, seabed."""
    ents = []
    grey = Color(r=0.55, g=0.55, b=0.6, a=0.9)
    for i, v in enumerate(cfg["vehicles"]):
        s = hull_size(cfg, i)
        color = Color(r=0.95, g=0.75, b=0.1, a=0.9) if v.get("role") == "leader" else grey
        ents.append(SceneEntity(timestamp=t0, frame_id=v["name"], id="hull/" + v["name"],
                                frame_locked=True,
                                cubes=[CubePrimitive(pose=pose(), size=Vector3(x=s[0], y=s[1], z=s[2]),
                                                     color=color)]))
    obj = cfg.get("object")
    if obj:
        s = obj["size_m"]
        ents.append(SceneEntity(timestamp=t0, frame_id="object", id="object", frame_locked=True,
                                cubes=[CubePrimitive(pose=pose(), size=Vector3(x=s[0], y=s[1], z=s[2]),
                                                     color=Color(r=0.2, g=0.6, b=0.95, a=0.8))]))
    world = cfg.get("world", {})
    red = Color(r=0.85, g=0.25, b=0.2, a=0.6)
    spheres = [SpherePrimitive(pose=pose(s["center_m"]),
                               size=Vector3(x=2 * s["radius_m"], y=2 * s["radius_m"], z=2 * s["radius_m"]),
                               color=red) for s in world.get("spheres", [])]
    cubes = [CubePrimitive(pose=pose(b["center_m"], quat_from_rpy(0, 0, b.get("yaw_rad", 0.0))),
                           size=Vector3(x=b["size_m"][0], y=b["size_m"][1], z=b["size_m"][2]),
                           color=red) for b in world.get("boxes", [])]
    if spheres or cubes:
        ents.append(SceneEntity(timestamp=t0, frame_id="world", id="obstacles",
                                spheres=spheres, cubes=cubes))
    if "seabed_depth_m" in world:
        lo, hi = world["bounds_min_m"], world["bounds_max_m"]
        ents.append(SceneEntity(timestamp=t0, frame_id="world", id="seabed", cubes=[CubePrimitive(
            pose=pose(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, world["seabed_depth_m"] + 0.05)),
            size=Vector3(x=hi[0] - lo[0], y=hi[1] - lo[1], z=0.1),
            color=Color(r=0.45, g=0.4, b=0.3, a=0.5))]))
    for v in cfg["vehicles"]:
        m = v.get("mission")
        if v.get("role") == "leader" and m and "goal_position_m" in m:
            s = obj["size_m"] if obj else [0.2, 0.2, 0.2]
            ents.append(SceneEntity(timestamp=t0, frame_id="world", id="goal", cubes=[CubePrimitive(
                pose=pose(m["goal_position_m"], quat_from_rpy(*m.get("goal_rpy_rad", [0, 0, 0]))),
                size=Vector3(x=s[0], y=s[1], z=s[2]), color=Color(r=0.2, g=0.9, b=0.3, a=0.35))]))
    return SceneUpdate(entities=ents)


def transforms(truth, ts):
    tfs = [FrameTransform(timestamp=ts, parent_frame_id="map", child_frame_id="world",
                          translation=Vector3(x=0.0, y=0.0, z=0.0),
                          rotation=Quaternion(x=1.0, y=0.0, z=0.0, w=0.0))]
    for i in range(truth.num_vehicles):
        p, r = truth.vehicle_position[i], truth.vehicle_rpy[i]
        q = quat_from_rpy(*r)
        tfs.append(FrameTransform(timestamp=ts, parent_frame_id="world",
                                  child_frame_id=truth.vehicle_name[i],
                                  translation=Vector3(x=p[0], y=p[1], z=p[2]),
                                  rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])))
    if truth.has_object:
        p, q = truth.object_position, quat_from_rpy(*truth.object_rpy)
        tfs.append(FrameTransform(timestamp=ts, parent_frame_id="world", child_frame_id="object",
                                  translation=Vector3(x=p[0], y=p[1], z=p[2]),
                                  rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])))
    return FrameTransforms(transforms=tfs)


def arms(cfg, truth, ts):
    ents = []
    names = [v["name"] for v in cfg["vehicles"]]
    for i in range(truth.num_vehicles):
        name = truth.vehicle_name[i]
        arm = arm_of(cfg, names.index(name)) if name in names else cfg["arm_model"]
        n = len(arm["dh"])
        pts = arm_points_in_body(arm, list(truth.joint_position[i][:n]))
        ents.append(SceneEntity(timestamp=ts, frame_id=name, id="arm/" + name, frame_locked=True,
                                lines=[LinePrimitive(thickness=0.03, points=[
                                    Point3(x=float(a), y=float(b), z=float(c)) for a, b, c in pts],
                                    color=Color(r=0.9, g=0.9, b=0.9, a=1.0))]))
    return SceneUpdate(entities=ents)


def main(argv):
    ap = argparse.ArgumentParser(prog="uvms_log2mcap", description=__doc__.split("\n")[0],
                                 epilog="\n".join(__doc__.split("\n")[1:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", help="run.lcm of a run (scripts/run_scenario.sh)")
    ap.add_argument("out", help="the MCAP file to write (replaced if it exists)")
    ap.add_argument("--config", help="the run's merged config (default: config.json beside LOG)")
    ap.add_argument("--quiet", action="store_true", help="no progress")
    args = ap.parse_args(argv)
    cfg_path = args.config or os.path.join(os.path.dirname(os.path.abspath(args.log)), "config.json")
    try:
        with open(cfg_path) as f:
            cfg = json.load(f)
        size = os.path.getsize(args.log)
    except (OSError, ValueError) as e:
        print("uvms_log2mcap: error: %s; give the run's config.json with --config" % e, file=sys.stderr)
        return 1
    tmp = args.out + ".part"
    writer = foxglove.open_mcap(tmp, allow_overwrite=True)
    tf_chan = FrameTransformsChannel("/tf")
    scene_chan = SceneUpdateChannel("/scene")
    channels = {}
    counts = {}
    utime = 0
    static_done = False
    progress = Progress("uvms_log2mcap", size, unit="MB", scale=1e-6, quiet=args.quiet)
    log = ulog.open_log(args.log)
    try:
        for event in log:
            msg = ulog.decode(event.data)
            if msg is None:
                continue
            if hasattr(msg, "utime") and type(msg).__name__ != "event_t":
                utime = max(utime, int(msg.utime))
            log_time = utime * 1000
            ch = channels.get(event.channel)
            if ch is None:
                ch = foxglove.Channel("/" + event.channel, schema=json_schema(msg))
                channels[event.channel] = ch
            ch.log(as_json(msg), log_time=log_time)
            counts[event.channel] = counts.get(event.channel, 0) + 1
            if event.channel == "SIM_TRUTH":
                ts = stamp(utime)
                if not static_done:
                    scene_chan.log(static_scene(cfg, ts), log_time=log_time)
                    static_done = True
                tf_chan.log(transforms(msg, ts), log_time=log_time)
                scene_chan.log(arms(cfg, msg, ts), log_time=log_time)
            progress.update(log.tell())
    except (OSError, ValueError, KeyError) as e:
        writer.close()
        os.unlink(tmp)
        print("uvms_log2mcap: error: %s: %s" % (args.log, e), file=sys.stderr)
        return 1
    finally:
        log.close()
    writer.close()
    os.replace(tmp, args.out)
    progress.done()
    total = sum(counts.values())
    print("uvms_log2mcap: %d messages of %d channels (+ /tf and /scene) -> %s"
          % (total, len(counts), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
