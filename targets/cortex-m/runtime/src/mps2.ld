/* Memory map of the Arm MPS2 FPGA images AN385 (Cortex-M3) and AN386 (Cortex-M4F), as QEMU
 * models them: 4 MiB of code SRAM at 0x0 (the vector table sits at its start, VTOR = 0) and
 * 4 MiB of data SRAM at 0x20000000. No heap: nothing in the firmware may allocate.
 *
 * RAM order: an MPU guard (no access) and the main stack first, so that an overflow hits
 * the guard and faults instead of silently overwriting data (below 0x20000000 QEMU maps
 * a write-ignoring placeholder, so the guard is what catches it); then .data, .bss and a
 * small stack the fault handler switches to (it must work after a stack overflow). */
MEMORY
{
  CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(pvg_reset_handler)

__ram_start = ORIGIN(RAM);  /* the fault report checks a stacked frame lies in RAM */
__ram_end = ORIGIN(RAM) + LENGTH(RAM);

PVG_MAIN_STACK_BYTES = DEFINED(PVG_MAIN_STACK_BYTES) ? PVG_MAIN_STACK_BYTES : 16K;
PVG_FAULT_STACK_BYTES = 1K;
PVG_STACK_GUARD_BYTES = 1K;   /* an MPU region: a power of two, aligned to its size */

SECTIONS
{
  .vectors ORIGIN(CODE) :
  {
    KEEP(*(.vectors))
  } > CODE

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > CODE

  /* Unwind tables of libgcc helpers; the project is built without exceptions. */
  .ARM.exidx :
  {
    *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*)
  } > CODE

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
  } > CODE

  /* The image flash: A/B guide-image slots (pvg/image/slots.hpp) behind the HAL flash
   * (targets/cortex-m/hal, MemoryFlash). Sector-aligned; empty in images without one. */
  .pvg_image_flash : ALIGN(8K)
  {
    __pvg_image_flash_start = .;
    KEEP(*(.pvg_image_flash))
    __pvg_image_flash_end = .;
  } > CODE

  .main_stack (NOLOAD) :
  {
    . = ALIGN(PVG_STACK_GUARD_BYTES);
    __stack_guard_start = .;
    . += PVG_STACK_GUARD_BYTES;
    __main_stack_limit = .;
    . += PVG_MAIN_STACK_BYTES;
    . = ALIGN(8);
    __main_stack_top = .;
  } > RAM

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > CODE
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) :
  {
    . = ALIGN(4);
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  .fault_stack (NOLOAD) :
  {
    . = ALIGN(8);
    . += PVG_FAULT_STACK_BYTES;
    __fault_stack_top = .;
  } > RAM

  /* Nothing may come after this: there is no heap. */
  __ram_used_end = .;
}
