/* Cortex-M start-up for the MPS2 images (AN500 Cortex-M7, AN386 Cortex-M4F): vector table,
 * .data/.bss initialisation, FPU enable, then main(); the result is reported through
 * semihosting SYS_EXIT. */
#include <stdint.h>

#include "semihost.h"

extern uint32_t _data_load[], _data_start[], _data_end[], _bss_start[], _bss_end[], _stack_top[];
int main(void);
void reset_handler(void);
void fault_handler(void);

__attribute__((section(".vectors"), used)) static const void* const vectors[16] = {
    _stack_top,
    (const void*)reset_handler,
    (const void*)fault_handler,
    (const void*)fault_handler,
    (const void*)fault_handler,
    (const void*)fault_handler,
    (const void*)fault_handler,
    0,
    0,
    0,
    0,
    (const void*)fault_handler,
    (const void*)fault_handler,
    0,
    (const void*)fault_handler,
    (const void*)fault_handler};

void fault_handler(void) {
  semihost_write0("PIL: FAULT\n");
  semihost_exit(3);
}

void reset_handler(void) {
  /* Word counts from the linker symbols (addresses compared as integers). */
  const uint32_t data_words = (uint32_t)((uintptr_t)_data_end - (uintptr_t)_data_start) / 4u;
  const uint32_t bss_words = (uint32_t)((uintptr_t)_bss_end - (uintptr_t)_bss_start) / 4u;
  for (uint32_t i = 0; i < data_words; ++i) _data_start[i] = _data_load[i];
  for (uint32_t i = 0; i < bss_words; ++i) _bss_start[i] = 0u;
  /* CPACR: full access to CP10/CP11 (the FPU). */
  volatile uint32_t* cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= (0xFu << 20);
  __asm volatile("dsb\n isb" ::: "memory");
  semihost_exit(main());
}
