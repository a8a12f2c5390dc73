//! The firmware kit through the C API: the encoder observer, the encoder counter, the plant's
//! wheel kinematics and wrapped angles, equal to the Rust ones, with pointers and settings checked.

use std::ffi::CStr;
use std::ptr::{null, null_mut};

use omnismc::nalgebra::Vector3;
use omnismc::{encoder_count, wrap_angle, EncoderObserver, Plant, RobotParams, State};
use omnismc_capi::*;

fn zeroed<T>() -> Box<T> {
    // SAFETY: every storage and settings type here is plain integers and floats, valid as zeros.
    unsafe { Box::new(std::mem::zeroed()) }
}

#[test]
fn the_observer_matches_the_rust_one_sample_by_sample() {
    let mut obs = zeroed::<OmnismcEncoderObserver>();
    let mut rust = EncoderObserver::<f64>::new(4096, 1e-3, 1000.0).expect("valid");
    // SAFETY: valid pointers throughout.
    unsafe {
        assert_eq!(
            omnismc_encoder_observer_init(&mut *obs, 4096, 1e-3, 1000.0, null_mut()),
            OmnismcStatus::Ok
        );
        for k in 0..2000 {
            let t = 1e-3 * f64::from(k);
            let angles = [3.0 * t + t * t, -2.0 * t, (5.0 * t).sin()];
            let mut counts = [0i32; 3];
            for (c, a) in counts.iter_mut().zip(angles) {
                assert_eq!(omnismc_encoder_count(a, 4096, c), OmnismcStatus::Ok);
                assert_eq!(*c, encoder_count(a, 4096));
            }
            let mut w = [0.0; 3];
            assert_eq!(
                omnismc_encoder_observer_update(&mut *obs, counts.as_ptr(), w.as_mut_ptr()),
                OmnismcStatus::Ok
            );
            let expected: [f64; 3] = rust.update(counts).into();
            assert_eq!(
                w.map(f64::to_bits),
                expected.map(f64::to_bits),
                "sample {k}"
            );
        }
    }
}

