/* The paper's ASMC-RBF loop through the C API: Table 1 robot, Tables 2-3 gains, circle (31),
 * dt = 1e-4 s for 5 s, the controller every step, at rest on (0.3, 0, 0). Every object lives
 * on the stack (no heap). Prints the steady-state error max(|e_x|, |e_y|) over t >= 2 s last,
 * as the Rust run's metrics define it.
 *
 *   cargo build --release -p omnismc-capi
 *   cc -std=c11 -Wall -Wextra -Werror -Iinclude examples/c/paper.c \
 *      target/release/libomnismc_capi.a -lm -lpthread -ldl -o paper && ./paper
 */
#include <math.h>
#include <stdio.h>

#include "omnismc.h"

static int check(OmnismcStatus status, const char *what) {
    if (status != OMNISMC_STATUS_OK) {
        fprintf(stderr, "%s: %s\n", what, omnismc_status_message((int32_t)status));
        return 1;
    }
    return 0;
}

int main(void) {
    const double dt = 1e-4, t_end = 5.0, steady_from = 2.0;
    const long steps = lround(t_end / dt);
    OmnismcRobotParams robot = omnismc_robot_params_table1();
    OmnismcSurface surface = omnismc_surface_paper();
    OmnismcAsmcRbfSettings settings = omnismc_asmc_rbf_settings_paper();
    OmnismcCircle circle = omnismc_circle_paper();
    OmnismcParameterError error = {{0}, 0.0};

    OmnismcPlant plant;
    OmnismcAsmcRbf controller;
    if (check(omnismc_plant_init(&plant, &robot, &error), "plant") ||
        check(omnismc_asmc_rbf_init(&controller, &robot, &surface, &settings, &error), "controller")) {
        fprintf(stderr, "field %s = %g\n", error.field, error.value);
        return 1;
    }
    /* A refused setting names its field. */
    OmnismcAsmcRbfSettings bad = settings;
    bad.learning_rate[1] = -1.0;
    OmnismcAsmcRbf unused;
    if (omnismc_asmc_rbf_init(&unused, &robot, &surface, &bad, &error) != OMNISMC_STATUS_INVALID_PARAMETER) {
        fprintf(stderr, "a negative learning rate was accepted\n");
        return 1;
    }
    printf("refused as expected: %s = %g\n", error.field, error.value);

    OmnismcReference r;
    if (check(omnismc_circle_sample(circle, 0.0, &r), "reference")) {
        return 1;
    }
    double x[6] = {r.position[0], r.position[1], r.position[2], 0.0, 0.0, 0.0};
    double worst = 0.0, max_u = 0.0;
    OmnismcDiagnostics d;
    for (long k = 0; k <= steps; ++k) {
        const double t = dt * (double)k;
        if (check(omnismc_circle_sample(circle, t, &r), "reference") ||
            check(omnismc_asmc_rbf_update(&controller, x, &r, dt, &d), "update")) {
            return 1;
        }
        if (t >= steady_from) {
            const double ex = fabs(x[0] - r.position[0]), ey = fabs(x[1] - r.position[1]);
            worst = fmax(worst, fmax(ex, ey));
        }
        for (int i = 0; i < 3; ++i) {
            max_u = fmax(max_u, fabs(d.u[i]));
        }
        if (k == steps) {
            break;
        }
        if (check(omnismc_plant_rk4_step(&plant, x, d.u, NULL, dt, x), "plant step")) {
            return 1;
        }
    }
    double weights[15];
    if (check(omnismc_asmc_rbf_weights(&controller, weights), "weights")) {
        return 1;
    }
    printf("final W = [%.4f %.4f %.4f %.4f %.4f], max |u| = %.3f\n", weights[0], weights[1], weights[2],
           weights[3], weights[4], max_u);
    /* A lost measurement holds the last output. */
    double lost[6] = {NAN, x[1], x[2], x[3], x[4], x[5]};
    OmnismcDiagnostics held;
    if (omnismc_asmc_rbf_update(&controller, lost, &r, dt, &held) != OMNISMC_STATUS_HELD_LAST ||
        held.u[0] != d.u[0]) {
        fprintf(stderr, "a NaN measurement was not held\n");
        return 1;
    }
    /* The same controller in float, as firmware runs it, its reference from a wrapped lap angle
     * and heading (phase accumulators in firmware), against the double plant for 5 s. */
    OmnismcAsmcRbfF32 firmware;
    if (check(omnismc_asmc_rbf_f32_init(&firmware, &robot, &surface, &settings, &error), "float controller")) {
        return 1;
    }
    double y[6] = {0.3, 0.0, 0.0, 0.0, 0.0, 0.0};
    const double two_pi = 6.283185307179586;
    double worst_f32 = 0.0;
    for (long k = 0; k <= steps; ++k) {
        const double t = dt * (double)k;
        const double lap = fmod(two_pi * circle.frequency * t, two_pi);
        const double heading = remainder(circle.yaw_rate * t, two_pi);
        OmnismcReferenceF32 rf;
        OmnismcDiagnosticsF32 df;
        const float yf[6] = {(float)y[0], (float)y[1], (float)remainder(y[2], two_pi),
                             (float)y[3], (float)y[4], (float)y[5]};
        if (check(omnismc_circle_sample_at_f32(circle, (float)lap, (float)heading, &rf), "float reference") ||
            check(omnismc_asmc_rbf_f32_update(&firmware, yf, &rf, (float)dt, &df), "float update")) {
            return 1;
        }
        if (t >= steady_from) {
            worst_f32 = fmax(worst_f32, fmax(fabs(y[0] - rf.position[0]), fabs(y[1] - rf.position[1])));
        }
        const double uf[3] = {df.u[0], df.u[1], df.u[2]};
        if (k < steps && check(omnismc_plant_rk4_step(&plant, y, uf, NULL, dt, y), "plant step")) {
            return 1;
        }
    }
    printf("float controller: steady-state error %.3e m\n", worst_f32);
    printf("steady-state error: %.17e m\n", worst);
    return 0;
}
