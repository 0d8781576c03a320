// Heap-allocation counting for the "per-step code allocates nothing" tests and the kernel bench
// (STYLE.md, Model/Data split). Linking the object library `rs_allocation_counter` replaces the
// process's malloc, calloc, realloc and aligned allocators (glibc's __libc_* underneath), so C++
// operator new (libstdc++ calls malloc) and the C libraries (SUNDIALS, HDF5) are counted alike, on
// every thread. Link it only into a program of its own: it changes that program's allocator.
#pragma once

namespace rotorsweep::test {

// Allocations (malloc, calloc, realloc, aligned_alloc, memalign, posix_memalign calls) since the
// program started, all threads.
long HeapAllocations();

// Allocations since construction: `AllocationScope s; work(); CHECK(s.Count() == 0);`
class AllocationScope {
 public:
  AllocationScope() : start_(HeapAllocations()) {}
  long Count() const { return HeapAllocations() - start_; }

 private:
  long start_;
};

}  // namespace rotorsweep::test
