// OFF, OBJ and PLY readers. Each reader works on the whole file in memory (its size is known, so
// every count in a header can be checked against it before a vector is reserved) and builds the
// Mesh through append_fan, the one place polygons become triangles.
#include "isect/io/mesh_io.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <span>
#include <system_error>
#include <vector>

#include "isect/io/float_text.h"

namespace isect::io {

namespace {

static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559,
              "double → float conversions below rely on IEEE rounding and infinities");

constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();
constexpr std::string_view kAxisNames[3] = {"x", "y", "z"};

// A mesh file is never standard input ("-" is an ordinary file name here), so this does not use
// read_text_file.
std::string read_bytes(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError::at_file(name, "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError::at_file(name, "cannot open file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError::at_file(name, "read error");
  return bytes;
}

/// Appends the fan triangulation of `poly` (≥ 3 indices, already checked); false when the mesh
/// would get more than 2^31 − 1 triangles.
bool append_fan(Mesh& mesh, std::span<const std::int32_t> poly) {
  if (mesh.faces.size() + (poly.size() - 2) > static_cast<std::size_t>(kMaxCount)) return false;
  for (std::size_t j = 1; j + 1 < poly.size(); ++j) mesh.faces.push_back({poly[0], poly[j], poly[j + 1]});
  return true;
}

std::string count_text(std::uint64_t n, std::string_view one) {
  if (n == 1) return "1 " + std::string(one);
  return std::to_string(n) + " " + (one == "vertex" ? std::string("vertices") : std::string(one) + "s");
}

// --- text helpers -------------------------------------------------------------------------------

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

void split_blanks(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_blank(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !is_blank(s[i])) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
}

std::string_view strip_comment(std::string_view s) {
  const std::size_t hash = s.find('#');
  return hash == std::string_view::npos ? s : s.substr(0, hash);
}

// Lines of a text, 1-based numbers; the '\n' is not part of a line.
class Lines {
 public:
  explicit Lines(std::string_view text, std::size_t pos = 0, std::size_t line = 0)
      : text_(text), pos_(pos), line_(line) {}
  bool next(std::string_view& out) {
    if (pos_ >= text_.size()) return false;
    const std::size_t nl = text_.find('\n', pos_);
    const std::size_t end = nl == std::string_view::npos ? text_.size() : nl;
    out = text_.substr(pos_, end - pos_);
    pos_ = nl == std::string_view::npos ? text_.size() : nl + 1;
    ++line_;
    return true;
  }
  std::size_t number() const { return line_; }  ///< number of the line last returned
  std::size_t pos() const { return pos_; }       ///< byte offset of the next line
  /// The line an "unexpected end of file" is reported at: the last line of the file.
  std::size_t last_line() const {
    std::size_t n = static_cast<std::size_t>(std::count(text_.begin(), text_.end(), '\n'));
    if (!text_.empty() && text_.back() != '\n') ++n;
    return std::max<std::size_t>(n, 1);
  }

 private:
  std::string_view text_;
  std::size_t pos_;
  std::size_t line_;
};

std::string_view skip_bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

std::optional<std::int64_t> parse_int(std::string_view s) {
  if (s.empty()) return std::nullopt;
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Values that are read only to be dropped (colours, normals): any number, even one a float
// cannot hold, is fine; text that is not a number is not.
bool is_number(std::string_view s) {
  if (parse_float(s, NonFinite::kAccept).ok()) return true;
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return false;
  }
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && (ec == std::errc() || ec == std::errc::result_out_of_range) && end == s.data() + s.size();
}

// A coordinate from text: rounded once to float; a non-finite one is named by its vertex.
float text_coordinate(std::string_view token, int axis, std::int64_t vertex, std::string_view file,
                      std::size_t line) {
  const FloatParse p = parse_float(token, NonFinite::kAccept);
  const std::string where = "vertex " + std::to_string(vertex) + ": " + std::string(kAxisNames[axis]) + ": ";
  if (!p.ok()) throw InputError::at_line(file, line, where + std::string(p.error) + " '" + printable(token) + "'");
  if (!std::isfinite(p.value))
    throw InputError::at_line(file, line, where + "non-finite coordinate '" + printable(token) + "'");
  return p.value;
}

// --- OFF ----------------------------------------------------------------------------------------

struct OffLayout {
  bool st = false, c = false, n = false;
  std::string keyword;
  std::size_t fixed = 3;  ///< values per vertex line besides the colour
  std::string vertex_text() const {
    std::string s = "x y z";
    if (n) s += " nx ny nz";
    if (c) s += " r g b [a]";
    if (st) s += " s t";
    return s;
  }
};

OffLayout parse_off_keyword(std::string_view kw, std::string_view file, std::size_t line) {
  OffLayout L;
  L.keyword = std::string(kw);
  std::string_view k = kw;
  if (k.substr(0, 2) == "ST") L.st = true, k.remove_prefix(2);
  if (k.substr(0, 1) == "C") L.c = true, k.remove_prefix(1);
  if (k.substr(0, 1) == "N") L.n = true, k.remove_prefix(1);
  if (k.substr(0, 1) == "4" && k.substr(1) == "OFF")
    throw InputError::at_line(file, line, "4OFF (homogeneous coordinates) is not supported");
  if (k.substr(0, 1) == "n" && k.substr(1) == "OFF")
    throw InputError::at_line(file, line, "nOFF (dimensions other than 3) is not supported");
  if (k != "OFF")
    throw InputError::at_line(file, line,
                              "expected the header keyword OFF (or COFF, NOFF, STOFF, …), got '" + printable(kw) + "'");
  L.fixed = 3 + (L.n ? 3 : 0) + (L.st ? 2 : 0);
  return L;
}

}  // namespace

Mesh parse_off(std::string_view bytes, std::string_view file) {
  if (bytes.empty()) throw InputError::at_file(file, "empty file");
  const std::string_view text = skip_bom(bytes);
  Lines lines(text);
  std::vector<std::string_view> tok;
  std::string_view raw;

  // Header keyword, then the counts on the same line or the next content line.
  auto next_content = [&]() -> bool {
    while (lines.next(raw)) {
      split_blanks(strip_comment(raw), tok);
      if (!tok.empty()) return true;
    }
    return false;
  };
  if (!next_content()) throw InputError::at_line(file, lines.last_line(), "no OFF header (only comments or blanks)");
  const OffLayout layout = parse_off_keyword(tok[0], file, lines.number());
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (!counts.empty() && counts[0] == "BINARY")
    throw InputError::at_line(file, lines.number(), "binary OFF is not supported");
  if (counts.empty()) {
    if (!next_content())
      throw InputError::at_line(file, lines.last_line(), "unexpected end of file: expected the counts 'nv nf ne'");
    counts = tok;
  }
  const std::size_t counts_line = lines.number();
  if (counts.size() != 2 && counts.size() != 3)
    throw InputError::at_line(file, counts_line,
                              "expected the counts 'nv nf ne' (2 or 3 integers), got " + std::to_string(counts.size()) +
                                  " values");
  std::int64_t nv = 0, nf = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    static constexpr std::string_view kNames[3] = {"vertex count", "face count", "edge count"};
    const auto v = parse_int(counts[i]);
    if (!v || *v < 0)
      throw InputError::at_line(file, counts_line,
                                std::string(kNames[i]) + ": expected a non-negative integer, got '" +
                                    printable(counts[i]) + "'");
    if (i < 2 && *v > kMaxCount)
      throw InputError::at_line(file, counts_line, std::string(kNames[i]) + " " + std::to_string(*v) +
                                                       " is more than 2^31-1");
    if (i == 0) nv = *v;
    if (i == 1) nf = *v;
  }
  // A vertex line is at least "0 0 0\n", a face line "3 0 0 0\n" (the last one may lack '\n').
  const std::uint64_t remaining = text.size() - std::min(text.size(), lines.pos());
  const std::uint64_t need = static_cast<std::uint64_t>(nv) * 6 + static_cast<std::uint64_t>(nf) * 8;
  if (need > remaining + 1)
    throw InputError::at_line(file, counts_line,
                              "the header declares " + count_text(nv, "vertex") + " and " + count_text(nf, "face") +
                                  ", more than the remaining " + std::to_string(remaining) + " bytes can hold");

  Mesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(nv));
  mesh.faces.reserve(static_cast<std::size_t>(nf));
  for (std::int64_t i = 0; i < nv; ++i) {
    if (!next_content())
      throw InputError::at_line(file, lines.last_line(),
                                "unexpected end of file: " + count_text(static_cast<std::uint64_t>(i), "vertex") +
                                    " of " + std::to_string(nv) + " read");
    const std::size_t extra = tok.size() - std::min(tok.size(), layout.fixed);
    const bool ok = tok.size() >= layout.fixed && (layout.c ? extra == 3 || extra == 4 : extra == 0);
    if (!ok) {
      const std::string want = layout.c ? std::to_string(layout.fixed + 3) + " or " + std::to_string(layout.fixed + 4)
                                        : std::to_string(layout.fixed);
      throw InputError::at_line(file, lines.number(),
                                "vertex " + std::to_string(i) + ": expected " + want + " values (" +
                                    layout.vertex_text() + " for " + layout.keyword + "), got " +
                                    std::to_string(tok.size()));
    }
    glm::vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = text_coordinate(tok[a], a, i, file, lines.number());
    for (std::size_t t = 3; t < tok.size(); ++t)
      if (!is_number(tok[t]))
        throw InputError::at_line(file, lines.number(),
                                  "vertex " + std::to_string(i) + ": value " + std::to_string(t + 1) +
                                      " is not a number '" + printable(tok[t]) + "'");
    mesh.vertices.push_back(p);
  }
  std::vector<std::int32_t> poly;
  for (std::int64_t f = 0; f < nf; ++f) {
    if (!next_content())
      throw InputError::at_line(file, lines.last_line(),
                                "unexpected end of file: " + count_text(static_cast<std::uint64_t>(f), "face") +
                                    " of " + std::to_string(nf) + " read");
    const std::string face = "face " + std::to_string(f) + ": ";
    const auto k = parse_int(tok[0]);
    if (!k || *k < 0)
      throw InputError::at_line(file, lines.number(),
                                face + "expected a vertex count, got '" + printable(tok[0]) + "'");
    if (*k < 3)
      throw InputError::at_line(file, lines.number(),
                                face + count_text(static_cast<std::uint64_t>(*k), "vertex") +
                                    " (a face needs at least 3)");
    const std::uint64_t given = tok.size() - 1;
    if (given < static_cast<std::uint64_t>(*k))
      throw InputError::at_line(file, lines.number(),
                                face + "expected " + std::to_string(*k) + " indices, got " + std::to_string(given));
    const std::uint64_t colour = given - static_cast<std::uint64_t>(*k);
    if (colour == 2 || colour > 4)
      throw InputError::at_line(file, lines.number(),
                                face + std::to_string(colour) + " values after the " + std::to_string(*k) +
                                    " indices (expected none, or a colour of 1, 3 or 4 values)");
    poly.clear();
    for (std::int64_t j = 0; j < *k; ++j) {
      const std::string_view t = tok[static_cast<std::size_t>(j) + 1];
      const auto ix = parse_int(t);
      if (!ix) throw InputError::at_line(file, lines.number(), face + "bad index '" + printable(t) + "'");
      if (*ix < 0 || *ix >= nv)
        throw InputError::at_line(file, lines.number(),
                                  face + "index " + std::to_string(*ix) + " out of range (" + count_text(nv, "vertex") +
                                      ")");
      poly.push_back(static_cast<std::int32_t>(*ix));
    }
    for (std::size_t t = static_cast<std::size_t>(*k) + 1; t < tok.size(); ++t)
      if (!is_number(tok[t]))
        throw InputError::at_line(file, lines.number(), face + "colour value is not a number '" + printable(tok[t]) + "'");
    if (!append_fan(mesh, poly)) throw InputError::at_line(file, lines.number(), "more than 2^31-1 triangles");
  }
  if (next_content())
    throw InputError::at_line(file, lines.number(),
                              "unexpected content after the last face (the header declares " +
                                  count_text(nf, "face") + ")");
  return mesh;
}

