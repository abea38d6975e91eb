// fuzz_make_seeds OUTDIR — writes seed inputs for every fuzz target into OUTDIR/<target>/:
//  * fuzz_box, fuzz_triangle: cases of every ray distribution (raygen.h, raygen_triangle.h; seed 1,
//    a few blocks each, single primitives and mixed scenes) and the frozen regression cases of
//    tests/box_kernels_test.cpp and tests/triangle_kernels_test.cpp, in the layout of
//    family_check.h (encode_case);
//  * fuzz_watertight: every mesh kind with both ray modes;
//  * the parsers: small valid files of every feature the format comments list, plus a few
//    near-misses that must give an InputError.
// scripts/fuzz-long.sh --seeds runs it; the committed corpus (fuzz/corpus/) is these seeds merged
// and minimized with libFuzzer's -merge=1 together with what campaigns found.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "family_check.h"
#include "fuzz_input.h"
#include "isect/raygen.h"
#include "isect/raygen_cone.h"
#include "isect/raygen_cylinder.h"
#include "isect/raygen_planar.h"
#include "isect/raygen_ellipsoid.h"
#include "isect/raygen_quadric.h"
#include "isect/raygen_sphere.h"
#include "isect/raygen_triangle.h"

namespace {

using namespace isect;
using fuzz::AnyPrimitive;
using fuzz::Family;
using fuzz::FamilyCase;

std::filesystem::path g_out;

void write(const std::string& target, const std::string& name, const std::string& bytes) {
  const std::filesystem::path dir = g_out / target;
  std::filesystem::create_directories(dir);
  std::ofstream f(dir / name, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::fprintf(stderr, "fuzz_make_seeds: cannot write %s\n", (dir / name).string().c_str());
    std::exit(1);
  }
}

void write_case(Family fam, const std::string& name, const Ray& r, std::vector<AnyPrimitive> prims, Fields extra = kFieldT) {
  FamilyCase c;
  c.ray = r;
  c.prims = std::move(prims);
  c.extra_fields = extra;
  write(fam == Family::kBox ? "fuzz_box" : fam == Family::kTriangle ? "fuzz_triangle" : "fuzz_quadric", name,
        fuzz::encode_case(fam, c));
}

constexpr std::uint64_t kSeed = 1;
constexpr int kBlocksPerDist = 1;

void box_seeds() {
  for (gen::Dist d : gen::kAllDists) {
    const std::string dn(gen::dist_name(d));
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 3;
      const Box box = gen::box_for(d, kSeed, b);
      const Obb obb = gen::obb_for(d, kSeed, b);
      Grid grid = gen::grid_for(d, kSeed, b);
      write_case(Family::kBox, "box-" + dn + "-" + std::to_string(b), gen::box_ray(d, kSeed, i, box), {box});
      write_case(Family::kBox, "obb-" + dn + "-" + std::to_string(b), gen::obb_ray(d, kSeed, i, obb), {obb}, kFieldNormal);
      write_case(Family::kBox, "grid-" + dn + "-" + std::to_string(b), gen::grid_ray(d, kSeed, i, grid), {grid}, kFieldId);
    }
    // Mixed: the box's ray against the box, an OBB around the same box and a grid over it.
    const Box box = gen::box_for(d, kSeed, 7);
    const glm::vec3 c = (box.lo + box.hi) * 0.5f, h = (box.hi - box.lo) * 0.5f;
    write_case(Family::kBox, "mixed-" + dn, gen::box_ray(d, kSeed, 7 * gen::kRaysPerPrimitive, box),
               {box, Obb{c, h, glm::mat3(1.0f)}, Grid{box.lo, box.hi, {2, 3, 4}}}, kFieldT | kFieldUV);
  }
  // Frozen cases of tests/box_kernels_test.cpp (BoxSlabRobust.TouchingCasesAreHits,
  // ObbSlabRobust.ParallelRayOutsideASlabMisses, ObbSlabRobust.UnderflowingTransformStillHits).
  const Box unit{{-1, -1, -1}, {1, 1, 1}};
  const std::pair<Ray, Box> touching[] = {
      {Ray{{-1, 0.25f, 5}, {0, 0, -1}, 0, kMaxFloat}, unit},
      {Ray{{1, 1, 5}, {0, 0, -1}, 0, kMaxFloat}, unit},
      {Ray{{2, 2, 2}, {-1, -1, -1}, 0, kMaxFloat}, Box{{0, 0, 0}, {1, 1, 1}}},
      {Ray{{0, 0, 0}, {1, 0, 0}, 0.5f, 0.5f}, unit},
      {Ray{{-1, 0x1p-3f, 0}, {1, 0, 0}, 0, kMaxFloat}, Box{{0, 0x1p-3f, 0}, {0, 0x1p-3f, 0}}},
      {Ray{{-1, 0, 9}, {0x1p-130f, 0, -1}, 0, kMaxFloat}, unit},
      {Ray{{-0x1.8p+20f, 1, 0}, {1, 0, 0}, 0, kMaxFloat}, unit},
      {Ray{{0, 0, 0}, {1, 0, 0}, 0, kMaxFloat}, Box{{0x1p-140f, 0, 0}, {0x1p-139f, 0, 0}}},
  };
  int k = 0;
  for (const auto& [r, b] : touching) write_case(Family::kBox, "frozen-touching-" + std::to_string(k++), r, {b});
  const Obb axis_obb{{0, 0, 0}, {1, 1, 1}, glm::mat3(1.0f)};
  write_case(Family::kBox, "frozen-obb-parallel", Ray{{0x1.4p+2f, 0, -0x1.4p+2f}, {0, 0, 1}, 0, kMaxFloat}, {axis_obb});
  const Obb tiny{{-0x1.d0d88p-131f, 0x0p+0f, 0x0p+0f},
                 {0x1.d0d88p-131f, 0x1p-145f, 0x1.41f78p-128f},
                 glm::mat3(glm::vec3(-0x1.6cdccp-2f, 0x1.d4b746p-1f, -0x1.7f0126p-3f),
                           glm::vec3(0x1.c2c504p-1f, 0x1.9579cap-2f, 0x1.0b319ep-2f),
                           glm::vec3(0x1.406f6p-2f, -0x1.2595d2p-4f, -0x1.e4e64ap-1f))};
  write_case(Family::kBox, "frozen-obb-underflow",
             Ray{{-0x1.019dfp-129f, -0x1.ed4p-133f, 0x1.05f508p-128f}, {0, 0, 0}, 0, kMaxFloat}, {tiny});
  write_case(Family::kBox, "frozen-grid-corners", Ray{{-1, -1, -1}, {1, 1, 1}, 0, kMaxFloat}, {Grid{{0, 0, 0}, {4, 4, 4}, {4, 4, 4}}});
  write_case(Family::kBox, "invalid-nan", Ray{{std::nanf(""), 0, 0}, {1, 0, 0}, 0, kMaxFloat}, {unit});
}

