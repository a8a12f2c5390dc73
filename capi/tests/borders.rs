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
        // A learning rate whose every step would be refused (each update HELD_LAST for good).
        let mut settings = omnismc_asmc_rbf_settings_paper();
        settings.learning_rate[0] = 1e300;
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
            "learning_rate[0]"
        );
        assert_eq!(error.value, 1e300);
        // Leakage rates whose every step would overshoot (found by a hostile pass: each update
        // then returned HELD_LAST with u = 0, nothing named).
        for (field, leakage, e_modification) in
            [("leakage", 1e300, 0.0), ("e_modification", 0.0, 1e200)]
        {
            let mut settings = omnismc_asmc_rbf_settings_paper();
            settings.leakage = leakage;
            settings.e_modification = e_modification;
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
                field
            );
        }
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

/// 20 000 samples at 1 kHz through the C API (double and float), the robot simulated by
/// `omnismc_plant_rk4_step`, the output clipped to the actuators' limit: 10 % NaN and 2 % finite
/// but absurd measurements (±1e80 to ±1e300, float ±1e20 to ±3e38). Every output is finite, and
/// every absurd glitch is handled exactly as a lost sample: the same outputs, bit for bit, as
/// the run with NaN in its place. (The paper's settings too: one such glitch used to leave its
/// weights at 1e71 and its outputs at 1e45 for good.)
#[test]
fn twenty_thousand_glitched_samples_through_the_c_api() {
    for single in [false, true] {
        for paper in [false, true] {
            let glitched = c_loop(single, paper, false);
            let lost = c_loop(single, paper, true);
            assert!(glitched == lost, "float {single}, paper {paper}");
        }
    }
}

/// The outputs of [`twenty_thousand_glitched_samples_through_the_c_api`]'s loop; `as_lost`
/// puts NaN where each absurd glitch goes.
fn c_loop(single: bool, paper: bool, as_lost: bool) -> Vec<[f64; 3]> {
    let limit = 68.24;
    let mut plant = zeroed::<OmnismcPlant>();
    let mut asmc = zeroed::<OmnismcAsmcRbf>();
    let mut asmc32 = zeroed::<OmnismcAsmcRbfF32>();
    let mut settings = zeroed::<OmnismcAsmcRbfSettings>();
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_plant_init(&mut *plant, &omnismc_robot_params_table1(), null_mut()),
            OmnismcStatus::Ok
        );
        if paper {
            *settings = omnismc_asmc_rbf_settings_paper();
        } else {
            omnismc_asmc_rbf_settings_normalized(
                omnismc_circle_paper(),
                5.0,
                &mut *settings,
                null_mut(),
            );
            settings.input_limit = limit;
        }
        let (robot, surface) = (omnismc_robot_params_table1(), omnismc_surface_paper());
        assert_eq!(
            omnismc_asmc_rbf_init(&mut *asmc, &robot, &surface, &*settings, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_asmc_rbf_f32_init(&mut *asmc32, &robot, &surface, &*settings, null_mut()),
            OmnismcStatus::Ok
        );
    }
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let huge: &[f64] = if single {
        &[1e20, 1e25, 1e30, 3e38]
    } else {
        &[1e80, 1e100, 1e150, 1e200, 1e300]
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
    let mut outputs = Vec::with_capacity(20_000);
    let mut glitches = 0;
    for k in 0..20_000u32 {
        let t = 1e-3 * f64::from(k);
        let r = reference(t);
        let mut m = x;
        let (p, i, v, sign) = (next(), ((next() * 6.0) as usize).min(5), next(), next());
        if p < 0.10 {
            m[i] = f64::NAN;
        } else if p < 0.12 {
            let h = huge[((v * huge.len() as f64) as usize).min(huge.len() - 1)];
            m[i] = if as_lost {
                f64::NAN
            } else if sign < 0.5 {
                h
            } else {
                -h
            };
            glitches += 1;
        }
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
            let s = unsafe { omnismc_asmc_rbf_update(&mut *asmc, m.as_ptr(), &r, 1e-3, &mut *d) };
            assert!(s == OmnismcStatus::Ok || s == OmnismcStatus::HeldLast);
            assert!(d.u.iter().all(|v| v.is_finite()), "sample {k}: {:?}", d.u);
            d.u
        };
        let u = u.map(|v| v.clamp(-limit, limit));
        outputs.push(u);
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
    assert!(glitches > 300);
    let e = (x[0] - reference(20.0).position[0]).abs();
    assert!(
        e < 0.05,
        "float {single}, paper {paper}: {e} m off at the end"
    );
    outputs
}

