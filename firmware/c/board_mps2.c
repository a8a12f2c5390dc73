/* QEMU's mps2-an385 and mps2-an386: CMSDK APB UART0 for the link (protocol.md), SysTick as the
 * instruction counter, semihosting SYS_EXIT to end the run. */
#include "board.h"

#define UART0 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART0 + 0x00u))
#define UART_STATE (*(volatile uint32_t *)(UART0 + 0x04u))
#define UART_CTRL (*(volatile uint32_t *)(UART0 + 0x08u))
#define UART_BAUDDIV (*(volatile uint32_t *)(UART0 + 0x10u))
#define UART_TX_FULL 1u
#define UART_RX_FULL 2u

void link_put(uint8_t b) {
    while (UART_STATE & UART_TX_FULL) {
    }
    UART_DATA = b;
}

uint8_t link_get(void) {
    while (!(UART_STATE & UART_RX_FULL)) {
    }
    return (uint8_t)UART_DATA;
}

/* SysTick as an instruction counter. QEMU models no DWT cycle counter. Under `-icount shift=N`
 * each instruction takes 2^N ns of virtual time and SysTick counts the 25 MHz processor clock (40
 * ns a tick): 2^N/40 ticks an instruction. N is not assumed: at boot the firmware times loops of a
 * known number of instructions (two a turn: subs, bne; the difference of two loops, so that the
 * calls around them cancel) and converts with that ratio, after taking off what two readings of
 * the counter alone take. Resolution: 40/2^N instructions a tick (5 at N = 3, 0.625 at N = 6). */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_MASK 0x00FFFFFFu
#define CALIBRATION_TURNS 20000u

static uint32_t empty_ticks, calibration_ticks;

uint32_t counter_now(void) {
    return SYST_CVR;
}

static uint32_t ticks_between(uint32_t before, uint32_t after) {
    return (before - after) & SYST_MASK; /* SysTick counts down */
}

static uint32_t loop_ticks(uint32_t turns) {
    const uint32_t before = counter_now();
    __asm volatile("1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+l"(turns) : : "cc");
    return ticks_between(before, counter_now());
}

uint32_t counter_instructions(uint32_t before, uint32_t after) {
    if (calibration_ticks == 0u) {
        return 0u; /* a clock that did not move: nothing measured */
    }
    const uint32_t ticks = ticks_between(before, after);
    const uint32_t net = ticks > empty_ticks ? ticks - empty_ticks : 0u;
    const uint64_t scaled = (uint64_t)net * (2u * CALIBRATION_TURNS) + calibration_ticks / 2u;
    return (uint32_t)(scaled / calibration_ticks);
}

void board_init(void) {
    UART_BAUDDIV = 16u;
    UART_CTRL = 3u; /* TX and RX enabled */
    SYST_RVR = SYST_MASK;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* enabled, processor clock, no interrupt */
    const uint32_t before = counter_now();
    empty_ticks = ticks_between(before, counter_now());
    calibration_ticks = loop_ticks(CALIBRATION_TURNS + 1000u) - loop_ticks(1000u);
}

/* Semihosting SYS_EXIT, ADP_Stopped_ApplicationExit (QEMU exits 0); with semihosting off the
 * breakpoint escalates to HardFault, which parks the core (startup.c). */
void board_exit(void) {
    while (UART_STATE & UART_TX_FULL) {
    }
    register uint32_t op __asm("r0") = 0x18u;
    register uint32_t reason __asm("r1") = 0x20026u;
    __asm volatile("bkpt 0xAB" : : "r"(op), "r"(reason) : "memory");
}
