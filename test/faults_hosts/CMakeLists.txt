# Across hosts (issue 8, item 4; docs/RELIABILITY.md): every process in a network namespace of
# its own (scripts/run_netns.sh, port 17840). Needs root, skipped (77) without it.
uvms_process_test(faults netns_paper_4uvms_meets_the_paper_claims netns_goal_claims.sh paper_4uvms)
set_tests_properties(faults.netns_paper_4uvms_meets_the_paper_claims PROPERTIES SKIP_RETURN_CODE 77)
