// Arrays that share no cache line with any other allocation: the storage starts on
// a 128-byte boundary and its length is rounded up to 128 bytes (two 64-byte lines,
// the span of the adjacent-line prefetch).  For scratch written by one thread in the
// hot loops: a thread's small per-row buffers allocated next to another thread's
// would otherwise share the lines at their ends, which the two cores then pass back
// and forth on every row (false sharing).
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace wr {

template <class T>
struct LineAllocator {
  using value_type = T;
  static constexpr std::size_t kAlign = 128;
  LineAllocator() = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = (n * sizeof(T) + kAlign - 1) / kAlign * kAlign;
    return static_cast<T*>(::operator new(bytes, std::align_val_t(kAlign)));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(kAlign)); }
  template <class U>
  bool operator==(const LineAllocator<U>&) const noexcept {
    return true;
  }
};

/// A std::vector on LineAllocator.
template <class T>
using LineVector = std::vector<T, LineAllocator<T>>;

}  // namespace wr
