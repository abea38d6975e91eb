// Trace-result writers. Output is built in memory so a caller can write it out all or nothing.
#include "isect/io/trace_output.h"

#include <cmath>
#include <cstdio>

namespace isect::io {

namespace {

std::string_view status_name(std::int32_t s) {
  switch (s) {
    case kHit: return "hit";
    case kInvalid: return "invalid";
    default: return "miss";
  }
}

// The library writes status for every ray; is_valid covers a buffer left unsized (the all query).
std::int32_t ray_status(const RayBatch& rays, const TraceResult& r, Query q, std::size_t i) {
  const bool sized = i < r.hits.status.size();
  if ((sized && r.hits.status[i] == kInvalid) || !is_valid(rays.get(i))) return kInvalid;
  if (q == Query::kCount && i < r.hits.count.size()) return r.hits.count[i] > 0 ? kHit : kMiss;
  if (q == Query::kAll) return kMiss;  // the caller looks at the hit list
  return sized ? r.hits.status[i] : kMiss;
}

// The values of one hit, whichever container it came from.
struct HitView {
  float t, t_exit;
  std::int32_t id, sub;
  float ng[3];
  float u, v;
};

HitView view_of(const HitBuffer& b, std::size_t i) {
  HitView h{};
  if (b.fields & kFieldT) {
    h.t = b.t.at(i);
    h.t_exit = b.t_exit.empty() ? b.t.at(i) : b.t_exit.at(i);  // points: the exit is t (hit.h)
  }
  if (b.fields & kFieldId) {
    h.id = b.id.at(i);
    h.sub = b.sub.at(i);
  }
  if (b.fields & kFieldNormal)
    for (int a = 0; a < 3; ++a) h.ng[a] = b.ng[a].at(i);
  if (b.fields & kFieldUV) {
    h.u = b.u.at(i);
    h.v = b.v.at(i);
  }
  return h;
}

HitView view_of(const HitRecord& r) {
  return {r.t, r.t_exit, r.id, r.sub, {r.ng.x, r.ng.y, r.ng.z}, r.u, r.v};
}

void csv_float(std::string& out, float v, FloatFormat f) {
  out += ',';
  append_float(out, v, f);
}
void csv_int(std::string& out, std::int64_t v) {
  out += ',';
  out += std::to_string(v);
}

std::string csv_header(const OutputOptions& o) {
  std::string h = "ray,status";
  if (o.query == Query::kCount) h += ",count";
  if (o.fields & kFieldT) h += ",t,t_exit";
  if (o.fields & kFieldId) h += ",id,sub";
  if (o.fields & kFieldNormal) h += ",ngx,ngy,ngz";
  if (o.fields & kFieldUV) h += ",u,v";
  return h + "\n";
}

void csv_fields(std::string& out, const HitView* h, const OutputOptions& o) {
  if (o.fields & kFieldT) {
    if (h) {
      csv_float(out, h->t, o.format);
      csv_float(out, h->t_exit, o.format);
    } else {
      out += ",,";
    }
  }
  if (o.fields & kFieldId) {
    if (h) {
      csv_int(out, h->id);
      csv_int(out, h->sub);
    } else {
      out += ",,";
    }
  }
  if (o.fields & kFieldNormal) {
    if (h)
      for (float n : h->ng) csv_float(out, n, o.format);
    else
      out += ",,,";
  }
  if (o.fields & kFieldUV) {
    if (h) {
      csv_float(out, h->u, o.format);
      csv_float(out, h->v, o.format);
    } else {
      out += ",,";
    }
  }
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void json_float(std::string& out, float v, FloatFormat f) {
  // JSON has neither hex numbers nor inf/nan: those become strings that parse_float reads.
  const bool as_string = f == FloatFormat::kHex || !std::isfinite(v);
  if (as_string) out += '"';
  append_float(out, v, f);
  if (as_string) out += '"';
}

// Members of one hit, each written as ", name: value".
void json_fields(std::string& out, const HitView& h, const OutputOptions& o) {
  if (o.fields & kFieldT) {
    out += ", \"t\": ";
    json_float(out, h.t, o.format);
    out += ", \"t_exit\": ";
    json_float(out, h.t_exit, o.format);
  }
  if (o.fields & kFieldId) out += ", \"id\": " + std::to_string(h.id) + ", \"sub\": " + std::to_string(h.sub);
  if (o.fields & kFieldNormal) {
    out += ", \"normal\": [";
    for (int a = 0; a < 3; ++a) {
      if (a) out += ", ";
      json_float(out, h.ng[a], o.format);
    }
    out += "]";
  }
  if (o.fields & kFieldUV) {
    out += ", \"uv\": [";
    json_float(out, h.u, o.format);
    out += ", ";
    json_float(out, h.v, o.format);
    out += "]";
  }
}

}  // namespace

std::string_view field_name(Field f) {
  switch (f) {
    case kFieldT: return "t";
    case kFieldId: return "id";
    case kFieldNormal: return "normal";
    case kFieldUV: return "uv";
  }
  return "?";
}

std::string format_trace_csv(const RayBatch& rays, const TraceResult& result, const OutputOptions& o) {
  std::string out = csv_header(o);
  const std::size_t n = rays.size();
  if (o.query == Query::kAll) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // Records are sorted by ray; skip any that name rays before this one (none should).
      while (k < result.all.size() && result.all[k].ray < i) ++k;
      if (ray_status(rays, result, o.query, i) == kInvalid) {
        out += std::to_string(i) + ",invalid";
        csv_fields(out, nullptr, o);
        out += '\n';
        while (k < result.all.size() && result.all[k].ray == i) ++k;
        continue;
      }
      for (; k < result.all.size() && result.all[k].ray == i; ++k) {
        const HitView h = view_of(result.all[k]);
        out += std::to_string(i) + ",hit";
        csv_fields(out, &h, o);
        out += '\n';
      }
    }
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t s = ray_status(rays, result, o.query, i);
    out += std::to_string(i);
    out += ',';
    out += status_name(s);
    if (o.query == Query::kCount) {
      if (s == kInvalid) out += ',';
      else csv_int(out, i < result.hits.count.size() ? result.hits.count[i] : 0);
    }
    if (s == kHit && o.query != Query::kCount && o.query != Query::kAny) {
      const HitView h = view_of(result.hits, i);
      csv_fields(out, &h, o);
    } else {
      csv_fields(out, nullptr, o);
    }
    out += '\n';
  }
  return out;
}

