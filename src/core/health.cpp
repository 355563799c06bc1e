#include "health.hpp"

#include <cmath>
#include <string>

namespace vibrobed {

std::optional<Failure> CheckHealth(const ParticleArrays& p, const Bonds& bonds, const HealthLimits& limits,
                                   double vessel_z, long step) {
  const std::size_t n = p.size();
  const int per_grain = limits.per_grain;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p.x[i]) || !std::isfinite(p.z[i]) || !std::isfinite(p.vx[i]) || !std::isfinite(p.vz[i])) {
      return Failure{"non-finite state (NaN or Inf) in sub-particle " + std::to_string(i), step};
    }
  }
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    const int i = bonds.i[b], j = bonds.j[b];
    const double d = std::hypot(p.x[j] - p.x[i], p.z[j] - p.z[i]);
    const double strain = std::abs(d - bonds.rest[b]) / bonds.rest[b];
    if (strain > limits.torn_strain) {
      const std::size_t c = static_cast<std::size_t>(p.grain[i]) * per_grain;
      return Failure{"grain " + std::to_string(p.grain[i]) + " torn apart (spring " + std::to_string(i % per_grain) +
                         "-" + std::to_string(j % per_grain) + " strain " + std::to_string(strain) + " > " +
                         std::to_string(limits.torn_strain) + ") at x = " + std::to_string(p.x[c]) +
                         ", z = " + std::to_string(p.z[c] - vessel_z) + " in the vessel frame",
                     step};
    }
  }
  const double width = limits.width;
  for (std::size_t i = 0; i < n; i += per_grain) {
    const double cx = p.x[i], cz = p.z[i] - vessel_z;
    if (cx < -width / 2 || cx > 1.5 * width || cz < -limits.margin || cz > limits.top) {
      return Failure{"grain " + std::to_string(p.grain[i]) + " escaped the vessel (at x = " + std::to_string(cx) +
                         ", z = " + std::to_string(cz) + " in the vessel frame)",
                     step};
    }
  }
  return std::nullopt;
}

}  // namespace vibrobed
