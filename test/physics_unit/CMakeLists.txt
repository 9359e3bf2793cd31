# Physics unit tests (ctest label "physics"): hydrodynamics, added-mass folding, currents,
# thrusters of uvms_plant_core, against hand-computed values.
set(UVMS_PHYSICS_UNIT_TESTS
  hydrodynamics_test
  added_mass_folding_test
  current_model_test
  thrusters_test
)
foreach(name ${UVMS_PHYSICS_UNIT_TESTS})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE uvms_plant_core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # test_utilities/
  add_test(NAME physics_unit.${name} COMMAND ${name})
  set_tests_properties(physics_unit.${name} PROPERTIES LABELS physics TIMEOUT 120)
endforeach()
