# Runs lcm-gen on each .lcm file alone, for every back end; fails on the first refusal.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
foreach(f ${FILES})
  execute_process(COMMAND ${LCM_GEN} --c --c-cpath ${OUT} --c-hpath ${OUT}
                          --cpp --cpp-hpath ${OUT} --java --jpath ${OUT} --python --ppath ${OUT} ${f}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "lcm-gen refused ${f} (exit ${rc}):\n${out}${err}")
  endif()
  message(STATUS "lcm-gen accepts ${f}")
endforeach()
