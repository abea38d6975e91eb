// isect/quadric.h — the ray–quadric family. Spheres so far: `sphere.naive`, `sphere.stable`
// (default), `sphere.double` (quadric/sphere.h). Conventions and formulations: docs/quadric.md.
#pragma once

#include "isect/quadric/sphere.h"
