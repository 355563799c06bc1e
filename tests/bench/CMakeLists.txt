# Google Benchmark suite of the serial core: throughput in sub-particle steps
# per second, and what each effect and measurement costs.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE vibrobed_core benchmark::benchmark)
target_compile_options(core_bench PRIVATE -O3)

# What each bed measurement costs (docs/MEASUREMENTS.md).
add_executable(bed_bench bed_bench.cpp)
target_link_libraries(bed_bench PRIVATE vibrobed_core benchmark::benchmark)
target_compile_options(bed_bench PRIVATE -O3)

# Per-phase step profile, rebuild frequency and cost per pair of one scene.
add_executable(step_profile step_profile.cpp)
target_link_libraries(step_profile PRIVATE vibrobed_core)
target_compile_options(step_profile PRIVATE -O2)

# Work-precision study: errors against analytic and converged references as
# functions of dt, integrator and neighbour skin (docs/ACCURACY.md, python3 -m vibrobed.studies.accuracy).
add_executable(accuracy accuracy.cpp)
target_link_libraries(accuracy PRIVATE vibrobed_core)
target_compile_options(accuracy PRIVATE -O2)
