# Google Benchmark: directions/s of every method x generator (tools: bench/samplers/table.py).
add_executable(bench_samplers bench_samplers.cpp)
target_link_libraries(bench_samplers PRIVATE sph_samplers benchmark::benchmark)
