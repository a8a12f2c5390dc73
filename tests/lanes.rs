//! Lanes: a batch stepped in lanes gives every scenario's single run bit for bit (exact), stays
//! within its error bound (fast, f32), allocates nothing per step, and stops as a run does.
#![cfg(feature = "parallel")]

mod common;

use common::lanes::{base, variations};
use omnismc::controller::Switching;
use omnismc::scenario::{
    run_batch, run_lanes, AsmcRbfSpec, ControllerSpec, DisturbanceSpec, Isa, LaneSettings,
    NoiseSpec, Outcome, Precision, RunControl, SinusoidSpec, ValidScenario,
};
use omnismc::{AsmcRbfSettings, Error, MetricsSettings};

/// `scenarios` in lanes of `precision` on the instruction set `isa` (which must run here).
fn lanes_on(
    scenarios: &[ValidScenario],
    trace: bool,
    control: &RunControl,
    precision: Precision,
    isa: Isa,
) -> Vec<Result<Outcome, Error>> {
    let settings = LaneSettings {
        precision,
        isa: Some(isa),
    };
    run_lanes(scenarios, trace, control, settings).unwrap()
}

/// `scenarios` in lanes of `precision` on each instruction set this CPU runs.
fn on_every_isa(
    scenarios: &[ValidScenario],
    trace: bool,
    precision: Precision,
) -> Vec<(Isa, Vec<Result<Outcome, Error>>)> {
    let control = RunControl::default();
    Isa::available()
        .into_iter()
        .map(|isa| (isa, lanes_on(scenarios, trace, &control, precision, isa)))
        .collect()
}

/// `scenarios` in exact lanes (the calibration's instruction set).
fn exact(scenarios: &[ValidScenario], trace: bool) -> Vec<Result<Outcome, Error>> {
    run_lanes(scenarios, trace, &RunControl::default(), Precision::Exact).unwrap()
}

/// Each lane group's runs on every instruction set as `scenarios` alone give them.
fn assert_identical_on_every_isa(scenarios: &[ValidScenario], what: &str) {
    for (isa, lanes) in on_every_isa(scenarios, true, Precision::Exact) {
        assert_identical(scenarios, lanes, &format!("{what} ({isa})"));
    }
}

fn assert_identical(scenarios: &[ValidScenario], lanes: Vec<Result<Outcome, Error>>, what: &str) {
    assert_eq!(lanes.len(), scenarios.len());
    for (i, (s, lane)) in scenarios.iter().zip(lanes).enumerate() {
        let single = s.run(true).unwrap();
        let lane = lane.unwrap();
        assert_eq!(single.lanes, None);
        assert_eq!(single.error, lane.error, "{what}: scenario {i}: error");
        // Debug prints the shortest text that reads back to the same bits (NaN ≠ NaN for ==).
        assert_eq!(
            format!("{:?}", single.metrics),
            format!("{:?}", lane.metrics),
            "{what}: scenario {i}: metrics"
        );
        assert_eq!(single.trace, lane.trace, "{what}: scenario {i}: trace");
    }
}

#[test]
fn exact_lanes_are_bit_identical_to_single_runs() {
    for (k, preset) in ControllerSpec::PRESETS.iter().enumerate() {
        // 13 = a full group of 8 and an uneven one of 5.
        let scenarios = variations(&base(preset), 13, k as u64);
        assert_identical_on_every_isa(&scenarios, preset);
    }
}

#[test]
fn exact_lanes_hold_with_noise_limits_delay_and_quantisation() {
    let mut s = base("asmc_rbf_normalized");
    s.noise = Some(NoiseSpec {
        power: 1e-9,
        sample_time: 0.01,
    });
    s.control_period = 1e-3;
    s.compute_delay = Some(5e-4);
    s.input_limit = Some(60.0);
    s.rate_limit = Some(20_000.0);
    s.pwm_resolution = Some(1000);
    let scenarios = variations(&s, 11, 7);
    assert_identical_on_every_isa(&scenarios, "noise, limits, delay, pwm");
}

#[test]
fn exact_lanes_hold_for_every_adaptation_option_and_switching() {
    let adapt = AsmcRbfSpec {
        settings: AsmcRbfSettings {
            adaptation_band: Some(0.05),
            e_modification: 2.0,
            leakage: 0.5,
            weight_bound: Some(3.0),
            estimate_range: Some(2.0),
            ..AsmcRbfSettings::paper()
        },
        ..AsmcRbfSpec::default()
    };
    for switching in [
        Switching::Sign,
        Switching::Saturation(0.05),
        Switching::Tanh(0.02),
    ] {
        let mut s = base("asmc_rbf");
        s.controller = ControllerSpec::AsmcRbf(adapt);
        s.surface.switching = switching;
        s.input_limit = Some(60.0);
        let scenarios = variations(&s, 9, 3);
        for (isa, lanes) in on_every_isa(&scenarios, true, Precision::Exact) {
            // The anti-windup path is taken: some lane hits the limit.
            let peak = lanes
                .iter()
                .map(|o| o.as_ref().unwrap().metrics.max_control)
                .fold(0.0, f64::max);
            assert_eq!(peak, 60.0, "{switching:?}");
            assert_identical(&scenarios, lanes, &format!("{switching:?} ({isa})"));
        }
    }
}

