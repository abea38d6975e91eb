// isect/perf/baseline.h — the bars the hand-written kernels must beat, and the bandwidth probe.
//
// Everything declared here is defined in src/native.cpp, the one translation unit built with
// `-O3 -march=native -ffp-contract=off`: plain C++ loops over structure-of-arrays data with no
// intrinsics, left to the compiler's auto-vectorizer. They are baselines for speed, not
// references for correctness:
//   * box family: the textbook slab test (Kay & Kajiya 1986, with the reciprocal direction computed
//     once per ray); no promise on rays that touch a box's boundary or have zero direction
//     components lying in a slab plane (0 · ∞ = NaN);
//   * triangle family: the textbook Möller–Trumbore test (Möller & Trumbore, JGT 2(1), 1997) with
//     its one division per ray and triangle: inv = 1/det, u = (s·p)·inv, v = (dir·q)·inv,
//     t = (e2·q)·inv, hit when det ≠ 0, u ≥ 0, v ≥ 0, u + v ≤ 1 and tnear ≤ t ≤ tfar (no epsilon:
//     the paper's ε only moves the parallel-ray cut-off). Edges are whatever the rounding makes of
//     them; no NaN/inf care beyond det ≠ 0. Quads are the same test on both halves (Embree's split,
//     primitives.h), the closer half kept;
//   * spheres: the textbook quadratic (the formula of sphere.naive): f = o − c, a = d·d,
//     b = 2 f·d, c' = f·f − r², Δ = b² − 4ac', roots (−b ∓ √Δ)/(2a), the nearer root in
//     [tnear, tfar] kept; hit when Δ ≥ 0 and a root lies in the interval. No care for a = 0 or
//     overflow (a NaN root fails the interval test);
//   * disks and planes: the plane's t = (offset − n·o)/(n·d) (offset = n·c for a disk), a disk
//     also testing |o + t·d − c|² ≤ r²; no care for n·d = 0 beyond the division's inf/NaN failing
//     the interval test.
//
// Output convention of the many-rays loops: status 1 (hit) or 0 (miss) per ray or per primitive,
// and t = the entry distance max(tnear, slab entries) or the triangle's t on a hit, +∞ on a miss.
// Padding lanes of a RayBatch are invalid rays (tnear > tfar, zero direction) and come out as misses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "isect/aligned.h"
#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::perf {

/// Bytes a ray-box kernel moves per ray on a SoA batch: 8 floats in (org xyz, dir xyz, tnear,
/// tfar), one float (t) and one int (status) out.
inline constexpr double kBytesPerRay = 8 * 4 + 4 + 4;

/// Many rays × one box. Processes all padded_size() lanes; `t` and `status` hold padded_size()
/// entries. `t` may be nullptr (occlusion: only the status is written).
void plain_slab_rays(const RayBatch& rays, const Box& box, float* t, std::int32_t* status);

/// What box.slab promises beyond the textbook loop, in the order plain_slab_obliged_rays adds them
/// (each level includes the ones before): what each promise costs the compiler-vectorized loop.
enum class SlabObligation {
  kNone,           ///< plain_slab_rays with t: status 1/0, t
  kInvalidMiss,    ///< + a ray with a NaN/inf component or tnear > tfar misses (semantics.md)
  kInvalidStatus,  ///< + and is reported as invalid (status −1) rather than as a miss
  kExit,           ///< + the exit distance t_exit is written (kFieldT of an interval hit)
  kZeroDirection,  ///< + a zero direction component never turns a slab into 0·inf = NaN (1/d clamped to ±2^64)
};
inline constexpr SlabObligation kSlabObligations[] = {SlabObligation::kNone, SlabObligation::kInvalidMiss,
                                                      SlabObligation::kInvalidStatus, SlabObligation::kExit,
                                                      SlabObligation::kZeroDirection};

/// Many rays × one box: plain_slab_rays' loop with box.slab's obligations up to `upto` written in
/// plain C++ (no intrinsics). t, status and, from kExit on, t_exit hold padded_size() entries
/// (t_exit may be nullptr below kExit). A bar for the cost of the contract, not an implementation
/// of it: the slab formula stays the textbook one.
void plain_slab_obliged_rays(const RayBatch& rays, const Box& box, SlabObligation upto, float* t, float* t_exit,
                             std::int32_t* status);

/// Boxes in structure-of-arrays form, padded to a multiple of kMaxWidth with boxes at infinity
/// (lo = hi = +∞) that no ray hits. Not lo > hi: the textbook slab test orders each slab's two
/// distances, so it would read lo > hi as the box [hi, lo].
struct BoxArray {
  std::size_t count = 0;
  AlignedVector<float> lo[3], hi[3];

  BoxArray() = default;
  explicit BoxArray(std::size_t n) {
    count = n;
    for (int a = 0; a < 3; ++a) {
      lo[a].assign(padded_count(n), std::numeric_limits<float>::infinity());
      hi[a].assign(padded_count(n), std::numeric_limits<float>::infinity());
    }
  }
  void set(std::size_t i, const Box& b) {
    for (int a = 0; a < 3; ++a) {
      lo[a][i] = b.lo[a];
      hi[a][i] = b.hi[a];
    }
  }
  std::size_t padded_size() const { return lo[0].size(); }
};