// --- OBJ ----------------------------------------------------------------------------------------

namespace {

// A positive OBJ reference may point forward (to a `v` further down); it is checked once the
// whole file has been read.
struct ForwardRef {
  std::size_t line;
  std::int64_t value;
  int kind;  ///< 0 vertex, 1 texture, 2 normal
};

constexpr std::string_view kRefKinds[3] = {"vertex", "texture coordinate", "normal"};
constexpr std::string_view kRefPlural[3] = {"v", "vt", "vn"};

}  // namespace

Mesh parse_obj(std::string_view bytes, std::string_view file) {
  const std::string_view text = skip_bom(bytes);
  Lines lines(text);
  Mesh mesh;
  std::int64_t counts[3] = {0, 0, 0};  // v, vt, vn seen so far
  std::vector<ForwardRef> forward;
  std::vector<std::string_view> tok;
  std::vector<std::int32_t> poly;
  std::string joined;
  std::string_view raw;

  while (lines.next(raw)) {
    const std::size_t line_no = lines.number();
    std::string_view logical = raw;
    if (!logical.empty() && logical.back() == '\r') logical.remove_suffix(1);
    if (!logical.empty() && logical.back() == '\\') {
      joined.assign(logical.substr(0, logical.size() - 1));
      while (true) {
        if (!lines.next(raw)) break;
        std::string_view more = raw;
        if (!more.empty() && more.back() == '\r') more.remove_suffix(1);
        joined += ' ';
        if (!more.empty() && more.back() == '\\') {
          joined.append(more.substr(0, more.size() - 1));
          continue;
        }
        joined.append(more);
        break;
      }
      logical = joined;
    }
    split_blanks(strip_comment(logical), tok);
    if (tok.empty()) continue;
    const std::string_view kw = tok[0];
    if (kw == "v") {
      const std::size_t n = tok.size() - 1;
      if (n != 3 && n != 4 && n != 6)
        throw InputError::at_line(file, line_no,
                                  "v: expected 3 values (x y z), 4 (x y z w) or 6 (x y z r g b), got " +
                                      std::to_string(n));
      if (counts[0] >= kMaxCount) throw InputError::at_line(file, line_no, "more than 2^31-1 vertices");
      glm::vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = text_coordinate(tok[1 + a], a, counts[0] + 1, file, line_no);
      if (n == 4) {
        const FloatParse w = parse_float(tok[4], NonFinite::kAccept);
        if (!w.ok() || w.value != 1.0f)
          throw InputError::at_line(file, line_no,
                                    "vertex " + std::to_string(counts[0] + 1) + ": weight w = '" + printable(tok[4]) +
                                        "' (only w = 1 is supported)");
      }
      for (std::size_t t = 4; n == 6 && t < tok.size(); ++t)
        if (!is_number(tok[t]))
          throw InputError::at_line(file, line_no,
                                    "vertex " + std::to_string(counts[0] + 1) + ": colour value is not a number '" +
                                        printable(tok[t]) + "'");
      mesh.vertices.push_back(p);
      ++counts[0];
    } else if (kw == "vt") {
      ++counts[1];
    } else if (kw == "vn") {
      ++counts[2];
    } else if (kw == "vp" || kw == "g" || kw == "o" || kw == "s" || kw == "usemtl" || kw == "mtllib") {
      // Not geometry: parameter-space vertices, grouping, smoothing and materials.
    } else if (kw == "f") {
      const std::size_t n = tok.size() - 1;
      if (n < 3)
        throw InputError::at_line(file, line_no,
                                  "f: " + count_text(n, "vertex") + " (a face needs at least 3)");
      poly.clear();
      for (std::size_t r = 1; r < tok.size(); ++r) {
        const std::string_view ref = tok[r];
        // i, i/j, i//k, i/j/k
        std::string_view parts[3];
        std::size_t nparts = 0;
        std::size_t start = 0;
        bool too_many = false;
        while (true) {
          const std::size_t slash = ref.find('/', start);
          if (nparts == 3) {
            too_many = true;
            break;
          }
          parts[nparts++] = ref.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
          if (slash == std::string_view::npos) break;
          start = slash + 1;
        }
        const bool shape_ok = !too_many && !parts[0].empty() && (nparts != 2 || !parts[1].empty()) &&
                              (nparts != 3 || !parts[2].empty());
        if (!shape_ok)
          throw InputError::at_line(file, line_no,
                                    "f: bad vertex reference '" + printable(ref) + "' (expected i, i/j, i//k or i/j/k)");
        std::int32_t vertex_index = 0;
        for (std::size_t p = 0; p < nparts; ++p) {
          if (parts[p].empty()) continue;  // the j of i//k
          const int kind = static_cast<int>(p);
          const auto v = parse_int(parts[p]);
          if (!v || *v == 0)
            throw InputError::at_line(file, line_no,
                                      "f: bad " + std::string(kRefKinds[kind]) + " index '" + printable(parts[p]) +
                                          "' in '" + printable(ref) + "' (indices are nonzero integers)");
          std::int64_t resolved;  // 0-based
          if (*v < 0) {
            resolved = counts[kind] + *v;
            if (resolved < 0)
              throw InputError::at_line(file, line_no,
                                        "f: relative " + std::string(kRefKinds[kind]) + " index " +
                                            std::to_string(*v) + " reaches before the first " +
                                            std::string(kRefPlural[kind]) + " (" + std::to_string(counts[kind]) +
                                            " so far)");
          } else {
            if (*v > kMaxCount)
              throw InputError::at_line(file, line_no,
                                        "f: " + std::string(kRefKinds[kind]) + " index " + std::to_string(*v) +
                                            " is more than 2^31-1");
            resolved = *v - 1;
            if (*v > counts[kind]) forward.push_back({line_no, *v, kind});
          }
          if (kind == 0) vertex_index = static_cast<std::int32_t>(resolved);
        }
        poly.push_back(vertex_index);
      }
      if (!append_fan(mesh, poly)) throw InputError::at_line(file, line_no, "more than 2^31-1 triangles");
    } else {
      throw InputError::at_line(file, line_no,
                                "unsupported OBJ statement '" + printable(kw) +
                                    "' (v and f make the mesh; vt vn vp g o s usemtl mtllib are skipped)");
    }
  }
  for (const ForwardRef& r : forward)
    if (r.value > counts[r.kind])
      throw InputError::at_line(file, r.line,
                                "f: " + std::string(kRefKinds[r.kind]) + " index " + std::to_string(r.value) +
                                    " out of range (the file has " + std::to_string(counts[r.kind]) + " " +
                                    std::string(kRefPlural[r.kind]) + ")");
  return mesh;
}

// --- PLY ----------------------------------------------------------------------------------------

namespace {

enum class PlyType : std::uint8_t { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

struct PlyTypeInfo {
  std::string_view name, alias;
  int size;
  bool is_int;
  std::int64_t lo, hi;  ///< range of an integer type
};

constexpr PlyTypeInfo kPlyTypes[] = {
    {"char", "int8", 1, true, -128, 127},
    {"uchar", "uint8", 1, true, 0, 255},
    {"short", "int16", 2, true, -32768, 32767},
    {"ushort", "uint16", 2, true, 0, 65535},
    {"int", "int32", 4, true, INT32_MIN, INT32_MAX},
    {"uint", "uint32", 4, true, 0, UINT32_MAX},
    {"float", "float32", 4, false, 0, 0},
    {"double", "float64", 8, false, 0, 0},
};

const PlyTypeInfo& info(PlyType t) { return kPlyTypes[static_cast<int>(t)]; }

std::optional<PlyType> ply_type(std::string_view name) {
  for (int i = 0; i < 8; ++i)
    if (kPlyTypes[i].name == name || kPlyTypes[i].alias == name) return static_cast<PlyType>(i);
  return std::nullopt;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  ///< value type (the index type of a list)
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::size_t line = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { kAscii, kLittle, kBig };

// Role of each property in the elements this reader keeps.
enum class Role : std::uint8_t { kSkip, kX, kY, kZ, kIndices };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body = 0;        ///< byte offset of the first byte after end_header
  std::size_t body_line = 0;   ///< number of the end_header line
  int vertex = -1, face = -1;  ///< element indices
  std::vector<std::vector<Role>> roles;
};

PlyHeader parse_ply_header(std::string_view bytes, std::string_view file) {
  PlyHeader h;
  Lines lines(bytes);
  std::string_view raw;
  std::vector<std::string_view> tok;
  auto strip_cr = [](std::string_view s) {
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    return s;
  };
  if (!lines.next(raw) || strip_cr(raw) != "ply")
    throw InputError::at_line(file, 1, "not a PLY file (the first line must be 'ply')");
  bool have_format = false, done = false;
  while (!done && lines.next(raw)) {
    const std::size_t ln = lines.number();
    const std::string_view line = strip_cr(raw);
    split_blanks(line, tok);
    if (tok.empty()) throw InputError::at_line(file, ln, "blank line in the PLY header");
    const std::string_view kw = tok[0];
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "format") {
      if (have_format) throw InputError::at_line(file, ln, "second format line");
      if (tok.size() != 3) throw InputError::at_line(file, ln, "expected 'format TYPE 1.0'");
      if (tok[1] == "ascii") h.format = PlyFormat::kAscii;
      else if (tok[1] == "binary_little_endian") h.format = PlyFormat::kLittle;
      else if (tok[1] == "binary_big_endian") h.format = PlyFormat::kBig;
      else
        throw InputError::at_line(file, ln,
                                  "unknown PLY format '" + printable(tok[1]) +
                                      "' (expected ascii, binary_little_endian or binary_big_endian)");
      if (tok[2] != "1.0") throw InputError::at_line(file, ln, "unsupported PLY version '" + printable(tok[2]) + "'");
      have_format = true;
    } else if (kw == "element") {
      if (!have_format) throw InputError::at_line(file, ln, "element before the format line");
      if (tok.size() != 3) throw InputError::at_line(file, ln, "expected 'element NAME COUNT'");
      std::uint64_t count = 0;
      const auto [end, ec] = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), count);
      if (ec != std::errc() || end != tok[2].data() + tok[2].size())
        throw InputError::at_line(file, ln,
                                  "element " + printable(tok[1]) + ": expected a non-negative integer count, got '" +
                                      printable(tok[2]) + "'");
      for (const PlyElement& e : h.elements)
        if (e.name == tok[1]) throw InputError::at_line(file, ln, "second element '" + printable(tok[1]) + "'");
      h.elements.push_back({std::string(tok[1]), count, ln, {}});
    } else if (kw == "property") {
      if (h.elements.empty()) throw InputError::at_line(file, ln, "property before any element");
      PlyProperty p;
      if (tok.size() >= 2 && tok[1] == "list") {
        if (tok.size() != 5) throw InputError::at_line(file, ln, "expected 'property list COUNT_TYPE TYPE NAME'");
        const auto ct = ply_type(tok[2]);
        const auto it = ply_type(tok[3]);
        if (!ct) throw InputError::at_line(file, ln, "unknown property type '" + printable(tok[2]) + "'");
        if (!it) throw InputError::at_line(file, ln, "unknown property type '" + printable(tok[3]) + "'");
        if (!info(*ct).is_int)
          throw InputError::at_line(file, ln, "list count type '" + printable(tok[2]) + "' is not an integer type");
        p = {std::string(tok[4]), *it, true, *ct};
      } else {
        if (tok.size() != 3) throw InputError::at_line(file, ln, "expected 'property TYPE NAME'");
        const auto t = ply_type(tok[1]);
        if (!t) throw InputError::at_line(file, ln, "unknown property type '" + printable(tok[1]) + "'");
        p = {std::string(tok[2]), *t, false, PlyType::kUInt8};
      }
      for (const PlyProperty& q : h.elements.back().props)
        if (q.name == p.name)
          throw InputError::at_line(file, ln,
                                    "second property '" + printable(p.name) + "' in element " +
                                        printable(h.elements.back().name));
      h.elements.back().props.push_back(p);
    } else if (kw == "end_header") {
      if (tok.size() != 1) throw InputError::at_line(file, ln, "text after end_header");
      if (!have_format) throw InputError::at_line(file, ln, "no format line");
      h.body = lines.pos();
      h.body_line = ln;
      done = true;
    } else {
      throw InputError::at_line(file, ln, "unknown PLY header line '" + printable(line) + "'");
    }
  }
  if (!done) throw InputError::at_line(file, lines.last_line(), "no end_header line");

  h.roles.resize(h.elements.size());
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    if (el.props.empty()) throw InputError::at_line(file, el.line, "element " + printable(el.name) + " has no properties");
    h.roles[e].assign(el.props.size(), Role::kSkip);
    if (el.name == "vertex") {
      h.vertex = static_cast<int>(e);
      for (int a = 0; a < 3; ++a) {
        bool found = false;
        for (std::size_t p = 0; p < el.props.size(); ++p)
          if (el.props[p].name == kAxisNames[a]) {
            if (el.props[p].is_list)
              throw InputError::at_line(file, el.line, "vertex property " + std::string(kAxisNames[a]) + " is a list");
            h.roles[e][p] = static_cast<Role>(static_cast<int>(Role::kX) + a);
            found = true;
          }
        if (!found)
          throw InputError::at_line(file, el.line, "vertex element has no property " + std::string(kAxisNames[a]));
      }
      if (el.count > static_cast<std::uint64_t>(kMaxCount))
        throw InputError::at_line(file, el.line, "vertex count " + std::to_string(el.count) + " is more than 2^31-1");
    } else if (el.name == "face") {
      h.face = static_cast<int>(e);
      int found = -1;
      for (std::size_t p = 0; p < el.props.size(); ++p)
        if (el.props[p].name == "vertex_indices" || el.props[p].name == "vertex_index") {
          if (found >= 0)
            throw InputError::at_line(file, el.line, "face element has both vertex_indices and vertex_index");
          found = static_cast<int>(p);
        }
      if (found < 0) throw InputError::at_line(file, el.line, "face element has no property vertex_indices");
      const PlyProperty& ix = el.props[static_cast<std::size_t>(found)];
      if (!ix.is_list) throw InputError::at_line(file, el.line, "face property " + ix.name + " is not a list");
      if (!info(ix.type).is_int)
        throw InputError::at_line(file, el.line,
                                  "face property " + ix.name + " has index type '" + std::string(info(ix.type).name) +
                                      "', not an integer type");
      h.roles[e][static_cast<std::size_t>(found)] = Role::kIndices;
      if (el.count > static_cast<std::uint64_t>(kMaxCount))
        throw InputError::at_line(file, el.line, "face count " + std::to_string(el.count) + " is more than 2^31-1");
    }
  }
  if (h.vertex < 0) throw InputError::at_line(file, h.body_line, "no vertex element");
  if (h.face < 0) throw InputError::at_line(file, h.body_line, "no face element (a point cloud is not a mesh)");

  // Smallest body the header allows: binary, every scalar and list count; ASCII, one character
  // and one separator per value. Summed in long double, which cannot overflow here.
  long double need = 0.0L;
  for (const PlyElement& el : h.elements) {
    std::uint64_t per = 0;
    for (const PlyProperty& p : el.props)
      per += h.format == PlyFormat::kAscii ? 2 : static_cast<std::uint64_t>(info(p.is_list ? p.count_type : p.type).size);
    need += static_cast<long double>(el.count) * static_cast<long double>(per);
  }
  const std::size_t available = bytes.size() - std::min(bytes.size(), h.body);
  if (need > static_cast<long double>(available) + (h.format == PlyFormat::kAscii ? 1.0L : 0.0L)) {
    std::string what;
    for (const PlyElement& el : h.elements) what += (what.empty() ? "" : ", ") + el.name + " " + std::to_string(el.count);
    char need_text[48];
    std::snprintf(need_text, sizeof need_text, "%.0Lf", need);
    throw InputError::at_line(file, h.body_line,
                              "the element counts (" + what + ") need at least " + need_text + " bytes, but " +
                                  std::to_string(available) + " follow the header");
  }
  return h;
}

