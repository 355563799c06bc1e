// Seeded randomness. std::mt19937_64's output sequence is fixed by the C++
// standard; the conversion to doubles is ours so results do not depend on a
// library's distribution implementation.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace vibrobed {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  std::mt19937_64 engine_;
};

// SplitMix64 finaliser: a well-mixed 64-bit function, used to derive seeds.
constexpr std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// FNV-1a, 64 bits: a stable hash of a text (case identities).
constexpr std::uint64_t Fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

// A case's seed depends on the campaign seed, the canonical text of its
// parameter values (campaign::CanonicalParams) and its replica index, never on
// its position in a table: adding replicas or axis values leaves every existing
// case's seed unchanged. The top bit is 0: a case's scene once carried its
// seed as a TOML integer. The case path no longer needs it (scene::BuildCaseScene
// stores any 64-bit seed), but the rule stays as it is, so that the cases that
// `vibrobed extend` adds to an existing archive get seeds of the same rule as
// its old rows, and every archived result is reproduced by its recorded seed.
constexpr std::uint64_t CaseSeed(std::uint64_t campaign_seed, std::string_view canonical_params, int replica) {
  return Mix64(Mix64(campaign_seed) ^ Mix64(Fnv1a64(canonical_params)) ^
               Mix64(static_cast<std::uint64_t>(replica) + 0x632be59bd9b4e019ULL)) >>
         1;
}

}  // namespace vibrobed
