// Which instruction set the kernels run on. Chosen once at startup (cpuid on x86; compile time on
// ARM) and printed in every log; tests may force a path to compare it with the scalar reference.
#pragma once

#include "runtime/parallel.h"
#include "runtime/status.h"

namespace rls::kernels {

enum class KernelPath : int { kScalar = 0, kAvx2Fma = 1, kNeon = 2 };

const char* kernel_path_name(KernelPath path);
// The best path this CPU and build support.
KernelPath best_kernel_path();
// The path in use (best_kernel_path() unless forced).
KernelPath active_kernel_path();
// Forces a path; kUnimplemented when the CPU or build lacks it.
Status set_kernel_path(KernelPath path);

// The worker pool GEMMs split their rows over; null (the default) runs on the calling thread.
// Set it before planning: scratch-size queries count its workers.
// Results do not depend on the number of workers.
void set_parallel_runner(ParallelRunner* runner);
ParallelRunner* parallel_runner();

}  // namespace rls::kernels
