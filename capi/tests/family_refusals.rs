//! The sliding-mode family's refusals through the C API: every setting a preset uses, made NaN,
//! 1e300, negative or subnormal, is refused naming that field in C's layout; unknown kinds and
//! inconsistent compositions are named; hostile samples (NaN, 1e300, a subnormal or zero
//! period) are answered with a status and the held output; NULL and uninitialised storage too.

use std::ffi::CStr;
use std::ptr::{null, null_mut};

use omnismc_capi::*;

fn zeroed<T>() -> Box<T> {
    // SAFETY: every storage and settings type here is plain integers and floats, valid as zeros.
    unsafe { Box::new(std::mem::zeroed()) }
}

fn preset(index: usize) -> OmnismcSlidingModeSettings {
    let mut s = OmnismcSlidingModeSettings::default();
    // SAFETY: a static name; valid pointers.
    let status = unsafe {
        omnismc_sliding_mode_settings_preset(
            omnismc_sliding_mode_preset_name(index),
            &mut s,
            null_mut(),
        )
    };
    assert_eq!(status, OmnismcStatus::Ok);
    s
}

type Field = (
    &'static str,
    fn(&mut OmnismcSlidingModeSettings) -> &mut f64,
);

/// Every number of the settings, with its name in C's layout (the macro pushes each axis).
#[allow(clippy::vec_init_then_push)]
fn fields() -> Vec<Field> {
    macro_rules! three {
        ($v:ident, $part:ident . $f:ident) => {
            $v.push((
                concat!(stringify!($part), ".", stringify!($f), "[0]"),
                |s| &mut s.$part.$f[0],
            ));
            $v.push((
                concat!(stringify!($part), ".", stringify!($f), "[1]"),
                |s| &mut s.$part.$f[1],
            ));
            $v.push((
                concat!(stringify!($part), ".", stringify!($f), "[2]"),
                |s| &mut s.$part.$f[2],
            ));
        };
    }
    let mut v: Vec<Field> = Vec::new();
    three!(v, surface.lambda);
    three!(v, surface.k_i);
    three!(v, surface.integral_bound);
    three!(v, surface.alpha);
    three!(v, surface.beta);
    v.push(("surface.power", |s| &mut s.surface.power));
    v.push(("surface.region", |s| &mut s.surface.region));
    three!(v, reaching.eta);
    three!(v, reaching.k);
    v.push(("reaching.width", |s| &mut s.reaching.width));
    v.push(("reaching.alpha", |s| &mut s.reaching.alpha));
    three!(v, reaching.k1);
    three!(v, reaching.k2);
    three!(v, reaching.integrator_bound);
    three!(v, estimator.bandwidth);
    three!(v, estimator.gamma);
    three!(v, estimator.decay);
    v.push(("estimator.band", |s| &mut s.estimator.band));
    three!(v, estimator.eta_min);
    three!(v, estimator.eta_max);
    v.push(("input_limit", |s| &mut s.input_limit));
    v
}

/// `init` of `s` in `double` and in `float`: the statuses and the fields named.
fn init(s: &OmnismcSlidingModeSettings) -> [(OmnismcStatus, String); 2] {
    let robot = omnismc_robot_params_table1();
    let (mut c, mut c32) = (
        zeroed::<OmnismcSlidingMode>(),
        zeroed::<OmnismcSlidingModeF32>(),
    );
    let (mut e, mut e32) = (
        zeroed::<OmnismcParameterError>(),
        zeroed::<OmnismcParameterError>(),
    );
    // SAFETY: valid pointers.
    let (a, b) = unsafe {
        (
            omnismc_sliding_mode_init(&mut *c, &robot, s, &mut *e),
            omnismc_sliding_mode_f32_init(&mut *c32, &robot, s, &mut *e32),
        )
    };
    // SAFETY: the fields are NUL-terminated (zeros, or written so).
    let name = |e: &OmnismcParameterError| {
        unsafe { CStr::from_ptr(e.field.as_ptr()) }
            .to_str()
            .unwrap()
            .to_owned()
    };
    [(a, name(&e)), (b, name(&e32))]
}

