// The lane helpers that pick a pair kernel's contacts (src/core/simd.hpp):
// MaskBits turns a comparison into one bit per lane, and AppendSelected packs
// the selected indices to the front, in lane order, for every mask of 2, 4 and
// 8 lanes. The kernels' bits rest on this order (a contact list in another
// order would add the forces in another order).
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <vector>

#include "simd.hpp"

namespace vibrobed {
namespace {

template <int W>
void ExpectEveryMaskPacksInLaneOrder() {
  constexpr std::int32_t kFirst = 1000;
  for (unsigned bits = 0; bits < (1U << W); ++bits) {
    std::vector<std::int32_t> expected;
    for (int k = 0; k < W; ++k) {
      if ((bits >> k) & 1U) expected.push_back(kFirst + k);
    }
    // Three earlier entries must survive; the scratch past the selection is free.
    std::vector<std::int32_t> out(3 + W, -1);
    out[0] = 7;
    out[1] = 8;
    out[2] = 9;
    const std::size_t n = AppendSelected<W>(out.data(), 3, kFirst, bits);
    ASSERT_EQ(n, 3 + expected.size()) << "W " << W << ", mask " << bits;
    EXPECT_EQ(out[0], 7);
    EXPECT_EQ(out[1], 8);
    EXPECT_EQ(out[2], 9);
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(out[3 + k], expected[k]) << "W " << W << ", mask " << bits << ", entry " << k;
    }
  }
}

TEST(LaneSelection, EveryMaskPacksItsLanesInOrder) {
  ExpectEveryMaskPacksInLaneOrder<2>();
  ExpectEveryMaskPacksInLaneOrder<4>();
  ExpectEveryMaskPacksInLaneOrder<8>();
}

template <int W>
void ExpectMaskBitsOfComparison() {
  using V = Lanes<W>;
  for (unsigned bits = 0; bits < (1U << W); ++bits) {
    V v = {};
    for (int k = 0; k < W; ++k) v[k] = ((bits >> k) & 1U) ? 0.5 : 2.0;
    EXPECT_EQ(MaskBits(v < 1.0), bits) << "W " << W;
  }
  // A NaN compares false, as the scalar test does.
  V nan = Splat<V>(0.5);
  nan[W - 1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(MaskBits(nan < 1.0), (1U << (W - 1)) - 1U);
}

TEST(LaneSelection, MaskBitsHasOneBitPerTrueLane) {
  ExpectMaskBitsOfComparison<2>();
  ExpectMaskBitsOfComparison<4>();
  ExpectMaskBitsOfComparison<8>();
}

}  // namespace
}  // namespace vibrobed
