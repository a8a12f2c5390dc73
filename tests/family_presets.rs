//! Each preset of the family on the paper's run: ≤ 1e-4 m steady state on the nominal circle,
//! finite (and tracking) on a plant 30 % heavier (mass and body inertia × 1.3).

use omnismc::{
    Circle, ClosedLoop, Metrics, MetricsRecorder, MetricsSettings, Plant, RobotParams, SimConfig,
    SlidingMode, SlidingModeSettings, State, Trajectory,
};

fn paper_run(settings: SlidingModeSettings<f64>, plant: RobotParams<f64>) -> Metrics {
    let dt = 1e-4;
    let config = SimConfig::new(dt, 5.0, dt).unwrap();
    let mut metrics = MetricsRecorder::new(MetricsSettings::default(), dt).unwrap();
    let p = Circle::<f64>::paper().sample(0.0).position;
    let start = State::from([p[0], p[1], p[2], 0.0, 0.0, 0.0]);
    let controller = SlidingMode::new(RobotParams::table1(), settings).unwrap();
    ClosedLoop::new(Plant::new(plant), controller, Circle::paper())
        .run(&start, &config, &mut metrics)
        .unwrap();
    metrics.metrics()
}

#[test]
fn every_preset_is_valid_and_its_constructor_is_it() {
    use omnismc::Controller;
    let built = [
        SlidingMode::<f64>::super_twisting(),
        SlidingMode::integral_smc(),
        SlidingMode::terminal_smc(),
        SlidingMode::nonsingular_terminal_smc(),
        SlidingMode::fast_terminal_smc(),
        SlidingMode::exponential_reaching_smc(),
        SlidingMode::power_rate_smc(),
        SlidingMode::eso_smc(),
        SlidingMode::adaptive_gain_smc(),
    ];
    for ((name, settings), c) in SlidingModeSettings::<f64>::presets().into_iter().zip(built) {
        settings.validate().unwrap();
        assert_eq!(c.settings(), &settings, "{name}");
        assert_eq!(
            c.adaptation(),
            SlidingMode::new(RobotParams::table1(), settings)
                .unwrap()
                .adaptation(),
            "{name}"
        );
    }
}

#[test]
fn every_preset_tracks_the_nominal_circle() {
    for (name, settings) in SlidingModeSettings::presets() {
        let m = paper_run(settings, RobotParams::table1());
        assert!(
            m.steady_state_error <= 1e-4 && m.steady_state_yaw_error <= 1e-4,
            "{name}: steady state {} m, yaw {} rad",
            m.steady_state_error,
            m.steady_state_yaw_error
        );
        assert!(
            m.settling_time <= 0.4,
            "{name}: settling {} s",
            m.settling_time
        );
    }
}

#[test]
fn every_preset_stays_finite_on_a_heavier_plant() {
    let heavier = RobotParams::table1().scaled(1.3, 1.0, 1.3).unwrap();
    for (name, settings) in SlidingModeSettings::presets() {
        let m = paper_run(settings, heavier);
        assert!(
            m.max_control.is_finite(),
            "{name}: peak input {}",
            m.max_control
        );
        assert!(
            m.steady_state_error <= 1e-3,
            "{name}: steady state {} m on the heavier plant",
            m.steady_state_error
        );
    }
}
