// isect/box_block.h — one ray × M boxes, SIMD across boxes (the shape of a BVH node test).
//
// The boxes sit in a BoxBlock: structure of arrays lo[axis][m], hi[axis][m], padded to a multiple of
// kMaxWidth with empty boxes (lo = +inf, hi = −inf) that every ray misses. The ray is precomputed
// once and broadcast; K boxes are tested per step. Results: a hit bit per box and the entry t
// (max(tnear, t_enter) clamped to [tnear, tfar]) per box. Semantics and contracts are exactly those
// of box.h (`box.slab` / `box.slab_robust`): the same lane arithmetic, so results are bit-identical
// to intersect_single() and across widths.
#pragma once

#include <cstdint>
#include <vector>

#include "isect/aligned.h"
#include "isect/box.h"

namespace isect {

/// A read-only view of a block: what the kernels take.
struct BoxBlockView {
  const float* lo[3];
  const float* hi[3];
  std::size_t count;  ///< padded count (multiple of kMaxWidth)
};

/// M boxes in structure-of-arrays form. Degenerate boxes are stored as empty boxes.
class BoxBlock {
 public:
  BoxBlock() = default;
  explicit BoxBlock(const std::vector<Box>& boxes) {
    m_ = boxes.size();
    const std::size_t p = padded_count(m_);
    for (int a = 0; a < 3; ++a) {
      lo_[a].assign(p, kInf);
      hi_[a].assign(p, -kInf);
    }
    for (std::size_t i = 0; i < m_; ++i) {
      const Box b = is_degenerate(boxes[i]) ? empty_box() : boxes[i];
      for (int a = 0; a < 3; ++a) {
        lo_[a][i] = b.lo[a];
        hi_[a][i] = b.hi[a];
      }
    }
  }
  std::size_t size() const { return m_; }
  std::size_t padded_size() const { return lo_[0].size(); }
  BoxBlockView view() const {
    return BoxBlockView{{lo_[0].data(), lo_[1].data(), lo_[2].data()}, {hi_[0].data(), hi_[1].data(), hi_[2].data()},
                        padded_size()};
  }

 private:
  std::size_t m_ = 0;
  AlignedVector<float> lo_[3], hi_[3];
};

/// Tests one ray against every box of the block, K boxes at a time. Writes t[m] for every padded
/// slot (0 where missed) and sets bit m of hit_words[m / 32] for each box hit.
template <class Policy, int K>
ISECT_INLINE void intersect_block(const Ray& ray, const BoxBlockView& block, float* t, std::uint32_t* hit_words) {
  const BoxRay<Policy, K> p = precompute_box<Policy, K>(broadcast_ray<K>(ray));
  for (std::size_t w = 0; w < block.count / 32 + (block.count % 32 != 0); ++w) hit_words[w] = 0;
  for (std::size_t m = 0; m < block.count; m += K) {
    BoxK<K> b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = load<K>(block.lo[a] + m);
      b.hi[a] = load<K>(block.hi[a] + m);
    }
    const BoxTestResult<K> h = box_test<Policy, K>(p, b);
    store<K>(t + m, select(h.hit, h.t, vfloat<K>(0.0f)));
    const std::uint32_t bits = movemask(h.hit);
    hit_words[m / 32] |= bits << (m % 32);
  }
}

/// Convenience for blocks of at most 64 boxes at width K: the hit bits as one word.
template <int K>
inline std::uint64_t intersect_block_robust(const Ray& ray, const BoxBlock& block, float* t) {
  std::uint32_t words[2] = {0, 0};
  const BoxBlockView v = block.view();
  const std::size_t n = v.count < 64 ? v.count : 64;
  intersect_block<BoxRobust, K>(ray, BoxBlockView{{v.lo[0], v.lo[1], v.lo[2]}, {v.hi[0], v.hi[1], v.hi[2]}, n}, t, words);
  return static_cast<std::uint64_t>(words[0]) | (static_cast<std::uint64_t>(words[1]) << 32);
}

}  // namespace isect