// Binary PLY values, checked against the end of the file.
class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, std::size_t pos, bool big, std::string_view file)
      : bytes_(bytes), pos_(pos), big_(big), file_(file) {}

  [[noreturn]] void fail(std::size_t at, const std::string& what, const std::string& message) const {
    throw InputError::at_field(file_, "byte " + std::to_string(at) + " (" + what + ")", message);
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }

  std::uint64_t raw(int size, const std::string& what, std::string_view declared) {
    if (remaining() < static_cast<std::size_t>(size))
      fail(pos_, what, "unexpected end of file (the header declares " + std::string(declared) + ")");
    std::uint64_t v = 0;
    for (int i = 0; i < size; ++i) {
      const std::uint64_t b = static_cast<unsigned char>(bytes_[pos_ + static_cast<std::size_t>(i)]);
      v |= b << (8 * (big_ ? size - 1 - i : i));
    }
    pos_ += static_cast<std::size_t>(size);
    return v;
  }
  std::int64_t integer(PlyType t, const std::string& what, std::string_view declared) {
    const std::uint64_t v = raw(info(t).size, what, declared);
    switch (t) {
      case PlyType::kInt8: return static_cast<std::int8_t>(v);
      case PlyType::kInt16: return static_cast<std::int16_t>(v);
      case PlyType::kInt32: return static_cast<std::int32_t>(v);
      default: return static_cast<std::int64_t>(v);
    }
  }
  double real(PlyType t, const std::string& what, std::string_view declared) {
    if (t == PlyType::kFloat32) return std::bit_cast<float>(static_cast<std::uint32_t>(raw(4, what, declared)));
    if (t == PlyType::kFloat64) return std::bit_cast<double>(raw(8, what, declared));
    return static_cast<double>(integer(t, what, declared));
  }

 private:
  std::string_view bytes_;
  std::size_t pos_;
  bool big_;
  std::string_view file_;
};

