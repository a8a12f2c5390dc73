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
            Decimate {
                every: 100,
                last: config.steps(),
                inner: |s: &Sample<'_, f64>| trace.push((s.step, *s.state)),
            },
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
