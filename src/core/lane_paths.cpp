// Which lane path the force kernels take (include/vibrobed/core/lanes.hpp):
// what this build compiled (VIBROBED_HAVE_LANES4/8, src/core/CMakeLists.txt)
// and what this CPU and OS can run (__builtin_cpu_supports checks the CPUID
// bits and that the OS saves the wide registers).
#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "forces/lane_kernels.hpp"
#include "vibrobed/core/lanes.hpp"

namespace vibrobed {
namespace {

bool CpuRuns(LanePath path) {
  switch (path) {
    case LanePath::kLanes2:
      return true;
    case LanePath::kLanes4:
#if defined(VIBROBED_HAVE_LANES4)
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
    case LanePath::kLanes8:
#if defined(VIBROBED_HAVE_LANES8)
      return __builtin_cpu_supports("avx512f");
#else
      return false;
#endif
  }
  return false;
}

const LaneKernels& KernelsOf(LanePath path) {
  switch (path) {
#if defined(VIBROBED_HAVE_LANES4)
    case LanePath::kLanes4:
      return kLanes4Kernels;
#endif
#if defined(VIBROBED_HAVE_LANES8)
    case LanePath::kLanes8:
      return kLanes8Kernels;
#endif
    default:
      return kLanes2Kernels;
  }
}

std::string AvailableText() {
  std::string text;
  for (LanePath path : AvailableLanePaths()) text += (text.empty() ? "" : ", ") + std::to_string(static_cast<int>(path));
  return text;
}

LanePath DefaultPath() {
  const char* env = std::getenv("VIBROBED_LANES");
  if (env == nullptr || *env == '\0') return PreferredLanePath();
  const std::string value = env;
  for (LanePath path : {LanePath::kLanes2, LanePath::kLanes4, LanePath::kLanes8}) {
    if (value != std::to_string(static_cast<int>(path))) continue;
    if (!CpuRuns(path)) {
      throw std::runtime_error("VIBROBED_LANES=" + value + ": this build or CPU cannot run " + LanePathName(path) +
                               " (available: " + AvailableText() + ")");
    }
    return path;
  }
  throw std::runtime_error("VIBROBED_LANES=" + value + ": expected 2, 4 or 8 (available here: " + AvailableText() +
                           ")");
}

// 0 until the first use, then the path's width.
std::atomic<int> active_width{0};

}  // namespace

std::vector<LanePath> AvailableLanePaths() {
  std::vector<LanePath> paths;
  for (LanePath path : {LanePath::kLanes2, LanePath::kLanes4, LanePath::kLanes8}) {
    if (CpuRuns(path)) paths.push_back(path);
  }
  return paths;
}

LanePath PreferredLanePath() {
  // Measured (docs/PERFORMANCE.md, tests/bench/lane_bench): on this Zen 5 the
  // four-lane path is the fastest for the paper's case and the eight-lane one
  // a little slower than four for both scenes, because the gathers and the
  // in-order scatter, not the arithmetic, dominate at eight.
  return CpuRuns(LanePath::kLanes4) ? LanePath::kLanes4 : LanePath::kLanes2;
}

LanePath ActiveLanePath() {
  int width = active_width.load(std::memory_order_relaxed);
  if (width == 0) {
    width = static_cast<int>(DefaultPath());
    active_width.store(width, std::memory_order_relaxed);
  }
  return static_cast<LanePath>(width);
}

void SetLanePath(LanePath path) {
  if (!CpuRuns(path)) {
    throw std::invalid_argument("lane path " + LanePathName(path) + " is not available here (available: " +
                                AvailableText() + ")");
  }
  active_width.store(static_cast<int>(path), std::memory_order_relaxed);
}

std::string LanePathName(LanePath path) {
  switch (path) {
    case LanePath::kLanes2:
      return "lanes2 (SSE2)";
    case LanePath::kLanes4:
      return "lanes4 (AVX2)";
    case LanePath::kLanes8:
      return "lanes8 (AVX-512F)";
  }
  return "lanes?";
}

const LaneKernels& ActiveLaneKernels() { return KernelsOf(ActiveLanePath()); }

}  // namespace vibrobed
