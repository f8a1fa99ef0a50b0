/* Semihosting: the program asks the debugger (here QEMU's -semihosting) to do I/O for it through a
 * BKPT 0xAB with an operation number in r0 and an argument in r1. Only the two calls the firmware
 * needs, issued directly: newlib's rdimon stdio would bring printf's buffering and malloc with it.
 * On a board without a debugger attached BKPT faults: route rls_semihost_write0 to a UART there. */
#ifndef RLS_TOOLS_FIRMWARE_SEMIHOSTING_H_
#define RLS_TOOLS_FIRMWARE_SEMIHOSTING_H_

#ifdef __cplusplus
extern "C" {
#endif

/* SYS_WRITE0: writes a NUL-terminated string to the host's console. */
void rls_semihost_write0(const char* text);
/* SYS_EXIT: ends the session; QEMU exits with status 0 for code 0, 1 for anything else. */
void rls_semihost_exit(int code) __attribute__((noreturn));

#ifdef __cplusplus
}
#endif

#endif
