// fuzz_input.h — turning fuzzer bytes into floats, rays and primitives.
//
// Every target reads its input front to back through a ByteReader; bytes past the end read as zero,
// so every input, however short, decodes to something. Floats come in two encodings chosen by a
// flag in the input:
//  * raw: four bytes, little-endian, any bits (NaN, ±inf, ±0, subnormals, huge and tiny values);
//  * lattice: two bytes, a signed 16-bit integer divided by 256 (|x| ≤ 128, step 1/256), so that
//    vertices, edges, faces and ray origins often coincide exactly — the boundary cases a random
//    float almost never hits.
// make_seeds.cpp writes inputs in the same layout (encode_* below), so seeds and decoding cannot
// drift apart.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <glm/vec3.hpp>

#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::fuzz {

/// Reads an input front to back; past the end every read gives zeros.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}

  bool empty() const { return i_ >= n_; }
  std::size_t remaining() const { return i_ < n_ ? n_ - i_ : 0; }

  std::uint8_t byte() { return i_ < n_ ? p_[i_++] : (++i_, 0); }
  std::uint16_t u16() {
    const std::uint16_t lo = byte();
    return static_cast<std::uint16_t>(lo | (byte() << 8));
  }
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  std::uint64_t u64() {
    const std::uint64_t lo = u32();
    return lo | (static_cast<std::uint64_t>(u32()) << 32);
  }
  /// Any bits.
  float raw_float() {
    const std::uint32_t b = u32();
    float f;
    std::memcpy(&f, &b, sizeof f);
    return f;
  }
  /// int16 / 256.
  float lattice_float() { return static_cast<float>(static_cast<std::int16_t>(u16())) * 0x1p-8f; }
  float real(bool lattice) { return lattice ? lattice_float() : raw_float(); }
  glm::vec3 vec3(bool lattice) {
    const float x = real(lattice), y = real(lattice), z = real(lattice);
    return {x, y, z};
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t i_ = 0;
};

/// A ray: org, dir, tnear, tfar. In the lattice encoding tnear is int16/256 and tfar is
/// kMaxFloat when its int16 is 0x7fff (the default segment), else int16/256.
inline Ray read_ray(ByteReader& in, bool lattice) {
  Ray r;
  r.org = in.vec3(lattice);
  r.dir = in.vec3(lattice);
  r.tnear = in.real(lattice);
  if (lattice) {
    const auto q = static_cast<std::int16_t>(in.u16());
    r.tfar = q == 0x7fff ? kMaxFloat : static_cast<float>(q) * 0x1p-8f;
  } else {
    r.tfar = in.raw_float();
  }
  return r;
}

// ------------------------------------------------------------------ encoders (seed writers)

inline void put_byte(std::string& out, std::uint8_t b) { out.push_back(static_cast<char>(b)); }
inline void put_u16(std::string& out, std::uint16_t v) {
  put_byte(out, static_cast<std::uint8_t>(v & 0xff));
  put_byte(out, static_cast<std::uint8_t>(v >> 8));
}
inline void put_raw_float(std::string& out, float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  put_u16(out, static_cast<std::uint16_t>(b & 0xffff));
  put_u16(out, static_cast<std::uint16_t>(b >> 16));
}
inline void put_vec3(std::string& out, glm::vec3 v) {
  for (int a = 0; a < 3; ++a) put_raw_float(out, v[a]);
}
/// The raw encoding of a ray (read_ray with lattice = false reads it back bit-exactly).
inline void put_ray(std::string& out, const Ray& r) {
  put_vec3(out, r.org);
  put_vec3(out, r.dir);
  put_raw_float(out, r.tnear);
  put_raw_float(out, r.tfar);
}

}  // namespace isect::fuzz
