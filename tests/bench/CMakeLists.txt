# Google Benchmark suite of the serial core: throughput in sub-particle steps
# per second, and what each effect and measurement costs.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE vibrobed::core vibrobed::testing benchmark::benchmark)

# What each bed measurement costs (docs/MEASUREMENTS.md).
add_executable(bed_bench bed_bench.cpp)
target_link_libraries(bed_bench PRIVATE vibrobed::core vibrobed::testing benchmark::benchmark)

# Per-phase step profile, rebuild frequency and cost per pair of one scene.
add_executable(step_profile step_profile.cpp)
target_link_libraries(step_profile PRIVATE vibrobed::core vibrobed::testing)

# Work-precision study: errors against analytic and converged references as
# functions of dt, integrator and neighbour skin (docs/ACCURACY.md, python3 -m vibrobed.studies.accuracy).
add_executable(accuracy accuracy.cpp)
target_link_libraries(accuracy PRIVATE vibrobed::core vibrobed::testing)

# The lane paths side by side, same state, medians of ratios (docs/PERFORMANCE.md).
add_executable(lane_bench lane_bench.cpp)
target_link_libraries(lane_bench PRIVATE vibrobed::core vibrobed::testing)

# The machine's ceilings for the roofline estimate (bandwidth, sqrt + div, flops):
# its own AVX-512 code, so it sets its own flags.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mavx512f VIBROBED_BENCH_HAS_MAVX512F)
if(VIBROBED_BENCH_HAS_MAVX512F)
  add_executable(machine_ceiling machine_ceiling.cpp)
  target_compile_options(machine_ceiling PRIVATE -mavx512f -ffp-contract=off)
endif()

# Benchmarks are measured at the build type's optimisation (Release: -O3), like the CLI.
foreach(target core_bench step_profile accuracy lane_bench bed_bench)
  target_compile_options(${target} PRIVATE ${VIBROBED_WARNINGS})
endforeach()
