// Tests of isect::io: float text, rays CSV, scene JSON and the trace-result writers.
//
// Error messages are checked word for word: they are the user interface of every reader.
// Randomized round trips use fixed seeds and print the seed and the failing value as %a.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "isect/io/io.h"

namespace isect::io {
namespace {

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

// The error text a reader throws for `text`, or "no error".
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// ---------------------------------------------------------------------------------------------
// Float text

TEST(FloatText, ParsesDecimalAndHex) {
  struct Case {
    const char* text;
    float want;
  };
  const Case cases[] = {
      {"1", 1.0f},          {"-2.5", -2.5f},           {".5", 0.5f},       {"5.", 5.0f},
      {"+3", 3.0f},         {"1e3", 1000.0f},          {"1E-3", 1e-3f},    {"0.1", 0.1f},
      {"0x1.8p+1", 3.0f},   {"0X1.8P1", 3.0f},         {"-0x1p-2", -0.25f}, {"0x.8p0", 0.5f},
      {"0x1.99999ap-4", 0.1f}, {"3.4028235e38", 0x1.fffffep+127f}, {"0x1.fffffep+127", 0x1.fffffep+127f},
  };
  for (const Case& c : cases) {
    const FloatParse p = parse_float(c.text);
    ASSERT_TRUE(p.ok()) << c.text << ": " << p.error;
    EXPECT_EQ(bits(p.value), bits(c.want)) << c.text;
  }
}

TEST(FloatText, RejectsMalformedText) {
  struct Case {
    const char* text;
    const char* error;
  };
  const Case cases[] = {
      {"", "empty number"},
      {"1e", "trailing characters after number"},
      {"1.5x", "trailing characters after number"},
      {"1 ", "trailing characters after number"},
      {" 1", "not a number"},
      {"--1", "not a number"},
      {"+-1", "not a number"},
      {"0x", "not a number"},
      {"0x-1p0", "not a number"},
      {"0xg", "not a number"},
      {"abc", "not a number"},
      {"e5", "not a number"},
      {"1,5", "trailing characters after number"},
      {"1e39", "out of float range"},
      {"-1e39", "out of float range"},
      {"0x1p128", "out of float range"},
      {"1e-46", "out of float range"},
      {"inf", "non-finite value not allowed"},
      {"-nan", "non-finite value not allowed"},
  };
  for (const Case& c : cases) EXPECT_EQ(parse_float(c.text).error, c.error) << "'" << c.text << "'";
}

TEST(FloatText, NonFiniteOnlyWhenAllowed) {
  EXPECT_FALSE(parse_float("inf").ok());
  const FloatParse inf = parse_float("-Infinity", NonFinite::kAccept);
  ASSERT_TRUE(inf.ok());
  EXPECT_TRUE(std::isinf(inf.value) && inf.value < 0);
  const FloatParse nan = parse_float("nan", NonFinite::kAccept);
  ASSERT_TRUE(nan.ok());
  EXPECT_TRUE(std::isnan(nan.value));
  EXPECT_TRUE(std::isnan(parse_float("NaN(123)", NonFinite::kAccept).value));
  EXPECT_EQ(parse_float("infx", NonFinite::kAccept).error, "trailing characters after number");
  EXPECT_EQ(format_float(std::numeric_limits<float>::infinity()), "inf");
  EXPECT_EQ(format_float(-std::numeric_limits<float>::infinity(), FloatFormat::kHex), "-inf");
  EXPECT_EQ(format_float(-std::numeric_limits<float>::quiet_NaN()), "nan");
}

TEST(FloatText, NegativeZeroKeepsItsSign) {
  for (const char* text : {"-0", "-0.0", "-0x0p+0", "-0e10", "-0x0.0p-3"}) {
    const FloatParse p = parse_float(text);
    ASSERT_TRUE(p.ok()) << text;
    EXPECT_EQ(bits(p.value), 0x80000000u) << text;
  }
  EXPECT_EQ(bits(parse_float("0").value), 0u);
  EXPECT_EQ(format_float(-0.0f), "-0");
  EXPECT_EQ(format_float(-0.0f, FloatFormat::kHex), "-0x0p+0");
  EXPECT_EQ(format_float(0.0f, FloatFormat::kHex), "0x0p+0");
}

TEST(FloatText, DenormalsParseAndPrint) {
  EXPECT_EQ(bits(parse_float("0x1p-149").value), 1u);
  EXPECT_EQ(bits(parse_float("1e-45").value), 1u);       // nearest float to 1e-45 is 2^-149
  EXPECT_EQ(bits(parse_float("-0x1.fffffcp-127").value), 0x807fffffu);  // largest denormal
  EXPECT_EQ(format_float(0x1p-149f, FloatFormat::kHex), "0x1p-149");
  EXPECT_EQ(format_float(0x1p-149f), "1e-45");
  EXPECT_EQ(format_float(0x1.fffffcp-127f, FloatFormat::kHex), "0x1.fffffcp-127");
}

// Every finite float must read back bit-exactly from both formats; hex must match printf("%a").
TEST(FloatText, RandomBitPatternsRoundTrip) {
  const unsigned seed = 20240601u;
  std::mt19937 rng(seed);
  for (int i = 0; i < 200000; ++i) {
    const float f = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    if (!std::isfinite(f)) continue;
    const std::string s = format_float(f);
    const std::string h = format_float(f, FloatFormat::kHex);
    char printf_hex[64];
    std::snprintf(printf_hex, sizeof printf_hex, "%a", static_cast<double>(f));
    const FloatParse ps = parse_float(s), ph = parse_float(h);
    ASSERT_TRUE(ps.ok() && ph.ok()) << "seed " << seed << " value " << printf_hex;
    ASSERT_EQ(bits(ps.value), bits(f)) << "seed " << seed << " value " << printf_hex << " printed " << s;
    ASSERT_EQ(bits(ph.value), bits(f)) << "seed " << seed << " value " << printf_hex << " printed " << h;
    ASSERT_EQ(h, printf_hex) << "seed " << seed;
    // Shortest: never longer than the 9 significant digits that always suffice.
    char g9[64];
    std::snprintf(g9, sizeof g9, "%.9g", static_cast<double>(f));
    ASSERT_LE(s.size(), std::strlen(g9) + 1) << "seed " << seed << " value " << printf_hex << " printed " << s;
    ASSERT_EQ(bits(std::strtof(s.c_str(), nullptr)), bits(f)) << "seed " << seed << " value " << printf_hex;
  }
}

// ---------------------------------------------------------------------------------------------
// Rays CSV

TEST(RaysCsv, ParsesHeaderCommentsBlanksAndHex) {
  const RayBatch b = parse_rays_csv(
      "# rays for a test\r\n"
      "\n"
      "ox,oy,oz,dx,dy,dz,tnear,tfar\r\n"
      "0,0,-5,0,0,1,0,100\n"
      "  # indented comment\n"
      " 0x1.8p+1 , -0 ,1e-3, 0x1p-149,1,0, 0.5 , 2\n"
      "\t\n"
      "1,2,3,4,5,6,inf,nan",
      "r.csv");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b.padded_size() % kMaxWidth, 0u);
  const Ray r0 = b.get(0);
  EXPECT_EQ(r0.org.z, -5.0f);
  EXPECT_EQ(r0.dir.z, 1.0f);
  EXPECT_EQ(r0.tfar, 100.0f);
  const Ray r1 = b.get(1);
  EXPECT_EQ(r1.org.x, 3.0f);
  EXPECT_EQ(bits(r1.org.y), 0x80000000u);
  EXPECT_EQ(r1.org.z, 1e-3f);
  EXPECT_EQ(bits(r1.dir.x), 1u);  // denormal kept as written; kernels read it as zero (ray.h)
  EXPECT_EQ(r1.tnear, 0.5f);
  EXPECT_EQ(r1.tfar, 2.0f);
  const Ray r2 = b.get(2);
  EXPECT_TRUE(std::isinf(r2.tnear));
  EXPECT_TRUE(std::isnan(r2.tfar));
  EXPECT_FALSE(is_valid(r2));
  // Padding lanes are invalid rays.
  for (std::size_t i = b.size(); i < b.padded_size(); ++i) EXPECT_FALSE(is_valid(b.get(i)));
}

TEST(RaysCsv, SixColumnsDefaultTheInterval) {
  const RayBatch b = parse_rays_csv("ox,oy,oz,dx,dy,dz\n1,2,3,0,1,0\n-1,-2,-3,1,0,0\n", "r.csv");
  ASSERT_EQ(b.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(b.get(i).tnear, 0.0f);
    EXPECT_EQ(b.get(i).tfar, kMaxFloat);
  }
  const RayBatch nh = parse_rays_csv("1,2,3,0,1,0", "r.csv");
  ASSERT_EQ(nh.size(), 1u);
  EXPECT_EQ(nh.get(0).org.y, 2.0f);
  EXPECT_EQ(parse_rays_csv("", "r.csv").size(), 0u);
  EXPECT_EQ(parse_rays_csv("# nothing\nox,oy,oz,dx,dy,dz\n", "r.csv").size(), 0u);
}

TEST(RaysCsv, BadFilesGiveExactErrors) {
  struct Case {
    const char* text;
    const char* error;
  };
  const Case cases[] = {
      {"0,0,0,0,0,1\n0,0,0,0,0\n", "r.csv:2: expected 6 or 8 columns (ox,oy,oz,dx,dy,dz[,tnear,tfar]), got 5"},
      {"0,0,0,0,0,1,0\n", "r.csv:1: expected 6 or 8 columns (ox,oy,oz,dx,dy,dz[,tnear,tfar]), got 7"},
      {"# c\n0,0,0,0,0,1\n\n0,0,0,0,0,1,0,1\n", "r.csv:4: expected 6 columns (as on line 2), got 8"},
      {"ox,oy,oz,dx,dy,dz\n0,0,0,0,0,1,0,1\n", "r.csv:2: expected 6 columns (as on line 1), got 8"},
      {"0,0,0,0,,1\n", "r.csv:1: column 5 (dy): empty value"},
      {"0,0,0,0,0,1,\n", "r.csv:1: expected 6 or 8 columns (ox,oy,oz,dx,dy,dz[,tnear,tfar]), got 7"},
      {"0,x,0,0,0,1\n", "r.csv:1: column 2 (oy): not a number 'x'"},
      {"0,0,0,0,0,1,0,1e40\n", "r.csv:1: column 8 (tfar): out of float range '1e40'"},
      {"0,0,0,0,0,1.0f\n", "r.csv:1: column 6 (dz): trailing characters after number '1.0f'"},
      {"0,0,0,0 0,0,1\n", "r.csv:1: column 4 (dx): trailing characters after number '0 0'"},
      {"0;0;0;0;0;1\n", "r.csv:1: expected 6 or 8 columns (ox,oy,oz,dx,dy,dz[,tnear,tfar]), got 1"},
      {"ox,oy,oz,dx,dy,dz,tnear\n",
       "r.csv:1: bad header 'ox,oy,oz,dx,dy,dz,tnear' (expected exactly 'ox,oy,oz,dx,dy,dz' or "
       "'ox,oy,oz,dx,dy,dz,tnear,tfar')"},
      {"ox,oy,oz,dx,dy,dz\nox,oy,oz,dx,dy,dz\n", "r.csv:2: column 1 (ox): not a number 'ox'"},
      {"1,2,3,4,5,\x01\n", "r.csv:1: column 6 (dz): not a number '\\x01'"},
  };
  for (const Case& c : cases) EXPECT_EQ(error_of([&] { parse_rays_csv(c.text, "r.csv"); }), c.error) << c.text;
}

TEST(RaysCsv, MissingFileIsAnInputError) {
  EXPECT_EQ(error_of([] { read_rays_csv("/nonexistent/dir/rays.csv"); }), "/nonexistent/dir/rays.csv: cannot open file");
}

// ---------------------------------------------------------------------------------------------
// Scene JSON

TEST(SceneJson, ParsesEveryTypeInFileOrder) {
  const Scene s = parse_scene_json(R"({"primitives": [
      {"type": "grid", "lo": [0, 0, 0], "hi": ["0x1p+2", 4, 4.0], "cells": [4, 2, 1]},
      {"type": "box", "lo": [-1, -2.5, "-0x1p-149"], "hi": [1e0, "2.5", 3]},
      {"hi": [1, 1, 1], "lo": [0, 0, 0], "type": "box"},
      {"type": "obb", "center": [1, 2, 3], "half": [0.5, 1, 2],
       "axes": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]}
  ]})",
                                   "s.json");
  EXPECT_EQ(s.primitive_count(), 4u);
  ASSERT_EQ(s.grids.size(), 1u);
  ASSERT_EQ(s.boxes.size(), 2u);
  ASSERT_EQ(s.obbs.size(), 1u);
  EXPECT_EQ(s.grids.ids[0], 0);
  EXPECT_EQ(s.boxes.ids[0], 1);
  EXPECT_EQ(s.boxes.ids[1], 2);
  EXPECT_EQ(s.obbs.ids[0], 3);
  EXPECT_EQ(s.grids.items[0].hi, glm::vec3(4.0f));
  EXPECT_EQ(s.grids.items[0].cells, glm::ivec3(4, 2, 1));
  EXPECT_EQ(s.boxes.items[0].lo.y, -2.5f);
  EXPECT_EQ(bits(s.boxes.items[0].lo.z), 0x80000001u);
  EXPECT_EQ(s.boxes.items[0].hi, glm::vec3(1.0f, 2.5f, 3.0f));
  // axes[i] in the file is column i of the matrix.
  EXPECT_EQ(s.obbs.items[0].axes[0], glm::vec3(0.0f, 1.0f, 0.0f));
  EXPECT_EQ(s.obbs.items[0].axes[1], glm::vec3(-1.0f, 0.0f, 0.0f));
  EXPECT_EQ(s.obbs.items[0].half, glm::vec3(0.5f, 1.0f, 2.0f));
  EXPECT_EQ(parse_scene_json(R"({"primitives": []})", "s.json").primitive_count(), 0u);
}

