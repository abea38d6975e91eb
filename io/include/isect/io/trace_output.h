// isect/io/trace_output.h — trace results (isect::TraceResult) as CSV or JSON text.
//
// CSV: a header line, then one row per ray (closest, any, count) or one row per hit (all). The
// columns are `ray,status`, then `count` for the count query, then the requested fields in this
// fixed order: t → `t,t_exit`; id → `id,sub`; normal → `ngx,ngy,ngz`; uv → `u,v`. status is
// `hit`, `miss` or `invalid`; field cells are empty unless the status is `hit`. For the all query
// a ray with no hit has no row, and an invalid ray has one row with status `invalid`.
//
// JSON: {"query": …, "isa": …, "kernels": […], "fields": […], "rays": N, "results": [ one object
// per ray: {"ray": i, "status": …, fields… } ]}; count adds "count", all adds "hits": [ {fields…} ].
// Normals are "normal": [x, y, z], uv is "uv": [u, v]. With kHex, floats are hex-float strings
// (JSON has no hex numbers); otherwise shortest round-trip numbers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "isect/dispatch.h"
#include "isect/io/float_text.h"

namespace isect::io {

struct OutputOptions {
  Query query = Query::kClosest;
  Fields fields = kFieldT | kFieldId;
  FloatFormat format = FloatFormat::kShortest;
  std::string isa;                   ///< recorded in JSON output only
  std::vector<std::string> kernels;  ///< recorded in JSON output only
};

/// Field names as the command line and JSON spell them: "t", "id", "normal", "uv".
std::string_view field_name(Field f);
/// The four fields in output order.
inline constexpr Field kFieldOrder[4] = {kFieldT, kFieldId, kFieldNormal, kFieldUV};

/// CSV text for the result of tracing `rays`. The all query reads ray validity from `rays`.
std::string format_trace_csv(const RayBatch& rays, const TraceResult& result, const OutputOptions& options);
/// JSON text for the result of tracing `rays`.
std::string format_trace_json(const RayBatch& rays, const TraceResult& result, const OutputOptions& options);

}  // namespace isect::io
