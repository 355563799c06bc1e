// The lane type of the core's vector kernels and its few helpers.
//
// Two lanes of doubles (GCC/Clang vector extension; SSE2 on x86-64, so the
// portable build has them). The force loops evaluate two contacts (or two
// grains' springs) at once, one per lane: their square roots and divisions
// share one unit, on which a two-lane operation costs about what a scalar one
// does. Each lane does exactly the scalar arithmetic in the same order, so the
// results do not depend on the vector width (with -ffp-contract=off, set on the
// core target, a -march=native build gives the same bits as the portable one).
//
// Private to src/core: kernels include it, the public headers do not.
#pragma once

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vibrobed {

typedef double V2 __attribute__((vector_size(16)));
typedef long long V2Mask __attribute__((vector_size(16)));

inline V2 Sqrt(V2 v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(v)));
#else
  return V2{std::sqrt(v[0]), std::sqrt(v[1])};
#endif
}
inline V2 Abs(V2 v) { return reinterpret_cast<V2>(reinterpret_cast<V2Mask>(v) & 0x7fffffffffffffffLL); }
// min(m, v) per lane; a NaN v leaves m.
inline V2 Min(V2 m, V2 v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2>(_mm_min_pd(reinterpret_cast<__m128d>(v), reinterpret_cast<__m128d>(m)));
#else
  return v < m ? v : m;
#endif
}
// max(m, v) per lane with std::max's rule: a NaN v leaves m.
inline V2 Max(V2 m, V2 v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2>(_mm_max_pd(reinterpret_cast<__m128d>(v), reinterpret_cast<__m128d>(m)));
#else
  return m < v ? v : m;
#endif
}

// Unaligned two-lane load and store.
inline V2 Load(const double* p) {
  V2 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(double* p, V2 v) { __builtin_memcpy(p, &v, sizeof v); }

// The two largest of a stream, per lane: first' = max(first, v), second' =
// max(second, min(first, v)); and of two lanes or a scalar at the end.
struct Top2 {
  V2 first = {0.0, 0.0}, second = {0.0, 0.0};
  void Add(V2 v) {
    second = Max(second, Min(first, v));
    first = Max(first, v);
  }
  void Finish(double& a, double& b) const {
    a = std::max(first[0], first[1]);
    b = std::max(std::min(first[0], first[1]), std::max(second[0], second[1]));
  }
};
inline void AddTop2(double& first, double& second, double v) {
  second = std::max(second, std::min(first, v));
  first = std::max(first, v);
}

}  // namespace vibrobed
