// Two ways to count, because sanitizers own the allocator: under ASan/UBSan or TSan we register
// the sanitizer's malloc hook (every operator new ends in it); otherwise we replace operator
// new/delete and the malloc family and forward to glibc's __libc_* entry points. A replaced malloc
// under TSan would shadow its interceptor and crash the runtime while it starts.
#include "runtime/host/heap_guard.h"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RLS_HEAP_GUARD_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define RLS_HEAP_GUARD_HOOKS 1
#endif
#endif

namespace {
std::atomic<uint64_t> g_allocations{0};
std::atomic<uint64_t> g_at_startup_done{0};
std::atomic<bool> g_startup_done{false};

inline void count_one() {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace rls::heap_guard {

uint64_t allocation_count() {
  return g_allocations.load(std::memory_order_relaxed);
}

void mark_startup_done() {
  g_at_startup_done.store(allocation_count(), std::memory_order_relaxed);
  g_startup_done.store(true, std::memory_order_release);
}

bool startup_done() {
  return g_startup_done.load(std::memory_order_acquire);
}

uint64_t allocations_since_startup() {
  if (!startup_done()) return 0;
  return allocation_count() - g_at_startup_done.load(std::memory_order_relaxed);
}

bool active() {
  return true;
}

}  // namespace rls::heap_guard

#if defined(RLS_HEAP_GUARD_HOOKS)

// Declared here rather than through <sanitizer/allocator_interface.h>, which GCC does not ship;
// both GCC's and Clang's sanitizer runtimes export it.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, size_t) {
  count_one();
}
void on_free(const volatile void*) {}
struct InstallHooks {
  InstallHooks() { __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free); }
};
InstallHooks g_install_hooks;
}  // namespace

#else  // glibc: replace the allocator entry points

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
void* __libc_memalign(size_t, size_t);

void* malloc(size_t size) {
  count_one();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  count_one();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, size_t size) {
  count_one();
  return __libc_realloc(pointer, size);
}
void free(void* pointer) {
  __libc_free(pointer);
}
void* memalign(size_t alignment, size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  count_one();
  void* pointer = __libc_memalign(alignment, size);
  if (pointer == nullptr && size != 0) return 12;  // ENOMEM
  *out = pointer;
  return 0;
}
}  // extern "C"

namespace {
void* counted_new(size_t size) {
  for (;;) {
    void* pointer = malloc(size == 0 ? 1 : size);
    if (pointer != nullptr) return pointer;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}
void* counted_new_aligned(size_t size, std::align_val_t alignment) {
  const size_t align = static_cast<size_t>(alignment);
  for (;;) {
    void* pointer = memalign(align, size == 0 ? 1 : size);
    if (pointer != nullptr) return pointer;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}
}  // namespace

void* operator new(size_t size) {
  return counted_new(size);
}
void* operator new[](size_t size) {
  return counted_new(size);
}
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new[](size_t size, const std::nothrow_t&) noexcept {
  return malloc(size == 0 ? 1 : size);
}
void* operator new(size_t size, std::align_val_t alignment) {
  return counted_new_aligned(size, alignment);
}
void* operator new[](size_t size, std::align_val_t alignment) {
  return counted_new_aligned(size, alignment);
}
void operator delete(void* pointer) noexcept {
  free(pointer);
}
void operator delete[](void* pointer) noexcept {
  free(pointer);
}
void operator delete(void* pointer, size_t) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, size_t) noexcept {
  free(pointer);
}
void operator delete(void* pointer, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete(void* pointer, size_t, std::align_val_t) noexcept {
  free(pointer);
}
void operator delete[](void* pointer, size_t, std::align_val_t) noexcept {
  free(pointer);
}

#endif
