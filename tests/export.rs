//! The controllers `omnismc export rust` wrote (`examples/nostd/src/settings*.rs`, kept current
//! with their scenario files by `tests/python/test_export.py`) reproduce their scenarios' runs
//! bit for bit in `f64`: every exported value is the scenario's own.

#[rustfmt::skip]
#[path = "../examples/nostd/src/settings.rs"]
mod settings;
#[rustfmt::skip]
#[path = "../examples/nostd/src/settings_smc.rs"]
mod settings_smc;
#[rustfmt::skip]
#[path = "../examples/nostd/src/settings_family.rs"]
mod settings_family;

use omnismc::scenario::{AnyController, Scenario};
use omnismc::{
    lit, ClosedLoop, Controller, MetricsRecorder, MetricsSettings, Plant, RobotParams, SimConfig,
    State, Trajectory,
};

fn plant(p: &[f64; 7]) -> Plant<f64> {
    let [m, iv, l, k, c, iw, r] = *p;
    Plant::new(
        RobotParams::new(lit(m), lit(iv), lit(l), lit(k), lit(c), lit(iw), lit(r)).expect("valid"),
    )
}

/// The exported controller's run: its steady-state error and that of its scenario.
#[allow(clippy::too_many_arguments)]
fn both<C: Controller<f64>, R: Trajectory<f64>>(
    file: &str,
    controller: C,
    reference: R,
    robot: &[f64; 7],
    start: &[f64; 6],
    (dt, t_end, period, from): (f64, f64, f64, f64),
    limits: (Option<f64>, Option<f64>),
) -> (f64, f64) {
    let expected = Scenario::from_toml(file)
        .expect("valid")
        .run(false)
        .expect("runs")
        .metrics
        .steady_state_error;
    let config = SimConfig::new(dt, t_end, period)
        .and_then(|c| c.with_actuator_limits(limits.0, limits.1))
        .expect("valid");
    let settings = MetricsSettings {
        steady_state_from: from,
        ..MetricsSettings::default()
    };
    let mut metrics = MetricsRecorder::new(settings, dt).expect("valid");
    ClosedLoop::new(plant(robot), controller, reference)
        .run(&State::from(*start), &config, &mut metrics)
        .expect("runs");
    (metrics.metrics().steady_state_error, expected)
}

#[test]
fn the_exported_asmc_rbf_is_its_scenarios_controller() {
    use settings::sim;
    let (got, expected) = both(
        include_str!("../examples/scenarios/firmware_export.toml"),
        settings::controller::<f64>().expect("valid"),
        settings::reference::<f64>().expect("valid"),
        &sim::PLANT,
        &sim::INITIAL_STATE,
        (
            sim::DT,
            sim::T_END,
            settings::CONTROL_PERIOD,
            sim::STEADY_STATE_FROM,
        ),
        (settings::INPUT_LIMIT, settings::RATE_LIMIT),
    );
    const { assert!(sim::REPRODUCIBLE) };
    assert_eq!(got.to_bits(), expected.to_bits(), "{got} vs {expected}");
}

#[test]
fn the_exported_smc_is_its_scenarios_controller() {
    use settings_smc::sim;
    let (got, expected) = both(
        include_str!("../examples/scenarios/firmware_export_smc.toml"),
        settings_smc::controller::<f64>().expect("valid"),
        settings_smc::reference::<f64>().expect("valid"),
        &sim::PLANT,
        &sim::INITIAL_STATE,
        (
            sim::DT,
            sim::T_END,
            settings_smc::CONTROL_PERIOD,
            sim::STEADY_STATE_FROM,
        ),
        (settings_smc::INPUT_LIMIT, settings_smc::RATE_LIMIT),
    );
    assert_eq!(got.to_bits(), expected.to_bits(), "{got} vs {expected}");
}

#[test]
fn the_exported_family_composition_is_its_scenarios_controller() {
    use settings_family::sim;
    let file = include_str!("../examples/scenarios/firmware_export_family.toml");
    // Every part and value, exactly: the scenario's controller's settings.
    let valid = Scenario::from_toml(file).expect("valid");
    let AnyController::SlidingMode(c) = valid.controller() else {
        panic!("the scenario's controller is the family's");
    };
    assert_eq!(*c.settings(), settings_family::settings::<f64>());
    assert_eq!(c, settings_family::controller::<f64>().expect("valid"));
    let (got, expected) = both(
        file,
        settings_family::controller::<f64>().expect("valid"),
        settings_family::reference::<f64>().expect("valid"),
        &sim::PLANT,
        &sim::INITIAL_STATE,
        (
            sim::DT,
            sim::T_END,
            settings_family::CONTROL_PERIOD,
            sim::STEADY_STATE_FROM,
        ),
        (settings_family::INPUT_LIMIT, settings_family::RATE_LIMIT),
    );
    const { assert!(sim::REPRODUCIBLE) };
    assert_eq!(got.to_bits(), expected.to_bits(), "{got} vs {expected}");
    // In f32, each value rounded to nearest: the core's cast of the scenario's.
    assert_eq!(
        settings_family::settings::<f32>(),
        c.settings().cast::<f32>()
    );
}

#[test]
fn the_exported_settings_build_in_f32() {
    assert!(settings::controller::<f32>().is_ok() && settings_smc::controller::<f32>().is_ok());
    assert!(settings_family::controller::<f32>().is_ok());
    let f32_model = settings::model::<f32>().expect("valid");
    assert_eq!(f32_model.mass(), settings::MODEL[0] as f32);
}