// 1 + 2^-24 is halfway between two floats; a decimal a hair above it must round up. Going through
// double first lands exactly on the midpoint and ties to even (1.0): the reader must not do that.
TEST(SceneJson, NumbersRoundOnceFromTheirText) {
  const char* text = R"({"primitives": [{"type": "box", "lo": [1.000000059604644775390625000001, 0, 0],
                                       "hi": [2, 2, 2]}]})";
  const Scene s = parse_scene_json(text, "s.json");
  EXPECT_EQ(bits(s.boxes.items[0].lo.x), bits(0x1.000002p+0f));
  EXPECT_EQ(static_cast<float>(1.000000059604644775390625000001), 1.0f);  // the trap being avoided
  // Large integers round once as well (2^24 + 1 ties to even → 2^24).
  const Scene big = parse_scene_json(R"({"primitives": [{"type": "box", "lo": [16777217, 0, 0], "hi": [1e30, 1, 1]}]})", "s.json");
  EXPECT_EQ(big.boxes.items[0].lo.x, 16777216.0f);
  EXPECT_EQ(big.boxes.items[0].hi.x, 1e30f);
  // JSON integers have no negative zero; -0.0 and "-0" keep the sign.
  const Scene z = parse_scene_json(R"({"primitives": [{"type": "box", "lo": [-0, -0.0, "-0"], "hi": [1, 1, 1]}]})", "s.json");
  EXPECT_EQ(bits(z.boxes.items[0].lo.x), 0u);
  EXPECT_EQ(bits(z.boxes.items[0].lo.y), 0x80000000u);
  EXPECT_EQ(bits(z.boxes.items[0].lo.z), 0x80000000u);
}

