// Counting the heap allocations of a stretch of code, for the "no allocation
// in the step" tests (issue 8). allocation_counter.cpp replaces the global
// operator new and delete of the executable it is linked into, so such tests
// have executables of their own (the other tests keep the sanitizers' checks of
// new against delete); the memory still comes from malloc, which the
// sanitizers watch. TALUS_TEST_ALLOCATION_TRACE=1 prints a backtrace of each
// counted allocation (resolve the offsets with addr2line -f -C -e EXECUTABLE).
#pragma once

#include <cstddef>

namespace talus::test {

// Counts from zero, on every thread, until stop_counting_allocations(), which returns the count.
void start_counting_allocations();
std::size_t stop_counting_allocations();

}  // namespace talus::test
