// isect/io/describe.h — one-line descriptions of rays and primitives with every float in C99 hex,
// so a failing case printed by a test or a campaign can be pasted back as hex-float literals.
#pragma once

#include <string>

#include "isect/primitives.h"
#include "isect/ray.h"

namespace isect::io {

/// "ray org=(…) dir=(…) tnear=… tfar=…"
std::string describe(const Ray& r);
/// "box lo=(…) hi=(…)"
std::string describe(const Box& b);
/// "obb center=(…) half=(…) axes=((…)(…)(…))"
std::string describe(const Obb& b);
/// "grid lo=(…) hi=(…) cells=(nx,ny,nz)"
std::string describe(const Grid& g);
/// "triangle v0=(…) v1=(…) v2=(…)"
std::string describe(const Triangle& t);
/// "quad v0=(…) v1=(…) v2=(…) v3=(…)"
std::string describe(const Quad& q);
/// "sphere center=(…) radius=…"
std::string describe(const Sphere& s);
/// "disk center=(…) normal=(…) radius=…"
std::string describe(const Disk& d);
/// "plane normal=(…) offset=…"
std::string describe(const Plane& p);
/// "cylinder p0=(…) p1=(…) radius=… caps|open"
std::string describe(const Cylinder& c);
/// "ellipsoid center=(…) radii=(…) axes=(…),(…),(…)"
std::string describe(const Ellipsoid& e);
/// "cone p0=(…) r0=… p1=(…) r1=… caps|open"
std::string describe(const Cone& c);
/// "quadric coefficients=(A, …, J) lo=(…) hi=(…)"
std::string describe(const Quadric& q);

}  // namespace isect::io
