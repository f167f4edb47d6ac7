# The sampler library: generators, sphere/hemisphere maps, registry, point sets, discrepancy.
# No Embree or image dependency, so the paper's experiment builds on its own.
file(GLOB SPH_SAMPLER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/generators/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/methods/*.cpp)
add_library(sph_samplers STATIC ${SPH_SAMPLER_SOURCES})
target_include_directories(sph_samplers PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(sph_samplers PUBLIC Threads::Threads)
set_target_properties(sph_samplers PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Components that extend the library (the discrepancy engine) add their link needs here.
file(GLOB _extra_cmake ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_f IN LISTS _extra_cmake)
  include(${_f})
endforeach()
