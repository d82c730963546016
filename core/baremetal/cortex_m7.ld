/* Minimal memory map of an STM32F7/H7-class Cortex-M7: flash at 0x08000000 and the DTCM
 * RAM at 0x20000000. 2 MiB / 128 KiB are what an STM32H743 or STM32F767 has there (the
 * smallest common part of both); the image must fit with room to spare.
 * No heap: no .heap section. `end` (where newlib's _sbrk would start a heap) is provided
 * only so that an image that does pull malloc in still links, and check_image.cmake then
 * fails the build naming malloc/_sbrk, rather than ld stopping at "undefined reference to
 * `end'" inside libnosys. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 2048K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_stack_size = 8K;                           /* reserved for the main stack */
_estack = ORIGIN(RAM) + LENGTH(RAM);        /* full-descending stack at the top of RAM */

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  /* Unwind tables: -fno-exceptions leaves only what libgcc's helpers carry. */
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .init_array :
  {
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  .data :
  {
    . = ALIGN(4);
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH
  _sidata = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    _ebss = .;
  } > RAM
  PROVIDE(end = _ebss);

  /DISCARD/ : { *(.fini_array*) }   /* main() never returns: no static destructors */
}

/* The link fails when .data + .bss leave less than the stack reservation. */
ASSERT(_ebss + _stack_size <= _estack, "RAM overflow: .data + .bss + stack do not fit")
