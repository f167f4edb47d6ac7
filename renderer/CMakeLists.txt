# The Embree path tracer: library sph_renderer (the `render` tool is in tools/render).
find_package(embree 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(ZLIB REQUIRED)
find_package(pugixml REQUIRED)  # Mitsuba 3 scene XML (readers/mitsuba_xml)
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

# The scene readers (readers/readers.def): every .cpp of the folder, so a new format is its file
# plus its line in readers.def.
file(GLOB _sph_readers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/readers/*.cpp)
add_library(sph_renderer STATIC
  scene.cpp disk.cpp scene_load.cpp bsdf.cpp env.cpp render.cpp trace.cpp render_limits.cpp light_bvh.cpp spectra.cpp textures/imagemap.cpp lobes/rough_plastic.cpp ${_sph_readers})
target_include_directories(sph_renderer PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(sph_renderer PUBLIC sph_samplers sph_image sph_common embree tinyobjloader::tinyobjloader
  TBB::tbb nlohmann_json::nlohmann_json ZLIB::ZLIB pugixml::pugixml)

