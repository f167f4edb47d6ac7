# BSDF lobe verification: chi-square of every lobe's sampling against its pdf at several incident
# angles, exact checks of the delta lobes, energy, reciprocity and finiteness. The tests call the
# renderer's lobe types (renderer/bsdf.h) through lobe_driver.h.
include(GoogleTest)
add_library(sph_lobe_driver STATIC lobe_driver.cpp)
target_link_libraries(sph_lobe_driver PUBLIC sph_renderer sph_testcommon)

add_executable(test_lobes test_lobe_family.cpp test_lobe_sampling.cpp test_lobe_delta.cpp test_lobe_eval.cpp
  test_mitsuba_lobes.cpp test_rough_plastic.cpp)
target_link_libraries(test_lobes PRIVATE sph_lobe_driver GTest::gtest GTest::gtest_main)
# Test names containing "Slow" carry the `slow` label (skipped by the ASan pass).
gtest_discover_tests(test_lobes TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_lobes TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)

# The scattering maths of renderer/lobes/ (Fresnel, microfacet distribution, layered walk), tested
# directly against independent formulas, numerical integration and chi-square.
add_executable(test_scattering test_fresnel.cpp test_microfacet.cpp test_bxdf.cpp test_layered.cpp)
target_link_libraries(test_scattering PRIVATE sph_renderer sph_testcommon GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_scattering DISCOVERY_TIMEOUT 60)
