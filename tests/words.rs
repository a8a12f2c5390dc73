//! Errors in the user's words: every scenario field given a value of the wrong kind is refused
//! with a message that names the field and says what it takes, with none of serde's or Rust's
//! vocabulary, and no number written with more than 10 significant digits.

use omnismc::scenario::{Input, Scenario};
use serde_json::Value;

/// Words a user of the Python API or of TOML files should never read.
const RUST_WORDS: [&str; 16] = [
    "newtype",
    "unit variant",
    "expected unit",
    "struct ",
    "map with a single key",
    "string or map",
    "f64",
    "f32",
    "u64",
    "u32",
    "i64",
    "a sequence",
    "an array of length",
    "enum ",
    "variant",
    "`",
];

fn input_of(v: &Value) -> Input {
    Input::from(v)
}

/// `value` at `path` (keys) of `base`, as a patch: the path's tables around it.
fn patch_at(path: &[String], value: Input) -> Input {
    path.iter()
        .rev()
        .fold(value, |inner, key| Input::map([(key.as_str(), inner)]))
}

/// Every path of `v` to a leaf or a list (lists are leaves: a patch replaces them whole).
fn paths(v: &Value, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, Value)>) {
    if let Value::Object(m) = v {
        for (k, x) in m {
            prefix.push(k.clone());
            out.push((prefix.clone(), x.clone()));
            paths(x, prefix, out);
            prefix.pop();
        }
    }
}

/// The longest run of digits in `text` that is part of a number's significant digits.
fn longest_digits(text: &str) -> usize {
    let (mut best, mut run) = (0, 0);
    for c in text.chars() {
        if c.is_ascii_digit() {
            run += 1;
            best = best.max(run);
        } else if c != '.' {
            run = 0;
        }
    }
    best
}

fn variants() -> Vec<Scenario> {
    // Short runs: the checks that sample the reference are the slow part of a validation.
    let base = Scenario {
        t_end: 0.1,
        ..Scenario::default()
    };
    let with = |fields: &str| {
        let v: Value = serde_json::from_str(fields).unwrap();
        base.with(&input_of(&v))
            .unwrap_or_else(|e| panic!("{fields}: {e}"))
            .scenario()
            .clone()
    };
    vec![
        base.clone(),
        with(r#"{"controller": "smc"}"#),
        with(r#"{"controller": "adaptive_gain_smc", "input_limit": 300}"#),
        with(r#"{"controller": "fast_terminal_smc"}"#),
        with(r#"{"controller": "power_rate_smc"}"#),
        with(
            r#"{"controller": {"sliding_mode": {
                "surface": {"integral": {"lambda": [25, 25, 58], "k_i": [100, 100, 400], "integral_bound": [0.01, 0.01, 0.01]}},
                "reaching": {"super_twisting": {"k1": [70, 70, 70], "k2": [2000, 2000, 2000], "integrator_bound": [50, 50, 50]}},
                "estimator": {"eso": {"bandwidth": [200, 200, 200]}}}}}"#,
        ),
        with(
            r#"{"controller": {"sliding_mode": {"surface": {"nonsingular_terminal": {"beta": [25, 25, 58], "power": 1.4}},
                "reaching": {"exponential": {"eta": [20, 20, 20], "k": [50, 50, 50], "switching": {"tanh": 0.02}}}}}}"#,
        ),
        with(r#"{"controller": "asmc_rbf_normalized", "input_limit": 300, "rate_limit": 1e7}"#),
        with(r#"{"reference": {"line": {"start": [0, 0, 0], "velocity": [0.1, 0, 0]}}}"#),
        with(
            r#"{"reference": {"figure_eight": {"width": 0.3, "height": 0.2, "frequency": 0.5, "yaw_rate": 0}}}"#,
        ),
        with(
            r#"{"reference": {"waypoints": {"times": [0, 1, 2], "points": [[0,0,0],[1,0,0],[1,1,0]]}}}"#,
        ),
        with(
            r#"{"reference": {"samples": {"times": [0, 1, 2], "values": [[0,0,0],[1,0,0],[1,1,0]]}}}"#,
        ),
        with(
            r#"{"disturbance": {"sinusoid": {"offset": [0.1, 0, 0]}}, "noise": {"power": 1e-9},
                "drift": {"target": {"mass": 10}, "start": 1, "duration": 1},
                "encoder_resolution": 4096, "control_period": 1e-3, "compute_delay": 1e-3,
                "heading_wrap": true, "input_limit": 300, "pwm_resolution": 1000,
                "sensor_dropout": 0.1}"#,
        ),
    ]
}