/// The nearest hit of one ray among boxes.
struct NearestBox {
  std::int32_t index = -1;  ///< index into the BoxArray, −1 when nothing is hit
  float t = 0.0f;           ///< entry distance of that box (ties: the smaller index)
};

/// One ray × M boxes: the slab test of the ray against every box, then the nearest hit.
NearestBox plain_slab_boxes(const Ray& ray, const BoxArray& boxes);

/// One ray × M boxes with the output of the registry's block kernels (dispatch.h BlockFn):
/// t[m] for every padded slot (the entry t on a hit, 0 on a miss) and bit m of hit_words[m / 32]
/// set for each box hit; hit_words holds (padded_size() + 31) / 32 words.
void plain_slab_block(const Ray& ray, const BoxArray& boxes, float* t, std::uint32_t* hit_words);

/// Where plain_moller_rays writes: status always (1/0 per padded lane); the others when non-null.
/// t is the hit distance (+∞ on a miss); u, v the barycentrics of v1 and v2 and ng[a] the normal
/// e1 × e2 on a hit, 0 on a miss.
struct PlainTriangleOut {
  std::int32_t* status = nullptr;
  float* t = nullptr;
  float* u = nullptr;  ///< with v and ng: all three or none (the "all fields" loop)
  float* v = nullptr;
  float* ng[3] = {nullptr, nullptr, nullptr};
};

/// Many rays × one triangle: the textbook Möller–Trumbore loop over every padded lane.
/// Three compiled loops: status only (out.t == nullptr), t and status, and every field (out.u set).
void plain_moller_rays(const RayBatch& rays, const Triangle& tri, const PlainTriangleOut& out);

/// What triangle.moller promises beyond the textbook loop (closest with t and id), in the order
/// plain_moller_obliged_rays adds them (each level includes the ones before).
enum class MollerObligation {
  kNone,           ///< plain_moller_rays with t: status 1/0, t
  kInvalidMiss,    ///< + a ray with a NaN/inf component or tnear > tfar misses
  kInvalidStatus,  ///< + and is reported as invalid (status −1)
  kId,             ///< + the primitive id (0 on a hit, −1 on a miss) and sub-index (−1) are written
  kSubnormalDirections,  ///< + direction components below 2^-126 read as zeros of their sign (semantics.md)
};
inline constexpr MollerObligation kMollerObligations[] = {MollerObligation::kNone, MollerObligation::kInvalidMiss,
                                                          MollerObligation::kInvalidStatus, MollerObligation::kId,
                                                          MollerObligation::kSubnormalDirections};

/// Many rays × one triangle: plain_moller_rays' loop with triangle.moller's obligations up to
/// `upto` in plain C++. t and status hold padded_size() entries, id and sub too from kId on (else
/// they may be nullptr). A bar for the cost of the contract: the formula stays the textbook one.
void plain_moller_obliged_rays(const RayBatch& rays, const Triangle& tri, MollerObligation upto, float* t,
                               std::int32_t* id, std::int32_t* sub, std::int32_t* status);

/// plain_moller_obliged_rays' loop computed in double from the float inputs (edges exact, one
/// division, t rounded to float once): the textbook bar for triangle.moller_double, with the same
/// promises up to `upto`. Same arrays as plain_moller_obliged_rays.
void plain_moller_double_obliged_rays(const RayBatch& rays, const Triangle& tri, MollerObligation upto, float* t,
                                      std::int32_t* id, std::int32_t* sub, std::int32_t* status);

/// Many rays × one quad: plain_moller_rays' test on both halves (v0, v1, v3) and (v2, v3, v1), the
/// closer kept (ties: half 0); u, v are the half's own barycentrics and ng its normal (this loop
/// does not map them to quad (u, v): it is a bar for speed, not an implementation of quad.h).
void plain_moller_quad_rays(const RayBatch& rays, const Quad& quad, const PlainTriangleOut& out);

/// Where plain_sphere_rays writes: status always (1/0 per padded lane); t and the unit normal
/// (p − c)/r when non-null (+∞ and 0 on a miss). ng: all three or none. The loop computes no
/// (u, v): longitude and polar angle need atan2/acos, which the auto-vectorizer does not give
/// without -ffast-math, so the closest-all rows of spheres compare a kernel that writes (u, v) with
/// a loop that does not (docs/performance.md).
struct PlainSphereOut {
  std::int32_t* status = nullptr;
  float* t = nullptr;
  float* ng[3] = {nullptr, nullptr, nullptr};
};

/// Many rays × one sphere: the textbook quadratic loop over every padded lane. Three compiled
/// loops: status only (out.t == nullptr), t and status, and t, status and normal (out.ng[0] set).
void plain_sphere_rays(const RayBatch& rays, const Sphere& sphere, const PlainSphereOut& out);

