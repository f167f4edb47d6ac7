# The command-line tools; each folder is one tool (a new tool adds its line here).
add_subdirectory(datadir)
add_subdirectory(samplers)
add_subdirectory(discrepancy)
add_subdirectory(imgcheck)
add_subdirectory(convergence)
add_subdirectory(report)
add_subdirectory(quadrature)
add_subdirectory(fade)
