// The bit pattern of a float and back, for tests that compare results bit for bit.
#pragma once

#include <bit>
#include <cstdint>

namespace isect::test {

inline std::uint32_t bits_of(float f) { return std::bit_cast<std::uint32_t>(f); }
inline float from_bits(std::uint32_t b) { return std::bit_cast<float>(b); }

}  // namespace isect::test