std::string format_trace_json(const RayBatch& rays, const TraceResult& result, const OutputOptions& o) {
  std::string out = "{\"query\": " + json_string(query_name(o.query));
  if (!o.isa.empty()) out += ", \"isa\": " + json_string(o.isa);
  out += ", \"kernels\": [";
  for (std::size_t i = 0; i < o.kernels.size(); ++i) out += (i ? ", " : "") + json_string(o.kernels[i]);
  out += "], \"fields\": [";
  bool first = true;
  for (Field f : kFieldOrder)
    if (o.fields & f) {
      out += (first ? "" : ", ") + json_string(field_name(f));
      first = false;
    }
  out += "], \"float_format\": ";
  out += o.format == FloatFormat::kHex ? "\"hex\"" : "\"shortest\"";
  out += ", \"rays\": " + std::to_string(rays.size()) + ", \"results\": [";
  std::size_t k = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    out += i ? ",\n  " : "\n  ";
    std::int32_t s = ray_status(rays, result, o.query, i);
    std::string hits;
    if (o.query == Query::kAll) {
      while (k < result.all.size() && result.all[k].ray < i) ++k;
      bool any = false;
      for (; k < result.all.size() && result.all[k].ray == i; ++k) {
        if (s == kInvalid) continue;
        std::string members;
        json_fields(members, view_of(result.all[k]), o);
        hits += any ? ", {" : "{";
        hits.append(members, members.empty() ? 0 : 2);  // drop the leading ", "
        hits += "}";
        any = true;
      }
      if (s != kInvalid) s = any ? kHit : kMiss;
    }
    out += "{\"ray\": " + std::to_string(i) + ", \"status\": " + json_string(status_name(s));
    if (o.query == Query::kCount && s != kInvalid)
      out += ", \"count\": " + std::to_string(i < result.hits.count.size() ? result.hits.count[i] : 0);
    if (o.query == Query::kAll && s != kInvalid) out += ", \"hits\": [" + hits + "]";
    if ((o.query == Query::kClosest) && s == kHit) json_fields(out, view_of(result.hits, i), o);
    out += "}";
  }
  out += rays.size() ? "\n]}\n" : "]}\n";
  return out;
}

}  // namespace isect::io
