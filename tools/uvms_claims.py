#!/usr/bin/python3
"""The paper's claims for a run directory (summary.json, csv/): the object reaches the goal
(position error < 5 cm, orientation < 0.05 rad at the end of the run) and stays there over the
final 30 s (one period of the paper's current), it never collides, the team's covering ball keeps
clearance > 0 the whole way, and every follower's estimation error stays inside its envelope
(max |e|/rho < 1). With onboard navigation the 5 cm / 0.05 rad are judged in truth and widened,
at each instant, by the leader's own error of the object pose at that moment (its <V>_CTRL
x_object against SIM_TRUTH). With --reach-only the claims are only that the team reaches the goal
(median error over the final 10 s within 5 cm / 0.05 rad), without collision and with clearance
> 0. Prints the figures and a FAIL line per claim not met; exit code 1 if any.

Usage: uvms_claims.py RUN_DIR [--reach-only]   (test/scenario/goal_claims.sh, bench/nav_grades.sh)
"""
import os
import csv, json, math, statistics, sys
if len(sys.argv) < 2 or sys.argv[1] in ('-h', '--help') or sys.argv[2:] not in ([], ['--reach-only']):
    print(__doc__)
    sys.exit(0 if sys.argv[1:2] in (['-h'], ['--help']) else 2)
run, reach_only = sys.argv[1], sys.argv[2:] == ['--reach-only']
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from uvms_summary import rot_rpy, rotation_angle  # the summary's own ZYX rotation and angle
s = json.load(open(run + '/summary.json'))
TOL_P, TOL_R, WINDOW = 0.05, 0.05, 30.0
gp, Rg = s['goal']['position'], rot_rpy(s['goal']['rpy'])
truth = list(csv.DictReader(open(run + '/csv/SIM_TRUTH.csv')))
t_end = float(truth[-1]['utime']) * 1e-6
onboard = s.get('navigation', {}).get('source') == 'onboard'
# The leader's own error of the object pose at each tick (onboard navigation only).
leader_err = {}
if onboard:
    for c in csv.DictReader(open(run + '/csv/%s_CTRL.csv' % s['leader'])):
        leader_err[int(c['utime'])] = [float(c['x_object_%d' % j]) for j in range(6)]
def widening(x):
    # (position, orientation) widening at truth sample x: the leader's error at the newest tick.
    if not onboard: return 0.0, 0.0
    u = int(float(x['utime']))
    u -= u % 100000
    b = leader_err.get(u)
    if b is None: return 0.0, 0.0
    pt = [float(x['object_position_%d' % j]) for j in range(3)]
    rt = rot_rpy([float(x['object_rpy_%d' % j]) for j in range(3)])
    return math.dist(b[:3], pt), rotation_angle(rot_rpy(b[3:]).T @ rt)
wp = wr = 0.0; n = 0; last_p, last_r = [], []; widen_p = widen_r = 0.0; excess_p = excess_r = -1.0
for x in truth:
    if float(x['utime']) * 1e-6 < t_end - WINDOW: continue
    p = math.dist([float(x['object_position_%d' % j]) for j in range(3)], gp)
    r = rotation_angle(rot_rpy([float(x['object_rpy_%d' % j]) for j in range(3)]).T @ Rg)
    dp, dr = widening(x)
    widen_p, widen_r = max(widen_p, dp), max(widen_r, dr)
    excess_p, excess_r = max(excess_p, p - dp), max(excess_r, r - dr)
    wp, wr = max(wp, p), max(wr, r)
    n += 1
    if float(x['utime']) * 1e-6 >= t_end - 10.0: last_p.append(p); last_r.append(r)
mp, mr = statistics.median(last_p), statistics.median(last_r)
clear = s['min_obstacle_clearance_m']['team_ball']
ratio = s['max_estimation_error_ratio']
print('%s: final %.4f m / %.4f rad; final %.0f s (%d samples): max %.4f m / %.4f rad; '
      'team-ball clearance %.3f m; collisions %d; max |e|/rho %.3f; grasp error %.2e m; RTF %.1f'
      % (s['scenario'], s['final_object_position_error_m'], s['final_object_orientation_error_rad'],
         WINDOW, n, wp, wr, clear, s['collisions'], ratio, s['max_grasp_constraint_error_m'],
         s['real_time_factor']))
print('median over the final 10 s: %.4f m / %.4f rad' % (mp, mr))
if onboard:
    print('onboard navigation: the leader\'s own object-pose error over the final %.0f s up to '
          '%.4f m / %.4f rad; truth error less that error: max %.4f m / %.4f rad'
          % (WINDOW, widen_p, widen_r, excess_p, excess_r))
fails = []
if reach_only:
    if not (mp < TOL_P and mr < TOL_R): fails.append('the team did not reach the goal (median error over the final 10 s outside 5 cm / 0.05 rad)')
    if s['collisions'] != 0: fails.append('%d collisions' % s['collisions'])
    if clear is None or clear <= 0.0: fails.append('team-ball clearance %s <= 0' % clear)
    for f in fails: print('FAIL: ' + f)
    sys.exit(1 if fails else 0)
if n < 100: fails.append('fewer than 100 truth samples in the final window')
if onboard:
    if excess_p >= TOL_P: fails.append('position error less the leader\'s navigation error %.4f m >= 5 cm within the final %.0f s' % (excess_p, WINDOW))
    if excess_r >= TOL_R: fails.append('orientation error less the leader\'s navigation error %.4f rad >= 0.05 within the final %.0f s' % (excess_r, WINDOW))
else:
    if not s['reached_goal']: fails.append('the final error is outside 5 cm / 0.05 rad')
    if wp >= TOL_P: fails.append('position error %.4f m >= 5 cm within the final %.0f s' % (wp, WINDOW))
    if wr >= TOL_R: fails.append('orientation error %.4f rad >= 0.05 within the final %.0f s' % (wr, WINDOW))
if s['collisions'] != 0: fails.append('%d collisions' % s['collisions'])
if clear is None or clear <= 0.0: fails.append('team-ball clearance %s <= 0' % clear)
if ratio is None or ratio >= 1.0: fails.append('a follower left its envelope (max |e|/rho %s)' % ratio)
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
