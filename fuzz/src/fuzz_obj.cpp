// fuzz_obj: isect::io::parse_obj on any bytes gives a valid mesh (finite vertices, indices in range)
// or one InputError line (parser_check.h); never a crash, hang or unbounded allocation.
#include <cstddef>
#include <cstdint>

#include "isect/io/mesh_io.h"
#include "mesh_check.h"
#include "parser_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace isect;
  fuzz::check_parser(
      data, size, "fuzz_obj", "input.obj", [](std::string_view bytes) { return io::parse_obj(bytes, "input.obj"); },
      [](const Mesh& m) { fuzz::check_mesh(m, "fuzz_obj"); });
  return 0;
}