TEST(SceneJson, DegenerateButWellFormedPrimitivesAreAccepted) {
  const Scene s = parse_scene_json(R"({"primitives": [
      {"type": "box", "lo": [1, 0, 0], "hi": [0, 1, 1]},
      {"type": "obb", "center": [0, 0, 0], "half": [-1, 1, 1], "axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
      {"type": "grid", "lo": [1, 0, 0], "hi": [1, 1, 1], "cells": [1, 1, 1]}]})",
                                   "s.json");
  EXPECT_TRUE(is_degenerate(s.boxes.items[0]));
  EXPECT_TRUE(is_degenerate(s.obbs.items[0]));
  EXPECT_TRUE(is_degenerate(s.grids.items[0]));
}

TEST(SceneJson, BadScenesGiveExactErrors) {
  struct Case {
    const char* text;
    const char* error;
  };
  const Case cases[] = {
      // Syntax errors name line and column of the offending character.
      {"{\"primitives\": [\n  {\"type\": \"box\",, }]}",
       "s.json:2:18: JSON syntax error: syntax error while parsing object key - unexpected ','; expected string literal"},
      {"", "s.json:1:1: JSON syntax error: syntax error while parsing value - unexpected end of input; expected '[', '{', or a literal"},
      {"{\"primitives\": []} x",
       "s.json:1:20: JSON syntax error: syntax error while parsing value - invalid literal; last read: "
       "'\"primitives\": []} x'; expected end of input"},
      {"[]", "s.json: expected a JSON object {\"primitives\": [...]}, got an array"},
      {"{}", "s.json: primitives: missing field"},
      {"{\"primitives\": {}}", "s.json: primitives: expected an array, got an object"},
      {"{\"primitives\": [], \"camera\": 1}", "s.json: camera: unknown key (the top level holds only \"primitives\")"},
      {"{\"primitives\": [], \"primitives\": []}", "s.json: (top level): duplicate key 'primitives'"},
      {"{\"primitives\": [1]}", "s.json: primitives[0]: expected an object, got a number"},
      {"{\"primitives\": [{\"lo\": [0,0,0]}]}", "s.json: primitives[0].type: missing field"},
      {"{\"primitives\": [{\"type\": 3}]}", "s.json: primitives[0].type: expected a string, got a number"},
      {"{\"primitives\": [{\"type\": \"torus\"}]}",
       "s.json: primitives[0].type: unknown primitive type 'torus' (known: box, obb, grid, triangle, quad, sphere, disk, plane, cylinder, ellipsoid, cone, quadric, mesh)"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"color\": 1}]}",
       "s.json: primitives[0].color: unknown key for box (allowed: type, lo, hi)"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,0], \"lo\": [1,1,1]}]}",
       "s.json: primitives[0]: duplicate key 'lo'"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,0], \"hi\": [1,1,1]},\n"
       "                 {\"type\": \"box\", \"lo\": [0,0,0]}]}",
       "s.json: primitives[1].hi: missing field"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0], \"hi\": [1,1,1]}]}",
       "s.json: primitives[0].lo: expected 3 elements, got 2"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": 0, \"hi\": [1,1,1]}]}",
       "s.json: primitives[0].lo: expected an array of 3, got a number"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,0], \"hi\": [1,\"nan\",1]}]}",
       "s.json: primitives[0].hi[1]: non-finite value 'nan' (scenes must be finite)"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,0], \"hi\": [1,1,\"-inf\"]}]}",
       "s.json: primitives[0].hi[2]: non-finite value '-inf' (scenes must be finite)"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,1e39], \"hi\": [1,1,1]}]}",
       "s.json: primitives[0].lo[2]: out of float range '1e39'"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,0,\"1 \"], \"hi\": [1,1,1]}]}",
       "s.json: primitives[0].lo[2]: trailing characters after number '1 '"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,null,0], \"hi\": [1,1,1]}]}",
       "s.json: primitives[0].lo[1]: expected a number or a float string, got null"},
      {"{\"primitives\": [{\"type\": \"box\", \"lo\": [0,true,0], \"hi\": [1,1,1]}]}",
       "s.json: primitives[0].lo[1]: expected a number or a float string, got a boolean"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [1,0,1]}]}",
       "s.json: primitives[0].cells[1]: cell count 0 outside 1 ... 2^20"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [-3,1,1]}]}",
       "s.json: primitives[0].cells[0]: cell count -3 outside 1 ... 2^20"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [1,1,1048577]}]}",
       "s.json: primitives[0].cells[2]: cell count 1048577 outside 1 ... 2^20"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [1,1,18446744073709551615]}]}",
       "s.json: primitives[0].cells[2]: cell count 18446744073709551615 outside 1 ... 2^20"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [1,2.5,1]}]}",
       "s.json: primitives[0].cells[1]: expected an integer, got a number"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [1,\"2\",1]}]}",
       "s.json: primitives[0].cells[1]: expected an integer, got a string"},
      {"{\"primitives\": [{\"type\": \"grid\", \"lo\": [0,0,0], \"hi\": [1,1,1], \"cells\": [1048576,1048576,1]}]}",
       "s.json: primitives[0].cells: grid has 1099511627776 cells, more than 2^31-1"},
      {"{\"primitives\": [{\"type\": \"obb\", \"center\": [0,0,0], \"half\": [1,1,1],"
       " \"axes\": [[1,0,0],[0,1,0],[0,0,1.001]]}]}",
       "s.json: primitives[0].axes: axes[2] is not unit length (|a|^2 = 1.002001); axes must be orthonormal to 1e-5"},
      {"{\"primitives\": [{\"type\": \"obb\", \"center\": [0,0,0], \"half\": [1,1,1],"
       " \"axes\": [[1,0,0],[0.6,0.8,0],[0,0,1]]}]}",
       "s.json: primitives[0].axes: axes[0] and axes[1] are not orthogonal (dot = 0.600000); axes must be orthonormal to 1e-5"},
      {"{\"primitives\": [{\"type\": \"obb\", \"center\": [0,0,0], \"half\": [1,1,1],"
       " \"axes\": [[1,0,0],[0,1,0]]}]}",
       "s.json: primitives[0].axes: expected 3 elements, got 2"},
      {"{\"primitives\": [{\"type\": \"obb\", \"center\": [0,0,0], \"half\": [1,1,1],"
       " \"axes\": [[1,0,0],[0,1,0],[0,0]]}]}",
       "s.json: primitives[0].axes[2]: expected 3 elements, got 2"},
      {"{\"primitives\": [{\"type\": \"obb\", \"center\": [0,0,0], \"half\": [1,1,1],"
       " \"axes\": [[0,0,0],[0,1,0],[0,0,1]]}]}",
       "s.json: primitives[0].axes: axes[0] is not unit length (|a|^2 = 0.000000); axes must be orthonormal to 1e-5"},
  };
  for (const Case& c : cases) EXPECT_EQ(error_of([&] { parse_scene_json(c.text, "s.json"); }), c.error) << c.text;
}

