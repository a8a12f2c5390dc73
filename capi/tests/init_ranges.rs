//! Every C init refuses an absurd value (NaN, ±inf, 1e300, a subnormal, 0 or a negative where
//! they make no sense, a period or a rate outside its plausible range) with
//! `OMNISMC_STATUS_INVALID_PARAMETER`, naming the field; the same call with a valid value is OK.
//! A hostile pass found `omnismc_encoder_observer_init(&o, 4096, 1e-300, 1000, NULL)` OK, then
//! NaN speeds.

use std::ffi::CStr;
use std::ptr::null_mut;

use omnismc_capi::*;

fn zeroed<T>() -> Box<T> {
    // SAFETY: every storage and settings type here is plain integers and floats, valid as zeros.
    unsafe { Box::new(std::mem::zeroed()) }
}

/// The smallest subnormal double.
const SUBNORMAL: f64 = 5e-324;
/// What no setting takes.
const NOT_FINITE: [f64; 3] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

/// Asserts a refusal naming `field` (and its value), or an OK for `None`.
fn assert_outcome(
    status: OmnismcStatus,
    error: &OmnismcParameterError,
    field: Option<&str>,
    value: f64,
    what: &str,
) {
    let Some(field) = field else {
        assert_eq!(status, OmnismcStatus::Ok, "{what} = {value:e}");
        return;
    };
    assert_eq!(
        status,
        OmnismcStatus::InvalidParameter,
        "{what} = {value:e} was accepted"
    );
    // SAFETY: the init wrote a NUL-terminated name.
    let named = unsafe { CStr::from_ptr(error.field.as_ptr()) };
    assert_eq!(named.to_str().unwrap(), field, "{what} = {value:e}");
    assert!(
        error.value.to_bits() == value.to_bits() || (value.is_nan() && error.value.is_nan()),
        "{what}: reported {} for {value:e}",
        error.value
    );
}

fn observer_init(
    counts: u32,
    period: f64,
    bandwidth: f64,
) -> (OmnismcStatus, OmnismcParameterError) {
    let mut o = zeroed::<OmnismcEncoderObserver>();
    let mut error = *zeroed::<OmnismcParameterError>();
    // SAFETY: valid pointers.
    let status =
        unsafe { omnismc_encoder_observer_init(&mut *o, counts, period, bandwidth, &mut error) };
    (status, error)
}

#[test]
fn the_observer_refuses_a_period_or_bandwidth_outside_its_range() {
    let mut periods = vec![
        1e-300, 1e-200, 1e-8, SUBNORMAL, 0.0, -1e-3, 1001.0, 1e160, 1e300,
    ];
    periods.extend(NOT_FINITE);
    for p in periods {
        let (status, error) = observer_init(4096, p, 1000.0);
        assert_outcome(status, &error, Some("control_period"), p, "period");
    }
    let mut bandwidths = vec![SUBNORMAL, 0.0, -1.0, 9e-4, 1.1e7, 1e160, 1e300];
    bandwidths.extend(NOT_FINITE);
    for b in bandwidths {
        let (status, error) = observer_init(4096, 1e-3, b);
        assert_outcome(status, &error, Some("encoder_bandwidth"), b, "bandwidth");
    }
    let (status, error) = observer_init(0, 1e-3, 1000.0);
    assert_outcome(
        status,
        &error,
        Some("encoder_resolution"),
        0.0,
        "counts_per_rev",
    );
    for (p, b) in [
        (1e-3, 1000.0),
        (1e-7, 1e-3),
        (1e3, 1e7),
        (1e-7, 1e7),
        (1e3, 1e-3),
    ] {
        let (status, error) = observer_init(4096, p, b);
        assert_outcome(status, &error, None, p, "the range's corner");
    }
}

/// At the range's corners the observer's speeds stay finite (outside it they were NaN).
#[test]
fn within_its_range_the_observer_gives_finite_speeds() {
    for counts_per_rev in [1, 4096, u32::MAX] {
        for (p, b) in [(1e-7, 1e-3), (1e-7, 1e7), (1e3, 1e-3), (1e3, 1e7)] {
            let mut o = zeroed::<OmnismcEncoderObserver>();
            // SAFETY: valid pointers.
            unsafe {
                assert_eq!(
                    omnismc_encoder_observer_init(&mut *o, counts_per_rev, p, b, null_mut()),
                    OmnismcStatus::Ok
                );
            }
            let mut w = [0.0; 3];
            for k in 0..1000_i32 {
                // Counters turning at different rates, one of them wrapping.
                let counts = [k, k.wrapping_mul(1_000_003), -7 * k];
                // SAFETY: valid pointers.
                let status = unsafe {
                    omnismc_encoder_observer_update(&mut *o, counts.as_ptr(), w.as_mut_ptr())
                };
                assert_eq!(status, OmnismcStatus::Ok);
                assert!(
                    w.iter().all(|v| v.is_finite()),
                    "{counts_per_rev} counts, period {p:e}, bandwidth {b:e}: {w:?} at sample {k}"
                );
            }
        }
    }
}

