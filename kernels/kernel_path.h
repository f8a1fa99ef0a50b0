// Which instruction set the kernels run on. Chosen once at startup (cpuid and XGETBV on x86;
// compile time on ARM) and printed in every log; RLS_KERNELS or a program's --kernels flag, and
// tests, may force a path to compare it with another.
#pragma once

#include <cstddef>

#include "runtime/parallel.h"
#include "runtime/status.h"

namespace rls::kernels {

// The values are stable (logs and tests name them); kCortexMDsp came last. kCortexMDsp is the
// ARMv7E-M DSP extension (SMLAD and friends, __ARM_FEATURE_DSP), chosen at compile time on
// Cortex-M4/M7; only the int16-activation inference layers (kernels/direct_s16.h) have a DSP
// version, everything else runs its scalar code on that path. kCortexMMve is Helium (Armv8.1-M
// MVE with floating point, __ARM_FEATURE_MVE & 2: Cortex-M55/M85), chosen at compile time over
// the DSP path it extends; it has the int8 inference's entries (int16 layers, quantisation).
enum class KernelPath : int {
  kScalar = 0,
  kAvx2Fma = 1,
  kNeon = 2,
  kAvx512 = 3,
  kCortexMDsp = 4,
  kCortexMMve = 5
};

// "scalar", "avx2+fma", "neon", "avx512", "cortexm-dsp", "cortexm-mve".
const char* kernel_path_name(KernelPath path);
// The inverse, also accepting "avx2" for "avx2+fma"; kInvalidArgument names the choices.
Status parse_kernel_path(const char* name, KernelPath* path);
// Whether this CPU and build can run a path.
bool kernel_path_supported(KernelPath path);
// Whether the CPU has AVX-512 VNNI (vpdpwssd) on top of the kAvx512 path: the int16-activation
// layers use it when present, else their AVX2 code.
bool cpu_has_avx512_vnni();
// The per-core L2 cache in bytes as cpuid reports it (leaf 0x80000006, on AMD and Intel alike),
// read once; 0 where it is not known (not x86). The GEMMs size the blocks that share L2 from it.
size_t cpu_l2_cache_bytes();
// The best path this CPU and build support.
KernelPath best_kernel_path();
// The path a program starts on: the one RLS_KERNELS names when it is set, valid and available
// on this CPU (hosted builds only; programs report a bad value themselves, see
// tools/common/kernel_choice.h), else best_kernel_path(). Read once.
KernelPath default_kernel_path();
// The path in use (default_kernel_path() unless forced).
KernelPath active_kernel_path();
// Forces a path; kUnimplemented when the CPU or build lacks it.
Status set_kernel_path(KernelPath path);
// parse_kernel_path then set_kernel_path: what RLS_KERNELS and --kernels do.
Status select_kernel_path(const char* name);

// The worker pool GEMMs split their rows over; null (the default) runs on the calling thread.
// Set it before planning: scratch-size queries count its workers.
// Results do not depend on the number of workers.
void set_parallel_runner(ParallelRunner* runner);
ParallelRunner* parallel_runner();

// Runs one scope on another path (and, with the two-argument form, another worker pool), then
// puts back the path and pool that were active before, on every way out of the scope: a case
// that compares paths (tests, the bench's AVX2 figures beside AVX-512) cannot leave the rest of
// the program on the wrong one. status() is set_kernel_path's answer; when it failed the path
// is unchanged. Restoring cannot fail: the previous path was active, so it is available.
class PathScope {
 public:
  explicit PathScope(KernelPath path)
      : previous_path_(active_kernel_path()),
        previous_runner_(parallel_runner()),
        sets_runner_(false),
        status_(set_kernel_path(path)) {}
  PathScope(KernelPath path, ParallelRunner* runner) : PathScope(path) {
    sets_runner_ = true;
    set_parallel_runner(runner);
  }
  ~PathScope() {
    if (sets_runner_) set_parallel_runner(previous_runner_);
    static_cast<void>(set_kernel_path(previous_path_));  // available: it was active
  }
  PathScope(const PathScope&) = delete;
  PathScope& operator=(const PathScope&) = delete;

  const Status& status() const { return status_; }

 private:
  KernelPath previous_path_;
  ParallelRunner* previous_runner_;
  bool sets_runner_;
  Status status_;
};

}  // namespace rls::kernels
