/*
 * Linker script: laprob wrist firmware on the Arm MPS2 board with the AN386 FPGA image
 * (Cortex-M4 with FPv4-SP FPU), as modelled by QEMU's `-M mps2-an386`.
 *
 * QEMU memory map for AN385/AN386/AN500 (hw/arm/mps2.c, QEMU 7.2):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MiB   (the code region; the vector table sits at 0,
 *                                                  which is where VTOR points at reset)
 *   0x00400000 .. 0x007fffff  mirror of ZBT SSRAM1
 *   0x01000000 .. 0x01003fff  block RAM, 16 KiB (+ three mirrors up to 0x0100ffff)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM2&3, 4 MiB (the SRAM/data region)
 *   0x20400000 .. 0x207fffff  mirror of ZBT SSRAM2&3
 *   0x21000000 .. 0x21ffffff  PSRAM, 16 MiB ("system memory")
 *   0x40000000 ..             CMSDK APB peripherals (timers, UARTs, ...)
 * In QEMU all of these are plain RAM; `-kernel image.elf` loads the ELF's loadable segments at
 * their physical (LMA) addresses, and the CPU fetches SP and the reset vector from 0x0/0x4.
 *
 * On hardware, SSRAM1 is what the board's MCC loads the image into, i.e. it plays the part of
 * flash on a production MCU. We treat it exactly like flash: code, read-only data, the vector
 * table and the load image of .data go there; .data is copied to SRAM and .bss is zeroed by
 * Reset_Handler. So "flash" below means what a flash-based MCU (e.g. the STM32F405 of an
 * ODrive v3) would have to store, and "RAM" is what it would need at run time.
 *
 * The regions are the real sizes of the QEMU machine, so the budget (flash < 64 KiB,
 * RAM < 16 KiB) is NOT enforced by the link: it is reported by --print-memory-usage, by the
 * laprob_m4_selftest.size.txt file and by scripts/firmware-cost.
 *
 * RAM reservations: no heap (the firmware never allocates; _sbrk is not provided, so any
 * malloc that sneaks in fails the link or the post-link check), and one main stack of
 * __stack_size bytes (set by the CMake project, default 4 KiB) at the start of RAM, plus a
 * 32-byte MPU guard region below it; both are counted in the RAM figure.
 */

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M   /* ZBT SSRAM1 (used as flash)  */
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M   /* ZBT SSRAM2&3 (used as SRAM) */
}

/* The stack size is passed with -Wl,--defsym=__stack_size=N; this is the fallback. */
__stack_size = DEFINED(__stack_size) ? __stack_size : 0x1000;

ENTRY(Reset_Handler)

SECTIONS
{
  /* Vector table first: initial MSP, then the exception and IRQ handlers. */
  .vectors ORIGIN(FLASH) :
  {
    __vectors_start = .;
    KEEP(*(.vectors))
    __vectors_end = .;
  } > FLASH

  .text :
  {
    . = ALIGN(4);
    *(.text .text.* .gnu.linkonce.t.*)
    *(.glue_7) *(.glue_7t) *(.vfp11_veneer) *(.v4_bx)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .rodata :
  {
    . = ALIGN(4);
    *(.rodata .rodata.* .gnu.linkonce.r.*)
    . = ALIGN(4);
  } > FLASH

  /* Exception-index tables: present even with -fno-exceptions if libgcc/libsupc++ objects
     carry unwind info; kept so the link is well formed (they are small). */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  /* Static constructors, run by Reset_Handler before main. */
  .init_array :
  {
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  /* The main stack, FIRST in RAM (full-descending, 8-byte aligned as AAPCS requires), so that
     an overflow can never silently overwrite .data/.bss: it hits the MPU guard below, and past
     that the bottom of SRAM (unmapped on a real MCU; QEMU's MPS2 ignores writes there). */
  .stack (NOLOAD) :
  {
    /* 32-byte no-access MPU region just below the stack (Reset_Handler programs it): an
       overflow is a MemManage fault with a clear report, also under QEMU. A PMSAv7 region must
       be aligned to its size. */
    . = ALIGN(32);
    __stack_guard = .;
    . = . + 32;
    __stack_bottom = .;
    . = . + __stack_size;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  /* Initialised data: runs from RAM, its initial image is stored in FLASH. */
  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.* .gnu.linkonce.d.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.* .gnu.linkonce.b.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  __ram_used_end = .;

  /* Debug sections: not loaded. */
  .comment 0 : { *(.comment) }
  .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
