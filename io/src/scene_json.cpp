// Scene JSON reader and writer.
//
// nlohmann::json would round JSON numbers to double before we see them, and a second rounding to
// float can differ from rounding the text once. So the document is built with a SAX handler that
// keeps every non-integer number as its source text (tagged with kRawNumber) and every integer as
// an integer; floats are then parsed from text by parse_float. The same handler rejects duplicate
// keys, which nlohmann would silently resolve to the last one.
//
// To add a primitive type: write a parse_<type> function and add a row to kPrimitiveTypes.
#include "isect/io/scene_json.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "isect/io/mesh_io.h"
#include "isect/io/rays_csv.h"

namespace isect::io {

namespace {

using Json = nlohmann::json;

// Prefix of a string that holds the text of a JSON number. A scene string that starts with it is
// not a valid float anyway, so the tag cannot make bad input look good.
constexpr char kRawNumber = '\x01';

class DomBuilder {
 public:
  explicit DomBuilder(std::string_view file) : file_(file) {}

  bool null() { return add(Json(nullptr)); }
  bool boolean(bool v) { return add(Json(v)); }
  bool number_integer(Json::number_integer_t v) { return add(Json(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return add(Json(v)); }
  bool number_float(Json::number_float_t, const Json::string_t& text) { return add(Json(kRawNumber + text)); }
  bool string(Json::string_t& v) { return add(Json(v)); }
  bool binary(Json::binary_t&) { return add(Json(nullptr)); }
  bool start_object(std::size_t) { return open(Json::object()); }
  bool start_array(std::size_t) { return open(Json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(Json::string_t& k) {
    Frame& f = stack_.back();
    if (f.node->contains(k)) {
      error_ = InputError::at_field(file_, f.path.empty() ? std::string("(top level)") : f.path,
                                    "duplicate key '" + printable(k) + "'");
      return false;
    }
    key_ = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) {
    position_ = position;
    // nlohmann says "[json.exception.parse_error.101] parse error at line L, column C: why"; the
    // place is printed our way, so keep only the why.
    std::string why = ex.what();
    const std::size_t col = why.find("column ");
    const std::size_t colon = col == std::string::npos ? std::string::npos : why.find(": ", col);
    if (colon != std::string::npos) why = why.substr(colon + 2);
    syntax_ = "JSON syntax error: " + why;
    return false;
  }

  Json& root() { return root_; }
  const std::optional<InputError>& error() const { return error_; }
  const std::string& syntax_error() const { return syntax_; }
  std::size_t position() const { return position_; }

 private:
  struct Frame {
    Json* node;
    std::string path;
  };

  std::string child_path() const {
    if (stack_.empty()) return {};
    const Frame& f = stack_.back();
    if (f.node->is_array()) return f.path + "[" + std::to_string(f.node->size()) + "]";
    return f.path.empty() ? key_ : f.path + "." + key_;
  }
  Json* insert(Json v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Json& top = *stack_.back().node;
    if (top.is_array()) {
      top.push_back(std::move(v));
      return &top.back();
    }
    return &(top[key_] = std::move(v));
  }
  bool add(Json v) {
    insert(std::move(v));
    return true;
  }
  bool open(Json container) {
    std::string path = child_path();
    Json* node = insert(std::move(container));
    stack_.push_back({node, std::move(path)});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  std::string_view file_;
  Json root_;
  std::vector<Frame> stack_;
  std::string key_;
  std::optional<InputError> error_;
  std::string syntax_;
  std::size_t position_ = 0;
};

// Reads typed values out of the document; every failure names file and field path.
class Reader {
 public:
  Reader(std::string_view file, std::string path, const std::filesystem::path* mesh_dir = nullptr)
      : file_(file), path_(std::move(path)), mesh_dir_(mesh_dir) {}

  [[noreturn]] void fail(std::string_view field, const std::string& message) const {
    throw InputError::at_field(file_, field.empty() ? path_ : path_ + "." + std::string(field), message);
  }
  [[noreturn]] void fail_at(const std::string& full_path, const std::string& message) const {
    throw InputError::at_field(file_, full_path, message);
  }
  std::string field_path(std::string_view field) const { return path_ + "." + std::string(field); }
  Reader sub(std::string_view field) const { return Reader(file_, field_path(field), mesh_dir_); }
  /// Where a relative mesh path starts (empty: the current directory).
  std::filesystem::path mesh_dir() const { return mesh_dir_ == nullptr ? std::filesystem::path() : *mesh_dir_; }

  static std::string kind(const Json& j) {
    if (j.is_string()) {
      const std::string& s = j.get_ref<const std::string&>();
      return !s.empty() && s[0] == kRawNumber ? "a number" : "a string";
    }
    if (j.is_number()) return "a number";
    if (j.is_array()) return "an array";
    if (j.is_object()) return "an object";
    if (j.is_boolean()) return "a boolean";
    return "null";
  }

  float to_float(const Json& j, const std::string& where) const {
    if (j.is_number_integer()) {
      // int64/uint64 → float rounds correctly, once.
      const float v = j.is_number_unsigned() ? static_cast<float>(j.get<std::uint64_t>())
                                             : static_cast<float>(j.get<std::int64_t>());
      return v;
    }
    if (j.is_string()) {
      std::string_view s = j.get_ref<const std::string&>();
      const bool raw = !s.empty() && s.front() == kRawNumber;
      if (raw) s.remove_prefix(1);
      const FloatParse p = parse_float(s, NonFinite::kAccept);
      if (!p.ok()) fail_at(where, std::string(p.error) + " '" + printable(s) + "'");
      if (!std::isfinite(p.value)) fail_at(where, "non-finite value '" + printable(s) + "' (scenes must be finite)");
      return p.value;
    }
    fail_at(where, "expected a number or a float string, got " + kind(j));
  }

  const Json& member(const Json& obj, std::string_view field) const {
    const auto it = obj.find(std::string(field));
    if (it == obj.end()) fail(field, "missing field");
    return *it;
  }
  const Json& array_of(const Json& j, std::size_t n, const std::string& where) const {
    if (!j.is_array()) fail_at(where, "expected an array of " + std::to_string(n) + ", got " + kind(j));
    if (j.size() != n)
      fail_at(where, "expected " + std::to_string(n) + " elements, got " + std::to_string(j.size()));
    return j;
  }
  glm::vec3 vec3_at(const Json& j, const std::string& where) const {
    array_of(j, 3, where);
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = to_float(j[i], where + "[" + std::to_string(i) + "]");
    return v;
  }
  glm::vec3 vec3(const Json& obj, std::string_view field) const {
    return vec3_at(member(obj, field), field_path(field));
  }
  /// A JSON integer in [lo, hi] (a JSON number with a fraction or exponent is not an integer).
  std::int64_t integer_at(const Json& j, const std::string& where, std::int64_t lo, std::int64_t hi,
                          std::string_view what) const {
    if (!j.is_number_integer()) fail_at(where, "expected an integer " + std::string(what) + ", got " + kind(j));
    const bool in_range = j.is_number_unsigned() ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi)
                                                 : j.get<std::int64_t>() >= lo && j.get<std::int64_t>() <= hi;
    if (!in_range)
      fail_at(where, std::string(what) + " " + j.dump() + " outside " + std::to_string(lo) + " ... " + std::to_string(hi));
    return j.get<std::int64_t>();
  }

 private:
  std::string_view file_;
  std::string path_;
  const std::filesystem::path* mesh_dir_;
};

void parse_box(const Json& obj, const Reader& r, Scene& scene) {
  Box b;
  b.lo = r.vec3(obj, "lo");
  b.hi = r.vec3(obj, "hi");
  scene.add(b);
}

// Three rows (key[i] becomes the i-th column of the result) that are orthonormal to 1e-5.
glm::mat3 orthonormal_rows(const Json& obj, const Reader& r, const char* key) {
  glm::mat3 m(1.0f);
  const Json& rows = r.array_of(r.member(obj, key), 3, r.field_path(key));
  for (int i = 0; i < 3; ++i) m[i] = r.vec3_at(rows[i], r.field_path(key) + "[" + std::to_string(i) + "]");
  const std::string k(key);
  // In double so that the check itself adds no float rounding to what it measures.
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      double dot = 0.0;
      for (int c = 0; c < 3; ++c) dot += static_cast<double>(m[i][c]) * static_cast<double>(m[j][c]);
      const double err = std::fabs(dot - (i == j ? 1.0 : 0.0));
      if (!(err <= kOrthonormalTolerance)) {
        const std::string what = i == j ? k + "[" + std::to_string(i) + "] is not unit length (|a|^2 = " +
                                              std::to_string(dot) + ")"
                                        : k + "[" + std::to_string(i) + "] and " + k + "[" + std::to_string(j) +
                                              "] are not orthogonal (dot = " + std::to_string(dot) + ")";
        r.fail(key, what + "; " + k + " must be orthonormal to 1e-5");
      }
    }
  return m;
}

void parse_obb(const Json& obj, const Reader& r, Scene& scene) {
  Obb b;
  b.center = r.vec3(obj, "center");
  b.half = r.vec3(obj, "half");
  b.axes = orthonormal_rows(obj, r, "axes");
  scene.add(b);
}

void parse_grid(const Json& obj, const Reader& r, Scene& scene) {
  Grid g;
  g.lo = r.vec3(obj, "lo");
  g.hi = r.vec3(obj, "hi");
  const Json& cells = r.array_of(r.member(obj, "cells"), 3, r.field_path("cells"));
  std::int64_t total = 1;
  for (int i = 0; i < 3; ++i) {
    const std::string where = r.field_path("cells") + "[" + std::to_string(i) + "]";
    const Json& c = cells[i];
    if (!c.is_number_integer()) r.fail_at(where, "expected an integer, got " + Reader::kind(c));
    const bool in_range = c.is_number_unsigned()
                              ? c.get<std::uint64_t>() >= 1 && c.get<std::uint64_t>() <= kMaxGridCellsPerAxis
                              : c.get<std::int64_t>() >= 1 && c.get<std::int64_t>() <= kMaxGridCellsPerAxis;
    if (!in_range) r.fail_at(where, "cell count " + c.dump() + " outside 1 ... 2^20");
    g.cells[i] = static_cast<int>(c.get<std::int64_t>());
    total *= g.cells[i];
  }
  // Cell indices (HitRecord::sub) are int32.
  if (total > INT32_MAX) r.fail("cells", "grid has " + std::to_string(total) + " cells, more than 2^31-1");
  scene.add(g);
}

// Vertex arrays "v" of a triangle or quad: exactly n points.
template <std::size_t N>
std::array<glm::vec3, N> points(const Json& obj, const Reader& r) {
  const Json& v = r.array_of(r.member(obj, "v"), N, r.field_path("v"));
  std::array<glm::vec3, N> p;
  for (std::size_t i = 0; i < N; ++i) p[i] = r.vec3_at(v[i], r.field_path("v") + "[" + std::to_string(i) + "]");
  return p;
}

void parse_triangle(const Json& obj, const Reader& r, Scene& scene) {
  const auto p = points<3>(obj, r);
  scene.add(Triangle{p[0], p[1], p[2]});
}

void parse_quad(const Json& obj, const Reader& r, Scene& scene) {
  const auto p = points<4>(obj, r);
  scene.add(Quad{p[0], p[1], p[2], p[3]});
}

void parse_sphere(const Json& obj, const Reader& r, Scene& scene) {
  Sphere sp;
  sp.center = r.vec3(obj, "center");
  sp.radius = r.to_float(r.member(obj, "radius"), r.field_path("radius"));
  scene.add(sp);
}

// A normal must be non-zero (its length is free); a radius ≥ 0 (0 is a point disk, missed by every ray).
glm::vec3 nonzero_normal(const Json& obj, const Reader& r) {
  const glm::vec3 n = r.vec3(obj, "normal");
  if (is_zero(n)) r.fail("normal", "the normal is the zero vector");
  return n;
}
float radius_at_least_zero(const Json& obj, const Reader& r) {
  const float radius = r.to_float(r.member(obj, "radius"), r.field_path("radius"));
  if (radius < 0.0f) r.fail("radius", "negative radius");
  return radius;
}

void parse_disk(const Json& obj, const Reader& r, Scene& scene) {
  Disk d;
  d.center = r.vec3(obj, "center");
  d.normal = nonzero_normal(obj, r);
  d.radius = radius_at_least_zero(obj, r);
  scene.add(d);
}

// Radii ≥ 0 (0 is a flat ellipsoid, missed by every ray); rotation rows are the semi-axis directions.
void parse_ellipsoid(const Json& obj, const Reader& r, Scene& scene) {
  Ellipsoid e;
  e.center = r.vec3(obj, "center");
  e.radii = r.vec3(obj, "radii");
  for (int i = 0; i < 3; ++i)
    if (e.radii[i] < 0.0f) r.fail("radii", "negative radius radii[" + std::to_string(i) + "]");
  e.axes = orthonormal_rows(obj, r, "rotation");
  scene.add(e);
}

// Ten finite coefficients, not all of A … I zero (a constant has no surface), and a clip box with
// lo ≤ hi on every axis (flat boxes are allowed).
void parse_quadric(const Json& obj, const Reader& r, Scene& scene) {
  Quadric q;
  const Json& c = r.array_of(r.member(obj, "coefficients"), 10, r.field_path("coefficients"));
  bool varies = false;
  for (std::size_t i = 0; i < 10; ++i) {
    q.coef[i] = r.to_float(c[i], r.field_path("coefficients") + "[" + std::to_string(i) + "]");
    varies = varies || (i < 9 && q.coef[i] != 0.0f);
  }
  if (!varies) r.fail("coefficients", "every quadratic and linear coefficient (A ... I) is zero");
  q.lo = r.vec3(obj, "lo");
  q.hi = r.vec3(obj, "hi");
  for (int a = 0; a < 3; ++a)
    if (q.lo[a] > q.hi[a]) r.fail("hi", "hi[" + std::to_string(a) + "] is below lo[" + std::to_string(a) + "]");
  scene.add(q);
}

void parse_plane(const Json& obj, const Reader& r, Scene& scene) {
  Plane p;
  p.normal = nonzero_normal(obj, r);
  p.offset = r.to_float(r.member(obj, "offset"), r.field_path("offset"));
  scene.add(p);
}

// The axis p0 → p1 of a cylinder or cone: a non-zero length that float can hold.
void parse_axis(const Json& obj, const Reader& r, glm::vec3& p0, glm::vec3& p1) {
  p0 = r.vec3(obj, "p0");
  p1 = r.vec3(obj, "p1");
  if (p0 == p1) r.fail("p1", "p1 equals p0 (zero-length axis)");
  if (is_degenerate(Cylinder{p0, p1, 1.0f, true})) r.fail("p1", "the axis p1 - p0 is longer than the float range");
}

// caps is a JSON boolean.
bool parse_caps(const Json& obj, const Reader& r) {
  const Json& caps = r.member(obj, "caps");
  if (!caps.is_boolean()) r.fail("caps", "expected true or false, got " + Reader::kind(caps));
  return caps.get<bool>();
}

void parse_cylinder(const Json& obj, const Reader& r, Scene& scene) {
  Cylinder c;
  parse_axis(obj, r, c.p0, c.p1);
  c.radius = radius_at_least_zero(obj, r);
  c.caps = parse_caps(obj, r);
  scene.add(c);
}

// A cone: the cylinder's axis and caps, radii r0 and r1 ≥ 0 (both 0 is a degenerate cone).
void parse_cone(const Json& obj, const Reader& r, Scene& scene) {
  Cone c;
  parse_axis(obj, r, c.p0, c.p1);
  c.r0 = r.to_float(r.member(obj, "r0"), r.field_path("r0"));
  if (c.r0 < 0.0f) r.fail("r0", "negative radius");
  c.r1 = r.to_float(r.member(obj, "r1"), r.field_path("r1"));
  if (c.r1 < 0.0f) r.fail("r1", "negative radius");
  c.caps = parse_caps(obj, r);
  scene.add(c);
}

// An affine map p ↦ A·p + t with A and t as read (floats), applied in double.
struct Affine {
  double a[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double t[3] = {0, 0, 0};
};

Affine parse_transform(const Json& j, const Reader& r) {
  const std::string where = r.field_path("transform");
  Affine m;
  if (j.is_array()) {
    r.array_of(j, 4, where);
    double rows[4][4];
    for (int i = 0; i < 4; ++i) {
      const std::string row = where + "[" + std::to_string(i) + "]";
      r.array_of(j[i], 4, row);
      for (int c = 0; c < 4; ++c) rows[i][c] = r.to_float(j[i][c], row + "[" + std::to_string(c) + "]");
    }
    if (rows[3][0] != 0.0 || rows[3][1] != 0.0 || rows[3][2] != 0.0 || rows[3][3] != 1.0)
      r.fail_at(where + "[3]", "the last row of a transform must be [0, 0, 0, 1] (affine maps only)");
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c) m.a[i][c] = rows[i][c];
      m.t[i] = rows[i][3];
    }
    return m;
  }
  if (!j.is_object())
    r.fail_at(where, "expected a 4x4 matrix or {\"scale\": ..., \"translate\": [...]}, got " + Reader::kind(j));
  for (const auto& [key, value] : j.items())
    if (key != "scale" && key != "translate")
      r.fail_at(where + "." + printable(key), "unknown key for transform (allowed: scale, translate)");
  if (const auto s = j.find("scale"); s != j.end()) {
    const std::string sw = where + ".scale";
    if (s->is_array()) {
      const glm::vec3 v = r.vec3_at(*s, sw);
      for (int i = 0; i < 3; ++i) m.a[i][i] = v[i];
    } else {
      const double k = r.to_float(*s, sw);
      for (int i = 0; i < 3; ++i) m.a[i][i] = k;
    }
  }
  if (const auto t = j.find("translate"); t != j.end()) {
    const glm::vec3 v = r.vec3_at(*t, where + ".translate");
    for (int i = 0; i < 3; ++i) m.t[i] = v[i];
  }
  return m;
}

void parse_mesh(const Json& obj, const Reader& r, Scene& scene) {
  const bool has_file = obj.contains("file");
  const bool has_inline = obj.contains("vertices") || obj.contains("faces");
  if (has_file && has_inline) r.fail("", "a mesh has either file, or vertices and faces, not both");
  // The transform is checked before a possibly large file is read.
  std::optional<Affine> transform;
  if (const auto t = obj.find("transform"); t != obj.end()) transform = parse_transform(*t, r);
  Mesh mesh;
  if (has_file) {
    const Json& f = obj.at("file");
    if (!f.is_string() || Reader::kind(f) != "a string") r.fail("file", "expected a path string, got " + Reader::kind(f));
    const std::string& name = f.get_ref<const std::string&>();
    if (name.empty()) r.fail("file", "empty path");
    std::filesystem::path path(name);
    if (path.is_relative()) path = r.mesh_dir() / path;
    try {
      mesh = load_mesh(path);
    } catch (const InputError& e) {
      r.fail("file", e.what());
    }
  } else if (has_inline) {
    const Json& v = r.member(obj, "vertices");
    const Json& faces = r.member(obj, "faces");
    const std::string vw = r.field_path("vertices"), fw = r.field_path("faces");
    if (!v.is_array()) r.fail("vertices", "expected an array of points, got " + Reader::kind(v));
    if (!faces.is_array()) r.fail("faces", "expected an array of faces, got " + Reader::kind(faces));
    if (v.size() > static_cast<std::size_t>(INT32_MAX)) r.fail("vertices", "more than 2^31-1 vertices");
    mesh.vertices.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) mesh.vertices.push_back(r.vec3_at(v[i], vw + "[" + std::to_string(i) + "]"));
    const std::int64_t last = static_cast<std::int64_t>(v.size()) - 1;
    std::vector<std::int32_t> poly;
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const std::string w = fw + "[" + std::to_string(i) + "]";
      const Json& face = faces[i];
      if (!face.is_array()) r.fail_at(w, "expected an array of vertex indices, got " + Reader::kind(face));
      if (face.size() < 3)
        r.fail_at(w, std::to_string(face.size()) + " vertices (a face needs at least 3)");
      if (last < 0) r.fail_at(w, "face in a mesh without vertices");
      poly.clear();
      for (std::size_t k = 0; k < face.size(); ++k)
        poly.push_back(static_cast<std::int32_t>(
            r.integer_at(face[k], w + "[" + std::to_string(k) + "]", 0, last, "vertex index")));
      // Fan triangulation, as the file loaders do (mesh_io.h).
      if (mesh.faces.size() + poly.size() - 2 > static_cast<std::size_t>(INT32_MAX))
        r.fail_at(w, "more than 2^31-1 triangles");
      for (std::size_t k = 1; k + 1 < poly.size(); ++k) mesh.faces.push_back({poly[0], poly[k], poly[k + 1]});
    }
  } else {
    r.fail("file", "missing field (a mesh needs file, or vertices and faces)");
  }
  if (transform) {
    const Affine& m = *transform;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      glm::vec3& p = mesh.vertices[i];
      const double x = p.x, y = p.y, z = p.z;
      glm::vec3 q;
      for (int k = 0; k < 3; ++k) q[k] = static_cast<float>(m.a[k][0] * x + m.a[k][1] * y + m.a[k][2] * z + m.t[k]);
      if (!all_finite(q))
        r.fail("transform", "takes vertex " + std::to_string(i) + " out of the float range");
      p = q;
    }
  }
  scene.add(mesh);
}

struct PrimitiveType {
  std::string_view name;
  std::vector<std::string_view> keys;  ///< every allowed key besides "type"
  void (*parse)(const Json& obj, const Reader& r, Scene& scene);
};

const std::vector<PrimitiveType>& primitive_types() {
  static const std::vector<PrimitiveType> kPrimitiveTypes = {
      {"box", {"lo", "hi"}, parse_box},
      {"obb", {"center", "half", "axes"}, parse_obb},
      {"grid", {"lo", "hi", "cells"}, parse_grid},
      {"triangle", {"v"}, parse_triangle},
      {"quad", {"v"}, parse_quad},
      {"sphere", {"center", "radius"}, parse_sphere},
      {"disk", {"center", "normal", "radius"}, parse_disk},
      {"plane", {"normal", "offset"}, parse_plane},
      {"cylinder", {"p0", "p1", "radius", "caps"}, parse_cylinder},
      {"ellipsoid", {"center", "radii", "rotation"}, parse_ellipsoid},
      {"cone", {"p0", "r0", "p1", "r1", "caps"}, parse_cone},
      {"quadric", {"coefficients", "lo", "hi"}, parse_quadric},
      {"mesh", {"file", "vertices", "faces", "transform"}, parse_mesh},
  };
  return kPrimitiveTypes;
}

std::string type_list() {
  std::string s;
  for (const PrimitiveType& t : primitive_types()) s += (s.empty() ? "" : ", ") + std::string(t.name);
  return s;
}

std::pair<std::size_t, std::size_t> line_column(std::string_view text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

}  // namespace

Scene parse_scene_json(std::string_view text, std::string_view file,
                       const std::optional<std::filesystem::path>& mesh_dir) {
  const std::filesystem::path base =
      mesh_dir ? *mesh_dir : file == "<stdin>" ? std::filesystem::path() : std::filesystem::path(file).parent_path();
  DomBuilder dom(file);
  if (!Json::sax_parse(text.begin(), text.end(), &dom)) {
    if (dom.error()) throw *dom.error();
    // The position counts the offending character itself.
    const auto [line, col] = line_column(text, dom.position() == 0 ? 0 : dom.position() - 1);
    throw InputError::at_column(file, line, col, dom.syntax_error());
  }
  const Json& root = dom.root();
  if (!root.is_object())
    throw InputError::at_file(file, "expected a JSON object {\"primitives\": [...]}, got " + Reader::kind(root));
  for (const auto& [key, value] : root.items())
    if (key != "primitives")
      throw InputError::at_field(file, printable(key), "unknown key (the top level holds only \"primitives\")");
  const auto it = root.find("primitives");
  if (it == root.end()) throw InputError::at_field(file, "primitives", "missing field");
  if (!it->is_array()) throw InputError::at_field(file, "primitives", "expected an array, got " + Reader::kind(*it));
  if (it->size() > static_cast<std::size_t>(INT32_MAX))
    throw InputError::at_field(file, "primitives", "too many primitives");

  Scene scene;
  for (std::size_t i = 0; i < it->size(); ++i) {
    const Json& obj = (*it)[i];
    const Reader r(file, "primitives[" + std::to_string(i) + "]", &base);
    if (!obj.is_object()) r.fail("", "expected an object, got " + Reader::kind(obj));
    const Json& type = r.member(obj, "type");
    if (!type.is_string() || Reader::kind(type) != "a string")
      r.fail("type", "expected a string, got " + Reader::kind(type));
    const std::string& name = type.get_ref<const std::string&>();
    const PrimitiveType* pt = nullptr;
    for (const PrimitiveType& t : primitive_types())
      if (t.name == name) pt = &t;
    if (pt == nullptr) r.fail("type", "unknown primitive type '" + printable(name) + "' (known: " + type_list() + ")");
    for (const auto& [key, value] : obj.items()) {
      if (key == "type") continue;
      bool known = false;
      for (std::string_view k : pt->keys) known = known || k == key;
      if (!known) {
        std::string keys = "type";
        for (std::string_view k : pt->keys) keys += ", " + std::string(k);
        r.fail(printable(key), "unknown key for " + std::string(pt->name) + " (allowed: " + keys + ")");
      }
    }
    pt->parse(obj, r, scene);
  }
  return scene;
}

Scene read_scene_json(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  return parse_scene_json(text, path.string() == "-" ? "<stdin>" : path.string());
}

namespace {

void append_vec3(std::string& out, const glm::vec3& v, FloatFormat format) {
  out += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) out += ", ";
    if (format == FloatFormat::kHex) out += '"';
    append_float(out, v[i], format);
    if (format == FloatFormat::kHex) out += '"';
    // "-0" would be read as the JSON integer 0 and lose its sign.
    else if (v[i] == 0.0f && std::signbit(v[i])) out += ".0";
  }
  out += ']';
}

