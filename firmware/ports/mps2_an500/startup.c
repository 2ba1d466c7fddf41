/* Cortex-M7 start-up for the MPS2 AN500 image: vector table, .data/.bss initialisation,
 * FPU enable, then main(); the result is reported through semihosting SYS_EXIT. */
#include <stdint.h>

#include "semihost.h"

extern uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top;
int main(void);
void reset_handler(void);
void fault_handler(void);

__attribute__((section(".vectors"), used)) static const void* const vectors[16] = {
    &_stack_top, (const void*)reset_handler, (const void*)fault_handler, (const void*)fault_handler,
    (const void*)fault_handler, (const void*)fault_handler, (const void*)fault_handler, 0, 0, 0, 0,
    (const void*)fault_handler, (const void*)fault_handler, 0, (const void*)fault_handler,
    (const void*)fault_handler};

void fault_handler(void) {
  semihost_write0("PIL: FAULT\n");
  semihost_exit(3);
}

void reset_handler(void) {
  uint32_t* src = &_data_load;
  for (uint32_t* dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0u;
  /* CPACR: full access to CP10/CP11 (the FPU). */
  volatile uint32_t* cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= (0xFu << 20);
  __asm volatile("dsb\n isb" ::: "memory");
  semihost_exit(main());
}
