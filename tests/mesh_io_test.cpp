// Tests of the mesh loaders (isect/io/mesh_io.h) and of triangles, quads and meshes in scene JSON.
//
// Files are written to a fresh temporary directory per test. Error messages are checked word for
// word, like the other readers' (tests/io_test.cpp). Randomized round trips use fixed seeds and
// print the seed. The CGAL demo meshes are used when scripts/fetch-meshes.sh has put them in the
// cache; otherwise those tests skip and say how to fetch them.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <new>
#include <random>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

#include "isect/io/float_text.h"
#include "isect/io/mesh_io.h"
#include "isect/io/scene_json.h"

// The largest single allocation since the last reset: the huge-count tests check that a loader
// never reserves what a header claims before checking it against the file size.
// Out of line, so that GCC does not see malloc() meet delete or new meet free()
// (-Wmismatched-new-delete).
namespace {
std::atomic<std::size_t> g_largest_allocation{0};
}  // namespace

[[gnu::noinline]] void* operator new(std::size_t n) {
  std::size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
  while (n > seen && !g_largest_allocation.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace isect::io {
namespace {

namespace fs = std::filesystem;

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A directory of its own for each test, removed afterwards.
class MeshFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("isect-mesh-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, std::string_view bytes) const {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p.string();
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

// Floats from every binade a mesh might use, written and read back.
Mesh random_mesh(unsigned seed, int vertices, int faces) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> any;
  Mesh m;
  while (static_cast<int>(m.vertices.size()) < vertices) {
    glm::vec3 p;
    for (int a = 0; a < 3; ++a) {
      float f;
      do f = std::bit_cast<float>(any(rng));
      while (!std::isfinite(f));
      p[a] = f;
    }
    m.vertices.push_back(p);
  }
  std::uniform_int_distribution<std::int32_t> ix(0, vertices - 1);
  for (int f = 0; f < faces; ++f) m.faces.push_back({ix(rng), ix(rng), ix(rng)});
  return m;
}

void expect_same(const Mesh& got, const Mesh& want, const std::string& what) {
  ASSERT_EQ(got.vertices.size(), want.vertices.size()) << what;
  ASSERT_EQ(got.faces.size(), want.faces.size()) << what;
  for (std::size_t i = 0; i < want.vertices.size(); ++i)
    for (int a = 0; a < 3; ++a)
      ASSERT_EQ(bits(got.vertices[i][a]), bits(want.vertices[i][a]))
          << what << ": vertex " << i << " axis " << a << " got " << std::hexfloat << got.vertices[i][a] << " want "
          << want.vertices[i][a];
  for (std::size_t f = 0; f < want.faces.size(); ++f) ASSERT_EQ(got.faces[f], want.faces[f]) << what << ": face " << f;
}

using Faces = std::vector<std::array<std::int32_t, 3>>;

// ---------------------------------------------------------------------------------------------
// OFF

TEST_F(MeshFiles, OffRoundTripsEveryFloat) {
  const unsigned seed = 11u;
  const Mesh m = random_mesh(seed, 300, 500);
  std::string text = "# written by the test\nOFF\n" + std::to_string(m.vertices.size()) + " " +
                     std::to_string(m.faces.size()) + " 0\n";
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    // Shortest decimals and hex floats: both are float text.
    const FloatFormat f = i % 2 ? FloatFormat::kHex : FloatFormat::kShortest;
    text += format_float(m.vertices[i].x, f) + " " + format_float(m.vertices[i].y, f) + "\t" +
            format_float(m.vertices[i].z, f) + (i % 7 == 0 ? "  # a comment\n" : "\n");
    if (i % 50 == 0) text += "\n";
  }
  for (const auto& f : m.faces)
    text += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\r\n";
  const std::string path = write("m.off", text);
  expect_same(load_off(path), m, "seed " + std::to_string(seed));
  expect_same(load_mesh(path), m, "load_mesh, seed " + std::to_string(seed));
}

TEST_F(MeshFiles, OffHeaderVariantsAndAttributes) {
  // Counts on the keyword's line, colours on vertices (3 or 4 values) and on faces (1, 3, 4).
  const std::string coff =
      "COFF 4 3\n"
      "0 0 0 1 0 0\n"
      "1 0 0 0 1 0 1\n"
      "0 1 0 255 255 255 255\n"
      "0 0 1 0.5 0.5 0.5#no blank before the comment\n"
      "3 0 1 2 7\n"
      "3 0 1 3 1 0 0\n"
      "3 0 2 3 1 0 0 1\n";
  const Mesh c = load_off(write("c.off", coff));
  EXPECT_EQ(c.vertices.size(), 4u);
  EXPECT_EQ(c.faces, (Faces{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}}));
  EXPECT_EQ(c.vertices[3], glm::vec3(0, 0, 1));
  // Normals and texture coordinates.
  const Mesh n = load_off(write("n.off", "STNOFF\n3 1 0\n1 2 3 0 0 1 0.5 0.5\n4 5 6 0 0 1 0 0\n7 8 9 0 0 1 1 1\n3 2 1 0\n"));
  EXPECT_EQ(n.vertices[2], glm::vec3(7, 8, 9));
  EXPECT_EQ(n.faces, (Faces{{2, 1, 0}}));
  // No faces at all is a valid (empty) mesh.
  EXPECT_EQ(load_off(write("e.off", "OFF\n0 0 0\n")).faces.size(), 0u);
  // A byte-order mark is not content.
  EXPECT_EQ(load_off(write("bom.off", "\xEF\xBB\xBFOFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")).faces.size(), 1u);
}

TEST_F(MeshFiles, PolygonsAreFanTriangulated) {
  const std::string off = "OFF\n6 2 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 2 0\n-1 1 0\n5 0 1 2 3 4\n6 5 4 3 2 1 0\n";
  const Faces want = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {5, 4, 3}, {5, 3, 2}, {5, 2, 1}, {5, 1, 0}};
  EXPECT_EQ(load_off(write("p.off", off)).faces, want);
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 2 0\nv -1 1 0\nf 1 2 3 4 5\nf 6 5 4 3 2 1\n";
  EXPECT_EQ(load_obj(write("p.obj", obj)).faces, want);
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 2 0\n-1 1 0\n5 0 1 2 3 4\n6 5 4 3 2 1 0\n";
  EXPECT_EQ(load_ply(write("p.ply", ply)).faces, want);
}

TEST_F(MeshFiles, OffErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    const char* error;  // after "DIR/bad.off"
  };
  const Case cases[] = {
      {"", ": empty file"},
      {"# only a comment\n\n", ":2: no OFF header (only comments or blanks)"},
      {"PLY\n", ":1: expected the header keyword OFF (or COFF, NOFF, STOFF, …), got 'PLY'"},
      {"4OFF\n", ":1: 4OFF (homogeneous coordinates) is not supported"},
      {"nOFF\n", ":1: nOFF (dimensions other than 3) is not supported"},
      {"OFF BINARY\n", ":1: binary OFF is not supported"},
      {"OFF\n", ":1: unexpected end of file: expected the counts 'nv nf ne'"},
      {"OFF\n3\n", ":2: expected the counts 'nv nf ne' (2 or 3 integers), got 1 values"},
      {"OFF\n3 x 0\n", ":2: face count: expected a non-negative integer, got 'x'"},
      {"OFF\n-3 1 0\n", ":2: vertex count: expected a non-negative integer, got '-3'"},
      {"OFF\n3 1 -1\n", ":2: edge count: expected a non-negative integer, got '-1'"},
      {"OFF\n3000000000 1 0\n", ":2: vertex count 3000000000 is more than 2^31-1"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n", ":2: the header declares 3 vertices and 1 face, more than the remaining 12 bytes can hold"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0 0\n3 0 1 2\n", ":5: vertex 2: expected 3 values (x y z for OFF), got 4"},
      {"COFF\n3 1 0\n0 0 0\n1 0 0 1 1 1\n0 1 0 1 1 1\n3 0 1 2\n",
       ":3: vertex 0: expected 6 or 7 values (x y z r g b [a] for COFF), got 3"},
      {"OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", ":4: vertex 1: y: not a number 'x'"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 nan\n3 0 1 2\n", ":5: vertex 2: z: non-finite coordinate 'nan'"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n-inf 1 0\n3 0 1 2\n", ":5: vertex 2: x: non-finite coordinate '-inf'"},
      {"OFF\n3 1 0\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n", ":4: vertex 1: x: out of float range '1e39'"},
      {"COFF\n3 1 0\n0 0 0 1 1 red\n1 0 0 1 1 1\n0 1 0 1 1 1\n3 0 1 2\n", ":3: vertex 0: value 6 is not a number 'red'"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", ":6: face 0: index 3 out of range (3 vertices)"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", ":6: face 0: index -1 out of range (3 vertices)"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", ":6: face 0: bad index '1.5'"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1    \n", ":6: face 0: 2 vertices (a face needs at least 3)"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1   \n", ":6: face 0: expected 3 indices, got 2"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nx 0 1 2\n", ":6: face 0: expected a vertex count, got 'x'"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1\n",
       ":6: face 0: 2 values after the 3 indices (expected none, or a colour of 1, 3 or 4 values)"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1 1 1 1\n",
       ":6: face 0: 5 values after the 3 indices (expected none, or a colour of 1, 3 or 4 values)"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 a b c\n", ":6: face 0: colour value is not a number 'a'"},
      {"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n           \n", ":7: unexpected end of file: 1 face of 2 read"},
      {"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n           \n  \n", ":7: unexpected end of file: 3 vertices of 4 read"},
      // prim.off in the CGAL data has one face line more than its header says.
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 0\n",
       ":7: unexpected content after the last face (the header declares 1 face)"},
  };
  const std::string path = write("bad.off", "");
  for (const Case& c : cases) {
    write("bad.off", c.text);
    const std::string got = error_of([&] { load_off(path); });
    EXPECT_EQ(got, path + c.error) << c.text;
    EXPECT_EQ(got.find('\n'), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST_F(MeshFiles, ObjEveryFaceFormAndRelativeIndices) {
  const std::string obj =
      "# a comment\n"
      "mtllib scene.mtl\n"
      "o thing\n"
      "g part one\n"
      "s off\n"
      "usemtl red\n"
      "v 0 0 0\n"
      "v 1 0 0 1\n"
      "v 0x1p-1 0x1.8p+0 0\n"
      "v 0 0 1 0.5 0.5 0.5\n"
      "vt 0 0\nvt 1 0\nvt 1 1\n"
      "vn 0 0 1\nvn 0 1 0\n"
      "vp 0.5\n"
      "f 1 2 3\n"
      "f 1/1 2/2 3/3\n"
      "f 1//1 2//2 4//1\n"
      "f 1/1/1 2/2/2 3/3/1 4/1/2\n"
      "f -4 -3 -2\n"
      "f -1/-1/-1 -2/-2/-2 -3/-3/-1\n"
      "f 1 \\\n  2 \\\r\n 4   # continued lines\n"
      "v 5 5 5\n"
      "f -1 1 2\n";
  const Mesh m = load_obj(write("all.obj", obj));
  ASSERT_EQ(m.vertices.size(), 5u);
  EXPECT_EQ(bits(m.vertices[2].x), bits(0.5f));
  EXPECT_EQ(bits(m.vertices[2].y), bits(1.5f));
  EXPECT_EQ(m.vertices[4], glm::vec3(5, 5, 5));
  const Faces want = {{0, 1, 2}, {0, 1, 2}, {0, 1, 3}, {0, 1, 2}, {0, 2, 3}, {0, 1, 2},
                      {3, 2, 1}, {0, 1, 3}, {4, 0, 1}};
  EXPECT_EQ(m.faces, want);
  // A positive index may name a vertex defined further down.
  EXPECT_EQ(load_obj(write("fwd.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")).faces, (Faces{{0, 1, 2}}));
  EXPECT_EQ(load_obj(write("empty.obj", "")).vertices.size(), 0u);
}

TEST_F(MeshFiles, ObjRoundTripsEveryFloat) {
  const unsigned seed = 12u;
  const Mesh m = random_mesh(seed, 200, 300);
  std::string text;
  for (const auto& v : m.vertices)
    text += "v " + format_float(v.x) + " " + format_float(v.y) + " " + format_float(v.z) + "\n";
  for (const auto& f : m.faces)
    text += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
  expect_same(load_obj(write("r.obj", text)), m, "seed " + std::to_string(seed));
}

TEST_F(MeshFiles, ObjErrorsNameFileAndLine) {
  struct Case {
    const char* text;
    const char* error;
  };
  const Case cases[] = {
      {"v 0 0 0\nl 1 2\n", ":2: unsupported OBJ statement 'l' (v and f make the mesh; vt vn vp g o s usemtl mtllib are skipped)"},
      {"p 1\n", ":1: unsupported OBJ statement 'p' (v and f make the mesh; vt vn vp g o s usemtl mtllib are skipped)"},
      {"curv 0 1 1 2\n",
       ":1: unsupported OBJ statement 'curv' (v and f make the mesh; vt vn vp g o s usemtl mtllib are skipped)"},
      {"v 0 0\n", ":1: v: expected 3 values (x y z), 4 (x y z w) or 6 (x y z r g b), got 2"},
      {"v 0 0 0 1 1\n", ":1: v: expected 3 values (x y z), 4 (x y z w) or 6 (x y z r g b), got 5"},
      {"v 0 0 0 2\n", ":1: vertex 1: weight w = '2' (only w = 1 is supported)"},
      {"v 0 0 0\nv 0 q 0\n", ":2: vertex 2: y: not a number 'q'"},
      {"v 0 0 0\nv 0 0 inf\n", ":2: vertex 2: z: non-finite coordinate 'inf'"},
      {"v 0 0 0 1 1 x\n", ":1: vertex 1: colour value is not a number 'x'"},
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", ":3: f: 2 vertices (a face needs at least 3)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", ":4: f: bad vertex index '0' in '0' (indices are nonzero integers)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 a\n", ":4: f: bad vertex index 'a' in 'a' (indices are nonzero integers)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/\n", ":4: f: bad vertex reference '3/' (expected i, i/j, i//k or i/j/k)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3//\n", ":4: f: bad vertex reference '3//' (expected i, i/j, i//k or i/j/k)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 /1\n", ":4: f: bad vertex reference '/1' (expected i, i/j, i//k or i/j/k)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n",
       ":4: f: bad vertex reference '3/1/1/1' (expected i, i/j, i//k or i/j/k)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4: f: vertex index 4 out of range (the file has 3 v)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n",
       ":4: f: relative vertex index -4 reaches before the first v (3 so far)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
       ":5: f: texture coordinate index 2 out of range (the file has 1 vt)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", ":4: f: normal index 1 out of range (the file has 0 vn)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//-1 2 3\n", ":4: f: relative normal index -1 reaches before the first vn (0 so far)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9999999999\n", ":4: f: vertex index 9999999999 is more than 2^31-1"},
      // The error is reported at the line where the continued statement starts.
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n 2 \\\n 7\n", ":4: f: vertex index 7 out of range (the file has 3 v)"},
  };
  const std::string path = write("bad.obj", "");
  for (const Case& c : cases) {
    write("bad.obj", c.text);
    EXPECT_EQ(error_of([&] { load_obj(path); }), path + c.error) << c.text;
  }
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class Endian { kLittle, kBig };

// Appends the bytes of v in the given order.
template <class T>
void put(std::string& out, T v, Endian e) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (e == Endian::kBig) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// A mesh as a PLY file with distracting extra properties and an extra element, coordinates as
// T (float or double), face lists as (CountT, IndexT). Returns the mesh the loader must produce.
template <class T, class CountT, class IndexT>
std::string ply_file(const std::vector<std::array<T, 3>>& vertices, const std::vector<std::vector<std::int32_t>>& faces,
                     std::string_view format, Endian e) {
  const bool ascii = format == "ascii";
  auto type_name = [](auto v) -> std::string {
    using V = decltype(v);
    if constexpr (std::is_same_v<V, float>) return "float";
    if constexpr (std::is_same_v<V, double>) return "double";
    if constexpr (std::is_same_v<V, std::uint8_t>) return "uchar";
    if constexpr (std::is_same_v<V, std::int8_t>) return "int8";
    if constexpr (std::is_same_v<V, std::uint16_t>) return "uint16";
    if constexpr (std::is_same_v<V, std::int16_t>) return "short";
    if constexpr (std::is_same_v<V, std::uint32_t>) return "uint";
    return "int";
  };
  std::string s = "ply\r\nformat " + std::string(format) + " 1.0\n";
  s += "comment written by mesh_io_test\nobj_info nothing\n";
  s += "element vertex " + std::to_string(vertices.size()) + "\n";
  s += "property uchar red\n";
  s += "property " + type_name(T{}) + " x\nproperty " + type_name(T{}) + " y\n";
  s += "property list uchar float weights\n";
  s += "property " + type_name(T{}) + " z\nproperty double confidence\n";
  s += "element face " + std::to_string(faces.size()) + "\n";
  s += "property int material\n";
  s += "property list " + type_name(CountT{}) + " " + type_name(IndexT{}) + " vertex_indices\n";
  s += "property list uint8 float texcoord\n";
  s += "element edge 2\nproperty int vertex1\nproperty int vertex2\n";
  s += "end_header\n";
  auto num = [&](auto v) {
    if (ascii) {
      using V = decltype(v);
      if constexpr (std::is_floating_point_v<V>) {
        char b[64];
        std::snprintf(b, sizeof b, "%.17g ", static_cast<double>(v));
        s += b;
      } else {
        s += std::to_string(static_cast<std::int64_t>(v)) + " ";
      }
    } else {
      put(s, v, e);
    }
  };
  auto end_line = [&] {
    if (ascii) s.back() = '\n';
  };
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    num(static_cast<std::uint8_t>(i % 256));
    num(vertices[i][0]);
    num(vertices[i][1]);
    num(static_cast<std::uint8_t>(i % 3));
    for (std::size_t k = 0; k < i % 3; ++k) num(0.25f * static_cast<float>(k));
    num(vertices[i][2]);
    num(1.0 / 3.0);
    end_line();
  }
  for (std::size_t f = 0; f < faces.size(); ++f) {
    num(static_cast<std::int32_t>(-static_cast<std::int32_t>(f)));
    num(static_cast<CountT>(faces[f].size()));
    for (std::int32_t ix : faces[f]) num(static_cast<IndexT>(ix));
    num(static_cast<std::uint8_t>(2));
    num(0.5f);
    num(0.75f);
    end_line();
  }
  for (int k = 0; k < 2; ++k) {
    num(static_cast<std::int32_t>(k));
    num(static_cast<std::int32_t>(k + 1));
    end_line();
  }
  return s;
}

template <class T>
std::vector<std::array<T, 3>> random_points(unsigned seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1e6, 1e6);
  std::vector<std::array<T, 3>> p(static_cast<std::size_t>(n));
  for (auto& v : p)
    for (T& c : v) c = static_cast<T>(coord(rng));
  return p;
}

std::vector<std::vector<std::int32_t>> random_polygons(unsigned seed, int n, int vertices) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int32_t> ix(0, vertices - 1);
  std::uniform_int_distribution<int> size(3, 6);
  std::vector<std::vector<std::int32_t>> faces(static_cast<std::size_t>(n));
  for (auto& f : faces) {
    f.resize(static_cast<std::size_t>(size(rng)));
    for (auto& i : f) i = ix(rng);
  }
  return faces;
}

Faces fan(const std::vector<std::vector<std::int32_t>>& polys) {
  Faces out;
  for (const auto& p : polys)
    for (std::size_t j = 1; j + 1 < p.size(); ++j) out.push_back({p[0], p[j], p[j + 1]});
  return out;
}

template <class T>
Mesh expected_ply_mesh(const std::vector<std::array<T, 3>>& v, const std::vector<std::vector<std::int32_t>>& faces,
                       bool ascii) {
  Mesh m;
  for (const auto& p : v) {
    glm::vec3 q;
    for (int a = 0; a < 3; ++a) {
      if (ascii) {
        // The loader rounds the text once, as parse_float does.
        char b[64];
        std::snprintf(b, sizeof b, "%.17g", static_cast<double>(p[static_cast<std::size_t>(a)]));
        q[a] = parse_float(b).value;
      } else {
        q[a] = static_cast<float>(p[static_cast<std::size_t>(a)]);
      }
    }
    m.vertices.push_back(q);
  }
  m.faces = fan(faces);
  return m;
}

TEST_F(MeshFiles, PlyEveryFormatAndTypeRoundTrips) {
  const unsigned seed = 13u;
  const auto pf = random_points<float>(seed, 120);
  const auto pd = random_points<double>(seed + 1, 120);
  const auto faces = random_polygons(seed + 2, 200, 120);
  const std::string s = "seed " + std::to_string(seed);
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    const bool ascii = std::string_view(format) == "ascii";
    const Endian e = std::string_view(format) == "binary_big_endian" ? Endian::kBig : Endian::kLittle;
    const std::string what = s + " " + format;
    expect_same(load_ply(write("f.ply", ply_file<float, std::uint8_t, std::int32_t>(pf, faces, format, e))),
                expected_ply_mesh(pf, faces, ascii), what + " float/uchar/int");
    expect_same(load_ply(write("d.ply", ply_file<double, std::int32_t, std::uint32_t>(pd, faces, format, e))),
                expected_ply_mesh(pd, faces, ascii), what + " double/int/uint");
    expect_same(load_ply(write("s.ply", ply_file<float, std::uint16_t, std::uint16_t>(pf, faces, format, e))),
                expected_ply_mesh(pf, faces, ascii), what + " float/ushort/ushort");
  }
}

