// The command's allocations of 2 MiB and more ask for transparent huge pages.
// A large frame moves hundreds of MiB of fresh buffers through the pipeline
// each frame (the casters' segments, the bands, the finished image, each
// encoded and decoded once); glibc maps blocks that large anew each time, and
// touched 4 KiB at a time their page faults took a third of a 2048x2048
// frame. This does what GLIBC_TUNABLES=glibc.malloc.hugetlb=1 does, without
// asking the user to set it. Only the command replaces operator new: a program
// that embeds the library keeps its own. (Off under AddressSanitizer, which
// brings its own.)
#if !defined(__SANITIZE_ADDRESS__)
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;

void* allocate(std::size_t n) {
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  if (n >= kHugePage) {  // the whole huge pages inside the block
    const std::uintptr_t lo = (std::uintptr_t(p) + kHugePage - 1) & ~(kHugePage - 1);
    const std::uintptr_t hi = (std::uintptr_t(p) + n) & ~(kHugePage - 1);
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  }
  return p;
}

}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
