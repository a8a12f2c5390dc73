//! Firmware realism in lanes: every software-in-the-loop option (encoders read by the observer,
//! lost samples, the wrapped yaw), every output effect (computation delay, rate limit, input
//! limit with PWM quantisation), pose noise and a drifting true plant, alone and all together,
//! run in lanes bit for bit as each scenario runs alone, on every instruction set; and the
//! stepper, driven by the scenario's own controller, equals the run.
#![cfg(feature = "parallel")]

mod common;

use common::lanes::{base, variations};
use omnismc::scenario::{
    run_batch, run_lanes, DriftSpec, Isa, LaneSettings, NoiseSpec, Outcome, Precision, RunControl,
    Scenario, Stepper, ValidScenario,
};
use omnismc::{Error, RobotParams};

/// One option set on `s` (a 1 ms control period, 0.3 s).
fn with(s: &mut Scenario, option: &str) {
    s.control_period = 1e-3;
    match option {
        "encoders" => s.encoder_resolution = Some(2048),
        "dropout" => s.sensor_dropout = Some(0.02),
        "heading_wrap" => s.heading_wrap = true,
        "pwm" => {
            s.input_limit = Some(80.0);
            s.pwm_resolution = Some(256);
        }
        "delay" => s.compute_delay = Some(5e-4),
        "rate_limit" => s.rate_limit = Some(5e4),
        "noise" => {
            s.noise = Some(NoiseSpec {
                power: 1e-9,
                sample_time: 0.01,
            })
        }
        "drift" => {
            let p = RobotParams::<f64>::table1();
            s.drift = Some(DriftSpec {
                target: p.scaled(1.3, 1.2, 1.3).unwrap(),
                start: 0.1,
                duration: 0.1,
            });
        }
        other => panic!("no option {other}"),
    }
}

const OPTIONS: [&str; 8] = [
    "encoders",
    "dropout",
    "heading_wrap",
    "pwm",
    "delay",
    "rate_limit",
    "noise",
    "drift",
];

/// 11 variations (a group of 8 and one of 3) of the normalised ASMC-RBF with `options`.
fn group(options: &[&str], seed: u64) -> Vec<ValidScenario> {
    let mut s = base("asmc_rbf_normalized");
    for o in options {
        with(&mut s, o);
    }
    // A drift's target is the plant's too: each run drifts to its own (they share lanes).
    variations(&s, 11, seed)
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            let mut s = v.scenario().clone();
            if let Some(d) = &mut s.drift {
                let f = 1.0 + 0.02 * i as f64;
                d.target = d.target.scaled(f, 1.0, f).unwrap();
            }
            s.validate().unwrap()
        })
        .collect()
}

/// Each scenario's lane on `isa`: the run alone bit for bit (trace, metrics, its end), and it
/// ran in lanes.
fn assert_lanes_are_alone(
    scenarios: &[ValidScenario],
    lanes: Vec<Result<Outcome, Error>>,
    isa: Isa,
    what: &str,
) {
    assert_eq!(lanes.len(), scenarios.len());
    for (i, (s, lane)) in scenarios.iter().zip(lanes).enumerate() {
        let alone = s.run(true).unwrap();
        let lane = lane.unwrap();
        assert_eq!(lane.lanes, Some(isa), "{what}: scenario {i} ran in lanes");
        assert_eq!(alone.error, lane.error, "{what}: scenario {i}: end");
        assert_eq!(
            format!("{:?}", alone.metrics),
            format!("{:?}", lane.metrics),
            "{what}: scenario {i}: metrics"
        );
        assert!(alone.trace.len() > 1, "{what}: scenario {i}: a trace");
        // As bits: a lost sample's measurement is NaN.
        let columns = |o: Outcome| -> Vec<Vec<u64>> {
            let c = o.trace.into_columns();
            c.iter()
                .map(|c| c.iter().map(|v| v.to_bits()).collect())
                .collect()
        };
        let (a, b) = (columns(alone), columns(lane));
        for (c, (a, b)) in a.iter().zip(&b).enumerate() {
            let first = a.iter().zip(b).position(|(x, y)| x != y);
            assert!(
                a.len() == b.len() && first.is_none(),
                "{what}: scenario {i}: trace column {c} differs at {first:?}"
            );
        }
    }
}