/// The hostile tester's case: the paper's settings, one position of 1e100, then 1000 good
/// samples: refused, and the good samples' outputs are a clean controller's.
#[test]
fn one_absurd_sample_leaves_the_paper_controller_as_it_was() {
    let x = [0.3, 0.0, 0.0, 0.0, 1.9, -0.6];
    let g = [0.3, 1e100, 0.0, 0.0, 1.9, -0.6];
    let (mut a, mut clean) = (zeroed::<OmnismcAsmcRbf>(), zeroed::<OmnismcAsmcRbf>());
    omnismc_asmc_rbf_paper_into(&mut a);
    omnismc_asmc_rbf_paper_into(&mut clean);
    let (mut da, mut dc) = (
        zeroed::<OmnismcDiagnostics>(),
        zeroed::<OmnismcDiagnostics>(),
    );
    let r = reference(0.0);
    // SAFETY: valid pointers.
    unsafe {
        omnismc_asmc_rbf_update(&mut *a, x.as_ptr(), &r, 1e-3, &mut *da);
        omnismc_asmc_rbf_update(&mut *clean, x.as_ptr(), &r, 1e-3, &mut *dc);
        assert_eq!(
            omnismc_asmc_rbf_update(&mut *a, g.as_ptr(), &r, 1e-3, &mut *da),
            OmnismcStatus::HeldLast
        );
        for _ in 0..1000 {
            omnismc_asmc_rbf_update(&mut *a, x.as_ptr(), &r, 1e-3, &mut *da);
            omnismc_asmc_rbf_update(&mut *clean, x.as_ptr(), &r, 1e-3, &mut *dc);
            assert_eq!(da.u, dc.u);
        }
    }
    assert_eq!(weights(&a), weights(&clean));
}

/// A `float` controller's settings are checked as doubles first: a value a float cannot hold
/// is named with the value given, not as `inf` or `0`; a centre is named in C's layout.
#[test]
fn float_settings_are_named_with_their_double_values_and_centres_in_c_layout() {
    let robot = omnismc_robot_params_table1();
    let surface = omnismc_surface_paper();
    let mut error = zeroed::<OmnismcParameterError>();
    let mut asmc32 = zeroed::<OmnismcAsmcRbfF32>();
    let mut asmc = zeroed::<OmnismcAsmcRbf>();
    for (set, field, value) in [
        (0usize, "learning_rate[0]", 1e39),
        (1, "widths[3]", 1e-50),
        (2, "mass", 1e39),
    ] {
        let mut s = omnismc_asmc_rbf_settings_paper();
        let mut r = robot;
        match set {
            0 => s.learning_rate[0] = value,
            1 => s.widths[3] = value,
            _ => r.mass = value,
        }
        // SAFETY: valid pointers.
        let status =
            unsafe { omnismc_asmc_rbf_f32_init(&mut *asmc32, &r, &surface, &s, &mut *error) };
        assert_eq!(status, OmnismcStatus::InvalidParameter);
        // SAFETY: NUL-terminated by the API.
        let named = unsafe { CStr::from_ptr(error.field.as_ptr()) }
            .to_str()
            .unwrap();
        assert_eq!((named, error.value), (field, value));
    }
    let mut s = omnismc_asmc_rbf_settings_paper();
    s.centers[4][1] = f64::NAN; // input 1 of neuron 4
                                // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_asmc_rbf_init(&mut *asmc, &robot, &surface, &s, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "centers[4][1]"
        );
    }
}
