//! What firmware needs of the controllers and what the software-in-the-loop scenario fields do:
//! the NaN guard, output clipping, the wrapped heading error, input scales without `std`, the
//! computation delay, PWM quantisation, encoders, wrapped yaw and lost samples.

use nalgebra::Vector3;
use omnismc::scenario::{Input, Scenario};
use omnismc::{
    AsmcRbf, AsmcRbfSettings, Circle, ClosedLoop, Controller, ModelCompensation, Plant,
    RobotParams, Sample, SimConfig, Smc, State, Status, Trajectory,
};

fn map<const N: usize>(entries: [(&str, Input); N]) -> Input {
    Input::map(entries)
}

fn start() -> State<f64> {
    let p = Circle::<f64>::paper().sample(0.0).position;
    State::from([p.x, p.y, p.z, 0.0, 0.0, 0.0])
}

#[test]
fn a_non_finite_measurement_holds_the_last_output_and_adapts_nothing() {
    let r = Circle::<f64>::paper().sample(0.1);
    let good = State::from([0.29, 0.02, -0.05, 0.1, 1.8, -0.6]);
    let controllers: [&mut dyn Controller<f64>; 2] = [
        &mut Smc::paper(ModelCompensation::Nominal),
        &mut AsmcRbf::paper().unwrap(),
    ];
    for c in controllers {
        // Before any good sample: zero output, never NaN.
        let mut bad = good;
        bad[4] = f64::NAN;
        let first = c.sample(0.0, &bad, &r, 1e-3);
        assert_eq!(first.status(), Status::HeldLast);
        assert_eq!(first.u, Vector3::zeros());
        let ok = c.sample(0.0, &good, &r, 1e-3);
        assert_eq!(ok.status(), Status::Ok);
        let weights = c.adaptation().to_vec();
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..6 {
                let mut bad = good;
                bad[i] = v;
                let held = c.sample(0.001, &bad, &r, 1e-3);
                assert_eq!(held.status(), Status::HeldLast);
                assert_eq!(held.u, ok.u, "component {i} = {v}");
                assert_eq!(
                    c.adaptation(),
                    &weights[..],
                    "no adaptation on a refused sample"
                );
            }
        }
        let mut bad_ref = r;
        bad_ref.acceleration.x = f64::NAN;
        assert_eq!(c.sample(0.001, &good, &bad_ref, 1e-3).u, ok.u);
        c.reset();
        assert_eq!(c.sample(0.0, &bad, &r, 1e-3).u, Vector3::zeros());
    }
}

#[test]
fn every_controller_clips_its_output() {
    let r = Circle::<f64>::paper().sample(0.0);
    let far = State::from([1.0, -1.0, 0.5, 0.0, 0.0, 0.0]);
    let smc = Smc::paper(ModelCompensation::Nominal);
    let free = {
        let mut c = smc;
        c.sample(0.0, &far, &r, 1e-3).u
    };
    assert!(free.amax() > 50.0, "the test needs a large input: {free}");
    let mut clipped = smc.with_input_limit(50.0).unwrap();
    let u = clipped.sample(0.0, &far, &r, 1e-3).u;
    assert!(u.amax() <= 50.0 && u.amax() == 50.0, "{u}");
    assert!(smc.with_input_limit(-1.0).is_err() && smc.with_input_limit(f64::NAN).is_err());
    let settings = AsmcRbfSettings {
        input_limit: Some(50.0),
        ..AsmcRbfSettings::paper()
    };
    let mut a = AsmcRbf::new(RobotParams::table1(), Default::default(), settings).unwrap();
    assert!(a.sample(0.0, &far, &r, 1e-3).u.amax() <= 50.0);
}

#[test]
fn the_heading_error_is_taken_the_short_way_round() {
    let r = Circle::<f64>::paper().sample(3.0); // φ_d = −0.6π
    let c = Smc::<f64>::paper(ModelCompensation::Nominal);
    let mut x = State::from([r.position.x, r.position.y, 0.0, 0.0, 0.0, 0.0]);
    for turns in [-3.0, -1.0, 0.0, 1.0, 5.0] {
        x[2] = r.position.z + 0.01 + turns * std::f64::consts::TAU;
        let (e, _, _) = c.surface().errors(&x, &r);
        assert!((e.z - 0.01).abs() < 1e-9, "{turns} turns: e_φ = {}", e.z);
    }
}

