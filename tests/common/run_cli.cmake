# Runs a tool (EXE) with ARGS (a ;-list) and checks its exit code (RC) and that its combined
# output matches REGEX. Usage: cmake -DEXE=... -DARGS=... -DRC=... -DREGEX=... [-DENV=VAR=value] -P run_cli.cmake
set(env)
if(DEFINED ENV)
  set(env ${CMAKE_COMMAND} -E env ${ENV})
endif()
execute_process(COMMAND ${env} ${EXE} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT "${rc}" STREQUAL "${RC}")
  message(FATAL_ERROR "exit code '${rc}', expected ${RC}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(NOT "${out}${err}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}'\nstdout:\n${out}\nstderr:\n${err}")
endif()
