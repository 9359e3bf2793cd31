# tools/uvms_campaign (label `campaign`; docs/CAMPAIGNS.md): Monte Carlo and parameter sweeps of
# whole runs on Dask distributed, through the real stack (short runs of team_2uvms). LCM ports:
# each sample its own, P+i from --port-base P: local 17860-17865, distributed 17870-17875,
# failing 17880-17882, resume 17890-17895. The distributed and the resume tests compare their
# tables with the local one's (fixture campaign_local).
add_test(NAME campaign.uvms_campaign_self_test
         COMMAND ${PROJECT_SOURCE_DIR}/tools/uvms_campaign --self-test)
set_tests_properties(campaign.uvms_campaign_self_test PROPERTIES LABELS campaign TIMEOUT 60)
uvms_process_test(campaign local_cluster_of_2_workers_gives_every_row campaign_test.py local 17860 TIMEOUT 240)
set_tests_properties(campaign.local_cluster_of_2_workers_gives_every_row PROPERTIES
                     FIXTURES_SETUP campaign_local)
uvms_process_test(campaign dask_scheduler_and_2_workers_give_the_same_table campaign_test.py distributed 17870
                  ${CMAKE_CURRENT_BINARY_DIR}/local_cluster_of_2_workers_gives_every_row TIMEOUT 240)
uvms_process_test(campaign failed_sample_is_a_row_and_the_others_finish campaign_test.py failing 17880 TIMEOUT 180)
uvms_process_test(campaign resume_after_a_kill_runs_only_the_missing_samples campaign_test.py resume 17890
                  ${CMAKE_CURRENT_BINARY_DIR}/local_cluster_of_2_workers_gives_every_row TIMEOUT 300)
uvms_process_test(campaign bad_spec_exits_2_naming_file_and_key campaign_test.py bad_spec TIMEOUT 120)
set_tests_properties(campaign.dask_scheduler_and_2_workers_give_the_same_table
                     campaign.resume_after_a_kill_runs_only_the_missing_samples PROPERTIES
                     FIXTURES_REQUIRED campaign_local)
