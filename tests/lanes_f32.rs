//! f32 batches: every scenario runs in the f32 lanes (a group of one fills one lane), so that an
//! f32 run does not depend on how its batch grouped; what those lanes cannot run is refused.
#![cfg(feature = "parallel")]

mod common;

use common::Rng;
use omnismc::scenario::{
    run_batch, run_lanes, Outcome, Precision, RunControl, Scenario, ValidScenario,
};
use omnismc::{MetricsSettings, RobotParams};

/// `n` paper SMC scenarios of 0.3 s with random true plants (±30 %) and seeds: one lane group.
fn plants(n: usize) -> Vec<ValidScenario> {
    let mut r = Rng(0x5eed_f32f_32f3_2f33);
    let p = RobotParams::<f64>::table1();
    let base = Scenario::paper("noise", "smc").unwrap().scenario().clone();
    (0..n)
        .map(|i| {
            let plant = RobotParams::new(
                r.around(p.mass(), 0.3),
                r.around(p.body_inertia(), 0.3),
                p.wheel_distance(),
                p.drive_gain(),
                r.around(p.wheel_friction(), 0.3),
                p.wheel_inertia(),
                p.wheel_radius(),
            )
            .unwrap();
            Scenario {
                t_end: 0.3,
                record_every: 5,
                metrics: MetricsSettings {
                    steady_state_from: 0.1,
                    ..Default::default()
                },
                plant_params: plant,
                seed: 40 + i as u64,
                ..base.clone()
            }
            .validate()
            .unwrap()
        })
        .collect()
}

fn bits(o: &Outcome) -> Vec<Vec<u64>> {
    o.trace
        .clone()
        .into_columns()
        .iter()
        .map(|c| c.iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn an_f32_run_alone_is_the_same_run_as_in_a_group_of_eight() {
    let scenarios = plants(8);
    let control = RunControl::default();
    let group = run_batch(&scenarios, Some(1), true, &control, Precision::F32).unwrap();
    for (s, grouped) in scenarios.iter().zip(&group) {
        let grouped = grouped.as_ref().unwrap();
        let one = std::slice::from_ref(s);
        for mut alone in [
            run_batch(one, Some(1), true, &control, Precision::F32).unwrap(),
            run_lanes(one, true, &control, Precision::F32).unwrap(),
        ] {
            let alone = alone.remove(0).unwrap();
            assert_eq!(alone.arithmetic, "f32");
            assert!(alone.lanes.is_some(), "a group of one runs in lanes");
            assert_eq!(
                format!("{:?}", alone.metrics),
                format!("{:?}", grouped.metrics)
            );
            assert!(alone.trace.len() > 10);
            assert_eq!(bits(&alone), bits(grouped));
        }
        // And it is not the f64 run.
        let f64_run = s.run(false).unwrap();
        assert_eq!(f64_run.arithmetic, "f64");
        assert_ne!(f64_run.metrics.iae, grouped.metrics.iae);
    }
}

#[test]
fn a_batch_says_which_arithmetic_ran_each_run() {
    // 9 scenarios: a group of 8 and one alone, with each precision.
    let scenarios = plants(9);
    let control = RunControl::default();
    for (precision, expected) in [
        (Precision::Exact, "f64"),
        (Precision::Fast, "f64"),
        (Precision::OneByOne, "f64"),
        (Precision::F32, "f32"),
    ] {
        let out = run_batch(&scenarios, Some(2), false, &control, precision).unwrap();
        for o in out {
            assert_eq!(o.unwrap().arithmetic, expected, "{precision:?}");
        }
    }
}

#[test]
fn f32_runs_drift_and_the_software_in_the_loop_sensor_in_its_lanes() {
    let mut scenarios = plants(3);
    let drifting = Scenario {
        t_end: 0.3,
        ..Scenario::paper("varying", "smc")
            .unwrap()
            .scenario()
            .clone()
    };
    let sil = Scenario {
        encoder_resolution: Some(4096),
        sensor_dropout: Some(0.02),
        heading_wrap: true,
        ..scenarios[0].scenario().clone()
    };
    for (extra, what) in [(drifting, "drift"), (sil, "encoders, dropout, wrap")] {
        scenarios.push(extra.validate().unwrap());
        let control = RunControl::default();
        let f32s = run_batch(&scenarios, None, false, &control, Precision::F32).unwrap();
        let f64s = run_batch(&scenarios, None, false, &control, Precision::Exact).unwrap();
        let (a, b) = (
            f32s.last().unwrap().as_ref().unwrap(),
            f64s.last().unwrap().as_ref().unwrap(),
        );
        assert_eq!((a.lanes.is_some(), a.arithmetic), (true, "f32"), "{what}");
        assert_eq!(a.error, None, "{what}");
        assert_eq!(b.error, None, "{what}");
        // It tracks as the f64 run does (the same figures undefined, the RMS error close).
        let (ma, mb) = (&a.metrics, &b.metrics);
        assert_eq!(
            ma.steady_state_error.is_nan(),
            mb.steady_state_error.is_nan(),
            "{what}"
        );
        for (x, y) in ma.rmse.iter().zip(&mb.rmse) {
            assert!(
                (x - y).abs() <= 0.05 * y + 1e-6,
                "{what}: rmse {x} against {y}"
            );
        }
        // Alone it is its lane: an f32 run is the same grouped or not.
        let alone = run_batch(&scenarios[3..], None, false, &control, Precision::F32).unwrap();
        assert_eq!(
            format!("{:?}", alone[0]),
            format!("{:?}", f32s[3]),
            "{what}"
        );
        scenarios.pop();
    }
}