/// `s` under a constant disturbance `offset` (m/s², m/s², rad/s²) in place of its own.
fn pushed(s: &ValidScenario, offset: [f64; 3]) -> ValidScenario {
    let mut wild = s.scenario().clone();
    wild.disturbance = Some(DisturbanceSpec::Sinusoid(SinusoidSpec {
        offset,
        ..Default::default()
    }));
    wild.validate().unwrap()
}

#[test]
fn a_diverging_lane_stops_alone() {
    let mut scenarios = variations(&base("asmc_rbf"), 8, 11);
    // Lane 3 is pushed far past the divergence bound; the others run on.
    scenarios[3] = pushed(&scenarios[3], [1e9, 0.0, 0.0]);
    for (isa, lanes) in on_every_isa(&scenarios, true, Precision::Exact) {
        assert!(matches!(
            lanes[3].as_ref().unwrap().error,
            Some(Error::Diverged { .. })
        ));
        assert!(lanes[2].as_ref().unwrap().error.is_none());
        assert_identical(&scenarios, lanes, &format!("one lane diverges ({isa})"));
    }
}

#[test]
fn batches_give_the_same_results_on_any_thread_count_and_group_size() {
    let scenarios = variations(&base("asmc_rbf"), 19, 5);
    let one = exact(&scenarios, false);
    for threads in [Some(1), Some(2), Some(3)] {
        for precision in [Precision::Exact, Precision::OneByOne] {
            let batch = run_batch(
                &scenarios,
                threads,
                false,
                &RunControl::default(),
                precision,
            )
            .unwrap();
            for (a, b) in one.iter().zip(&batch) {
                let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
                let ran_alone = precision == Precision::OneByOne;
                let b = &Outcome {
                    lanes: if ran_alone { a.lanes } else { b.lanes },
                    ..b.clone()
                };
                assert_eq!(a, b, "{threads:?} {precision:?}");
            }
        }
    }
}

#[test]
fn a_stopped_batch_stops_every_lane_where_a_run_stops() {
    let mut s = base("asmc_rbf");
    s.t_end = 1.0;
    let scenarios = variations(&s, 5, 2);
    let control = RunControl::default();
    control.stop();
    let lanes = run_lanes(&scenarios, false, &control, Precision::Exact).unwrap();
    for (s, lane) in scenarios.iter().zip(lanes) {
        let single = s.run_with(false, &control).unwrap();
        let lane = lane.unwrap();
        assert!(matches!(lane.error, Some(Error::Interrupted { .. })));
        let lane = Outcome {
            lanes: None,
            ..lane
        };
        assert_eq!(format!("{single:?}"), format!("{lane:?}"));
    }
}