TEST_F(MeshFiles, PlyDoublesAndIntegersRoundOnceToFloat) {
  // 1 + 2^-24 + 2^-52 lies just above the midpoint of 1 and 1 + 2^-23: one rounding goes up (any
  // earlier rounding to fewer bits would leave the tie, which goes to even, 1).
  const double d = 1.0 + 0x1p-24 + 0x1p-52;
  std::string body;
  for (double v : {d, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0}) put(body, v, Endian::kLittle);
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string face;
  put(face, std::uint8_t{3}, Endian::kLittle);
  for (std::int32_t i : {0, 1, 2}) put(face, i, Endian::kLittle);
  const Mesh m = load_ply(write("d.ply", head + body + face));
  EXPECT_EQ(bits(m.vertices[0].x), bits(0x1.000002p+0f));
  // Integer coordinates: 16777217 is not a float; it rounds to even (16777216).
  const std::string ints =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty int x\nproperty short y\nproperty uchar z\n"
      "element face 1\nproperty list uchar uint vertex_index\nend_header\n"
      "16777217 -32768 255\n0 0 0\n1 1 1\n3 0 1 2\n";
  const Mesh n = load_ply(write("i.ply", ints));
  EXPECT_EQ(n.vertices[0], glm::vec3(16777216.0f, -32768.0f, 255.0f));
  EXPECT_EQ(n.faces, (Faces{{0, 1, 2}}));
  // Zero faces is fine (b9.ply in the CGAL data); no face element at all is not.
  EXPECT_EQ(load_ply(write("z.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
                                    "end_header\n1 2 3\n"))
                .vertices.size(),
            1u);
}

