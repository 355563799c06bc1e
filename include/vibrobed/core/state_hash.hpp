// A 64-bit hash of the exact bits of the dynamic state, for determinism tests.
#pragma once

#include <cstdint>
#include <string>

namespace vibrobed {

class World;

std::uint64_t StateHash(const World& world);
std::string HashToHex(std::uint64_t hash);

}  // namespace vibrobed
