// Shared by the shape tests (ellipsoid_test.cpp, quadric_test.cpp): the ulp errors of a kernel's
// roots against the exact reference over a set of cases, misses counted apart.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "isect/reference.h"

namespace isect::testing {

/// |t − t_exact| in ulps per hit case; a case the kernel misses counts in `misses` only.
struct UlpErrors {
  std::size_t n = 0, misses = 0;
  std::int64_t worst = 0;
  std::vector<std::int64_t> all;
  void add(bool hit, float t, float exact) {
    ++n;
    if (!hit) {
      ++misses;
      return;
    }
    const std::int64_t d = std::llabs(ref::ulp_diff(t, exact));
    worst = std::max(worst, d);
    all.push_back(d);
  }
  std::int64_t median() {
    if (all.empty()) return 0;
    std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
    return all[all.size() / 2];
  }
};

}  // namespace isect::testing
