//! Every preset of the sliding-mode family in lanes, bit for bit as it runs alone, under each
//! firmware option and a drifting plant (tests/lanes_family.rs covers four presets, each kind of
//! internal state, without a drift; the other five are the surfaces and laws without state,
//! whose fractional powers and selects must not differ by lane either).
#![cfg(feature = "parallel")]

mod common;

use common::lanes::{base, variations};
use omnismc::scenario::{
    run_lanes, DriftSpec, Isa, LaneSettings, Outcome, Precision, RunControl, Scenario,
    ValidScenario,
};
use omnismc::{RobotParams, SlidingModeSettings};

/// `preset` with `option`: lost samples, the encoders' observer (both at a 1 ms period), or the
/// true plant drifting to the paper's `varying` target over the run.
fn scenario(preset: &str, option: &str) -> Scenario {
    let mut s = base(preset);
    match option {
        "dropout" => {
            s.control_period = 1e-3;
            s.sensor_dropout = Some(0.05);
        }
        "encoders" => {
            s.control_period = 1e-3;
            s.encoder_resolution = Some(1024);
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

fn assert_lanes_are_alone(scenarios: &[ValidScenario], what: &str) {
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
fn every_family_preset_runs_in_lanes_bit_for_bit_under_each_option_and_a_drift() {
    for (k, (preset, _)) in SlidingModeSettings::<f64>::presets().iter().enumerate() {
        for option in ["dropout", "encoders", "drift"] {
            // 10 = a group of 8 and one of 2.
            let group = variations(&scenario(preset, option), 10, k as u64 + 17);
            assert_lanes_are_alone(&group, &format!("{preset}, {option}"));
        }
    }
}
