# Fuzz targets (libFuzzer + AddressSanitizer, clang): only in the separate fuzz build that
# scripts/run_fuzz.sh configures (-DUVMS_FUZZ=ON, build-fuzz/). Only the libraries the targets
# need are built there: lcmtypes, common, bus, config, the vehicle controller, and the plant's
# config loader (plant_config.cc with the world's and the current's validation, without Bullet).
add_library(uvms_fuzz_plant_config STATIC
  ${PROJECT_SOURCE_DIR}/plant_sim/src/plant_config.cc
  ${PROJECT_SOURCE_DIR}/plant_sim/src/truth_perturbation.cc
  ${PROJECT_SOURCE_DIR}/plant_sim/src/world.cc
  ${PROJECT_SOURCE_DIR}/plant_sim/src/current_model.cc)
target_include_directories(uvms_fuzz_plant_config PUBLIC ${PROJECT_SOURCE_DIR}/plant_sim/include)
target_link_libraries(uvms_fuzz_plant_config PUBLIC uvms_config uvms_common uvms_bus_defaults octomap)

add_executable(uvms_fuzz_config fuzz_config.cc)
target_link_libraries(uvms_fuzz_config PRIVATE uvms_fuzz_plant_config uvms_vehicle_controller)
add_executable(uvms_fuzz_messages fuzz_messages.cc)
target_link_libraries(uvms_fuzz_messages PRIVATE uvms_bus)
foreach(t uvms_fuzz_config uvms_fuzz_messages)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(uvms_fuzz_seeds fuzz_seeds.cc)
target_link_libraries(uvms_fuzz_seeds PRIVATE uvms_config uvms_lcmtypes)
