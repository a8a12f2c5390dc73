//! The sliding-mode family in scenarios: its presets by name in the paper's four scenarios, its
//! settings as a `controller.sliding_mode` table (dicts and TOML, read back equal), refusals
//! naming the field's path, the f32 cast and the trace's internal state.

use omnismc::scenario::{ControllerSpec, Input, Scenario, SlidingModeSpec, PAPER_SCENARIOS};
use omnismc::{Estimator, Reaching, SlidingModeSettings, Surface};
use serde_json::{json, Value};

fn with(v: Value) -> Result<omnismc::scenario::ValidScenario, omnismc::scenario::ParameterError> {
    Scenario {
        t_end: 0.2,
        ..Scenario::default()
    }
    .with(&Input::from(&v))
}

#[test]
fn every_family_preset_is_a_named_controller_in_the_papers_scenarios() {
    for (name, settings) in SlidingModeSettings::presets() {
        assert!(ControllerSpec::PRESETS.contains(&name), "{name}");
        let spec = ControllerSpec::preset(name).expect(name);
        assert_eq!(
            spec,
            ControllerSpec::SlidingMode(SlidingModeSpec::from(settings))
        );
        assert_eq!(spec.kind(), "sliding_mode");
        assert_eq!(spec.preset_name(), Some(name));
        for scenario in PAPER_SCENARIOS {
            let v = Scenario::paper(scenario, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(v.scenario().controller, spec);
            assert!(v.f32_refusal().is_none(), "{name} fits f32");
        }
        // By name in a patch too, and its summary names it.
        let v = with(json!({ "controller": name })).unwrap();
        assert_eq!(v.scenario().controller, spec);
        assert!(
            v.scenario()
                .summary()
                .contains(&format!("controller={name}")),
            "{name}"
        );
        // The controller built is the composition, with the scenario's input limit.
        let limited = with(json!({ "controller": name, "input_limit": 700.0 })).unwrap();
        let omnismc::scenario::AnyController::SlidingMode(c) = limited.controller() else {
            panic!("{name}: not the family's controller")
        };
        assert_eq!(
            *c.settings(),
            SlidingModeSettings {
                input_limit: Some(700.0),
                ..settings
            }
        );
    }
}

#[test]
fn a_composition_is_a_table_of_parts_and_reads_back_from_toml() {
    let v = with(json!({"controller": {"sliding_mode": {
        "surface": {"integral": {"lambda": [20, 20, 50], "k_i": [80, 80, 300], "integral_bound": [0.02, 0.02, 0.02]}},
        "reaching": {"super_twisting": {"k1": [60, 60, 60], "k2": [1500, 1500, 1500], "integrator_bound": [40, 40, 40]}},
        "estimator": {"eso": {"bandwidth": [150, 150, 150]}}
    }}}))
    .unwrap();
    let ControllerSpec::SlidingMode(f) = v.scenario().controller else {
        panic!()
    };
    assert!(matches!(f.surface, Surface::Integral { .. }));
    assert!(matches!(f.reaching, Reaching::SuperTwisting { .. }));
    assert!(matches!(f.estimator, Estimator::Eso { .. }));
    assert_eq!(f.state_names(), ["integral", "twist_v", "eso_z1", "eso_z2"]);
    assert_eq!(v.adaptation_shape(), [4, 3]);
    // A part left out takes the default's (Table 2's SMC composed).
    let v = with(json!({"controller": {"sliding_mode": {"estimator": "none"}}})).unwrap();
    assert_eq!(
        v.scenario().controller,
        ControllerSpec::SlidingMode(SlidingModeSpec {
            estimator: Estimator::None,
            ..SlidingModeSpec::default()
        })
    );
    assert_eq!(v.adaptation_shape(), [0]);
    // TOML: a preset by name, a table, and every preset's settings read back equal.
    let text = "t_end = 0.2\n[controller.sliding_mode.surface.terminal]\nbeta = [10, 10, 20]\npower = 0.6\nregion = 0.002\n";
    let v = Scenario::from_toml(text).unwrap();
    let ControllerSpec::SlidingMode(f) = v.scenario().controller else {
        panic!()
    };
    assert!(matches!(f.surface, Surface::Terminal { power, .. } if power == 0.6));
    for (name, _) in SlidingModeSettings::<f64>::presets() {
        let v = Scenario::from_toml(&format!("controller = \"{name}\"\nt_end = 0.2\n")).unwrap();
        let back = Scenario::from_toml(&v.scenario().to_toml()).unwrap();
        assert_eq!(back.scenario(), v.scenario(), "{name}");
    }
}

#[test]
fn a_family_refusal_names_the_fields_path() {
    let cases = [
        (
            json!({"controller": {"sliding_mode": {"surface": {"terminal": {"beta": [1, 1, 1], "power": 1.5, "region": 0.001}}}}}),
            "controller.sliding_mode.surface.terminal.power",
        ),
        (
            json!({"controller": {"sliding_mode": {"reaching": {"super_twisting": {"k1": [1, -1, 1], "k2": [1, 1, 1], "integrator_bound": [1, 1, 1]}}}}}),
            "controller.sliding_mode.reaching.super_twisting.k1[1]",
        ),
        (
            json!({"controller": {"sliding_mode": {"estimator": {"adaptive_gain": {"gamma": [1, 1, 1], "decay": [0, 0, 0], "band": 0.001, "eta_min": [5, 5, 5], "eta_max": [60, 2, 60]}}}}}),
            "controller.sliding_mode.estimator.adaptive_gain.eta_max[1]",
        ),
        // The ESO's Euler step at a 10 ms period alternates in sign from 100 rad/s.
        (
            json!({"controller": "eso_smc", "control_period": 0.01, "dt": 0.001}),
            "controller.sliding_mode.estimator.eso.bandwidth[0]",
        ),
        // The scenario's `surface` is not the family's: changed, it is refused, not ignored.
        (
            json!({"controller": "super_twisting", "surface": {"lambda": [25, 30, 58]}}),
            "surface.lambda[1]",
        ),
        (
            json!({"controller": "integral_smc", "surface": {"switching": {"tanh": 0.1}}}),
            "surface.switching",
        ),
    ];
    for (patch, field) in cases {
        let e = with(patch.clone()).expect_err(&patch.to_string());
        assert_eq!(e.field, field, "{patch}: {e}");
        assert!(!e.expected.is_empty() && e.value.is_some(), "{patch}: {e}");
    }
    let e =
        with(json!({"controller": "eso_smc", "control_period": 0.01, "dt": 0.001})).unwrap_err();
    assert!(e.expected.contains("1/control_period"), "{e}");
}

#[test]
fn a_typo_in_a_composition_lists_the_known_names() {
    let cases = [
        (
            json!({"controller": {"sliding_mode": {"surfce": "x"}}}),
            "controller.sliding_mode.surfce",
            "\"surface\"",
        ),
        // The input limit is the scenario's.
        (
            json!({"controller": {"sliding_mode": {"input_limit": 100}}}),
            "controller.sliding_mode.input_limit",
            "estimator",
        ),
        (
            json!({"controller": {"sliding_mode": {"surface": {"integral": {"lambda": [1, 1, 1], "k_I": [1, 1, 1]}}}}}),
            "controller.sliding_mode.surface.integral.k_I",
            "\"k_i\"",
        ),
        (
            json!({"controller": {"sliding_mode": {"surface": {"spiral": {}}}}}),
            "controller.sliding_mode.surface.spiral",
            "nonsingular_terminal",
        ),
        (
            json!({"controller": {"sliding_mode": {"estimator": "kalman"}}}),
            "controller.sliding_mode.estimator",
            "adaptive_gain",
        ),
        (
            json!({"controller": "super_twistng"}),
            "controller",
            "super_twisting",
        ),
        (
            json!({"controller": {"sliding_mode": {"surface": 3}}}),
            "controller.sliding_mode.surface",
            "e.g. {\"linear\"",
        ),
        (
            json!({"controller": {"sliding_mode": {"estimator": ["eso"]}}}),
            "controller.sliding_mode.estimator",
            "e.g. {\"eso\"",
        ),
    ];
    for (patch, field, names) in cases {
        let e = with(patch.clone()).expect_err(&patch.to_string());
        assert_eq!(e.field, field, "{patch}: {e}");
        assert!(e.expected.contains(names), "{patch}: {e}");
        for word in ["`", "variant", "f64", "struct "] {
            assert!(!e.to_string().contains(word), "{patch}: {e} says {word}");
        }
    }
}

/// The trace's adaptation columns are the composition's internal state, named by vector and
/// axis, and within what the parts allow: super-twisting's integrator within its bound, the
/// adapted gain within [η_min, η_max], the integral within its clamp, the ESO's z₁ on the
/// measured velocity.
#[test]
fn the_trace_holds_the_compositions_state_by_name() {
    let expect: [(&str, &[&str]); 5] = [
        ("super_twisting", &["twist_v"]),
        ("integral_smc", &["integral"]),
        ("eso_smc", &["eso_z1", "eso_z2"]),
        ("adaptive_gain_smc", &["eta"]),
        ("terminal_smc", &[]),
    ];
    // The nets' weights as Python has always named them; SMC keeps none.
    let asmc = with(json!({"controller": "asmc_rbf"}))
        .unwrap()
        .adaptation_columns();
    assert_eq!((asmc.len(), &asmc[0][..], &asmc[14][..]), (15, "W0", "Z4"));
    assert!(with(json!({"controller": "smc"}))
        .unwrap()
        .adaptation_columns()
        .is_empty());
    for (name, vectors) in expect {
        let v = with(json!({ "controller": name, "t_end": 0.5, "record_every": 1 })).unwrap();
        let columns = v.adaptation_columns();
        let named: Vec<String> = vectors
            .iter()
            .flat_map(|n| (0..3).map(move |i| format!("{n}[{i}]")))
            .collect();
        assert_eq!(columns, named, "{name}");
        let out = v.run(true).unwrap();
        let (rows, width) = (out.trace.t.len(), columns.len());
        assert_eq!(out.trace.adaptation.len(), rows * width, "{name}");
        let column = |c: &str| -> Vec<f64> {
            let k = columns.iter().position(|n| n == c).unwrap();
            (0..rows)
                .map(|r| out.trace.adaptation[r * width + k])
                .collect()
        };
        let within = |c: &str, lo: f64, hi: f64| {
            let values = column(c);
            assert!(values.iter().all(|x| (lo..=hi).contains(x)), "{name}: {c}");
            assert!(values.iter().any(|x| *x != 0.0), "{name}: {c} moves");
        };
        match name {
            "super_twisting" => (0..3).for_each(|i| within(&format!("twist_v[{i}]"), -50.0, 50.0)),
            "integral_smc" => (0..3).for_each(|i| within(&format!("integral[{i}]"), -0.01, 0.01)),
            "adaptive_gain_smc" => (0..3).for_each(|i| within(&format!("eta[{i}]"), 5.0, 60.0)),
            "eso_smc" => {
                // z₁ follows ẋ to a small fraction of its peak (after the first samples).
                let z1 = column("eso_z1[0]");
                let vx: Vec<f64> = (0..rows).map(|r| out.trace.state[r * 6 + 3]).collect();
                let peak = vx.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let worst = z1[100..]
                    .iter()
                    .zip(&vx[100..])
                    .fold(0.0f64, |m, (z, x)| m.max((z - x).abs()));
                assert!(worst < 1e-2 * peak, "{name}: |z1 - vx| {worst} of {peak}");
            }
            _ => assert!(out.trace.adaptation.is_empty(), "{name}"),
        }
    }
}

/// The gains `tune` spans by default: each a field of the scenario's value, a vector of three.
#[test]
fn every_gain_path_is_a_per_axis_field_of_the_scenario() {
    for name in ControllerSpec::PRESETS {
        let v = with(json!({ "controller": name })).unwrap();
        let paths = v.scenario().controller.gain_paths();
        assert!(paths.len() >= 2, "{name}");
        let value = v.scenario().to_value();
        for path in paths {
            let at = path.split('.').fold(&value, |v, k| &v[k]);
            assert!(
                at.as_array()
                    .is_some_and(|a| a.len() == 3 && a.iter().all(Value::is_f64)),
                "{name}: {path} = {at}"
            );
        }
    }
    let v = with(json!({"controller": "integral_smc"})).unwrap();
    assert_eq!(
        v.scenario().controller.gain_paths(),
        [
            "controller.sliding_mode.surface.integral.lambda",
            "controller.sliding_mode.surface.integral.k_i",
            "controller.sliding_mode.surface.integral.integral_bound",
            "controller.sliding_mode.reaching.constant.eta",
        ]
    );
}
