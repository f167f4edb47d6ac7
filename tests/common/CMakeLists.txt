# Shared test helpers: the chi-square framework (used by tests/samplers and tests/verification).
include(GoogleTest)
find_package(Boost 1.74 REQUIRED COMPONENTS headers)
add_library(sph_testcommon STATIC chi2.cpp)
# Only samplers/vec3.h (header only) is needed, so this library does not link sph_samplers.
target_include_directories(sph_testcommon PUBLIC ${SPH_SOURCE_DIR})
target_link_libraries(sph_testcommon PUBLIC Boost::headers)

add_executable(test_chi2 test_chi2.cpp)
target_link_libraries(test_chi2 PRIVATE sph_testcommon GTest::gtest_main)
gtest_discover_tests(test_chi2 DISCOVERY_TIMEOUT 60)

# The common layer (common/): files, signals, strings, hashing, clock.
add_executable(test_common_layer test_common_layer.cpp)
target_link_libraries(test_common_layer PRIVATE sph_common GTest::gtest_main)
if(TARGET discrepancy)
  target_compile_definitions(test_common_layer PRIVATE DISCREPANCY_EXE="$<TARGET_FILE:discrepancy>")
  add_dependencies(test_common_layer discrepancy)
endif()
gtest_discover_tests(test_common_layer DISCOVERY_TIMEOUT 60)
