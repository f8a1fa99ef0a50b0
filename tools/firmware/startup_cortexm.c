/* Startup for a Cortex-M7 or M55 (written for the MPS2 AN500 image, used unchanged on the MPS3
 * AN547; nothing in it is board specific except the symbols the linker script defines). On reset
 * the core loads SP from word 0 of the vector table and jumps to word 1, Reset_Handler, which:
 *   1. turns the FPU on, and on the M55 with it Helium, whose access CP10/CP11 grant too
 *      (hard-float or MVE code traps with a UsageFault until it is),
 *   2. paints the unused stack with a pattern, so the firmware can report how deep it went,
 *   3. copies .data from flash to RAM and zeroes .bss,
 *   4. runs the static constructors (.preinit_array, .init_array),
 *   5. calls main(); main ends the program itself (semihosting exit), so a return parks the core.
 * Written in C with no floating point before step 1: the compiler must not use an FP register
 * before CPACR grants access. */
#include <stddef.h>
#include <stdint.h>

#include "tools/firmware/semihosting.h"

/* From the linker script (mps2_an500.ld, mps3_an547.ld). */
extern uint32_t __data_load__; /* .data's initial values, in flash */
extern uint32_t __data_start__;
extern uint32_t __data_end__;
extern uint32_t __bss_start__;
extern uint32_t __bss_end__;
extern uint32_t __stack_limit__; /* lowest address of the stack */
extern uint32_t __stack_top__;   /* initial SP, one past the highest address */

typedef void (*InitFunction)(void);
extern InitFunction __preinit_array_start[];
extern InitFunction __preinit_array_end[];
extern InitFunction __init_array_start[];
extern InitFunction __init_array_end[];

int main(void);

#define RLS_STACK_PAINT 0xC5A5C5A5u

/* Coprocessor Access Control Register: CP10 and CP11 (the FPU) full access = bits 20..23. */
#define SCB_CPACR (*(volatile uint32_t*)0xE000ED88u)

void Reset_Handler(void) __attribute__((noreturn));
void Reset_Handler(void) {
  SCB_CPACR |= 0xFu << 20;
  /* The write must complete before the next instruction could be an FP one. */
  __asm volatile("dsb\n\tisb" ::: "memory");

  /* Paint from the bottom of the stack up to a little below this frame: everything above is in
   * use right now and is counted as used anyway. */
  uint32_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile uint32_t* p = &__stack_limit__; (uint32_t)p < sp - 64u; ++p)
    *p = RLS_STACK_PAINT;

  const uint32_t* src = &__data_load__;
  for (uint32_t* dst = &__data_start__; dst < &__data_end__;)
    *dst++ = *src++;
  for (uint32_t* dst = &__bss_start__; dst < &__bss_end__;)
    *dst++ = 0;

  for (InitFunction* f = __preinit_array_start; f < __preinit_array_end; ++f)
    (*f)();
  for (InitFunction* f = __init_array_start; f < __init_array_end; ++f)
    (*f)();

  main();
  for (;;) {
  }
}

size_t rls_stack_used_bytes(void) {
  const uint32_t* p = &__stack_limit__;
  while (p < &__stack_top__ && *p == RLS_STACK_PAINT)
    ++p;
  return (size_t)((const uint8_t*)&__stack_top__ - (const uint8_t*)p);
}

size_t rls_stack_size_bytes(void) {
  return (size_t)((const uint8_t*)&__stack_top__ - (const uint8_t*)&__stack_limit__);
}

/* Every fault and unexpected interrupt: say which (the vector number from IPSR) and stop with a
 * failing exit code, so a crash under QEMU ends the test at once instead of at its timeout. On a
 * board without a debugger, replace this with a reset or a safe state. */
void Default_Handler(void) {
  uint32_t ipsr;
  __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  char message[] = "rlshape-firmware: FAIL: exception 000\n";
  message[34] = (char)('0' + ipsr / 100 % 10);
  message[35] = (char)('0' + ipsr / 10 % 10);
  message[36] = (char)('0' + ipsr % 10);
  rls_semihost_write0(message);
  rls_semihost_exit(1);
}

/* The ARMv7-M system exceptions; the AN500's 32 peripheral interrupts all go to Default_Handler
 * too (none is enabled). Word 0 is the initial stack pointer: a struct, because ISO C has no
 * conversion between data and function pointers. */
typedef void (*Vector)(void);
struct VectorTable {
  uint32_t* initial_sp;
  Vector system[15];
  Vector peripheral[32];
};
#define RLS_D4 Default_Handler, Default_Handler, Default_Handler, Default_Handler
__attribute__((section(".isr_vector"), used)) const struct VectorTable rls_vector_table = {
    &__stack_top__,
    {
        Reset_Handler,   /* Reset */
        Default_Handler, /* NMI */
        Default_Handler, /* HardFault */
        Default_Handler, /* MemManage */
        Default_Handler, /* BusFault */
        Default_Handler, /* UsageFault */
        0, 0, 0, 0,      /* reserved */
        Default_Handler, /* SVCall */
        Default_Handler, /* DebugMonitor */
        0,               /* reserved */
        Default_Handler, /* PendSV */
        Default_Handler, /* SysTick */
    },
    {RLS_D4, RLS_D4, RLS_D4, RLS_D4, RLS_D4, RLS_D4, RLS_D4, RLS_D4},
};
