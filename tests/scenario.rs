//! The scenario layer itself: presets, validation of every field, override rules, serde and
//! TOML round trips, unknown keys refused at every depth, every example file loads.

use omnismc::scenario::{
    ControllerSpec, Input, InputScale, ParameterError, ReferenceSpec, Scenario, PAPER_SCENARIOS,
};

fn f(x: f64) -> Input {
    Input::Float(x)
}

fn list(xs: &[f64]) -> Input {
    Input::List(xs.iter().map(|x| Input::Float(*x)).collect())
}

fn map<const N: usize>(entries: [(&str, Input); N]) -> Input {
    Input::map(entries)
}

fn err(patch: Input) -> ParameterError {
    match Scenario::default().with(&patch) {
        Ok(_) => panic!("accepted {patch}"),
        Err(e) => e,
    }
}

#[test]
fn presets_validate_and_differ() {
    for name in PAPER_SCENARIOS {
        for c in ControllerSpec::PRESETS {
            let v = Scenario::paper(name, c).unwrap();
            assert_eq!(v.scenario().name, name);
            assert_eq!(v.start_state(), [0.3, 0.0, 0.0, 0.0, 0.0, 0.0]);
        }
    }
    let n = Scenario::paper("noise", "asmc_rbf_normalized").unwrap();
    let s = n.scenario();
    assert!(s.noise.is_some() && s.disturbance.is_none() && s.drift.is_none());
    let ControllerSpec::AsmcRbf(a) = s.controller else {
        panic!()
    };
    assert_eq!(a.input_scale, InputScale::Auto);
    assert_eq!(a.settings.weight_bound, Some(100.0));
    assert!(Scenario::paper("circle", "smc").unwrap_err().field == "scenario");
    assert!(Scenario::paper("nominal", "pid").unwrap_err().field == "controller");
}