// Three rows [[…], […], […]]: m[0], m[1], m[2] (the columns of the glm matrix).
void append_rows(std::string& out, const glm::mat3& m, FloatFormat format) {
  out += '[';
  for (int a = 0; a < 3; ++a) {
    if (a) out += ", ";
    append_vec3(out, m[a], format);
  }
  out += ']';
}

}  // namespace

std::string format_scene_json(const Scene& scene, FloatFormat format) {
  // Per-type arrays back to one list in id order.
  std::vector<std::string> lines(scene.primitive_count());
  auto slot = [&](std::int32_t id) -> std::string& { return lines.at(static_cast<std::size_t>(id)); };
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    std::string& s = slot(scene.boxes.ids[i]);
    const Box& b = scene.boxes.items[i];
    s = "{\"type\": \"box\", \"lo\": ";
    append_vec3(s, b.lo, format);
    s += ", \"hi\": ";
    append_vec3(s, b.hi, format);
    s += "}";
  }
  for (std::size_t i = 0; i < scene.obbs.size(); ++i) {
    std::string& s = slot(scene.obbs.ids[i]);
    const Obb& b = scene.obbs.items[i];
    s = "{\"type\": \"obb\", \"center\": ";
    append_vec3(s, b.center, format);
    s += ", \"half\": ";
    append_vec3(s, b.half, format);
    s += ", \"axes\": ";
    append_rows(s, b.axes, format);
    s += "}";
  }
  for (std::size_t i = 0; i < scene.grids.size(); ++i) {
    std::string& s = slot(scene.grids.ids[i]);
    const Grid& g = scene.grids.items[i];
    s = "{\"type\": \"grid\", \"lo\": ";
    append_vec3(s, g.lo, format);
    s += ", \"hi\": ";
    append_vec3(s, g.hi, format);
    s += ", \"cells\": [" + std::to_string(g.cells.x) + ", " + std::to_string(g.cells.y) + ", " +
         std::to_string(g.cells.z) + "]}";
  }
  for (std::size_t i = 0; i < scene.quads.size(); ++i) {
    std::string& s = slot(scene.quads.ids[i]);
    const Quad& q = scene.quads.items[i];
    s = "{\"type\": \"quad\", \"v\": [";
    for (const glm::vec3* p : {&q.v0, &q.v1, &q.v2, &q.v3}) {
      if (p != &q.v0) s += ", ";
      append_vec3(s, *p, format);
    }
    s += "]}";
  }
  for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
    std::string& s = slot(scene.spheres.ids[i]);
    const Sphere& sp = scene.spheres.items[i];
    s = "{\"type\": \"sphere\", \"center\": ";
    append_vec3(s, sp.center, format);
    s += ", \"radius\": ";
    if (format == FloatFormat::kHex) s += '"';
    append_float(s, sp.radius, format);
    if (format == FloatFormat::kHex) s += '"';
    else if (sp.radius == 0.0f && std::signbit(sp.radius)) s += ".0";
    s += "}";
  }
  auto append_scalar = [&](std::string& s, float x) {
    if (format == FloatFormat::kHex) s += '"';
    append_float(s, x, format);
    if (format == FloatFormat::kHex) s += '"';
    else if (x == 0.0f && std::signbit(x)) s += ".0";
  };
  for (std::size_t i = 0; i < scene.disks.size(); ++i) {
    std::string& s = slot(scene.disks.ids[i]);
    const Disk& d = scene.disks.items[i];
    s = "{\"type\": \"disk\", \"center\": ";
    append_vec3(s, d.center, format);
    s += ", \"normal\": ";
    append_vec3(s, d.normal, format);
    s += ", \"radius\": ";
    append_scalar(s, d.radius);
    s += "}";
  }
  for (std::size_t i = 0; i < scene.planes.size(); ++i) {
    std::string& s = slot(scene.planes.ids[i]);
    const Plane& p = scene.planes.items[i];
    s = "{\"type\": \"plane\", \"normal\": ";
    append_vec3(s, p.normal, format);
    s += ", \"offset\": ";
    append_scalar(s, p.offset);
    s += "}";
  }
  for (std::size_t i = 0; i < scene.cylinders.size(); ++i) {
    std::string& s = slot(scene.cylinders.ids[i]);
    const Cylinder& c = scene.cylinders.items[i];
    s = "{\"type\": \"cylinder\", \"p0\": ";
    append_vec3(s, c.p0, format);
    s += ", \"p1\": ";
    append_vec3(s, c.p1, format);
    s += ", \"radius\": ";
    append_scalar(s, c.radius);
    s += c.caps ? ", \"caps\": true}" : ", \"caps\": false}";
  }
  for (std::size_t i = 0; i < scene.ellipsoids.size(); ++i) {
    std::string& s = slot(scene.ellipsoids.ids[i]);
    const Ellipsoid& e = scene.ellipsoids.items[i];
    s = "{\"type\": \"ellipsoid\", \"center\": ";
    append_vec3(s, e.center, format);
    s += ", \"radii\": ";
    append_vec3(s, e.radii, format);
    s += ", \"rotation\": ";
    append_rows(s, e.axes, format);
    s += "}";
  }
  for (std::size_t i = 0; i < scene.cones.size(); ++i) {
    std::string& s = slot(scene.cones.ids[i]);
    const Cone& c = scene.cones.items[i];
    s = "{\"type\": \"cone\", \"p0\": ";
    append_vec3(s, c.p0, format);
    s += ", \"r0\": ";
    append_scalar(s, c.r0);
    s += ", \"p1\": ";
    append_vec3(s, c.p1, format);
    s += ", \"r1\": ";
    append_scalar(s, c.r1);
    s += c.caps ? ", \"caps\": true}" : ", \"caps\": false}";
  }
  for (std::size_t i = 0; i < scene.quadrics.size(); ++i) {
    std::string& s = slot(scene.quadrics.ids[i]);
    const Quadric& q = scene.quadrics.items[i];
    s = "{\"type\": \"quadric\", \"coefficients\": [";
    for (std::size_t k = 0; k < 10; ++k) {
      if (k) s += ", ";
      append_scalar(s, q.coef[k]);
    }
    s += "], \"lo\": ";
    append_vec3(s, q.lo, format);
    s += ", \"hi\": ";
    append_vec3(s, q.hi, format);
    s += "}";
  }
  // Standalone triangles, and the faces of each mesh gathered by id in sub-index order.
  std::map<std::int32_t, std::vector<std::pair<std::int32_t, std::size_t>>> meshes;
  for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
    const std::int32_t id = scene.triangles.ids[i];
    if (scene.triangles.subs[i] >= 0) {
      meshes[id].push_back({scene.triangles.subs[i], i});
      continue;
    }
    std::string& s = slot(id);
    const Triangle& t = scene.triangles.items[i];
    s = "{\"type\": \"triangle\", \"v\": [";
    append_vec3(s, t.v0, format);
    s += ", ";
    append_vec3(s, t.v1, format);
    s += ", ";
    append_vec3(s, t.v2, format);
    s += "]}";
  }
  for (auto& [id, faces] : meshes) {
    std::sort(faces.begin(), faces.end());
    // Vertices shared again by their bits, so that edges stay shared (and -0 stays apart from +0).
    std::map<std::array<std::uint32_t, 3>, std::int32_t> seen;
    std::vector<glm::vec3> vertices;
    std::string face_text;
    for (const auto& [sub, index] : faces) {
      const Triangle& t = scene.triangles.items[index];
      face_text += face_text.empty() ? "[" : ", [";
      int corner = 0;
      for (const glm::vec3* p : {&t.v0, &t.v1, &t.v2}) {
        const std::array<std::uint32_t, 3> key = {std::bit_cast<std::uint32_t>(p->x), std::bit_cast<std::uint32_t>(p->y),
                                                  std::bit_cast<std::uint32_t>(p->z)};
        const auto [it, added] = seen.try_emplace(key, static_cast<std::int32_t>(vertices.size()));
        if (added) vertices.push_back(*p);
        if (corner++) face_text += ", ";
        face_text += std::to_string(it->second);
      }
      face_text += "]";
    }
    std::string& s = slot(id);
    s = "{\"type\": \"mesh\", \"vertices\": [";
    for (std::size_t v = 0; v < vertices.size(); ++v) {
      if (v) s += ", ";
      append_vec3(s, vertices[v], format);
    }
    s += "], \"faces\": [" + face_text + "]}";
  }
  // Only a mesh without faces leaves its id without an item.
  for (std::string& s : lines)
    if (s.empty()) s = "{\"type\": \"mesh\", \"vertices\": [], \"faces\": []}";
  std::string out = "{\"primitives\": [";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    out += i ? ",\n  " : "\n  ";
    out += lines[i];
  }
  out += lines.empty() ? "]}\n" : "\n]}\n";
  return out;
}

}  // namespace isect::io
