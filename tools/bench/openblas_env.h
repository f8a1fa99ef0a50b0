// OpenBLAS reads OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE once, when the library initialises, which
// for a library linked into rlshape-bench is before main. This workplace sets both (to pin old
// OpenBLAS builds to AVX2), and a peer must be measured at its best, so the bench starts itself
// again without them: the only robust way to have OpenBLAS choose its own kernels while still
// timing it in the same process, sample by sample beside rlshape. rlshape reads neither variable,
// so its own figures are the same either way.
#pragma once

#include <string>

namespace rls::tools::bench {

// The switch that keeps the variables (to measure OpenBLAS as the environment pins it).
constexpr const char* kKeepOpenblasEnvFlag = "--keep-openblas-env";

// Call first thing in main. When either variable is set and argv has no --keep-openblas-env,
// re-executes /proc/self/exe with the same arguments and both variables removed (once: the new
// process is marked). Returns only when nothing had to be done, or when the exec failed (then a
// warning is printed and the report says the variables were still set).
void reexec_without_openblas_env(char** argv);

// What happened, for the report: "unset by re-exec (OPENBLAS_CORETYPE=Haswell ...)", "not set",
// "kept (--keep-openblas-env): ..." or "still set (re-exec failed): ...".
std::string openblas_env_note();

}  // namespace rls::tools::bench