TEST(SceneJson, AxesWithinToleranceAreAccepted) {
  // A rotation about z by 30 degrees written with 7 digits: orthonormal to about 1e-7.
  const Scene s = parse_scene_json(R"({"primitives": [{"type": "obb", "center": [0, 0, 0], "half": [1, 1, 1],
      "axes": [[0.8660254, 0.5, 0], [-0.5, 0.8660254, 0], [0, 0, 1]]}]})",
                                   "s.json");
  EXPECT_EQ(s.obbs.size(), 1u);
}

TEST(SceneJson, FormattedScenesReadBackBitExactly) {
  const unsigned seed = 7u;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-1e3f, 1e3f);
  Scene s;
  for (int i = 0; i < 60; ++i) {
    const glm::vec3 a(coord(rng), coord(rng), coord(rng)), b(coord(rng), coord(rng), coord(rng));
    switch (i % 3) {
      case 0: s.add(Box{glm::min(a, b), glm::max(a, b)}); break;
      case 1: {
        Obb o;
        o.center = a;
        o.half = glm::abs(b);
        s.add(o);
        break;
      }
      default: s.add(Grid{glm::min(a, b), glm::max(a, b), glm::ivec3(1 + i, 2, 3)}); break;
    }
  }
  s.add(Box{glm::vec3(-0.0f, 0x1p-149f, 0x1.fffffep+127f), glm::vec3(0.0f)});
  for (FloatFormat f : {FloatFormat::kShortest, FloatFormat::kHex}) {
    const std::string text = format_scene_json(s, f);
    const Scene r = parse_scene_json(text, "round.json");
    ASSERT_EQ(r.primitive_count(), s.primitive_count()) << "seed " << seed;
    for (std::size_t i = 0; i < s.boxes.size(); ++i)
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(bits(r.boxes.items[i].lo[a]), bits(s.boxes.items[i].lo[a])) << "seed " << seed << " box " << i;
        ASSERT_EQ(bits(r.boxes.items[i].hi[a]), bits(s.boxes.items[i].hi[a])) << "seed " << seed << " box " << i;
      }
    for (std::size_t i = 0; i < s.obbs.size(); ++i)
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(bits(r.obbs.items[i].center[a]), bits(s.obbs.items[i].center[a])) << "seed " << seed;
        ASSERT_EQ(bits(r.obbs.items[i].half[a]), bits(s.obbs.items[i].half[a])) << "seed " << seed;
      }
    for (std::size_t i = 0; i < s.grids.size(); ++i) {
      ASSERT_EQ(r.grids.items[i].cells, s.grids.items[i].cells);
      for (int a = 0; a < 3; ++a) ASSERT_EQ(bits(r.grids.items[i].hi[a]), bits(s.grids.items[i].hi[a])) << "seed " << seed;
    }
    EXPECT_EQ(r.boxes.ids, s.boxes.ids);
    EXPECT_EQ(r.obbs.ids, s.obbs.ids);
    EXPECT_EQ(r.grids.ids, s.grids.ids);
  }
}

