# uvms_check_layering(): the one-way dependency rule, checked at configure time.
#
# The plant (plant_sim/) and the controllers (vehicle_ctrl/) are the product; tools/ are built
# on top of them and of common/. No target defined under plant_sim/ or vehicle_ctrl/ may link
# a target defined under tools/, directly or through another target. A violation stops the
# configuration with a message naming the path of targets.

# Appends the targets directly linked by `target` (LINK_LIBRARIES and, for every target,
# INTERFACE_LINK_LIBRARIES) to the variable `out`. Generator expressions and plain library
# names (not CMake targets) are skipped.
function(_uvms_direct_links target out)
  set(result "")
  get_target_property(type ${target} TYPE)
  set(props INTERFACE_LINK_LIBRARIES)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    list(APPEND props LINK_LIBRARIES)
  endif()
  foreach(prop ${props})
    get_target_property(libs ${target} ${prop})
    if(NOT libs)
      continue()
    endif()
    foreach(lib ${libs})
      # $<LINK_ONLY:x> (a PRIVATE dependency of a static library) still links x.
      if(lib MATCHES "^\\$<LINK_ONLY:([^>]+)>$")
        set(lib "${CMAKE_MATCH_1}")
      endif()
      if(lib MATCHES "^\\$<" OR NOT TARGET ${lib})
        continue()
      endif()
      get_target_property(aliased ${lib} ALIASED_TARGET)
      if(aliased)
        set(lib ${aliased})
      endif()
      list(APPEND result ${lib})
    endforeach()
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# Every build-system target defined in `dir` and its subdirectories, into `out`.
function(_uvms_targets_under dir out)
  set(result "")
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  list(APPEND result ${targets})
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    _uvms_targets_under(${sub} sub_targets)
    list(APPEND result ${sub_targets})
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# True (in `out`) if `target` was defined in a CMakeLists.txt or included .cmake file under
# `root` (SOURCE_DIR is the directory of the defining CMakeLists.txt).
function(_uvms_defined_under target root out)
  get_target_property(imported ${target} IMPORTED)
  if(imported)
    set(${out} FALSE PARENT_SCOPE)
    return()
  endif()
  get_target_property(src ${target} SOURCE_DIR)
  file(RELATIVE_PATH rel "${root}" "${src}")
  if(rel STREQUAL "" OR NOT rel MATCHES "^\\.\\.")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

# Fails the configuration if a target defined under one of `PRODUCT_DIRS` reaches, through
# its link libraries, a target defined under one of `FORBIDDEN_DIRS` (all relative to the top
# source directory).
function(uvms_check_layering)
  cmake_parse_arguments(ARG "" "" "PRODUCT_DIRS;FORBIDDEN_DIRS" ${ARGN})
  set(forbidden_roots "")
  foreach(d ${ARG_FORBIDDEN_DIRS})
    list(APPEND forbidden_roots "${CMAKE_SOURCE_DIR}/${d}")
  endforeach()
  foreach(d ${ARG_PRODUCT_DIRS})
    if(NOT EXISTS "${CMAKE_SOURCE_DIR}/${d}/CMakeLists.txt")
      continue()
    endif()
    _uvms_targets_under("${CMAKE_SOURCE_DIR}/${d}" roots)
    foreach(root ${roots})
      # Breadth-first walk over the link graph; `via_<t>` remembers how t was reached.
      set(queue ${root})
      set(seen ${root})
      set(via_${root} "${root}")
      while(queue)
        list(POP_FRONT queue t)
        foreach(f ${forbidden_roots})
          _uvms_defined_under(${t} "${f}" bad)
          if(bad)
            file(RELATIVE_PATH frel "${CMAKE_SOURCE_DIR}" "${f}")
            message(FATAL_ERROR
              "Layering: target '${root}' (defined under ${d}/) links '${t}', a target "
              "defined under ${frel}/ (link path: ${via_${t}}). The plant and the controllers "
              "must not depend on tools; move the shared code to a library under common/ and "
              "link that from both.")
          endif()
        endforeach()
        _uvms_direct_links(${t} next)
        foreach(n ${next})
          if(NOT n IN_LIST seen)
            list(APPEND seen ${n})
            list(APPEND queue ${n})
            set(via_${n} "${via_${t}} -> ${n}")
          endif()
        endforeach()
      endwhile()
    endforeach()
  endforeach()
endfunction()
