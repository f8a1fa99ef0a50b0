#include "kernels/kernel_path.h"

#include <atomic>

namespace rls::kernels {
namespace {

// -1 until the first query: the choice is made lazily so that no static constructor runs cpuid
// before main (firmware has no guarantee about static init order with its startup code).
std::atomic<int> g_active_path{-1};
std::atomic<ParallelRunner*> g_runner{nullptr};

bool path_supported(KernelPath path) {
  switch (path) {
    case KernelPath::kScalar:
      return true;
    case KernelPath::kAvx2Fma:
#if defined(RLS_HAVE_AVX2_KERNELS) && (defined(__x86_64__) || defined(__i386__))
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
    case KernelPath::kNeon:
#if defined(RLS_HAVE_NEON_KERNELS) && defined(__aarch64__) && defined(__ARM_NEON)
      return true;
#else
      return false;
#endif
  }
  return false;
}

}  // namespace

const char* kernel_path_name(KernelPath path) {
  switch (path) {
    case KernelPath::kScalar:
      return "scalar";
    case KernelPath::kAvx2Fma:
      return "avx2+fma";
    case KernelPath::kNeon:
      return "neon";
  }
  return "unknown";
}

KernelPath best_kernel_path() {
  if (path_supported(KernelPath::kAvx2Fma)) return KernelPath::kAvx2Fma;
  if (path_supported(KernelPath::kNeon)) return KernelPath::kNeon;
  return KernelPath::kScalar;
}

KernelPath active_kernel_path() {
  int path = g_active_path.load(std::memory_order_relaxed);
  if (path < 0) {
    // Racing first calls all compute the same answer, so a plain store is enough.
    path = static_cast<int>(best_kernel_path());
    g_active_path.store(path, std::memory_order_relaxed);
  }
  return static_cast<KernelPath>(path);
}

Status set_kernel_path(KernelPath path) {
  if (!path_supported(path)) {
    return Status::Error(StatusCode::kUnimplemented,
                         "kernel path %s (%d) is not available on this CPU or build; best is %s",
                         kernel_path_name(path), static_cast<int>(path),
                         kernel_path_name(best_kernel_path()));
  }
  g_active_path.store(static_cast<int>(path), std::memory_order_relaxed);
  return Status::Ok();
}

void set_parallel_runner(ParallelRunner* runner) {
  g_runner.store(runner, std::memory_order_release);
}

ParallelRunner* parallel_runner() {
  return g_runner.load(std::memory_order_acquire);
}

}  // namespace rls::kernels
