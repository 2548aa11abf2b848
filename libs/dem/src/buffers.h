// Buffers that the engine rebuilds at every neighbour-list rebuild. Touching fresh memory
// costs a page fault per 4 KiB page: 2.7 ms per MB on the 2-core CI VM (measured: a fresh
// 7.5 MB buffer took 20 ms to touch, a reused one 0.2 ms), more than building the list. So
// these buffers live as long as the simulation, never shrink, and grow with headroom, so that
// a list that gains a few entries per rebuild does not reallocate every time.
#ifndef BLENDSIM_DEM_SRC_BUFFERS_H_
#define BLENDSIM_DEM_SRC_BUFFERS_H_

#include <cstddef>
#include <vector>

namespace blendsim::dem::internal {

// Room for n elements, 25 % more when v must grow; drops the contents when it grows.
template <typename T>
void ReserveDiscarding(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  v.clear();  // nothing to copy into the larger block
  v.reserve(n + n / 4 + 64);
}

// v.size() == n afterwards; the contents are unspecified (the caller overwrites them all).
template <typename T>
void ResizeForOverwrite(std::vector<T>& v, std::size_t n) {
  ReserveDiscarding(v, n);
  v.resize(n);
}

// v == n copies of value afterwards.
template <typename T>
void AssignReusing(std::vector<T>& v, std::size_t n, const T& value) {
  ReserveDiscarding(v, n);
  v.assign(n, value);
}

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_BUFFERS_H_