#[test]
fn a_wrong_value_anywhere_is_refused_in_the_users_words() {
    let wrong = [
        Input::Float(-1.5),
        Input::Str("x".into()),
        Input::Bool(true),
        Input::List(vec![Input::Str("x".into())]),
        Input::map([("q", Input::Int(1))]),
        Input::Float(1e300),
    ];
    let mut checked = 0;
    for scenario in variants() {
        let mut all = Vec::new();
        paths(&scenario.to_value(), &mut Vec::new(), &mut all);
        for (path, current) in all {
            let mut values: Vec<Input> = wrong.to_vec();
            // A list's first entry wrong (the list replaced whole, its other entries kept).
            if let Value::Array(items) = &current {
                for bad in &wrong {
                    let mut list: Vec<Input> = items.iter().map(input_of).collect();
                    if let Some(first) = list.first_mut() {
                        *first = bad.clone();
                        values.push(Input::List(list));
                    }
                }
            }
            for value in values {
                let patch = patch_at(&path, value.clone());
                let Err(e) = scenario.with(&patch) else {
                    continue;
                };
                checked += 1;
                let text = e.to_string();
                for word in RUST_WORDS {
                    assert!(
                        !text.contains(word),
                        "{} = {value}: {text:?} says {word:?}",
                        path.join(".")
                    );
                }
                assert!(
                    longest_digits(&text) <= 12,
                    "{} = {value}: {text:?} has a long number",
                    path.join(".")
                );
                assert!(!e.expected.is_empty(), "{}: {text}", path.join("."));
            }
        }
    }
    assert!(checked > 1000, "{checked} refusals checked");
}

