# Acoustic communication (label comms): the channel model alone (GoogleTest), and through the
# real processes (uvms_acomms between the controllers' modems).
add_executable(test_acoustic_channel test_acoustic_channel.cc)
target_link_libraries(test_acoustic_channel PRIVATE uvms_acomms_channel GTest::gtest GTest::gtest_main)
add_test(NAME comms.acoustic_channel COMMAND test_acoustic_channel)
set_tests_properties(comms.acoustic_channel PROPERTIES LABELS comms TIMEOUT 60)
