// isect/aligned.h — kAlignment-aligned storage for SoA arrays.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

#include "isect/platform.h"

namespace isect {

/// std::allocator that hands out kAlignment-aligned blocks (for SoA lanes read with aligned loads).
template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(kAlignment)));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(kAlignment)); }
  template <class U>
  bool operator==(const AlignedAllocator<U>&) const noexcept { return true; }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

/// n rounded up to a multiple of kMaxWidth, the padding every batch carries.
constexpr std::size_t padded_count(std::size_t n) { return (n + kMaxWidth - 1) / kMaxWidth * kMaxWidth; }

}  // namespace isect
