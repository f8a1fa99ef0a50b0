#include "kernels/kernel_path.h"

#include <atomic>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

namespace rls::kernels {
namespace {

// -1 until the first query: the choice is made lazily so that no static constructor runs cpuid
// before main (firmware has no guarantee about static init order with its startup code).
std::atomic<int> g_active_path{-1};
std::atomic<ParallelRunner*> g_runner{nullptr};

#if defined(__x86_64__) || defined(__i386__)
// XCR0: which register state the OS saves on a context switch. cpuid alone says what the core
// can do; without the OS saving YMM (bits 1-2) or ZMM and the mask registers (bits 5-7), using
// them corrupts other processes' state or faults.
unsigned long long read_xcr0() {
  unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return 0;
  if ((ecx & bit_OSXSAVE) == 0) return 0;
  unsigned int lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (static_cast<unsigned long long>(hi) << 32) | lo;
}

bool x86_has_avx2_fma() {
  unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return false;
  const bool fma = (ecx & bit_FMA) != 0;
  if (!__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx)) return false;
  const bool avx2 = (ebx & bit_AVX2) != 0;
  return fma && avx2 && (read_xcr0() & 0x6) == 0x6;
}

// AVX-512 F, DQ, BW and VL (every AVX-512 CPU since Skylake-SP has all four), with the OS saving
// XMM/YMM (bits 1-2), the opmask registers and both halves of ZMM (bits 5-7).
bool x86_has_avx512() {
  unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx)) return false;
  const unsigned int need = bit_AVX512F | bit_AVX512DQ | bit_AVX512BW | bit_AVX512VL;
  return (ebx & need) == need && x86_has_avx2_fma() && (read_xcr0() & 0xE6) == 0xE6;
}

bool x86_has_avx512_vnni() {
  unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx)) return false;
  return (ecx & bit_AVX512VNNI) != 0 && x86_has_avx512();
}

// L2 size in KB (ECX[31:16] of leaf 0x80000006), 0 when the leaf is absent.
unsigned int x86_l2_kilobytes() {
  unsigned int eax = 0, ebx = 0, ecx = 0, edx = 0;
  // The cast: GCC declares the result unsigned, Clang int.
  if (static_cast<unsigned int>(__get_cpuid_max(0x80000000u, nullptr)) < 0x80000006u) return 0;
  if (!__get_cpuid(0x80000006u, &eax, &ebx, &ecx, &edx)) return 0;
  return ecx >> 16;
}

constexpr int kCpuAvx2Fma = 1;
constexpr int kCpuAvx512 = 2;
constexpr int kCpuAvx512Vnni = 4;

// What the CPU offers, read once: cpuid traps to the hypervisor in a VM, and every path query
// and table lookup asks.
int cpu_features() {
  static std::atomic<int> known{-1};
  int bits = known.load(std::memory_order_relaxed);
  if (bits < 0) {
    bits = 0;
    if (x86_has_avx2_fma()) bits |= kCpuAvx2Fma;
    if (x86_has_avx512()) bits |= kCpuAvx512;
    if (x86_has_avx512_vnni()) bits |= kCpuAvx512Vnni;
    known.store(bits, std::memory_order_relaxed);
  }
  return bits;
}
#endif

}  // namespace

bool kernel_path_supported(KernelPath path) {
  switch (path) {
    case KernelPath::kScalar:
      return true;
    case KernelPath::kAvx2Fma:
#if defined(RLS_HAVE_AVX2_KERNELS) && (defined(__x86_64__) || defined(__i386__))
      return (cpu_features() & kCpuAvx2Fma) != 0;
#else
      return false;
#endif
    case KernelPath::kAvx512:
#if defined(RLS_HAVE_AVX512_KERNELS) && (defined(__x86_64__) || defined(__i386__))
      return (cpu_features() & kCpuAvx512) != 0;
#else
      return false;
#endif
    case KernelPath::kNeon:
#if defined(RLS_HAVE_NEON_KERNELS) && defined(__aarch64__) && defined(__ARM_NEON)
      return true;
#else
      return false;
#endif
    case KernelPath::kCortexMDsp:
#if defined(RLS_HAVE_CORTEXM_DSP_KERNELS) && defined(__ARM_FEATURE_DSP)
      return true;
#else
      return false;
#endif
    case KernelPath::kCortexMMve:
#if defined(RLS_HAVE_CORTEXM_MVE_KERNELS) && defined(__ARM_FEATURE_MVE) && (__ARM_FEATURE_MVE & 2)
      return true;
#else
      return false;
#endif
  }
  return false;
}

