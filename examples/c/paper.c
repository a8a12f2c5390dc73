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
    printf("steady-state error: %.17e m\n", worst);
    return 0;
}
