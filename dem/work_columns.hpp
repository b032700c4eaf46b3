// Work columns kept from step to step. "No allocation in the step" (issue 8):
// the scratch arrays of the rebuilds, sorts and contact loops are members of
// the objects that use them, sized again at each use, so that once they have
// grown a step asks the heap for nothing. A count that wanders around its
// working size (pairs, cells, wall slots, touching contacts) would make an
// exact-size vector grow by a few entries at each new high, so these helpers
// grow a column with a quarter to spare. Tested by counting every allocation
// of a settling heap's steps (tests/dem/allocations/).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace talus::dem {

// Capacity for at least `size` entries; when it must grow, a quarter more (and 64) besides.
template <class T>
void reserve_with_headroom(std::vector<T>& column, std::size_t size) {
  if (column.capacity() < size) column.reserve(size + size / 4 + 64);
}

// resize and assign with that growth rule (the standard ones reallocate to the exact size).
template <class T>
void resize_column(std::vector<T>& column, std::size_t size) {
  reserve_with_headroom(column, size);
  column.resize(size);
}
template <class T>
void fill_column(std::vector<T>& column, std::size_t size, const T& value) {
  reserve_with_headroom(column, size);
  column.assign(size, value);
}
template <class T, class Iterator>
void copy_into_column(std::vector<T>& column, Iterator first, Iterator last) {
  reserve_with_headroom(column, static_cast<std::size_t>(last - first));
  column.assign(first, last);
}

// column[i] becomes the old column[kept[i]]: gathered into `spare`, then swapped with it, so the
// spare keeps the old storage for the next column of its type.
template <class T>
void gather_column(std::vector<T>& column, const std::vector<std::int32_t>& kept, std::vector<T>& spare) {
  resize_column(spare, kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) spare[i] = column[static_cast<std::size_t>(kept[i])];
  column.swap(spare);
}

}  // namespace talus::dem
