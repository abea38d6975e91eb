// `isect trace`: trace a rays CSV against a scene JSON with chosen kernels and write the hits.
//
// Every check that needs no file runs before any file is read, and every check runs before any
// output is produced; output is then written all at once (output.h).
//
// `--query inside` is a question the command answers on top of the library's count query: is each
// ray's origin inside the closed surfaces of the scene, by the parity of the crossings along the
// ray (docs/cli.md says when that parity can be wrong).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "isect/dispatch.h"
#include "isect/io/io.h"
#include "output.h"

namespace isect::cli {
namespace {

constexpr OptionSpec kTraceOptions[] = {
    {"--scene", "FILE", "scene JSON (\"-\" reads stdin)", true},
    {"--rays", "FILE", "rays CSV: ox,oy,oz,dx,dy,dz[,tnear,tfar] (\"-\" reads stdin)", true},
    {"--kernel", "NAME[,NAME...]", "variants to use, at most one per primitive type (default: each type's default)"},
    {"--query", "Q", "closest | any | all | count | inside (default: closest)"},
    {"--fields", "F[,F...]", "t,id,normal,uv for closest and all (default: t,id); not with any, count, inside"},
    {"--isa", "ISA", "scalar | sse4 | avx2 | avx512 | auto (default: auto, the widest this CPU runs)"},
    {"--out", "FILE", "write here (replaced only on success) instead of stdout (\"-\")"},
    {"--format", "FMT", "csv | json (default: csv)"},
    {"--hex", "", "print floats as C99 hex floats instead of shortest round-trip decimals"},
};

// "inside" is not a library query: it is traced as count and answered from the parity.
constexpr std::string_view kInsideQuery = "inside";

Query parse_query(std::string_view s) {
  for (Query q : {Query::kClosest, Query::kAny, Query::kAll, Query::kCount})
    if (query_name(q) == s) return q;
  if (s == kInsideQuery) return Query::kCount;
  throw UsageError("--query: unknown query '" + std::string(s) + "' (expected closest, any, all, count or inside)");
}

// Per ray: status as for count, the number of crossings, and whether it is odd.
std::string format_inside_csv(const RayBatch& rays, const TraceResult& result) {
  std::string out = "ray,status,count,inside\n";
  for (std::size_t i = 0; i < rays.size(); ++i) {
    out += std::to_string(i);
    if (result.hits.status[i] == kInvalid) {
      out += ",invalid,,\n";
      continue;
    }
    const std::int32_t n = result.hits.count[i];
    out += n > 0 ? ",hit," : ",miss,";
    out += std::to_string(n);
    out += n % 2 == 1 ? ",true\n" : ",false\n";
  }
  return out;
}

std::string json_text(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string format_inside_json(const RayBatch& rays, const TraceResult& result, const io::OutputOptions& o) {
  std::string out = "{\"query\": \"inside\", \"isa\": " + json_text(o.isa) + ", \"kernels\": [";
  for (std::size_t k = 0; k < o.kernels.size(); ++k) out += (k ? ", " : "") + json_text(o.kernels[k]);
  out += "], \"fields\": [], \"float_format\": ";
  out += o.format == io::FloatFormat::kHex ? "\"hex\"" : "\"shortest\"";
  out += ", \"rays\": " + std::to_string(rays.size()) + ", \"results\": [";
  for (std::size_t i = 0; i < rays.size(); ++i) {
    out += i ? ",\n  " : "\n  ";
    out += "{\"ray\": " + std::to_string(i);
    if (result.hits.status[i] == kInvalid) {
      out += ", \"status\": \"invalid\"}";
      continue;
    }
    const std::int32_t n = result.hits.count[i];
    out += n > 0 ? ", \"status\": \"hit\"" : ", \"status\": \"miss\"";
    out += ", \"count\": " + std::to_string(n) + ", \"inside\": " + (n % 2 == 1 ? "true" : "false") + "}";
  }
  out += rays.size() ? "\n]}\n" : "]}\n";
  return out;
}

Fields parse_fields(std::string_view s) {
  Fields f = 0;
  for (std::string_view item : split_list("--fields", s)) {
    Fields one = 0;
    for (Field k : io::kFieldOrder)
      if (io::field_name(k) == item) one = k;
    if (one == 0) throw UsageError("--fields: unknown field '" + std::string(item) + "' (expected t, id, normal, uv)");
    if (f & one) throw UsageError("--fields: '" + std::string(item) + "' listed twice");
    f |= one;
  }
  return f;
}

std::string supported_isas() {
  std::string s;
  for (Isa isa : kAllIsas)
    if (isa_supported(isa)) s += (s.empty() ? "" : ", ") + std::string(isa_name(isa));
  return s;
}

Isa choose_isa(std::string_view s) {
  if (s == "auto") return best_isa();
  const std::optional<Isa> isa = parse_isa(s);
  if (!isa)
    throw UsageError("--isa: unknown ISA '" + std::string(s) + "' (expected scalar, sse4, avx2, avx512 or auto)");
  if (!isa_supported(*isa))
    throw UsageError("--isa: " + std::string(s) + " is not supported on this CPU (supported: " + supported_isas() +
                     ")");
  return *isa;
}

bool scene_has(const Scene& scene, PrimitiveType t) {
  switch (t) {
    case PrimitiveType::kBox: return !scene.boxes.empty();
    case PrimitiveType::kObb: return !scene.obbs.empty();
    case PrimitiveType::kGrid: return !scene.grids.empty();
    case PrimitiveType::kTriangle: return !scene.triangles.empty();
    case PrimitiveType::kQuad: return !scene.quads.empty();
    case PrimitiveType::kSphere: return !scene.spheres.empty();
    case PrimitiveType::kDisk: return !scene.disks.empty();
    case PrimitiveType::kPlane: return !scene.planes.empty();
    case PrimitiveType::kCylinder: return !scene.cylinders.empty();
    case PrimitiveType::kEllipsoid: return !scene.ellipsoids.empty();
    case PrimitiveType::kCone: return !scene.cones.empty();
    case PrimitiveType::kQuadric: return !scene.quadrics.empty();
  }
  return false;
}

constexpr PrimitiveType kPrimitiveTypes[] = {PrimitiveType::kBox, PrimitiveType::kObb, PrimitiveType::kGrid,
                                             PrimitiveType::kTriangle, PrimitiveType::kQuad, PrimitiveType::kSphere,
                                             PrimitiveType::kDisk, PrimitiveType::kPlane, PrimitiveType::kCylinder, PrimitiveType::kEllipsoid,
                                             PrimitiveType::kCone, PrimitiveType::kQuadric};

// Looked up by scanning rather than default_variant(), which has no way to say "none".
const Variant* registered_default(PrimitiveType t) {
  for (const Variant& v : variants())
    if (v.primitive == t && v.is_default) return &v;
  return nullptr;
}

int run_trace(const Args& args) {
  Progress progress;
  const std::string_view query_text = args.value_or("--query", "closest");
  const Query query = parse_query(query_text);
  const bool inside = query_text == kInsideQuery;
  Fields fields = kFieldT | kFieldId;
  if (const auto f = args.value("--fields")) {
    if (query == Query::kAny || query == Query::kCount)
      throw UsageError("--fields: the " + std::string(query_text) + " query reports " +
                       (query == Query::kAny ? "a hit flag only" : inside ? "a count and a parity only" : "a hit count only") +
                       "; drop --fields");
    fields = parse_fields(*f);
  } else if (query == Query::kAny || query == Query::kCount) {
    fields = 0;
  }
  const Isa isa = choose_isa(args.value_or("--isa", "auto"));
  const std::string_view format = args.value_or("--format", "csv");
  if (format != "csv" && format != "json")
    throw UsageError("--format: unknown format '" + std::string(format) + "' (expected csv or json)");

  std::vector<const Variant*> chosen;
  if (const auto k = args.value("--kernel")) {
    for (std::string_view name : split_list("--kernel", *k)) {
      const Variant* v = find_variant(name);
      if (v == nullptr) throw UsageError("--kernel: unknown kernel '" + std::string(name) + "' (see 'isect list')");
      for (const Variant* c : chosen)
        if (c->primitive == v->primitive)
          throw UsageError("--kernel: " + std::string(c->name) + " and " + std::string(v->name) + " both intersect " +
                           std::string(primitive_name(v->primitive)) + " primitives; name at most one per type");
      chosen.push_back(v);
    }
  }
  const std::string_view scene_path = *args.value("--scene");
  const std::string_view rays_path = *args.value("--rays");
  if (scene_path == "-" && rays_path == "-") throw UsageError("--scene and --rays cannot both read stdin");

  progress.step("reading scene");
  const Scene scene = io::read_scene_json(std::string(scene_path));
  progress.step("reading rays");
  const RayBatch rays = io::read_rays_csv(std::string(rays_path));

  // Parity counts surfaces crossed; a box, OBB or grid cell is a solid counted once per ray.
  if (inside)
    for (PrimitiveType t : {PrimitiveType::kBox, PrimitiveType::kObb, PrimitiveType::kGrid})
      if (scene_has(scene, t))
        throw UsageError("--query inside: " + std::string(scene_path) + " has " + std::string(primitive_name(t)) +
                         " primitives; the parity test needs surfaces only (triangles, quads, meshes)");
  for (const Variant* v : chosen)
    if (!scene_has(scene, v->primitive))
      throw UsageError("--kernel: " + std::string(v->name) + " intersects " +
                       std::string(primitive_name(v->primitive)) + " primitives but " + std::string(scene_path) +
                       " has none");
  // Every type in the scene, with the variant that will trace it.
  std::vector<const Variant*> used;
  for (PrimitiveType t : kPrimitiveTypes) {
    if (!scene_has(scene, t)) continue;
    const Variant* v = nullptr;
    for (const Variant* c : chosen)
      if (c->primitive == t) v = c;
    if (v == nullptr) v = registered_default(t);
    if (v == nullptr)
      throw UsageError(std::string(scene_path) + ": has " + std::string(primitive_name(t)) +
                       " primitives but no kernel for them is registered (see 'isect list')");
    if (v->trace[static_cast<int>(isa)] == nullptr)
      throw UsageError("--isa: kernel " + std::string(v->name) + " is not built for " + std::string(isa_name(isa)));
    used.push_back(v);
  }

  progress.step("tracing " + std::to_string(rays.size()) + " rays against " +
                std::to_string(scene.primitive_count()) + " primitives");
  TraceRequest req;
  req.query = query;
  req.fields = fields;
  TraceResult result;
  try {
    trace_scene(scene, rays, req, isa, used, result);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("trace: ") + e.what());
  }

  io::OutputOptions out;
  out.query = query;
  out.fields = fields;
  out.format = args.has("--hex") ? io::FloatFormat::kHex : io::FloatFormat::kShortest;
  out.isa = std::string(isa_name(isa));
  for (const Variant* v : used) out.kernels.emplace_back(v->name);
  progress.step("writing results");
  std::string text;
  if (inside) text = format == "json" ? format_inside_json(rays, result, out) : format_inside_csv(rays, result);
  else text = format == "json" ? io::format_trace_json(rays, result, out) : io::format_trace_csv(rays, result, out);
  progress.clear();
  // "-" is stdout, as for the inputs.
  const auto out_path = args.value("--out");
  write_output(out_path && *out_path != "-" ? out_path : std::nullopt, text);
  return kExitOk;
}

}  // namespace

const Command kTraceCommand = {
    "trace",
    "trace rays from a CSV file against a JSON scene",
    "isect trace --scene FILE --rays FILE [--kernel NAME[,NAME...]] [--query Q] [--fields F,...]\n"
    "                   [--isa ISA] [--out FILE] [--format csv|json] [--hex]",
    "Traces every ray against every primitive of the scene and writes one result per ray (one per\n"
    "hit for --query all). Kernels not named with --kernel are the defaults of their primitive type\n"
    "(see 'isect list'). Rays with a non-finite value or tnear > tfar are reported as invalid.\n"
    "\n"
    "--query count gives the number of surfaces each segment [tnear, tfar] crosses (a mesh counts\n"
    "each of its triangles, a quad once). --query inside is a point-in-mesh test by parity: each\n"
    "ray's origin is the query point and its direction the parity direction (tnear 0 and tfar the\n"
    "largest float unless the rays file gives them); the output has the count, and inside = true\n"
    "when it is odd. It needs closed surfaces and a direction that crosses no edge or vertex\n"
    "exactly (such a crossing is counted once per triangle hit); scenes with boxes, OBBs or grids\n"
    "are refused. Formats are described in docs/cli.md.",
    kTraceOptions,
    run_trace,
    {},
};

}  // namespace isect::cli
