// fuzz_rays_csv: isect::io::parse_rays_csv on any bytes gives rays or one InputError line
// (parser_check.h); never a crash, hang or unbounded allocation. A result has at most one ray per
// line of input, padded like every RayBatch.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "isect/io/rays_csv.h"
#include "parser_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace isect;
  const auto lines = static_cast<std::size_t>(std::count(data, data + size, std::uint8_t{'\n'})) + 1;
  fuzz::check_parser(
      data, size, "fuzz_rays_csv", "input.csv", [](std::string_view bytes) { return io::parse_rays_csv(bytes, "input.csv"); },
      [&](const RayBatch& b) {
        if (b.size() > lines) fuzz::parser_violation("fuzz_rays_csv", "more rays than lines");
        if (b.padded_size() != padded_count(b.size())) fuzz::parser_violation("fuzz_rays_csv", "batch not padded");
      });
  return 0;
}
