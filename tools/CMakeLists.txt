# Tools: one block per tool. Python and shell tools (icd.py, lcm_spy.sh) need no build.

# The strict LCM log reader of every tool that reads a log and the <V>_CMD replay are
# uvms_replay (common/replay), which uvms_plant links as well.

# uvms_cmd_player: plays <V>_CMD in lockstep in place of the controllers (CSV script or LCM
# log; format in `uvms_cmd_player --help`). The parsing is its own library, unit-tested
# without LCM processes (test/tools/).
add_library(uvms_cmd_script STATIC cmd_script.cc)
target_include_directories(uvms_cmd_script PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvms_cmd_script PUBLIC uvms_replay uvms_bus uvms_lcmtypes PkgConfig::LCM)
add_executable(uvms_cmd_player uvms_cmd_player.cc)
target_link_libraries(uvms_cmd_player PRIVATE uvms_cmd_script uvms_bus)

# uvms_log2csv: an LCM log -> one CSV per channel (build/tools/uvms_log2csv LOG OUTDIR). The
# per-type writers are generated from the .lcm files by gen_csv_writers.py into the build tree,
# so a field added to a .lcm file appears in the CSV without touching C++.
if(NOT UVMS_LCM_FILES)  # set by lcmtypes/ with PARENT_SCOPE; glob again if it is not visible
  file(GLOB UVMS_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
endif()
set(UVMS_CSV_WRITERS_H ${CMAKE_CURRENT_BINARY_DIR}/generated/uvms/tools/csv_writers.h)
add_custom_command(
  OUTPUT ${UVMS_CSV_WRITERS_H}
  COMMAND ${UVMS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/gen_csv_writers.py
          --out ${UVMS_CSV_WRITERS_H} ${UVMS_LCM_FILES}
  DEPENDS ${UVMS_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/gen_csv_writers.py
  COMMENT "gen_csv_writers.py: CSV writers for the uvms types"
  VERBATIM)
# The launcher of a lockstep run's processes (SCHED_BATCH, a long time slice; run_scenario.sh).
add_executable(uvms_batch uvms_batch.cc)

# The recorder run_scenario.sh starts (lcm-logger's format, a deep dispatch queue).
add_executable(uvms_logger uvms_logger.cc)
target_link_libraries(uvms_logger PRIVATE uvms_bus PkgConfig::LCM)

add_executable(uvms_log2csv uvms_log2csv.cc csv_numbers.cc ${UVMS_CSV_WRITERS_H})
target_include_directories(uvms_log2csv PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(uvms_log2csv PRIVATE uvms_replay uvms_lcmtypes PkgConfig::LCM)

# uvms_render: the SIM_TRUTH of a log (or of the live bus, --live) -> an MP4 video, off-screen:
# OpenGL through OSMesa (no display, no GPU), HUD through OpenCV, H.264 through libavcodec (libx264).
# The scene model (config, OctoMap leaves, interpolation, cameras) is a library without GL or
# LCM, unit-tested in test/tools/test_render.cc along with the binary end to end.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_library(uvms_render_scene STATIC render_scene.cc)
target_include_directories(uvms_render_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvms_render_scene PUBLIC uvms_common uvms_config octomap)
# The MP4 is written with libavformat/libavcodec (libx264) directly, not OpenCV's VideoWriter,
# to choose the x264 preset (render_video.h); libopencv-dev depends on these -dev packages.
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil)
# HUD, edge smoothing and the MP4 writer: a library, so that the edge smoothing is unit-tested.
add_library(uvms_render_video STATIC render_video.cc)
target_include_directories(uvms_render_video PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# No opencv_imgcodecs (the snapshot is written with libavcodec): it loads ~80 more shared
# libraries at every start.
target_link_libraries(uvms_render_video PUBLIC uvms_common opencv_core opencv_imgproc
                      PRIVATE PkgConfig::LIBAV)
add_executable(uvms_render uvms_render.cc render_args.cc render_gl.cc render_gl_meshes.cc
                           ${UVMS_CSV_WRITERS_H})
target_include_directories(uvms_render PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)  # Decode()
target_link_libraries(uvms_render PRIVATE uvms_render_scene uvms_render_video uvms_replay
                      uvms_bus uvms_lcmtypes PkgConfig::OSMESA)
