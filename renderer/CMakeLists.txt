# The Embree path tracer: library sph_renderer (the `render` tool is in tools/render).
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(ZLIB REQUIRED)
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

add_library(sph_renderer STATIC
  scene.cpp scene_load.cpp bsdf.cpp render.cpp trace.cpp render_limits.cpp
  readers/ply.cpp readers/pbrt_parser.cpp readers/pbrt_scene.cpp spectra.cpp)
target_include_directories(sph_renderer PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(sph_renderer PUBLIC sph_samplers sph_image sph_common embree tinyobjloader::tinyobjloader
  TBB::tbb nlohmann_json::nlohmann_json ZLIB::ZLIB)

