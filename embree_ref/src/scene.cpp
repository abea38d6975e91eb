// EmbreeScene: the isect::Scene as Embree geometry (one geometry per primitive type: user geometry
// for boxes, OBBs, grid cells and for triangles and quads with a callback; Embree's native triangle
// and quad geometry otherwise; spheres always as native RTC_GEOMETRY_TYPE_SPHERE_POINT, disks as
// RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT, planes, cylinders, ellipsoids and general quadrics as user geometry), the bounds
// Embree builds its BVH from, and the check for primitives Embree would drop at commit.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

#include <glm/common.hpp>

#include "isect/reference.h"
#include "oracle_impl.h"

namespace isect::embree {
namespace {

// Outward rounding of an exact rational: the bounds must contain the solid, not approximate it.
float round_down(const mpq_class& q) {
  float f = ref::round_nearest(q);
  if (std::isfinite(f) && ref::exact(f) > q) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float round_up(const mpq_class& q) {
  float f = ref::round_nearest(q);
  if (std::isfinite(f) && ref::exact(f) < q) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

bool representable(float x) { return std::fabs(x) < kEmbreeMaxCoordinate; }  // false for NaN too
bool representable(const glm::vec3& v) { return representable(v.x) && representable(v.y) && representable(v.z); }

// Bounds handed to Embree are the exact bounds padded outward on every axis by
// kBoundsPadding·m + kBoundsPaddingAbs, m the largest coordinate magnitude of the exact bounds.
// Embree's BVH traversal skips a node when the ray lies in one of its planes with a zero direction
// component on that axis, and its packet paths (4/8/16, 1M) skip a node whose entry equals tfar
// (both frozen in tests/embree_ref_test.cpp); user geometry is traversed with the fast node test,
// RTC_SCENE_FLAG_ROBUST or not, whose t-intervals are off by a few ulps, so a ray through an edge
// or a box thin on two axes can fall between them (FuzzRegression.EmbreeFastNodeTestKeepsASegmentBox).
// Padding keeps every point of a primitive inside its node's planes by more than those errors
// (node_tests_keep says for which rays); the callbacks still decide on the exact primitive.
RTCBounds padded(float lx, float ly, float lz, float ux, float uy, float uz) {
  float m = 0.0f;
  for (float x : {lx, ly, lz, ux, uy, uz}) m = std::max(m, std::fabs(x));
  const float pad = m * kBoundsPadding + kBoundsPaddingAbs;
  return RTCBounds{lx - pad, ly - pad, lz - pad, 0.0f, ux + pad, uy + pad, uz + pad, 0.0f};
}
RTCBounds box_bounds(const Box& b) { return padded(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z); }
bool representable(const RTCBounds& r) {
  return representable(glm::vec3(r.lower_x, r.lower_y, r.lower_z)) &&
         representable(glm::vec3(r.upper_x, r.upper_y, r.upper_z));
}

RTCBounds vertex_bounds(std::initializer_list<glm::vec3> vs) {
  glm::vec3 lo = *vs.begin(), hi = *vs.begin();
  for (const glm::vec3& v : vs) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  return padded(lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
}
RTCBounds triangle_bounds(const Triangle& t) { return vertex_bounds({t.v0, t.v1, t.v2}); }
RTCBounds quad_bounds(const Quad& q) { return vertex_bounds({q.v0, q.v1, q.v2, q.v3}); }

// The axis-aligned bounds of { p : |a_i·(p − c)| ≤ h_i } exactly: with A the matrix of rows a_i,
// p = c + A⁻¹q for |q_i| ≤ h_i, so the half-extent on axis r is Σ_c |A⁻¹[r][c]|·h_c.
// False when A is singular (the set is an unbounded prism).
bool obb_bounds(const Obb& b, RTCBounds& out) {
  mpq_class m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = ref::exact(b.axes[i][j]);
  auto cof = [&](int r, int c) {
    const int r0 = (r + 1) % 3, r1 = (r + 2) % 3, c0 = (c + 1) % 3, c1 = (c + 2) % 3;
    return mpq_class(m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]);
  };
  const mpq_class det = m[0][0] * cof(0, 0) + m[0][1] * cof(0, 1) + m[0][2] * cof(0, 2);
  if (sgn(det) == 0) return false;
  float lo[3], hi[3];
  for (int r = 0; r < 3; ++r) {
    mpq_class ext = 0;
    for (int c = 0; c < 3; ++c) ext += abs(mpq_class(cof(c, r) / det)) * ref::exact(b.half[c]);
    const mpq_class center = ref::exact(b.center[r]);
    lo[r] = round_down(center - ext);
    hi[r] = round_up(center + ext);
  }
  out = padded(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  return true;
}

// A plane clipped to the cube |x| ≤ kPlaneExtent: flat (the exact coordinate rounded outward) on
// the axis of an axis-aligned normal, the whole cube otherwise. False when the flat coordinate is
// outside the cube.
bool plane_bounds(const Plane& p, RTCBounds& out) {
  const float e = kPlaneExtent;
  float lo[3] = {-e, -e, -e}, hi[3] = {e, e, e};
  int nonzero = 0, axis = 0;
  for (int a = 0; a < 3; ++a)
    if (p.normal[a] != 0.0f) {
      ++nonzero;
      axis = a;
    }
  if (nonzero == 1) {
    const mpq_class x = ref::exact(p.offset) / ref::exact(p.normal[axis]);
    lo[axis] = round_down(x);
    hi[axis] = round_up(x);
    if (!(lo[axis] >= -e && hi[axis] <= e)) return false;
  }
  out = padded(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  return true;
}

// A cylinder inside min(p0, p1) − r … max(p0, p1) + r, computed in double and rounded outward.
RTCBounds cylinder_bounds(const Cylinder& c) {
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double l = std::min<double>(c.p0[a], c.p1[a]) - c.radius, h = std::max<double>(c.p0[a], c.p1[a]) + c.radius;
    lo[a] = static_cast<float>(l);
    hi[a] = static_cast<float>(h);
    if (lo[a] > l) lo[a] = std::nextafter(lo[a], -kMaxFloat);
    if (hi[a] < h) hi[a] = std::nextafter(hi[a], kMaxFloat);
  }
  return padded(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
}

// A box around the ellipsoid: centre ± Σ_i (|axes[i][j]| + 1e-4)·radii[i] on axis j, in double and
// rounded outward. With axes orthonormal to 1e-5 (is_degenerate), the inverse of the axes matrix
// differs from its transpose by well under 1e-4 per entry, so the box holds every point
// c + axes⁻¹·diag(radii)·x, |x| = 1.
RTCBounds ellipsoid_box(const Ellipsoid& e) {
  float lo[3], hi[3];
  for (int j = 0; j < 3; ++j) {
    double ext = 0.0;
    for (int i = 0; i < 3; ++i) ext += (std::fabs(static_cast<double>(e.axes[i][j])) + 1e-4) * e.radii[i];
    const double c = e.center[j];
    lo[j] = std::nextafter(static_cast<float>(c - ext), -std::numeric_limits<float>::infinity());
    hi[j] = std::nextafter(static_cast<float>(c + ext), std::numeric_limits<float>::infinity());
  }
  return padded(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
}

// Bounds Embree ignores (lower > upper: RTC_GEOMETRY_TYPE_USER(3)), for primitives left out.
constexpr RTCBounds kEmptyBounds{1.0f, 1.0f, 1.0f, 0.0f, -1.0f, -1.0f, -1.0f, 0.0f};

void bounds_fn(const RTCBoundsFunctionArguments* args) {
  const auto* gd = static_cast<const GeomData*>(args->geometryUserPtr);
  const EmbreeScene::Impl& im = *gd->impl;
  const unsigned prim = args->primID;
  switch (gd->type) {
    case PrimitiveType::kBox:
      *args->bounds_o = im.skip[0][prim] ? kEmptyBounds : box_bounds(im.scene.boxes.items[prim]);
      return;
    case PrimitiveType::kObb:
      *args->bounds_o = im.skip[1][prim] ? kEmptyBounds : im.obb_bounds[prim];
      return;
    case PrimitiveType::kGrid: {
      const PrimitiveRef p = im.primitive(PrimitiveType::kGrid, prim);
      *args->bounds_o = box_bounds(p.cell);
      return;
    }
    case PrimitiveType::kTriangle:
      *args->bounds_o = im.skip[3][prim] ? kEmptyBounds : triangle_bounds(im.scene.triangles.items[prim]);
      return;
    case PrimitiveType::kQuad:
      *args->bounds_o = im.skip[4][prim] ? kEmptyBounds : quad_bounds(im.scene.quads.items[prim]);
      return;
    case PrimitiveType::kSphere:
    case PrimitiveType::kDisk: return;  // native geometry: Embree bounds the points itself
    case PrimitiveType::kPlane: *args->bounds_o = im.skip[7][prim] ? kEmptyBounds : im.plane_bounds[prim]; return;
    case PrimitiveType::kCylinder:
      *args->bounds_o = im.skip[8][prim] ? kEmptyBounds : im.cylinder_bounds[prim];
      return;
    case PrimitiveType::kEllipsoid:
      *args->bounds_o = im.skip[9][prim] ? kEmptyBounds : im.ellipsoid_bounds[prim];
      return;
    case PrimitiveType::kCone: *args->bounds_o = im.skip[10][prim] ? kEmptyBounds : im.cone_bounds[prim]; return;
    case PrimitiveType::kQuadric: {
      const Quadric& q = im.scene.quadrics.items[prim];
      *args->bounds_o = im.skip[11][prim] ? kEmptyBounds : padded(q.lo.x, q.lo.y, q.lo.z, q.hi.x, q.hi.y, q.hi.z);
      return;
    }
  }
}

// Native geometry reads vertices from buffers; a primitive left out gets NaN vertices, which Embree
// drops at commit (rtcCommitScene(3)), so primID stays the index in the scene's array.
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
void put_vertex(float* vb, std::size_t k, const glm::vec3& v) {
  vb[3 * k + 0] = v.x;
  vb[3 * k + 1] = v.y;
  vb[3 * k + 2] = v.z;
}

std::int32_t sub_of(const std::vector<std::int32_t>& subs, std::size_t i) {
  return i < subs.size() ? subs[i] : -1;
}

int type_index(PrimitiveType t) { return static_cast<int>(t); }

}  // namespace

bool user_bounds(const isect::Scene& scene, PrimitiveType type, std::size_t index, RTCBounds& out) {
  bool ok = true;
  switch (type) {
    case PrimitiveType::kBox: out = box_bounds(scene.boxes.items.at(index)); break;
    case PrimitiveType::kObb: ok = obb_bounds(scene.obbs.items.at(index), out); break;
    case PrimitiveType::kPlane: ok = plane_bounds(scene.planes.items.at(index), out); break;
    case PrimitiveType::kCylinder: out = cylinder_bounds(scene.cylinders.items.at(index)); break;
    case PrimitiveType::kEllipsoid: out = ellipsoid_box(scene.ellipsoids.items.at(index)); break;
    case PrimitiveType::kCone: {
      const Cone& co = scene.cones.items.at(index);
      out = cylinder_bounds(Cylinder{co.p0, co.p1, std::max(co.r0, co.r1), co.caps});
      break;
    }
    case PrimitiveType::kQuadric: {
      const Quadric& q = scene.quadrics.items.at(index);
      out = padded(q.lo.x, q.lo.y, q.lo.z, q.hi.x, q.hi.y, q.hi.z);
      break;
    }
    default: return false;  // grids (one primitive per cell) and native geometry
  }
  return ok && representable(out);
}

bool node_tests_keep(const isect::Scene& scene, PrimitiveType type, std::size_t index, const Ray& r, float t) {
  RTCBounds b;
  if (!user_bounds(scene, type, index, b)) return false;
  const float lo[3] = {b.lower_x, b.lower_y, b.lower_z}, hi[3] = {b.upper_x, b.upper_y, b.upper_z};
  // The padding, recovered from the padded bounds: their largest magnitude is m + pad with
  // pad = kBoundsPadding·m + kBoundsPaddingAbs (less a margin for the rounding of lo − pad, hi + pad).
  double m_padded = 0.0;
  for (int a = 0; a < 3; ++a) m_padded = std::max({m_padded, std::fabs(double{lo[a]}), std::fabs(double{hi[a]})});
  const double rel = kBoundsPadding, abs_pad = kBoundsPaddingAbs;
  const double pad = (rel * (m_padded - abs_pad) / (1.0 + rel) + abs_pad) * (1.0 - 0x1p-10);
  for (int a = 0; a < 3; ++a) {
    if (!(std::isfinite(r.org[a]) && std::isfinite(r.dir[a]) && std::isfinite(t))) return false;
    const double plane = std::max(std::fabs(double{lo[a]}), std::fabs(double{hi[a]}));
    double need = kNodeTestError * (plane + std::fabs(double{r.org[a]}));
    if (std::fabs(r.dir[a]) < kEmbreeMinDirection) need += std::fabs(double{t}) * 2.0 * kEmbreeMinDirection;
    if (!(pad >= need)) return false;
  }
  return true;
}

Box grid_cell_box(const Grid& g, std::int64_t cell) {
  const std::int64_t nx = g.cells.x, ny = g.cells.y;
  const int c[3] = {static_cast<int>(cell % nx), static_cast<int>((cell / nx) % ny), static_cast<int>(cell / (nx * ny))};
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = grid_boundary(g, a, c[a]);
    b.hi[a] = grid_boundary(g, a, c[a] + 1);
  }
  return b;
}

PrimitiveRef EmbreeScene::Impl::primitive(PrimitiveType type, unsigned prim) const {
  PrimitiveRef p;
  switch (type) {
    case PrimitiveType::kBox:
      p.ptr = &scene.boxes.items[prim];
      p.id = scene.boxes.ids[prim];
      p.skip = skip[0][prim] != 0;
      break;
    case PrimitiveType::kObb:
      p.ptr = &scene.obbs.items[prim];
      p.id = scene.obbs.ids[prim];
      p.skip = skip[1][prim] != 0;
      break;
    case PrimitiveType::kGrid: {
      // cell_offset[g] is the first primID of grid g; skipped grids own no primIDs.
      const auto it = std::upper_bound(cell_offset.begin(), cell_offset.end(), static_cast<std::int64_t>(prim));
      const std::size_t g = static_cast<std::size_t>(it - cell_offset.begin()) - 1;
      const std::int64_t cell = static_cast<std::int64_t>(prim) - cell_offset[g];
      p.cell = grid_cell_box(scene.grids.items[g], cell);
      p.ptr = &p.cell;
      p.id = scene.grids.ids[g];
      p.sub = static_cast<std::int32_t>(cell);
      p.skip = false;
      break;
    }
    case PrimitiveType::kTriangle:
      p.ptr = &scene.triangles.items[prim];
      p.id = scene.triangles.ids[prim];
      p.sub = sub_of(scene.triangles.subs, prim);
      p.skip = skip[3][prim] != 0;
      break;
    case PrimitiveType::kQuad:
      p.ptr = &scene.quads.items[prim];
      p.id = scene.quads.ids[prim];
      p.sub = sub_of(scene.quads.subs, prim);
      p.skip = skip[4][prim] != 0;
      break;
    case PrimitiveType::kSphere:
      // sub is the root (0 entering, 1 exiting), decided per hit by the native filter.
      p.ptr = &scene.spheres.items[prim];
      p.id = scene.spheres.ids[prim];
      p.skip = skip[5][prim] != 0;
      break;
    case PrimitiveType::kDisk:
      p.ptr = &scene.disks.items[prim];
      p.id = scene.disks.ids[prim];
      p.sub = 0;
      p.skip = skip[6][prim] != 0;
      break;
    case PrimitiveType::kPlane:
      p.ptr = &scene.planes.items[prim];
      p.id = scene.planes.ids[prim];
      p.sub = 0;
      p.skip = skip[7][prim] != 0;
      break;
    case PrimitiveType::kCylinder:
      p.ptr = &scene.cylinders.items[prim];
      p.id = scene.cylinders.ids[prim];
      p.sub = -1;  // the callback names the piece (UserHit::sub)
      p.skip = skip[8][prim] != 0;
      break;
    case PrimitiveType::kEllipsoid:
      // sub is the root (0 entering, 1 exiting), reported by the callback per hit.
      p.ptr = &scene.ellipsoids.items[prim];
      p.id = scene.ellipsoids.ids[prim];
      p.skip = skip[9][prim] != 0;
      break;
    case PrimitiveType::kCone:
      p.ptr = &scene.cones.items[prim];
      p.id = scene.cones.ids[prim];
      p.sub = -1;  // the callback names the piece (UserHit::sub)
      p.skip = skip[10][prim] != 0;
      break;
    case PrimitiveType::kQuadric:
      // sub is the root (0 the smaller, 1 the larger), reported by the callback per hit.
      p.ptr = &scene.quadrics.items[prim];
      p.id = scene.quadrics.ids[prim];
      p.skip = skip[11][prim] != 0;
      break;
  }
  return p;
}

bool EmbreeScene::Impl::type_of(unsigned geom, PrimitiveType& type) const {
  for (int t = 0; t < kTypeCount; ++t)
    if (geom_ids[t] == geom && geom != RTC_INVALID_GEOMETRY_ID) {
      type = static_cast<PrimitiveType>(t);
      return true;
    }
  return false;
}

EmbreeScene::Impl::Impl(const Device& device, const isect::Scene& s, const CallbackTable& cb, BuildOptions opt)
    : scene(s), callbacks(cb), options(opt),
      rtc(device, opt.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE, opt.quality) {
  geom_ids.fill(RTC_INVALID_GEOMETRY_ID);
  auto leave_out = [&](PrimitiveType t, std::size_t i, std::int32_t id, std::string why) {
    unrepresentable.push_back(Unrepresentable{t, static_cast<std::int32_t>(i), id, std::move(why)});
  };

  // Degenerate primitives are missed by every ray in the library too, so they are left out
  // without being listed; the list is only for what Embree cannot express.
  skip[0].assign(scene.boxes.size(), 0);
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    const Box& b = scene.boxes.items[i];
    if (is_degenerate(b)) {
      skip[0][i] = 1;
    } else if (!representable(box_bounds(b))) {
      skip[0][i] = 1;
      leave_out(PrimitiveType::kBox, i, scene.boxes.ids[i], "bounds exceed Embree's 1.844e18 range");
    }
  }
  skip[1].assign(scene.obbs.size(), 0);
  obb_bounds.assign(scene.obbs.size(), kEmptyBounds);
  for (std::size_t i = 0; i < scene.obbs.size(); ++i) {
    const Obb& b = scene.obbs.items[i];
    if (is_degenerate(b)) {
      skip[1][i] = 1;
    } else if (!isect::embree::obb_bounds(b, obb_bounds[i])) {
      skip[1][i] = 1;
      leave_out(PrimitiveType::kObb, i, scene.obbs.ids[i], "axes are linearly dependent: the OBB is unbounded");
    } else {
      if (!representable(obb_bounds[i])) {
        skip[1][i] = 1;
        leave_out(PrimitiveType::kObb, i, scene.obbs.ids[i], "bounds exceed Embree's 1.844e18 range");
      }
    }
  }
  skip[2].assign(scene.grids.size(), 0);
  cell_offset.assign(1, 0);
  for (std::size_t i = 0; i < scene.grids.size(); ++i) {
    const Grid& g = scene.grids.items[i];
    const std::int64_t cells = is_degenerate(g) ? 0
                                                : std::int64_t{g.cells.x} * std::int64_t{g.cells.y} * g.cells.z;
    if (is_degenerate(g)) {
      skip[2][i] = 1;
    } else if (!representable(box_bounds(Box{g.lo, g.hi}))) {
      skip[2][i] = 1;
      leave_out(PrimitiveType::kGrid, i, scene.grids.ids[i], "bounds exceed Embree's 1.844e18 range");
    } else if (cells > kMaxGridCells || cell_offset.back() + cells > std::int64_t{1} << 31) {
      skip[2][i] = 1;
      leave_out(PrimitiveType::kGrid, i, scene.grids.ids[i],
                std::to_string(cells) + " cells: more than the oracle turns into primitives (2^24 per grid, 2^31 in all)");
    }
    cell_offset.push_back(cell_offset.back() + (skip[2][i] ? 0 : cells));
  }
  // Native geometry: Embree checks each vertex coordinate against its range; user geometry: the
  // padded bounds, like the boxes.
  const bool native_triangles = native(PrimitiveType::kTriangle), native_quads = native(PrimitiveType::kQuad);
  const char* const kVertexRange = "a vertex coordinate exceeds Embree's 1.844e18 range";
  const char* const kBoundsRange = "bounds exceed Embree's 1.844e18 range";
  skip[3].assign(scene.triangles.size(), 0);
  for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles.items[i];
    if (is_degenerate(t)) {
      skip[3][i] = 1;
    } else if (native_triangles ? !(representable(t.v0) && representable(t.v1) && representable(t.v2))
                                : !representable(triangle_bounds(t))) {
      skip[3][i] = 1;
      leave_out(PrimitiveType::kTriangle, i, scene.triangles.ids[i], native_triangles ? kVertexRange : kBoundsRange);
    }
  }
  // A quad with one collinear half is traced as its other half alone (a triangle of its own
  // geometry): Embree's quad test would decide the collinear half with its own float arithmetic,
  // while the library misses it by definition (primitives.h).
  skip[4].assign(scene.quads.size(), 0);
  std::vector<std::uint8_t> as_half(scene.quads.size(), 0);
  for (std::size_t i = 0; i < scene.quads.size(); ++i) {
    const Quad& q = scene.quads.items[i];
    if (is_degenerate(q)) {
      skip[4][i] = 1;
    } else if (native_quads ? !(representable(q.v0) && representable(q.v1) && representable(q.v2) && representable(q.v3))
                            : !representable(quad_bounds(q))) {
      skip[4][i] = 1;
      leave_out(PrimitiveType::kQuad, i, scene.quads.ids[i], native_quads ? kVertexRange : kBoundsRange);
    } else if (native_quads && (is_collinear(quad_half(q, 0)) || is_collinear(quad_half(q, 1)))) {
      as_half[i] = 1;
      quad_halves.push_back(QuadHalf{static_cast<std::uint32_t>(i), is_collinear(quad_half(q, 0)) ? 1 : 0});
    }
  }
  // Spheres: Embree checks the point and the radius against its range; its bounds are centre ± radius.
  skip[5].assign(scene.spheres.size(), 0);
  for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& sp = scene.spheres.items[i];
    if (is_degenerate(sp)) {
      skip[5][i] = 1;
    } else if (!representable(sp.center) || !representable(sp.radius) ||
               !representable(glm::vec3(std::fabs(sp.center.x) + sp.radius, std::fabs(sp.center.y) + sp.radius,
                                        std::fabs(sp.center.z) + sp.radius))) {
      skip[5][i] = 1;
      leave_out(PrimitiveType::kSphere, i, scene.spheres.ids[i], "centre ± radius exceeds Embree's 1.844e18 range");
    }
  }
  // Disks: as spheres (Embree bounds a point-disc by centre ± radius), and a finite normal.
  skip[6].assign(scene.disks.size(), 0);
  for (std::size_t i = 0; i < scene.disks.size(); ++i) {
    const Disk& dk = scene.disks.items[i];
    if (is_degenerate(dk)) {
      skip[6][i] = 1;
    } else if (!representable(dk.center) || !representable(dk.radius) ||
               !representable(glm::vec3(std::fabs(dk.center.x) + dk.radius, std::fabs(dk.center.y) + dk.radius,
                                        std::fabs(dk.center.z) + dk.radius))) {
      skip[6][i] = 1;
      leave_out(PrimitiveType::kDisk, i, scene.disks.ids[i], "centre ± radius exceeds Embree's 1.844e18 range");
    }
  }
  skip[7].assign(scene.planes.size(), 0);
  plane_bounds.assign(scene.planes.size(), kEmptyBounds);
  for (std::size_t i = 0; i < scene.planes.size(); ++i) {
    const Plane& pl = scene.planes.items[i];
    if (is_degenerate(pl)) {
      skip[7][i] = 1;
    } else if (!isect::embree::plane_bounds(pl, plane_bounds[i])) {
      skip[7][i] = 1;
      leave_out(PrimitiveType::kPlane, i, scene.planes.ids[i], "axis-aligned plane beyond Embree's 1.844e18 range");
    }
  }
  skip[8].assign(scene.cylinders.size(), 0);
  cylinder_bounds.assign(scene.cylinders.size(), kEmptyBounds);
  for (std::size_t i = 0; i < scene.cylinders.size(); ++i) {
    const Cylinder& cy = scene.cylinders.items[i];
    if (is_degenerate(cy)) {
      skip[8][i] = 1;
      continue;
    }
    cylinder_bounds[i] = isect::embree::cylinder_bounds(cy);
    if (!representable(cylinder_bounds[i])) {
      skip[8][i] = 1;
      leave_out(PrimitiveType::kCylinder, i, scene.cylinders.ids[i], "p0, p1 ± radius exceed Embree's 1.844e18 range");
    }
  }
  skip[9].assign(scene.ellipsoids.size(), 0);
  ellipsoid_bounds.assign(scene.ellipsoids.size(), kEmptyBounds);
  for (std::size_t i = 0; i < scene.ellipsoids.size(); ++i) {
    const Ellipsoid& el = scene.ellipsoids.items[i];
    if (is_degenerate(el)) {
      skip[9][i] = 1;
      continue;
    }
    ellipsoid_bounds[i] = ellipsoid_box(el);
    if (!representable(ellipsoid_bounds[i])) {
      skip[9][i] = 1;
      leave_out(PrimitiveType::kEllipsoid, i, scene.ellipsoids.ids[i], "bounds exceed Embree's 1.844e18 range");
    }
  }
  skip[10].assign(scene.cones.size(), 0);
  cone_bounds.assign(scene.cones.size(), kEmptyBounds);
  for (std::size_t i = 0; i < scene.cones.size(); ++i) {
    const Cone& co = scene.cones.items[i];
    if (is_degenerate(co)) {
      skip[10][i] = 1;
      continue;
    }
    cone_bounds[i] = isect::embree::cylinder_bounds(Cylinder{co.p0, co.p1, std::max(co.r0, co.r1), co.caps});
    if (!representable(cone_bounds[i])) {
      skip[10][i] = 1;
      leave_out(PrimitiveType::kCone, i, scene.cones.ids[i], "p0, p1 ± radius exceed Embree's 1.844e18 range");
    }
  }
  // General quadrics: user geometry bounded by their clip box (padded).
  skip[11].assign(scene.quadrics.size(), 0);
  for (std::size_t i = 0; i < scene.quadrics.size(); ++i) {
    const Quadric& q = scene.quadrics.items[i];
    if (is_degenerate(q)) {
      skip[11][i] = 1;
      continue;
    }
    if (!representable(padded(q.lo.x, q.lo.y, q.lo.z, q.hi.x, q.hi.y, q.hi.z))) {
      skip[11][i] = 1;
      leave_out(PrimitiveType::kQuadric, i, scene.quadrics.ids[i], "clip box exceeds Embree's 1.844e18 range");
    }
  }
  std::sort(unrepresentable.begin(), unrepresentable.end(),
            [](const Unrepresentable& a, const Unrepresentable& b) { return a.id < b.id; });

  const std::size_t counts[kTypeCount] = {scene.boxes.size(), scene.obbs.size(),
                                         static_cast<std::size_t>(cell_offset.back()), scene.triangles.size(),
                                         scene.quads.size(), scene.spheres.size(), scene.disks.size(),
                                         scene.planes.size(), scene.cylinders.size(), scene.ellipsoids.size(),
                                         scene.cones.size(), scene.quadrics.size()};
  for (int t = 0; t < kTypeCount; ++t) {
    const auto type = static_cast<PrimitiveType>(t);
    geom_data[t] = GeomData{this, type};
    if (counts[t] == 0) continue;
    if (type == PrimitiveType::kSphere) {
      geom_ids[t] = add_spheres(device);
      continue;
    }
    if (type == PrimitiveType::kDisk) {
      geom_ids[t] = add_disks(device);
      continue;
    }
    if (native(type)) {
      const bool quads = type == PrimitiveType::kQuad;
      geom_ids[t] = add_native(device, quads ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE, counts[t],
                               quads ? 4 : 3, &geom_data[t], [&](std::size_t i, float* vb) {
                                 if (quads) {
                                   const Quad& q = scene.quads.items[i];
                                   const bool out = skip[4][i] || as_half[i];
                                   put_vertex(vb, 0, out ? glm::vec3(kNaN) : q.v0);
                                   put_vertex(vb, 1, out ? glm::vec3(kNaN) : q.v1);
                                   put_vertex(vb, 2, out ? glm::vec3(kNaN) : q.v2);
                                   put_vertex(vb, 3, out ? glm::vec3(kNaN) : q.v3);
                                 } else {
                                   const Triangle& tr = scene.triangles.items[i];
                                   const bool out = skip[3][i];
                                   put_vertex(vb, 0, out ? glm::vec3(kNaN) : tr.v0);
                                   put_vertex(vb, 1, out ? glm::vec3(kNaN) : tr.v1);
                                   put_vertex(vb, 2, out ? glm::vec3(kNaN) : tr.v2);
                                 }
                               });
      continue;
    }
    Geometry geom(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geom.get(), static_cast<unsigned>(counts[t]));
    rtcSetGeometryUserData(geom.get(), &geom_data[t]);
    rtcSetGeometryBoundsFunction(geom.get(), bounds_fn, nullptr);
    rtcSetGeometryIntersectFunction(geom.get(), intersect_fn);
    rtcSetGeometryOccludedFunction(geom.get(), occluded_fn);
    rtcSetGeometryIntersectFilterFunction(geom.get(), record_filter_fn);
    geom.check("rtcSetGeometry*");
    geom.commit();
    geom_ids[t] = geom.attach(rtc);
    geometries.push_back(std::move(geom));
  }
  quad_half_data = GeomData{this, PrimitiveType::kQuad, true};
  if (!quad_halves.empty())
    quad_half_geom = add_native(device, RTC_GEOMETRY_TYPE_TRIANGLE, quad_halves.size(), 3, &quad_half_data,
                                [&](std::size_t i, float* vb) {
                                  const Triangle h = quad_half(scene.quads.items[quad_halves[i].quad], quad_halves[i].half);
                                  put_vertex(vb, 0, h.v0);
                                  put_vertex(vb, 1, h.v1);
                                  put_vertex(vb, 2, h.v2);
                                });
  rtc.commit();
}

unsigned EmbreeScene::Impl::add_native(const Device& device, RTCGeometryType type, std::size_t count, unsigned corners,
                                       GeomData* data, const std::function<void(std::size_t, float*)>& fill) {
  if (count * corners > std::numeric_limits<unsigned>::max())
    throw std::length_error("embree oracle: " + std::to_string(count) + " primitives exceed Embree's 32-bit indices");
  Geometry geom(device, type);
  // One vertex per corner of each primitive (no sharing): primitive i reads vertices corners·i + k.
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), count * corners));
  geom.check("rtcSetNewGeometryBuffer(vertex)");
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_INDEX, 0,
                                                            corners == 4 ? RTC_FORMAT_UINT4 : RTC_FORMAT_UINT3,
                                                            corners * sizeof(unsigned), count));
  geom.check("rtcSetNewGeometryBuffer(index)");
  for (std::size_t i = 0; i < count; ++i) {
    fill(i, vb + 3 * corners * i);
    for (unsigned k = 0; k < corners; ++k) ib[corners * i + k] = static_cast<unsigned>(corners * i + k);
  }
  rtcSetGeometryUserData(geom.get(), data);
  rtcSetGeometryIntersectFilterFunction(geom.get(), native_filter_fn);
  rtcSetGeometryOccludedFilterFunction(geom.get(), native_occluded_filter_fn);
  geom.check("rtcSetGeometry*");
  geom.commit();
  const unsigned id = geom.attach(rtc);
  geometries.push_back(std::move(geom));
  return id;
}

