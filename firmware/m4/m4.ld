/*
 * Linker script of the ARMCHAIR robot firmware for a Cortex-M4F (docs/FIRMWARE.md "Target
 * build"). The regions are the budget, not the board: 64 KiB of flash, 16 KiB of RAM (the
 * issue's goal; a link that does not fit fails). On QEMU's mps2-an386 the flash region is
 * the start of SSRAM1 (0x00000000) and the RAM the start of SSRAM2 (0x20000000).
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 64K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}

STACK_BYTES = 4K;

ENTRY(arm_m4_reset)

SECTIONS
{
    .text :
    {
        KEEP(*(.isr_vector))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    . = ALIGN(4);
    __data_load = .;
    .data : AT(__data_load)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM

    .bss (NOLOAD) :
    {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        __stack_bottom = .;
        . += STACK_BYTES;
        __stack_top = .;
    } > RAM

    /* newlib's reentrancy glue may ask for a heap end: there is no heap */
    end = __bss_end;

    /DISCARD/ : { *(.ARM.attributes) }
}
