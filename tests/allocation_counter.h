// Counts heap allocations: replaces the global operator new and delete of the test program
// that includes this header (include it in exactly one file of a program). Counting is on
// while allocation_counter::counting is set.
#pragma once
#include <atomic>
#include <cstdlib>
#include <new>

namespace allocation_counter {
inline std::atomic<bool> counting{false};
inline std::atomic<long> count{0};

// Allocations made by f().
template <typename F>
long during(F &&f) {
    count = 0;
    counting = true;
    f();
    counting = false;
    return count.load();
}
}  // namespace allocation_counter

// GCC may inline these into callers and then see free() of operator new's memory; they are a
// matched pair by construction.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void *operator new(std::size_t n) {
    if (allocation_counter::counting) ++allocation_counter::count;
    if (void *p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void *p) noexcept {
    std::free(p);
}
void operator delete(void *p, std::size_t) noexcept {
    std::free(p);
}
#pragma GCC diagnostic pop