#[test]
fn every_field_is_validated_and_named() {
    let cases: Vec<(Input, &str)> = vec![
        (map([("dt", f(0.0))]), "dt"),
        (map([("t_end", f(-1.0))]), "t_end"),
        (map([("t_end", f(f64::NAN))]), "t_end"),
        (map([("control_period", f(1.5e-4))]), "control_period"),
        (map([("initial_state", list(&[0.0; 5]))]), "initial_state"),
        (
            map([("initial_state", list(&[2e6, 0.0, 0.0, 0.0, 0.0, 0.0]))]),
            "initial_state[0]",
        ),
        (map([("params", map([("mass", f(-1.0))]))]), "params.mass"),
        (
            map([("plant_params", map([("wheel_radius", f(0.0))]))]),
            "plant_params.wheel_radius",
        ),
        (
            map([("params", map([("wheel_distance", f(1e300))]))]),
            "params.wheel_distance",
        ),
        (
            map([(
                "drift",
                map([
                    ("target", map([])),
                    ("start", f(-1.0)),
                    ("duration", f(1.0)),
                ]),
            )]),
            "drift.start",
        ),
        (
            map([("drift", map([("start", f(1.0)), ("duration", f(1.0))]))]),
            "drift.target",
        ),
        (
            map([(
                "disturbance",
                map([("sinusoid", map([("frequency", list(&[1.0, -1.0, 0.0]))]))]),
            )]),
            "disturbance.sinusoid.frequency[1]",
        ),
        (map([("noise", map([("power", f(-1.0))]))]), "noise.power"),
        (
            map([("noise", map([("power", f(1.0)), ("sample_time", f(0.0))]))]),
            "noise.sample_time",
        ),
        (map([("seed", Input::Int(-1))]), "seed"),
        (map([("seed", Input::Int(1 << 63))]), "seed"),
        (
            map([("surface", map([("eta", list(&[1.0, -1.0, 1.0]))]))]),
            "surface.eta[1]",
        ),
        (
            map([("surface", map([("lambda", list(&[0.0, 1.0, 1.0]))]))]),
            "surface.lambda[0]",
        ),
        (
            map([("surface", map([("switching", map([("tanh", f(0.0))]))]))]),
            "surface.switching.tanh",
        ),
        (
            map([("surface", map([("switching", Input::from("sat"))]))]),
            "surface.switching",
        ),
        (
            map([(
                "controller",
                map([("asmc_rbf", map([("widths", list(&[0.0; 5]))]))]),
            )]),
            "controller.asmc_rbf.widths[0]",
        ),
        (
            map([(
                "controller",
                map([("asmc_rbf", map([("momentum", f(-0.1))]))]),
            )]),
            "controller.asmc_rbf.momentum",
        ),
        (
            map([(
                "controller",
                map([(
                    "asmc_rbf",
                    map([("learning_rate", list(&[1.0, 1.0, -1.0]))]),
                )]),
            )]),
            "controller.asmc_rbf.learning_rate[2]",
        ),
        (
            map([(
                "controller",
                map([("asmc_rbf", map([("weight_bound", f(0.0))]))]),
            )]),
            "controller.asmc_rbf.weight_bound",
        ),
        (
            map([(
                "controller",
                map([("asmc_rbf", map([("input_scale", Input::from("automatic"))]))]),
            )]),
            "controller.asmc_rbf.input_scale",
        ),
        (
            map([(
                "controller",
                map([("smc", map([("model", Input::from("full"))]))]),
            )]),
            "controller.smc.model",
        ),
        (map([("controller", Input::from("pid"))]), "controller"),
        (
            map([("reference", map([("circle", map([("radius", f(0.0))]))]))]),
            "reference.circle.radius",
        ),
        (
            map([(
                "reference",
                map([("line", map([("start", list(&[0.0; 3]))]))]),
            )]),
            "reference.line.velocity",
        ),
        (
            map([(
                "reference",
                map([(
                    "samples",
                    map([
                        ("times", list(&[0.0, 2.0, 1.0])),
                        ("values", Input::List(vec![list(&[0.0; 3]); 3])),
                    ]),
                )]),
            )]),
            "reference.samples.times",
        ),
        (
            map([("metrics", map([("settling_band", f(0.0))]))]),
            "metrics.settling_band",
        ),
        (map([("record_every", Input::Int(0))]), "record_every"),
        (map([("record_every", f(2.0))]), "record_every"),
        (map([("state_bound", f(0.0))]), "state_bound"),
        (map([("input_limit", f(10.0))]), "input_limit"),
        (map([("rate_limit", f(1.0))]), "rate_limit"),
        (map([("name", f(1.0))]), "name"),
        // A list is never read as a table (serde would take it positionally).
        (map([("params", list(&[1.0, 2.0]))]), "params"),
        (
            map([("drift", Input::List(vec![map([]), f(1.0), f(1.0)]))]),
            "drift",
        ),
        (
            map([("reference", map([("circle", list(&[0.5]))]))]),
            "reference.circle",
        ),
        (Input::List(vec![]), ""),
    ];
    for (patch, field) in cases {
        let e = err(patch.clone());
        assert_eq!(e.field, field, "{patch}: {e}");
        assert!(!e.expected.is_empty());
    }
}

#[test]
fn typos_are_refused_at_every_depth_with_the_valid_keys() {
    for (patch, field, known) in [
        (map([("t_ned", f(1.0))]), "t_ned", "t_end"),
        (
            map([("params", map([("mas", f(1.0))]))]),
            "params.mas",
            "mass",
        ),
        (
            map([("reference", map([("circle", map([("radus", f(1.0))]))]))]),
            "reference.circle.radus",
            "radius",
        ),
        (
            map([("reference", map([("spiral", map([]))]))]),
            "reference.spiral",
            "figure_eight",
        ),
        (
            map([(
                "drift",
                map([
                    ("target", map([("mass", f(1.0))])),
                    ("start", f(1.0)),
                    ("duration", f(1.0)),
                    ("durration", f(1.0)),
                ]),
            )]),
            "drift.durration",
            "duration",
        ),
        (
            map([("controller", map([("asmc_rbf", map([("widht", f(1.0))]))]))]),
            "controller.asmc_rbf.widht",
            "widths",
        ),
        (
            map([("surface", map([("etta", f(1.0))]))]),
            "surface.etta",
            "eta",
        ),
        (
            map([("metrics", map([("steady_state", f(1.0))]))]),
            "metrics.steady_state",
            "steady_state_from",
        ),
    ] {
        let e = err(patch);
        assert_eq!(e.field, field, "{e}");
        assert!(e.expected.contains(known), "{e}");
    }
}

