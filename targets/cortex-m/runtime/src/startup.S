/* Reset and fault entry for Cortex-M3/M4(F). Only what must be assembly lives here:
 * the FPU is switched on before any compiled code can touch a floating-point register,
 * main is called (C++ may not call main), and a fault switches to its own stack before
 * any C++ runs, so a stack overflow can still be reported. */
  .syntax unified
  .thumb

  .section .text.pvg_reset_handler, "ax", %progbits
  .global pvg_reset_handler
  .type pvg_reset_handler, %function
  .thumb_func
pvg_reset_handler:
  ldr r0, =__main_stack_top
  msr msp, r0
#if defined(__ARM_FP)
  /* CPACR: full access to coprocessors 10 and 11 (the FPU). */
  ldr r0, =0xE000ED88
  ldr r1, [r0]
  orr r1, r1, #(0xF << 20)
  str r1, [r0]
  dsb
  isb
#endif
  bl pvg_runtime_init    /* .data, .bss, stack paint, fault traps, constructors */
  bl main
  bl pvg_runtime_exit    /* never returns: semihosting exit with main's result */
  .pool
  .size pvg_reset_handler, . - pvg_reset_handler

  /* Every fault and unexpected exception. EXC_RETURN bit 2 says which stack holds the
   * exception frame; the report runs on the fault stack. */
  .section .text.pvg_fault_entry, "ax", %progbits
  .global pvg_fault_entry
  .type pvg_fault_entry, %function
  .thumb_func
pvg_fault_entry:
  tst lr, #4
  ite eq
  mrseq r0, msp
  mrsne r0, psp
  mov r1, lr
  ldr r2, =__fault_stack_top
  mov sp, r2
  b pvg_fault_report     /* (const uint32_t* frame, uint32_t exc_return), noreturn */
  .pool
  .size pvg_fault_entry, . - pvg_fault_entry
