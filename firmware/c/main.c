/* The C firmware of the processor-in-the-loop link (the protocol the Rust firmware speaks too):
 * one controller of the C API in `float`, its settings from `omnismc export c` (settings.h, made
 * by build.sh from a scenario), fed one SAMPLE frame a control period over the board's link
 * (board.h: UART0 of QEMU's mps2 boards, or standard input on the host) and answering each with
 * an OUTPUT frame: the wheel inputs, the update's status and the instructions it took.
 *
 * Frames, little-endian, floats IEEE f32:
 *   boot   -> HELLO  "OSMC", u8 version 1, u8 kind, u8 language 1 (C), u8 0, u32 adaptation length
 *   'S' + 17 f32 (t, state[6], reference position[3], velocity[3], acceleration[3], period)
 *          -> 'U' + 3 f32 u, i32 status (OmnismcStatus), u32 instructions of the update
 *   'Q'    -> 'E' + u32 stack bytes used, u32 updates done; then the board exits
 *   other  -> '!' + the byte; the next byte starts a frame again
 *
 * OMNISMC_FW_KIND (build.sh sets it, from the scenario's controller): 0 the classical SMC, 1 the
 * ASMC-RBF with input scales all 1 (the paper's), 2 the normalised ASMC-RBF (any other scale); 3 a
 * composition of the sliding-mode family: the scenario's (settings.h's
 * omnismc_settings_sliding_mode() on its model) or a preset on the Table 1 robot, named by
 * OMNISMC_FW_PRESET (no settings.h: the preset comes from the C API). */
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "omnismc.h"

#ifndef OMNISMC_FW_KIND
#error "OMNISMC_FW_KIND: 0 (smc), 1 (asmc_rbf), 2 (asmc_rbf_normalized) or 3 (sliding_mode); build with firmware/c/build.sh"
#endif
#if OMNISMC_FW_KIND != 3 || !defined(OMNISMC_FW_PRESET)
#include "settings.h"
#endif

static void put_u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) {
        link_put((uint8_t)(v >> (8 * i)));
    }
}

static void put_f32(float f) {
    uint32_t v;
    memcpy(&v, &f, sizeof v);
    put_u32(v);
}

static float get_f32(void) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
        v |= (uint32_t)link_get() << (8 * i);
    }
    float f;
    memcpy(&f, &v, sizeof f);
    return f;
}

