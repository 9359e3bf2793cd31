#!/usr/bin/python3
"""Plots of a run, as PNGs in DIR/plots/, from DIR/csv/*.csv (uvms_log2csv) and DIR/summary.json.

  uvms_plots.py --run DIR [--config CONFIG [--plant UVMS_PLANT]]
  uvms_plots.py --self-test

  trajectory_top.png    object and vehicle paths seen from above (x north, y east; NED), the
                        obstacles, the team covering ball at a few instants, start and goal
                        (cf. the paper's Fig. 2)
  trajectory_side.png   the same seen from the side (x north, depth z down)
  tracking_errors.png   the leader's object pose error per axis vs time (cf. Fig. 3)
  estimation_errors.png each follower's estimation error e_ij inside +-rho_ij(t), one subplot
                        per axis (cf. Fig. 4)
  thrust.png            thrust of every thruster of every vehicle (SIM_TRUTH, after lag and
                        saturation)
  ft.png                |F| and |tau| of every vehicle's wrist F/T sensor (<V>_FT)

Obstacles, goal and team radius come from DIR/summary.json (uvms_summary.py), else from
--config (computed the same way; merged by `uvms_plant --print-config`, the binary from --plant,
$UVMS_PLANT or build/plant_sim/uvms_plant), else from DIR/config.json (the merged config
run_scenario.sh writes), else the paths are drawn without them. Needs SIM_TRUTH.csv
(exit 2 without it, or with a truncated or corrupted CSV: the message names the file); a plot
whose CSVs are missing is skipped with a note on stderr. Uses
Debian's python3-matplotlib (Agg backend, no display needed).
"""
import argparse
import glob
import io
import json
import os
import sys
import time

STARTED_BY = os.getppid()  # before matplotlib's import (--wait-for: uvms_summary.wait_for_go)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.ticker  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import uvms_summary  # noqa: E402  (CSV reader, config loading, team radius)

AXES = [("x", "m"), ("y", "m"), ("z", "m"), ("roll", "rad"), ("pitch", "rad"), ("yaw", "rad")]
DPI = 120


def note(msg):
    print(f"uvms_plots: note: {msg}", file=sys.stderr)


def load(csv_dir, channel):
    path = os.path.join(csv_dir, channel + ".csv")
    if not os.path.isfile(path):
        return None
    cols, n = uvms_summary.read_csv(path)
    return cols if n > 0 else None


def seconds(cols):
    return cols["utime"] * 1e-6


def scene(run_dir, config, plant=None):
    """(obstacles [{center, radius}], goal position or None, team radius [m] or None): from
    DIR/summary.json, else from the config merged by `uvms_plant --print-config` (--config),
    else from DIR/config.json (the merged config run_scenario.sh wrote)."""
    path = os.path.join(run_dir, "summary.json")
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
        goal = s.get("goal", {}).get("position")
        return s.get("obstacles", []), goal, s.get("team_radius_m")
    cfg = None
    if config:
        cfg = uvms_summary.merged_config(config, plant)
    elif os.path.isfile(os.path.join(run_dir, "config.json")):
        with open(os.path.join(run_dir, "config.json"), encoding="utf-8") as f:
            cfg = json.load(f)
    if cfg is not None:
        vs = uvms_summary.vehicles_of(cfg)
        leader = [v for v in vs if v[1] == "leader"][0][2]
        mission = leader.get("mission") or {}
        goal = mission.get("goal_position_m")
        return uvms_summary.obstacles_of(cfg), goal, uvms_summary.team_radius(cfg, leader)[0]
    note(f"no {path}, no --config and no config.json: paths drawn without obstacles, goal and team ball")
    return [], None, None


