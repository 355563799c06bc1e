#include "vibrobed/core/state_hash.hpp"

#include <bit>
#include <cstdio>
#include <vector>

#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {
// FNV-1a over 64-bit words.
constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

void Mix(std::uint64_t& h, double value) {
  std::uint64_t bits = std::bit_cast<std::uint64_t>(value);
  for (int b = 0; b < 8; ++b) {
    h ^= (bits >> (8 * b)) & 0xffU;
    h *= kFnvPrime;
  }
}
}  // namespace

std::uint64_t StateHash(const World& world) {
  std::uint64_t h = kFnvOffset;
  const ParticleArrays& p = world.particles();
  for (const std::vector<double>* a : {&p.x, &p.z, &p.vx, &p.vz}) {
    for (double v : *a) Mix(h, v);
  }
  Mix(h, world.time());
  return h;
}

std::string HashToHex(std::uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace vibrobed
