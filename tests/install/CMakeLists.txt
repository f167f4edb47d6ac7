# The installed tools run with neither the source nor the build tree: this build is installed into a
# temporary prefix outside both, the prefix is moved, and the installed render and
# `discrepancy table --compare-paper` run from an unrelated folder. Needs the whole build (ctest
# after `cmake --build`), since it installs every tool.
if(NOT TARGET render OR NOT TARGET discrepancy)
  message(STATUS "tests/install: skipped (needs the render and discrepancy targets)")
  return()
endif()
add_test(NAME install.relocated_tools
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DBINDIR=${CMAKE_INSTALL_BINDIR} -DDATADIR=${SPH_DATA_INSTALL_DIR}
                 # AddressSanitizer writes each global's source file into the binary, so the
                 # no-source-path check only applies to builds without sanitizers.
                 -DCHECK_PATHS=$<NOT:$<BOOL:${SPH_SANITIZE}>>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install.cmake)
set_tests_properties(install.relocated_tools PROPERTIES LABELS install TIMEOUT 300)
