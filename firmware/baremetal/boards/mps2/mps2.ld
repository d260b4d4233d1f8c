/* MPS2 AN500 (Cortex-M7) and AN386 (Cortex-M4) under QEMU: 4 MiB code memory at 0x0 (the vector
   table must sit at 0x0), 4 MiB SRAM at 0x20000000. RAM use is static data plus a fixed stack.
   There is deliberately no heap and no `end` symbol: anything that reaches for _sbrk (malloc,
   newlib's printf) fails to link. */
ENTRY(Reset_Handler)

__stack_size = DEFINED(__stack_size) ? __stack_size : 16K;

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text : {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH

  /* Unwinding tables must not exist (-fno-exceptions, -fno-unwind-tables); scripts/cross_check.sh
     fails when any section of this name is in the image. */
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH

  .data : ALIGN(4) {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4) {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8) {
    __stack_bottom = .;
    . += __stack_size;
    __stack_top = .;
  } > RAM
}
