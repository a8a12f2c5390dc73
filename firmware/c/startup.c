/* Reset and vector table of the C firmware (mps2-an386 Cortex-M4F, mps2-an385 running Cortex-M0+ code).
 *
 * Reset_Handler turns the FPU on (M4F), copies .data from flash, zeroes .bss, paints the stack with
 * STACK_PAINT up to a little below its own frame, and calls main. stack_bytes_used() then gives the
 * high-water mark: the bytes from the top of the stack down to the deepest word that lost its paint.
 * A fault (or a semihosting call with semihosting off, which escalates to HardFault) parks the core
 * in a `wfi` loop. Symbols from the board's linker script (link/mps2-*.ld). */
#include <stdint.h>

#define STACK_PAINT 0xA5C3E1F0u

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;
int main(void);

/* Words left unpainted below the Reset_Handler's frame (its own locals, the call into main). */
#define PAINT_MARGIN_WORDS 16u

uint32_t stack_bytes_used(void) {
    const uint32_t *w = &_sstack;
    while (w < &_estack && *w == STACK_PAINT) {
        ++w;
    }
    return (uint32_t)((uintptr_t)&_estack - (uintptr_t)w);
}

void Reset_Handler(void) {
#if defined(__ARM_FP)
    /* CPACR: full access to CP10 and CP11 (the FPU), before any floating-point instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
#endif
    const uint32_t *from = &_sidata;
    for (uint32_t *to = &_sdata; to < &_edata;) {
        *to++ = *from++;
    }
    for (uint32_t *to = &_sbss; to < &_ebss;) {
        *to++ = 0u;
    }
    uint32_t *sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *to = &_sstack; to < sp - PAINT_MARGIN_WORDS;) {
        *(volatile uint32_t *)to++ = STACK_PAINT;
    }
    (void)main();
    for (;;) {
        __asm volatile("wfi");
    }
}

static void park(void) {
    for (;;) {
        __asm volatile("wfi");
    }
}

void NMI_Handler(void) __attribute__((alias("park")));
void HardFault_Handler(void) __attribute__((alias("park")));
void Default_Handler(void) __attribute__((alias("park")));

typedef void (*vector)(void);

/* The Cortex-M exception vectors: the initial stack pointer, then reset and the 14 system
 * exceptions (M0+ uses the same slots; the ones it lacks stay unused). No device interrupt is
 * enabled, so none follows. */
__attribute__((section(".vectors"), used)) static const vector vectors[16] = {
    (vector)(uintptr_t)&_estack,
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    Default_Handler, /* MemManage */
    Default_Handler, /* BusFault */
    Default_Handler, /* UsageFault */
    0,
    0,
    0,
    0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMonitor */
    0,
    Default_Handler, /* PendSV */
    Default_Handler, /* SysTick (never enabled as an interrupt) */
};
