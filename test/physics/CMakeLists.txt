# Physics validation of the plant (ctest label "physics"): the real Plant class (Bullet
# multibodies, hydrodynamics, grasps) against analytic or conserved values. No LCM.
# Run with: ctest -L physics   (the whole label stays under ~3 min in Release on 2 cores).
include(GoogleTest)

set(UVMS_PHYSICS_PLANT_TESTS
  plant_still_water_test
  plant_free_decay_test
  plant_current_test
  plant_grasp_test
  plant_energy_test
  plant_step_convergence_test
  plant_determinism_test
  plant_faults_test
)
foreach(name ${UVMS_PHYSICS_PLANT_TESTS})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE uvms_plant_sim GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    UVMS_PHYSICS_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    UVMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UVMS_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  gtest_discover_tests(${name}
    TEST_PREFIX "physics."
    PROPERTIES LABELS physics TIMEOUT 300)
endforeach()