fn on_every_isa(scenarios: &[ValidScenario], control: &RunControl, what: &str) {
    for isa in Isa::available() {
        let settings = LaneSettings {
            precision: Precision::Exact,
            isa: Some(isa),
        };
        let lanes = run_lanes(scenarios, true, control, settings).unwrap();
        assert_lanes_are_alone(scenarios, lanes, isa, &format!("{what} ({isa})"));
    }
}

#[test]
fn each_firmware_option_alone_runs_in_lanes_bit_for_bit() {
    for (k, option) in OPTIONS.iter().enumerate() {
        on_every_isa(&group(&[option], k as u64), &RunControl::default(), option);
    }
}

#[test]
fn every_firmware_option_together_runs_in_lanes_bit_for_bit() {
    let scenarios = group(&OPTIONS, 17);
    // The options act: lost samples held, the encoders' velocity, the PWM's steps.
    let alone = scenarios[0].run(true).unwrap();
    let u = &alone.trace.control;
    assert!(u
        .iter()
        .all(|v| (v / (80.0 / 256.0)).fract().abs() < 1e-9 || v.abs() < 1e-12));
    on_every_isa(&scenarios, &RunControl::default(), "all options");
    // In one batch on two threads too, every scenario in a lane.
    let batch = run_batch(
        &scenarios,
        Some(2),
        true,
        &RunControl::default(),
        Precision::Exact,
    )
    .unwrap();
    assert!(batch.iter().all(|o| o.as_ref().unwrap().lanes.is_some()));
}

#[test]
fn lanes_that_stop_at_different_steps_under_every_option_are_their_runs() {
    let mut scenarios = group(&OPTIONS, 23);
    // Lanes 2 and 6 pushed past the divergence bound, at different strengths: they stop at
    // different steps; the others run on.
    for (l, push) in [(2, 1e9), (6, 3e7)] {
        let mut wild = scenarios[l].scenario().clone();
        wild.disturbance = Some(omnismc::scenario::DisturbanceSpec::Sinusoid(
            omnismc::scenario::SinusoidSpec {
                offset: [push, 0.0, 0.0],
                ..Default::default()
            },
        ));
        scenarios[l] = wild.validate().unwrap();
    }
    let ends: Vec<Option<u64>> = scenarios
        .iter()
        .map(|s| match s.run(false).unwrap().error {
            Some(Error::Diverged { step, .. }) => Some(step),
            _ => None,
        })
        .collect();
    assert!(
        ends[2].is_some() && ends[6].is_some() && ends[2] != ends[6],
        "{ends:?}"
    );
    assert!(ends[0].is_none());
    on_every_isa(&scenarios, &RunControl::default(), "diverging lanes");
    // Stopped before the first step: every lane where its run stops.
    let control = RunControl::default();
    control.stop();
    on_every_isa(&scenarios, &control, "stopped");
}

#[test]
fn the_stepper_driven_by_the_scenarios_controller_is_the_run_under_every_option() {
    for options in OPTIONS
        .iter()
        .map(|o| std::vec![*o])
        .chain([OPTIONS.to_vec()])
    {
        let mut s = base("asmc_rbf_normalized");
        for o in &options {
            with(&mut s, o);
        }
        // One trace row a control sample.
        s.record_every = 10;
        let v = s.validate().unwrap();
        let run = v.run(true).unwrap();
        let mut stepper = Stepper::new(&v);
        let rows = run.trace.len();
        for n in 0..rows - 1 {
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            let at = |col: &Vec<f64>, w: usize| bits(&col[w * n..w * n + w]);
            let (x, m) = (stepper.state(), stepper.measured());
            assert_eq!(
                bits(x.as_slice()),
                at(&run.trace.state, 6),
                "{options:?}: sample {n}: state"
            );
            // The trace keeps the measured pose.
            assert_eq!(
                bits(&m.as_slice()[..3]),
                at(&run.trace.measured, 3),
                "{options:?}: sample {n}: measured"
            );
            if stepper.done() {
                break;
            }
            let u = stepper.builtin();
            stepper.step(&u).unwrap();
        }
    }
}