#[test]
fn every_used_setting_made_hostile_is_refused_naming_its_field() {
    let mut refused = 0;
    for index in 0..9 {
        let base = preset(index);
        for (name, field) in fields() {
            // The fields a preset's kinds use are the nonzero ones (the others are zero).
            let used = *field(&mut base.clone()) != 0.0;
            for bad in [f64::NAN, f64::INFINITY, 1e300, -1.0, 1e-310, -1e-310] {
                let mut s = base;
                *field(&mut s) = bad;
                for (status, said) in init(&s) {
                    if used {
                        assert_eq!(
                            status,
                            OmnismcStatus::InvalidParameter,
                            "preset {index} {name} = {bad}"
                        );
                        assert_eq!(said, name, "preset {index}, {name} = {bad}");
                        refused += 1;
                    } else if name != "input_limit" || bad.is_nan() || bad.is_infinite() {
                        // A field of another kind is not read; the input limit (0: none) is.
                        let accepted = name != "input_limit";
                        assert_eq!(
                            status == OmnismcStatus::Ok,
                            accepted,
                            "preset {index} {name} = {bad}"
                        );
                    }
                }
            }
        }
    }
    assert!(refused > 9 * 6 * 2 * 6, "{refused} refusals");
}

#[test]
fn a_float_controller_refuses_a_setting_that_is_no_float_by_its_double_value() {
    let mut s = preset(7); // eso_smc
    s.input_limit = 1e39;
    let [(a, _), (b, said)] = init(&s);
    assert_eq!(a, OmnismcStatus::Ok);
    assert_eq!(
        (b, said.as_str()),
        (OmnismcStatus::InvalidParameter, "input_limit")
    );
}

#[test]
fn unknown_kinds_and_inconsistent_compositions_are_named() {
    type Spoil = fn(&mut OmnismcSlidingModeSettings);
    let cases: [(&str, Spoil); 9] = [
        ("surface.kind", |s| s.surface.kind = 99),
        ("reaching.kind", |s| s.reaching.kind = 4),
        ("estimator.kind", |s| s.estimator.kind = u32::MAX),
        ("reaching.switching", |s| s.reaching.switching = 3),
        ("surface.power", |s| s.surface.power = 1.0),
        ("estimator.eta_max[1]", |s| s.estimator.eta_max[1] = 1.0),
        ("estimator.kind", |s| {
            s.reaching.kind = OMNISMC_REACHING_POWER_RATE
        }),
        ("surface.lambda[2]", |s| s.surface.lambda[2] = 2e7),
        ("estimator.decay[0]", |s| s.estimator.decay[0] = -0.0 - 1.0),
    ];
    for (want, spoil) in cases {
        let mut s = preset(8); // adaptive_gain_smc
        if want == "surface.power" {
            s = preset(2); // terminal_smc: ρ in (0, 1)
        }
        if want == "estimator.kind" && s.reaching.kind == OMNISMC_REACHING_CONSTANT {
            // The adaptive gain replaces a constant or exponential law's η: not power rate's.
            s.reaching.k = [60.0; 3];
            s.reaching.alpha = 0.5;
        }
        spoil(&mut s);
        for (status, said) in init(&s) {
            assert_eq!(
                (status, said.as_str()),
                (OmnismcStatus::InvalidParameter, want)
            );
        }
    }
    // δ = 0 holds the gain: accepted.
    let mut s = preset(8);
    s.estimator.decay = [0.0; 3];
    assert!(init(&s)
        .iter()
        .all(|(status, _)| *status == OmnismcStatus::Ok));
}

