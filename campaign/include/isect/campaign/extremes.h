// isect/campaign/extremes.h — where the box-family, triangle-family, disk, plane, cylinder,
// ellipsoid, cone and general-quadric variants break:
// t error and hit
// decisions against the exact reference as functions of the ray origin's distance and of the scale
// of the whole configuration. The sphere family has its own sweep (sphere_sweep.h); the report puts
// both side by side.
//
// Each row is one value of one axis; its cases are raygen's `targeted` cases (isect::gen, the same
// primitives and aim points in every row), transformed:
//   distance  the origin moved back along the ray to 10^e primitive sizes from the point of the
//             ray's line closest to the primitive's centre (e = 0 … 7), the direction kept (a
//             disk's size is its diameter; a plane's is one unit, its centre the point of it
//             nearest the coordinate origin; a cylinder's its length plus its diameter, an
//             ellipsoid's its largest diameter, a cone's its length plus its larger diameter, a
//             general quadric's the largest extent of its clip box, its centre the box centre);
//   scale     the primitive and the origin multiplied by 10^e (e = −30 … 30 in steps of 5), the
//             direction kept (a general quadric's polynomial is multiplied by 10^e as well, so
//             its coefficients stay in range).
// Rays have tnear = 0 and tfar = the largest float. The exact reference decides hits; t error is
// |t − t_exact| in ulps where both call a hit and |t_exact| ≥ 2^-100 (as in the fuzz campaign).
// Grids (grid.dda) are not swept: their answer is a list of cells, not one t.
#pragma once

#include <vector>

#include "isect/campaign/sphere_sweep.h"

namespace isect::campaign {

/// Runs every row for every kernel (options.kernels: box, OBB, triangle, quad, disk, plane,
/// cylinder, ellipsoid, cone and quadric variants; empty: all of them), rows in parallel on every core; the result does not depend on the thread count.
/// Rows come in the order kernel, axis ("distance" then "scale"), exponent. Throws
/// std::invalid_argument for a grid or sphere kernel or an unsupported ISA.
std::vector<SweepRow> extremes_sweep(const SweepOptions& options);

}  // namespace isect::campaign
