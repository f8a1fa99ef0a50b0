/* Linker script for the Arm MPS3 board with the AN547 FPGA image (Corstone-300: Cortex-M55 with
 * Helium), as QEMU models it (qemu-system-arm -M mps3-an547; secure aliases omitted, and with the
 * SAU off at reset every address is Secure, so the Secure core reads all of these):
 *   0x00000000  ITCM, 512 KB: where the core fetches the vector table at reset. It plays the part
 *               of code flash: vectors, code and constants live here.
 *   0x01000000  SRAM, 2 MB (behind an MPC that passes Secure accesses): the weights. 1.7 MB does
 *               not fit the ITCM; on a chip this is the large flash or MRAM the network is read
 *               from in place (the AN547's own QSPI flash at 0x28000000 would do too).
 *   0x20000000  DTCM, 512 KB: data memory.
 * As for the M7 (mps2_an500.ld), the regions are the budget, not the board: 512 KB of code, 2 MB
 * of weights and 128 KB of RAM, so an image that outgrows a typical part fails to link.
 * Porting: set the three ORIGIN/LENGTH pairs to the part's memories, keep the section layout. */
MEMORY
{
  FLASH   (rx)  : ORIGIN = 0x00000000, LENGTH = 512K
  WEIGHTS (r)   : ORIGIN = 0x01000000, LENGTH = 2M
  RAM     (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

/* The deepest the firmware goes is measured at run time (stack painting) and printed; this leaves
 * room above it. Raise it if the run-time report comes close. */
STACK_SIZE = 8K;

ENTRY(Reset_Handler)

SECTIONS
{
  /* At address 0: the core reads SP and the reset vector from here. */
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    KEEP(*(.init))
    KEEP(*(.fini))
  } > FLASH

  /* Unwind tables: -fno-exceptions code has none, but libgcc's helpers may carry a few. */
  .ARM.exidx : ALIGN(4)
  {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  /* Static constructors, run by Reset_Handler in this order. */
  .init_array : ALIGN(4)
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array))
    PROVIDE_HIDDEN(__preinit_array_end = .);
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > FLASH

  /* The Q network's flat weight file, read in place (64-byte aligned as the format wants). */
  .weights : ALIGN(64)
  {
    KEEP(*(.rls_weights))
  } > WEIGHTS

  /* Initialised data: stored in flash after the code, copied to RAM by Reset_Handler. */
  .data : ALIGN(4)
  {
    __data_start__ = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);

  /* Zeroed by Reset_Handler. */
  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* The static arena every network block is carved from: its own section so the footprint
   * report shows it, and NOLOAD and not zeroed, since bind() writes before anything reads. */
  .arena (NOLOAD) : ALIGN(64)
  {
    *(.rls_arena)
  } > RAM

}

/* The stack: the top STACK_SIZE bytes of RAM, growing down towards the arena. */
__stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
__stack_limit__ = __stack_top__ - STACK_SIZE;
ASSERT(__stack_limit__ >= ADDR(.arena) + SIZEOF(.arena),
       "RAM budget: .data + .bss + .arena + STACK_SIZE do not fit in the RAM region")
