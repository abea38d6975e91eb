#include "isect/io/describe.h"

#include <cstdio>

namespace isect::io {

namespace {
std::string hex(float x) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", static_cast<double>(x));
  return b;
}
std::string vec(const glm::vec3& v) { return "(" + hex(v.x) + "," + hex(v.y) + "," + hex(v.z) + ")"; }
}  // namespace

std::string describe(const Ray& r) {
  return "ray org=" + vec(r.org) + " dir=" + vec(r.dir) + " tnear=" + hex(r.tnear) + " tfar=" + hex(r.tfar);
}
std::string describe(const Box& b) { return "box lo=" + vec(b.lo) + " hi=" + vec(b.hi); }
std::string describe(const Obb& b) {
  return "obb center=" + vec(b.center) + " half=" + vec(b.half) + " axes=(" + vec(b.axes[0]) + vec(b.axes[1]) +
         vec(b.axes[2]) + ")";
}
std::string describe(const Grid& g) {
  return "grid lo=" + vec(g.lo) + " hi=" + vec(g.hi) + " cells=(" + std::to_string(g.cells.x) + "," +
         std::to_string(g.cells.y) + "," + std::to_string(g.cells.z) + ")";
}

std::string describe(const Triangle& t) {
  return "triangle v0=" + vec(t.v0) + " v1=" + vec(t.v1) + " v2=" + vec(t.v2);
}
std::string describe(const Quad& q) {
  return "quad v0=" + vec(q.v0) + " v1=" + vec(q.v1) + " v2=" + vec(q.v2) + " v3=" + vec(q.v3);
}

std::string describe(const Sphere& s) { return "sphere center=" + vec(s.center) + " radius=" + hex(s.radius); }
std::string describe(const Disk& d) {
  return "disk center=" + vec(d.center) + " normal=" + vec(d.normal) + " radius=" + hex(d.radius);
}
std::string describe(const Cylinder& c) {
  return "cylinder p0=" + vec(c.p0) + " p1=" + vec(c.p1) + " radius=" + hex(c.radius) + (c.caps ? " caps" : " open");
}
std::string describe(const Cone& c) {
  return "cone p0=" + vec(c.p0) + " r0=" + hex(c.r0) + " p1=" + vec(c.p1) + " r1=" + hex(c.r1) +
         (c.caps ? " caps" : " open");
}
std::string describe(const Ellipsoid& e) {
  return "ellipsoid center=" + vec(e.center) + " radii=" + vec(e.radii) + " axes=" + vec(e.axes[0]) + "," +
         vec(e.axes[1]) + "," + vec(e.axes[2]);
}
std::string describe(const Quadric& q) {
  std::string c;
  for (std::size_t i = 0; i < 10; ++i) c += (i ? "," : "") + hex(q.coef[i]);
  return "quadric coefficients=(" + c + ") lo=" + vec(q.lo) + " hi=" + vec(q.hi);
}
std::string describe(const Plane& p) { return "plane normal=" + vec(p.normal) + " offset=" + hex(p.offset); }

}  // namespace isect::io
