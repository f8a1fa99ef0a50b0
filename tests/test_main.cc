// The main of every GoogleTest binary: GoogleTest's own, after checking the kernel path the
// binary runs on. RLS_KERNELS picks it as it does for the programs (kernels/kernel_path.h:
// default_kernel_path), so CI runs the same tests on avx2 and scalar on a CPU that has more;
// a name that is wrong or not available here fails the binary rather than silently testing the
// best path.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "kernels/kernel_path.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const char* name = std::getenv("RLS_KERNELS");
  if (name != nullptr && *name != '\0') {
    rls::kernels::KernelPath path = rls::kernels::KernelPath::kScalar;
    const rls::Status status = rls::kernels::parse_kernel_path(name, &path);
    if (!status.ok() || !rls::kernels::kernel_path_supported(path)) {
      std::fprintf(stderr, "RLS_KERNELS=%s: %s\n", name,
                   status.ok() ? "not available on this CPU or build" : status.message());
      return 2;
    }
  }
  std::printf("kernel path %s\n",
              rls::kernels::kernel_path_name(rls::kernels::default_kernel_path()));
  return RUN_ALL_TESTS();
}