/// Largest position difference between two traces, m.
fn max_position_gap(a: &Outcome, b: &Outcome) -> f64 {
    a.trace
        .state
        .chunks(6)
        .zip(b.trace.state.chunks(6))
        .map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn fast_f64_lanes_equal_exact_ones_bit_for_bit() {
    // Single runs and exact lanes share the branch-free `sin_cos` that was fast's alone
    // (omnismc::trig), so in f64 "fast" computes what "exact" does.
    let mut s = base("asmc_rbf_normalized");
    s.t_end = 1.0;
    s.record_every = 1;
    s.surface.switching = Switching::Tanh(0.02);
    let scenarios = variations(&s, 8, 9);
    let exact = exact(&scenarios, true);
    let fast = run_lanes(&scenarios, true, &RunControl::default(), Precision::Fast).unwrap();
    for (e, f) in exact.iter().zip(&fast) {
        let (e, f) = (e.as_ref().unwrap(), f.as_ref().unwrap());
        assert_eq!(max_position_gap(e, f), 0.0);
        let bits = |o: &Outcome| {
            o.trace
                .state
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(e), bits(f));
        assert!(f.error.is_none());
    }
}

#[test]
fn f32_lanes_track_as_the_f64_run_does() {
    // f32 lanes with a boundary layer (tanh) on the paper's ASMC-RBF, whose steady-state error
    // (~1e-4 m) is thousands of f32 ulps of the 0.3 m position: within 1 % of the f64 run's
    // and it settles as fast. (Where the error is a few ulps, as the nominal SMC's, no
    // percentage holds: tests/python/test_f32_accuracy.py bounds every preset in ulps.)
    let mut s = base("asmc_rbf");
    s.t_end = 3.0;
    s.metrics = MetricsSettings::default();
    s.surface.switching = omnismc::Switching::Tanh(0.02);
    let scenarios = variations(&s, 8, 4);
    let exact = exact(&scenarios, false);
    let single = run_lanes(&scenarios, false, &RunControl::default(), Precision::F32).unwrap();
    for (e, f) in exact.iter().zip(&single) {
        let (e, f) = (e.as_ref().unwrap().metrics, f.as_ref().unwrap().metrics);
        let rel = (f.steady_state_error - e.steady_state_error).abs() / e.steady_state_error;
        assert!(
            rel < 0.01,
            "f32 {:e} vs f64 {:e}",
            f.steady_state_error,
            e.steady_state_error
        );
        // (Both may never settle in the 6 mm band: a boundary layer costs tracking.)
        assert!(
            f.settling_time == e.settling_time || (f.settling_time - e.settling_time).abs() < 0.05,
            "settling {} vs {}",
            f.settling_time,
            e.settling_time
        );
    }
}

#[test]
fn the_lane_loop_allocates_nothing_per_step() {
    // What a group allocates (recorders, results) does not depend on its length: the step
    // loop allocates nothing.
    // (The instruction set's calibration, at the first batch of the process, is done first.)
    omnismc::scenario::calibration(Precision::Exact);
    let count = |t_end: f64| {
        let mut s = base("asmc_rbf_normalized");
        s.t_end = t_end;
        s.noise = Some(NoiseSpec {
            power: 1e-9,
            sample_time: 0.01,
        });
        let scenarios = variations(&s, 8, 1);
        let control = RunControl::default();
        let info = allocation_counter::measure(|| {
            let out = run_lanes(&scenarios, true, &control, Precision::Exact).unwrap();
            assert!(out
                .iter()
                .all(|o| o.as_ref().is_ok_and(|o| o.error.is_none())));
        });
        info.count_total
    };
    let (short, long) = (count(0.1), count(0.4));
    assert!(short > 0, "the counter sees the setup");
    assert_eq!(
        short, long,
        "allocations grow with the steps: {short} vs {long}"
    );
}

#[test]
fn a_long_trace_written_by_the_prefaulting_run_is_the_lanes_one() {
    // 3 s with every step kept: 9 MB of trace, past the size at which a single run prefaults
    // its pages on a helper thread; the lanes write theirs directly. One run ends early.
    let mut s = base("asmc_rbf");
    s.t_end = 3.0;
    s.record_every = 1;
    s.input_limit = Some(500.0); // so that the disturbance below wins
    let mut scenarios = variations(&s, 2, 8);
    scenarios[1] = pushed(&scenarios[1], [0.0, 5e7, 0.0]);
    let lanes = exact(&scenarios, true);
    let diverged = lanes[1].as_ref().unwrap();
    assert!(
        matches!(diverged.error, Some(Error::Diverged { .. })),
        "{:?} after {} rows",
        diverged.error,
        diverged.trace.len()
    );
    assert!(diverged.trace.len() > 100 && diverged.trace.len() < 30_001);
    assert_eq!(lanes[0].as_ref().unwrap().trace.len(), 30_001);
    assert_identical(&scenarios, lanes, "long traces");
}

#[test]
fn fast_and_f32_lanes_give_the_same_bits_on_every_isa() {
    let mut s = base("asmc_rbf");
    s.surface.switching = Switching::Tanh(0.02);
    s.noise = Some(NoiseSpec {
        power: 1e-9,
        sample_time: 0.01,
    });
    let scenarios = variations(&s, 10, 12);
    for precision in [Precision::Fast, Precision::F32] {
        let runs = on_every_isa(&scenarios, true, precision);
        let (first, reference) = &runs[0];
        for (isa, lanes) in &runs[1..] {
            for (i, (a, b)) in reference.iter().zip(lanes).enumerate() {
                let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
                let what = format!("{precision:?}: scenario {i}, {first} vs {isa}");
                assert_eq!(a.trace, b.trace, "{what}");
                assert_eq!(
                    format!("{:?}", a.metrics),
                    format!("{:?}", b.metrics),
                    "{what}"
                );
            }
        }
    }
}

#[test]
fn the_isa_asked_for_is_the_one_that_runs() {
    let scenarios = variations(&base("smc"), 9, 13);
    for isa in Isa::available() {
        let out = lanes_on(
            &scenarios,
            false,
            &RunControl::default(),
            Precision::Exact,
            isa,
        );
        // 9 = a group of 8 in lanes and one alone.
        let ran: Vec<Option<Isa>> = out.iter().map(|o| o.as_ref().unwrap().lanes).collect();
        assert_eq!(ran[..8], [Some(isa); 8]);
        assert_eq!(ran[8], None);
    }
    for isa in Isa::ALL.into_iter().filter(|i| !i.is_available()) {
        let settings = LaneSettings {
            precision: Precision::Exact,
            isa: Some(isa),
        };
        let refused = run_lanes(&scenarios, false, &RunControl::default(), settings);
        let message = refused.unwrap_err().to_string();
        assert!(message.contains(isa.name()), "{message}");
    }
}
