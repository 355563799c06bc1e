// The names the archive, status and the JSON summary give the bed measurements.
#include <string>

#include "vibrobed/core/measure/bed_measures.hpp"

namespace vibrobed {
namespace {

constexpr std::array<std::string_view, kQuantityCount> kUnits = {"1", "length^2/time^2", "force/length",
                                                                 "force/length", "force/length", "force/length"};
constexpr std::array<std::string_view, kQuantityCount> kWhat = {
    "area fraction of sub-particle discs (binned by their centres)",
    "granular temperature sum |v - u|^2 / 2n of grain centre-of-mass velocities about the region's mean u",
    "pressure (sxx + szz) / 2 of the coarse-grained stress, compressive positive",
    "coarse-grained stress xx (kinetic + contact, Irving-Kirkwood), compressive positive",
    "coarse-grained stress xz (kinetic + contact, Irving-Kirkwood)",
    "coarse-grained stress zz (kinetic + contact, Irving-Kirkwood), compressive positive"};
constexpr std::array<std::string_view, kTubeForceCount> kForceWhat = {
    "vertical force of the grains on the columns' inner faces (friction and drag; + up), both columns",
    "vertical force of the grains on the columns' outer faces (+ up), both columns",
    "horizontal force of the grains pressing on the columns' inner faces, both columns",
    "horizontal force of the grains pressing on the columns' outer faces, both columns",
    "vertical force of the grains below the columns' lowest points on their lower ends (+ up), both columns"};

std::vector<BedScalar> Build() {
  std::vector<BedScalar> out;
  for (int r = 0; r < kRegionCount; ++r) {
    for (int q = 0; q < kQuantityCount; ++q) {
      out.push_back(BedScalar{std::string(kQuantityNames[q]) + "_" + std::string(kRegionNames[r]), std::string(kUnits[q]),
                              std::string(kWhat[q]) + ", region " + std::string(kRegionNames[r]) +
                                  "; window mean over periods and phases",
                              "fields", r, q, -1});
    }
  }
  for (int f = 0; f < kTubeForceCount; ++f) {
    out.push_back(BedScalar{std::string(kTubeForceNames[f]), "force",
                            std::string(kForceWhat[f]) + "; window mean over every step", "tube_force", -1, -1, f});
  }
  out.push_back(BedScalar{"mouth_flux_up", "grains/period",
                          "net upward crossings of grain centres through the tube's lower opening (z = Hs, between "
                          "the columns) per period; window mean",
                          "mouth_flux", -1, -1, -1});
  return out;
}

}  // namespace

const PhaseSeries& BedScalar::Of(const BedMeasures& m) const {
  if (region >= 0) return m.region[region][quantity];
  if (force >= 0) return m.tube[force];
  return m.mouth_flux_up;
}

bool BedScalar::Measured(const BedMeasures& m) const {
  if (region >= 0) return m.fields;
  if (force >= 0) return m.tube_force;
  return m.mouth_flux;
}

const std::vector<BedScalar>& BedScalars() {
  static const std::vector<BedScalar> scalars = Build();
  return scalars;
}

}  // namespace vibrobed