void quadric_seeds() {
  for (gen::Dist d : gen::kAllDists) {
    const std::string dn(gen::dist_name(d));
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const Sphere sp = gen::sphere_for(d, kSeed, b);
      for (std::uint64_t k = 0; k < 3; ++k) {
        const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 7 + k;
        write_case(Family::kQuadric, "sphere-" + dn + "-" + std::to_string(b) + "-" + std::to_string(k),
                   gen::sphere_ray(d, kSeed, i, sp), {sp}, k == 0 ? kFieldT : k == 1 ? kFieldNormal : kFieldUV);
      }
    }
    const Sphere a = gen::sphere_for(d, kSeed, 5), c = gen::sphere_for(d, kSeed, 6);
    write_case(Family::kQuadric, "mixed-" + dn, gen::sphere_ray(d, kSeed, 5 * gen::kRaysPerPrimitive, a), {a, c, a},
               kFieldT | kFieldId);
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 3;
      const Disk dk = gen::disk_for(d, kSeed, b);
      const Plane pl = gen::plane_for(d, kSeed, b);
      write_case(Family::kQuadric, "disk-" + dn + "-" + std::to_string(b), gen::disk_ray(d, kSeed, i, dk), {dk},
                 b % 2 == 0 ? kFieldNormal : kFieldUV);
      write_case(Family::kQuadric, "plane-" + dn + "-" + std::to_string(b), gen::plane_ray(d, kSeed, i, pl), {pl},
                 b % 2 == 0 ? kFieldT : kFieldUV);
    }
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 5;
      const Cylinder cy = gen::cylinder_for(d, kSeed, b);
      write_case(Family::kQuadric, "cylinder-" + dn + "-" + std::to_string(b), gen::cylinder_ray(d, kSeed, i, cy), {cy},
                 b % 2 == 0 ? kFieldNormal : kFieldUV);
    }
    const Cylinder cy = gen::cylinder_for(d, kSeed, 7);
    write_case(Family::kQuadric, "mixed-cylinder-" + dn, gen::cylinder_ray(d, kSeed, 7 * gen::kRaysPerPrimitive, cy),
               {cy, gen::sphere_for(d, kSeed, 7), gen::disk_for(d, kSeed, 7)}, kFieldT | kFieldId);
    const Disk dk = gen::disk_for(d, kSeed, 7);
    write_case(Family::kQuadric, "mixed-planar-" + dn, gen::disk_ray(d, kSeed, 7 * gen::kRaysPerPrimitive, dk),
               {dk, gen::plane_for(d, kSeed, 7), gen::sphere_for(d, kSeed, 7)}, kFieldT | kFieldId);
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 11;
      const Ellipsoid el = gen::ellipsoid_for(d, kSeed, b);
      write_case(Family::kQuadric, "ellipsoid-" + dn + "-" + std::to_string(b), gen::ellipsoid_ray(d, kSeed, i, el),
                 {el}, b % 2 == 0 ? kFieldNormal : kFieldUV);
    }
    const Ellipsoid el = gen::ellipsoid_for(d, kSeed, 9);
    write_case(Family::kQuadric, "mixed-ellipsoid-" + dn, gen::ellipsoid_ray(d, kSeed, 9 * gen::kRaysPerPrimitive, el),
               {el, gen::sphere_for(d, kSeed, 9), gen::plane_for(d, kSeed, 9), el}, kFieldT | kFieldId);
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 13;
      const Cone co = gen::cone_for(d, kSeed, b);
      write_case(Family::kQuadric, "cone-" + dn + "-" + std::to_string(b), gen::cone_ray(d, kSeed, i, co), {co},
                 b % 2 == 0 ? kFieldNormal : kFieldUV);
    }
    const Cone co = gen::cone_for(d, kSeed, 11);
    write_case(Family::kQuadric, "mixed-cone-" + dn, gen::cone_ray(d, kSeed, 11 * gen::kRaysPerPrimitive, co),
               {co, gen::cylinder_for(d, kSeed, 11), gen::sphere_for(d, kSeed, 11)}, kFieldT | kFieldId);
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 13;
      const Quadric qd = gen::quadric_for(d, kSeed, b);
      write_case(Family::kQuadric, "quadric-" + dn + "-" + std::to_string(b), gen::quadric_ray(d, kSeed, i, qd), {qd},
                 b % 2 == 0 ? kFieldNormal : kFieldUV);
    }
    const Quadric qd = gen::quadric_for(d, kSeed, 11);
    write_case(Family::kQuadric, "mixed-quadric-" + dn, gen::quadric_ray(d, kSeed, 11 * gen::kRaysPerPrimitive, qd),
               {qd, gen::sphere_for(d, kSeed, 11), gen::ellipsoid_for(d, kSeed, 11), qd}, kFieldT | kFieldId);
  }
  // Known cases of tests/sphere_kernels_test.cpp: tangent, origin on the surface, inside.
  const Sphere unit{{0, 0, 0}, 1};
  write_case(Family::kQuadric, "frozen-tangent", Ray{{1, -4, 0}, {0, 1, 0}, 0, kMaxFloat}, {unit});
  write_case(Family::kQuadric, "frozen-on-surface", Ray{{1, 0, 0}, {-1, 0, 0}, 0, kMaxFloat}, {unit});
  write_case(Family::kQuadric, "frozen-inside", Ray{{0.25f, 0, 0}, {0, 0, 1}, 0, kMaxFloat}, {unit}, kFieldNormal);
  write_case(Family::kQuadric, "frozen-far", Ray{{1e7f, 3, 0}, {-1, 0, 0}, 0, kMaxFloat}, {unit});
  // Known cases of tests/planar_kernels_test.cpp: through the rim, inside the plane, origin on it.
  const Disk disk{{0, 0, 0}, {0, 0, 2}, 5};
  write_case(Family::kQuadric, "frozen-disk-rim", Ray{{3, 4, 1}, {0, 0, -1}, 0, kMaxFloat}, {disk}, kFieldUV);
  write_case(Family::kQuadric, "frozen-disk-in-plane", Ray{{-9, 0, 0}, {1, 0, 0}, 0, kMaxFloat}, {disk});
  // Known cases of tests/cylinder_test.cpp: tangent, through the rim, parallel on the side, inside.
  const Cylinder cyl{{0, 0, 0}, {0, 0, 4}, 5, true};
  write_case(Family::kQuadric, "frozen-cylinder-tangent", Ray{{5, -9, 2}, {0, 1, 0}, 0, kMaxFloat}, {cyl});
  write_case(Family::kQuadric, "frozen-cylinder-rim", Ray{{3, 4, 9}, {0, 0, -1}, 0, kMaxFloat}, {cyl}, kFieldUV);
  write_case(Family::kQuadric, "frozen-cylinder-on-side", Ray{{3, 4, -9}, {0, 0, 1}, 0, kMaxFloat}, {cyl});
  write_case(Family::kQuadric, "frozen-cylinder-inside", Ray{{1, 1, 1}, {1, 2, 3}, 0, kMaxFloat},
             {Cylinder{{0, 0, 0}, {0, 0, 4}, 5, false}}, kFieldNormal);
  write_case(Family::kQuadric, "frozen-plane-on-surface", Ray{{1, 2, 3}, {0, 1, 0}, 0, kMaxFloat},
             {Plane{{0, 1, 0}, 2}});
  // Known cases of tests/ellipsoid_test.cpp: tangent, origin on the surface, along an axis.
  Ellipsoid ell;
  ell.radii = {4, 1, 0.25f};
  write_case(Family::kQuadric, "frozen-ellipsoid-tangent", Ray{{4, -3, 0}, {0, 1, 0}, 0, kMaxFloat}, {ell});
  write_case(Family::kQuadric, "frozen-ellipsoid-on-surface", Ray{{0, 1, 0}, {0, -1, 0}, 0, kMaxFloat}, {ell},
             kFieldNormal);
  write_case(Family::kQuadric, "frozen-ellipsoid-axis", Ray{{0, 0, 5}, {0, 0, -2}, 0, kMaxFloat}, {ell}, kFieldUV);
  // Known cases of tests/cone_test.cpp: tangent, down the axis through the apex, parallel to and
  // on a generator line, origin at the apex.
  const Cone cone{{0, 0, 0}, 4, {0, 0, 4}, 0, true};
  write_case(Family::kQuadric, "frozen-cone-tangent", Ray{{2, -9, 2}, {0, 1, 0}, 0, kMaxFloat}, {cone});
  write_case(Family::kQuadric, "frozen-cone-apex", Ray{{0, 0, 9}, {0, 0, -1}, 0, kMaxFloat}, {cone}, kFieldNormal);
  write_case(Family::kQuadric, "frozen-cone-generator-parallel", Ray{{9, 0, -6}, {-1, 0, 1}, 0, kMaxFloat}, {cone});
  write_case(Family::kQuadric, "frozen-cone-on-generator", Ray{{8, 0, -4}, {-1, 0, 1}, 0, kMaxFloat}, {cone}, kFieldUV);
  write_case(Family::kQuadric, "frozen-cone-origin-at-apex", Ray{{0, 0, 4}, {1, 0, 0}, 0, kMaxFloat},
             {Cone{{0, 0, 0}, 4, {0, 0, 4}, 0, false}});
  // Known cases of tests/quadric_test.cpp: a tangent to the unit sphere as a quadric, a ray along
  // a paraboloid's axis (linear), through a cone's apex, along one of its rulings (in the surface:
  // a miss), and through the clip box's corners.
  const Quadric qs = gen::dyadic_quadric(gen::QuadricKind::kSphere, {0, 0, 0}, 0, 2.0f);
  write_case(Family::kQuadric, "frozen-quadric-tangent", Ray{{1, -4, 0}, {0, 1, 0}, 0, kMaxFloat}, {qs});
  write_case(Family::kQuadric, "frozen-quadric-linear", Ray{{0.5f, 0, -3}, {0, 0, 1}, 0, kMaxFloat},
             {gen::dyadic_quadric(gen::QuadricKind::kParaboloid, {0, 0, 0}, 0, 2.0f)}, kFieldNormal);
  const Quadric qcone = gen::dyadic_quadric(gen::QuadricKind::kCone, {0, 0, 0}, 0, 2.0f);
  write_case(Family::kQuadric, "frozen-quadric-apex", Ray{{0, 0, -3}, {0, 0, 1}, 0, kMaxFloat}, {qcone}, kFieldNormal);
  write_case(Family::kQuadric, "frozen-quadric-ruling", Ray{{-3, 0, -3}, {1, 0, 1}, 0, kMaxFloat}, {qcone});
  write_case(Family::kQuadric, "frozen-quadric-corner", Ray{{-3, -3, -3}, {1, 1, 1}, 0, kMaxFloat},
             {gen::dyadic_quadric(gen::QuadricKind::kHyperboloid2, {0, 0, 0}, -1, 2.0f)}, kFieldUV);
}

