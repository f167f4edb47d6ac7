# The distributed layer. test_mpi_local: the one-process parts (row-range extension of the
# renderer, band split, checkpoints). test_mpi: the same tools under mpirun, compared bit for bit
# with one process; registered only when MPI was found.
if(NOT TARGET sph_mpi_render)
  return()
endif()
include(GoogleTest)
add_executable(test_mpi_local test_local.cpp)
target_link_libraries(test_mpi_local PRIVATE sph_mpi_render GTest::gtest GTest::gtest_main)
target_compile_definitions(test_mpi_local PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}" SPH_RENDER_EXE="$<TARGET_FILE:render>")
add_dependencies(test_mpi_local render)
gtest_discover_tests(test_mpi_local DISCOVERY_TIMEOUT 60)

if(SPH_MPI AND MPIEXEC_EXECUTABLE)
  add_executable(test_mpi test_mpi.cpp)
  target_link_libraries(test_mpi PRIVATE sph_mpi_render GTest::gtest GTest::gtest_main)
  set(_tools render)
  foreach(_t convergence discrepancy)
    if(TARGET ${_t})
      list(APPEND _tools ${_t})
    endif()
  endforeach()
  target_compile_definitions(test_mpi PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}" SPH_BIN_DIR="$<TARGET_FILE_DIR:render>"
    SPH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_mpi ${_tools})
  # The tests start several processes each: run them one at a time (RUN_SERIAL) so that the
  # oversubscribed ranks of two tests do not compete for the same cores.
  # Labelled slow as well: each takes seconds (mpirun start-up, several jobs per test).
  gtest_discover_tests(test_mpi PROPERTIES RUN_SERIAL TRUE LABELS "mpi;slow" DISCOVERY_TIMEOUT 60)
endif()
