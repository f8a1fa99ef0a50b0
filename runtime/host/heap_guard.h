// Heap guard: counts every heap allocation (operator new and the malloc family) so that tests and
// rlshape-sim can prove the training loop allocates nothing after startup. Linking the
// rls_heap_guard library installs the counter; the product libraries never link it.
#pragma once

#include <cstdint>

namespace rls::heap_guard {

// Allocations since the process started.
uint64_t allocation_count();
// Declares startup finished: every allocation from now on is counted as a violation.
void mark_startup_done();
bool startup_done();
// Allocations since mark_startup_done() (0 before it is called).
uint64_t allocations_since_startup();
// True when the counter is really installed in this build (it is in every build that links the
// library; the query exists so a summary can say what its zero means).
bool active();

}  // namespace rls::heap_guard
