#include "tools/common/kernel_choice.h"

#include <cstdio>
#include <cstdlib>

#include "kernels/kernel_path.h"

namespace rls::tools {
namespace {

// kKernelChoices for a sentence: "avx512, avx2, scalar, neon".
std::string choice_list() {
  std::string list;
  for (const char* c = kKernelChoices; *c != '\0'; ++c)
    list += *c == '|' ? std::string(", ") : std::string(1, *c);
  return list;
}

}  // namespace

bool check_kernel_name(const std::string& name, std::string* why) {
  kernels::KernelPath path = kernels::KernelPath::kScalar;
  if (!kernels::parse_kernel_path(name.c_str(), &path).ok()) {
    *why = "'" + name + "' is not one of " + choice_list();
    return false;
  }
  if (!kernels::kernel_path_supported(path)) {
    *why = name + " is not available on this CPU or build (the best here is " +
           kernels::kernel_path_name(kernels::best_kernel_path()) + ")";
    return false;
  }
  return true;
}

bool apply_kernel_choice(const char* program, const char* flag_value) {
  const char* source = "--kernels";
  const char* name = flag_value;
  if (name == nullptr) {
    source = "RLS_KERNELS";
    name = std::getenv("RLS_KERNELS");
    if (name == nullptr || *name == '\0') return true;
  }
  std::string why;
  if (!check_kernel_name(name, &why)) {
    std::fprintf(stderr, "%s: %s %s\n", program, source, why.c_str());
    return false;
  }
  const Status status = kernels::select_kernel_path(name);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s %s\n", program, source, status.message());
    return false;
  }
  return true;
}

}  // namespace rls::tools
