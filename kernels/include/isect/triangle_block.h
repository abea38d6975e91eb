// isect/triangle_block.h — one ray × M triangles, SIMD across triangles (the shape of a BVH leaf).
//
// The triangles sit in a TriangleBlock: structure of arrays v[vertex][axis][m] and, for
// triangle.baldwin_weber, the compact transforms (triangle/baldwin_weber.h), padded to a multiple of
// kMaxWidth. Degenerate triangles (is_degenerate) and padding slots are the all-zero triangle, which
// every kernel misses (det = 0; a zero transform has dz = 0). The ray is precomputed once and
// broadcast; K triangles are tested per step. Results: a hit bit per triangle and t per triangle.
// Semantics and contracts are exactly those of the kernel (triangle.h): the same lane arithmetic,
// so t and the hit bit are bit-identical to intersect_triangle() and across widths.
#pragma once

#include <cstdint>
#include <vector>

#include "isect/aligned.h"
#include "isect/triangle.h"

namespace isect {

/// A read-only view of a block: what the kernels take.
struct TriangleBlockView {
  const float* v[3][3];          ///< v[vertex][axis]
  const float* bw[10];           ///< compact transforms: r0[0..2], r1[0..2], r2[0..3]
  const std::int32_t* bw_fixed;  ///< fixed column per triangle (−1: missed)
  std::size_t count;             ///< padded count (multiple of kMaxWidth)
};

/// M triangles in structure-of-arrays form, with their Baldwin–Weber transforms.
class TriangleBlock {
 public:
  TriangleBlock() = default;
  explicit TriangleBlock(const std::vector<Triangle>& tris) {
    m_ = tris.size();
    const std::size_t p = padded_count(m_);
    for (auto& vertex : v_)
      for (auto& axis : vertex) axis.assign(p, 0.0f);
    for (auto& a : bw_) a.assign(p, 0.0f);
    fixed_.assign(p, -1);
    for (std::size_t i = 0; i < m_; ++i) {
      if (is_degenerate(tris[i])) continue;
      const Triangle& t = tris[i];
      for (int a = 0; a < 3; ++a) {
        v_[0][a][i] = t.v0[a];
        v_[1][a][i] = t.v1[a];
        v_[2][a][i] = t.v2[a];
      }
      const BaldwinWeberCompact c = compact(baldwin_weber_precompute(t));
      for (int k = 0; k < 3; ++k) {
        bw_[k][i] = c.r0[k];
        bw_[3 + k][i] = c.r1[k];
      }
      for (int k = 0; k < 4; ++k) bw_[6 + k][i] = c.r2[k];
      fixed_[i] = c.fixed;
    }
  }
  std::size_t size() const { return m_; }
  std::size_t padded_size() const { return fixed_.size(); }
  TriangleBlockView view() const {
    TriangleBlockView r{};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) r.v[k][a] = v_[k][a].data();
    for (int k = 0; k < 10; ++k) r.bw[k] = bw_[k].data();
    r.bw_fixed = fixed_.data();
    r.count = padded_size();
    return r;
  }

 private:
  std::size_t m_ = 0;
  AlignedVector<float> v_[3][3], bw_[10];
  AlignedVector<std::int32_t> fixed_;
};

/// Triangles m … m+K−1 of a block as the kernel of Policy reads them.
template <class Policy, int K>
ISECT_INLINE typename Policy::template Kernel<K>::Shape load_block_shape(const TriangleBlockView& b, std::size_t m) {
  typename Policy::template Kernel<K>::Shape s;
  if constexpr (Policy::kPrecomputed) {
    for (int k = 0; k < 3; ++k) {
      s.r0[k] = load<K>(b.bw[k] + m);
      s.r1[k] = load<K>(b.bw[3 + k] + m);
      s.ng[k] = vfloat<K>(0.0f);  // the block reports t and hits only
    }
    for (int k = 0; k < 4; ++k) s.r2[k] = load<K>(b.bw[6 + k] + m);
    const vint<K> fixed = load<K>(b.bw_fixed + m);
    s.fixed_x = fixed == vint<K>(0);
    s.fixed_z = fixed == vint<K>(2);
  } else {
    TriangleK<K> t;
    for (int a = 0; a < 3; ++a) {
      t.v0[a] = load<K>(b.v[0][a] + m);
      t.v1[a] = load<K>(b.v[1][a] + m);
      t.v2[a] = load<K>(b.v[2][a] + m);
    }
    s = kernel_shape<typename Policy::template Kernel<K>>(t);
  }
  return s;
}

/// Tests one ray against every triangle of the block, K triangles at a time. Writes t[m] for every
/// padded slot (0 where missed) and sets bit m of hit_words[m / 32] for each triangle hit.
template <class Policy, int K>
ISECT_INLINE void intersect_triangle_block(const Ray& ray, const TriangleBlockView& block, float* t,
                                           std::uint32_t* hit_words) {
  using Kernel = typename Policy::template Kernel<K>;
  const typename Kernel::Ray r = Kernel::precompute(broadcast_ray<K>(ray));
  for (std::size_t w = 0; w < block.count / 32 + (block.count % 32 != 0); ++w) hit_words[w] = 0;
  for (std::size_t m = 0; m < block.count; m += K) {
    const TriangleTestResult<Policy, K> h = triangle_test<Policy, K>(r, load_block_shape<Policy, K>(block, m));
    store<K>(t + m, select(h.hit, h.t, vfloat<K>(0.0f)));
    hit_words[m / 32] |= movemask(h.hit) << (m % 32);
  }
}

}  // namespace isect
