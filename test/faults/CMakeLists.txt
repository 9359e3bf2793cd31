# Faults through the real processes (label faults; docs/RELIABILITY.md): killed processes, a lossy
# bus, endurance, real-time overload, a full disk, a crash loop. uvms_process_test is in
# test/CMakeLists.txt. Fixed UDP ports, if any: 17800-17829, 17920-17949 (issue 23).
uvms_process_test(faults follower_sigkill_lockstep_abort follower_killed.sh abort)
uvms_process_test(faults follower_sigkill_lockstep_failsafe_then_rejoin follower_killed.sh failsafe)
uvms_process_test(faults plant_sigkill_every_controller_exits_4_nothing_left plant_killed.sh)
# run_scenario.sh itself SIGKILLed mid-run: every process it started ends, no partial CSV.
uvms_process_test(faults script_sigkill_every_process_ends_no_partial_csv script_killed.sh)
# A lossy bus (UVMS_BUS_DROP, UVMS_BUS_DELAY_MS: common/bus/link_faults.h) in every process but
# the logger. Lockstep at 5% loss: SIM_TRUTH identical to the lossless run, byte for byte.
uvms_process_test(faults lockstep_5pct_loss_gives_identical_truth ../scenario/determinism.sh
                  UVMS_BUS_DROP=0.05)
# Real time at 2% loss and 20 ms delay: team_2uvms still reaches the goal, without collision
# (a 100 s run: the object arrives after about 65 s).
# SERIAL: in real time the figures depend on the CPU the processes get (on 2 cores under ctest -j2
# next to the fuzz build the controllers missed their deadlines).
uvms_process_test(faults realtime_2pct_loss_20ms_delay_reaches_the_goal ../scenario/goal_claims.sh
                  SERIAL team_2uvms --reach-only --realtime --duration 100
                  ENV UVMS_BUS_DROP=0.02 UVMS_BUS_DELAY_MS=20)
# One hour of simulated time in the current (about 2.5 min on 2 cores): no NaN, grasp error
# < 1 mm, resident memory growth < 5%.
uvms_process_test(faults endurance_one_hour_no_nan_grasp_under_1mm_memory_flat endurance.sh TIMEOUT 900)
# Onboard navigation: a killed uvms_nav is named and its vehicle declared lost; a lossy bus in
# lockstep gives the same truth and the same <V>_NAV as the lossless run.
uvms_process_test(faults nav_sigkill_lockstep_vehicle_lost_and_named nav_killed.sh)
uvms_process_test(faults lockstep_5pct_loss_onboard_gives_identical_truth_and_nav ../scenario/determinism.sh
                  UVMS_BUS_DROP=0.05 ENV UVMS_DETERMINISM_SCENARIO=team_2uvms_onboard)
# Issue 23 (docs/RELIABILITY.md, "Real time, disks, crash loops"); LCM ports 17920-17949.
# A follower killed in a real-time run: named by run_scenario.sh within 1 s; the plant honours
# sim.lockstep.on_lost in real time (abort: exit 5; failsafe: the run goes on, rejoin).
uvms_process_test(faults realtime_follower_sigkill_named_within_1s_abort realtime_killed.sh SERIAL abort)
uvms_process_test(faults realtime_follower_sigkill_named_within_1s_failsafe_rejoin realtime_killed.sh SERIAL failsafe)
# A controller that aborts every 30 ticks: restarted 3 times with back-off, then exit 7.
uvms_process_test(faults crash_loop_restarted_with_backoff_then_verdict crash_loop.sh)
# run.lcm on a 2 MiB tmpfs: the log stays whole, the run stops (or goes on), exit 6.
uvms_process_test(faults disk_full_log_intact_run_stopped_exit_6 disk_full.sh)
set_tests_properties(faults.disk_full_log_intact_run_stopped_exit_6 PROPERTIES SKIP_RETURN_CODE 77)
# 16 UVMSs in real time on 2 cores next to 2 busy loops, at speed 1 and 10: deadline misses in
# summary.json, no failsafe, "cannot keep real time" said exactly once when it could not.
uvms_process_test(faults realtime_overload_16uvms_misses_counted_no_failsafe overload.sh SERIAL)
# A logger stopped for 1.5 s in lockstep: the plant waits for it (receiver backlog), run.lcm has
# the whole run; with --receiver-wait off the loss is counted, named and exit 8. LCM 17930-17931.
uvms_process_test(faults logger_stalled_plant_waits_nothing_lost logger_stalled.sh)
