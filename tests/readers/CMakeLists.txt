# Scene readers: PLY units, the pbrt-v4 tokenizer/parser/builder, the field's pbrt-v4 scenes and
# object instancing in every reader.
if(NOT TARGET sph_renderer)
  return()
endif()
add_executable(test_readers test_ply.cpp test_pbrt.cpp test_instances.cpp test_scene_identity.cpp test_obj.cpp test_ply_bulk.cpp)
target_link_libraries(test_readers PRIVATE sph_renderer sph_imgcheck GTest::gtest GTest::gtest_main)
target_compile_definitions(test_readers PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(test_readers TEST_FILTER "-*Slow*" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_readers TEST_FILTER "*Slow*" PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)

# Mitsuba 3 reader (test_mitsuba.cpp): its own executable, as it compares images with imgcheck.
if(TARGET sph_imgcheck)
  add_executable(test_mitsuba test_mitsuba.cpp test_cross_format.cpp test_rough_plastic_scene.cpp)
  target_link_libraries(test_mitsuba PRIVATE sph_renderer sph_imgcheck GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_mitsuba PRIVATE SPH_SOURCE_DIR="${SPH_SOURCE_DIR}")
  gtest_discover_tests(test_mitsuba DISCOVERY_TIMEOUT 60)
endif()
