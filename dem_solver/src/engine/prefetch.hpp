// A hint to the cache that `address` will be read soon: no effect on
// results. The DEM loops use it where they read data scattered over the
// particle arrays (a pair's partner, a wall's candidates), so that several
// misses to memory overlap instead of stalling the loop one by one.
#pragma once

namespace fdcosim::dem {

template <class T>
inline void prefetch(const T* address) {
#if defined(__GNUC__)
  __builtin_prefetch(address);
#else
  (void)address;
#endif
}

}  // namespace fdcosim::dem