/* ---- The controller: the scenario's, as `omnismc export c` wrote it ---- */
#if OMNISMC_FW_KIND == 0
#if !defined(OMNISMC_SETTINGS_SMC)
#error "KIND smc, but settings.h holds no SMC (build.sh checks the scenario's controller)"
#endif
static OmnismcSmcF32 controller;
#define ADAPTATION_LENGTH 0u
#define UPDATE omnismc_smc_f32_update
static OmnismcStatus controller_init(void) {
    const OmnismcRobotParams model = omnismc_settings_model();
    const OmnismcSurface surface = omnismc_settings_surface();
    return omnismc_smc_f32_init(&controller, &model, &surface, OMNISMC_SETTINGS_COMPENSATION,
                                OMNISMC_SETTINGS_INPUT_LIMIT, NULL);
}
#elif OMNISMC_FW_KIND == 1 || OMNISMC_FW_KIND == 2
#if !defined(OMNISMC_SETTINGS_ASMC_RBF)
#error "KIND asmc_rbf or asmc_rbf_normalized, but settings.h holds no ASMC-RBF"
#endif
static OmnismcAsmcRbfF32 controller;
#define ADAPTATION_LENGTH 15u /* the output weights of W, V, Z: 3 nets of 5 neurons */
#define UPDATE omnismc_asmc_rbf_f32_update
static OmnismcStatus controller_init(void) {
    const OmnismcRobotParams model = omnismc_settings_model();
    const OmnismcSurface surface = omnismc_settings_surface();
    const OmnismcAsmcRbfSettings settings = omnismc_settings_asmc_rbf();
    return omnismc_asmc_rbf_f32_init(&controller, &model, &surface, &settings, NULL);
}
#elif OMNISMC_FW_KIND == 3
#if !defined(OMNISMC_FW_PRESET) && !defined(OMNISMC_SETTINGS_SLIDING_MODE)
#error "KIND sliding_mode needs OMNISMC_FW_PRESET (the preset's name as a string) or a settings.h of a sliding_mode scenario (build.sh makes either)"
#endif
static OmnismcSlidingModeF32 controller;
/* The internal state the composition keeps (0 to 12 floats), known once it is built. */
static uint32_t adaptation_length;
#define ADAPTATION_LENGTH adaptation_length
#define UPDATE omnismc_sliding_mode_f32_update
static OmnismcStatus controller_init(void) {
#if defined(OMNISMC_FW_PRESET)
    const OmnismcRobotParams model = omnismc_robot_params_table1();
    OmnismcSlidingModeSettings settings;
    OmnismcStatus status = omnismc_sliding_mode_settings_preset(OMNISMC_FW_PRESET, &settings, NULL);
#else
    const OmnismcRobotParams model = omnismc_settings_model();
    const OmnismcSlidingModeSettings settings = omnismc_settings_sliding_mode();
    OmnismcStatus status = OMNISMC_STATUS_OK;
#endif
    if (status == OMNISMC_STATUS_OK) {
        status = omnismc_sliding_mode_f32_init(&controller, &model, &settings, NULL);
    }
    float state[OMNISMC_SLIDING_MODE_STATE_LEN];
    size_t len = 0u;
    if (status == OMNISMC_STATUS_OK) {
        status = omnismc_sliding_mode_f32_state(&controller, state, &len);
    }
    adaptation_length = (uint32_t)len;
    return status;
}
#else
#error "OMNISMC_FW_KIND: 0 (smc), 1 (asmc_rbf), 2 (asmc_rbf_normalized) or 3 (sliding_mode)"
#endif

/* ---- Frames (protocol.md) ---- */
#define SAMPLE_FLOATS 17

static void hello(void) {
    static const uint8_t head[8] = {'O', 'S', 'M', 'C', 1u, OMNISMC_FW_KIND, 1u /* C */, 0u};
    for (unsigned i = 0; i < sizeof head; ++i) {
        link_put(head[i]);
    }
    put_u32(ADAPTATION_LENGTH);
}

/* One SAMPLE: t, the measured state (6), the reference's position, velocity, acceleration (3
 * each), the period; answered by OUTPUT. A controller that failed to build answers its status. */
static void sample(OmnismcStatus built, uint32_t *updates) {
    static OmnismcDiagnosticsF32 out; /* kept: a refused update leaves the held output in it */
    float v[SAMPLE_FLOATS];
    for (int i = 0; i < SAMPLE_FLOATS; ++i) {
        v[i] = get_f32();
    }
    OmnismcReferenceF32 reference;
    for (int i = 0; i < 3; ++i) {
        reference.position[i] = v[7 + i];
        reference.velocity[i] = v[10 + i];
        reference.acceleration[i] = v[13 + i];
    }
    OmnismcStatus status = built;
    uint32_t counted = 0u;
    if (built == OMNISMC_STATUS_OK) {
        const uint32_t before = counter_now();
        status = UPDATE(&controller, &v[1], &reference, v[16], &out);
        const uint32_t after = counter_now();
        counted = counter_instructions(before, after);
        ++*updates;
    }
    link_put('U');
    for (int i = 0; i < 3; ++i) {
        put_f32(built == OMNISMC_STATUS_OK ? out.u[i] : 0.0f);
    }
    put_u32((uint32_t)(int32_t)status);
    put_u32(counted);
}

int main(void) {
    board_init();
    const OmnismcStatus built = controller_init();
    uint32_t updates = 0u;
    hello();
    for (;;) {
        const uint8_t b = link_get();
        if (b == 'S') {
            sample(built, &updates);
        } else if (b == 'Q') {
            link_put('E');
            put_u32(stack_bytes_used());
            put_u32(updates);
            board_exit();
            return 0;
        } else {
            link_put('!');
            link_put(b);
        }
    }
}
