/* Instructions executed between two points, measured under qemu-system-arm with -icount shift=0.
 * With that option QEMU's virtual clock advances exactly 1 ns per guest instruction, and the
 * SysTick timer (CPU clock source) counts that clock at the board's SYSCLK, 25 MHz on the MPS2
 * AN500: one tick is 40 instructions; 32 MHz on the MPS3 AN547: one tick is 31.25. On a board the
 * same ticks are CPU cycles (a Cortex-M7 dual-issues and waits on flash, so cycles !=
 * instructions), and the scale factor below would be 1: set RLS_TICKS_TO_INSTRUCTIONS
 * accordingly, or read DWT->CYCCNT there instead.
 * The figure is only meaningful under -icount: without it the virtual clock follows the host's
 * real time. rls_count_check() times a loop of known length so that a run shows whether it was. */
#ifndef RLS_TOOLS_FIRMWARE_INSTRUCTION_COUNT_H_
#define RLS_TOOLS_FIRMWARE_INSTRUCTION_COUNT_H_

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* 1e9 ns per second / SYSCLK ticks per second, at -icount shift=0 (1 ns per instruction), as a
 * fraction: the AN547's 31.25 is not a whole number. */
#if defined(RLS_BOARD_mps3_an547)
#define RLS_TICKS_TO_INSTRUCTIONS 125u
#define RLS_TICKS_TO_INSTRUCTIONS_DIVISOR 4u
#else
#define RLS_TICKS_TO_INSTRUCTIONS 40u
#define RLS_TICKS_TO_INSTRUCTIONS_DIVISOR 1u
#endif

/* Starts SysTick free-running from its 24-bit maximum (no interrupt). */
void rls_count_start(void);
/* Instructions since rls_count_start(), in units of one tick (40 or 31.25); UINT32_MAX if the
 * 24-bit counter wrapped (an interval over 671 or 524 million instructions). Restarts the count. */
uint32_t rls_count_lap(void);
/* Times a loop of exactly `iterations` x 2 instructions (subs; bne): returns what the counter saw.
 */
uint32_t rls_count_check(uint32_t iterations);

#ifdef __cplusplus
}
#endif

#endif