void triangle_seeds() {
  for (gen::Dist d : gen::kAllDists) {
    const std::string dn(gen::dist_name(d));
    for (int b = 0; b < kBlocksPerDist; ++b) {
      const std::uint64_t i = static_cast<std::uint64_t>(b) * gen::kRaysPerPrimitive + 5;
      const Triangle t = gen::triangle_for(d, kSeed, b);
      const Quad q = gen::quad_for(d, kSeed, b);
      write_case(Family::kTriangle, "triangle-" + dn + "-" + std::to_string(b), gen::triangle_ray(d, kSeed, i, t), {t});
      write_case(Family::kTriangle, "quad-" + dn + "-" + std::to_string(b), gen::quad_ray(d, kSeed, i, q), {q}, kFieldUV);
    }
    const Quad q = gen::quad_for(d, kSeed, 9);
    write_case(Family::kTriangle, "mixed-" + dn, gen::quad_ray(d, kSeed, 9 * gen::kRaysPerPrimitive, q),
               {q, quad_half(q, 0), quad_half(q, 1)}, kFieldT | kFieldNormal);
  }
  // Frozen cases of tests/triangle_kernels_test.cpp (known answers on the unit triangle, quads).
  const Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const Ray known[] = {
      Ray{{0.5f, 0, 1}, {0, 0, -1}, 0, kMaxFloat},         // edge v0-v1
      Ray{{0.5f, 0.5f, 1}, {0, 0, -1}, 0, kMaxFloat},      // edge v1-v2
      Ray{{1, 0, 1}, {0, 0, -1}, 0, kMaxFloat},            // vertex v1
      Ray{{-1, 0.25f, 0}, {1, 0, 0}, -10, kMaxFloat},      // inside the plane
      Ray{{0.25f, 0.25f, 0}, {0, 0, 0}, 0, kMaxFloat},     // zero direction on the triangle
      Ray{{0.25f, 0.25f, 1}, {0, 0, -1}, 1, 1},            // tnear = tfar at the hit
      Ray{{0.25f, 0.25f, 1}, {0, 0, 1}, -2, kMaxFloat},    // behind the origin
      Ray{{0.25f, 0.25f, 1}, {0x1p-140f, -0x1p-130f, -1}, 0, kMaxFloat},  // subnormal direction
  };
  int k = 0;
  for (const Ray& r : known) write_case(Family::kTriangle, "frozen-unit-" + std::to_string(k++), r, {tri});
  const Quad bent{{0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0}};
  write_case(Family::kTriangle, "frozen-bent-diagonal", Ray{{0.5f, 0.5f, 5}, {0, 0, -1}, 0, kMaxFloat}, {bent}, kFieldNormal);
  const Quad folded{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}};
  write_case(Family::kTriangle, "frozen-folded", Ray{{0.125f, 0.125f, 4}, {0, 0, -1}, 0, kMaxFloat}, {folded}, kFieldUV);
  const Quad half_line{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}};
  write_case(Family::kTriangle, "frozen-half-line", Ray{{1.25f, 0.4f, 1}, {0, 0, -1}, 0, kMaxFloat}, {half_line});
  const float big = 0x1p100f;
  write_case(Family::kTriangle, "frozen-huge", Ray{{big / 4, big / 4, big}, {0, 0, -1}, 0, kMaxFloat},
             {Triangle{{0, 0, 0}, {big, 0, 0}, {0, big, 0}}});
  const float tiny = 0x1p-100f;
  write_case(Family::kTriangle, "frozen-tiny", Ray{{tiny / 4, tiny / 2, tiny}, {0, 0, -0x1p40f}, 0, kMaxFloat},
             {Triangle{{0, 0, 0}, {tiny, 0, 0}, {0, tiny, 0}}});
}

