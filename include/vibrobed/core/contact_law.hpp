// The one pair law (SPEC section 2), written once and evaluated for internal
// springs, grain-grain contacts and grain-wall contacts (HOOMD-style evaluator).
//
//   F_i = [k (d - l) + gamma (v_ij . n)] n,   n = (r_j - r_i) / d,   F_j = -F_i
#pragma once

#include <algorithm>

namespace vibrobed {

struct SpringDashpot {
  double k;
  double gamma;
  bool clip_tensile = false;  // contacts only: never let the total force attract

  // Scalar force along n on particle i; positive pulls i towards j.
  // `stretch` = d - l, `vn` = v_ij . n.
  inline double Evaluate(double stretch, double vn) const {
    const double f = k * stretch + gamma * vn;
    return clip_tensile ? std::min(f, 0.0) : f;
  }

  // Stored elastic energy.
  inline double Energy(double stretch) const { return 0.5 * k * stretch * stretch; }

  // Power dissipated by the dashpot.
  inline double Dissipation(double vn) const { return gamma * vn * vn; }
};

}  // namespace vibrobed
