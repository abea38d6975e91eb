// isect/quadric.h — the ray–quadric family: spheres (`sphere.naive`, `sphere.stable` (default),
// `sphere.double`; quadric/sphere.h), disks and planes (`disk.fast`, `disk.stable` (default),
// `plane.fast`, `plane.stable` (default); quadric/planar.h), cylinders (`cylinder.fast`,
// `cylinder.stable` (default); quadric/cylinder.h), ellipsoids (`ellipsoid.fast`, `ellipsoid.stable`
// (default); quadric/ellipsoid.h), cones (`cone.fast`, `cone.stable` (default); quadric/cone.h), general quadrics clipped by a box
// (`quadric.fast`, `quadric.stable` (default); quadric/general.h). Conventions and formulations: docs/quadric.md.
#pragma once

#include "isect/quadric/cylinder.h"
#include "isect/quadric/planar.h"
#include "isect/quadric/sphere.h"
#include "isect/quadric/ellipsoid.h"
#include "isect/quadric/cone.h"
#include "isect/quadric/general.h"
