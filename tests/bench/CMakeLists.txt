# Google Benchmark suite of the serial core: throughput in sub-particle steps
# per second, and what each effect and measurement costs.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE vibrobed_core benchmark::benchmark)
target_compile_options(core_bench PRIVATE -O3)

# Per-phase step profile, rebuild frequency and cost per pair of one scene.
add_executable(step_profile step_profile.cpp)
target_link_libraries(step_profile PRIVATE vibrobed_core)
target_compile_options(step_profile PRIVATE -O2)

# Work-precision study: errors against analytic and converged references as
# functions of dt, integrator and neighbour skin (docs/ACCURACY.md, python3 -m vibrobed.studies.accuracy).
add_executable(accuracy accuracy.cpp)
target_link_libraries(accuracy PRIVATE vibrobed_core)
target_compile_options(accuracy PRIVATE -O2)

# The lane paths side by side, same state, medians of ratios (docs/PERFORMANCE.md).
add_executable(lane_bench lane_bench.cpp)
target_link_libraries(lane_bench PRIVATE vibrobed_core)
target_compile_options(lane_bench PRIVATE -O2)

# The machine's ceilings for the roofline estimate (bandwidth, sqrt + div, flops).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mavx512f VIBROBED_BENCH_HAS_MAVX512F)
if(VIBROBED_BENCH_HAS_MAVX512F)
  add_executable(machine_ceiling machine_ceiling.cpp)
  target_compile_options(machine_ceiling PRIVATE -O3 -mavx512f -ffp-contract=off)
endif()