size_t cpu_l2_cache_bytes() {
#if defined(__x86_64__) || defined(__i386__)
  static std::atomic<long> known{-1};
  long bytes = known.load(std::memory_order_relaxed);
  if (bytes < 0) {
    bytes = static_cast<long>(x86_l2_kilobytes()) * 1024;
    known.store(bytes, std::memory_order_relaxed);
  }
  return static_cast<size_t>(bytes);
#else
  return 0;
#endif
}

bool cpu_has_avx512_vnni() {
#if defined(RLS_HAVE_AVX512_KERNELS) && (defined(__x86_64__) || defined(__i386__))
  return (cpu_features() & kCpuAvx512Vnni) != 0;
#else
  return false;
#endif
}

const char* kernel_path_name(KernelPath path) {
  switch (path) {
    case KernelPath::kScalar:
      return "scalar";
    case KernelPath::kAvx2Fma:
      return "avx2+fma";
    case KernelPath::kNeon:
      return "neon";
    case KernelPath::kAvx512:
      return "avx512";
    case KernelPath::kCortexMDsp:
      return "cortexm-dsp";
    case KernelPath::kCortexMMve:
      return "cortexm-mve";
  }
  return "unknown";
}

Status parse_kernel_path(const char* name, KernelPath* path) {
  struct Choice {
    const char* name;
    KernelPath path;
  };
  static constexpr Choice kChoices[] = {
      {"scalar", KernelPath::kScalar},
      {"avx2", KernelPath::kAvx2Fma},
      {"avx2+fma", KernelPath::kAvx2Fma},
      {"avx512", KernelPath::kAvx512},
      {"neon", KernelPath::kNeon},
      {"cortexm-dsp", KernelPath::kCortexMDsp},
      {"cortexm-mve", KernelPath::kCortexMMve},
  };
  if (name != nullptr) {
    for (const Choice& choice : kChoices) {
      if (std::strcmp(name, choice.name) == 0) {
        *path = choice.path;
        return Status::Ok();
      }
    }
  }
  return Status::Error(StatusCode::kInvalidArgument,
                       "kernel path '%s' is not one of avx512, avx2, scalar, neon, cortexm-dsp, "
                       "cortexm-mve",
                       name == nullptr ? "(null)" : name);
}

KernelPath best_kernel_path() {
  if (kernel_path_supported(KernelPath::kAvx512)) return KernelPath::kAvx512;
  if (kernel_path_supported(KernelPath::kAvx2Fma)) return KernelPath::kAvx2Fma;
  if (kernel_path_supported(KernelPath::kNeon)) return KernelPath::kNeon;
  if (kernel_path_supported(KernelPath::kCortexMMve)) return KernelPath::kCortexMMve;
  if (kernel_path_supported(KernelPath::kCortexMDsp)) return KernelPath::kCortexMDsp;
  return KernelPath::kScalar;
}

KernelPath default_kernel_path() {
  // Racing first calls all compute the same answer, so a plain store is enough.
  static std::atomic<int> known{-1};
  int path = known.load(std::memory_order_relaxed);
  if (path < 0) {
    KernelPath chosen = best_kernel_path();
#if defined(__unix__) || defined(__APPLE__)
    // Firmware has no environment; on a host RLS_KERNELS lets any program, tests included, run
    // another path for comparison.
    KernelPath named = KernelPath::kScalar;
    const char* name = std::getenv("RLS_KERNELS");
    if (name != nullptr && parse_kernel_path(name, &named).ok() && kernel_path_supported(named)) {
      chosen = named;
    }
#endif
    path = static_cast<int>(chosen);
    known.store(path, std::memory_order_relaxed);
  }
  return static_cast<KernelPath>(path);
}

KernelPath active_kernel_path() {
  int path = g_active_path.load(std::memory_order_relaxed);
  if (path < 0) {
    path = static_cast<int>(default_kernel_path());
    g_active_path.store(path, std::memory_order_relaxed);
  }
  return static_cast<KernelPath>(path);
}

Status set_kernel_path(KernelPath path) {
  if (!kernel_path_supported(path)) {
    return Status::Error(StatusCode::kUnimplemented,
                         "kernel path %s (%d) is not available on this CPU or build; best is %s",
                         kernel_path_name(path), static_cast<int>(path),
                         kernel_path_name(best_kernel_path()));
  }
  g_active_path.store(static_cast<int>(path), std::memory_order_relaxed);
  return Status::Ok();
}

Status select_kernel_path(const char* name) {
  KernelPath path = KernelPath::kScalar;
  RLS_RETURN_IF_ERROR(parse_kernel_path(name, &path));
  return set_kernel_path(path);
}

void set_parallel_runner(ParallelRunner* runner) {
  g_runner.store(runner, std::memory_order_release);
}

ParallelRunner* parallel_runner() {
  return g_runner.load(std::memory_order_acquire);
}

}  // namespace rls::kernels