unsigned EmbreeScene::Impl::add_spheres(const Device& device) {
  const std::size_t count = scene.spheres.size();
  if (count > std::numeric_limits<unsigned>::max())
    throw std::length_error("embree oracle: " + std::to_string(count) + " spheres exceed Embree's 32-bit indices");
  Geometry geom(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                         4 * sizeof(float), count));
  geom.check("rtcSetNewGeometryBuffer(vertex)");
  for (std::size_t i = 0; i < count; ++i) {
    const Sphere& sp = scene.spheres.items[i];
    const bool out = skip[5][i] != 0;
    vb[4 * i + 0] = out ? kNaN : sp.center.x;
    vb[4 * i + 1] = out ? kNaN : sp.center.y;
    vb[4 * i + 2] = out ? kNaN : sp.center.z;
    vb[4 * i + 3] = out ? kNaN : sp.radius;
  }
  rtcSetGeometryUserData(geom.get(), &geom_data[type_index(PrimitiveType::kSphere)]);
  rtcSetGeometryIntersectFilterFunction(geom.get(), native_filter_fn);
  rtcSetGeometryOccludedFilterFunction(geom.get(), native_occluded_filter_fn);
  geom.check("rtcSetGeometry*");
  geom.commit();
  const unsigned id = geom.attach(rtc);
  geometries.push_back(std::move(geom));
  return id;
}

