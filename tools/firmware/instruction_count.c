/* SysTick as an instruction counter under QEMU -icount (see instruction_count.h). */
#include "tools/firmware/instruction_count.h"

#define SYST_CSR (*(volatile uint32_t*)0xE000E010u) /* control and status */
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u) /* reload value */
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u) /* current value (counts down) */
#define SYST_CSR_ENABLE 1u
#define SYST_CSR_CLKSOURCE 4u /* the processor clock, not the external reference */
#define SYST_CSR_COUNTFLAG (1u << 16)
#define SYST_MAX 0x00FFFFFFu

void rls_count_start(void) {
  SYST_CSR = 0;
  SYST_RVR = SYST_MAX;
  SYST_CVR = 0; /* any write clears the counter (and COUNTFLAG); it reloads on the next tick */
  SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_CLKSOURCE;
  (void)SYST_CSR; /* clears COUNTFLAG should the reload already have happened */
}

uint32_t rls_count_lap(void) {
  const uint32_t now = SYST_CVR;
  const uint32_t wrapped = SYST_CSR & SYST_CSR_COUNTFLAG;
  rls_count_start();
  if (wrapped != 0) return UINT32_MAX;
  /* The first tick after start reloads 0 -> SYST_MAX, then each tick counts down by one. */
  /* At most 2^24 ticks x 125: no overflow before the division. */
  return (SYST_MAX - now + 1u) * RLS_TICKS_TO_INSTRUCTIONS / RLS_TICKS_TO_INSTRUCTIONS_DIVISOR;
}

uint32_t rls_count_check(uint32_t iterations) {
  rls_count_start();
  __asm volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(iterations)
      :
      : "cc");
  return rls_count_lap();
}