TEST_F(MeshFiles, PlyHeaderErrorsNameTheLine) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::string fl = "element face 1\nproperty list uchar int vertex_indices\n";
  struct Case {
    std::string text;
    const char* error;
  };
  const Case cases[] = {
      {"", ": empty file"},
      {"off\n", ":1: not a PLY file (the first line must be 'ply')"},
      {"ply\nformat ascii 2.0\n", ":2: unsupported PLY version '2.0'"},
      {"ply\nformat binary 1.0\n",
       ":2: unknown PLY format 'binary' (expected ascii, binary_little_endian or binary_big_endian)"},
      {"ply\nformat ascii\n", ":2: expected 'format TYPE 1.0'"},
      {"ply\nformat ascii 1.0\nformat ascii 1.0\n", ":3: second format line"},
      {"ply\nelement vertex 3\n", ":2: element before the format line"},
      {"ply\nformat ascii 1.0\nelement vertex -3\n",
       ":3: element vertex: expected a non-negative integer count, got '-3'"},
      {"ply\nformat ascii 1.0\nelement vertex\n", ":3: expected 'element NAME COUNT'"},
      {"ply\nformat ascii 1.0\nproperty float x\n", ":3: property before any element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\n", ":4: unknown property type 'real'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float\n", ":4: expected 'property TYPE NAME'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar vertex_indices\n",
       ":4: expected 'property list COUNT_TYPE TYPE NAME'"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n",
       ":4: list count type 'float' is not an integer type"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty double x\n",
       ":5: second property 'x' in element vertex"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "element vertex 1\n", ":7: second element 'vertex'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n\n", ":4: blank line in the PLY header"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nend_header junk\n", ":4: text after end_header"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "color red\n", ":7: unknown PLY header line 'color red'"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz, ":6: no end_header line"},
      {"ply\nend_header\n", ":2: no format line"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n" + fl + "end_header\n",
       ":3: vertex element has no property z"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\n" +
           fl + "end_header\n",
       ":3: vertex property x is a list"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "element face 1\nproperty int vertex_indices\nend_header\n",
       ":7: face property vertex_indices is not a list"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz +
           "element face 1\nproperty list uchar float vertex_indices\nend_header\n",
       ":7: face property vertex_indices has index type 'float', not an integer type"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "element face 1\nproperty list uchar int vertices\nend_header\n",
       ":7: face element has no property vertex_indices"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz +
           "element face 1\nproperty list uchar int vertex_index\nproperty list uchar int vertex_indices\nend_header\n",
       ":7: face element has both vertex_indices and vertex_index"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + "end_header\n1 2 3\n",
       ":7: no face element (a point cloud is not a mesh)"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n3 0 0 0\n",
       ":5: no vertex element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + xyz + fl + "element empty 4\nend_header\n",
       ":9: element empty has no properties"},
      {"ply\nformat ascii 1.0\nelement vertex 2147483648\n" + xyz + fl + "end_header\n",
       ":3: vertex count 2147483648 is more than 2^31-1"},
  };
  const std::string path = write("bad.ply", "");
  for (const Case& c : cases) {
    write("bad.ply", c.text);
    EXPECT_EQ(error_of([&] { load_ply(path); }), path + c.error) << c.text;
  }
}

