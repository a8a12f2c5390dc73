/* Firmware in the loop: the controller exported by `omnismc export c SCENARIO.toml --out settings.h`
 * run through the C API against the scenario's simulated robot, as the scenario's run does it:
 * the robot integrated by RK4 every OMNISMC_SIM_DT, the controller sampled every
 * OMNISMC_SETTINGS_CONTROL_PERIOD, its output applied OMNISMC_SIM_COMPUTE_DELAY later through the
 * actuators (rate limit, saturation, PWM), the velocities from quantised wheel encoders read by the
 * encoder observer (OMNISMC_SIM_ENCODER_RESOLUTION > 0), the yaw wrapped as an IMU reports it
 * (OMNISMC_SIM_HEADING_WRAP). Every operation is the Rust loop's, in its order, so the steady-state
 * error printed last equals `omnismc.simulate(scenario).metrics.steady_state_error` bit for bit.
 *
 *   omnismc export c SCENARIO.toml --out settings.h
 *   cc -std=c11 -Wall -Wextra -Werror -pedantic -I include -I . examples/c/firmware_sil.c \
 *      libomnismc.a -lm -lpthread -ldl -o firmware_sil && ./firmware_sil
 *
 * The controller is the one settings.h defines: OMNISMC_SETTINGS_ASMC_RBF, OMNISMC_SETTINGS_SLIDING_MODE (a
 * composition of the sliding-mode family) or else the classical SMC.
 *
 * Exit codes: 0 done, 1 a call failed, 3 the scenario uses what this loop does not model. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "omnismc.h"
#include "settings.h"

#if !OMNISMC_SIM_REPRODUCIBLE
int main(void) {
    fprintf(stderr, "this scenario's run uses what this loop does not model (see settings.h): not run\n");
    return 3;
}
#else
static int failed(OmnismcStatus status, const char *what) {
    if (status != OMNISMC_STATUS_OK) {
        fprintf(stderr, "%s: %s\n", what, omnismc_status_message((int32_t)status));
        return 1;
    }
    return 0;
}

/* What the actuators deliver when `command` follows `previous` one control period later (the Rust
 * SimConfig::actuate): the rate limit, the saturation, the PWM quantisation, in that order. */
static void actuate(const double command[3], const double previous[3], double out[3]) {
    const double rate = OMNISMC_SETTINGS_RATE_LIMIT, limit = OMNISMC_SETTINGS_INPUT_LIMIT;
    for (int i = 0; i < 3; ++i) {
        double u = command[i];
        if (rate > 0.0) {
            const double step = rate * OMNISMC_SETTINGS_CONTROL_PERIOD;
            const double lo = previous[i] - step, hi = previous[i] + step;
            u = u < lo ? lo : (u > hi ? hi : u);
        }
        if (limit > 0.0) {
            u = u < -limit ? -limit : (u > limit ? limit : u);
        }
        if (OMNISMC_SIM_PWM_RESOLUTION > 0) {
            const double q = limit / (double)OMNISMC_SIM_PWM_RESOLUTION;
            u = round(u / q) * q;
        }
        out[i] = u;
    }
}