// A double (or an integer read as double, exact for every PLY integer type) rounded once to float.
// The same rules as for text: non-finite, overflow and nonzero values that vanish are errors.
std::optional<std::string> to_coordinate(double d, float& out) {
  if (!std::isfinite(d)) return std::string("non-finite coordinate ") + (std::isnan(d) ? "nan" : d > 0 ? "inf" : "-inf");
  const float f = static_cast<float>(d);
  if (std::isinf(f) || (f == 0.0f && d != 0.0)) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    return "value " + std::string(buf) + " out of float range";
  }
  out = f;
  return std::nullopt;
}

Mesh parse_ply_binary(std::string_view bytes, std::string_view file, const PlyHeader& h) {
  BinaryReader in(bytes, h.body, h.format == PlyFormat::kBig, file);
  Mesh mesh;
  const PlyElement& ve = h.elements[static_cast<std::size_t>(h.vertex)];
  const PlyElement& fe = h.elements[static_cast<std::size_t>(h.face)];
  mesh.vertices.reserve(static_cast<std::size_t>(ve.count));
  mesh.faces.reserve(static_cast<std::size_t>(fe.count));
  std::vector<std::int32_t> poly;
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    const std::string declared = count_text(el.count, el.name + " element");
    for (std::uint64_t i = 0; i < el.count; ++i) {
      const std::string what = el.name + " " + std::to_string(i);
      glm::vec3 p(0.0f);
      for (std::size_t q = 0; q < el.props.size(); ++q) {
        const PlyProperty& prop = el.props[q];
        const Role role = h.roles[e][q];
        if (!prop.is_list) {
          const std::size_t at = in.pos();
          if (role == Role::kSkip) {
            in.raw(info(prop.type).size, what, declared);
            continue;
          }
          const int a = static_cast<int>(role) - static_cast<int>(Role::kX);
          const double d = in.real(prop.type, what, declared);
          if (const auto err = to_coordinate(d, p[a])) in.fail(at, what, std::string(kAxisNames[a]) + ": " + *err);
          continue;
        }
        const std::size_t at = in.pos();
        const std::int64_t n = in.integer(prop.count_type, what, declared);
        if (n < 0) in.fail(at, what, prop.name + ": negative list count " + std::to_string(n));
        const std::uint64_t bytes_needed = static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(info(prop.type).size);
        if (bytes_needed > in.remaining())
          in.fail(at, what,
                  prop.name + ": list of " + std::to_string(n) + " values runs past the end of the file");
        if (role == Role::kSkip) {
          for (std::int64_t j = 0; j < n; ++j) in.raw(info(prop.type).size, what, declared);
          continue;
        }
        if (n < 3) in.fail(at, what, count_text(static_cast<std::uint64_t>(n), "vertex") + " (a face needs at least 3)");
        poly.clear();
        for (std::int64_t j = 0; j < n; ++j) {
          const std::size_t iat = in.pos();
          const std::int64_t ix = in.integer(prop.type, what, declared);
          if (ix < 0 || static_cast<std::uint64_t>(ix) >= ve.count)
            in.fail(iat, what, "index " + std::to_string(ix) + " out of range (" + count_text(ve.count, "vertex") + ")");
          poly.push_back(static_cast<std::int32_t>(ix));
        }
        if (!append_fan(mesh, poly)) in.fail(at, what, "more than 2^31-1 triangles");
      }
      if (static_cast<int>(e) == h.vertex) mesh.vertices.push_back(p);
    }
  }
  if (in.remaining() != 0)
    in.fail(in.pos(), "after the last element",
            std::to_string(in.remaining()) + " bytes of data the header does not declare");
  return mesh;
}

