/* Every preset of the sliding-mode family through the C API, in double and in float: the paper's
 * run (Table 1 robot, circle (31), dt = 1e-4 s for 5 s, the controller every step, at rest on
 * (0.3, 0, 0)), the plant in double. Prints each preset's steady-state error max(|e_x|, |e_y|)
 * over t >= 2 s and fails (exit 1) when one exceeds 1e-4 m, when a refused setting is not named,
 * or when a hostile sample is not answered with its status. Every object lives on the stack.
 *
 *   cargo build --release -p omnismc-capi
 *   cc -std=c11 -Wall -Wextra -Werror -pedantic -Iinclude examples/c/family.c \
 *      target/release/libomnismc_capi.a -lm -lpthread -ldl -o family && ./family
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "omnismc.h"

#define DT 1e-4
#define STEPS 50000L
#define STEADY_FROM 20000L
#define BOUND 1e-4

static double run_double(const OmnismcSlidingModeSettings *s, const OmnismcPlant *plant) {
    const OmnismcRobotParams robot = omnismc_robot_params_table1();
    const OmnismcCircle circle = omnismc_circle_paper();
    OmnismcSlidingMode controller;
    OmnismcParameterError error = {{0}, 0.0};
    if (omnismc_sliding_mode_init(&controller, &robot, s, &error) != OMNISMC_STATUS_OK) {
        fprintf(stderr, "init refused %s = %g\n", error.field, error.value);
        return INFINITY;
    }
    double x[6] = {0.3, 0.0, 0.0, 0.0, 0.0, 0.0}, worst = 0.0;
    OmnismcReference r;
    OmnismcDiagnostics d;
    for (long k = 0; k <= STEPS; ++k) {
        if (omnismc_circle_sample(circle, DT * (double)k, &r) != OMNISMC_STATUS_OK ||
            omnismc_sliding_mode_update(&controller, x, &r, DT, &d) != OMNISMC_STATUS_OK ||
            omnismc_plant_rk4_step(plant, x, d.u, NULL, DT, x) != OMNISMC_STATUS_OK) {
            return INFINITY;
        }
        if (k >= STEADY_FROM) {
            worst = fmax(worst, fmax(fabs(d.error[0]), fabs(d.error[1])));
        }
    }
    return worst;
}

static double run_float(const OmnismcSlidingModeSettings *s, const OmnismcPlant *plant) {
    const OmnismcRobotParams robot = omnismc_robot_params_table1();
    const OmnismcCircle circle = omnismc_circle_paper();
    OmnismcSlidingModeF32 controller;
    if (omnismc_sliding_mode_f32_init(&controller, &robot, s, NULL) != OMNISMC_STATUS_OK) {
        return INFINITY;
    }
    double x[6] = {0.3, 0.0, 0.0, 0.0, 0.0, 0.0}, worst = 0.0;
    OmnismcReference r;
    OmnismcReferenceF32 rf;
    OmnismcDiagnosticsF32 d;
    for (long k = 0; k <= STEPS; ++k) {
        if (omnismc_circle_sample(circle, DT * (double)k, &r) != OMNISMC_STATUS_OK) {
            return INFINITY;
        }
        float xf[6];
        for (int i = 0; i < 6; ++i) {
            xf[i] = (float)x[i];
        }
        for (int i = 0; i < 3; ++i) {
            rf.position[i] = (float)r.position[i];
            rf.velocity[i] = (float)r.velocity[i];
            rf.acceleration[i] = (float)r.acceleration[i];
        }
        if (omnismc_sliding_mode_f32_update(&controller, xf, &rf, (float)DT, &d) != OMNISMC_STATUS_OK) {
            return INFINITY;
        }
        /* The error of this sample in double (the float one is rounded to the pose's ulp). */
        if (k >= STEADY_FROM) {
            worst = fmax(worst, fmax(fabs(x[0] - r.position[0]), fabs(x[1] - r.position[1])));
        }
        const double u[3] = {d.u[0], d.u[1], d.u[2]};
        if (omnismc_plant_rk4_step(plant, x, u, NULL, DT, x) != OMNISMC_STATUS_OK) {
            return INFINITY;
        }
    }
    return worst;
}

/* A refused setting names its field; a hostile sample is answered with its status. */
static int refusals(const OmnismcSlidingModeSettings *eso) {
    const OmnismcRobotParams robot = omnismc_robot_params_table1();
    OmnismcSlidingModeSettings bad = *eso;
    bad.estimator.bandwidth[1] = NAN;
    OmnismcSlidingMode c;
    OmnismcParameterError error = {{0}, 0.0};
    if (omnismc_sliding_mode_init(&c, &robot, &bad, &error) != OMNISMC_STATUS_INVALID_PARAMETER ||
        strcmp(error.field, "estimator.bandwidth[1]") != 0) {
        fprintf(stderr, "a NaN bandwidth was not refused by name (%s)\n", error.field);
        return 1;
    }
    bad = *eso;
    bad.reaching.kind = 42u;
    if (omnismc_sliding_mode_init(&c, &robot, &bad, &error) != OMNISMC_STATUS_INVALID_PARAMETER ||
        strcmp(error.field, "reaching.kind") != 0) {
        fprintf(stderr, "an unknown reaching kind was not refused by name (%s)\n", error.field);
        return 1;
    }
    printf("refused as expected: %s = %g\n", error.field, error.value);
    if (omnismc_sliding_mode_init(&c, &robot, eso, NULL) != OMNISMC_STATUS_OK) {
        return 1;
    }
    const double x[6] = {0.3, 0.0, 0.0, NAN, 0.0, 0.0};
    OmnismcReference r = {{0.3, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
    OmnismcDiagnostics d;
    const OmnismcStatus held = omnismc_sliding_mode_update(&c, x, &r, DT, &d);
    const OmnismcStatus period = omnismc_sliding_mode_update(&c, x, &r, 1e-310, &d);
    if (held != OMNISMC_STATUS_HELD_LAST || period != OMNISMC_STATUS_INVALID_PARAMETER) {
        fprintf(stderr, "hostile samples answered %d and %d\n", (int)held, (int)period);
        return 1;
    }
    return 0;
}

int main(void) {
    const OmnismcRobotParams robot = omnismc_robot_params_table1();
    OmnismcPlant plant;
    OmnismcSlidingModeSettings s, eso;
    if (omnismc_plant_init(&plant, &robot, NULL) != OMNISMC_STATUS_OK ||
        omnismc_sliding_mode_settings_preset("eso_smc", &eso, NULL) != OMNISMC_STATUS_OK ||
        refusals(&eso)) {
        return 1;
    }
    int failed = 0;
    for (size_t i = 0; omnismc_sliding_mode_preset_name(i) != NULL; ++i) {
        const char *name = omnismc_sliding_mode_preset_name(i);
        if (omnismc_sliding_mode_settings_preset(name, &s, NULL) != OMNISMC_STATUS_OK) {
            return 1;
        }
        const double e64 = run_double(&s, &plant), e32 = run_float(&s, &plant);
        const int ok = e64 <= BOUND && e32 <= BOUND;
        printf("%-26s steady-state error %.3e m (double) %.3e m (float)%s\n", name, e64, e32,
               ok ? "" : "  > 1e-4 m");
        failed |= !ok;
    }
    return failed;
}
