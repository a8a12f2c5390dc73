//! The step loop allocates nothing: a counting global allocator (`allocation-counter`)
//! watches whole runs.

#![allow(clippy::needless_range_loop)] // axis loops read like the equations

use omnismc::{
    AsmcRbf, Circle, ClosedLoop, Decimate, MetricsRecorder, MetricsSettings, ModelCompensation,
    Plant, RobotParams, Sample, SimConfig, Smc, State, Tee,
};

#[test]
fn closed_loop_allocates_nothing() {
    let config = SimConfig::new(1e-4, 1.0, 1e-4).unwrap();
    let p0 = [0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let x0 = State::from(p0);
    // A preallocated buffer for the decimated trace: pushing within capacity does not allocate.
    let mut trace: Vec<(u64, State<f64>)> = Vec::with_capacity(1_000);
    let metrics = MetricsRecorder::new(MetricsSettings::default(), 1e-4).unwrap();
    let mut samples = 0;
    let asmc = AsmcRbf::paper().unwrap();
    let smc = Smc::new(
        RobotParams::table1(),
        omnismc::SlidingSurface::paper(),
        ModelCompensation::Nominal,
    )
    .unwrap();
    let info = allocation_counter::measure(|| {
        let mut rec = Tee(
            metrics,
            Decimate::new(100, config.steps(), |s: &Sample<'_, f64>| {
                trace.push((s.step, *s.state))
            }),
        );
        ClosedLoop::new(Plant::default(), asmc, Circle::paper())
            .run(&x0, &config, &mut rec)
            .unwrap();
        samples = rec.0.metrics().samples;
        ClosedLoop::new(Plant::<f64>::default(), smc, Circle::paper())
            .run(&x0, &config, &mut omnismc::Discard)
            .unwrap();
    });
    assert_eq!(
        info.count_total, 0,
        "{} allocations in 20 000 closed-loop steps",
        info.count_total
    );
    assert_eq!(trace.len(), 101);
    assert_eq!(samples, 10_001);
}

#[test]
fn the_counter_sees_allocations() {
    // The measurement is live: a recorder that grows a Vec is caught.
    let config = SimConfig::new(1e-4, 0.01, 1e-4).unwrap();
    let mut trace: Vec<(u64, State<f64>)> = Vec::new();
    let info = allocation_counter::measure(|| {
        ClosedLoop::new(Plant::default(), AsmcRbf::paper().unwrap(), Circle::paper())
            .run(
                &State::from([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]),
                &config,
                &mut |s: &Sample<'_, f64>| trace.push((s.step, *s.state)),
            )
            .unwrap();
    });
    assert!(info.count_total > 0);
}

#[test]
fn software_in_the_loop_runs_allocate_nothing_per_step() {
    // A scenario run allocates its set-up (the sensor's copy, the metrics) once; with every
    // software-in-the-loop field set, a run ten times longer allocates no more.
    use omnismc::scenario::{Input, Scenario};
    let run_of = |t_end: f64| {
        let s = Scenario::default()
            .with(&Input::map([
                ("t_end", Input::Float(t_end)),
                ("control_period", Input::Float(1e-3)),
                ("compute_delay", Input::Float(1e-3)),
                ("encoder_resolution", Input::Int(4096)),
                ("heading_wrap", Input::Bool(true)),
                ("input_limit", Input::Float(300.0)),
                ("pwm_resolution", Input::Int(1000)),
                ("sensor_dropout", Input::Float(0.05)),
                ("noise", Input::map([("power", Input::Float(1e-9))])),
            ]))
            .unwrap();
        allocation_counter::measure(|| {
            let out = s.run(false).unwrap();
            assert!(out.error.is_none());
        })
        .count_total
    };
    let (short, long) = (run_of(0.5), run_of(5.0));
    assert_eq!(short, long, "allocations: {short} in 0.5 s, {long} in 5 s");
}