#[test]
fn input_scales_need_no_std_and_agree_in_f32() {
    let r64 = Circle::<f64>::paper();
    let r32 = Circle::<f32>::paper();
    let s64 = AsmcRbfSettings::operating_ranges(&r64, 5.0);
    let s32 = AsmcRbfSettings::operating_ranges(&r32, 5.0f32);
    let sc = Scenario::default().validate().unwrap();
    assert_eq!(
        s64,
        sc.input_ranges(),
        "the scenario's auto scales are these"
    );
    for (a, b) in s64.iter().zip(s32.iter()) {
        assert!((a - f64::from(*b)).abs() <= 1e-5 * a.abs(), "{a} vs {b}");
    }
    // Position peaks: 0.3 m, 0.3 m and the heading's |−0.2π · 5| = π rad.
    assert!((s64[(2, 0)] - 0.3).abs() < 1e-9 && (s64[(2, 2)] - std::f64::consts::PI).abs() < 1e-9);
}

/// Records the delivered input at every step.
struct Inputs(Vec<(u64, bool, Vector3<f64>)>);

impl omnismc::Recorder<f64> for Inputs {
    fn record(&mut self, s: &Sample<'_, f64>) {
        self.0.push((s.step, s.control_sample, s.diagnostics.u));
    }
}

fn inputs(config: &SimConfig<f64>) -> Vec<(u64, bool, Vector3<f64>)> {
    let mut rec = Inputs(Vec::new());
    ClosedLoop::new(
        Plant::new(RobotParams::table1()),
        Smc::paper(ModelCompensation::Nominal),
        Circle::paper(),
    )
    .run(&start(), config, &mut rec)
    .unwrap();
    rec.0
}

#[test]
fn a_computation_delay_applies_each_output_that_much_later() {
    let base = SimConfig::new(1e-4, 0.05, 1e-3).unwrap();
    let now = inputs(&base);
    for delay_steps in [1u64, 4, 10] {
        let delayed = inputs(&base.with_compute_delay(1e-4 * delay_steps as f64).unwrap());
        // Zero until the first output lands, then each sample's output from `delay` on.
        for (k, _, u) in &delayed[..delay_steps as usize] {
            assert_eq!(*u, Vector3::zeros(), "step {k}");
        }
        let (_, _, first) = now[0];
        assert_eq!(
            delayed[delay_steps as usize].2, first,
            "delay {delay_steps}"
        );
        // Changes happen only `delay` steps after a control sample.
        for w in delayed.windows(2) {
            if w[1].2 != w[0].2 {
                assert_eq!(w[1].0 % 10, delay_steps % 10, "change at step {}", w[1].0);
            }
        }
    }
    for bad in [-1e-4, 1.5e-4, 1.1e-3, f64::NAN] {
        let e = base.with_compute_delay(bad).unwrap_err();
        assert!(format!("{e}").contains("compute_delay"), "{bad}: {e}");
    }
}

#[test]
fn pwm_quantises_the_delivered_input() {
    let config = SimConfig::new(1e-4, 0.05, 1e-4)
        .unwrap()
        .with_actuator_limits(Some(250.0), None)
        .unwrap()
        .with_input_quantum(250.0 / 1000.0)
        .unwrap();
    for (_, _, u) in inputs(&config) {
        for v in u.iter() {
            let steps = v / 0.25;
            assert!(
                (steps - steps.round()).abs() < 1e-9 && v.abs() <= 250.0,
                "{v}"
            );
        }
    }
}

fn run(patch: Input) -> omnismc::scenario::Outcome {
    let s = Scenario::default()
        .with(&patch)
        .unwrap_or_else(|e| panic!("{patch}: {e}"));
    let out = s.run(true).unwrap();
    assert!(out.error.is_none(), "{patch}: {:?}", out.error);
    out
}

