// The lane types of the core's vector kernels and their few helpers.
//
// A lane vector holds W doubles (GCC/Clang vector extension): W = 2 is SSE2 on
// x86-64, so the portable build has it; W = 4 (AVX2) and W = 8 (AVX-512) are
// compiled only in the translation units built for those instruction sets
// (forces/kernels_lanes*.cpp) and chosen at run time (lane_paths.cpp). The
// force loops evaluate W contacts (or W grains' springs) at once, one per
// lane. Each lane does exactly the scalar arithmetic in the same order, and
// the kernels add the results in an order that does not depend on W, so the
// bits do not depend on the lane width (with -ffp-contract=off, set on the
// core target, no multiply-add is fused on any path).
//
// The intrinsics live here and nowhere else. Private to src/core: kernels
// include it, the public headers do not.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__SSE2__) || defined(__AVX__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace vibrobed {

template <int W>
struct LaneTypes {
  typedef double Double __attribute__((vector_size(8 * W)));
  typedef long long Mask __attribute__((vector_size(8 * W)));
};
// W doubles, and the per-lane mask a comparison of two of them gives.
template <int W>
using Lanes = typename LaneTypes<W>::Double;
template <int W>
using LaneMask = typename LaneTypes<W>::Mask;
using V2 = Lanes<2>;
using V2Mask = LaneMask<2>;

// How many doubles a lane vector holds.
template <class V>
constexpr int kWidth = static_cast<int>(sizeof(V) / sizeof(double));

// Every lane = s.
template <class V>
inline V Splat(double s) {
  return V{} + s;
}

// Correctly rounded square root per lane (IEEE: the same bits as std::sqrt).
template <class V>
inline V Sqrt(V v) {
  constexpr int kLanes = kWidth<V>;
#if defined(__SSE2__)
  if constexpr (kLanes == 2) return reinterpret_cast<V>(_mm_sqrt_pd(reinterpret_cast<__m128d>(v)));
#endif
#if defined(__AVX__)
  if constexpr (kLanes == 4) return reinterpret_cast<V>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(v)));
#endif
#if defined(__AVX512F__)
  // The masked form with every lane set: GCC 12's plain _mm512_sqrt_pd trips -Wmaybe-uninitialized.
  if constexpr (kLanes == 8) return reinterpret_cast<V>(_mm512_maskz_sqrt_pd(0xff, reinterpret_cast<__m512d>(v)));
#endif
  V r;
  for (int k = 0; k < kLanes; ++k) r[k] = std::sqrt(v[k]);
  return r;
}

template <class V>
inline V Abs(V v) {
  using M = LaneMask<kWidth<V>>;
  return reinterpret_cast<V>(reinterpret_cast<M>(v) & 0x7fffffffffffffffLL);
}
// min(m, v) per lane; a NaN v leaves m.
template <class V>
inline V Min(V m, V v) {
#if defined(__SSE2__)
  if constexpr (kWidth<V> == 2) {
    return reinterpret_cast<V>(_mm_min_pd(reinterpret_cast<__m128d>(v), reinterpret_cast<__m128d>(m)));
  }
#endif
  return v < m ? v : m;
}
// max(m, v) per lane with std::max's rule: a NaN v leaves m.
template <class V>
inline V Max(V m, V v) {
#if defined(__SSE2__)
  if constexpr (kWidth<V> == 2) {
    return reinterpret_cast<V>(_mm_max_pd(reinterpret_cast<__m128d>(v), reinterpret_cast<__m128d>(m)));
  }
#endif
  return m < v ? v : m;
}
// The largest lane (std::max's rule, lane by lane from lane 0).
template <class V>
inline double MaxLane(V v) {
  double m = v[0];
  for (int k = 1; k < kWidth<V>; ++k) m = std::max(m, v[k]);
  return m;
}
// Whether any lane of a mask is set.
template <class M>
inline bool AnyLane(M m) {
  long long any = 0;
  for (std::size_t k = 0; k < sizeof(M) / sizeof(long long); ++k) any |= m[k];
  return any != 0;
}

// p[index[k]] in lane k.
template <class V, class I>
inline V Gather(const double* p, const I* index) {
  V v;
  for (int k = 0; k < kWidth<V>; ++k) v[k] = p[index[k]];
  return v;
}

// Bit k set where lane k of a comparison's mask is.
template <class M>
inline unsigned MaskBits(M m) {
  constexpr int kLanes = static_cast<int>(sizeof(M) / sizeof(long long));
#if defined(__AVX__)
  if constexpr (kLanes == 4) return static_cast<unsigned>(_mm256_movemask_pd(reinterpret_cast<__m256d>(m)));
#endif
#if defined(__SSE2__)
  if constexpr (kLanes == 2) return static_cast<unsigned>(_mm_movemask_pd(reinterpret_cast<__m128d>(m)));
#endif
  unsigned bits = 0;
  for (int k = 0; k < kLanes; ++k) bits |= static_cast<unsigned>(m[k] != 0) << k;
  return bits;
}

namespace {
// For each 4-bit mask, the positions of its set bits, lowest first (padded
// with 0), and how many there are: the shuffle that packs a 4-lane selection
// to the front.
struct SelectionTable {
  alignas(16) std::int32_t lanes[16][4];
  std::int32_t count[16];
};
constexpr SelectionTable MakeSelectionTable() {
  SelectionTable t{};
  for (int bits = 0; bits < 16; ++bits) {
    for (int k = 0; k < 4; ++k) {
      if ((bits >> k) & 1) t.lanes[bits][t.count[bits]++] = k;
    }
  }
  return t;
}
// One table per object, built at compile time (a function-local constant:
// a namespace-scope one in a header is an ODR hazard to clang-tidy).
inline const SelectionTable& Selection4() {
  static constexpr SelectionTable kTable = MakeSelectionTable();
  return kTable;
}
}  // namespace

// Writes first + k for every set bit k of `bits` (k < W), lowest k first, at
// out[n], out[n + 1], ...; returns n plus the number of set bits. It may
// write all of out[n] ... out[n + W - 1] (the entries past the selection are
// scratch), so out must hold n + W.
template <int W>
inline std::size_t AppendSelected(std::int32_t* out, std::size_t n, std::int32_t first, unsigned bits) {
  if constexpr (W == 4) {
#if defined(__SSE2__)
    const __m128i lanes = _mm_load_si128(reinterpret_cast<const __m128i*>(Selection4().lanes[bits]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + n), _mm_add_epi32(lanes, _mm_set1_epi32(first)));
#else
    for (int k = 0; k < 4; ++k) out[n + static_cast<std::size_t>(k)] = first + Selection4().lanes[bits][k];
#endif
    return n + static_cast<std::size_t>(Selection4().count[bits]);
  } else if constexpr (W == 8) {
    n = AppendSelected<4>(out, n, first, bits & 15U);
    return AppendSelected<4>(out, n, first + 4, bits >> 4);
  } else {
    for (int k = 0; k < W; ++k) {
      out[n] = first + k;
      n += (bits >> k) & 1U;
    }
    return n;
  }
}

// Unaligned load and store of a whole lane vector.
template <class V>
inline V LoadLanes(const double* p) {
  V v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
template <class V>
inline void StoreLanes(double* p, V v) {
  __builtin_memcpy(p, &v, sizeof v);
}

// The two largest of a stream: first' = max(first, v), second' = max(second,
// min(first, v)).
inline void AddTop2(double& first, double& second, double v) {
  second = std::max(second, std::min(first, v));
  first = std::max(first, v);
}

}  // namespace vibrobed
