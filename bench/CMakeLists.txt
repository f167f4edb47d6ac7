# Google Benchmark programs (bench/renderer is a script over the render binary, no target).
add_subdirectory(samplers)
add_subdirectory(discrepancy)
add_subdirectory(quadrature)
