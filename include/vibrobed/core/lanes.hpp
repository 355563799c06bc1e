// Which lane width the force kernels run with (src/core/simd.hpp): two lanes
// (SSE2, every x86-64; the generic vector extension elsewhere), four (AVX2)
// or eight (AVX-512F). Every path gives the same bits (the kernels' summation
// order does not depend on the width), so the choice is only about speed: by
// default PreferredLanePath(), or the one the environment variable
// VIBROBED_LANES names (2, 4 or 8; for tests and benchmarks).
#pragma once

#include <string>
#include <vector>

namespace vibrobed {

enum class LanePath { kLanes2 = 2, kLanes4 = 4, kLanes8 = 8 };

// The paths this build and this CPU can run, narrowest first (kLanes2 always).
std::vector<LanePath> AvailableLanePaths();

// The measured fastest available path: four lanes where the CPU has AVX2
// (eight were slower here, docs/PERFORMANCE.md), else two.
LanePath PreferredLanePath();

// The path the kernels use now. The first call reads VIBROBED_LANES; a value
// that is not 2, 4 or 8, or names a path this machine cannot run, throws
// std::runtime_error with one line saying so.
LanePath ActiveLanePath();

// Makes the kernels use `path` from now on (process-wide; tests and benchmarks
// switch between cases, not during one). Throws std::invalid_argument if the
// path is not available.
void SetLanePath(LanePath path);

// "lanes2 (SSE2)", "lanes4 (AVX2)", "lanes8 (AVX-512F)".
std::string LanePathName(LanePath path);

}  // namespace vibrobed