# The margins of every figure in inches (and the gaps between its subplots): what matplotlib's
# tight_layout gave on the paper run (config/scenarios/paper_4uvms.yaml, Agg at the figure's 100
# dpi), fixed, since tight_layout was a quarter of the plots' time (it lays every tick label
# out once more before the drawing does). A legend outside the axes (loc="upper left" at x =
# 1.01) adds its own width, measured, to the right margin, so that longer vehicle names still
# fit. UVMS_PLOTS_LAYOUT=tight: tight_layout as before (to compare or to update this table).
LAYOUT = {  # figure: left, right, bottom, top margins [in], gaps between subplots [in]
    "estimation_errors.png": dict(left=0.8415, right=0.2528, bottom=0.5828, top=0.5597,
                                  wgap=0.9443, hgap=0.1986),
    "thrust.png": dict(left=0.8985, right=0.2946, bottom=0.5828, top=0.6454, wgap=0.0,
                       hgap=0.4111),
    "tracking_errors.png": dict(left=0.869, right=0.2275, bottom=0.5828, top=0.4063, wgap=0.0,
                                hgap=0.1986),
    "trajectory_top.png": dict(left=0.6478, right=0.3024, bottom=0.5828, top=0.3533, wgap=0.0,
                               hgap=0.0),
    "trajectory_side.png": dict(left=0.6203, right=0.3025, bottom=0.5828, top=0.3533, wgap=0.0,
                                hgap=0.0),
    "ft.png": dict(left=0.6603, right=0.2275, bottom=0.5828, top=0.3533, wgap=0.0, hgap=0.2514),
}


def fixed_layout(fig, name, legend=None):
    """The subplot parameters of LAYOUT[name] for this figure's size (and `legend`, one outside
    the axes on the right: its width is added to the right margin)."""
    if os.environ.get("UVMS_PLOTS_LAYOUT") == "tight":
        fig.tight_layout()
        return
    m = LAYOUT[name]
    W, H = fig.get_size_inches()
    right = m["right"]
    if legend is not None:
        right += legend.get_window_extent(fig.canvas.get_renderer()).width / fig.dpi
    gs = fig.axes[0].get_subplotspec().get_gridspec()
    nrows, ncols = gs.get_geometry()
    w = (W - m["left"] - right - (ncols - 1) * m["wgap"]) / ncols
    h = (H - m["bottom"] - m["top"] - (nrows - 1) * m["hgap"]) / nrows
    fig.subplots_adjust(left=m["left"] / W, right=1.0 - right / W, bottom=m["bottom"] / H,
                        top=1.0 - m["top"] / H, wspace=m["wgap"] / w if w > 0 else 0.2,
                        hspace=m["hgap"] / h if h > 0 else 0.2)


# Each figure's plt.subplots arguments (thrust.png: for `n` vehicles), for the plot functions and
# for prepare(), which makes them ahead.
def figure_arguments(name, n=0):
    return {
        "trajectory_top.png": ((), dict(figsize=(12.5, 6.5))),
        "trajectory_side.png": ((), dict(figsize=(12.5, 6.5))),
        "tracking_errors.png": ((2, 1), dict(figsize=(10, 6.5), sharex=True)),
        "estimation_errors.png": ((3, 2), dict(figsize=(12, 8.5), sharex=True)),
        "thrust.png": ((n, 1), dict(figsize=(11.5, 2.2 * n + 1), sharex=True, squeeze=False)),
        "ft.png": ((2, 1), dict(figsize=(10, 6.5), sharex=True)),
    }[name]


_READY = {}          # prepare(): {figure name: ((args, kwargs), (fig, axes))}
TICKS_AHEAD = 12     # tick objects made ahead per axis (a figure uses 5-11)


def subplots(name, n=0):
    """plt.subplots for figure `name` (figure_arguments), or the one prepare() made ahead with
    the same arguments (one made ahead with others, e.g. for another team size, is dropped)."""
    args = figure_arguments(name, n)
    ready = _READY.pop(name, None)
    if ready is not None:
        if ready[0] == args:
            return ready[1]
        plt.close(ready[1][0])
    return plt.subplots(*args[0], **args[1])


def prepare(run_dir):
    """--wait-for, while the run goes on: every figure's empty axes and their tick objects,
    which matplotlib otherwise makes while drawing (a tick is a deep copy of a prototype with
    its lines and texts): about a fifth of a figure's CPU, paid before the CSVs are there. A
    drawing uses the first ticks it needs and never sees the others, so the PNGs are byte for
    byte those of figures made afresh. thrust.png is made for the team of DIR/config.json (not
    ahead if that cannot be read)."""
    n = 0
    try:
        with open(os.path.join(run_dir, "config.json"), encoding="utf-8") as f:
            n = len(json.load(f).get("vehicles") or [])
    except (OSError, ValueError, AttributeError, TypeError):
        n = 0
    for name in PLOTS:
        if name == "thrust.png" and n == 0:
            continue
        args = figure_arguments(name, n)
        fig_axes = plt.subplots(*args[0], **args[1])
        for ax in fig_axes[0].axes:
            ax.xaxis.get_major_ticks(TICKS_AHEAD)
            ax.yaxis.get_major_ticks(TICKS_AHEAD)
        _READY[name] = (args, fig_axes)


