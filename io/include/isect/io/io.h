// isect/io/io.h — everything isect::io offers: float text, rays CSV, scene JSON, mesh files, trace output.
#pragma once

#include "isect/io/describe.h"
#include "isect/io/error.h"
#include "isect/io/float_text.h"
#include "isect/io/mesh_io.h"
#include "isect/io/rays_csv.h"
#include "isect/io/scene_json.h"
#include "isect/io/trace_output.h"
