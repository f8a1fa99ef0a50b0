// --kernels NAME and the RLS_KERNELS environment variable, the one way rlshape-sim, rlshape-export
// and rlshape-bench force a kernel path (avx512, avx2, scalar; neon on aarch64). A program applies
// the choice before it plans anything: kernel scratch sizes depend on the path.
#pragma once

#include <string>

namespace rls::tools {

// The values --kernels takes, for help texts and errors: the host paths of kernels/kernel_path.h
// (parse_kernel_path also takes "avx2+fma", the name logs print, for avx2; cortexm-dsp is a
// firmware path no host has).
constexpr const char* kKernelChoices = "avx512|avx2|scalar|neon";

// Whether `name` is a kernel path this CPU and build can run; if not, false with the reason in
// *why ("'fast' is not one of avx512, avx2, scalar, neon", "avx512 is not available ...").
bool check_kernel_name(const std::string& name, std::string* why);

// Chooses the kernel path: the flag's value (null when --kernels was not given) wins over
// RLS_KERNELS (ignored when unset or empty); with neither, the best path stays. On a bad or
// unavailable name prints one line, "<program>: --kernels <why>" or "<program>: RLS_KERNELS <why>",
// and returns false: the caller exits 2.
bool apply_kernel_choice(const char* program, const char* flag_value);

}  // namespace rls::tools
