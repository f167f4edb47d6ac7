include(GoogleTest)
# The study page: bad input for `report`, and a browser test (headless Chromium through
# playwright-core, installed by `npm ci` in this folder; skipped with a message when it is absent).
if(TARGET report AND TARGET convergence)
  find_program(SPH_NODE node)
  if(NOT SPH_NODE)
    set(SPH_NODE "")
  endif()
  pkg_check_modules(IMATH REQUIRED IMPORTED_TARGET Imath)
  add_executable(test_report test_report.cpp)
  target_link_libraries(test_report PRIVATE sph_image PkgConfig::IMATH nlohmann_json::nlohmann_json GTest::gtest_main)
  add_dependencies(test_report report convergence)
  target_compile_definitions(test_report PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}"
    CONVERGENCE_EXE="$<TARGET_FILE:convergence>" REPORT_EXE="$<TARGET_FILE:report>"
    REPORT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}" NODE_EXE="${SPH_NODE}")
  gtest_discover_tests(test_report DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
