#pragma once
// A counting global allocator for test and benchmark binaries: malloc, calloc, realloc, posix_memalign and the
// replaceable operator new/delete forward to glibc's allocator and first call rangesift::testing::on_allocation(kind),
// which the binary defines (per-thread tallies, a thread-local switch, ...). operator new goes straight to glibc, so
// one `new` is counted once (as new_op), not again as malloc. OpenCV (fastMalloc) and Highway (AllocateAligned)
// allocate with the malloc family, so both kinds matter on the frame path.
// Include it in exactly one source file of a binary, never in a library: it replaces the process-wide allocator.
#include <cerrno>
#include <cstddef>
#include <new>

namespace rangesift::testing {
enum class AllocKind { new_op, malloc_family };
// Must not allocate (it runs inside the allocator).
void on_allocation(AllocKind kind) noexcept;
}  // namespace rangesift::testing

// ASan and TSan own malloc/free and operator new/delete (a block from __libc_malloc freed through the sanitizer's
// free crashes, and their start-up allocates before this binary's globals exist): under a sanitizer nothing is
// replaced, and the allocation tests skip (RANGESIFT_COUNTING_ALLOCATOR 0).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RANGESIFT_COUNTING_ALLOCATOR 0
#else
#define RANGESIFT_COUNTING_ALLOCATOR 1

extern "C" void* __libc_malloc(std::size_t);                 // NOLINT
extern "C" void* __libc_calloc(std::size_t, std::size_t);    // NOLINT
extern "C" void* __libc_realloc(void*, std::size_t);         // NOLINT
extern "C" void* __libc_memalign(std::size_t, std::size_t);  // NOLINT
extern "C" void __libc_free(void*);                          // NOLINT

extern "C" void* malloc(std::size_t n) noexcept {
  rangesift::testing::on_allocation(rangesift::testing::AllocKind::malloc_family);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) noexcept {
  rangesift::testing::on_allocation(rangesift::testing::AllocKind::malloc_family);
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) noexcept {
  rangesift::testing::on_allocation(rangesift::testing::AllocKind::malloc_family);
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** p, std::size_t align, std::size_t n) noexcept {
  rangesift::testing::on_allocation(rangesift::testing::AllocKind::malloc_family);
  *p = __libc_memalign(align, n);
  return *p != nullptr ? 0 : ENOMEM;
}

void* operator new(std::size_t n) {
  rangesift::testing::on_allocation(rangesift::testing::AllocKind::new_op);
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  rangesift::testing::on_allocation(rangesift::testing::AllocKind::new_op);
  const auto align = static_cast<std::size_t>(a);
  if (void* p = __libc_memalign(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
#endif  // RANGESIFT_COUNTING_ALLOCATOR
