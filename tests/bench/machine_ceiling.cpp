// What this CPU can do at most, for the roofline of docs/PERFORMANCE.md:
// STREAM-like triad bandwidth at working sets from L1 to DRAM, throughput of
// a square root plus a division (the contact law's two costly operations) at
// each lane width, and non-fused multiply-add throughput at 8 lanes. Thread
// CPU time, best of 5, so a loaded machine shows less than it would idle
// only in so far as caches and frequency are shared.
//   build/tests/bench/machine_ceiling
// Built only where the compiler takes -mavx512f (tests/bench/CMakeLists.txt).
// A hardware probe, not a kernel: its intrinsics name the instructions measured.
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <vector>

namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

template <class F>
double Best(F&& run) {
  double best = 1e30;
  for (int t = 0; t < 5; ++t) {
    const double t0 = CpuSeconds();
    run();
    best = std::min(best, CpuSeconds() - t0);
  }
  return best;
}

// 8 independent chains x = 1 / sqrt(x + 2), so the units, not the latency, limit.
template <class V, class Add, class Sqrt, class Div>
double SqrtDivSeconds(long iters, V init, Add add, Sqrt sqrt, Div div, V two, V one) {
  return Best([&] {
    V x[8];
    for (auto& v : x) v = init;
    for (long i = 0; i < iters; ++i) {
      for (auto& v : x) v = div(one, sqrt(add(v, two)));
    }
    asm volatile("" ::"r"(x) : "memory");
  });
}

}  // namespace

int main() {
  for (std::size_t n : {std::size_t{2000}, std::size_t{40000}, std::size_t{400000}, std::size_t{8000000}}) {
    std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
    const int reps = std::max(3, static_cast<int>(4e8 / static_cast<double>(n)));
    const double t = Best([&] {
      for (int r = 0; r < reps; ++r) {
        for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 1.5 * c[i];
        asm volatile("" ::"r"(a.data()) : "memory");
      }
    });
    std::printf("triad, 3 arrays of %zu doubles (%.0f KiB): %.1f GB/s\n", n, 24.0 * static_cast<double>(n) / 1024,
                24.0 * static_cast<double>(n) * reps / t / 1e9);
  }
  const long iters = 20000000;
  const double per_lane[] = {
      SqrtDivSeconds(
          iters, 1.1, [](double x, double y) { return x + y; }, [](double x) { return std::sqrt(x); },
          [](double x, double y) { return x / y; }, 2.0, 1.0) /
          (8.0 * iters),
      SqrtDivSeconds(
          iters, _mm_set1_pd(1.1), [](__m128d x, __m128d y) { return _mm_add_pd(x, y); },
          [](__m128d x) { return _mm_sqrt_pd(x); }, [](__m128d x, __m128d y) { return _mm_div_pd(x, y); }, _mm_set1_pd(2.0), _mm_set1_pd(1.0)) /
          (16.0 * iters),
      SqrtDivSeconds(
          iters, _mm256_set1_pd(1.1), [](__m256d x, __m256d y) { return _mm256_add_pd(x, y); },
          [](__m256d x) { return _mm256_sqrt_pd(x); }, [](__m256d x, __m256d y) { return _mm256_div_pd(x, y); }, _mm256_set1_pd(2.0),
                     _mm256_set1_pd(1.0)) /
          (32.0 * iters),
      SqrtDivSeconds(
          iters, _mm512_set1_pd(1.1), [](__m512d x, __m512d y) { return _mm512_add_pd(x, y); },
          [](__m512d x) { return _mm512_sqrt_pd(x); }, [](__m512d x, __m512d y) { return _mm512_div_pd(x, y); }, _mm512_set1_pd(2.0),
                     _mm512_set1_pd(1.0)) /
          (64.0 * iters)};
  const int widths[] = {1, 2, 4, 8};
  for (int k = 0; k < 4; ++k) {
    std::printf("sqrt + div, %d lane(s): %.3f ns per lane (%.0f M per s)\n", widths[k], 1e9 * per_lane[k],
                1e-6 / per_lane[k]);
  }
  const long mul_iters = 50000000;
  const double t = Best([&] {
    __m512d x[12];
    for (int k = 0; k < 12; ++k) x[k] = _mm512_set1_pd(1.0 + 1e-3 * k);
    const __m512d m = _mm512_set1_pd(0.999999), a = _mm512_set1_pd(1e-7);
    for (long i = 0; i < mul_iters; ++i) {
      for (auto& v : x) v = _mm512_add_pd(_mm512_mul_pd(v, m), a);
    }
    asm volatile("" ::"r"(x) : "memory");
  });
  std::printf("multiply then add, 8 lanes, 12 chains: %.1f GFLOP/s\n", 12.0 * 16.0 * mul_iters / t / 1e9);
  return 0;
}
