// Host test of the firmware's formatter (tiny_printf.c) against the C library: every integer,
// string and character conversion the libraries use must print exactly as printf does, including
// truncation and the return value; floats, which tiny_printf prints in a simplified way, must
// agree on the value to the digits it keeps. Exit 0 when all agree, else 1 with the differences.
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" int rls_tiny_snprintf(char* out, size_t capacity, const char* format, ...);

namespace {

int g_failures = 0;

template <typename... Args>
void same(size_t capacity, const char* format, Args... args) {
  char want[256];
  char have[256];
  std::memset(want, 'W', sizeof(want));
  std::memset(have, 'H', sizeof(have));
  const int want_length = std::snprintf(want, capacity, format, args...);
  const int have_length = rls_tiny_snprintf(have, capacity, format, args...);
  if (want_length != have_length || (capacity > 0 && std::strcmp(want, have) != 0)) {
    std::fprintf(stderr, "format \"%s\" (capacity %zu): libc \"%s\" (%d), tiny \"%s\" (%d)\n",
                 format, capacity, capacity > 0 ? want : "", want_length, capacity > 0 ? have : "",
                 have_length);
    ++g_failures;
  }
}

void close_to(const char* format, double value, double tolerance) {
  char have[64];
  rls_tiny_snprintf(have, sizeof(have), format, value);
  const double parsed = std::strtod(have, nullptr);
  if (!(std::fabs(parsed - value) <= tolerance * (std::fabs(value) > 1 ? std::fabs(value) : 1))) {
    std::fprintf(stderr, "format \"%s\" of %.17g gave \"%s\"\n", format, value, have);
    ++g_failures;
  }
}

}  // namespace

int main() {
  const int ints[] = {0, 1, -1, 7, 42, -42, 1000, 123456789, INT32_MAX, INT32_MIN};
  for (int v : ints) {
    same(256, "%d", v);
    same(256, "x%dx", v);
    same(256, "%5d|%-5d|%05d", v, v, v);
    same(256, "%u %x %X %o", static_cast<unsigned>(v), static_cast<unsigned>(v),
         static_cast<unsigned>(v), static_cast<unsigned>(v));
    same(256, "%02x %08x", static_cast<unsigned>(v), static_cast<unsigned>(v));
    same(256, "%+d % d %.3d", v, v, v);
  }
  const long long wide[] = {0, -1, INT64_MAX, INT64_MIN, 1234567890123LL};
  for (long long v : wide) {
    same(256, "%lld %llu %lldx", v, static_cast<unsigned long long>(v), v);
    same(256, "%ld %lu", static_cast<long>(v), static_cast<unsigned long>(v));
    same(256, "%zu %jd", static_cast<size_t>(v), static_cast<intmax_t>(v));
  }
  same(256, "%s|%16s|%-16s|%.3s|%c%c", "conv1.weight", "q", "p", "abcdef", 'o', 'k');
  same(256, "%-40s %s", "q.act_f32", "51,200 B");
  same(256, "100%% %s", static_cast<const char*>(nullptr) == nullptr ? "none" : "?");
  same(256, "%*d|%-*d|%.*s", 6, 42, 6, 42, 2, "xyz");
  // Truncation: the output stops at capacity - 1, the return value is the full length.
  same(1, "%d", 12345);
  same(4, "%s", "abcdef");
  same(8, "gemm: lda=%d < %d", 3, 4);
  same(0, "%d", 5);
  close_to("%g", 0.02, 1e-6);
  close_to("%g", 2.5e-4, 1e-6);
  close_to("%g", -3.75, 1e-6);
  close_to("%g", 1e12, 1e-6);
  close_to("%f", 123.456, 1e-6);
  close_to("%e", 6.02e23, 1e-6);
  if (g_failures != 0) {
    std::fprintf(stderr, "tiny_printf: %d differences from the C library\n", g_failures);
    return 1;
  }
  std::printf("tiny_printf: agrees with the C library\n");
  return 0;
}