TEST_F(MeshFiles, PlyAsciiBodyErrorsNameTheLine) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";  // 10 lines
  const std::string v = "0 0 0 1\n1 0 0 1\n";  // lines 11, 12
  struct Case {
    std::string body;
    const char* error;
  };
  const Case cases[] = {
      {v + "0 1 0 1\n3 0 1 3\n", ":14: face 0: index 3 out of range (3 vertices)"},
      {v + "0 1 0 1\n3 0 1 -1\n", ":14: face 0: index -1 out of range (3 vertices)"},
      {v + "0 1 0 1\n2 0 1\n", ":14: face 0: 2 vertices (a face needs at least 3)"},
      {v + "0 1 0 1\n3 0 1\n", ":14: face 0: vertex_indices: list of 3 values, but only 2 on the line"},
      {v + "0 1 0 1\n256 0 1 2\n", ":14: face 0: vertex_indices: 256 out of range for uchar"},
      {v + "0 1 0 1\n3 0 1 2 9\n", ":14: face 0: 1 value after the last property (each element is one line)"},
      {v + "0 1 0 1\n3 0 1 2\n3 0 1 2\n", ":15: unexpected content after the last element"},
      {v + "0 1 0 1\n3 0 1.0 2\n", ":14: face 0: vertex_indices: expected an integer (int), got '1.0'"},
      {v + "0 1 0\n3 0 1 2\n", ":13: vertex 2: missing value for property red"},
      {v + "0 1 0 300\n3 0 1 2\n", ":13: vertex 2: red: 300 out of range for uchar"},
      {v + "0 nan 0 1\n3 0 1 2\n", ":13: vertex 2: y: non-finite coordinate 'nan'"},
      {v + "0 1 zero 1\n3 0 1 2\n", ":13: vertex 2: z: not a number 'zero'"},
      {v + "0 1 0 1                 \n", ":13: unexpected end of file: 0 of 1 face read"},
      {v, ":10: the element counts (vertex 3, face 1) need at least 26 bytes, but 16 follow the header"},
  };
  const std::string path = write("bad.ply", "");
  for (const Case& c : cases) {
    write("bad.ply", head + c.body);
    EXPECT_EQ(error_of([&] { load_ply(path); }), path + c.error) << c.body;
  }
}

