# The render options `render` and `convergence` share: declared once, with one set of defaults.
if(TARGET sph_renderer AND TARGET CLI11::CLI11)
  add_library(sph_render_options STATIC render_options.cpp)
  target_include_directories(sph_render_options PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(sph_render_options PUBLIC sph_renderer sph_common CLI11::CLI11)
endif()
