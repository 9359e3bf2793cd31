# Bad input (issue 8, item 5; docs/RELIABILITY.md): bad configs, broken logs, invalid messages,
# each through the real processes. Port: 17831 (bad_messages.sh).
add_executable(uvms_inject_bad inject_bad_messages.cc)
target_link_libraries(uvms_inject_bad PRIVATE uvms_bus)

uvms_scenario_test(config_keys_missing_wrong_type_out_of_range config_cases.py LABEL faults paper_4uvms)
uvms_scenario_test(broken_logs_into_every_tool bad_logs.sh LABEL faults)
uvms_scenario_test(bad_messages_rejected_run_unchanged bad_messages.sh LABEL faults paper_4uvms 20)
