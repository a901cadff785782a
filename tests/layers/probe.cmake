# One layering probe, whatever the compiler's wording: PROBE (a file built against the lower layer
# alone) must fail to compile, naming HEADER, and CONTROL (the same file with HEADER's include root
# given) must compile, so the failure is the missing root and nothing else.
# usage: cmake -DBUILD=DIR -DPROBE=TARGET -DCONTROL=TARGET -DHEADER=PATH -P probe.cmake
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD} --target ${PROBE}
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(code EQUAL 0)
  message(FATAL_ERROR "${PROBE} compiled: the wrong-way include of ${HEADER} is not refused")
endif()
string(FIND "${out}" "${HEADER}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${PROBE} failed without naming ${HEADER}:\n${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD} --target ${CONTROL}
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "${CONTROL} (the same file with the include root of ${HEADER}) does not compile:\n${out}")
endif()
message(STATUS "${PROBE}: ${HEADER} refused; ${CONTROL}: compiles with its root")
