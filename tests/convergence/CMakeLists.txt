# Tests of the convergence study: metrics, CSV store + resume, analysis/report, and (when the
# renderer exists) the CLI's error handling.
pkg_check_modules(OIIO IMPORTED_TARGET OpenImageIO)

add_executable(test_convergence test_metrics.cpp test_store.cpp test_analysis.cpp test_committed_studies.cpp)
target_link_libraries(test_convergence PRIVATE sph_study GTest::gtest_main)
target_compile_definitions(test_convergence PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
if(OIIO_FOUND)
  # Cross-check of RMSE against OpenImageIO's ImageBufAlgo::compare.
  target_link_libraries(test_convergence PRIVATE PkgConfig::OIIO)
  target_compile_definitions(test_convergence PRIVATE SPH_HAVE_OIIO=1)
endif()
gtest_discover_tests(test_convergence DISCOVERY_TIMEOUT 60)

if(TARGET convergence)
  add_executable(test_convergence_cli test_cli.cpp)
  target_link_libraries(test_convergence_cli PRIVATE sph_renderer GTest::gtest_main)
  add_dependencies(test_convergence_cli convergence)
  target_compile_definitions(test_convergence_cli PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}"
                             CONVERGENCE_EXE="$<TARGET_FILE:convergence>")
  gtest_discover_tests(test_convergence_cli DISCOVERY_TIMEOUT 60)
endif()
