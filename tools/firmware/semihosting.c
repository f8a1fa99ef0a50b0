/* The two semihosting calls of semihosting.h (ARM "Semihosting for AArch32 and AArch64", v2). */
#include "tools/firmware/semihosting.h"

#include <stdint.h>

enum {
  kSysWrite0 = 0x04,
  kSysExit = 0x18,
  /* SYS_EXIT reasons (the 32-bit ABI passes the reason itself in r1, not a block). */
  kAdpStoppedApplicationExit = 0x20026,
  kAdpStoppedRunTimeErrorUnknown = 0x20023,
};

static uint32_t semihost_call(uint32_t operation, const void* argument) {
  register uint32_t r0 __asm("r0") = operation;
  register const void* r1 __asm("r1") = argument;
  /* "memory": the host reads the string (and may write blocks) behind the compiler's back. */
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void rls_semihost_write0(const char* text) {
  semihost_call(kSysWrite0, text);
}

void rls_semihost_exit(int code) {
  const uint32_t reason = code == 0 ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeErrorUnknown;
  semihost_call(kSysExit, (const void*)(uintptr_t)reason);
  for (;;) {
  }
}
