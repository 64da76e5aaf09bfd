// Integer hashing shared by the simulators: deterministic, counter-based randomness.
#pragma once

#include <cstdint>

namespace vergence {

// The splitmix64 finaliser: a bijective 64-bit mix (Steele, Lea & Flood 2014).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace vergence