TEST_F(MeshFiles, PlyBinaryErrorsNameByteAndElement) {
  const std::string head =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t h = head.size();
  auto verts = [](float bad_y) {
    std::string s;
    for (float f : {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, bad_y, 0.0f}) put(s, f, Endian::kBig);
    return s;
  };
  auto face = [](std::uint8_t n, std::vector<std::int32_t> ix) {
    std::string s;
    put(s, n, Endian::kBig);
    for (std::int32_t i : ix) put(s, i, Endian::kBig);
    return s;
  };
  struct Case {
    std::string body;
    std::string error;
  };
  const std::string b = " byte ";
  const Case cases[] = {
      {verts(1.0f) + face(3, {0, 1, 3}), b + std::to_string(h + 36 + 9) + " (face 0): index 3 out of range (3 vertices)"},
      {verts(1.0f) + face(3, {0, -2, 1}), b + std::to_string(h + 36 + 5) + " (face 0): index -2 out of range (3 vertices)"},
      {verts(1.0f) + face(2, {0, 1}) + "pad", b + std::to_string(h + 36) + " (face 0): 2 vertices (a face needs at least 3)"},
      {verts(NAN) + face(3, {0, 1, 2}), b + std::to_string(h + 28) + " (vertex 2): y: non-finite coordinate nan"},
      {verts(-INFINITY) + face(3, {0, 1, 2}), b + std::to_string(h + 28) + " (vertex 2): y: non-finite coordinate -inf"},
      {verts(1.0f) + face(3, {0, 1}) + "123",
       b + std::to_string(h + 36) + " (face 0): vertex_indices: list of 3 values runs past the end of the file"},
      {verts(1.0f) + face(3, {0, 1, 2}) + "xy", b + std::to_string(h + 36 + 13) +
                                                    " (after the last element): 2 bytes of data the header does not declare"},
  };
  const std::string path = write("bad.ply", "");
  for (const Case& c : cases) {
    write("bad.ply", head + c.body);
    EXPECT_EQ(error_of([&] { load_ply(path); }), path + ":" + c.error);
  }
  // A truncated file: the header's sizes are checked first.
  write("bad.ply", head + verts(1.0f).substr(0, 30));
  EXPECT_EQ(error_of([&] { load_ply(path); }),
            path + ":9: the element counts (vertex 3, face 1) need at least 37 bytes, but 30 follow the header");
  // A skipped list longer than the minimum: the file then ends inside a later element.
  const std::string lhead =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty list uchar uchar junk\nproperty float x\n"
      "property float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
  std::string lbody = std::string("\x05") + "abcde" + std::string(12, '\0') + std::string(1, '\0') + std::string(8, '\0');
  write("bad.ply", lhead + lbody);
  EXPECT_EQ(error_of([&] { load_ply(path); }),
            path + ": byte " + std::to_string(lhead.size() + 27) +
                " (vertex 1): unexpected end of file (the header declares 2 vertex elements)");
  // A double that a float cannot hold.
  const std::string dhead =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
      "property double z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n";
  std::string dv;
  for (double d : {0.0, 1e300, 1e-300}) put(dv, d, Endian::kLittle);
  write("bad.ply", dhead + dv);
  EXPECT_EQ(error_of([&] { load_ply(path); }),
            path + ": byte " + std::to_string(dhead.size() + 8) + " (vertex 0): y: value 1.0000000000000001e+300 out of float range");
}

// ---------------------------------------------------------------------------------------------
// Counts in headers

TEST_F(MeshFiles, HugeCountsInHeadersDoNotAllocate) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  struct Case {
    std::string name, text;
    const char* error;
  };
  const Case cases[] = {
      {"h.off", "OFF\n2147483647 2147483647 0\n0 0 0\n",
       ":2: the header declares 2147483647 vertices and 2147483647 faces, more than the remaining 6 bytes can hold"},
      {"h.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 2147483647\n" + xyz +
           "element face 2147483647\nproperty list uint int vertex_indices\nend_header\n0123",
       ":9: the element counts (vertex 2147483647, face 2147483647) need at least 34359738352 bytes, but 4 follow "
       "the header"},
      {"h2.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz +
           "element face 0\nproperty list uchar int vertex_indices\nelement junk 18446744073709551615\n"
           "property uchar a\nend_header\n1 2 3\n",
       ":11: the element counts (vertex 1, face 0, junk 18446744073709551615) need at least 36893488147419103236 "
       "bytes, but 6 follow the header"},
  };
  // The counter sees allocations made by the library's std::vector.
  g_largest_allocation = 0;
  const auto probe = std::make_unique<std::vector<char>>(std::size_t{1} << 20);
  ASSERT_GE(g_largest_allocation.load(), std::size_t{1} << 20);
  for (const Case& c : cases) {
    const std::string path = write(c.name, c.text);
    g_largest_allocation = 0;
    const std::string got = error_of([&] { load_mesh(path); });
    const std::size_t largest = g_largest_allocation;
    EXPECT_EQ(got, path + c.error);
    EXPECT_LT(largest, std::size_t{1} << 16) << c.name << ": largest allocation " << largest << " bytes";
  }
  // A list count far larger than what follows it.
  const std::string head = "ply\nformat binary_little_endian 1.0\nelement vertex 1\n" + xyz +
                           "element face 1\nproperty list uint int vertex_indices\nend_header\n";
  const std::string path = write("h3.ply", head + std::string(12, '\0') + "\xff\xff\xff\x7f" + "0123");
  g_largest_allocation = 0;
  const std::string got = error_of([&] { load_mesh(path); });
  const std::size_t largest = g_largest_allocation;
  EXPECT_EQ(got, path + ": byte " + std::to_string(head.size() + 12) +
                     " (face 0): vertex_indices: list of 2147483647 values runs past the end of the file");
  EXPECT_LT(largest, std::size_t{1} << 16) << "largest allocation " << largest << " bytes";
}

// ---------------------------------------------------------------------------------------------
// Damaged files

