# Google Benchmark: PLY parsing throughput (MB/s of a generated binary mesh).
add_executable(bench_ply bench_ply.cpp)
target_link_libraries(bench_ply PRIVATE sph_renderer benchmark::benchmark)