FIGURES = 6          # the figures main() writes (for the progress lines)
_progress = {"done": 0, "start": time.monotonic()}


def png_bytes(rgba, dpi):
    """A PNG of the (h, w, 4) uint8 picture `rgba`: colour type 2 (RGB) when every pixel is
    opaque (a figure on its white face), else 6 (RGBA); no row filter, zlib level 1; the
    tEXt Software and pHYs (dpi) chunks of matplotlib's own PNGs. The same pixels as
    matplotlib's writer (Pillow, which tries the five row filters on every row and takes the
    best), in ~half its CPU (Pillow's was ~15% of a figure's), files ~20% larger."""
    import struct
    import zlib
    h, w, _ = rgba.shape
    opaque = bool(rgba[:, :, 3].min() == 255)
    pixels = rgba[:, :, :3] if opaque else rgba
    rows = np.empty((h, 1 + w * pixels.shape[2]), np.uint8)
    rows[:, 0] = 0  # filter type None
    rows[:, 1:] = pixels.reshape(h, -1)
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    ppm = int(round(dpi / 0.0254))
    return b"".join([
        b"\x89PNG\r\n\x1a\n",
        chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2 if opaque else 6, 0, 0, 0)),
        chunk(b"tEXt", b"Software\x00Matplotlib version" + matplotlib.__version__.encode() +
              b", https://matplotlib.org/"),
        chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)),
        chunk(b"IDAT", zlib.compress(rows.tobytes(), 1)),
        chunk(b"IEND", b"")])


def drawn_pixels(fig):
    """The figure drawn by Agg at DPI as an (h, w, 4) uint8 array: the pixels that
    fig.savefig(PATH.png, dpi=DPI) writes."""
    raw = io.BytesIO()
    fig.savefig(raw, format="rgba", dpi=DPI)
    r = fig.canvas.renderer  # the one savefig drew with (at DPI)
    return np.frombuffer(raw.getbuffer(), np.uint8).reshape(int(r.height), int(r.width), 4)


