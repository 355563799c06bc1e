// Hot per-sub-particle data as flat arrays (structure of arrays).
#pragma once

#include <cstdint>
#include <vector>

namespace vibrobed {

// Pair classes for monitors (docs/MODEL.md §7.3). Discs of disc scenes count as centres.
enum PairClass : int {
  kCentreCentre = 0,
  kCentreRing = 1,
  kRingRing = 2,
  kCentreWall = 3,
  kRingWall = 4,
  kPlate = 5,
  kPairClassCount = 6,
};

enum class SubKind : std::uint8_t { kCentre = 0, kRing = 1 };

// Mobile sub-particles. Grain g owns indices [g * per_grain, (g + 1) * per_grain),
// the centre (or the disc) first.
struct ParticleArrays {
  std::vector<double> x, z;      // position, lab frame
  std::vector<double> vx, vz;    // velocity
  std::vector<double> fx, fz;    // force of the current step
  std::vector<double> vsx, vsz;  // velocity the dashpots see (predicted for t + dt)
  std::vector<double> radius;
  std::vector<std::uint8_t> kind;  // SubKind
  std::vector<std::int32_t> grain;

  std::size_t size() const { return x.size(); }
  void Resize(std::size_t n) {
    for (auto* a : {&x, &z, &vx, &vz, &fx, &fz, &vsx, &vsz, &radius}) a->assign(n, 0.0);
    kind.assign(n, 0);
    grain.assign(n, 0);
  }
};

// Higher time derivatives for the Gear predictor-corrector; allocated only
// when the scene asks for Gear. Scaled: r2 = dt^2/2 a, r3 = dt^3/6 b, r4 = dt^4/24 c.
struct GearArrays {
  std::vector<double> r2x, r2z, r3x, r3z, r4x, r4z;
  void Resize(std::size_t n) {
    for (auto* a : {&r2x, &r2z, &r3x, &r3z, &r4x, &r4z}) a->assign(n, 0.0);
  }
};

// Static discs of the rigid bodies (vessel, its filling extension, tube) in
// their body frame. A body moves with the vessel or stays in the lab frame.
struct WallDiscs {
  std::vector<double> x, z;  // body frame
  std::vector<std::uint8_t> body;
  std::size_t size() const { return x.size(); }
};

// Internal springs, rest length per spring.
struct Bonds {
  std::vector<std::int32_t> i, j;
  std::vector<double> rest;
  std::size_t size() const { return i.size(); }
};

}  // namespace vibrobed
