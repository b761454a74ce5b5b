/*
 * Linker script of the bare-metal test image for QEMU's ARM MPS2 boards:
 * mps2-an386 (Cortex-M4) and mps2-an500 (Cortex-M7) share this memory map, so one
 * image runs on both:
 *   0x00000000  ZBT SSRAM1, 4 MiB: vector table, code, read-only data, the input vector
 *   0x20000000  ZBT SSRAM2/3, 4 MiB: .data, .bss, heap (newlib stdio), stack, and the
 *               host reference outputs (read-only, loaded in place with the image)
 * Both are RAM that the board (and QEMU's -kernel loader) fills from the image: there
 * is no flash to program, so the reference may live in the second bank.
 */
ENTRY(Reset_Handler)

MEMORY
{
    SSRAM1  (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    SSRAM23 (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 64K;
HEAP_SIZE = 16K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > SSRAM1

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > SSRAM1
    .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > SSRAM1

    .fcvec_in :
    {
        . = ALIGN(4);
        KEEP(*(.fcvec_in))
    } > SSRAM1

    .fcvec_ref :
    {
        . = ALIGN(4);
        KEEP(*(.fcvec_ref))
    } > SSRAM23

    __data_load = LOADADDR(.data);
    .data :
    {
        . = ALIGN(4);
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > SSRAM23 AT > SSRAM1

    .bss (NOLOAD) :
    {
        . = ALIGN(4);
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > SSRAM23

    /* stdio's buffers (newlib-nano); _sbrk of port_cm.c keeps to this region */
    .heap (NOLOAD) :
    {
        . = ALIGN(8);
        __heap_start = .;
        end = .;
        . = . + HEAP_SIZE;
        __heap_end = .;
    } > SSRAM23

    .stack (NOLOAD) :
    {
        . = ALIGN(8);
        __stack_limit = .;
        . = . + STACK_SIZE;
        . = ALIGN(8);
        __stack_top = .;
    } > SSRAM23

    ASSERT(__stack_top <= ORIGIN(SSRAM23) + LENGTH(SSRAM23), "mps2.ld: RAM overflow")
}