// ---------------------------------------------------------------------------------------------
// Trace-result writers

RayBatch three_rays() {
  RayBatch b(3);
  b.set(0, Ray{{0, 0, -5}, {0, 0, 1}, 0.0f, 100.0f});
  b.set(1, Ray{{9, 9, -5}, {0, 0, 1}, 0.0f, 100.0f});
  b.set(2, Ray{{0, 0, -5}, {0, 0, 1}, 2.0f, 1.0f});  // tnear > tfar: invalid
  return b;
}

TraceResult closest_result(Fields f) {
  TraceResult r;
  r.hits.reset(16, f, Query::kClosest);
  r.hits.status[0] = kHit;
  r.hits.status[1] = kMiss;
  r.hits.status[2] = kInvalid;
  if (f & kFieldT) {
    r.hits.t[0] = 4.0f;
    r.hits.t_exit[0] = 0.1f;
  }
  if (f & kFieldId) {
    r.hits.id[0] = 7;
    r.hits.sub[0] = -1;
  }
  if (f & kFieldNormal) r.hits.ng[2][0] = -1.0f;
  if (f & kFieldUV) {
    r.hits.u[0] = 0.25f;
    r.hits.v[0] = 0x1p-149f;
  }
  return r;
}

TEST(TraceOutput, ClosestCsvHasOnlyRequestedColumns) {
  const RayBatch rays = three_rays();
  OutputOptions o;
  o.fields = kFieldT | kFieldId;
  EXPECT_EQ(format_trace_csv(rays, closest_result(o.fields), o),
            "ray,status,t,t_exit,id,sub\n"
            "0,hit,4,0.1,7,-1\n"
            "1,miss,,,,\n"
            "2,invalid,,,,\n");
  o.fields = kAllFields;
  o.format = FloatFormat::kHex;
  EXPECT_EQ(format_trace_csv(rays, closest_result(o.fields), o),
            "ray,status,t,t_exit,id,sub,ngx,ngy,ngz,u,v\n"
            "0,hit,0x1p+2,0x1.99999ap-4,7,-1,0x0p+0,0x0p+0,-0x1p+0,0x1p-2,0x1p-149\n"
            "1,miss,,,,,,,,,\n"
            "2,invalid,,,,,,,,,\n");
  o.fields = 0;
  EXPECT_EQ(format_trace_csv(rays, closest_result(0), o), "ray,status\n0,hit\n1,miss\n2,invalid\n");
}