// Every damaged file either loads into a mesh whose indices are in range or gives an InputError;
// nothing else may escape (run under the sanitizers, this is also the memory-safety check).
TEST(MeshParsers, DamagedFilesLoadOrGiveInputError) {
  const unsigned seed = 15u;
  std::mt19937 rng(seed);
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n3 0 2 3 1 0 0\n";
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2//1 -1\nf 1 2 3 \\\n 1\n";
  const auto pts = random_points<float>(seed, 6);
  const auto polys = random_polygons(seed, 4, 6);
  const std::string ply_a = ply_file<float, std::uint8_t, std::int32_t>(pts, polys, "ascii", Endian::kLittle);
  const std::string ply_b =
      ply_file<double, std::uint16_t, std::int32_t>(random_points<double>(seed, 6), polys, "binary_big_endian", Endian::kBig);
  struct Source {
    const std::string* text;
    Mesh (*parse)(std::string_view, std::string_view);
  };
  const Source sources[] = {{&off, parse_off}, {&obj, parse_obj}, {&ply_a, parse_ply}, {&ply_b, parse_ply}};
  const char kBytes[] = {'0', '1', '9', '-', '.', 'e', ' ', '\n', '#', '/', '\\', 'x', '\0', '\xff', '\x7f', '3'};
  int loaded = 0, rejected = 0;
  for (const Source& src : sources) {
    for (int trial = 0; trial < 3000; ++trial) {
      std::string t = *src.text;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits && !t.empty(); ++e) {
        const std::size_t at = rng() % t.size();
        switch (rng() % 4) {
          case 0: t[at] = kBytes[rng() % sizeof kBytes]; break;
          case 1: t.erase(at, 1 + rng() % 8); break;
          case 2: t.insert(at, 1, kBytes[rng() % sizeof kBytes]); break;
          default: t.resize(at); break;
        }
      }
      try {
        const Mesh m = src.parse(t, "damaged");
        for (const auto& f : m.faces)
          for (std::int32_t i : f)
            ASSERT_TRUE(i >= 0 && static_cast<std::size_t>(i) < m.vertices.size()) << "seed " << seed << " trial " << trial;
        ++loaded;
      } catch (const InputError& e) {
        ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        ASSERT_EQ(std::string(e.what()).rfind("damaged", 0), 0u) << e.what();
        ++rejected;
      }
    }
  }
  // Both outcomes occur, so the mutations neither destroy every file nor leave them all intact.
  EXPECT_GT(loaded, 100) << "seed " << seed;
  EXPECT_GT(rejected, 1000) << "seed " << seed;
}

// ---------------------------------------------------------------------------------------------
// load_mesh

TEST_F(MeshFiles, LoadMeshChoosesByExtension) {
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"a.off", off}, {"b.OFF", off}, {"c.Obj", obj}, {"d.obj", obj}, {"e.PLY", ply}, {"f.ply", ply}}) {
    const Mesh m = load_mesh(write(name, text));
    EXPECT_EQ(m.faces, (Faces{{0, 1, 2}})) << name;
    EXPECT_EQ(m.vertices[1], glm::vec3(1, 0, 0)) << name;
  }
  const std::string stl = write("g.stl", "solid x\nendsolid x\n");
  EXPECT_EQ(error_of([&] { load_mesh(stl); }), stl + ": unknown mesh file extension '.stl' (expected .off, .obj or .ply)");
  const std::string none = write("mesh", off);
  EXPECT_EQ(error_of([&] { load_mesh(none); }), none + ": mesh file has no extension (expected .off, .obj or .ply)");
  // The wrong extension: the format's own check names the problem.
  const std::string wrong = write("h.off", obj);
  EXPECT_EQ(error_of([&] { load_mesh(wrong); }),
            wrong + ":1: expected the header keyword OFF (or COFF, NOFF, STOFF, …), got 'v'");
  const std::string missing = (dir() / "nothing.off").string();
  EXPECT_EQ(error_of([&] { load_mesh(missing); }), missing + ": cannot open file");
  fs::create_directories(dir() / "d.off");
  EXPECT_EQ(error_of([&] { load_mesh(dir() / "d.off"); }), (dir() / "d.off").string() + ": is a directory");
}

// ---------------------------------------------------------------------------------------------
// Scene JSON: triangle, quad, mesh

TEST_F(MeshFiles, SceneTrianglesAndQuadsReadExactFloats) {
  const Scene s = parse_scene_json(R"({"primitives": [
      {"type": "box", "lo": [0, 0, 0], "hi": [1, 1, 1]},
      {"type": "triangle", "v": [["0x1.91530cp-1", 0, "-0"], [1, 0.1, 0], [0, 1, 3e-45]]},
      {"type": "quad", "v": [[0, 0, 2], [1, 0, 2], [1, 1, 2], [0, "0x1.fffffep+127", 2]]}]})",
                                   "s.json");
  ASSERT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.quads.size(), 1u);
  EXPECT_EQ(s.triangles.ids[0], 1);
  EXPECT_EQ(s.triangles.subs[0], -1);
  EXPECT_EQ(s.quads.ids[0], 2);
  const Triangle& t = s.triangles.items[0];
  EXPECT_EQ(bits(t.v0.x), bits(0x1.91530cp-1f));
  EXPECT_EQ(bits(t.v0.z), bits(-0.0f));
  EXPECT_EQ(bits(t.v1.y), bits(0x1.99999ap-4f));
  EXPECT_EQ(bits(t.v2.z), bits(0x1p-149f * 2));
  EXPECT_EQ(bits(s.quads.items[0].v3.y), bits(0x1.fffffep+127f));
  EXPECT_EQ(s.quads.items[0].v2, glm::vec3(1, 1, 2));
}

TEST_F(MeshFiles, SceneMeshFilesAreRelativeToTheScene) {
  write("meshes/tri.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  write("meshes/quad.obj", "v 0 0 5\nv 1 0 5\nv 1 1 5\nv 0 1 5\nf 1 2 3 4\n");
  const std::string abs = write("elsewhere/abs.ply",
                                "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                "end_header\n0 0 9\n1 0 9\n0 1 9\n3 0 1 2\n");
  // Relative to the scene file's directory, not to the current directory.
  const std::string scene = write("scenes/s.json", R"({"primitives": [
      {"type": "mesh", "file": "../meshes/tri.off"},
      {"type": "triangle", "v": [[0, 0, 1], [1, 0, 1], [0, 1, 1]]},
      {"type": "mesh", "file": "../meshes/quad.obj"},
      {"type": "mesh", "file": ")" + abs + R"("}]})");
  const Scene s = read_scene_json(scene);
  EXPECT_EQ(s.primitive_count(), 4u);
  ASSERT_EQ(s.triangles.size(), 6u);
  EXPECT_EQ(s.triangles.ids, (std::vector<std::int32_t>{0, 0, 1, 2, 2, 3}));
  EXPECT_EQ(s.triangles.subs, (std::vector<std::int32_t>{0, 1, -1, 0, 1, 0}));
  EXPECT_EQ(s.triangles.items[1].v2, glm::vec3(0, 1, 0));
  EXPECT_EQ(s.triangles.items[4].v1, glm::vec3(1, 1, 5));
  EXPECT_EQ(s.triangles.items[5].v0, glm::vec3(0, 0, 9));
  // parse_scene_json takes the directory from the file name, or from mesh_dir.
  const std::string text = R"({"primitives": [{"type": "mesh", "file": "tri.off"}]})";
  EXPECT_EQ(parse_scene_json(text, (dir() / "meshes" / "x.json").string()).triangles.size(), 2u);
  EXPECT_EQ(parse_scene_json(text, "x.json", dir() / "meshes").triangles.size(), 2u);
}

