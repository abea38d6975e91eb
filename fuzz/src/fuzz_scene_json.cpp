// fuzz_scene_json: isect::io::parse_scene_json on any bytes gives a scene or one InputError line
// (parser_check.h); never a crash, hang or unbounded allocation. A scene that parses is written
// back with format_scene_json (shortest decimal and hex) and must read back to the same
// primitives, ids, sub-indices and float bits (scene_json.h promises the round trip).
// Relative mesh paths resolve in fuzz/data, which holds a few tiny meshes the seeds name.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "isect/io/scene_json.h"
#include "mesh_check.h"
#include "parser_check.h"

namespace {

using namespace isect;

template <class P>
bool same_array(const PrimitiveArray<P>& a, const PrimitiveArray<P>& b) {
  return a.items.size() == b.items.size() && a.ids == b.ids && a.subs == b.subs &&
         (a.items.empty() || std::memcmp(a.items.data(), b.items.data(), a.items.size() * sizeof(P)) == 0);
}

bool same_scene(const Scene& a, const Scene& b) {
  return same_array(a.boxes, b.boxes) && same_array(a.obbs, b.obbs) && same_array(a.grids, b.grids) &&
         same_array(a.triangles, b.triangles) && same_array(a.quads, b.quads) && a.next_id == b.next_id;
}

void check_round_trip(const Scene& s) {
  for (io::FloatFormat format : {io::FloatFormat::kShortest, io::FloatFormat::kHex}) {
    const std::string text = io::format_scene_json(s, format);
    Scene back;
    try {
      back = io::parse_scene_json(text, "written.json", std::filesystem::path(ISECT_FUZZ_MESH_DIR));
    } catch (const io::InputError& e) {
      fuzz::parser_violation("fuzz_scene_json", std::string("the written scene does not read back: ") + e.what());
    }
    if (!same_scene(s, back))
      fuzz::parser_violation("fuzz_scene_json", std::string("the written scene reads back different (") +
                                                    (format == io::FloatFormat::kHex ? "hex" : "shortest") + ")");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::check_parser(
      data, size, "fuzz_scene_json", "input.json",
      [](std::string_view bytes) {
        return io::parse_scene_json(bytes, "input.json", std::filesystem::path(ISECT_FUZZ_MESH_DIR));
      },
      [](const Scene& s) { check_round_trip(s); });
  return 0;
}
