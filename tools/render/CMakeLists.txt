# render: one scene to EXR (+ PNG preview), on one process or over MPI ranks.
add_executable(render main.cpp)
target_link_libraries(render PRIVATE sph_render_options sph_renderer sph_discrepancy sph_image sph_common sph_mpi_render CLI11::CLI11)