TEST_F(MeshFiles, SceneMeshTransformsRoundOnceFromDouble) {
  write("m.off", "OFF\n3 1 0\n0x1.000002p+0 3 -7\n0.1 0.2 0.3\n1e30 -1e-30 5\n3 0 1 2\n");
  const Mesh raw = load_off(dir() / "m.off");
  const std::string sj = (dir() / "s.json").string();
  // p' = A·p + t in double, one rounding to float.
  auto apply = [&](const double a[3][3], const double t[3]) {
    std::vector<glm::vec3> out;
    for (const glm::vec3& p : raw.vertices) {
      glm::vec3 q;
      for (int k = 0; k < 3; ++k)
        q[k] = static_cast<float>(a[k][0] * double(p.x) + a[k][1] * double(p.y) + a[k][2] * double(p.z) + t[k]);
      out.push_back(q);
    }
    return out;
  };
  auto check = [&](const std::string& transform, const std::vector<glm::vec3>& want) {
    const Scene s = parse_scene_json(R"({"primitives": [{"type": "mesh", "file": "m.off", "transform": )" +
                                         transform + "}]}",
                                     sj);
    ASSERT_EQ(s.triangles.size(), 1u) << transform;
    const Triangle& t = s.triangles.items[0];
    const glm::vec3* got[3] = {&t.v0, &t.v1, &t.v2};
    for (int v = 0; v < 3; ++v)
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(bits((*got[v])[a]), bits(want[static_cast<std::size_t>(v)][a]))
            << transform << " vertex " << v << " axis " << a << std::hexfloat << " got " << (*got[v])[a] << " want "
            << want[static_cast<std::size_t>(v)][a];
  };
  const float s01 = 0.1f, s3 = 3.0f;
  {
    const double a[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, s3}};
    const double t[3] = {s01, -2, 0.5};
    check(R"([[0, -1, 0, 0.1], [1, 0, 0, -2], [0, 0, 3, "0x1p-1"], [0, 0, 0, 1]])", apply(a, t));
  }
  {
    const double a[3][3] = {{s01, 0, 0}, {0, s01, 0}, {0, 0, s01}};
    const double t[3] = {1, 2, 3};
    check(R"({"scale": 0.1, "translate": [1, 2, 3]})", apply(a, t));
  }
  {
    const double a[3][3] = {{2, 0, 0}, {0, -1, 0}, {0, 0, s01}};
    const double t[3] = {0, 0, 0};
    check(R"({"scale": [2, -1, "0.1"]})", apply(a, t));
  }
  {
    const double a[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const double t[3] = {s01, 0, 0};
    check(R"({"translate": [0.1, 0, 0]})", apply(a, t));
  }
  // One rounding at the end: 1 + 2^-24 + 2^-30 is above the midpoint of 1 and 1 + 2^-23 and rounds
  // up; adding in float would round 1 + 2^-24 to 1 (a tie, to even) and then stay at 1.
  write("r.off", "OFF\n3 1 0\n1 0x1p-24 0x1p-30\n0 0 0\n0 1 0\n3 0 1 2\n");
  const Scene r = parse_scene_json(R"({"primitives": [{"type": "mesh", "file": "r.off",
      "transform": [[1, 1, 1, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}]})",
                                   sj);
  EXPECT_EQ(bits(r.triangles.items[0].v0.x), bits(0x1.000002p+0f));
  EXPECT_EQ(bits(r.triangles.items[0].v0.y), bits(0x1p-24f));
}

TEST_F(MeshFiles, SceneInlineMeshes) {
  const Scene s = parse_scene_json(R"({"primitives": [
      {"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0], ["0x1p-2", 1, 0]], "faces": [[0, 1, 2, 3], [3, 2, 1]],
       "transform": {"translate": [0, 0, 1]}},
      {"type": "mesh", "vertices": [], "faces": []}]})",
                                   "s.json");
  EXPECT_EQ(s.primitive_count(), 2u);
  ASSERT_EQ(s.triangles.size(), 3u);
  EXPECT_EQ(s.triangles.subs, (std::vector<std::int32_t>{0, 1, 2}));
  EXPECT_EQ(s.triangles.items[1].v2, glm::vec3(0.25f, 1, 1));
  EXPECT_EQ(s.triangles.items[2].v0, glm::vec3(0.25f, 1, 1));
}

TEST_F(MeshFiles, BadSceneMeshesGiveExactErrors) {
  write("ok.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
  write("big.off", "OFF\n3 1 0\n3e38 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const std::string sj = (dir() / "s.json").string();
  const std::string d = dir().string();
  struct Case {
    std::string prim;
    std::string error;
  };
  const Case cases[] = {
      {R"({"type": "triangle", "v": [[0, 0, 0], [1, 0, 0]]})", "primitives[0].v: expected 3 elements, got 2"},
      {R"({"type": "triangle", "v": [[0, 0, 0], [1, 0, 0], [1, 0]]})", "primitives[0].v[2]: expected 3 elements, got 2"},
      {R"({"type": "triangle", "v": [[0, 0, 0], [1, 0, 0], [1, "nan", 0]]})",
       "primitives[0].v[2][1]: non-finite value 'nan' (scenes must be finite)"},
      {R"({"type": "triangle"})", "primitives[0].v: missing field"},
      {R"({"type": "triangle", "v": [[0,0,0],[1,0,0],[0,1,0]], "n": 1})",
       "primitives[0].n: unknown key for triangle (allowed: type, v)"},
      {R"({"type": "quad", "v": [[0, 0, 0], [1, 0, 0], [1, 1, 0]]})", "primitives[0].v: expected 4 elements, got 3"},
      {R"({"type": "mesh"})", "primitives[0].file: missing field (a mesh needs file, or vertices and faces)"},
      {R"({"type": "mesh", "file": 3})", "primitives[0].file: expected a path string, got a number"},
      {R"({"type": "mesh", "file": ""})", "primitives[0].file: empty path"},
      {R"({"type": "mesh", "file": "none.off"})", "primitives[0].file: " + d + "/none.off: cannot open file"},
      {R"({"type": "mesh", "file": "bad.off"})",
       "primitives[0].file: " + d + "/bad.off:6: face 0: index 5 out of range (3 vertices)"},
      {R"({"type": "mesh", "file": "ok.stl"})",
       "primitives[0].file: " + d + "/ok.stl: unknown mesh file extension '.stl' (expected .off, .obj or .ply)"},
      {R"({"type": "mesh", "file": "ok.off", "faces": []})",
       "primitives[0]: a mesh has either file, or vertices and faces, not both"},
      {R"({"type": "mesh", "file": "ok.off", "color": 1})",
       "primitives[0].color: unknown key for mesh (allowed: type, file, vertices, faces, transform)"},
      {R"({"type": "mesh", "vertices": [[0,0,0]]})", "primitives[0].faces: missing field"},
      {R"({"type": "mesh", "vertices": 1, "faces": []})", "primitives[0].vertices: expected an array of points, got a number"},
      {R"({"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1,3]]})",
       "primitives[0].faces[0][2]: vertex index 3 outside 0 ... 2"},
      {R"({"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1,-1]]})",
       "primitives[0].faces[0][2]: vertex index -1 outside 0 ... 2"},
      {R"({"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1,1.0]]})",
       "primitives[0].faces[0][2]: expected an integer vertex index, got a number"},
      {R"({"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1]]})",
       "primitives[0].faces[0]: 2 vertices (a face needs at least 3)"},
      {R"({"type": "mesh", "vertices": [], "faces": [[0,1,2]]})", "primitives[0].faces[0]: face in a mesh without vertices"},
      {R"({"type": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [3]})",
       "primitives[0].faces[0]: expected an array of vertex indices, got a number"},
      {R"({"type": "mesh", "file": "ok.off", "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]})",
       "primitives[0].transform[3]: the last row of a transform must be [0, 0, 0, 1] (affine maps only)"},
      {R"({"type": "mesh", "file": "ok.off", "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]})",
       "primitives[0].transform: expected 4 elements, got 3"},
      {R"({"type": "mesh", "file": "ok.off", "transform": [[1,0,0,0],[0,1,0],[0,0,1,0],[0,0,0,1]]})",
       "primitives[0].transform[1]: expected 4 elements, got 3"},
      {R"({"type": "mesh", "file": "ok.off", "transform": [[1,0,0,0],[0,1,0,"inf"],[0,0,1,0],[0,0,0,1]]})",
       "primitives[0].transform[1][3]: non-finite value 'inf' (scenes must be finite)"},
      {R"({"type": "mesh", "file": "ok.off", "transform": {"rotate": 1}})",
       "primitives[0].transform.rotate: unknown key for transform (allowed: scale, translate)"},
      {R"({"type": "mesh", "file": "ok.off", "transform": {"scale": [1, 2]}})",
       "primitives[0].transform.scale: expected 3 elements, got 2"},
      {R"({"type": "mesh", "file": "ok.off", "transform": {"translate": 1}})",
       "primitives[0].transform.translate: expected an array of 3, got a number"},
      {R"({"type": "mesh", "file": "ok.off", "transform": 2})",
       "primitives[0].transform: expected a 4x4 matrix or {\"scale\": ..., \"translate\": [...]}, got a number"},
      // The transform is checked before the file is read.
      {R"({"type": "mesh", "file": "none.off", "transform": 2})",
       "primitives[0].transform: expected a 4x4 matrix or {\"scale\": ..., \"translate\": [...]}, got a number"},
      {R"({"type": "mesh", "file": "big.off", "transform": {"scale": 2}})",
       "primitives[0].transform: takes vertex 0 out of the float range"},
  };
  for (const Case& c : cases)
    EXPECT_EQ(error_of([&] { parse_scene_json(R"({"primitives": [)" + c.prim + "]}", sj); }), sj + ": " + c.error)
        << c.prim;
}

