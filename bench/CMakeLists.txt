# uvms_bench_plant: microseconds per physics step of the plant (hydrodynamics + Bullet) for the
# paper's 4-UVMS scene and for generated teams of 1..16 UVMSs, with peak RSS. See
# docs/PERFORMANCE.md. Not a test: run it by hand, `build/bench/uvms_bench_plant --help`.
add_executable(uvms_bench_plant uvms_bench_plant.cc)
target_link_libraries(uvms_bench_plant PRIVATE uvms_plant_sim)
target_compile_definitions(uvms_bench_plant PRIVATE
  UVMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# uvms_bench_auth: microseconds to sign and verify one message of the authenticated bus
# (docs/SECURITY.md). Not a test: `build/bench/uvms_bench_auth [ITERATIONS]`.
add_executable(uvms_bench_auth uvms_bench_auth.cc)
target_link_libraries(uvms_bench_auth PRIVATE uvms_bus)

# uvms_bench_nav: CPU of the navigation filter alone per simulated second and per IMU sample, on
# the nav tests' synthetic vehicle (docs/PERFORMANCE.md). Not a test: `build/bench/uvms_bench_nav`.
add_executable(uvms_bench_nav uvms_bench_nav.cc)
target_include_directories(uvms_bench_nav PRIVATE ${PROJECT_SOURCE_DIR}/test)
target_link_libraries(uvms_bench_nav PRIVATE uvms_nav_filter)
