/* main.c on the host, the reference run: the link is standard input and output (a frame is
 * flushed when the next byte is awaited), no counter, no stack measure; end of input ends it. */
#include <stdio.h>
#include <stdlib.h>

#include "board.h"

void board_init(void) {
}

void link_put(uint8_t b) {
    putchar(b);
}

uint8_t link_get(void) {
    fflush(stdout);
    const int c = getchar();
    if (c == EOF) {
        exit(0);
    }
    return (uint8_t)c;
}

uint32_t counter_now(void) {
    return 0u;
}

uint32_t counter_instructions(uint32_t before, uint32_t after) {
    (void)before;
    (void)after;
    return 0u;
}

uint32_t stack_bytes_used(void) {
    return 0u;
}

void board_exit(void) {
    fflush(stdout);
    exit(0);
}
