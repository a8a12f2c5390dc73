//! The family's controllers allocate nothing in the step loop (a counting global allocator,
//! `allocation-counter`, watches the runs), and the counter sees an allocation.

use omnismc::{
    Circle, ClosedLoop, Controller, Plant, RobotParams, Sample, SimConfig, SlidingMode,
    SlidingModeSettings, State,
};

fn runs(grow: bool) -> u64 {
    let config = SimConfig::new(1e-4, 0.05, 1e-4).unwrap();
    let x0 = State::from([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let controllers: Vec<SlidingMode<f64>> = SlidingModeSettings::presets()
        .into_iter()
        .map(|(_, s)| SlidingMode::new(RobotParams::table1(), s).unwrap())
        .collect();
    let mut grown: Vec<f64> = Vec::new();
    let info = allocation_counter::measure(|| {
        for c in controllers {
            let mut c = c;
            ClosedLoop::new(Plant::<f64>::default(), &mut c, Circle::paper())
                .run(&x0, &config, &mut |s: &Sample<'_, f64>| {
                    if grow {
                        grown.push(s.t);
                    }
                })
                .unwrap();
            c.reset();
        }
    });
    info.count_total
}

#[test]
fn the_family_allocates_nothing_per_step() {
    assert_eq!(runs(false), 0, "allocations in the family's closed loops");
}

#[test]
fn the_counter_sees_allocations() {
    assert!(runs(true) > 0);
}
