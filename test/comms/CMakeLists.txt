# Acoustic communication (label comms): the channel model alone (GoogleTest), and through the
# real processes (uvms_acomms between the controllers' modems).
add_executable(test_acoustic_channel test_acoustic_channel.cc)
target_link_libraries(test_acoustic_channel PRIVATE uvms_acomms_channel GTest::gtest GTest::gtest_main)
add_test(NAME comms.acoustic_channel COMMAND test_acoustic_channel)
set_tests_properties(comms.acoustic_channel PROPERTIES LABELS comms TIMEOUT 60)

# Through the real processes (uvms_process_test is in test/CMakeLists.txt).
# Two lockstep runs of the paper scenario in explicit mode over the slowest modem: the same
# SIM_TRUTH and the same <V>_MODEM_RX; and with 5 % of the datagrams dropped in every process
# (lost TX, RX, geometry and ticks only cost time).
uvms_process_test(comms two_lockstep_runs_with_the_acoustic_channel_are_identical
                  ../scenario/determinism.sh ENV UVMS_DETERMINISM_SCENARIO=paper_4uvms_explicit)
uvms_process_test(comms lockstep_5pct_loss_with_the_acoustic_channel_is_identical
                  ../scenario/determinism.sh UVMS_BUS_DROP=0.05
                  ENV UVMS_DETERMINISM_SCENARIO=paper_4uvms_explicit)
# The explicit follower falls back to its estimator during an outage of the channel and takes
# the leader's trajectory again after it; every delivered frame's delay is range / c + airtime.
uvms_process_test(comms explicit_follower_falls_back_and_resumes_delay_is_range_over_c_plus_airtime
                  explicit_fallback.sh)
# Lean against explicit over the slowest modem: the direction docs/COMMS.md's table shows, with
# margins from its measurements.
uvms_process_test(comms lean_vs_explicit_over_the_slowest_modem_as_measured lean_vs_explicit.sh)
