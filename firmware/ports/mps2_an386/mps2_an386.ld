/* Linker script for the ARM MPS2 AN386 FPGA image (Cortex-M4F) as modelled by QEMU:
 * SSRAM1 at 0x00000000 holds code and read-only data; SSRAM2/3 at 0x20000000 hold data,
 * bss and the stack. */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(reset_handler)
_stack_size = 0x4000;

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > CODE
  .text : { *(.text*) *(.rodata*) . = ALIGN(8); } > CODE
  .ARM.exidx : { *(.ARM.exidx*) } > CODE
  _data_load = LOADADDR(.data);
  .data : { _data_start = .; *(.data*) . = ALIGN(8); _data_end = .; } > RAM AT > CODE
  .bss (NOLOAD) : { _bss_start = .; *(.bss*) *(COMMON) . = ALIGN(8); _bss_end = .; } > RAM
  .stack (NOLOAD) : { . = ALIGN(8); _stack_bottom = .; . += _stack_size; _stack_top = .; } > RAM
}