void watertight_seeds() {
  auto bytes = [](std::initializer_list<int> v) {
    std::string s;
    for (int b : v) s.push_back(static_cast<char>(b));
    return s;
  };
  for (int kind = 0; kind < 3; ++kind) {
    // mesh, resolution, scale 2^0 (e = 20), centre 0 or (8, -8, 16)/8·s, then each ray mode
    const std::string head0 = bytes({kind, 13, 6, 20, 0, 0, 0, 0, 0, 0, 0});
    const std::string head1 = bytes({kind, 3, 1, 37, 128, 8, 0, 0xf8, 0xff, 16, 0});
    for (const auto& [name, head] : {std::pair{"origin", head0}, std::pair{"offset", head1}}) {
      std::string raw = head + bytes({0});
      fuzz::put_vec3(raw, glm::vec3(0x1.3p-1f, -0x1.7p-4f, 1.0f));
      write("fuzz_watertight", "mesh" + std::to_string(kind) + "-" + name + "-dir", raw);
      std::string axis = head + bytes({0});
      fuzz::put_vec3(axis, glm::vec3(1.0f, 1.0f, 1.0f));
      write("fuzz_watertight", "mesh" + std::to_string(kind) + "-" + name + "-diagonal", axis);
      for (int target = 0; target < 3; ++target)  // leak_ray aims at face, edge, vertex by index % 3
        write("fuzz_watertight", "mesh" + std::to_string(kind) + "-" + name + "-aim" + std::to_string(target),
              head + bytes({1, 7, 0, 0, 0, 0, 0, 0, 0, target, 0, 0, 0, 0, 0, 0, 0}));
    }
  }
}