def savefig(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    # Written to a temporary file renamed into place: a PNG is whole or absent.
    data = png_bytes(drawn_pixels(fig), DPI)
    plt.close(fig)
    with open(path + ".tmp", "wb") as f:
        f.write(data)
    os.replace(path + ".tmp", path)
    if _progress.get("child"):
        return  # a figure of run_parallel: the parent says when it is done
    progress_line(path)


def progress_line(path):
    _progress["done"] += 1
    k = _progress["done"]
    elapsed = time.monotonic() - _progress["start"]
    eta = elapsed * max(FIGURES - k, 0) / k
    # Progress (docs/PLUGIN.md): scripts/run_scenario.sh shows these lines as they come.
    print(f"uvms_plots: {100.0 * min(k, FIGURES) / FIGURES:3.0f}% ({k} of {FIGURES} figures), "
          f"{elapsed:.0f} s elapsed, ETA {eta:.0f} s: wrote {path}", flush=True)


def run_parallel(jobs, workers, run_dir=""):
    """Runs the figures [(file name, callable)] in forked children, `workers` at a time (each
    figure is independent and single-threaded in matplotlib; the data read before the fork is
    shared). A child's exception is printed by the child; returns 0, or the first non-zero exit
    code (input problems: 2, as in the serial path)."""
    if workers <= 1 or not hasattr(os, "fork"):
        for _, job in jobs:
            job()
        return 0
    sys.stdout.flush()
    sys.stderr.flush()
    running, rc, queue = {}, 0, list(jobs)
    while queue or running:
        while queue and len(running) < workers:
            name, job = queue.pop(0)
            pid = os.fork()
            if pid == 0:
                code = 0
                try:
                    _progress["child"] = True
                    job()
                except uvms_summary.INPUT_PROBLEMS as e:
                    code = uvms_summary.report_input_problem("uvms_plots", run_dir, e) or 2
                except BaseException:  # noqa: B036 (a child must never return into the parent's loop)
                    import traceback
                    traceback.print_exc()
                    code = 1
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
            running[pid] = name
        pid, status = os.wait()
        name = running.pop(pid)
        code = os.waitstatus_to_exitcode(status)
        if code != 0:
            rc = rc or (code if code > 0 else 1)
            print(f"uvms_plots: error: {name} failed (exit {code})", file=sys.stderr)
        else:
            progress_line(name)
    return rc


def vehicle_tracks(truth):
    n = int(truth["num_vehicles"][0])
    out = []
    for i in range(n):
        name = truth[f"vehicle_name_{i}"][0]
        p = np.stack([truth[f"vehicle_position_{i}_{j}"] for j in range(3)], axis=1)
        out.append((name, p))
    return out


def plot_trajectory(truth, obstacles, goal, R, out_dir, view):
    """view 'top': (x, y) seen from above; 'side': (x, z) seen from starboard, depth down."""
    a, b = (0, 1) if view == "top" else (0, 2)
    p_O = np.stack([truth[f"object_position_{j}"] for j in range(3)], axis=1)
    t = seconds(truth)
    fig, ax = subplots(f"trajectory_{view}.png")
    for k, ob in enumerate(obstacles):
        c = ob["center"]
        ax.add_patch(Circle((c[a], c[b]), ob["radius"], facecolor="0.55", edgecolor="0.2",
                            alpha=0.8, zorder=1, label="obstacle" if k == 0 else None))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (name, p) in enumerate(vehicle_tracks(truth)):
        ax.plot(p[:, a], p[:, b], lw=0.9, color=colors[(k + 1) % len(colors)], alpha=0.8,
                label=f"{name} hull", zorder=2)
    ax.plot(p_O[:, a], p_O[:, b], lw=2.2, color="k", label="object CoM", zorder=3)
    if R:
        # A few instants evenly spaced along the path (not in time: the team slows at the goal).
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p_O, axis=0), axis=1))])
        if arc[-1] > 0:
            marks = np.searchsorted(arc, np.linspace(0.0, arc[-1], 6))
            instants = np.unique(marks.clip(0, len(t) - 1))
        else:
            instants = np.array([0])
        for k, i in enumerate(instants):
            ax.add_patch(Circle((p_O[i, a], p_O[i, b]), R, fill=False, ls="--", lw=1.0,
                                edgecolor="tab:blue", zorder=2,
                                label=f"team covering ball, R = {R:.2f} m" if k == 0 else None))
            ax.annotate(f"t = {t[i]:.0f} s", (p_O[i, a], p_O[i, b] + R), ha="center", va="top",
                        fontsize=8, color="tab:blue")
    ax.plot(p_O[0, a], p_O[0, b], "o", ms=9, color="tab:green", label="start", zorder=4)
    if goal is not None:
        ax.plot(goal[a], goal[b], "*", ms=16, color="tab:red", label="goal", zorder=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("x (north) [m]")
    if view == "top":
        ax.set_ylabel("y (east) [m]")
        ax.invert_yaxis()  # seen from above with z (down) into the page: east points down
        ax.set_title("Trajectories seen from above (NED: x north, y east, z down into the page; "
                     "cf. paper Fig. 2)")
    else:
        ax.set_ylabel("z (depth) [m]")
        ax.invert_yaxis()  # depth grows downwards
        ax.set_title("Trajectories seen from the side (from the east, y out of the page; "
                     "depth down)")
    legend = ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.9)
    fixed_layout(fig, f"trajectory_{view}.png", legend)
    savefig(fig, out_dir, f"trajectory_{view}.png")


def ctrl_tables(csv_dir):
    """{vehicle: ctrl columns} for every <V>_CTRL.csv."""
    out = {}
    for path in sorted(glob.glob(os.path.join(csv_dir, "*_CTRL.csv"))):
        name = os.path.basename(path)[: -len("_CTRL.csv")]
        cols = load(csv_dir, name + "_CTRL")
        if cols is not None:
            out[name] = cols
    return out