#[test]
fn the_observer_refuses_bad_settings_naming_them() {
    let mut obs = zeroed::<OmnismcEncoderObserver>();
    let mut error = OmnismcParameterError {
        field: [0; 48],
        value: 0.0,
    };
    for (n, period, bandwidth, field) in [
        (0, 1e-3, 1000.0, "encoder_resolution"),
        (4096, -1e-3, 1000.0, "control_period"),
        (4096, 1e-3, f64::NAN, "encoder_bandwidth"),
    ] {
        // SAFETY: valid pointers.
        let status =
            unsafe { omnismc_encoder_observer_init(&mut *obs, n, period, bandwidth, &mut error) };
        assert_eq!(status, OmnismcStatus::InvalidParameter);
        // SAFETY: the field is NUL-terminated.
        let name = unsafe { CStr::from_ptr(error.field.as_ptr()) };
        assert_eq!(name.to_str(), Ok(field));
    }
    let (mut w, counts) = ([0.0; 3], [0i32; 3]);
    // SAFETY: valid or NULL pointers, as each case says.
    unsafe {
        // Never initialised (every init above failed).
        assert_eq!(
            omnismc_encoder_observer_update(&mut *obs, counts.as_ptr(), w.as_mut_ptr()),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_encoder_observer_update(null_mut(), counts.as_ptr(), w.as_mut_ptr()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_encoder_observer_init(null_mut(), 1, 1.0, 1.0, null_mut()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_encoder_observer_init(&mut *obs, 16, 1e-3, 500.0, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_encoder_observer_update(&mut *obs, null(), w.as_mut_ptr()),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_encoder_observer_update(&mut *obs, counts.as_ptr(), null_mut()),
            OmnismcStatus::NullPointer
        );
        let mut c = 7;
        assert_eq!(
            omnismc_encoder_count(f64::INFINITY, 16, &mut c),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            omnismc_encoder_count(1.0, 0, &mut c),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(c, 7);
        assert_eq!(
            omnismc_encoder_count(1.0, 16, null_mut()),
            OmnismcStatus::NullPointer
        );
    }
}

#[test]
fn wheel_kinematics_match_the_plant() {
    let params = RobotParams::new(12.0, 0.9, 0.2, 0.5, 0.3, 0.015, 0.03).expect("valid");
    let rust = Plant::new(params);
    let c = OmnismcRobotParams {
        mass: 12.0,
        body_inertia: 0.9,
        wheel_distance: 0.2,
        drive_gain: 0.5,
        wheel_friction: 0.3,
        wheel_inertia: 0.015,
        wheel_radius: 0.03,
    };
    let mut plant = zeroed::<OmnismcPlant>();
    let x = [0.3, -0.1, 2.5, 0.4, -0.7, 1.3];
    let (mut w, mut v) = ([0.0; 3], [0.0; 3]);
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_plant_wheel_speeds(&*plant, x.as_ptr(), w.as_mut_ptr()),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_plant_init(&mut *plant, &c, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_plant_wheel_speeds(&*plant, x.as_ptr(), w.as_mut_ptr()),
            OmnismcStatus::Ok
        );
        let expected: [f64; 3] = rust.wheel_speeds(&State::from(x)).into();
        assert_eq!(w.map(f64::to_bits), expected.map(f64::to_bits));
        assert_eq!(
            omnismc_plant_velocity_from_wheel_speeds(&*plant, x[2], w.as_ptr(), v.as_mut_ptr()),
            OmnismcStatus::Ok
        );
        let back: [f64; 3] = rust
            .velocity_from_wheel_speeds(x[2], &Vector3::from(w))
            .into();
        assert_eq!(v.map(f64::to_bits), back.map(f64::to_bits));
        for (a, b) in v.iter().zip(&x[3..]) {
            assert!((a - b).abs() < 1e-14);
        }
        let bad = [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(
            omnismc_plant_wheel_speeds(&*plant, bad.as_ptr(), w.as_mut_ptr()),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            omnismc_plant_velocity_from_wheel_speeds(&*plant, f64::NAN, w.as_ptr(), v.as_mut_ptr()),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            omnismc_plant_wheel_speeds(&*plant, x.as_ptr(), null_mut()),
            OmnismcStatus::NullPointer
        );
    }
    for a in [0.0, 3.2, -3.2, 1e6, -7.0 * std::f64::consts::PI] {
        assert_eq!(omnismc_wrap_angle(a).to_bits(), wrap_angle(a).to_bits());
    }
    assert!(omnismc_wrap_angle(f64::NAN).is_nan());
}

/// Found by a hostile pass: wheel speeds of ±1e308 gave OK with a NaN velocity, and an angle of
/// 1e17 rad a counter of -1 with OK.
#[test]
fn kinematics_that_overflow_and_counts_a_double_cannot_hold_are_refused() {
    let c = omnismc_robot_params_table1();
    let mut plant = zeroed::<OmnismcPlant>();
    let mut v = [7.0; 3];
    let mut count = 5_i32;
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_plant_init(&mut *plant, &c, null_mut()),
            OmnismcStatus::Ok
        );
        for w in [[1e308, 1e308, -1e308], [f64::MAX, 0.0, 0.0]] {
            assert_eq!(
                omnismc_plant_velocity_from_wheel_speeds(&*plant, 0.3, w.as_ptr(), v.as_mut_ptr()),
                OmnismcStatus::InvalidParameter
            );
            assert_eq!(v, [7.0; 3], "out untouched");
        }
        let x = [0.0, 0.0, 0.0, 1e308, -1e308, 1e308];
        assert_eq!(
            omnismc_plant_wheel_speeds(&*plant, x.as_ptr(), v.as_mut_ptr()),
            OmnismcStatus::InvalidParameter
        );
        for angle in [1e17, -1e20, 1e300] {
            assert_eq!(
                omnismc_encoder_count(angle, 1024, &mut count),
                OmnismcStatus::InvalidParameter
            );
            assert_eq!(count, 5);
        }
        // The largest angles a double counts exactly still count as the Rust function does.
        assert_eq!(
            omnismc_encoder_count(1e12, 1024, &mut count),
            OmnismcStatus::Ok
        );
        assert_eq!(count, encoder_count(1e12, 1024));
    }
}
