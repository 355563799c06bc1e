// The one pair law (docs/MODEL.md §2), written once and evaluated for
// internal springs, grain-grain contacts and grain-wall contacts
// (HOOMD-style evaluator):
//
//   F_i = [k (d - l) + gamma (v_ij . n)] n,   n = (r_j - r_i) / d,   F_j = -F_i
//
// with, for contacts only (clip_tensile), the scalar force clipped to <= 0 so
// the total force never attracts. Every member is a template over the lane
// type L: double, or the two-lane vector of the force kernels (src/core/simd.hpp),
// on which each lane does exactly the scalar arithmetic in the same order, so
// the bits do not depend on how many contacts are evaluated at once. A new law
// (Hertz, tangential friction) is a new struct with these members.
#pragma once

namespace vibrobed {

struct SpringDashpot {
  double k;
  double gamma;
  bool clip_tensile = false;  // contacts only: never let the total force attract

  // Scalar force along n on particle i; positive pulls i towards j.
  // `stretch` = d - l, `vn` = v_ij . n.
  template <class L>
  L Evaluate(L stretch, L vn) const {
    const L f = k * stretch + gamma * vn;
    return clip_tensile ? Compressive(f) : f;
  }

  // Stored elastic energy.
  template <class L>
  L Energy(L stretch) const {
    return 0.5 * k * stretch * stretch;
  }

  // Power taken out of the pair by the force f = Evaluate(stretch, vn) beyond
  // the elastic part: the dashpot's gamma vn^2, and the clipped part when clipped.
  template <class L>
  L Dissipation(L f, L stretch, L vn) const {
    return (f - k * stretch) * vn;
  }

  // min(f, 0) per lane, with std::min's rule ((0 < f) ? 0 : f; a NaN stays).
  template <class L>
  static L Compressive(L f) {
    const L zero{};
    return zero < f ? zero : f;
  }
};

}  // namespace vibrobed
