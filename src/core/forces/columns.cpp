// The smooth tube (tube.walls = "flat"): each column is a flat wall of
// half-thickness Rt around its centre line from Hs to Hs + Hc, with rounded
// ends (a capsule), at rest in the lab frame. The pair law acts against the
// closest point of the centre segment, rest length r_i + Rt: on the column's
// faces the normal is horizontal, so a flat column has no vertical force but
// at its ends, the friction-free control of the rough disc columns.
#include <algorithm>
#include <cmath>

#include "forces.hpp"

namespace vibrobed {

template <bool kEnergy, bool kMonitor>
void FlatColumnForces(ParticleArrays& p, const FlatColumns& columns, const SpringDashpot& law, ForceSums& sums,
                      ForceMonitors& monitors) {
  const std::size_t n = p.size();
  double max_overlap[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 2; ++c) {
      ColumnContactPoint contact;
      if (!FlatColumnContact(columns, c, p.x[i], p.z[i], p.radius[i], contact)) continue;
      const double vn = (0.0 - p.vsx[i]) * contact.nx + (0.0 - p.vsz[i]) * contact.nz;
      const double f = law.Evaluate(contact.stretch, vn);
      p.fx[i] += f * contact.nx;
      p.fz[i] += f * contact.nz;
      sums.wall_fz += f * contact.nz;
      if constexpr (kEnergy) {
        sums.elastic += law.Energy(contact.stretch);
        sums.lost += law.Dissipation(f, contact.stretch, vn);
      }
      if constexpr (kMonitor) {
        const int cls = p.kind[i] == static_cast<std::uint8_t>(SubKind::kCentre) ? 0 : 1;
        max_overlap[cls] = std::max(max_overlap[cls], -contact.stretch);
      }
    }
  }
  if constexpr (kMonitor) {
    for (int cls = 0; cls < 2; ++cls) {
      monitors.max_overlap[kCentreWall + cls] = std::max(monitors.max_overlap[kCentreWall + cls], max_overlap[cls]);
    }
  }
}

template void FlatColumnForces<false, false>(ParticleArrays&, const FlatColumns&, const SpringDashpot&, ForceSums&,
                                             ForceMonitors&);
template void FlatColumnForces<false, true>(ParticleArrays&, const FlatColumns&, const SpringDashpot&, ForceSums&,
                                            ForceMonitors&);
template void FlatColumnForces<true, false>(ParticleArrays&, const FlatColumns&, const SpringDashpot&, ForceSums&,
                                            ForceMonitors&);
template void FlatColumnForces<true, true>(ParticleArrays&, const FlatColumns&, const SpringDashpot&, ForceSums&,
                                           ForceMonitors&);

}  // namespace vibrobed
