//! The sliding-mode family through the C API: every preset equal to the Rust controller bit for
//! bit over a closed loop in `double` and `float`, its internal state too; the preset names.

use std::ffi::{CStr, CString};
use std::ptr::null_mut;

use omnismc::nalgebra::Vector3;
use omnismc::{
    Circle, Controller, Plant, RobotParams, SlidingMode, SlidingModeSettings, State, Trajectory,
};
use omnismc_capi::*;

fn zeroed<T>() -> Box<T> {
    // SAFETY: every storage and settings type here is plain integers and floats, valid as zeros.
    unsafe { Box::new(std::mem::zeroed()) }
}

/// The preset's C settings, by name.
fn preset(name: &str) -> OmnismcSlidingModeSettings {
    let mut s = OmnismcSlidingModeSettings::default();
    let name = CString::new(name).unwrap();
    // SAFETY: valid pointers.
    let status = unsafe { omnismc_sliding_mode_settings_preset(name.as_ptr(), &mut s, null_mut()) };
    assert_eq!(status, OmnismcStatus::Ok);
    s
}

/// The closed loop's samples: a start 2 cm off the circle, the plant stepped by RK4 with the C
/// controller's output; one NaN measurement and one beyond ±1e6 on the way (both held).
const SAMPLES: usize = 3000;
const PERIOD: f64 = 1e-4;

fn measured(k: usize, x: &State<f64>) -> [f64; 6] {
    let mut m: [f64; 6] = (*x).into();
    match k {
        700 => m[1] = f64::NAN,
        1400 => m[4] = 1e300,
        _ => {}
    }
    m
}

fn reference(circle: &Circle<f64>, t: f64) -> OmnismcReference {
    let r = circle.sample(t);
    OmnismcReference {
        position: r.position.into(),
        velocity: r.velocity.into(),
        acceleration: r.acceleration.into(),
    }
}

