# Google Benchmark suite of the serial core: throughput in sub-particle steps
# per second, and what each effect and measurement costs.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE vibrobed_core benchmark::benchmark)
target_compile_options(core_bench PRIVATE -O3)
