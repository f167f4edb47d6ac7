# The load phases of one mesh file (bench_meshes.py runs it on the generated grids).
add_executable(bench_mesh_load load_phases.cpp)
target_link_libraries(bench_mesh_load PRIVATE sph_renderer)