TEST(TraceOutput, CountAndAnyCsv) {
  const RayBatch rays = three_rays();
  TraceResult r;
  r.hits.reset(16, 0, Query::kCount);
  r.hits.status[0] = kHit;
  r.hits.status[2] = kInvalid;
  r.hits.count[0] = 3;
  OutputOptions o;
  o.query = Query::kCount;
  o.fields = 0;
  EXPECT_EQ(format_trace_csv(rays, r, o), "ray,status,count\n0,hit,3\n1,miss,0\n2,invalid,\n");
  o.query = Query::kAny;
  r.hits.reset(16, 0, Query::kAny);
  r.hits.status[1] = kHit;
  r.hits.status[2] = kInvalid;
  EXPECT_EQ(format_trace_csv(rays, r, o), "ray,status\n0,miss\n1,hit\n2,invalid\n");
}

TEST(TraceOutput, AllCsvHasOneRowPerHit) {
  const RayBatch rays = three_rays();
  TraceResult r;
  HitRecord a;
  a.ray = 0;
  a.id = 1;
  a.t = 4.0f;
  a.t_exit = 6.0f;
  HitRecord b = a;
  b.id = 0;
  b.sub = 5;
  b.t = 4.5f;
  r.all = {a, b};
  OutputOptions o;
  o.query = Query::kAll;
  EXPECT_EQ(format_trace_csv(rays, r, o),
            "ray,status,t,t_exit,id,sub\n"
            "0,hit,4,6,1,-1\n"
            "0,hit,4.5,6,0,5\n"
            "2,invalid,,,,\n");
}