unsigned EmbreeScene::Impl::add_disks(const Device& device) {
  const std::size_t count = scene.disks.size();
  if (count > std::numeric_limits<unsigned>::max())
    throw std::length_error("embree oracle: " + std::to_string(count) + " disks exceed Embree's 32-bit indices");
  Geometry geom(device, RTC_GEOMETRY_TYPE_ORIENTED_DISC_POINT);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                         4 * sizeof(float), count));
  geom.check("rtcSetNewGeometryBuffer(vertex)");
  auto* nb = static_cast<float*>(rtcSetNewGeometryBuffer(geom.get(), RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), count));
  geom.check("rtcSetNewGeometryBuffer(normal)");
  for (std::size_t i = 0; i < count; ++i) {
    const Disk& dk = scene.disks.items[i];
    const bool out = skip[6][i] != 0;
    vb[4 * i + 0] = out ? kNaN : dk.center.x;
    vb[4 * i + 1] = out ? kNaN : dk.center.y;
    vb[4 * i + 2] = out ? kNaN : dk.center.z;
    vb[4 * i + 3] = out ? kNaN : dk.radius;
    put_vertex(nb, i, out ? glm::vec3(0.0f, 0.0f, 1.0f) : dk.normal);
  }
  rtcSetGeometryUserData(geom.get(), &geom_data[type_index(PrimitiveType::kDisk)]);
  rtcSetGeometryIntersectFilterFunction(geom.get(), native_filter_fn);
  rtcSetGeometryOccludedFilterFunction(geom.get(), native_occluded_filter_fn);
  geom.check("rtcSetGeometry*");
  geom.commit();
  const unsigned id = geom.attach(rtc);
  geometries.push_back(std::move(geom));
  return id;
}

EmbreeScene::EmbreeScene(const Device& device, const isect::Scene& scene, const CallbackTable& callbacks,
                         BuildOptions options)
    : impl_(std::make_unique<Impl>(device, scene, callbacks, options)) {}
EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

const std::vector<Unrepresentable>& EmbreeScene::unrepresentable() const { return impl_->unrepresentable; }
unsigned EmbreeScene::geom_id(PrimitiveType type) const { return impl_->geom_ids[type_index(type)]; }
unsigned EmbreeScene::quad_half_geom_id() const { return impl_->quad_half_geom; }
bool EmbreeScene::is_native(PrimitiveType type) const { return impl_->native(type); }
const isect::Scene& EmbreeScene::scene() const { return impl_->scene; }
const CallbackTable& EmbreeScene::callbacks() const { return impl_->callbacks; }
const BuildOptions& EmbreeScene::options() const { return impl_->options; }
RTCScene EmbreeScene::handle() const { return impl_->rtc.get(); }

}  // namespace isect::embree