#[test]
fn override_rules() {
    let base = Scenario::paper("nominal", "asmc_rbf").unwrap();
    // A set value survives later overrides of other fields, and of the same table.
    let a = base
        .scenario()
        .with(&map([(
            "controller",
            map([("asmc_rbf", map([("learning_rate", list(&[2.0; 3]))]))]),
        )]))
        .unwrap();
    let b = a
        .scenario()
        .with(&map([(
            "controller",
            map([("asmc_rbf", map([("momentum", f(0.1))]))]),
        )]))
        .unwrap();
    let ControllerSpec::AsmcRbf(s) = b.scenario().controller else {
        panic!()
    };
    assert_eq!(
        (s.settings.learning_rate, s.settings.momentum),
        (nalgebra::Vector3::repeat(2.0), 0.1)
    );
    // A preset name replaces the controller, settings and all.
    let c = b
        .scenario()
        .with(&map([("controller", Input::from("asmc_rbf"))]))
        .unwrap();
    assert_eq!(
        c.scenario().controller,
        ControllerSpec::preset("asmc_rbf").unwrap()
    );
    // Switching the reference's kind replaces it; the same kind merges.
    let line = base
        .scenario()
        .with(&map([(
            "reference",
            map([(
                "line",
                map([
                    ("start", list(&[0.0; 3])),
                    ("velocity", list(&[0.1, 0.0, 0.0])),
                ]),
            )]),
        )]))
        .unwrap();
    assert!(matches!(line.scenario().reference, ReferenceSpec::Line(_)));
    let r = base
        .scenario()
        .with(&map([(
            "reference",
            map([("circle", map([("radius", f(0.5))]))]),
        )]))
        .unwrap();
    let ReferenceSpec::Circle(c) = r.scenario().reference else {
        panic!()
    };
    assert_eq!((c.radius, c.frequency), (0.5, 1.0));
    // None unsets an optional field; the switching function is one value, never a guess.
    let sat = base
        .scenario()
        .with(&map([(
            "surface",
            map([("switching", map([("saturation", f(0.05))]))]),
        )]))
        .unwrap();
    let back = sat
        .scenario()
        .with(&map([(
            "surface",
            map([("switching", Input::from("sign"))]),
        )]))
        .unwrap();
    assert_eq!(back.scenario().surface, base.scenario().surface);
    let bounded = base
        .scenario()
        .with(&map([
            ("input_limit", f(60.0)),
            ("initial_state", list(&[0.3, 0.0, 0.0, 0.0, 0.0, 0.0])),
        ]))
        .unwrap();
    let unset = bounded
        .scenario()
        .with(&map([
            ("input_limit", Input::Null),
            ("initial_state", Input::Null),
        ]))
        .unwrap();
    assert_eq!(unset, base);
}

