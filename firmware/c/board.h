/* What main.c needs of the board: the link's bytes, an instruction counter, the stack's high-water
 * mark and a way out. board_mps2.c (with startup.c) is QEMU's mps2 boards; board_host.c runs the
 * same main.c on the host over standard input and output (the host's reference run). */
#ifndef OMNISMC_FW_BOARD_H
#define OMNISMC_FW_BOARD_H

#include <stdint.h>

/* Opens the link and starts the counter. */
void board_init(void);
/* Sends one byte of the link (waits while the transmitter is full). */
void link_put(uint8_t b);
/* The next byte of the link (waits for it). */
uint8_t link_get(void);
/* The counter now, and the instructions taken between two readings of it (0 when not measured). */
uint32_t counter_now(void);
uint32_t counter_instructions(uint32_t before, uint32_t after);
/* Bytes of stack used so far (the painted stack's high-water mark). */
uint32_t stack_bytes_used(void);
/* Ends the run once the last byte has left (semihosting SYS_EXIT on the target). */
void board_exit(void);

#endif
