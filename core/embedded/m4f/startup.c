/* Bare-metal start of the M4F self-test image (core/embedded/build.sh): the vector table at
 * address 0, the FPU enabled through CPACR before any floating-point instruction, .data
 * copied to its run address, .bss zeroed, newlib's semihosting (librdimon) opened, then main;
 * its return value is the exit code QEMU's -semihosting reports (0 when every check held). */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t __data_load, __data_start, __data_end, __bss_start, __bss_end, __stack_top;
extern void initialise_monitor_handles(void);
int main(void);
void reset_handler(void);

void reset_handler(void)
{
    uint32_t *src = &__data_load, *dst = &__data_start;
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20; /* CPACR: CP10 and CP11, full access */
    __asm volatile("dsb\n\tisb" ::: "memory");
    while (dst < &__data_end) *dst++ = *src++;
    for (dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
    initialise_monitor_handles();
    exit(main());
}

/* A fault ends the run with exit code 3 (HardFault, MemManage, BusFault, UsageFault). */
static void fault(void) { exit(3); }

/* newlib's exit calls the finalisers through _fini; nothing to finalise here. */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}

typedef void (*vector)(void);
__attribute__((section(".vectors"), used)) static const vector vectors[16] = {
    (vector)(uintptr_t)&__stack_top, reset_handler, fault, fault, fault, fault, fault,
    0, 0, 0, 0, fault, fault, 0, fault, fault};
