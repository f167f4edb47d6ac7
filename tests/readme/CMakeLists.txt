# The README's examples, run as a new user would in a fresh folder (check_examples.py): each must
# exit 0 and print the lines the README shows. The examples that take minutes (full studies,
# 16384-spp references) run in the test labelled slow.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(NOT Python3_Interpreter_FOUND OR NOT TARGET render OR NOT TARGET convergence OR NOT TARGET discrepancy
   OR NOT TARGET quadrature OR NOT TARGET imgcheck OR NOT TARGET report OR NOT TARGET fade)
  message(STATUS "tests/readme: skipped (needs python3 and every tool)")
  return()
endif()
set(_mpi "")
if(TARGET sph_mpi_render AND MPIEXEC_EXECUTABLE)
  set(_mpi --mpiexec ${MPIEXEC_EXECUTABLE})
endif()
foreach(_mode fast slow)
  set(_name Readme.Examples)
  if(_mode STREQUAL "slow")
    set(_name Readme.ExamplesSlow)
  endif()
  add_test(NAME ${_name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_examples.py --readme ${SPH_SOURCE_DIR}/README.md
      --bin $<TARGET_FILE_DIR:render> --source ${SPH_SOURCE_DIR} --mode ${_mode} ${_mpi})
  set_tests_properties(${_name} PROPERTIES PROCESSORS 2 TIMEOUT 900)
  if(_mode STREQUAL "slow")
    set_tests_properties(${_name} PROPERTIES LABELS slow TIMEOUT 7200)
  endif()
endforeach()