Mesh parse_ply_ascii(std::string_view bytes, std::string_view file, const PlyHeader& h) {
  Lines lines(bytes, h.body, h.body_line);
  Mesh mesh;
  const PlyElement& ve = h.elements[static_cast<std::size_t>(h.vertex)];
  const PlyElement& fe = h.elements[static_cast<std::size_t>(h.face)];
  mesh.vertices.reserve(static_cast<std::size_t>(ve.count));
  mesh.faces.reserve(static_cast<std::size_t>(fe.count));
  std::vector<std::string_view> tok;
  std::vector<std::int32_t> poly;
  std::string_view raw;
  auto next_content = [&]() {
    while (lines.next(raw)) {
      split_blanks(raw, tok);
      if (!tok.empty()) return true;
    }
    return false;
  };
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    for (std::uint64_t i = 0; i < el.count; ++i) {
      const std::string what = el.name + " " + std::to_string(i) + ": ";
      if (!next_content())
        throw InputError::at_line(file, lines.last_line(),
                                  "unexpected end of file: " + std::to_string(i) + " of " + std::to_string(el.count) +
                                      " " + el.name + " read");
      const std::size_t ln = lines.number();
      std::size_t t = 0;
      auto take = [&](const PlyProperty& prop) -> std::string_view {
        if (t >= tok.size()) throw InputError::at_line(file, ln, what + "missing value for property " + prop.name);
        return tok[t++];
      };
      auto integer = [&](std::string_view s, PlyType type, const PlyProperty& prop) -> std::int64_t {
        const auto v = parse_int(s);
        const PlyTypeInfo& ti = info(type);
        if (!v)
          throw InputError::at_line(file, ln,
                                    what + prop.name + ": expected an integer (" + std::string(ti.name) + "), got '" +
                                        printable(s) + "'");
        if (*v < ti.lo || *v > ti.hi)
          throw InputError::at_line(file, ln,
                                    what + prop.name + ": " + std::to_string(*v) + " out of range for " +
                                        std::string(ti.name));
        return *v;
      };
      auto skip_value = [&](std::string_view s, PlyType type, const PlyProperty& prop) {
        if (info(type).is_int) {
          integer(s, type, prop);
        } else if (!is_number(s)) {
          throw InputError::at_line(file, ln, what + prop.name + ": not a number '" + printable(s) + "'");
        }
      };
      glm::vec3 p(0.0f);
      for (std::size_t q = 0; q < el.props.size(); ++q) {
        const PlyProperty& prop = el.props[q];
        const Role role = h.roles[e][q];
        if (!prop.is_list) {
          const std::string_view s = take(prop);
          if (role == Role::kSkip) {
            skip_value(s, prop.type, prop);
            continue;
          }
          const int a = static_cast<int>(role) - static_cast<int>(Role::kX);
          if (info(prop.type).is_int) {
            const std::int64_t v = integer(s, prop.type, prop);
            p[a] = static_cast<float>(v);
          } else {
            p[a] = text_coordinate(s, a, static_cast<std::int64_t>(i), file, ln);
          }
          continue;
        }
        const std::int64_t n = integer(take(prop), prop.count_type, prop);
        if (n < 0) throw InputError::at_line(file, ln, what + prop.name + ": negative list count " + std::to_string(n));
        if (static_cast<std::uint64_t>(n) > tok.size() - t)
          throw InputError::at_line(file, ln,
                                    what + prop.name + ": list of " + std::to_string(n) + " values, but only " +
                                        std::to_string(tok.size() - t) + " on the line");
        if (role == Role::kSkip) {
          for (std::int64_t j = 0; j < n; ++j) skip_value(take(prop), prop.type, prop);
          continue;
        }
        if (n < 3)
          throw InputError::at_line(file, ln,
                                    what + count_text(static_cast<std::uint64_t>(n), "vertex") +
                                        " (a face needs at least 3)");
        poly.clear();
        for (std::int64_t j = 0; j < n; ++j) {
          const std::int64_t ix = integer(take(prop), prop.type, prop);
          if (ix < 0 || static_cast<std::uint64_t>(ix) >= ve.count)
            throw InputError::at_line(file, ln,
                                      what + "index " + std::to_string(ix) + " out of range (" +
                                          count_text(ve.count, "vertex") + ")");
          poly.push_back(static_cast<std::int32_t>(ix));
        }
        if (!append_fan(mesh, poly)) throw InputError::at_line(file, ln, "more than 2^31-1 triangles");
      }
      if (t != tok.size())
        throw InputError::at_line(file, ln,
                                  what + count_text(tok.size() - t, "value") +
                                      " after the last property (each element is one line)");
      if (static_cast<int>(e) == h.vertex) mesh.vertices.push_back(p);
    }
  }
  if (next_content())
    throw InputError::at_line(file, lines.number(), "unexpected content after the last element");
  return mesh;
}

}  // namespace