#[test]
fn hostile_samples_are_answered_with_a_status_and_the_held_output() {
    let robot = omnismc_robot_params_table1();
    let s = preset(7); // eso_smc: it keeps an observer's state
    let mut c = zeroed::<OmnismcSlidingMode>();
    let mut d = zeroed::<OmnismcDiagnostics>();
    let x = [0.31, 0.0, 0.0, 0.0, 0.5, 0.0];
    let r = OmnismcReference {
        position: [0.3, 0.0, 0.0],
        ..Default::default()
    };
    let state = |c: &OmnismcSlidingMode| {
        let mut v = [0.0; OMNISMC_SLIDING_MODE_STATE_LEN];
        // SAFETY: valid pointers; `len` may be NULL.
        assert_eq!(
            unsafe { omnismc_sliding_mode_state(c, v.as_mut_ptr(), null_mut()) },
            OmnismcStatus::Ok
        );
        v
    };
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_sliding_mode_init(&mut *c, &robot, &s, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_sliding_mode_update(&mut *c, x.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::Ok
        );
    }
    let (good, kept) = (d.u, state(&c));
    let mut bad_state = |i: usize, v: f64, period: f64, want: OmnismcStatus| {
        let mut m = x;
        m[i] = v;
        let mut d = zeroed::<OmnismcDiagnostics>();
        // SAFETY: valid pointers.
        let status =
            unsafe { omnismc_sliding_mode_update(&mut *c, m.as_ptr(), &r, period, &mut *d) };
        assert_eq!(status, want, "state[{i}] = {v}, period {period}");
        assert_eq!(d.u, good, "the output held");
        assert_eq!(state(&c), kept, "the state kept");
    };
    bad_state(0, f64::NAN, 1e-4, OmnismcStatus::HeldLast);
    bad_state(3, f64::INFINITY, 1e-4, OmnismcStatus::HeldLast);
    bad_state(4, 1e300, 1e-4, OmnismcStatus::HeldLast);
    // Plausible periods at which the ESO's 200 rad/s has ω₀T ≥ 1 (its Euler step alternates
    // in sign, and diverges from 2) are refused as the scenario refuses them.
    for period in [
        f64::NAN,
        0.0,
        -1e-4,
        1e-310,
        1e-12,
        1e300,
        f64::INFINITY,
        5e-3,
        0.02,
    ] {
        bad_state(0, x[0], period, OmnismcStatus::InvalidParameter);
    }
    // In float: a subnormal period (1e-40) is refused too.
    let mut c32 = zeroed::<OmnismcSlidingModeF32>();
    let mut d32 = zeroed::<OmnismcDiagnosticsF32>();
    let x32 = x.map(|v| v as f32);
    let r32 = OmnismcReferenceF32 {
        position: [0.3, 0.0, 0.0],
        ..Default::default()
    };
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_sliding_mode_f32_init(&mut *c32, &robot, &s, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_sliding_mode_f32_update(&mut *c32, x32.as_ptr(), &r32, 1e-4, &mut *d32),
            OmnismcStatus::Ok
        );
        let held = d32.u;
        for period in [1e-40, 5e-3] {
            assert_eq!(
                omnismc_sliding_mode_f32_update(&mut *c32, x32.as_ptr(), &r32, period, &mut *d32),
                OmnismcStatus::InvalidParameter,
                "period {period}"
            );
            assert_eq!(d32.u, held);
        }
    }
}

#[test]
fn null_pointers_and_uninitialised_or_foreign_storage_are_refused() {
    let robot = omnismc_robot_params_table1();
    let s = preset(0);
    let mut c = zeroed::<OmnismcSlidingMode>();
    let mut d = zeroed::<OmnismcDiagnostics>();
    let x = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let r = OmnismcReference::default();
    let mut v = [0.0; OMNISMC_SLIDING_MODE_STATE_LEN];
    // SAFETY: NULL or valid pointers, as the API allows.
    unsafe {
        assert_eq!(
            omnismc_sliding_mode_update(&mut *c, x.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_sliding_mode_reset(&mut *c),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_sliding_mode_state(&*c, v.as_mut_ptr(), null_mut()),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_sliding_mode_init(null_mut(), &robot, &s, null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_init(&mut *c, null(), &s, null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_f32_init(null_mut(), &robot, &s, null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_init(&mut *c, &robot, null(), null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_init(&mut *c, &robot, &s, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_sliding_mode_update(null_mut(), x.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_update(&mut *c, null(), &r, 1e-4, &mut *d),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_update(&mut *c, x.as_ptr(), null(), 1e-4, &mut *d),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_update(&mut *c, x.as_ptr(), &r, 1e-4, null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_reset(null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_state(null(), v.as_mut_ptr(), null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_state(&*c, null_mut(), null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_f32_reset(null_mut()),
            OmnismcStatus::NullPointer
        );
        // A double controller's storage is neither a float one's nor an SMC's (distinct tags; each
        // cast to a smaller storage type).
        let foreign = &mut *c as *mut OmnismcSlidingMode as *mut OmnismcSlidingModeF32;
        assert_eq!(
            omnismc_sliding_mode_f32_reset(foreign),
            OmnismcStatus::NotInitialised
        );
        let as_smc = &mut *c as *mut OmnismcSlidingMode as *mut OmnismcSmc;
        assert_eq!(omnismc_smc_reset(as_smc), OmnismcStatus::NotInitialised);
        assert_eq!(omnismc_sliding_mode_reset(&mut *c), OmnismcStatus::Ok);
    }
}