TEST_F(MeshFiles, FormattedSceneMeshesReadBackBitExactly) {
  const unsigned seed = 14u;
  Mesh m = random_mesh(seed, 40, 80);
  Scene s;
  s.add(Box{glm::vec3(0), glm::vec3(1)});
  s.add(m);
  s.add(Triangle{{-0.0f, 0x1p-149f, 1}, {2, 3, 4}, {5, 6, 0x1.fffffep+127f}});
  s.add(Mesh{});
  s.add(Quad{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, -0.0f}});
  s.add(Mesh{{{0, 0, 0}, {-0.0f, 0, 0}, {1, 0, 0}}, {{0, 1, 2}, {1, 0, 2}}});
  for (FloatFormat f : {FloatFormat::kShortest, FloatFormat::kHex}) {
    const std::string text = format_scene_json(s, f);
    const Scene r = parse_scene_json(text, "round.json");
    ASSERT_EQ(r.primitive_count(), s.primitive_count()) << "seed " << seed;
    EXPECT_EQ(r.triangles.ids, s.triangles.ids) << "seed " << seed;
    EXPECT_EQ(r.triangles.subs, s.triangles.subs) << "seed " << seed;
    EXPECT_EQ(r.quads.ids, s.quads.ids);
    ASSERT_EQ(r.triangles.size(), s.triangles.size());
    for (std::size_t i = 0; i < s.triangles.size(); ++i) {
      const Triangle &a = r.triangles.items[i], &b = s.triangles.items[i];
      for (int k = 0; k < 3; ++k)
        ASSERT_TRUE(bits(a.v0[k]) == bits(b.v0[k]) && bits(a.v1[k]) == bits(b.v1[k]) && bits(a.v2[k]) == bits(b.v2[k]))
            << "seed " << seed << " triangle " << i;
    }
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(r.quads.items[0].v3[k]), bits(s.quads.items[0].v3[k]));
    EXPECT_NE(text.find("{\"type\": \"mesh\", \"vertices\": [], \"faces\": []}"), std::string::npos);
  }
  // Vertices are shared by their bits: -0 and +0 stay two vertices.
  const std::string inline_text = format_scene_json(s, FloatFormat::kHex);
  EXPECT_NE(inline_text.find("\"faces\": [[0, 1, 2], [1, 0, 2]]"), std::string::npos) << inline_text;
}

// ---------------------------------------------------------------------------------------------
// The CGAL demo meshes (scripts/fetch-meshes.sh)

// True when every directed edge appears once and its reverse once: a closed, consistently
// oriented edge-manifold surface.
bool is_closed_oriented(const Mesh& m) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> edges;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) ++edges[{f[static_cast<std::size_t>(k)], f[static_cast<std::size_t>((k + 1) % 3)]}];
  for (const auto& [e, n] : edges) {
    if (n != 1) return false;
    const auto it = edges.find({e.second, e.first});
    if (it == edges.end() || it->second != 1) return false;
  }
  return true;
}

TEST(CgalMeshes, KnownMeshesHaveTheirCounts) {
  const auto dir = cgal_mesh_dir();
  if (!dir) GTEST_SKIP() << "CGAL demo meshes not fetched; run scripts/fetch-meshes.sh";
  struct Known {
    const char* name;
    std::size_t vertices, triangles;
    bool closed;
  };
  const Known known[] = {
      {"bunny00.off", 37706, 75408, true},          {"armadillo.off", 26002, 52000, true},
      {"ChineseDragon-10kv.off", 10000, 19994, false}, {"refined_elephant.off", 44460, 88928, true},
      {"fandisk.off", 6475, 12946, true},           {"cube_quad.off", 8, 12, true},
      {"mpi.off", 90, 180, true},                  {"cactus.off", 620, 1236, true},
      {"sphere.ply", 162, 320, true},               {"colored_tetra.ply", 4, 4, true},
      {"b9.ply", 22300, 0, false},
  };
  for (const Known& k : known) {
    const Mesh m = load_mesh(fs::path(*dir) / k.name);
    EXPECT_EQ(m.vertices.size(), k.vertices) << k.name;
    EXPECT_EQ(m.faces.size(), k.triangles) << k.name;
    if (k.triangles > 0) EXPECT_EQ(is_closed_oriented(m), k.closed) << k.name;
  }
}

TEST(CgalMeshes, EveryOffLoadsOrNamesItsFault) {
  const auto dir = cgal_mesh_dir();
  if (!dir) GTEST_SKIP() << "CGAL demo meshes not fetched; run scripts/fetch-meshes.sh";
  std::size_t loaded = 0;
  std::set<std::string> failed;
  for (const auto& entry : fs::directory_iterator(*dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".off" && ext != ".ply") continue;
    try {
      const Mesh m = load_mesh(entry.path());
      for (const auto& f : m.faces)
        for (std::int32_t i : f) ASSERT_LT(static_cast<std::size_t>(i), m.vertices.size()) << entry.path();
      ++loaded;
    } catch (const InputError& e) {
      failed.insert(entry.path().filename().string());
      // The one known bad file has 8 face lines where its header says 7.
      EXPECT_EQ(std::string(e.what()),
                entry.path().string() + ":24: unexpected content after the last face (the header declares 7 faces)");
    }
  }
  EXPECT_EQ(failed, (std::set<std::string>{"prim.off"}));
  EXPECT_GE(loaded, 140u);
}

}  // namespace
}  // namespace isect::io
