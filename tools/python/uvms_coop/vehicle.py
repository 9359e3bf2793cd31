"""A vehicle model given as config (the `vehicle_model` keys of docs/MODEL.md, e.g.
belief.json's nominal.vehicle_model): what a controller of your own needs of it.

Body frame B: x forward, y starboard, z down, origin at the CoG; world W: NED.
"""

import math

import numpy as np


def thruster_matrix(vehicle_model):
    """B (6 x n): column j is thruster j's unit thrust as a body wrench
    [d_j; r_j x d_j] about the body origin (its position r_j and direction d_j in B)."""
    layout = vehicle_model["thrusters"]["layout"]
    cols = []
    for t in layout:
        r = np.asarray(t["position_m"], dtype=float)
        d = np.asarray(t["direction"], dtype=float)
        cols.append(np.concatenate([d, np.cross(r, d)]))
    return np.array(cols).T


def thrust_limits(vehicle_model):
    """(lower, upper) thrust of every thruster [N]: -max_reverse_n, max_forward_n."""
    th = vehicle_model["thrusters"]
    n = len(th["layout"])
    return (np.full(n, -float(th.get("max_reverse_n", 40.0))),
            np.full(n, float(th.get("max_forward_n", 50.0))))


def rotation_from_rpy(rpy):
    """R_WB of ZYX roll, pitch, yaw [rad]."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr]])


def restoring_wrench_B(vehicle_model, water, rpy):
    """Gravity and buoyancy of the hull as a body wrench [F_B; M_B] about the body origin
    (the CoG, where the weight acts; the buoyancy acts at cob_m), at attitude rpy."""
    g = float(water.get("gravity_m_s2", 9.81))
    rho = float(water.get("density_kg_m3", 1027.0))
    mass = float(vehicle_model["mass_kg"]) + float(vehicle_model.get("ballast_kg", 0.0))
    weight = mass * g
    buoyancy = rho * g * float(vehicle_model["volume_m3"])
    down_B = rotation_from_rpy(rpy).T @ np.array([0.0, 0.0, 1.0])
    f_weight = weight * down_B
    f_buoy = -buoyancy * down_B
    r_g = np.asarray(vehicle_model.get("cog_m", [0.0, 0.0, 0.0]), dtype=float)
    r_b = np.asarray(vehicle_model.get("cob_m", [0.0, 0.0, 0.0]), dtype=float)
    return np.concatenate([f_weight + f_buoy, np.cross(r_g, f_weight) + np.cross(r_b, f_buoy)])


def allocate(B, wrench_B, lower, upper):
    """Least-squares thrusts for a body wrench, scaled down as a whole (direction kept) when a
    thruster would exceed its limits. A simple rule for examples; uvms_ctrl's allocation
    (vehicle_ctrl/include/uvms/ctrl/thruster_allocation.h) solves the limits exactly."""
    t = np.linalg.pinv(B) @ np.asarray(wrench_B, dtype=float)
    scale = 1.0
    for tj, lo, hi in zip(t, lower, upper):
        if tj > hi:
            scale = min(scale, hi / tj)
        elif tj < lo:
            scale = min(scale, lo / tj)
    return t * scale