Mesh parse_ply(std::string_view bytes, std::string_view file) {
  if (bytes.empty()) throw InputError::at_file(file, "empty file");
  const PlyHeader h = parse_ply_header(bytes, file);
  return h.format == PlyFormat::kAscii ? parse_ply_ascii(bytes, file, h) : parse_ply_binary(bytes, file, h);
}

Mesh load_off(const std::filesystem::path& path) { return parse_off(read_bytes(path), path.string()); }
Mesh load_obj(const std::filesystem::path& path) { return parse_obj(read_bytes(path), path.string()); }
Mesh load_ply(const std::filesystem::path& path) { return parse_ply(read_bytes(path), path.string()); }

Mesh load_mesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (ext == ".off") return load_off(path);
  if (ext == ".obj") return load_obj(path);
  if (ext == ".ply") return load_ply(path);
  throw InputError::at_file(path.string(), ext.empty() ? "mesh file has no extension (expected .off, .obj or .ply)"
                                                       : "unknown mesh file extension '" + printable(ext) +
                                                             "' (expected .off, .obj or .ply)");
}

std::optional<std::string> cgal_mesh_dir() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v == nullptr ? std::string() : std::string(v);
  };
  std::filesystem::path cache;
  if (const std::string c = env("ISECT_MESH_CACHE"); !c.empty()) {
    cache = c;
  } else if (const std::string x = env("XDG_CACHE_HOME"); !x.empty() && x.front() == '/') {
    // The XDG spec says to ignore a relative XDG_CACHE_HOME.
    cache = std::filesystem::path(x) / "isect" / "cgal";
  } else if (const std::string home = env("HOME"); !home.empty()) {
    cache = std::filesystem::path(home) / ".cache" / "isect" / "cgal";
  } else {
    return std::nullopt;
  }
  const std::filesystem::path dir = cache / "data" / "meshes";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  return dir.string();
}

}  // namespace isect::io
