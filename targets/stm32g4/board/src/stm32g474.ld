/* Memory map of the STM32G474RE (RM0440 2.2, the datasheet's memory map), dual-bank mode
 * (option bit DBANK = 1, the factory default): bank 1 holds the firmware, bank 2 the A/B
 * guide-image slots (G4Flash); the firmware never writes the bank it runs from.
 *   FLASH  bank 1  0x0800 0000  256 KiB   vectors, code, constants (through the ART cache)
 *   SLOTS  bank 2  0x0804 0000  256 KiB   image slots (not linked: written by pvg upload / flash.sh)
 *   CCM            0x1000 0000   32 KiB   the main stack and its MPU guard (zero-wait, its own bus)
 *   RAM   SRAM1+2  0x2000 0000   96 KiB   .data, .bss, the fault stack
 * No heap: nothing in the firmware may allocate. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 256K
  SLOTS (r)   : ORIGIN = 0x08040000, LENGTH = 256K
  CCM  (rwx)  : ORIGIN = 0x10000000, LENGTH = 32K
  RAM  (rwx)  : ORIGIN = 0x20000000, LENGTH = 96K
}

ENTRY(pvg_reset_handler)

__ram_start = ORIGIN(CCM);  /* the fault report checks a stacked frame lies in RAM */
__ram_end = ORIGIN(RAM) + LENGTH(RAM);
__pvg_slots_start = ORIGIN(SLOTS);

PVG_MAIN_STACK_BYTES = DEFINED(PVG_MAIN_STACK_BYTES) ? PVG_MAIN_STACK_BYTES : 16K;
PVG_FAULT_STACK_BYTES = 1K;
PVG_STACK_GUARD_BYTES = 1K;   /* an MPU region: a power of two, aligned to its size */

SECTIONS
{
  .vectors ORIGIN(FLASH) :
  {
    KEEP(*(.vectors))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx :
  {
    *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*)
  } > FLASH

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
  } > FLASH

  .main_stack (NOLOAD) :
  {
    . = ALIGN(PVG_STACK_GUARD_BYTES);
    __stack_guard_start = .;
    . += PVG_STACK_GUARD_BYTES;
    __main_stack_limit = .;
    . += PVG_MAIN_STACK_BYTES;
    . = ALIGN(8);
    __main_stack_top = .;
  } > CCM

  .data :
  {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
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

  __ram_used_end = .;
}
