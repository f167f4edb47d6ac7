# Sampler library tests: every registry method x domain and every generator.
include(GoogleTest)
foreach(_t test_methods test_generators test_chi2_methods test_path_sampler test_spherical_light)
  add_executable(${_t} ${_t}.cpp)
  target_link_libraries(${_t} PRIVATE sph_samplers sph_testcommon GTest::gtest_main)
  target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR})
endforeach()
gtest_discover_tests(test_methods DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_generators DISCOVERY_TIMEOUT 60)
# The chi-square suite draws ~20 million directions (about 20 s in Release): label it slow so the
# sanitizer pass skips it.
gtest_discover_tests(test_chi2_methods DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow)
# Path sampler (stratification, independence, the independent kind's hash streams) and solid-angle light
# sampling (chi-square of the maps, solid angles against closed forms).
gtest_discover_tests(test_path_sampler DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_spherical_light DISCOVERY_TIMEOUT 60)