#[test]
fn firmware_operating_point_tracks_within_the_bounds() {
    // 1 kHz control, 1 ms delay, 4096-count encoders, wrapped yaw; 5.5 s, so that the
    // reference heading (−0.2π rad/s) passes −π by 0.1π rather than reaching it at the end.
    for preset in ["smc", "asmc_rbf_normalized"] {
        let out = run(map([
            ("controller", Input::from(preset)),
            ("t_end", Input::Float(5.5)),
            ("control_period", Input::Float(1e-3)),
            ("compute_delay", Input::Float(1e-3)),
            ("encoder_resolution", Input::Int(4096)),
            ("heading_wrap", Input::Bool(true)),
        ]));
        let m = out.metrics;
        assert!(
            m.steady_state_error <= 1e-3,
            "{preset}: {} m",
            m.steady_state_error
        );
        assert!(
            m.steady_state_yaw_error <= 1e-2,
            "{preset}: {} rad",
            m.steady_state_yaw_error
        );
        // The measured yaw is wrapped; the true one is not.
        let yaw: Vec<f64> = out.trace.measured.chunks(3).map(|p| p[2]).collect();
        assert!(yaw.iter().all(|y| y.abs() <= std::f64::consts::PI));
        assert!(out
            .trace
            .state
            .chunks(6)
            .any(|x| x[2] < -std::f64::consts::PI));
    }
}

#[test]
fn coarse_encoders_and_a_slow_observer_cost_tracking() {
    let at = |resolution: i128, bandwidth: f64| {
        run(map([
            ("controller", Input::from("smc")),
            ("control_period", Input::Float(1e-3)),
            ("encoder_resolution", Input::Int(resolution)),
            ("encoder_bandwidth", Input::Float(bandwidth)),
            ("t_end", Input::Float(3.0)),
        ]))
        .metrics
        .steady_state_error
    };
    let fine = at(65536, 1000.0);
    assert!(at(256, 1000.0) > 2.0 * fine, "quantisation");
    assert!(at(65536, 150.0) > 2.0 * fine, "observer lag");
}

#[test]
fn lost_samples_are_held_and_seeded() {
    let patch = |seed: i128| {
        map([
            ("controller", Input::from("smc")),
            ("control_period", Input::Float(1e-3)),
            ("sensor_dropout", Input::Float(0.2)),
            ("seed", Input::Int(seed)),
            ("record_every", Input::Int(1)),
        ])
    };
    let a = run(patch(3));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let again = run(patch(3));
    assert!(
        bits(&a.trace.measured) == bits(&again.trace.measured)
            && a.trace.state == again.trace.state,
        "same seed, same run"
    );
    assert_ne!(a.trace.control, run(patch(4)).trace.control);
    let samples = a.trace.t.len() / 10;
    let lost = a
        .trace
        .measured
        .chunks(3)
        .step_by(10)
        .filter(|p| p[0].is_nan())
        .count();
    let rate = lost as f64 / samples as f64;
    assert!((0.15..0.25).contains(&rate), "lost {lost} of {samples}");
    assert!(a.trace.control.iter().all(|u| u.is_finite()));
    // One sample in five lost and held: still tracking to a few millimetres.
    let e = a.metrics.steady_state_error;
    assert!(e < 3e-3, "{e}");
}