def plot_tracking(ctrls, out_dir):
    leaders = [(v, c) for v, c in ctrls.items() if np.any(c["role"] == uvms_summary.ROLE_LEADER)]
    if not leaders:
        note("no leader <V>_CTRL.csv (role 0): tracking_errors.png skipped")
        return
    name, c = leaders[0]
    lead = c["role"] == uvms_summary.ROLE_LEADER
    t = seconds(c)[lead]
    fig, axs = subplots("tracking_errors.png")
    for j in range(6):
        ax = axs[0 if j < 3 else 1]
        ax.plot(t, c[f"pose_error_{j}"][lead], lw=1.2, label=f"{AXES[j][0]}")
    axs[0].set_ylabel("position error [m]")
    axs[1].set_ylabel("orientation error [rad]")
    axs[1].set_xlabel("time [s]")
    axs[0].set_title(f"Leader {name}: object pose tracking error "
                     r"$\tilde e_O = x_O - x_O^d$ (cf. paper Fig. 3)")
    for ax in axs:
        ax.grid(True, alpha=0.3)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.legend(loc="upper right", fontsize=8, ncol=3)
    fixed_layout(fig, "tracking_errors.png")
    savefig(fig, out_dir, "tracking_errors.png")


def plot_estimation(ctrls, out_dir):
    followers = [(v, c) for v, c in ctrls.items()
                 if np.any(c["role"] == uvms_summary.ROLE_FOLLOWER)]
    if not followers:
        note("no follower <V>_CTRL.csv (role 1): estimation_errors.png skipped")
        return
    fig, axs = subplots("estimation_errors.png")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j in range(6):
        ax = axs[j % 3, j // 3]
        steady = 0.0
        for k, (name, c) in enumerate(followers):
            f = c["role"] == uvms_summary.ROLE_FOLLOWER
            t = seconds(c)[f]
            e, rho = c[f"estimation_error_{j}"][f], c[f"rho_{j}"][f]
            ax.plot(t, rho, lw=0.9, ls="--", color="0.35",
                    label=r"$\pm\rho_{ij}(t)$" if k == 0 else None)
            ax.plot(t, -rho, lw=0.9, ls="--", color="0.35")
            ax.plot(t, e, lw=1.0, color=colors[(k + 1) % len(colors)], label=f"{name}")
            if len(rho):
                steady = max(steady, float(np.abs(rho[-1])))
        # The funnel shrinks from rho_0 (metres) to rho_inf (centimetres) within seconds: a
        # symmetric log scale, linear inside a few rho_inf, shows both the start and the band.
        if steady > 0:
            lin = 2.0 * steady
            ax.set_yscale("symlog", linthresh=lin, linscale=2.0)
            top = max(float(np.nanmax(np.abs(ln.get_ydata()))) for ln in ax.get_lines())
            decades = [m * 10.0 ** p for p in range(-3, 4) for m in (1.0, 3.0)]
            ticks = [steady] + [d for d in decades if 3.0 * lin <= d <= 1.2 * top]
            ax.set_yticks(sorted([-x for x in ticks] + [0.0] + ticks))
            ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
            ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.axhline(0.0, color="k", lw=0.5)
        ax.grid(True, alpha=0.3)
        ax.set_ylabel(f"$e_{{i{j + 1}}}$, {AXES[j][0]} [{AXES[j][1]}]")
        if j % 3 == 2:
            ax.set_xlabel("time [s]")
    axs[0, 0].legend(loc="upper right", fontsize=7, ncol=2)
    fig.suptitle(r"Followers' estimation errors $e_i = x_O - \hat x_O^{d_i}$ inside "
                 r"$\pm\rho_i(t)$ (cf. paper Fig. 4; symmetric log scale, linear near 0)")
    fixed_layout(fig, "estimation_errors.png")
    savefig(fig, out_dir, "estimation_errors.png")


def plot_thrust(truth, out_dir):
    n = int(truth["num_vehicles"][0])
    m = int(truth["num_thrusters"][0])
    if n == 0 or m == 0:
        note("SIM_TRUTH has no thrusters: thrust.png skipped")
        return
    t = seconds(truth)
    fig, axs = subplots("thrust.png", n)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i in range(n):
        ax = axs[i, 0]
        T = np.stack([truth[f"thrust_{i}_{j}"] for j in range(m)])
        for j in range(m):
            ax.plot(t, T[j], lw=0.7, alpha=0.75, color=colors[j % len(colors)], label=f"T{j}")
        rms = np.sqrt(np.mean(T ** 2, axis=0))
        ax.plot(t, rms, lw=1.8, color="k", label="rms over thrusters")
        ax.set_ylabel(f"{truth[f'vehicle_name_{i}'][0]}\nthrust [N]")
        ax.grid(True, alpha=0.3)
        ax.set_title(f"{truth[f'vehicle_name_{i}'][0]}: rms over thrusters and time "
                     f"{float(np.sqrt(np.mean(T ** 2))):.1f} N, "
                     f"peak |T| {float(np.max(np.abs(T))):.1f} N",
                     fontsize=9, loc="right")
    legend = axs[0, 0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    axs[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Thruster effort per vehicle (SIM_TRUTH: actual thrust after lag and saturation)")
    fixed_layout(fig, "thrust.png", legend)
    savefig(fig, out_dir, "thrust.png")


def plot_ft(csv_dir, vehicles, out_dir):
    fig, axs = subplots("ft.png")
    drawn = 0
    for name in vehicles:
        c = load(csv_dir, name + "_FT")
        if c is None:
            note(f"no {name}_FT.csv: {name} missing from ft.png")
            continue
        t = seconds(c)
        F = np.linalg.norm(np.stack([c[f"force_{j}"] for j in range(3)], axis=1), axis=1)
        tau = np.linalg.norm(np.stack([c[f"torque_{j}"] for j in range(3)], axis=1), axis=1)
        axs[0].plot(t, F, lw=0.9, label=name)
        axs[1].plot(t, tau, lw=0.9, label=name)
        drawn += 1
    if drawn == 0:
        plt.close(fig)
        note("no <V>_FT.csv: ft.png skipped")
        return
    axs[0].set_ylabel("|F| [N]")
    axs[1].set_ylabel(r"|$\tau$| [N m]")
    axs[1].set_xlabel("time [s]")
    axs[0].set_title("Wrist force/torque sensor readings (object on end effector, sensor frame)")
    for ax in axs:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=len(vehicles))
    fixed_layout(fig, "ft.png")
    savefig(fig, out_dir, "ft.png")


def warm_up():
    """What every figure's first drawing in a fresh process pays once, paid ahead (--wait-for;
    the forked figures inherit it): the fonts, the math text of the labels and titles, the Agg
    canvas and the PNG writer, on a small figure written nowhere."""
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0.0, 1.0], [0.0, 1.0], lw=1.0, label="x")
    ax.plot([0.0, 1.0], [1.0, 0.0], lw=1.0, ls="--")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_title(r"$\tilde e_O = x_O - x_O^d$ $e_i = x_O - \hat x_O^{d_i}$ $\pm\rho_i(t)$",
                 fontsize=9, loc="right")
    ax.set_xlabel(r"$e_{i1}$ $|\tau|$ [N m] time [s]")
    ax.set_ylabel(r"$\pm\rho_{ij}(t)$")
    ax.annotate("t = 0 s", (0.5, 0.5), fontsize=8)
    ax.legend(fontsize=8)
    ax.legend(fontsize=7)
    fig.suptitle("Trajectories")
    png_bytes(drawn_pixels(fig), DPI)
    plt.close(fig)


