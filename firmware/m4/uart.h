/*
 * ARMCHAIR robot firmware, Cortex-M4F: the serial driver (polled CMSDK APB UART). The only
 * I/O of the image: no stdio, no interrupts.
 */
#ifndef ARM_M4_UART_H
#define ARM_M4_UART_H

#include <stddef.h>
#include <stdint.h>

void arm_m4_uart_init(void);

/* The next received byte (0..255), or -1 when none is waiting. */
int arm_m4_uart_getc(void);

/* Send n bytes (waits while the transmitter is full). */
void arm_m4_uart_write(const uint8_t *b, size_t n);

#endif /* ARM_M4_UART_H */