int main(void) {
    const double dt = OMNISMC_SIM_DT;
    const long long steps = llround(OMNISMC_SIM_T_END / dt);
    const long long every = llround(OMNISMC_SETTINGS_CONTROL_PERIOD / dt);
    const long long delay = llround(OMNISMC_SIM_COMPUTE_DELAY / dt);
    const int shapes = OMNISMC_SETTINGS_INPUT_LIMIT > 0.0 || OMNISMC_SETTINGS_RATE_LIMIT > 0.0;
    const OmnismcRobotParams model = omnismc_settings_model(), robot = omnismc_sim_plant();
    const OmnismcCircle circle = omnismc_settings_circle();
    OmnismcParameterError error = {{0}, 0.0};
    OmnismcPlant plant, model_plant;
    if (failed(omnismc_plant_init(&plant, &robot, &error), "plant") ||
        failed(omnismc_plant_init(&model_plant, &model, &error), "model")) {
        fprintf(stderr, "field %s = %g\n", error.field, error.value);
        return 1;
    }
#if OMNISMC_SETTINGS_ASMC_RBF
    const OmnismcSurface surface = omnismc_settings_surface();
    const OmnismcAsmcRbfSettings settings = omnismc_settings_asmc_rbf();
    OmnismcAsmcRbf controller;
    if (failed(omnismc_asmc_rbf_init(&controller, &model, &surface, &settings, &error), "controller")) {
#elif OMNISMC_SETTINGS_SLIDING_MODE
    const OmnismcSlidingModeSettings settings = omnismc_settings_sliding_mode();
    OmnismcSlidingMode controller;
    if (failed(omnismc_sliding_mode_init(&controller, &model, &settings, &error), "controller")) {
#else
    const OmnismcSurface surface = omnismc_settings_surface();
    OmnismcSmc controller;
    if (failed(omnismc_smc_init(&controller, &model, &surface, OMNISMC_SETTINGS_COMPENSATION,
                                OMNISMC_SETTINGS_INPUT_LIMIT, &error), "controller")) {
#endif
        fprintf(stderr, "field %s = %g\n", error.field, error.value);
        return 1;
    }
    OmnismcEncoderObserver observer;
    if (OMNISMC_SIM_ENCODER_RESOLUTION > 0 &&
        failed(omnismc_encoder_observer_init(&observer, OMNISMC_SIM_ENCODER_RESOLUTION, OMNISMC_SIM_OBSERVER_PERIOD,
                                             OMNISMC_SIM_ENCODER_BANDWIDTH, &error), "encoder observer")) {
        fprintf(stderr, "field %s = %g\n", error.field, error.value);
        return 1;
    }
    double x[6];
    omnismc_sim_initial_state(x);
    double u[3] = {0.0, 0.0, 0.0}, pending[3] = {0.0, 0.0, 0.0};
    long long pending_at = -1, to_control = 0;
    /* The true wheel angles (trapezoidal rule at every step) and the previous step's speeds. */
    double angle[3] = {0.0, 0.0, 0.0}, w_last[3] = {0.0, 0.0, 0.0}, t_last = 0.0;
    int have_last = 0;
    double worst = 0.0, worst_yaw = 0.0;
    for (long long k = 0; k <= steps; ++k) {
        const double t = dt * (double)k;
        OmnismcReference r;
        if (failed(omnismc_circle_sample(circle, t, &r), "reference")) {
            return 1;
        }
        const int sample = to_control == 0;
        to_control = sample ? every - 1 : to_control - 1;
        if (OMNISMC_SIM_ENCODER_RESOLUTION > 0) {
            double w[3];
            if (failed(omnismc_plant_wheel_speeds(&plant, x, w), "wheel speeds")) {
                return 1;
            }
            if (have_last) {
                const double half = 0.5 * (t - t_last);
                for (int i = 0; i < 3; ++i) {
                    angle[i] += (w_last[i] + w[i]) * half;
                }
            }
            for (int i = 0; i < 3; ++i) {
                w_last[i] = w[i];
            }
            t_last = t;
            have_last = 1;
        }
        if (pending_at == k) {
            pending_at = -1;
            if (shapes) {
                double delivered[3];
                actuate(pending, u, delivered);
                for (int i = 0; i < 3; ++i) u[i] = delivered[i];
            } else {
                for (int i = 0; i < 3; ++i) u[i] = pending[i];
            }
        }
        if (sample) {
            /* What the firmware measures: the pose, the velocities from the encoders. */
            double m[6] = {x[0], x[1], x[2], x[3], x[4], x[5]};
            if (OMNISMC_SIM_ENCODER_RESOLUTION > 0) {
                int32_t counts[3];
                double w[3], v[3];
                for (int i = 0; i < 3; ++i) {
                    if (failed(omnismc_encoder_count(angle[i], OMNISMC_SIM_ENCODER_RESOLUTION, &counts[i]), "encoder")) {
                        return 1;
                    }
                }
                if (failed(omnismc_encoder_observer_update(&observer, counts, w), "observer") ||
                    failed(omnismc_plant_velocity_from_wheel_speeds(&model_plant, m[2], w, v), "velocity")) {
                    return 1;
                }
                m[3] = v[0];
                m[4] = v[1];
                m[5] = v[2];
            }
            if (OMNISMC_SIM_HEADING_WRAP) {
                m[2] = omnismc_wrap_angle(m[2]);
            }
            OmnismcDiagnostics d;
#if OMNISMC_SETTINGS_ASMC_RBF
            const OmnismcStatus s = omnismc_asmc_rbf_update(&controller, m, &r, OMNISMC_SETTINGS_CONTROL_PERIOD, &d);
#elif OMNISMC_SETTINGS_SLIDING_MODE
            const OmnismcStatus s = omnismc_sliding_mode_update(&controller, m, &r, OMNISMC_SETTINGS_CONTROL_PERIOD, &d);
#else
            const OmnismcStatus s = omnismc_smc_update(&controller, m, &r, OMNISMC_SETTINGS_CONTROL_PERIOD, &d);
#endif
            /* A refused sample holds the last output (and says so): the loop goes on, as firmware's. */
            if (s != OMNISMC_STATUS_OK && s != OMNISMC_STATUS_HELD_LAST) {
                return failed(s, "update");
            }
            if (delay == 0) {
                if (shapes) {
                    double delivered[3];
                    actuate(d.u, u, delivered);
                    for (int i = 0; i < 3; ++i) u[i] = delivered[i];
                } else {
                    for (int i = 0; i < 3; ++i) u[i] = d.u[i];
                }
            } else {
                for (int i = 0; i < 3; ++i) pending[i] = d.u[i];
                pending_at = k + delay;
            }
        }
        if (t >= OMNISMC_SIM_STEADY_STATE_FROM) {
            const double ex = fabs(x[0] - r.position[0]), ey = fabs(x[1] - r.position[1]);
            const double ephi = fabs(omnismc_wrap_angle(x[2] - r.position[2]));
            worst = fmax(worst, fmax(ex, ey));
            worst_yaw = fmax(worst_yaw, ephi);
        }
        if (k == steps) {
            break;
        }
        if (failed(omnismc_plant_rk4_step(&plant, x, u, NULL, dt, x), "plant step")) {
            return 1;
        }
    }
    printf("steady-state yaw error: %.17e rad\n", worst_yaw);
    printf("steady-state error: %.17e m\n", worst);
    return 0;
}
#endif
