// EmbreeScene: the isect::Scene as Embree user geometry (one geometry per primitive type), the
// bounds Embree builds its BVH from, and the check for primitives Embree would drop at commit.
#include <algorithm>
#include <cmath>
#include <limits>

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

// Bounds handed to Embree are the exact bounds padded outward by kBoundsPadding·|x| + kBoundsPaddingAbs.
// Embree's BVH traversal, even with RTC_SCENE_FLAG_ROBUST, skips a node when the ray lies in one of
// its planes with a zero direction component on that axis, and its packet paths (4/8/16, 1M) skip
// a node whose entry equals tfar (both frozen in tests/embree_ref_test.cpp). With padding, no point
// of a primitive lies on a node plane, so neither case can skip a primitive the segment touches;
// the callbacks still decide on the exact primitive.
float pad_down(float x) { return x - (std::fabs(x) * kBoundsPadding + kBoundsPaddingAbs); }
float pad_up(float x) { return x + (std::fabs(x) * kBoundsPadding + kBoundsPaddingAbs); }

RTCBounds padded(float lx, float ly, float lz, float ux, float uy, float uz) {
  return RTCBounds{pad_down(lx), pad_down(ly), pad_down(lz), 0.0f, pad_up(ux), pad_up(uy), pad_up(uz), 0.0f};
}
RTCBounds box_bounds(const Box& b) { return padded(b.lo.x, b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z); }
bool representable(const RTCBounds& r) {
  return representable(glm::vec3(r.lower_x, r.lower_y, r.lower_z)) &&
         representable(glm::vec3(r.upper_x, r.upper_y, r.upper_z));
}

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
  }
}

int type_index(PrimitiveType t) { return static_cast<int>(t); }

}  // namespace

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
  }
  return p;
}

bool EmbreeScene::Impl::type_of(unsigned geom, PrimitiveType& type) const {
  for (int t = 0; t < 3; ++t)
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
  std::sort(unrepresentable.begin(), unrepresentable.end(),
            [](const Unrepresentable& a, const Unrepresentable& b) { return a.id < b.id; });

  const std::size_t counts[3] = {scene.boxes.size(), scene.obbs.size(),
                                 static_cast<std::size_t>(cell_offset.back())};
  for (int t = 0; t < 3; ++t) {
    geom_data[t] = GeomData{this, static_cast<PrimitiveType>(t)};
    if (counts[t] == 0) continue;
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
  rtc.commit();
}

EmbreeScene::EmbreeScene(const Device& device, const isect::Scene& scene, const CallbackTable& callbacks,
                         BuildOptions options)
    : impl_(std::make_unique<Impl>(device, scene, callbacks, options)) {}
EmbreeScene::~EmbreeScene() = default;
EmbreeScene::EmbreeScene(EmbreeScene&&) noexcept = default;
EmbreeScene& EmbreeScene::operator=(EmbreeScene&&) noexcept = default;

const std::vector<Unrepresentable>& EmbreeScene::unrepresentable() const { return impl_->unrepresentable; }
unsigned EmbreeScene::geom_id(PrimitiveType type) const { return impl_->geom_ids[type_index(type)]; }
const isect::Scene& EmbreeScene::scene() const { return impl_->scene; }
const CallbackTable& EmbreeScene::callbacks() const { return impl_->callbacks; }
const BuildOptions& EmbreeScene::options() const { return impl_->options; }
RTCScene EmbreeScene::handle() const { return impl_->rtc.get(); }

}  // namespace isect::embree