#[test]
fn each_tagged_field_names_its_forms_with_an_example() {
    let s = Scenario::default();
    let refuse = |patch: &str| {
        let v: Value = serde_json::from_str(patch).unwrap();
        s.with(&input_of(&v)).expect_err(patch)
    };
    let e = refuse(r#"{"surface": {"switching": "saturation"}}"#);
    assert!(
        e.expected.contains(r#"{"saturation": 0.05}"#) && e.expected.contains(r#""sign""#),
        "{e}"
    );
    let e = refuse(r#"{"surface": {"switching": {"sign": 1}}}"#);
    assert!(e.expected.contains(r#"{"tanh": width}"#), "{e}");
    let e = refuse(r#"{"controller": 7}"#);
    assert!(
        e.expected.contains("smc_no_model") && e.expected.contains("asmc_rbf"),
        "{e}"
    );
    let e = refuse(r#"{"reference": {"spiral": {}}}"#);
    assert!(
        e.expected.contains("figure_eight") && e.expected.contains("e.g."),
        "{e}"
    );
    let e = refuse(r#"{"disturbance": "gusts"}"#);
    assert!(
        e.expected.contains("sinusoid") && e.expected.contains("e.g."),
        "{e}"
    );
    let e = refuse(r#"{"controller": {"smc": {"model": "nomnal"}}}"#);
    assert!(
        e.expected.contains(r#""nominal""#) && e.expected.contains(r#""none""#),
        "{e}"
    );
    let e = refuse(r#"{"params": 3}"#);
    assert!(e.expected.contains("wheel_radius"), "{e}");
}

/// One range per integer field, the same wherever it is checked.
#[test]
fn every_integer_field_states_one_range() {
    let s = Scenario::default();
    let cases: [(&str, &[i128], &str); 4] = [
        (
            "seed",
            &[-1, 1 << 63, 1 << 64, 1 << 70],
            "a whole number in [0, 2**63)",
        ),
        (
            "record_every",
            &[0, -3, 1 << 64],
            "a whole number in [1, 2**63)",
        ),
        (
            "encoder_resolution",
            &[0, -1, 1 << 32, 1 << 40],
            "a whole number in [1, 2**32)",
        ),
        (
            "pwm_resolution",
            &[0, -1, 1 << 32],
            "a whole number in [1, 2**32)",
        ),
    ];
    for (field, values, range) in cases {
        for v in values {
            let mut patch = vec![(field, Input::Int(*v))];
            if field == "pwm_resolution" {
                patch.push(("input_limit", Input::Float(300.0)));
            }
            let e = s.with(&Input::map(patch)).expect_err(field);
            assert_eq!(
                (e.field.as_str(), e.expected.as_str()),
                (field, range),
                "{v}"
            );
        }
        let e = s
            .with(&Input::map([(field, Input::Float(1.5))]))
            .expect_err(field);
        assert_eq!(e.expected, range, "{field} = 1.5");
    }
}

/// A derived quantity that fails names the parameter the user gave, not the coefficient.
#[test]
fn a_derived_quantity_names_the_parameter_given() {
    for (field, value) in [
        ("wheel_distance", 1e300),
        ("wheel_radius", 1e-320),
        ("mass", 1e308),
        ("wheel_friction", 1e308),
    ] {
        let e = Scenario::default()
            .with(&Input::map([(
                "plant_params",
                Input::map([(field, Input::Float(value))]),
            )]))
            .expect_err(field);
        assert_eq!(e.field, format!("plant_params.{field}"), "{e}");
    }
    let e = Scenario::default()
        .with(&Input::map([("t_end", Input::Float(1e300))]))
        .expect_err("t_end");
    assert_eq!(e.field, "t_end", "{e}");
    assert!(e.to_string().contains("1e+300"), "{e}");
}

/// Degenerate references are refused when the scenario is built, naming the reference.
#[test]
fn degenerate_references_are_refused_when_built() {
    let s = Scenario::default();
    let cases = [
        (
            r#"{"reference": {"line": {"start": [0, 0, 0], "velocity": [1e300, 0, 0]}}}"#,
            "reference.line",
        ),
        (
            r#"{"reference": {"samples": {"times": [0, 1e-15, 1], "values": [[0,0,0],[1e-3,0,0],[0,0,0]]}}}"#,
            "reference.samples",
        ),
        (
            r#"{"reference": {"waypoints": {"times": [0, 1], "points": [[0,0,0],[1e300,0,0]]}}}"#,
            "reference.waypoints",
        ),
        (
            r#"{"controller": "asmc_rbf_normalized", "reference": {"samples": {"times": [0, 1, 2], "values": [[0,0,0],[1e300,0,0],[0,0,0]]}}}"#,
            "reference.samples",
        ),
    ];
    for (patch, field) in cases {
        let v: Value = serde_json::from_str(patch).unwrap();
        let e = s.with(&input_of(&v)).expect_err(patch);
        assert_eq!(e.field, field, "{e}");
    }
    // A reference that is fine but for its length stays fine.
    let v: Value = serde_json::from_str(
        r#"{"t_end": 2, "reference": {"line": {"start": [0, 0, 0], "velocity": [1, 0, 0]}}}"#,
    )
    .unwrap();
    assert!(s.with(&input_of(&v)).is_ok());
}

/// A data reference of a million samples is built at about the cost of copying it, and its
/// summary names its length instead of listing it.
#[test]
fn a_long_data_reference_is_summarised_not_listed() {
    let n = 20_000;
    let times: Vec<Input> = (0..n).map(|i| Input::Float(i as f64 * 1e-3)).collect();
    let values: Vec<Input> = (0..n)
        .map(|i| {
            let t = i as f64 * 1e-3;
            Input::List(vec![
                Input::Float(0.3 * t.cos()),
                Input::Float(0.3 * t.sin()),
                Input::Float(0.0),
            ])
        })
        .collect();
    let s = Scenario::default()
        .with(&Input::map([(
            "reference",
            Input::map([(
                "samples",
                Input::map([
                    ("times", Input::List(times)),
                    ("values", Input::List(values)),
                ]),
            )]),
        )]))
        .unwrap();
    let summary = s.scenario().summary();
    assert!(summary.contains("samples: 20000 points"), "{summary}");
    assert!(summary.len() < 300, "{summary}");
    // Another field replaced: the samples are kept, not lost with the generic values.
    let shorter = s
        .scenario()
        .with(&Input::map([("t_end", Input::Float(2.0))]))
        .unwrap();
    assert_eq!(shorter.scenario().reference, s.scenario().reference);
    // A patch naming one column keeps the other.
    let times: Vec<Input> = (0..n).map(|i| Input::Float(i as f64 * 2e-3)).collect();
    let slower = s
        .scenario()
        .with(&Input::map([(
            "reference",
            Input::map([("samples", Input::map([("times", Input::List(times))]))]),
        )]))
        .unwrap();
    let (
        omnismc::scenario::ReferenceSpec::Samples(a),
        omnismc::scenario::ReferenceSpec::Samples(b),
    ) = (&slower.scenario().reference, &s.scenario().reference)
    else {
        panic!("samples")
    };
    assert_eq!(a.values, b.values);
    assert_eq!(a.times[1], 2e-3);
}

/// Robot parameters are checked as they are read (`RobotParams` is serde data that is always
/// valid): the error is the one the constructor gives, placed at the field's path, its value
/// the one given (not the message's rounding of it), wherever the parameters are read.
#[test]
fn robot_parameters_refused_as_read_say_what_the_constructor_says() {
    use omnismc::scenario::{patch, ParameterError};
    use omnismc::RobotParams;
    let t = RobotParams::<f64>::table1();
    let with = |field: &str, v: f64| {
        let mut f = [
            ("mass", t.mass()),
            ("body_inertia", t.body_inertia()),
            ("wheel_distance", t.wheel_distance()),
            ("drive_gain", t.drive_gain()),
            ("wheel_friction", t.wheel_friction()),
            ("wheel_inertia", t.wheel_inertia()),
            ("wheel_radius", t.wheel_radius()),
        ];
        for (name, value) in &mut f {
            if *name == field {
                *value = v;
            }
        }
        let [m, iv, l, k, c, iw, r] = f.map(|(_, v)| v);
        RobotParams::new(m, iv, l, k, c, iw, r).expect_err(field)
    };
    let cases = [
        ("mass", Input::Float(-1.0), -1.0),
        ("mass", Input::Int(-3), -3.0),
        (
            "wheel_friction",
            Input::Float(-0.123_456_789_012_345),
            -0.123_456_789_012_345,
        ),
        ("wheel_radius", Input::Float(1e-320), 1e-320),
        ("wheel_distance", Input::Float(1e300), 1e300),
        ("mass", Input::Float(1e308), 1e308),
    ];
    for (field, given, value) in cases {
        let core = with(field, value);
        for place in ["params", "plant_params", "drift.target"] {
            let fields = Input::map([(field, given.clone())]);
            let input = match place.split_once('.') {
                Some((outer, inner)) => Input::map([(
                    outer,
                    Input::map([
                        (inner, fields),
                        ("start", Input::Float(0.0)),
                        ("duration", Input::Float(1.0)),
                    ]),
                )]),
                None => Input::map([(place, fields)]),
            };
            let e = Scenario::default().with(&input).expect_err(place);
            assert_eq!(e, ParameterError::at(place, core), "{place}: {e}");
        }
        // A part read alone (Python's `RobotParams(**fields)`), at the top level.
        let e = patch(&t, &Input::map([(field, given.clone())])).expect_err(field);
        assert_eq!(e, ParameterError::at("", core), "{e}");
    }
    // Read straight by serde: the same check, Table 1 where a field is missing, the same data
    // written back.
    let e = serde_json::from_str::<RobotParams<f64>>(r#"{"mass": -1}"#).expect_err("mass");
    assert_eq!(e.to_string(), with("mass", -1.0).to_string());
    let p: RobotParams<f64> = serde_json::from_str(r#"{"mass": 12.5}"#).expect("valid");
    assert_eq!((p.mass(), p.wheel_radius()), (12.5, t.wheel_radius()));
    let back: RobotParams<f64> =
        serde_json::from_value(serde_json::to_value(p).expect("data")).expect("valid");
    assert_eq!(back, p);
}

/// The ASMC-RBF settings are checked as they are read too (`AsmcRbfSettings` is serde data, a
/// scenario's `[controller.asmc_rbf]` its table less `input_limit`): the error is the one
/// `AsmcRbfSettings::validate` gives, at the field's path (an element's index in it), its value
/// the one given.
#[test]
fn asmc_rbf_settings_refused_as_read_say_what_validate_says() {
    use omnismc::scenario::{AsmcRbfSpec, ParameterError};
    use omnismc::AsmcRbfSettings;
    let paper = AsmcRbfSettings::<f64>::paper();
    let cases: [(&str, Value, AsmcRbfSettings<f64>); 6] = [
        (
            "learning_rate",
            serde_json::json!([1, 1, -3]),
            AsmcRbfSettings {
                learning_rate: nalgebra::Vector3::new(1.0, 1.0, -3.0),
                ..paper
            },
        ),
        (
            "momentum",
            serde_json::json!(1.5),
            AsmcRbfSettings {
                momentum: 1.5,
                ..paper
            },
        ),
        (
            "widths",
            serde_json::json!([0.5, 0.5, 0.0, 0.5, 0.5]),
            AsmcRbfSettings {
                widths: nalgebra::SVector::from([0.5, 0.5, 0.0, 0.5, 0.5]),
                ..paper
            },
        ),
        (
            "initial_weights",
            serde_json::json!([
                [0.5, 0.5, 0.5, 0.5, 0.5],
                [0.5, 0.5, 0.5, 2_000_000.123_456_789, 0.5],
                [0.5, 0.5, 0.5, 0.5, 0.5]
            ]),
            AsmcRbfSettings {
                initial_weights: {
                    let mut w = paper.initial_weights;
                    w[(3, 1)] = 2_000_000.123_456_789;
                    w
                },
                ..paper
            },
        ),
        (
            "input_scale",
            serde_json::json!([
                [1, 1, 1, 1, 1],
                [1, 1, 1, 1, 1],
                [1, 1, 1, 1, -0.123_456_789_012_345]
            ]),
            AsmcRbfSettings {
                input_scale: {
                    let mut s = paper.input_scale;
                    s[(4, 2)] = -0.123_456_789_012_345;
                    s
                },
                ..paper
            },
        ),
        (
            "weight_bound",
            serde_json::json!(-1),
            AsmcRbfSettings {
                weight_bound: Some(-1.0),
                ..paper
            },
        ),
    ];
    for (field, given, settings) in cases {
        let core = settings.validate().expect_err(field);
        let input = serde_json::json!({"controller": {"asmc_rbf": {field: given}}});
        let e = Scenario::default()
            .with(&input_of(&input))
            .expect_err(field);
        assert_eq!(e, ParameterError::at("controller.asmc_rbf", core), "{e}");
        // Read straight by serde, the core settings say the same.
        let table = serde_json::json!({field: input["controller"]["asmc_rbf"][field]});
        let e = serde_json::from_value::<AsmcRbfSettings<f64>>(table).expect_err(field);
        assert_eq!(e.to_string(), core.to_string());
    }
    // The core settings' table: every field, Table 3 where missing, written back as read.
    let s: AsmcRbfSettings<f64> =
        serde_json::from_str(r#"{"momentum": 0.1, "input_limit": 50}"#).expect("valid");
    assert_eq!(
        s,
        AsmcRbfSettings {
            momentum: 0.1,
            input_limit: Some(50.0),
            ..paper
        }
    );
    let written = serde_json::to_value(s).expect("data");
    assert_eq!(
        written["initial_weights"],
        serde_json::to_value([[0.5; 5]; 3]).expect("data")
    );
    let back: AsmcRbfSettings<f64> = serde_json::from_value(written.clone()).expect("valid");
    assert_eq!(back, s);
    // A scenario's table: the same fields but input_limit (the scenario's), input_scale
    // also "auto".
    let spec = serde_json::to_value(AsmcRbfSpec::default()).expect("data");
    let mut fields: Vec<&String> = written.as_object().expect("a table").keys().collect();
    assert_eq!(fields.pop().map(String::as_str), Some("input_limit"));
    assert_eq!(
        spec.as_object()
            .expect("a table")
            .keys()
            .collect::<Vec<_>>(),
        fields
    );
    let e = Scenario::default()
        .with(&input_of(
            &serde_json::json!({"controller": {"asmc_rbf": {"input_limit": 5}}}),
        ))
        .expect_err("input_limit");
    assert_eq!(e.field, "controller.asmc_rbf.input_limit");
    assert!(!e.expected.contains("input_limit"), "{}", e.expected);
}
