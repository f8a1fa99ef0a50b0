#include "tools/bench/openblas_env.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace rls::tools::bench {
namespace {

constexpr const char* kVariables[] = {"OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"};
// Set in the re-executed process: what the first one removed ("" when nothing was set there).
constexpr const char* kMarker = "RLS_BENCH_OPENBLAS_ENV_WAS";

// "OPENBLAS_CORETYPE=Haswell OPENBLAS_L2_SIZE=512" for the variables set now, "" for none.
std::string current_settings() {
  std::string text;
  for (const char* name : kVariables) {
    const char* value = std::getenv(name);
    if (value == nullptr) continue;
    text += (text.empty() ? "" : " ") + std::string(name) + "=" + value;
  }
  return text;
}

bool keep_requested(char** argv) {
  for (char** arg = argv + 1; *arg != nullptr; ++arg) {
    if (std::strcmp(*arg, kKeepOpenblasEnvFlag) == 0) return true;
  }
  return false;
}

std::string g_note = "not set";

}  // namespace

void reexec_without_openblas_env(char** argv) {
  const char* was = std::getenv(kMarker);
  const std::string now = current_settings();
  if (was != nullptr) {
    // The re-executed process: never again, whatever happened.
    g_note = now.empty()
                 ? (*was == '\0' ? "not set" : "unset by re-exec (" + std::string(was) + ")")
                 : "still set after re-exec: " + now;
    return;
  }
  if (now.empty()) return;
  if (keep_requested(argv)) {
    g_note = std::string("kept (") + kKeepOpenblasEnvFlag + "): " + now;
    return;
  }
  setenv(kMarker, now.c_str(), 1);
  for (const char* name : kVariables)
    unsetenv(name);
  execv("/proc/self/exe", argv);
  // Only on failure: put things back and go on, saying so.
  const int error = errno;
  std::fprintf(stderr,
               "rlshape-bench: warning: re-exec without %s failed (%s); OpenBLAS keeps them\n",
               now.c_str(), std::strerror(error));
  unsetenv(kMarker);
  g_note = "still set (re-exec failed): " + now;
}

std::string openblas_env_note() {
  return g_note;
}

}  // namespace rls::tools::bench