/// What sphere.naive promises beyond the textbook loop (closest with t and id), in the order
/// plain_sphere_obliged_rays adds them (each level includes the ones before).
enum class SphereObligation {
  kNone,                ///< plain_sphere_rays with t: status 1/0, t
  kInvalidMiss,         ///< + a ray with a NaN/inf component or tnear > tfar misses
  kInvalidStatus,       ///< + and is reported as invalid (status −1)
  kIdSub,               ///< + the id (0 / −1) and the root's sub-index (0 entering, 1 exiting, −1) written
  kFiniteCoefficients,  ///< + subnormal directions read as zeros; d·d < 2^-126 or a non-finite a, b, c', Δ misses
};
inline constexpr SphereObligation kSphereObligations[] = {SphereObligation::kNone, SphereObligation::kInvalidMiss,
                                                          SphereObligation::kInvalidStatus, SphereObligation::kIdSub,
                                                          SphereObligation::kFiniteCoefficients};

/// Many rays × one sphere: plain_sphere_rays' loop with sphere.naive's obligations up to `upto` in
/// plain C++. t and status hold padded_size() entries, id and sub too from kIdSub on (else they may
/// be nullptr). A bar for the cost of the contract: the formula stays the textbook one.
void plain_sphere_obliged_rays(const RayBatch& rays, const Sphere& sphere, SphereObligation upto, float* t,
                               std::int32_t* id, std::int32_t* sub, std::int32_t* status);

/// Many rays × one disk: the textbook ray–disk test (the plane's t = n·(c − o) / (n·d), then
/// |o + t·d − c|² ≤ r²), hit when n·d ≠ 0, the point is within the radius and t ∈ [tnear, tfar];
/// the unit normal n/|n| (computed once) when out.ng is set. Same three loops and output
/// convention as plain_sphere_rays (PlainSphereOut); no (u, v).
void plain_disk_rays(const RayBatch& rays, const Disk& disk, const PlainSphereOut& out);

/// Many rays × one plane: t = (offset − n·o) / (n·d), hit when n·d ≠ 0 and t ∈ [tnear, tfar];
/// the unit normal n/|n| when out.ng is set. As plain_disk_rays.
void plain_plane_rays(const RayBatch& rays, const Plane& plane, const PlainSphereOut& out);

/// Triangles in structure-of-arrays form, v[vertex][axis][m], padded to a multiple of kMaxWidth with
/// all-zero triangles (det = 0: every ray misses them).
struct TriangleArray {
  std::size_t count = 0;
  AlignedVector<float> v[3][3];

  TriangleArray() = default;
  explicit TriangleArray(const std::vector<Triangle>& tris) {
    count = tris.size();
    for (auto& vertex : v)
      for (auto& axis : vertex) axis.assign(padded_count(count), 0.0f);
    for (std::size_t i = 0; i < count; ++i)
      for (int a = 0; a < 3; ++a) {
        v[0][a][i] = tris[i].v0[a];
        v[1][a][i] = tris[i].v1[a];
        v[2][a][i] = tris[i].v2[a];
      }
  }
  std::size_t padded_size() const { return v[0][0].size(); }
};

/// One ray × M triangles with the output of the registry's triangle block kernels (dispatch.h
/// TriangleBlockFn): t[m] for every padded slot (t on a hit, 0 on a miss) and bit m of
/// hit_words[m / 32] set for each triangle hit; hit_words holds (padded_size() + 31) / 32 words.
void plain_moller_block(const Ray& ray, const TriangleArray& tris, float* t, std::uint32_t* hit_words);

/// Spheres in structure-of-arrays form (centre per axis, radius), padded to a multiple of
/// kMaxWidth with radius-0 spheres at +∞ (the loop's c' is NaN there: no hit).
struct SphereArray {
  std::size_t count = 0;
  AlignedVector<float> c[3], r;

  SphereArray() = default;
  explicit SphereArray(const std::vector<Sphere>& spheres) {
    count = spheres.size();
    for (auto& a : c) a.assign(padded_count(count), std::numeric_limits<float>::infinity());
    r.assign(padded_count(count), 0.0f);
    for (std::size_t i = 0; i < count; ++i) {
      for (int a = 0; a < 3; ++a) c[a][i] = spheres[i].center[a];
      r[i] = spheres[i].radius;
    }
  }
  std::size_t padded_size() const { return r.size(); }
};

/// One ray × M spheres with the output of the registry's sphere block kernels (dispatch.h
/// SphereBlockFn): t[m] for every padded slot (the nearer root in [tnear, tfar] on a hit, 0 on a
/// miss) and bit m of hit_words[m / 32] set for each sphere hit; the textbook quadratic of
/// plain_sphere_rays, one sphere per loop iteration.
void plain_sphere_block(const Ray& ray, const SphereArray& spheres, float* t, std::uint32_t* hit_words);

/// Streaming-bandwidth probe: reads the 8 SoA arrays of the batch and writes one float and one
/// int per lane, kBytesPerRay per lane in all, doing a trivial sum so that no load is elided.
/// `out_f` and `out_i` hold padded_size() entries, 64-byte aligned (AlignedVector). The stores are
/// non-temporal (no read of an output line before its write), like the kernels' on large batches.
void stream_probe(const RayBatch& rays, float* out_f, std::int32_t* out_i);

}  // namespace isect::perf
