# Tests of uvms_world (OctoMap world, distance queries, .bt I/O, the plant's Bullet collision
# chunks).
# Label: physics. Run with: ctest -L physics
include(GoogleTest)

foreach(name world_rasterize_test world_distance_test world_range_test world_io_test
             world_bullet_test world_cast_ray_test)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE uvms_world GTest::gtest_main)
  gtest_discover_tests(${name}
    TEST_PREFIX "physics."
    PROPERTIES LABELS physics)
endforeach()
