/*
 * ARMCHAIR robot firmware, Cortex-M4F on QEMU's mps2-an386 (ARM's AN386 FPGA image):
 * the registers the firmware touches. CMSDK APB UART0 at 0x40004000 (QEMU's first -serial),
 * the core's SysTick, the FPU's access control. A real board needs only these redefined.
 */
#ifndef ARM_M4_BOARD_H
#define ARM_M4_BOARD_H

#include <stdint.h>

#define ARM_M4_REG(a) (*(volatile uint32_t *)(uintptr_t)(a))

#define ARM_M4_UART0        0x40004000u
#define ARM_M4_UART_DATA    ARM_M4_REG(ARM_M4_UART0 + 0x00)
#define ARM_M4_UART_STATE   ARM_M4_REG(ARM_M4_UART0 + 0x04) /* bit 0 TX full, bit 1 RX full */
#define ARM_M4_UART_CTRL    ARM_M4_REG(ARM_M4_UART0 + 0x08) /* bit 0 TX enable, bit 1 RX enable */
#define ARM_M4_UART_BAUDDIV ARM_M4_REG(ARM_M4_UART0 + 0x10)

#define ARM_M4_SYST_CSR ARM_M4_REG(0xE000E010u)
#define ARM_M4_SYST_RVR ARM_M4_REG(0xE000E014u)
#define ARM_M4_SYST_CVR ARM_M4_REG(0xE000E018u)
#define ARM_M4_CPACR    ARM_M4_REG(0xE000ED88u)

#define ARM_M4_STACK_PAINT 0xA5C3A5C3u

#endif /* ARM_M4_BOARD_H */
