// Counts operator new calls for the planners' allocation tests (the hot loop must not allocate;
// Eigen's own buffers go through malloc and are not counted). Include it in exactly one source
// file of a test binary: it replaces the global operator new / delete of that program.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

// GCC sees free() on a pointer "from operator new"; here operator new is malloc by definition.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
inline std::atomic<long> g_news{0};
void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop
