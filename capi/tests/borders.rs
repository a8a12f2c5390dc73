//! The C API at its border, called as C would: a glitched sample never poisons a controller,
//! the plant's functions refuse values they cannot step with, and settings that overflow are
//! refused at init, naming the field.

use std::ffi::CStr;
use std::ptr::null_mut;

use omnismc_capi::*;

fn zeroed<T>() -> Box<T> {
    // SAFETY: every storage and settings type here is plain integers and floats, valid as zeros.
    unsafe { Box::new(std::mem::zeroed()) }
}

fn reference(t: f64) -> OmnismcReference {
    let mut r = OmnismcReference::default();
    // SAFETY: `r` is a valid output.
    assert_eq!(
        unsafe { omnismc_circle_sample(omnismc_circle_paper(), t, &mut r) },
        OmnismcStatus::Ok
    );
    r
}

/// The normalised ASMC-RBF with the firmware operating point's input limit, in `asmc`.
fn normalized(asmc: &mut OmnismcAsmcRbf) {
    let mut settings = zeroed::<OmnismcAsmcRbfSettings>();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_asmc_rbf_settings_normalized(
                omnismc_circle_paper(),
                5.0,
                &mut *settings,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
        settings.input_limit = 68.24;
        assert_eq!(
            omnismc_asmc_rbf_init(
                asmc,
                &omnismc_robot_params_table1(),
                &omnismc_surface_paper(),
                &*settings,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
    }
}

fn weights(asmc: &OmnismcAsmcRbf) -> [f64; 15] {
    let mut w = [0.0; 15];
    // SAFETY: valid pointers.
    assert_eq!(
        unsafe { omnismc_asmc_rbf_weights(asmc, w.as_mut_ptr()) },
        OmnismcStatus::Ok
    );
    w
}

/// One huge velocity (1e155–1e200) or a NaN/infinite period used to return OK with a NaN
/// output and NaN weights, and NaN ever after: now the sample is refused, the weights kept,
/// and the next good sample is what it would have been.
#[test]
fn a_glitched_sample_is_held_and_leaves_no_trace() {
    let good = |t: f64| {
        let r = reference(t);
        [
            r.position[0] + 1e-3,
            r.position[1],
            r.position[2],
            r.velocity[0] + 0.05,
            r.velocity[1],
            r.velocity[2],
        ]
    };
    let mut glitches: Vec<([f64; 6], f64, &str)> = Vec::new();
    for v in [1e155, 1e170, 1e200] {
        for i in 3..6 {
            let mut x = good(0.05);
            x[i] = v;
            glitches.push((x, 1e-3, "a huge velocity"));
        }
    }
    for p in [f64::NAN, f64::INFINITY, -1e-3, 0.0] {
        glitches.push((good(0.05), p, "a bad period"));
    }
    for (x, period, what) in glitches {
        let mut a = zeroed::<OmnismcAsmcRbf>();
        let mut clean = zeroed::<OmnismcAsmcRbf>();
        for c in [&mut *a, &mut *clean] {
            omnismc_asmc_rbf_paper_into(c);
        }
        let mut d = zeroed::<OmnismcDiagnostics>();
        for k in 0..50 {
            let t = 1e-3 * f64::from(k);
            for c in [&mut *a, &mut *clean] {
                // SAFETY: valid pointers.
                unsafe {
                    omnismc_asmc_rbf_update(c, good(t).as_ptr(), &reference(t), 1e-3, &mut *d)
                };
            }
        }
        let last = d.u;
        let before = weights(&a);
        // SAFETY: valid pointers.
        let status = unsafe {
            omnismc_asmc_rbf_update(&mut *a, x.as_ptr(), &reference(0.05), period, &mut *d)
        };
        let expected = if period.is_finite() && period > 0.0 {
            OmnismcStatus::HeldLast
        } else {
            OmnismcStatus::InvalidParameter
        };
        assert_eq!(status, expected, "{what}: {x:?}, {period}");
        assert_eq!(d.u, last, "{what}: the last output is held");
        assert!(d.u.iter().chain(&d.sliding).all(|v| v.is_finite()));
        assert_eq!(weights(&a), before, "{what}: the weights are kept");
        let mut da = zeroed::<OmnismcDiagnostics>();
        let mut dc = zeroed::<OmnismcDiagnostics>();
        // SAFETY: valid pointers.
        unsafe {
            assert_eq!(
                omnismc_asmc_rbf_update(
                    &mut *a,
                    good(0.05).as_ptr(),
                    &reference(0.05),
                    1e-3,
                    &mut *da
                ),
                OmnismcStatus::Ok
            );
            omnismc_asmc_rbf_update(
                &mut *clean,
                good(0.05).as_ptr(),
                &reference(0.05),
                1e-3,
                &mut *dc,
            );
        }
        assert_eq!(
            da.u, dc.u,
            "{what}: the next sample is the one without the glitch"
        );
    }
}

/// The paper's ASMC-RBF in `c`.
fn omnismc_asmc_rbf_paper_into(c: &mut OmnismcAsmcRbf) {
    // SAFETY: valid pointers.
    assert_eq!(
        unsafe {
            omnismc_asmc_rbf_init(
                c,
                &omnismc_robot_params_table1(),
                &omnismc_surface_paper(),
                &omnismc_asmc_rbf_settings_paper(),
                null_mut(),
            )
        },
        OmnismcStatus::Ok
    );
}

#[test]
fn the_smc_holds_a_state_whose_output_overflows() {
    let mut smc = zeroed::<OmnismcSmc>();
    let mut d = zeroed::<OmnismcDiagnostics>();
    let r = reference(0.1);
    let good = [r.position[0], r.position[1], r.position[2], 0.0, 0.0, 0.0];
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_smc_init(
                &mut *smc,
                &omnismc_robot_params_table1(),
                &omnismc_surface_paper(),
                OMNISMC_COMPENSATION_NOMINAL,
                0.0,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_smc_update(&mut *smc, good.as_ptr(), &r, 1e-3, &mut *d),
            OmnismcStatus::Ok
        );
        let last = d.u;
        for i in [0, 1, 3, 4, 5] {
            let mut x = good;
            x[i] = 1e308;
            assert_eq!(
                omnismc_smc_update(&mut *smc, x.as_ptr(), &r, 1e-3, &mut *d),
                OmnismcStatus::HeldLast,
                "state[{i}] = 1e308"
            );
            assert_eq!(d.u, last);
        }
    }
}

#[test]
fn settings_that_overflow_are_refused_at_init_naming_the_field() {
    let robot = omnismc_robot_params_table1();
    let mut surface = omnismc_surface_paper();
    surface.eta[1] = 1e308;
    let mut error = zeroed::<OmnismcParameterError>();
    let mut smc = zeroed::<OmnismcSmc>();
    let mut asmc = zeroed::<OmnismcAsmcRbf>();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_smc_init(&mut *smc, &robot, &surface, 0, 0.0, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "eta[1]"
        );
        assert_eq!(error.value, 1e308);
        let mut settings = omnismc_asmc_rbf_settings_paper();
        settings.weight_bound = 1e308;
        assert_eq!(
            omnismc_asmc_rbf_init(
                &mut *asmc,
                &robot,
                &omnismc_surface_paper(),
                &settings,
                &mut *error
            ),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "weight_bound"
        );
        // In float, a gain that fits a double overflows.
        let mut smc32 = zeroed::<OmnismcSmcF32>();
        surface.eta[1] = 1e38;
        assert_eq!(
            omnismc_smc_f32_init(&mut *smc32, &robot, &surface, 0, 0.0, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "eta[1]"
        );
    }
}

#[test]
fn the_plant_and_the_reference_refuse_what_they_cannot_step_with() {
    let mut plant = zeroed::<OmnismcPlant>();
    let x = [0.3, 0.0, 0.0, 0.1, 0.2, 0.3];
    let u = [1.0, -2.0, 3.0];
    // SAFETY: valid pointers throughout.
    unsafe {
        assert_eq!(
            omnismc_plant_init(&mut *plant, &omnismc_robot_params_table1(), null_mut()),
            OmnismcStatus::Ok
        );
        let mut out = [7.0; 6];
        for h in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                omnismc_plant_rk4_step(
                    &*plant,
                    x.as_ptr(),
                    u.as_ptr(),
                    std::ptr::null(),
                    h,
                    out.as_mut_ptr()
                ),
                OmnismcStatus::InvalidParameter,
                "h = {h}"
            );
        }
        for (i, v) in [(0, f64::NAN), (4, f64::INFINITY)] {
            let mut bad = x;
            bad[i] = v;
            assert_eq!(
                omnismc_plant_rk4_step(
                    &*plant,
                    bad.as_ptr(),
                    u.as_ptr(),
                    std::ptr::null(),
                    1e-3,
                    out.as_mut_ptr()
                ),
                OmnismcStatus::InvalidParameter
            );
        }
        let nan_u = [f64::NAN, 0.0, 0.0];
        let d = [0.0, f64::INFINITY, 0.0];
        assert_eq!(
            omnismc_plant_rk4_step(
                &*plant,
                x.as_ptr(),
                nan_u.as_ptr(),
                std::ptr::null(),
                1e-3,
                out.as_mut_ptr()
            ),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            omnismc_plant_rk4_step(
                &*plant,
                x.as_ptr(),
                u.as_ptr(),
                d.as_ptr(),
                1e-3,
                out.as_mut_ptr()
            ),
            OmnismcStatus::InvalidParameter
        );
        // Finite inputs whose step overflows.
        let huge = [0.0, 0.0, 0.0, 1e307, 1e307, 1e307];
        assert_eq!(
            omnismc_plant_rk4_step(
                &*plant,
                huge.as_ptr(),
                u.as_ptr(),
                std::ptr::null(),
                1.0,
                out.as_mut_ptr()
            ),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(out, [7.0; 6], "nothing written on a refusal");
        assert_eq!(
            omnismc_plant_rk4_step(
                &*plant,
                x.as_ptr(),
                u.as_ptr(),
                std::ptr::null(),
                1e-3,
                out.as_mut_ptr()
            ),
            OmnismcStatus::Ok
        );
        let mut r = OmnismcReference::default();
        for t in [f64::NAN, f64::INFINITY] {
            assert_eq!(
                omnismc_circle_sample(omnismc_circle_paper(), t, &mut r),
                OmnismcStatus::InvalidParameter
            );
        }
        let mut r32 = OmnismcReferenceF32::default();
        assert_eq!(
            omnismc_circle_sample_at_f32(omnismc_circle_paper(), f32::NAN, 0.0, &mut r32),
            OmnismcStatus::InvalidParameter
        );
        let mut settings = zeroed::<OmnismcAsmcRbfSettings>();
        let mut error = zeroed::<OmnismcParameterError>();
        let mut bad = omnismc_circle_paper();
        bad.radius = f64::NAN;
        assert_eq!(
            omnismc_asmc_rbf_settings_normalized(bad, 5.0, &mut *settings, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "radius"
        );
        for t_end in [-1.0, 0.0, f64::NAN] {
            assert_eq!(
                omnismc_asmc_rbf_settings_normalized(
                    omnismc_circle_paper(),
                    t_end,
                    &mut *settings,
                    &mut *error
                ),
                OmnismcStatus::InvalidParameter
            );
            assert_eq!(
                CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
                "t_end"
            );
        }
        assert_eq!(
            omnismc_asmc_rbf_settings_normalized(
                omnismc_circle_paper(),
                5.0,
                std::ptr::null_mut(),
                null_mut()
            ),
            OmnismcStatus::NullPointer
        );
    }
}

/// A lossy sensor for 20 000 samples at 1 kHz through the C API (double and float): 10 % NaN,
/// 2 % ±1e300 (float: ±1e30) measurements. Every output is finite and never NaN, and 100 ms
/// after each glitch the position error is within 1 mm.
#[test]
fn twenty_thousand_glitched_samples_through_the_c_api() {
    let mut plant = zeroed::<OmnismcPlant>();
    let mut asmc = zeroed::<OmnismcAsmcRbf>();
    let mut asmc32 = zeroed::<OmnismcAsmcRbfF32>();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_plant_init(&mut *plant, &omnismc_robot_params_table1(), null_mut()),
            OmnismcStatus::Ok
        );
    }
    normalized(&mut asmc);
    let mut settings = zeroed::<OmnismcAsmcRbfSettings>();
    // SAFETY: valid pointers.
    unsafe {
        omnismc_asmc_rbf_settings_normalized(
            omnismc_circle_paper(),
            5.0,
            &mut *settings,
            null_mut(),
        );
        settings.input_limit = 68.24;
        assert_eq!(
            omnismc_asmc_rbf_f32_init(
                &mut *asmc32,
                &omnismc_robot_params_table1(),
                &omnismc_surface_paper(),
                &*settings,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
    }
    for single in [false, true] {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let r0 = reference(0.0);
        let mut x = [
            r0.position[0],
            r0.position[1],
            r0.position[2],
            0.0,
            0.0,
            0.0,
        ];
        let (mut since, mut glitches, mut worst) = (0u32, 0u32, 0.0f64);
        for k in 0..20_000u32 {
            let t = 1e-3 * f64::from(k);
            let r = reference(t);
            let mut m = x;
            let p = next();
            let huge = if single { 1e30 } else { 1e300 };
            let i = ((next() * 6.0) as usize).min(5);
            if p < 0.10 {
                m[i] = f64::NAN;
            } else if p < 0.12 {
                m[i] = if next() < 0.5 { huge } else { -huge };
            }
            let glitched = p < 0.12;
            glitches += u32::from(glitched);
            since = if glitched { 0 } else { since + 1 };
            let u: [f64; 3] = if single {
                let m32 = m.map(|v| v as f32);
                let mut r32 = OmnismcReferenceF32::default();
                for (a, b) in [
                    (&mut r32.position, &r.position),
                    (&mut r32.velocity, &r.velocity),
                    (&mut r32.acceleration, &r.acceleration),
                ] {
                    *a = b.map(|v| v as f32);
                }
                let mut d = zeroed::<OmnismcDiagnosticsF32>();
                // SAFETY: valid pointers.
                let s = unsafe {
                    omnismc_asmc_rbf_f32_update(&mut *asmc32, m32.as_ptr(), &r32, 1e-3, &mut *d)
                };
                assert!(s == OmnismcStatus::Ok || s == OmnismcStatus::HeldLast);
                assert!(d.u.iter().all(|v| v.is_finite()), "sample {k}: {:?}", d.u);
                d.u.map(f64::from)
            } else {
                let mut d = zeroed::<OmnismcDiagnostics>();
                // SAFETY: valid pointers.
                let s =
                    unsafe { omnismc_asmc_rbf_update(&mut *asmc, m.as_ptr(), &r, 1e-3, &mut *d) };
                assert!(s == OmnismcStatus::Ok || s == OmnismcStatus::HeldLast);
                assert!(d.u.iter().all(|v| v.is_finite()), "sample {k}: {:?}", d.u);
                d.u
            };
            if t >= 2.0 && since >= 100 {
                let e = (x[0] - r.position[0])
                    .abs()
                    .max((x[1] - r.position[1]).abs());
                worst = worst.max(e);
            }
            for _ in 0..10 {
                // SAFETY: valid pointers; `out` may be `x`.
                let s = unsafe {
                    omnismc_plant_rk4_step(
                        &*plant,
                        x.as_ptr(),
                        u.as_ptr(),
                        std::ptr::null(),
                        1e-4,
                        x.as_mut_ptr(),
                    )
                };
                assert_eq!(s, OmnismcStatus::Ok, "t = {t}");
            }
        }
        assert!(glitches > 2_000);
        assert!(
            worst < 1e-3,
            "float {single}: {worst} m 100 ms after a glitch"
        );
    }
}