#[test]
fn sil_fields_default_to_the_ideal_loop_and_are_validated_by_name() {
    let ideal = run(map([]));
    let unwrapped = run(map([("heading_wrap", Input::Bool(false))]));
    assert!(ideal == unwrapped, "heading_wrap = false is the default");
    for (patch, field) in [
        (
            map([("compute_delay", Input::Float(2e-4))]),
            "compute_delay",
        ),
        (map([("pwm_resolution", Input::Int(100))]), "pwm_resolution"),
        (
            map([
                ("input_limit", Input::Float(300.0)),
                ("pwm_resolution", Input::Int(0)),
            ]),
            "pwm_resolution",
        ),
        (
            map([("sensor_dropout", Input::Float(1.0))]),
            "sensor_dropout",
        ),
        (
            map([("sensor_dropout", Input::Float(-0.1))]),
            "sensor_dropout",
        ),
        (
            map([("encoder_resolution", Input::Int(0))]),
            "encoder_resolution",
        ),
        (
            map([("encoder_resolution", Input::Int(-5))]),
            "encoder_resolution",
        ),
        (
            map([("encoder_bandwidth", Input::Float(100.0))]),
            "encoder_bandwidth",
        ),
        (
            map([
                ("encoder_resolution", Input::Int(4096)),
                ("encoder_bandwidth", Input::Float(0.0)),
            ]),
            "encoder_bandwidth",
        ),
    ] {
        match Scenario::default().with(&patch) {
            Ok(_) => panic!("accepted {patch}"),
            Err(e) => assert_eq!(e.field, field, "{patch}: {e}"),
        }
    }
    // A wrapped yaw alone changes nothing the controller computes (its heading error is taken
    // modulo 2π): the same tracking to rounding.
    let wrapped = run(map([("heading_wrap", Input::Bool(true))]));
    let (a, b) = (
        ideal.metrics.steady_state_error,
        wrapped.metrics.steady_state_error,
    );
    assert!((a - b).abs() <= 1e-3 * a, "{a} vs {b}");
}

#[test]
fn a_start_a_whole_turn_off_is_on_track() {
    // The controller and the metrics take the heading error modulo 2π: a robot started one
    // turn away from the reference's heading is already on it, and is not turned round.
    let turned = run(map([
        ("controller", Input::from("smc")),
        (
            "initial_state",
            Input::List(
                [0.3, 0.0, std::f64::consts::TAU, 0.0, 0.0, 0.0]
                    .map(Input::Float)
                    .to_vec(),
            ),
        ),
    ]));
    let plain = run(map([("controller", Input::from("smc"))]));
    let (a, b) = (
        turned.metrics.steady_state_yaw_error,
        plain.metrics.steady_state_yaw_error,
    );
    assert!(a < 1e-4 && (a - b).abs() < 1e-6, "{a} vs {b}");
    assert!(turned.metrics.rmse[2] < 1e-2, "{:?}", turned.metrics.rmse);
}

/// A start that moves is seen moving: the encoder observer starts its speeds from the first
/// counts' difference, as firmware does, so the sliding variable is that of a perfect sensor
/// (to the encoders' resolution) from the second control sample, not after a ~28-sample ramp.
#[test]
fn a_moving_start_is_seen_moving_by_the_encoders() {
    let r = Circle::<f64>::paper().sample(0.0);
    let moving = [
        r.position.x,
        r.position.y,
        r.position.z,
        r.velocity.x,
        r.velocity.y,
        r.velocity.z,
    ];
    let patch = |encoders: bool| {
        let mut fields = vec![
            ("controller", Input::from("smc")),
            ("t_end", Input::Float(0.05)),
            ("control_period", Input::Float(1e-3)),
            ("record_every", Input::Int(10)),
            (
                "initial_state",
                Input::List(moving.iter().map(|v| Input::Float(*v)).collect()),
            ),
        ];
        if encoders {
            fields.push(("encoder_resolution", Input::Int(4096)));
        }
        map_vec(fields)
    };
    let (perfect, encoded) = (run(patch(false)), run(patch(true)));
    // From the second control sample on (rows are control samples), every row's sliding
    // variable within what a few counts of speed error (1.53 rad/s of wheel a count at 1 kHz,
    // about 0.04 m/s of body velocity) make of it.
    for (k, (a, b)) in perfect
        .trace
        .sliding
        .chunks(3)
        .zip(encoded.trace.sliding.chunks(3))
        .enumerate()
        .skip(2)
    {
        let d = (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
        assert!(d < 0.15, "control sample {k}: S differs by {d} m/s");
    }
}

fn map_vec(entries: Vec<(&str, Input)>) -> Input {
    Input::map(entries)
}
