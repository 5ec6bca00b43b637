/* Memory of QEMU's mps2-an386 (Arm's AN386 FPGA image for the MPS2 board, a Cortex-M4F):
 * ZBT SSRAM1 at 0 holds the image (QEMU's -kernel loads the ELF there: the vector table at 0),
 * ZBT SSRAM2/3 at 0x20000000 the data, the heap newlib's semihosting library may take, and
 * the stack at its top. .data is loaded after the code and copied to its run address by
 * startup.c; .bss is zeroed there. */
MEMORY {
  CODE (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(reset_handler)
SECTIONS {
  .text : {
    KEEP(*(.vectors))
    *(.text*)
    *(.rodata*)
    . = ALIGN(8);
  } > CODE
  .ARM.exidx : { *(.ARM.exidx*) } > CODE
  __data_load = LOADADDR(.data);
  .data : { __data_start = .; *(.data*) . = ALIGN(8); __data_end = .; } > RAM AT > CODE
  .bss (NOLOAD) : { __bss_start = .; *(.bss*) *(COMMON) . = ALIGN(8); __bss_end = .; } > RAM
  end = .;
  __end__ = .;
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
}