TEST(TraceOutput, JsonParsesAndCarriesTheSameValues) {
  const RayBatch rays = three_rays();
  OutputOptions o;
  o.fields = kAllFields;
  o.isa = "avx2";
  o.kernels = {"box.slab"};
  const nlohmann::json j = nlohmann::json::parse(format_trace_json(rays, closest_result(o.fields), o));
  EXPECT_EQ(j["query"], "closest");
  EXPECT_EQ(j["isa"], "avx2");
  EXPECT_EQ(j["kernels"], nlohmann::json::array({"box.slab"}));
  EXPECT_EQ(j["fields"], nlohmann::json::array({"t", "id", "normal", "uv"}));
  EXPECT_EQ(j["rays"], 3);
  ASSERT_EQ(j["results"].size(), 3u);
  const nlohmann::json& h = j["results"][0];
  EXPECT_EQ(h["status"], "hit");
  EXPECT_EQ(h["t"].get<float>(), 4.0f);
  EXPECT_EQ(static_cast<float>(h["t_exit"].get<double>()), 0.1f) << "shortest float text must read back";
  EXPECT_EQ(h["id"], 7);
  EXPECT_EQ(h["normal"][2].get<float>(), -1.0f);
  EXPECT_EQ(h["uv"][1].get<float>(), 0x1p-149f);
  EXPECT_EQ(j["results"][1], nlohmann::json({{"ray", 1}, {"status", "miss"}}));
  EXPECT_EQ(j["results"][2], nlohmann::json({{"ray", 2}, {"status", "invalid"}}));

  o.format = FloatFormat::kHex;
  const nlohmann::json x = nlohmann::json::parse(format_trace_json(rays, closest_result(o.fields), o));
  EXPECT_EQ(x["results"][0]["t_exit"], "0x1.99999ap-4");
}

TEST(TraceOutput, AllJsonGroupsHitsByRay) {
  const RayBatch rays = three_rays();
  TraceResult r;
  HitRecord a;
  a.ray = 0;
  a.id = 1;
  a.t = 4.0f;
  r.all = {a};
  OutputOptions o;
  o.query = Query::kAll;
  o.fields = kFieldId;
  const nlohmann::json j = nlohmann::json::parse(format_trace_json(rays, r, o));
  EXPECT_EQ(j["results"][0], nlohmann::json::parse(R"({"ray": 0, "status": "hit", "hits": [{"id": 1, "sub": -1}]})"));
  EXPECT_EQ(j["results"][1], nlohmann::json::parse(R"({"ray": 1, "status": "miss", "hits": []})"));
  EXPECT_EQ(j["results"][2], nlohmann::json::parse(R"({"ray": 2, "status": "invalid"})"));
}

}  // namespace
}  // namespace isect::io