void parser_seeds() {
  write("fuzz_rays_csv", "plain", "0,0,-1,0,0,1\n1,2,3,0.5,-0.25,1e-3\n");
  write("fuzz_rays_csv", "header8", "ox,oy,oz,dx,dy,dz,tnear,tfar\n0,0,0,1,0,0,0,10\n-0x1.8p+1,0,0,0x1p-149,1,0,-1,inf\n");
  write("fuzz_rays_csv", "comments-crlf", "# rays\r\n\r\n  0 , 0 , 0 , nan , 1 , 0\r\n");
  write("fuzz_rays_csv", "bad-columns", "0,0,0,1,0,0\n0,0,0,1,0,0,0,1\n");

  write("fuzz_off", "plain", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  write("fuzz_off", "quad-colour", "COFF\n# comment\n4 1 4\n0 0 0 1 0 0\n1 0 0 0 1 0\n1 1 0 0 0 1\n0 1 0 1 1 1\n4 0 1 2 3 255 0 0\n");
  write("fuzz_off", "stcnoff", "STCNOFF 3 1\n0 0 0 0 0 1 1 0 0 0 0\n1 0 0 0 0 1 0 1 0 1 0\n0x1p-1 1 0 0 0 1 0 0 1 0 1\n3 0 1 2\n");
  write("fuzz_off", "bad-index", "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");

  write("fuzz_obj", "plain", "# tri\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write("fuzz_obj", "slashes", "o q\nv 0 0 0 1\nv 1 0 0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\nvt 0 0\nvn 0 0 1\ng a\ns off\n"
                               "usemtl m\nf 1/1/1 2/1/1 3//1 -1/1\nf -4 -3 \\\n -2\n");
  write("fuzz_obj", "bad-statement", "v 0 0 0\nl 1 2\n");

  write("fuzz_ply", "ascii", "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
                             "end_header\n0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n");
  auto ply_binary = [](bool big_endian) {
    std::string s = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 3\nproperty double x\nproperty float y\nproperty short z\n"
                    "element face 1\nproperty list uchar uint vertex_index\nend_header\n";
    auto put = [&](const void* p, std::size_t n) {
      const auto* b = static_cast<const unsigned char*>(p);
      for (std::size_t i = 0; i < n; ++i) s.push_back(static_cast<char>(b[big_endian ? n - 1 - i : i]));
    };
    const double xs[3] = {0.0, 1.0, 0.0};
    const float ys[3] = {0.0f, 0.0f, 1.0f};
    const short zs[3] = {0, 0, 2};
    for (int i = 0; i < 3; ++i) {
      put(&xs[i], 8);
      put(&ys[i], 4);
      put(&zs[i], 2);
    }
    s.push_back(3);
    for (unsigned i = 0; i < 3; ++i) put(&i, 4);
    return s;
  };
  write("fuzz_ply", "binary-le", ply_binary(false));
  write("fuzz_ply", "binary-be", ply_binary(true));
  write("fuzz_ply", "bad-count", "ply\nformat ascii 1.0\nelement vertex 999999999\nproperty float x\nproperty float y\n"
                                 "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n");

  write("fuzz_scene_json", "every-type",
        R"({"primitives": [
  {"type": "box", "lo": [0, 0, 0], "hi": [1, 1, 1]},
  {"type": "obb", "center": [0, 0, 0], "half": [1, 2, 3], "axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
  {"type": "grid", "lo": [0, 0, 0], "hi": [1, 1, 1], "cells": [2, 3, 4]},
  {"type": "triangle", "v": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]},
  {"type": "quad", "v": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]}]}
)");
  write("fuzz_scene_json", "hex-strings", R"({"primitives": [{"type": "box", "lo": ["-0x1.8p+1", "0x1p-149", "-0"], "hi": [1e3, 2.5, -0.0]}]})");
  write("fuzz_scene_json", "mesh-inline",
        R"({"primitives": [{"type": "mesh", "vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]], "faces": [[0,1,2,3],[0,2,1]],
  "transform": [[2,0,0,1],[0,2,0,0],[0,0,2,0],[0,0,0,1]]}]})");
  write("fuzz_scene_json", "mesh-files",
        R"({"primitives": [{"type": "mesh", "file": "tiny.off", "transform": {"scale": [1, 2, 3], "translate": [0, 0, 1]}},
  {"type": "mesh", "file": "tiny.obj", "transform": {"scale": 0.5}}, {"type": "mesh", "file": "tiny.ply"}]})");
  write("fuzz_scene_json", "bad-key", R"({"primitives": [{"type": "box", "lo": [0, 0, 0], "hi": [1, 1, 1], "lo": [0, 0, 0]}]})");
  write("fuzz_scene_json", "bad-syntax", "{\"primitives\": [\n{\"type\": \"triangle\", \"v\": [[0, 0, 0], [1, 0, 0]]},\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUTDIR\n");
    return 2;
  }
  g_out = argv[1];
  box_seeds();
  triangle_seeds();
  quadric_seeds();
  watertight_seeds();
  parser_seeds();
  return 0;
}
