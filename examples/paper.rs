//! The paper's scenario for each controller, printed as a table: `cargo run --release --example paper`.

use omnismc::{
    AsmcRbf, Circle, ClosedLoop, Controller, MetricsRecorder, MetricsSettings, ModelCompensation,
    Plant, RobotParams, SimConfig, Smc, State, Trajectory,
};

fn run<C: Controller<f64>>(name: &str, controller: C) -> Result<(), omnismc::Error> {
    let reference = Circle::paper();
    let p0 = reference.sample(0.0).position;
    let x0 = State::from([p0[0], p0[1], p0[2], 0.0, 0.0, 0.0]);
    let config = SimConfig::new(1e-4, 5.0, 1e-4)?;
    let mut metrics = MetricsRecorder::new(MetricsSettings::default(), config.dt())?;
    let plant = Plant::new(RobotParams::table1());
    ClosedLoop::new(plant, controller, reference).run(&x0, &config, &mut metrics)?;
    let m = metrics.metrics();
    println!(
        "{name:<14} settling {:.4} s  steady-state {:.3e} m  yaw {:.3e} rad  overshoot {:.3e} %  S_max {:.2e}  u_max {:.1}",
        m.settling_time, m.steady_state_error, m.steady_state_yaw_error, m.overshoot_percent, m.sliding_max[0].max(m.sliding_max[1]), m.max_control
    );
    Ok(())
}

fn main() -> Result<(), omnismc::Error> {
    run("ASMC-RBF", AsmcRbf::paper()?)?;
    run("SMC nominal", Smc::paper(ModelCompensation::Nominal))?;
    run("SMC no model", Smc::paper(ModelCompensation::None))?;
    Ok(())
}