#[test]
fn value_and_toml_round_trips_are_exact() {
    let rich = Scenario::paper("varying", "asmc_rbf_normalized")
        .unwrap()
        .scenario()
        .with(&map([
            ("t_end", f(0.7)),
            ("metrics", map([("steady_state_from", f(0.2))])),
            ("seed", Input::Int(i64::MAX.into())),
            ("input_limit", f(300.0)),
            ("noise", map([("power", f(1e-7)), ("sample_time", f(0.01))])),
            (
                "disturbance",
                map([(
                    "sinusoid",
                    map([("phase", list(&[0.1 + 0.2, 1e-300, -3.0]))]),
                )]),
            ),
            (
                "reference",
                map([(
                    "samples",
                    map([
                        ("times", list(&[0.0, 0.3, 1.0])),
                        (
                            "values",
                            Input::List(vec![
                                list(&[0.1, 0.0, 0.0]),
                                list(&[0.2, 0.1, 0.3]),
                                list(&[0.0, 0.2, 0.1]),
                            ]),
                        ),
                    ]),
                )]),
            ),
        ]))
        .unwrap();
    for v in [Scenario::default().validate().unwrap(), rich.clone()] {
        let s = v.scenario();
        let again = Scenario::from_input(&Input::from(&s.to_value())).unwrap();
        assert_eq!(&again, &v);
        let text = s.to_toml();
        let back = Scenario::from_toml(&text).unwrap();
        assert_eq!(back.scenario(), s, "{text}");
        assert_eq!(back.run(false).unwrap(), v.run(false).unwrap());
    }
    // Leaving an optional field out is the same as None: weight_bound and input_scale keep
    // their values through TOML.
    let none = Scenario::default()
        .with(&map([(
            "controller",
            map([(
                "asmc_rbf",
                map([
                    ("input_scale", Input::from("auto")),
                    ("weight_bound", Input::Null),
                ]),
            )]),
        )]))
        .unwrap();
    assert_eq!(
        Scenario::from_toml(&none.scenario().to_toml()).unwrap(),
        none
    );
}

#[test]
fn broken_toml_is_a_parameter_error() {
    for (text, field) in [
        ("dt = [", ""),
        ("[params]\ngravity = 9.8", "params.gravity"),
        ("t_end = -1.0", "t_end"),
        ("controller = 'pid'", "controller"),
        ("t_end = inf", "t_end"),
        ("when = 1979-05-27", "when"),
    ] {
        let e = Scenario::from_toml(text).unwrap_err();
        assert_eq!(e.field, field, "{text}: {e}");
    }
}

#[test]
fn every_example_file_loads() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            let (s, _) = Scenario::from_toml_with(&text, &["sweep", "tune"])
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(s.config().steps() > 0);
            n += 1;
        }
    }
    assert!(n >= 5, "{n} example files");
}

fn valid(patch: Input) -> omnismc::scenario::ValidScenario {
    Scenario::default()
        .with(&patch)
        .unwrap_or_else(|e| panic!("{patch}: {e}"))
}

#[test]
fn values_that_would_break_the_controller_are_refused_by_name() {
    for (patch, field) in [
        // The controller inverts B: a radius whose 1/b1 overflows is refused for the model too.
        (
            map([("params", map([("wheel_radius", f(1e-319))]))]),
            "params.wheel_radius",
        ),
        (
            map([(
                "noise",
                map([("power", f(1.0)), ("sample_time", f(5e-324))]),
            )]),
            "noise.sample_time",
        ),
        (
            map([(
                "controller",
                map([("asmc_rbf", map([("leakage", f(1e300))]))]),
            )]),
            "controller.asmc_rbf.leakage",
        ),
        (
            map([(
                "reference",
                map([(
                    "waypoints",
                    map([
                        ("times", list(&[0.0, 1e-300])),
                        (
                            "points",
                            Input::List(vec![list(&[0.0; 3]), list(&[1.0, 0.0, 0.0])]),
                        ),
                    ]),
                )]),
            )]),
            "reference.waypoints.times",
        ),
        (
            map([
                ("controller", Input::from("asmc_rbf_normalized")),
                ("initial_state", list(&[0.0; 6])),
                (
                    "reference",
                    map([(
                        "circle",
                        map([("radius", f(1e300)), ("frequency", f(1e200))]),
                    )]),
                ),
            ]),
            "reference.circle",
        ),
    ] {
        let e = err(patch.clone());
        assert_eq!(e.field, field, "{patch}: {e}");
    }
    // Too many steps is named as such, on dt.
    let e = err(map([("dt", f(1e-300)), ("control_period", f(1e-300))]));
    assert_eq!(e.field, "dt");
    assert!(e.expected.contains("1e15"), "{e}");
}

#[test]
fn an_empty_metric_window_is_nan_not_perfect() {
    let short = valid(map([("t_end", f(1.0))])).run(false).unwrap();
    let m = short.metrics;
    assert!(m.steady_state_error.is_nan() && m.steady_state_yaw_error.is_nan());
    assert!(m
        .steady_state_rmse
        .iter()
        .chain(&m.sliding_max)
        .chain(&m.sliding_rms)
        .all(|v| v.is_nan()));
    assert!(m.rmse.iter().all(|v| v.is_finite()) && m.settling_time.is_finite());
}