PLOTS = ["trajectory_top.png", "trajectory_side.png", "tracking_errors.png",
         "estimation_errors.png", "thrust.png", "ft.png"]


def write_csv(path, columns):
    """A CSV in uvms_log2csv's format from {name: list of numbers or of str}."""
    names = list(columns)
    n = len(columns[names[0]])
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join(names) + "\n")
        for r in range(n):
            cells = []
            for k in names:
                v = columns[k][r]
                cells.append('"' + v.replace('"', '""') + '"' if isinstance(v, str)
                             else repr(float(v)))
            f.write(",".join(cells) + "\n")


def self_test():
    """Builds a small synthetic run (2 vehicles) and checks that every plot is made."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        csv_dir = os.path.join(tmp, "csv")
        os.makedirs(csv_dir)
        t = np.arange(0.0, 20.0, 0.1)
        truth = {"utime": t * 1e6, "num_vehicles": [2] * len(t), "num_thrusters": [8] * len(t)}
        for j in range(3):
            truth[f"object_position_{j}"] = [0.5 * x if j == 0 else 0.0 for x in t]
        for i in range(2):
            truth[f"vehicle_name_{i}"] = [f"V{i}"] * len(t)
            for j in range(3):
                offset = (2 * i - 1) if j == 0 else 0.0
                truth[f"vehicle_position_{i}_{j}"] = t * 0.5 + offset
            for j in range(8):
                truth[f"thrust_{i}_{j}"] = 10 * np.sin(t + j)
        write_csv(os.path.join(csv_dir, "SIM_TRUTH.csv"), truth)
        for i in range(2):
            c = {"utime": t * 1e6, "role": [i] * len(t)}
            for j in range(6):
                rho = 0.97 * np.exp(-t) + 0.03
                c[f"pose_error_{j}"] = 0.1 * np.exp(-t / 3) * np.cos(t + j)
                c[f"estimation_error_{j}"] = i * 0.5 * rho * np.sin(t + j)
                c[f"rho_{j}"] = i * rho
            write_csv(os.path.join(csv_dir, f"V{i}_CTRL.csv"), c)
            ft = {"utime": t * 1e6}
            for j in range(3):
                ft[f"force_{j}"] = np.cos(t + j)
                ft[f"torque_{j}"] = 0.1 * np.sin(t + j)
            write_csv(os.path.join(csv_dir, f"V{i}_FT.csv"), ft)
        with open(os.path.join(tmp, "summary.json"), "w") as f:
            json.dump({"obstacles": [{"center": [5.0, 2.0, 0.0], "radius": 1.0}],
                       "goal": {"position": [10.0, 0.0, 0.0]}, "team_radius_m": 1.5}, f)
        code = run(tmp, None)
        missing = [p for p in PLOTS if not os.path.isfile(os.path.join(tmp, "plots", p)) or
                   os.path.getsize(os.path.join(tmp, "plots", p)) < 10000]
        if code != 0 or missing:
            print(f"uvms_plots self-test: FAILED: exit code {code}, missing or empty: {missing}",
                  file=sys.stderr)
            return 1
        # The figures made ahead (prepare(), --wait-for) draw the same PNGs, byte for byte.
        first = {p: open(os.path.join(tmp, "plots", p), "rb").read() for p in PLOTS}
        with open(os.path.join(tmp, "config.json"), "w") as f:
            json.dump({"vehicles": [{"name": "V0"}, {"name": "V1"}]}, f)
        prepare(tmp)
        made_ahead = sorted(_READY)
        _progress["done"] = 0
        jobs = os.environ.get("UVMS_PLOTS_JOBS")
        os.environ["UVMS_PLOTS_JOBS"] = "1"  # in this process: each figure made ahead is used here
        try:
            code = run(tmp, None)
        finally:
            if jobs is None:
                del os.environ["UVMS_PLOTS_JOBS"]
            else:
                os.environ["UVMS_PLOTS_JOBS"] = jobs
        differ = [p for p in PLOTS if open(os.path.join(tmp, "plots", p), "rb").read() != first[p]]
        if code != 0 or made_ahead != sorted(PLOTS) or _READY or differ:
            print(f"uvms_plots self-test: FAILED: with the figures made ahead ({made_ahead}, "
                  f"unused: {sorted(_READY)}): exit code {code}, PNGs that differ: {differ}",
                  file=sys.stderr)
            return 1
        # png_bytes: what Pillow (matplotlib's own PNG reader and writer) reads back is the
        # picture, opaque (RGB) and with transparency (RGBA).
        from PIL import Image
        rng = np.random.default_rng(7)
        for opaque in (True, False):
            pic = rng.integers(0, 256, size=(37, 53, 4), dtype=np.uint8)
            if opaque:
                pic[:, :, 3] = 255
            back = np.asarray(Image.open(io.BytesIO(png_bytes(pic, DPI))).convert("RGBA"))
            if back.shape != pic.shape or not (back == pic).all():
                print(f"uvms_plots self-test: FAILED: png_bytes ({'RGB' if opaque else 'RGBA'}) "
                      "does not read back as the picture", file=sys.stderr)
                return 1
        print(f"uvms_plots self-test: ok: {len(PLOTS)} plots made, the same with the figures "
              "made ahead; png_bytes reads back")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", help="run directory (with csv/)")
    ap.add_argument("--config", help="scenario YAML, used only when DIR/summary.json is missing")
    ap.add_argument("--plant", help="the uvms_plant binary that merges --config (--print-config); "
                    "default $UVMS_PLANT, else build/plant_sim/uvms_plant")
    ap.add_argument("--wait-for", metavar="FIFO",
                    help="get ready (matplotlib loaded, its fonts and math text warmed up), then "
                    "wait for a line 'go' on FIFO before reading the run (scripts/run_scenario.sh: "
                    "started while the run goes on); 'stop' or the FIFO's end: exit 0, no plots")
    ap.add_argument("--self-test", action="store_true", help="plot a synthetic run and exit")
    a = ap.parse_args()
    if a.self_test:
        return self_test()
    if not a.run:
        print("uvms_plots: error: --run DIR is required (see --help)", file=sys.stderr)
        return 2
    if a.wait_for:
        warm_up()
        prepare(a.run)
        if uvms_summary.wait_for_go(a.wait_for, "uvms_plots", STARTED_BY) is None:
            return 0
        _progress["start"] = time.monotonic()
    try:
        return run(a.run, a.config, a.plant)
    except uvms_summary.INPUT_PROBLEMS as e:
        return uvms_summary.report_input_problem("uvms_plots", a.run, e)


def run(run_dir, config, plant=None):
    csv_dir = os.path.join(run_dir, "csv")
    truth = load(csv_dir, "SIM_TRUTH")
    if truth is None:
        print(f"uvms_plots: error: {os.path.join(csv_dir, 'SIM_TRUTH.csv')} missing or empty; "
              "run `uvms_log2csv RUN/run.lcm RUN/csv` first", file=sys.stderr)
        return 2
    try:
        obstacles, goal, R = scene(run_dir, config, plant)
    except uvms_summary.ConfigProblem as e:
        print(f"uvms_plots: error: {e}", file=sys.stderr)
        return 2
    out_dir = os.path.join(run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    ctrls = ctrl_tables(csv_dir)
    vehicles = [truth[f"vehicle_name_{i}"][0] for i in range(int(truth["num_vehicles"][0]))]
    # The most expensive figures first, so that the last one to start is a short one.
    jobs = []
    if not ctrls:
        note("no <V>_CTRL.csv: tracking_errors.png and estimation_errors.png skipped")
    else:
        jobs.append((os.path.join(out_dir, "estimation_errors.png"), lambda: plot_estimation(ctrls, out_dir)))
    jobs.append((os.path.join(out_dir, "thrust.png"), lambda: plot_thrust(truth, out_dir)))
    if ctrls:
        jobs.append((os.path.join(out_dir, "tracking_errors.png"), lambda: plot_tracking(ctrls, out_dir)))
    jobs += [(os.path.join(out_dir, "trajectory_top.png"),
              lambda: plot_trajectory(truth, obstacles, goal, R, out_dir, "top")),
             (os.path.join(out_dir, "trajectory_side.png"),
              lambda: plot_trajectory(truth, obstacles, goal, R, out_dir, "side")),
             (os.path.join(out_dir, "ft.png"), lambda: plot_ft(csv_dir, vehicles, out_dir))]
    workers = int(os.environ.get("UVMS_PLOTS_JOBS", "0")) or len(os.sched_getaffinity(0))
    return run_parallel(jobs, min(workers, len(jobs)), run_dir)


if __name__ == "__main__":
    code = main()
    # The exit without the interpreter's teardown: pyplot's atexit handler closing every figure
    # (those made ahead that forked children drew instead) and the freeing of the run's arrays
    # took 0.3 s after the last PNG was written. Everything is written and flushed by now.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code or 0)
