include(GoogleTest)
add_executable(test_discrepancy test_engine.cpp)
target_link_libraries(test_discrepancy PRIVATE sph_samplers GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_discrepancy DISCOVERY_TIMEOUT 60)

# Statistical and large-N value checks (seconds in Release, much slower under ASan).
add_executable(test_discrepancy_values test_values.cpp)
target_link_libraries(test_discrepancy_values PRIVATE sph_samplers GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_discrepancy_values DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow)