#[test]
fn a_stopped_run_ends_with_interrupted_and_keeps_its_trace() {
    let v = valid(map([("t_end", f(10.0))]));
    let control = omnismc::scenario::RunControl::default();
    control.stop();
    let out = v.run_with(true, &control).unwrap();
    match out.error {
        Some(omnismc::Error::Interrupted { step, .. }) => {
            assert!(step < 2 * omnismc::CHECK_EVERY);
            assert!(!out.trace.is_empty() && control.steps_done() >= omnismc::CHECK_EVERY);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn feasibility_finds_the_true_peaks_whatever_the_horizon() {
    let short = valid(map([])).feasibility();
    let long = valid(map([("t_end", f(1000.0))])).feasibility();
    // The circle's feed-forward peaks near 45.5 and 301/s on the Table 1 model.
    for need in [short, long] {
        assert!((need.peak_input - 45.5).abs() < 0.5, "{need:?}");
        assert!((need.peak_rate - 301.0).abs() < 5.0, "{need:?}");
    }
    assert_eq!(
        err(map([("t_end", f(1000.0)), ("rate_limit", f(250.0))])).field,
        "rate_limit"
    );
    // A heavier true plant than the model: accepted (the model says it fits), flagged tight.
    let heavy = valid(map([
        (
            "plant_params",
            map([("mass", f(20.0)), ("wheel_friction", f(0.5))]),
        ),
        ("input_limit", f(60.0)),
    ]));
    let need = heavy
        .tight_limits()
        .expect("the true plant needs more than the limit");
    assert!(
        need.margin.unwrap() > 1.25 && need.plant_margin.unwrap() < 1.0,
        "{need:?}"
    );
    assert!(valid(map([("input_limit", f(60.0))]))
        .tight_limits()
        .is_none());
}

#[cfg(feature = "parallel")]
#[test]
fn a_batch_whose_traces_together_do_not_fit_is_refused() {
    let one = valid(map([("t_end", f(100.0)), ("record_every", Input::Int(1))]));
    let many = vec![one; 11]; // 11 × 1e6 rows > 1e7
    match omnismc::scenario::run_batch(
        &many,
        Some(1),
        true,
        &Default::default(),
        omnismc::scenario::Precision::default(),
    ) {
        Err(omnismc::scenario::BatchError::Refused(e)) => {
            assert!(e.to_string().contains("record_every"))
        }
        other => panic!("{:?}", other.map(|v| v.len())),
    }
}

#[test]
fn a_valid_scenarios_with_skips_only_the_checks_its_patch_cannot_change() {
    let base = Scenario::paper("nominal", "asmc_rbf").unwrap();
    let draw = map([
        ("seed", Input::Int(7)),
        ("plant_params", map([("mass", f(11.0))])),
    ]);
    // The same scenario as from the settings, and the same run, bit for bit.
    let fast = base.with(&draw).unwrap();
    let slow = base.scenario().with(&draw).unwrap();
    assert_eq!(fast, slow);
    let short = map([("t_end", f(0.3))]);
    let (a, b) = (
        fast.with(&short).unwrap().run(false).unwrap(),
        slow.with(&short).unwrap().run(false).unwrap(),
    );
    assert_eq!(
        a.metrics.steady_state_error.to_bits(),
        b.metrics.steady_state_error.to_bits()
    );
    assert_eq!(a.metrics.iae, b.metrics.iae);
    // What the reference's check depends on (the reference, the horizon, the state bound) is
    // checked again when a patch moves it: refused as from the settings, by the same field.
    let big = map([("reference", map([("circle", map([("radius", f(1e6))]))]))]);
    for patch in [big, map([("state_bound", f(0.5))])] {
        let fast = base.with(&patch).expect_err("refused");
        let slow = base.scenario().with(&patch).expect_err("refused");
        assert_eq!(fast.to_string(), slow.to_string());
        assert!(fast.field.starts_with("reference"), "{fast}");
    }
}
