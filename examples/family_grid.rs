//! How the sliding-mode family's presets were chosen (src/controller/family/presets.rs): each
//! preset, and a short grid around it, run with `sim::ClosedLoop` on the paper's circle (dt =
//! 1e-4 s, the controller every step, 5 s, from rest on the start pose) on the nominal Table 1
//! plant and on one 30 % heavier (mass and body inertia × 1.3, `RobotParams::scaled(1.3, 1.0, 1.3)`). Prints the steady-state error (m), settling time (s)
//! and the peak input of both runs. The grid scales each preset's gains (the reaching law's, the
//! surface's nonlinear or integral gain, the ESO's bandwidth, the adaptive gain's rates) by ¼, ½, 2
//! and 4.
//!
//! `cargo run --release --example family_grid` (the presets only), or with an argument naming a
//! preset, its grid (`cargo run --release --example family_grid -- super_twisting`).

use omnismc::{
    Circle, ClosedLoop, Estimator, Metrics, MetricsRecorder, MetricsSettings, Plant, Reaching,
    RobotParams, SimConfig, SlidingMode, SlidingModeSettings, State, Surface, Trajectory,
};

fn run(settings: SlidingModeSettings<f64>, heavier: f64) -> Option<Metrics> {
    let dt = 1e-4;
    let config = SimConfig::new(dt, 5.0, dt).ok()?;
    let mut metrics = MetricsRecorder::new(MetricsSettings::default(), dt).ok()?;
    let params = RobotParams::table1().scaled(heavier, 1.0, heavier).ok()?;
    let plant = Plant::new(params);
    let c = SlidingMode::new(RobotParams::table1(), settings).ok()?;
    let p = Circle::<f64>::paper().sample(0.0).position;
    let start = State::from([p[0], p[1], p[2], 0.0, 0.0, 0.0]);
    ClosedLoop::new(plant, c, Circle::paper())
        .run(&start, &config, &mut metrics)
        .ok()?;
    Some(metrics.metrics())
}

fn report(name: &str, s: SlidingModeSettings<f64>) {
    let show = |m: Option<Metrics>| match m {
        Some(m) => format!(
            "ss {:.3e} m, settle {:.3} s, |u| max {:.1}",
            m.steady_state_error, m.settling_time, m.max_control
        ),
        None => "diverged".into(),
    };
    println!(
        "{name:<26} nominal: {} | heavier: {}",
        show(run(s, 1.0)),
        show(run(s, 1.3))
    );
}

fn main() {
    let which = std::env::args().nth(1);
    for (name, preset) in SlidingModeSettings::<f64>::presets() {
        if which.as_deref().is_some_and(|w| w != name) {
            continue;
        }
        report(name, preset);
        if which.is_none() {
            continue;
        }
        for f in [0.25_f64, 0.5, 2.0, 4.0] {
            let mut s = preset;
            match &mut s.reaching {
                Reaching::SuperTwisting { k1, k2, .. } => {
                    *k1 *= f.sqrt();
                    *k2 *= f;
                }
                Reaching::PowerRate { k, .. } => *k *= f,
                Reaching::Constant { eta, .. } | Reaching::Exponential { eta, .. } => *eta *= f,
            }
            match &mut s.surface {
                Surface::Integral { k_i, .. } => *k_i *= f,
                Surface::FastTerminal { beta, .. } | Surface::Terminal { beta, .. } => *beta *= f,
                Surface::NonsingularTerminal { beta, .. } => *beta *= f,
                Surface::Linear { .. } => {}
            }
            match &mut s.estimator {
                Estimator::Eso { bandwidth } => *bandwidth *= f,
                Estimator::AdaptiveGain { gamma, decay, .. } => {
                    *gamma *= f;
                    *decay *= f;
                }
                Estimator::None | Estimator::Nominal => {}
            }
            report(&format!("  gains x {f}"), s);
        }
    }
}
