/*
 * ARMCHAIR robot firmware, Cortex-M4F: the vector table and the reset handler (copy .data,
 * zero .bss, paint the stack for the high-water mark, enable the FPU, call main).
 */
#include <stdint.h>

#include "firmware/m4/board.h"

/* linker script symbols (arrays of unknown size: only their addresses mean something) */
extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern uint32_t __stack_bottom[], __stack_top[];
int main(void);
void arm_m4_reset(void);

static void hang(void) {
    for (;;) {
    }
}

void arm_m4_fault(void) {
    hang();
}

typedef void (*vector_t)(void);

__attribute__((section(".isr_vector"), used)) static const vector_t k_vectors[16] = {
    (vector_t)(uintptr_t)__stack_top, /* initial SP */
    arm_m4_reset,                     /* reset */
    arm_m4_fault,                     /* NMI */
    arm_m4_fault,                     /* HardFault */
    arm_m4_fault,                     /* MemManage */
    arm_m4_fault,                     /* BusFault */
    arm_m4_fault,                     /* UsageFault */
    0,
    0,
    0,
    0,
    arm_m4_fault, /* SVCall */
    arm_m4_fault, /* DebugMon */
    0,
    arm_m4_fault, /* PendSV */
    arm_m4_fault, /* SysTick (not enabled as an interrupt) */
};

__attribute__((noreturn)) void arm_m4_reset(void) {
    uint32_t *src = __data_load, *dst = __data_start;
    while (dst < __data_end) *dst++ = *src++;
    for (dst = __bss_start; dst < __bss_end; dst++) *dst = 0;
    /* paint the stack below the current frame (the reset handler's own is tiny) */
    const uintptr_t paint_end = (uintptr_t)__stack_top - 256;
    for (volatile uint32_t *p = __stack_bottom; (uintptr_t)p < paint_end; p++)
        *p = ARM_M4_STACK_PAINT;
    ARM_M4_CPACR |= 0xFu << 20; /* CP10, CP11 full access: the FPU (hard-float ABI) */
    __asm volatile("dsb\n isb" ::: "memory");
    (void)main();
    hang();
    __builtin_unreachable();
}
