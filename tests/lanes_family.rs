//! The sliding-mode family's scenarios in lanes: presets with each kind of internal state
//! (super-twisting's integrator, the integral, the ESO, the adaptive gain), plain and under a
//! firmware option (lost samples, the encoders' observer), run in lanes bit for bit as each
//! runs alone, on every instruction set; in f32 lanes close to f64; and the stepper driven by
//! the scenario's own controller is the run. Every preset (the other five are the surfaces and
//! laws without state, whose fractional powers and selects must not differ by lane either) in
//! lanes bit for bit under each option and a drifting plant.
#![cfg(feature = "parallel")]

mod common;

use common::lanes::{base, variations};
use omnismc::scenario::{
    run_lanes, DriftSpec, Isa, LaneSettings, Outcome, Precision, RunControl, Scenario, Stepper,
    ValidScenario,
};
use omnismc::{RobotParams, SlidingModeSettings};

const PRESETS: [&str; 4] = [
    "super_twisting",
    "integral_smc",
    "eso_smc",
    "adaptive_gain_smc",
];

/// `preset` with `option` (`"plain"`, `"dropout"`: 2 % of the samples lost, `"encoders"`: 2048
/// counts read by the observer, both at a 1 ms control period; `"drift"`: the true plant
/// drifting to the paper's `varying` target over the run).
fn scenario(preset: &str, option: &str) -> Scenario {
    let mut s = base(preset);
    match option {
        "plain" => {}
        "dropout" => {
            s.control_period = 1e-3;
            s.sensor_dropout = Some(0.02);
        }
        "encoders" => {
            s.control_period = 1e-3;
            s.encoder_resolution = Some(2048);
        }
        "drift" => {
            s.drift = Some(DriftSpec {
                target: RobotParams::table1().scaled(1.2, 1.25, 1.1).unwrap(),
                start: 0.05,
                duration: 0.2,
            });
        }
        other => panic!("no option {other}"),
    }
    s
}

/// Every trace column as bits.
fn bits(o: Outcome) -> Vec<Vec<u64>> {
    o.trace
        .into_columns()
        .iter()
        .map(|c| c.iter().map(|v| v.to_bits()).collect())
        .collect()
}

/// Each of `scenarios` in lanes equals it alone: the end, the metrics and every trace column, bit
/// for bit, on every instruction set; `stateful`: the controller's internal state moves.
fn assert_lanes_are_alone(scenarios: &[ValidScenario], what: &str, stateful: bool) {
    for isa in Isa::available() {
        let settings = LaneSettings {
            precision: Precision::Exact,
            isa: Some(isa),
        };
        let lanes = run_lanes(scenarios, true, &RunControl::default(), settings).unwrap();
        assert_eq!(lanes.len(), scenarios.len());
        for (i, (s, lane)) in scenarios.iter().zip(lanes).enumerate() {
            let alone = s.run(true).unwrap();
            let lane = lane.unwrap();
            assert_eq!(lane.lanes, Some(isa), "{what} ({isa}): {i} ran in lanes");
            assert_eq!(alone.error, lane.error, "{what} ({isa}): {i}: end");
            assert_eq!(
                format!("{:?}", alone.metrics),
                format!("{:?}", lane.metrics),
                "{what} ({isa}): {i}: metrics"
            );
            assert!(
                !stateful || alone.trace.adaptation.iter().any(|v| *v != 0.0),
                "{what}: {i}: its state moves"
            );
            let (a, b) = (bits(alone), bits(lane));
            for (c, (a, b)) in a.iter().zip(&b).enumerate() {
                let first = a.iter().zip(b).position(|(x, y)| x != y);
                assert!(
                    a.len() == b.len() && first.is_none(),
                    "{what} ({isa}): {i}: trace column {c} differs at {first:?}"
                );
            }
        }
    }
}

#[test]
fn family_scenarios_run_in_lanes_bit_for_bit_plain_and_under_a_firmware_option() {
    for (k, preset) in PRESETS.iter().enumerate() {
        for option in ["plain", "dropout", "encoders"] {
            // 10 = a group of 8 and one of 2.
            let group = variations(&scenario(preset, option), 10, k as u64 + 3);
            assert_lanes_are_alone(&group, &format!("{preset}, {option}"), true);
        }
    }
}

#[test]
fn every_family_preset_runs_in_lanes_bit_for_bit_under_each_option_and_a_drift() {
    for (k, (preset, _)) in SlidingModeSettings::<f64>::presets().iter().enumerate() {
        for option in ["dropout", "encoders", "drift"] {
            // 10 = a group of 8 and one of 2.
            let group = variations(&scenario(preset, option), 10, k as u64 + 17);
            assert_lanes_are_alone(&group, &format!("{preset}, {option}"), false);
        }
    }
}

#[test]
fn family_scenarios_run_in_f32_lanes_close_to_f64() {
    for preset in PRESETS {
        let group = variations(&scenario(preset, "plain"), 3, 11);
        let settings = LaneSettings {
            precision: Precision::F32,
            isa: None,
        };
        let f32s = run_lanes(&group, false, &RunControl::default(), settings).unwrap();
        for (s, f) in group.iter().zip(f32s) {
            let (f, d) = (f.unwrap(), s.run(false).unwrap());
            assert!(f.error.is_none() && d.error.is_none(), "{preset}");
            let (a, b) = (f.metrics.steady_state_error, d.metrics.steady_state_error);
            assert!(
                a.is_finite() && (a - b).abs() < 1e-4,
                "{preset}: f32 {a} vs f64 {b}"
            );
        }
    }
}

#[test]
fn the_stepper_driven_by_a_family_controller_is_the_run() {
    for preset in PRESETS {
        let mut s = scenario(preset, "dropout");
        // One trace row a control sample.
        s.record_every = 10;
        let v = s.validate().unwrap();
        let run = v.run(true).unwrap();
        let mut stepper = Stepper::new(&v);
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for n in 0..run.trace.len() - 1 {
            assert_eq!(
                bits(stepper.state().as_slice()),
                bits(&run.trace.state[6 * n..6 * n + 6]),
                "{preset}: sample {n}"
            );
            if stepper.done() {
                break;
            }
            let u = stepper.builtin();
            stepper.step(&u).unwrap();
        }
    }
}
