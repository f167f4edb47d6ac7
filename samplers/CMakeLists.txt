# The sampler library: generators, sphere/hemisphere maps, registry, point sets.
# No Embree or image dependency, so the paper's experiment builds on its own.
# A new generator or method adds its file here (and its line in generators.def / methods.def).
add_library(sph_samplers STATIC
  cube_cells.cpp
  method.cpp
  path_sampler.cpp
  point_file.cpp
  pointset.cpp
  registry.cpp
  spherical_light.cpp
  trig.cpp
  generators/drand48.cpp
  generators/halton.cpp
  generators/lfg.cpp
  generators/mt19937.cpp
  generators/pcg32.cpp
  generators/sobol_owen.cpp
  methods/cosine_family.cpp
  methods/fibonacci.cpp
  methods/separation.cpp
  methods/square_ea.cpp
  methods/uniform.cpp)
target_include_directories(sph_samplers PUBLIC ${CMAKE_SOURCE_DIR})
# SLEEF: sincospi for the maps' azimuths (trig.cpp).
pkg_check_modules(SPH_SLEEF REQUIRED IMPORTED_TARGET sleef)
target_link_libraries(sph_samplers PUBLIC Threads::Threads PRIVATE sph_common PkgConfig::SPH_SLEEF)
set_target_properties(sph_samplers PROPERTIES POSITION_INDEPENDENT_CODE ON)
