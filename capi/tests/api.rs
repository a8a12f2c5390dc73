//! The C API called as C would call it: pointers checked, storage tagged, settings validated with
//! the field named, outputs equal to the Rust controllers'.

use std::ffi::CStr;
use std::ptr::{null, null_mut};

use omnismc::{AsmcRbf, Circle, Controller, ModelCompensation, Smc, State, Trajectory};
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

#[test]
fn controllers_match_the_rust_ones_sample_by_sample() {
    let robot = omnismc_robot_params_table1();
    let surface = omnismc_surface_paper();
    let settings = omnismc_asmc_rbf_settings_paper();
    let mut asmc = zeroed::<OmnismcAsmcRbf>();
    let mut smc = zeroed::<OmnismcSmc>();
    // SAFETY: valid pointers throughout.
    unsafe {
        assert_eq!(
            omnismc_asmc_rbf_init(&mut *asmc, &robot, &surface, &settings, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_smc_init(
                &mut *smc,
                &robot,
                &surface,
                OMNISMC_COMPENSATION_NOMINAL,
                0.0,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
    }
    let mut rust_asmc = AsmcRbf::<f64>::paper().unwrap();
    let mut rust_smc = Smc::<f64>::paper(ModelCompensation::Nominal);
    let circle = Circle::<f64>::paper();
    for k in 0..200 {
        let t = 1e-3 * f64::from(k);
        let r = circle.sample(t);
        let x = [
            r.position.x + 1e-3,
            r.position.y,
            r.position.z,
            0.1,
            r.velocity.y,
            -0.5,
        ];
        let mut d = zeroed::<OmnismcDiagnostics>();
        // SAFETY: valid pointers.
        unsafe { omnismc_asmc_rbf_update(&mut *asmc, x.as_ptr(), &reference(t), 1e-3, &mut *d) };
        assert_eq!(
            d.u,
            <[f64; 3]>::from(rust_asmc.sample(t, &State::from(x), &r, 1e-3).u)
        );
        // SAFETY: valid pointers.
        unsafe { omnismc_smc_update(&mut *smc, x.as_ptr(), &reference(t), 1e-3, &mut *d) };
        assert_eq!(
            d.u,
            <[f64; 3]>::from(rust_smc.sample(t, &State::from(x), &r, 1e-3).u)
        );
    }
    let mut w = [0.0; 15];
    // SAFETY: valid pointers.
    unsafe { omnismc_asmc_rbf_weights(&*asmc, w.as_mut_ptr()) };
    assert_eq!(&w[..], rust_asmc.adaptation());
}

#[test]
fn null_pointers_uninitialised_storage_and_bad_settings_are_refused() {
    let robot = omnismc_robot_params_table1();
    let surface = omnismc_surface_paper();
    let mut asmc = zeroed::<OmnismcAsmcRbf>();
    let mut d = zeroed::<OmnismcDiagnostics>();
    let x = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let r = reference(0.0);
    // SAFETY: NULL or valid pointers, as the API allows.
    unsafe {
        assert_eq!(
            omnismc_asmc_rbf_update(&mut *asmc, x.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_asmc_rbf_update(null_mut(), x.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_asmc_rbf_update(&mut *asmc, null(), &r, 1e-4, &mut *d),
            OmnismcStatus::NullPointer
        );
        assert_eq!(
            omnismc_asmc_rbf_reset(&mut *asmc),
            OmnismcStatus::NotInitialised
        );
        assert_eq!(
            omnismc_asmc_rbf_init(&mut *asmc, null(), &surface, null(), null_mut()),
            OmnismcStatus::NullPointer
        );
        // An SMC's storage is not an ASMC-RBF's: the types cannot be confused (distinct tags).
        let mut plant = zeroed::<OmnismcPlant>();
        assert_eq!(
            omnismc_plant_init(&mut *plant, &robot, null_mut()),
            OmnismcStatus::Ok
        );
        let mut out = [0.0; 6];
        assert_eq!(
            omnismc_plant_rk4_step(
                &*plant,
                x.as_ptr(),
                [1.0, 2.0, 3.0].as_ptr(),
                null(),
                1e-4,
                out.as_mut_ptr()
            ),
            OmnismcStatus::Ok
        );
        assert!(out != x && out.iter().all(|v| v.is_finite()));
        let mut error = zeroed::<OmnismcParameterError>();
        let mut bad = omnismc_asmc_rbf_settings_paper();
        bad.widths[2] = 0.0;
        assert_eq!(
            omnismc_asmc_rbf_init(&mut *asmc, &robot, &surface, &bad, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "widths[2]"
        );
        let mut bad_robot = robot;
        bad_robot.wheel_radius = -1.0;
        assert_eq!(
            omnismc_plant_init(&mut *plant, &bad_robot, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "wheel_radius"
        );
        let mut bad_surface = surface;
        bad_surface.switching = 7;
        let mut smc = zeroed::<OmnismcSmc>();
        assert_eq!(
            omnismc_smc_init(&mut *smc, &robot, &bad_surface, 0, 0.0, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            omnismc_smc_init(&mut *smc, &robot, &surface, 9, 0.0, &mut *error),
            OmnismcStatus::InvalidParameter
        );
        assert_eq!(
            CStr::from_ptr(error.field.as_ptr()).to_str().unwrap(),
            "compensation"
        );
        assert_eq!(
            CStr::from_ptr(omnismc_status_message(4)).to_str().unwrap(),
            "sample refused (a value given or computed is not finite): the last output is held"
        );
    }
}

#[test]
fn a_nan_measurement_holds_and_the_limit_clips() {
    let robot = omnismc_robot_params_table1();
    let surface = omnismc_surface_paper();
    let mut smc = zeroed::<OmnismcSmc>();
    let mut d = zeroed::<OmnismcDiagnostics>();
    let r = reference(0.0);
    let far = [1.0, -1.0, 0.5, 0.0, 0.0, 0.0];
    // SAFETY: valid pointers.
    unsafe {
        assert_eq!(
            omnismc_smc_init(
                &mut *smc,
                &robot,
                &surface,
                OMNISMC_COMPENSATION_NOMINAL,
                40.0,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_smc_update(&mut *smc, far.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::Ok
        );
        assert!(d.u.iter().all(|u| u.abs() <= 40.0) && d.u.iter().any(|u| u.abs() == 40.0));
        let before = d.u;
        let lost = [f64::NAN; 6];
        assert_eq!(
            omnismc_smc_update(&mut *smc, lost.as_ptr(), &r, 1e-4, &mut *d),
            OmnismcStatus::HeldLast
        );
        assert_eq!(d.u, before);
        assert_eq!(d.status, OmnismcStatus::HeldLast);
    }
}

#[test]
fn float_controllers_match_the_rust_f32_ones() {
    let robot = omnismc_robot_params_table1();
    let surface = omnismc_surface_paper();
    let settings = omnismc_asmc_rbf_settings_paper();
    let mut asmc = zeroed::<OmnismcAsmcRbfF32>();
    let mut smc = zeroed::<OmnismcSmcF32>();
    // SAFETY: valid pointers throughout.
    unsafe {
        assert_eq!(
            omnismc_asmc_rbf_f32_init(&mut *asmc, &robot, &surface, &settings, null_mut()),
            OmnismcStatus::Ok
        );
        assert_eq!(
            omnismc_smc_f32_init(
                &mut *smc,
                &robot,
                &surface,
                OMNISMC_COMPENSATION_NOMINAL,
                0.0,
                null_mut()
            ),
            OmnismcStatus::Ok
        );
    }
    let mut rust_asmc = AsmcRbf::<f32>::paper().unwrap();
    let mut rust_smc = Smc::<f32>::paper(ModelCompensation::Nominal);
    let circle = Circle::<f32>::paper();
    for k in 0..200u16 {
        let (phase, heading) = (0.0063 * f32::from(k), -0.00063 * f32::from(k));
        let mut r = OmnismcReferenceF32::default();
        // SAFETY: valid output.
        unsafe { omnismc_circle_sample_at_f32(omnismc_circle_paper(), phase, heading, &mut r) };
        let rr = circle.sample_at(phase, heading);
        assert_eq!(r.position, <[f32; 3]>::from(rr.position));
        let x = [
            rr.position.x + 1e-3,
            rr.position.y,
            rr.position.z,
            0.1,
            rr.velocity.y,
            -0.5,
        ];
        let mut d = zeroed::<OmnismcDiagnosticsF32>();
        // SAFETY: valid pointers.
        unsafe { omnismc_asmc_rbf_f32_update(&mut *asmc, x.as_ptr(), &r, 1e-3, &mut *d) };
        assert_eq!(
            d.u,
            <[f32; 3]>::from(rust_asmc.sample(0.0, &State::from(x), &rr, 1e-3).u)
        );
        // SAFETY: valid pointers.
        unsafe { omnismc_smc_f32_update(&mut *smc, x.as_ptr(), &r, 1e-3, &mut *d) };
        assert_eq!(
            d.u,
            <[f32; 3]>::from(rust_smc.sample(0.0, &State::from(x), &rr, 1e-3).u)
        );
    }
    let mut w = [0.0f32; 15];
    // SAFETY: valid pointers; a double controller's storage is not a float one's.
    unsafe {
        assert_eq!(
            omnismc_asmc_rbf_f32_weights(&*asmc, w.as_mut_ptr()),
            OmnismcStatus::Ok
        );
        assert_eq!(omnismc_asmc_rbf_f32_reset(&mut *asmc), OmnismcStatus::Ok);
        assert_eq!(omnismc_smc_f32_reset(&mut *smc), OmnismcStatus::Ok);
    }
    assert_eq!(&w[..], rust_asmc.adaptation());
}
