# The Embree path tracer: library sph_renderer + executable `render`.
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

add_library(sph_renderer STATIC
  scene.cpp scene_load.cpp bsdf.cpp render.cpp trace.cpp render_limits.cpp)
target_include_directories(sph_renderer PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_renderer PUBLIC sph_samplers sph_image sph_common embree tinyobjloader::tinyobjloader
  TBB::tbb nlohmann_json::nlohmann_json)

add_executable(render main.cpp)
target_link_libraries(render PRIVATE sph_renderer sph_discrepancy sph_image sph_common sph_mpi_render CLI11::CLI11)
