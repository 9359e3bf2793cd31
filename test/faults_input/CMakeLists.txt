# Bad input (issue 8, item 5; docs/RELIABILITY.md): bad configs, broken logs, invalid messages,
# each through the real processes. Port: 17831 (bad_messages.sh).
add_executable(uvms_inject_bad inject_bad_messages.cc)
target_link_libraries(uvms_inject_bad PRIVATE uvms_bus)

uvms_process_test(faults config_keys_missing_wrong_type_out_of_range config_cases.py paper_4uvms)
uvms_process_test(faults broken_logs_into_every_tool bad_logs.sh)
uvms_process_test(faults bad_messages_rejected_run_unchanged bad_messages.sh paper_4uvms 20)

# Fuzzing (item 5): scripts/run_fuzz.sh configures and builds its own clang + libFuzzer + ASan
# build (here build/fuzz, only the libraries the targets need) and runs each target for a fixed
# number of inputs from seed 1 (deterministic); fails on any crash, ASan report, leak or hang.
add_test(NAME faults.fuzz_config_loader_and_message_handling
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/run_fuzz.sh --runs 3000
                 --out ${CMAKE_CURRENT_BINARY_DIR}/fuzz_runs --build-dir ${PROJECT_BINARY_DIR}/fuzz)
# RUN_SERIAL: its clang build takes both cores; next to it, lcm-logger in other tests' runs was
# descheduled long enough to lose datagrams.
set_tests_properties(faults.fuzz_config_loader_and_message_handling PROPERTIES LABELS faults
                     TIMEOUT 1200 RUN_SERIAL TRUE)
