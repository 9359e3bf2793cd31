# The bus types (package uvms), generated at build time into the build tree, never into the
# source tree: C++ headers (target uvms_lcmtypes) and a jar for lcm-spy (uvms_types.jar).
file(GLOB UVMS_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(UVMS_LCM_FILES ${UVMS_LCM_FILES} PARENT_SCOPE)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/include)
set(hpp_files)
set(java_files)
foreach(lcm_file ${UVMS_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND hpp_files ${gen_dir}/uvms/${type_name}.hpp)
  list(APPEND java_files ${CMAKE_CURRENT_BINARY_DIR}/java/uvms/${type_name}.java)
endforeach()

add_custom_command(
  OUTPUT ${hpp_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${gen_dir} ${UVMS_LCM_FILES}
  DEPENDS ${UVMS_LCM_FILES}
  COMMENT "lcm-gen: C++ headers for package uvms"
  VERBATIM)
# The safe pre-decode check of every type (uvms/uvms_fits.hpp: Fits<T>, used by common/bus's
# Decode and by the tools) and the test messages (uvms/uvms_fits_samples.hpp), from the same files.
set(fits_files ${gen_dir}/uvms/uvms_fits.hpp ${gen_dir}/uvms/uvms_fits_samples.hpp)
add_custom_command(
  OUTPUT ${fits_files}
  COMMAND ${UVMS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/gen_fits.py --out-dir ${gen_dir}
          ${UVMS_LCM_FILES}
  DEPENDS ${UVMS_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/gen_fits.py
          ${CMAKE_CURRENT_SOURCE_DIR}/lcm_parse.py
  COMMENT "gen_fits.py: Fits<T>() for package uvms"
  VERBATIM)
add_custom_target(uvms_lcmtypes_gen DEPENDS ${hpp_files} ${fits_files})

add_library(uvms_lcmtypes INTERFACE)
add_dependencies(uvms_lcmtypes uvms_lcmtypes_gen)
target_include_directories(uvms_lcmtypes SYSTEM INTERFACE ${gen_dir})
target_link_libraries(uvms_lcmtypes INTERFACE PkgConfig::LCM)
# GCC 12 at -O3 reports a false -Warray-bounds inside LCM 1.3.1's inlined
# __int64_t_encode_array (lcm_coretypes.h) for generated types; silence only that family.
target_compile_options(uvms_lcmtypes INTERFACE
                       "$<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds;-Wno-stringop-overflow>")

# Java classes and the jar that lets lcm-spy decode our messages (tools/lcm_spy.sh).
if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND LCM_JAR)
  set(UVMS_TYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/uvms_types.jar)
  add_custom_command(
    OUTPUT ${UVMS_TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E remove_directory ${CMAKE_CURRENT_BINARY_DIR}/java
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/java
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/classes
    COMMAND ${LCM_GEN} --java --jpath ${CMAKE_CURRENT_BINARY_DIR}/java ${UVMS_LCM_FILES}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -Xlint:-options
            -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${java_files}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${UVMS_TYPES_JAR} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
    DEPENDS ${UVMS_LCM_FILES}
    COMMENT "lcm-gen + javac: uvms_types.jar for lcm-spy"
    VERBATIM)
  add_custom_target(uvms_types_jar ALL DEPENDS ${UVMS_TYPES_JAR})
  set(UVMS_TYPES_JAR ${UVMS_TYPES_JAR} PARENT_SCOPE)
else()
  message(WARNING "javac, jar or /usr/share/java/lcm.jar not found: uvms_types.jar (lcm-spy) "
                  "will not be built. Run scripts/install_deps.sh.")
endif()

# Python types (package uvms, lcm-gen --python) in build/python/uvms/, with the run reader
# tools/python/uvms_coop/ copied beside them: PYTHONPATH=build/python gives `import uvms` and
# `import uvms_coop` (docs/PLUGIN.md). The generated code needs only the standard library;
# reading logs and talking on the bus take LCM's Python module (.venv, scripts/install_deps.sh).
set(UVMS_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set(UVMS_PYTHON_DIR ${UVMS_PYTHON_DIR} PARENT_SCOPE)
set(py_files ${UVMS_PYTHON_DIR}/uvms/__init__.py)
foreach(lcm_file ${UVMS_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND py_files ${UVMS_PYTHON_DIR}/uvms/${type_name}.py)
endforeach()
add_custom_command(
  OUTPUT ${py_files}
  COMMAND ${CMAKE_COMMAND} -E remove_directory ${UVMS_PYTHON_DIR}/uvms
  COMMAND ${CMAKE_COMMAND} -E make_directory ${UVMS_PYTHON_DIR}
  COMMAND ${LCM_GEN} --python --ppath ${UVMS_PYTHON_DIR} ${UVMS_LCM_FILES}
  DEPENDS ${UVMS_LCM_FILES}
  COMMENT "lcm-gen: Python types for package uvms"
  VERBATIM)
file(GLOB UVMS_COOP_PY CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/python/uvms_coop/*.py)
set(coop_py_out)
foreach(f ${UVMS_COOP_PY})
  get_filename_component(n ${f} NAME)
  list(APPEND coop_py_out ${UVMS_PYTHON_DIR}/uvms_coop/${n})
  add_custom_command(OUTPUT ${UVMS_PYTHON_DIR}/uvms_coop/${n}
    COMMAND ${CMAKE_COMMAND} -E copy ${f} ${UVMS_PYTHON_DIR}/uvms_coop/${n}
    DEPENDS ${f} VERBATIM)
endforeach()
add_custom_target(uvms_python ALL DEPENDS ${py_files} ${coop_py_out})
