/*
 * ARMCHAIR robot firmware, Cortex-M4F: polled CMSDK UART (see uart.h).
 */
#include "firmware/m4/uart.h"

#include "firmware/m4/board.h"

void arm_m4_uart_init(void) {
    ARM_M4_UART_BAUDDIV = 16; /* the minimum; QEMU ignores the rate */
    ARM_M4_UART_CTRL = 0x3;   /* TX and RX enabled */
}

int arm_m4_uart_getc(void) {
    if (!(ARM_M4_UART_STATE & 0x2u)) return -1;
    return (int)(ARM_M4_UART_DATA & 0xFFu);
}

void arm_m4_uart_write(const uint8_t *b, size_t n) {
    for (size_t i = 0; i < n; i++) {
        while (ARM_M4_UART_STATE & 0x1u) {
        }
        ARM_M4_UART_DATA = b[i];
    }
}