/// The robot parameters' names and places.
fn robot_fields(p: &mut OmnismcRobotParams) -> [(&'static str, &mut f64); 7] {
    [
        ("mass", &mut p.mass),
        ("body_inertia", &mut p.body_inertia),
        ("wheel_distance", &mut p.wheel_distance),
        ("drive_gain", &mut p.drive_gain),
        ("wheel_friction", &mut p.wheel_friction),
        ("wheel_inertia", &mut p.wheel_inertia),
        ("wheel_radius", &mut p.wheel_radius),
    ]
}

/// Every controller init, in double and float, of a robot, surface and ASMC-RBF settings.
fn controller_inits(
    robot: &OmnismcRobotParams,
    surface: &OmnismcSurface,
    settings: &OmnismcAsmcRbfSettings,
    input_limit: f64,
) -> Vec<(&'static str, OmnismcStatus, OmnismcParameterError)> {
    let mut out = Vec::new();
    // SAFETY: valid pointers throughout.
    unsafe {
        let mut e = *zeroed::<OmnismcParameterError>();
        let status = omnismc_smc_init(&mut *zeroed(), robot, surface, 0, input_limit, &mut e);
        out.push(("smc", status, e));
        let mut e = *zeroed::<OmnismcParameterError>();
        let status = omnismc_smc_f32_init(&mut *zeroed(), robot, surface, 0, input_limit, &mut e);
        out.push(("smc_f32", status, e));
        let mut e = *zeroed::<OmnismcParameterError>();
        let status = omnismc_asmc_rbf_init(&mut *zeroed(), robot, surface, settings, &mut e);
        out.push(("asmc_rbf", status, e));
        let mut e = *zeroed::<OmnismcParameterError>();
        let status = omnismc_asmc_rbf_f32_init(&mut *zeroed(), robot, surface, settings, &mut e);
        out.push(("asmc_rbf_f32", status, e));
    }
    out
}

#[test]
fn the_plant_and_the_controllers_refuse_absurd_robot_parameters() {
    for i in 0..7 {
        let mut bad = vec![SUBNORMAL, -SUBNORMAL, -1.0];
        bad.extend(NOT_FINITE);
        let mut p = omnismc_robot_params_table1();
        let (field, _) = &robot_fields(&mut p)[i];
        if !matches!(*field, "wheel_friction" | "wheel_inertia") {
            bad.push(0.0);
        }
        for v in bad {
            let mut p = omnismc_robot_params_table1();
            let (field, place) = robot_fields(&mut p).into_iter().nth(i).unwrap();
            *place = v;
            let mut error = *zeroed::<OmnismcParameterError>();
            // SAFETY: valid pointers.
            let status = unsafe { omnismc_plant_init(&mut *zeroed(), &p, &mut error) };
            assert_outcome(status, &error, Some(field), v, "plant");
            let (surface, settings) = (omnismc_surface_paper(), omnismc_asmc_rbf_settings_paper());
            for (init, status, error) in controller_inits(&p, &surface, &settings, 0.0) {
                assert_outcome(status, &error, Some(field), v, init);
            }
        }
    }
    let mut error = *zeroed::<OmnismcParameterError>();
    // SAFETY: valid pointers.
    let status =
        unsafe { omnismc_plant_init(&mut *zeroed(), &omnismc_robot_params_table1(), &mut error) };
    assert_outcome(status, &error, None, 0.0, "table 1");
}

/// The surface's settings: Λ and η per axis, the switching width under saturation and tanh.
#[test]
fn the_controllers_refuse_a_gain_or_width_outside_its_range() {
    let robot = omnismc_robot_params_table1();
    let settings = omnismc_asmc_rbf_settings_paper();
    let absurd = [
        SUBNORMAL,
        0.0,
        -1.0,
        1e160,
        1e300,
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
    ];
    let lambdas = [&absurd[..], &[9e-4, 1.1e7]].concat();
    let etas_and_widths = [&absurd[..], &[9e-10, 1.1e6]].concat();
    for axis in 0..3 {
        for (field, values) in [("lambda", &lambdas), ("eta", &etas_and_widths)] {
            for &v in values {
                let mut surface = omnismc_surface_paper();
                match field {
                    "lambda" => surface.lambda[axis] = v,
                    _ => surface.eta[axis] = v,
                }
                let name = format!("{field}[{axis}]");
                for (init, status, error) in controller_inits(&robot, &surface, &settings, 0.0) {
                    assert_outcome(status, &error, Some(&name), v, init);
                }
            }
        }
    }
    for switching in [OMNISMC_SWITCHING_SATURATION, OMNISMC_SWITCHING_TANH] {
        for &v in &etas_and_widths {
            let mut surface = omnismc_surface_paper();
            surface.switching = switching;
            surface.width = v;
            for (init, status, error) in controller_inits(&robot, &surface, &settings, 0.0) {
                assert_outcome(status, &error, Some("width"), v, init);
            }
        }
    }
    // The ranges' ends, and a width under sign switching (unused), are accepted.
    for (lambda, eta, width, switching) in [
        (1e-3, 1e-9, 1e-9, OMNISMC_SWITCHING_TANH),
        (1e7, 1e6, 1e6, OMNISMC_SWITCHING_SATURATION),
        (25.0, 20.0, 1e30, OMNISMC_SWITCHING_SIGN),
    ] {
        let surface = OmnismcSurface {
            lambda: [lambda; 3],
            eta: [eta; 3],
            switching,
            width,
        };
        for (init, status, error) in controller_inits(&robot, &surface, &settings, 0.0) {
            assert_outcome(status, &error, None, lambda, init);
        }
    }
}

/// The ASMC-RBF's settings: the neurons' widths by range, every other one not subnormal (nor
/// NaN or infinite); the SMC's input limit the same.
#[test]
fn the_asmc_rbf_refuses_absurd_settings_naming_them() {
    let robot = omnismc_robot_params_table1();
    let surface = omnismc_surface_paper();
    type Set = fn(&mut OmnismcAsmcRbfSettings, f64);
    let fields: [(&str, Set); 12] = [
        ("learning_rate[1]", |s, v| s.learning_rate[1] = v),
        ("momentum", |s, v| s.momentum = v),
        ("centers[2][3]", |s, v| s.centers[2][3] = v),
        ("widths[4]", |s, v| s.widths[4] = v),
        ("initial_weights[1][2]", |s, v| s.initial_weights[1][2] = v),
        ("input_scale[2][0]", |s, v| s.input_scale[2][0] = v),
        ("leakage", |s, v| s.leakage = v),
        ("weight_bound", |s, v| s.weight_bound = v),
        ("adaptation_band", |s, v| s.adaptation_band = v),
        ("e_modification", |s, v| s.e_modification = v),
        ("estimate_range", |s, v| s.estimate_range = v),
        ("input_limit", |s, v| s.input_limit = v),
    ];
    for (field, set) in fields {
        let mut bad = vec![SUBNORMAL, -SUBNORMAL];
        bad.extend(NOT_FINITE);
        if field.starts_with("widths") {
            bad.extend([0.0, -1.0, 9e-10, 1.1e6, 1e160, 1e300]);
        }
        for v in bad {
            let mut settings = omnismc_asmc_rbf_settings_paper();
            set(&mut settings, v);
            for (init, status, error) in controller_inits(&robot, &surface, &settings, 0.0) {
                if init.starts_with("asmc") {
                    assert_outcome(status, &error, Some(field), v, init);
                }
            }
        }
    }
    let mut bad = vec![SUBNORMAL, -SUBNORMAL, -1.0];
    bad.extend(NOT_FINITE);
    let settings = omnismc_asmc_rbf_settings_paper();
    for v in bad {
        for (init, status, error) in controller_inits(&robot, &surface, &settings, v) {
            if init.starts_with("smc") {
                assert_outcome(status, &error, Some("input_limit"), v, init);
            }
        }
    }
    let mut settings = omnismc_asmc_rbf_settings_paper();
    settings.widths = [1e-9, 1e6, 1.0, 0.5, 2.0];
    for (init, status, error) in controller_inits(&robot, &surface, &settings, 10.0) {
        assert_outcome(status, &error, None, 0.0, init);
    }
}
