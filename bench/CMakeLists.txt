# Google Benchmark programs (bench/renderer is a script over the render binary, no target).
add_subdirectory(samplers)
add_subdirectory(discrepancy)
add_subdirectory(quadrature)
if(TARGET sph_renderer)
  add_subdirectory(readers)
  add_subdirectory(meshes)
endif()
