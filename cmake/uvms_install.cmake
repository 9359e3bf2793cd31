# `cmake --install build --prefix PREFIX`: the libraries a controller of one's own links
# (static), their headers and the generated bus headers, the executables, the bus types (.lcm,
# the Python package, the jar for lcm-spy), the shipped configs, and a CMake package:
#   find_package(uvms_coop REQUIRED)  ->  uvms_coop::uvms_bus, uvms_coop::uvms_config,
#   uvms_coop::uvms_ctrl_core, uvms_coop::uvms_vehicle_controller, ... (docs/PLUGIN.md)
# The include directories of the exported targets point into the source and build trees in
# this build and at PREFIX/include once installed (rewritten below, in one place).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(UVMS_EXPORTED_LIBRARIES
  uvms_common uvms_bus_defaults uvms_lcmtypes uvms_bus uvms_config uvms_ctrl_core
  uvms_acomms_channel uvms_vehicle_controller uvms_nav_filter uvms_replay)
set(UVMS_INSTALLED_PROGRAMS
  uvms_plant uvms_acomms uvms_ctrl uvms_nav uvms_logger uvms_log2csv uvms_render uvms_cmd_player
  uvms_batch)

foreach(t ${UVMS_EXPORTED_LIBRARIES})
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs ${t} ${prop})
    if(dirs)
      set(wrapped)
      foreach(d ${dirs})
        if(d MATCHES "^\\$<")
          list(APPEND wrapped "${d}")
        else()
          list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
        endif()
      endforeach()
      list(APPEND wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
      list(REMOVE_DUPLICATES wrapped)
      set_target_properties(${t} PROPERTIES ${prop} "${wrapped}")
    endif()
  endforeach()
endforeach()

install(TARGETS ${UVMS_EXPORTED_LIBRARIES} EXPORT uvms_coopTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${UVMS_INSTALLED_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY
  ${PROJECT_SOURCE_DIR}/common/include/
  ${PROJECT_SOURCE_DIR}/common/bus/include/
  ${PROJECT_SOURCE_DIR}/common/bus/defaults/include/
  ${PROJECT_SOURCE_DIR}/common/config/include/
  ${PROJECT_SOURCE_DIR}/common/acomms/include/
  ${PROJECT_SOURCE_DIR}/common/replay/include/
  ${PROJECT_SOURCE_DIR}/vehicle_ctrl/include/
  ${PROJECT_SOURCE_DIR}/vehicle_ctrl/nav/include/
  ${PROJECT_BINARY_DIR}/lcmtypes/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")

set(share ${CMAKE_INSTALL_DATADIR}/uvms_coop)
install(FILES ${UVMS_LCM_FILES} DESTINATION ${share}/lcmtypes)
install(DIRECTORY ${UVMS_PYTHON_DIR}/ DESTINATION ${share}/python
  FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
if(UVMS_TYPES_JAR)
  install(FILES ${UVMS_TYPES_JAR} DESTINATION ${share}/java)
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${share}/config)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/uvms_log2mcap ${PROJECT_SOURCE_DIR}/tools/uvms_log2mcap.py
  ${PROJECT_SOURCE_DIR}/tools/uvms_summary.py
  DESTINATION ${share}/tools)
install(FILES ${PROJECT_SOURCE_DIR}/tools/foxglove_layout.json DESTINATION ${share}/tools)

install(EXPORT uvms_coopTargets NAMESPACE uvms_coop::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvms_coop)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/uvms_coopConfig.cmake.in
  ${PROJECT_BINARY_DIR}/uvms_coopConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvms_coop PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/uvms_coopConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/uvms_coopConfig.cmake
  ${PROJECT_BINARY_DIR}/uvms_coopConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvms_coop)