#[test]
fn every_preset_equals_the_rust_controller_bit_for_bit_in_double() {
    let robot = omnismc_robot_params_table1();
    let plant = Plant::new(RobotParams::<f64>::table1());
    let circle = Circle::<f64>::paper();
    for (name, settings) in SlidingModeSettings::<f64>::presets() {
        let mut rust = SlidingMode::new(RobotParams::table1(), settings).unwrap();
        let mut c = zeroed::<OmnismcSlidingMode>();
        // SAFETY: valid pointers.
        let built =
            unsafe { omnismc_sliding_mode_init(&mut *c, &robot, &preset(name), null_mut()) };
        assert_eq!(built, OmnismcStatus::Ok, "{name}");
        let mut x = State::from([0.32, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let (mut held, mut worst) = (0, 0.0_f64);
        for k in 0..SAMPLES {
            let t = PERIOD * k as f64;
            let (m, r) = (measured(k, &x), reference(&circle, t));
            let mut d = zeroed::<OmnismcDiagnostics>();
            // SAFETY: valid pointers.
            let status =
                unsafe { omnismc_sliding_mode_update(&mut *c, m.as_ptr(), &r, PERIOD, &mut *d) };
            let want = rust.sample(t, &State::from(m), &circle.sample(t), PERIOD);
            assert_eq!(d.u, <[f64; 3]>::from(want.u), "{name} at sample {k}");
            assert_eq!(d.sliding, <[f64; 3]>::from(want.sliding), "{name} at {k}");
            assert_eq!(d.error, <[f64; 3]>::from(want.error), "{name} at {k}");
            held += usize::from(status == OmnismcStatus::HeldLast);
            let (mut state, mut len) = ([f64::NAN; OMNISMC_SLIDING_MODE_STATE_LEN], 99);
            // SAFETY: valid pointers.
            let read = unsafe { omnismc_sliding_mode_state(&*c, state.as_mut_ptr(), &mut len) };
            assert_eq!(read, OmnismcStatus::Ok);
            assert_eq!(&state[..len], rust.adaptation(), "{name} at {k}");
            assert!(state[len..].iter().all(|v| *v == 0.0));
            x = plant.rk4_step(
                t,
                &x,
                &omnismc::Heading::of(&x),
                &Vector3::from(d.u),
                PERIOD,
                |_, _| Vector3::zeros(),
            );
            worst = worst.max(if k > SAMPLES / 2 {
                d.error[0].abs()
            } else {
                0.0
            });
        }
        // The two glitches were held, and the loop was a closed one that tracks.
        assert_eq!(held, 2, "{name}");
        assert!(worst < 2e-2, "{name}: |e_x| = {worst} m late in the run");
    }
}

#[test]
fn every_preset_equals_the_rust_controller_bit_for_bit_in_float() {
    let robot = omnismc_robot_params_table1();
    let plant = Plant::new(RobotParams::<f64>::table1());
    let circle = Circle::<f64>::paper();
    let period = PERIOD as f32;
    for (name, settings) in SlidingModeSettings::<f32>::presets() {
        let mut rust = SlidingMode::new(RobotParams::<f32>::table1(), settings).unwrap();
        let mut c = zeroed::<OmnismcSlidingModeF32>();
        // SAFETY: valid pointers.
        let built =
            unsafe { omnismc_sliding_mode_f32_init(&mut *c, &robot, &preset(name), null_mut()) };
        assert_eq!(built, OmnismcStatus::Ok, "{name}");
        let mut x = State::from([0.32, 0.0, 0.0, 0.0, 0.0, 0.0]);
        for k in 0..SAMPLES {
            let t = PERIOD * k as f64;
            let m = measured(k, &x).map(|v| v as f32);
            let r64 = reference(&circle, t);
            let f = |a: [f64; 3]| a.map(|v| v as f32);
            let r = OmnismcReferenceF32 {
                position: f(r64.position),
                velocity: f(r64.velocity),
                acceleration: f(r64.acceleration),
            };
            let mut d = zeroed::<OmnismcDiagnosticsF32>();
            // SAFETY: valid pointers.
            unsafe { omnismc_sliding_mode_f32_update(&mut *c, m.as_ptr(), &r, period, &mut *d) };
            let rr = omnismc::Reference {
                position: r.position.into(),
                velocity: r.velocity.into(),
                acceleration: r.acceleration.into(),
            };
            let want = rust.sample(t as f32, &State::from(m), &rr, period);
            assert_eq!(d.u, <[f32; 3]>::from(want.u), "{name} at sample {k}");
            assert_eq!(d.sliding, <[f32; 3]>::from(want.sliding), "{name} at {k}");
            let (mut state, mut len) = ([f32::NAN; OMNISMC_SLIDING_MODE_STATE_LEN], 99);
            // SAFETY: valid pointers.
            unsafe { omnismc_sliding_mode_f32_state(&*c, state.as_mut_ptr(), &mut len) };
            assert_eq!(&state[..len], rust.adaptation(), "{name} at {k}");
            let u = Vector3::from(d.u.map(f64::from));
            x = plant.rk4_step(t, &x, &omnismc::Heading::of(&x), &u, PERIOD, |_, _| {
                Vector3::zeros()
            });
        }
        assert!(x.iter().all(|v| v.is_finite()), "{name}");
    }
}

#[test]
fn the_preset_names_are_the_cores_and_an_unknown_one_is_refused_by_name() {
    let names: Vec<&str> = (0..)
        .map(|i: usize| omnismc_sliding_mode_preset_name(i))
        .take_while(|p| !p.is_null())
        // SAFETY: non-NULL names are static NUL-terminated strings.
        .map(|p| unsafe { CStr::from_ptr(p) }.to_str().unwrap())
        .collect();
    let core: Vec<&str> = SlidingModeSettings::<f64>::presets()
        .iter()
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(names, core);
    let mut s = preset("eso_smc");
    let before = s;
    let mut error = zeroed::<OmnismcParameterError>();
    for bad in ["", "eso", "ESO_SMC", "eso_smc "] {
        let name = CString::new(bad).unwrap();
        // SAFETY: valid pointers.
        let status =
            unsafe { omnismc_sliding_mode_settings_preset(name.as_ptr(), &mut s, &mut *error) };
        assert_eq!(status, OmnismcStatus::InvalidParameter, "{bad:?}");
        // SAFETY: the field is NUL-terminated.
        let field = unsafe { CStr::from_ptr(error.field.as_ptr()) };
        assert_eq!(field.to_str().unwrap(), "name");
        assert_eq!(s, before, "out untouched");
    }
    // SAFETY: NULL pointers, as the API allows.
    unsafe {
        let name = c"eso_smc";
        assert_eq!(
            omnismc_sliding_mode_settings_preset(std::ptr::null(), &mut s, null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_sliding_mode_settings_preset(name.as_ptr(), null_mut(), null_mut()),
            OmnismcStatus::NullPointer
        );
    }
}

#[test]
fn reset_returns_to_a_fresh_controllers_outputs() {
    let robot = omnismc_robot_params_table1();
    let circle = Circle::<f64>::paper();
    for name in [
        "integral_smc",
        "super_twisting",
        "eso_smc",
        "adaptive_gain_smc",
    ] {
        let s = preset(name);
        let (mut used, mut fresh) = (
            zeroed::<OmnismcSlidingMode>(),
            zeroed::<OmnismcSlidingMode>(),
        );
        // SAFETY: valid pointers.
        unsafe {
            assert_eq!(
                omnismc_sliding_mode_init(&mut *used, &robot, &s, null_mut()),
                OmnismcStatus::Ok
            );
            assert_eq!(
                omnismc_sliding_mode_init(&mut *fresh, &robot, &s, null_mut()),
                OmnismcStatus::Ok
            );
        }
        let x = [0.31, 0.01, 0.02, 0.1, -0.1, 0.0];
        let step = |c: &mut OmnismcSlidingMode, k: usize| {
            let mut d = zeroed::<OmnismcDiagnostics>();
            let r = reference(&circle, PERIOD * k as f64);
            // SAFETY: valid pointers.
            unsafe { omnismc_sliding_mode_update(c, x.as_ptr(), &r, PERIOD, &mut *d) };
            d.u
        };
        for k in 0..500 {
            step(&mut used, k);
        }
        let mut state = [0.0; OMNISMC_SLIDING_MODE_STATE_LEN];
        let mut len = 0;
        // SAFETY: valid pointers.
        unsafe { omnismc_sliding_mode_state(&*used, state.as_mut_ptr(), &mut len) };
        assert!(
            len > 0 && state[..len].iter().any(|v| *v != 0.0),
            "{name} keeps a state"
        );
        // SAFETY: valid pointer.
        assert_eq!(
            unsafe { omnismc_sliding_mode_reset(&mut *used) },
            OmnismcStatus::Ok
        );
        for k in 0..50 {
            assert_eq!(
                step(&mut used, k),
                step(&mut fresh, k),
                "{name} after reset, {k}"
            );
        }
    }
}
