//! The paper's scenario in closed loop: bounds on errors and sliding variables, not traces.

#![allow(clippy::needless_range_loop)] // axis loops read like the equations

use nalgebra::Vector3;
use omnismc::{
    AsmcRbf, Circle, ClosedLoop, Controller, Decimate, Disturbed, Error, Metrics, MetricsRecorder,
    MetricsSettings, ModelCompensation, Plant, RobotParams, Sample, Scalar, SimConfig, Smc, State,
    Tee, Trajectory,
};

fn start<T: Scalar>() -> State<T> {
    let p = Circle::<T>::paper().sample(T::zero()).position;
    State::from([p[0], p[1], p[2], T::zero(), T::zero(), T::zero()])
}

fn paper_run<T: Scalar, C: Controller<T>>(controller: C, dt: f64) -> Metrics {
    let config = SimConfig::new(omnismc::lit(dt), omnismc::lit(5.0), omnismc::lit(dt)).unwrap();
    let mut metrics = MetricsRecorder::new(MetricsSettings::default(), dt).unwrap();
    let plant = Plant::new(RobotParams::<T>::table1());
    ClosedLoop::new(plant, controller, Circle::paper())
        .run(&start(), &config, &mut metrics)
        .unwrap();
    metrics.metrics()
}

fn assert_paper_bounds(name: &str, m: &Metrics) {
    assert!(
        m.settling_time <= 0.3,
        "{name}: settling {} s",
        m.settling_time
    );
    assert!(
        m.steady_state_error <= 6.25e-5,
        "{name}: steady-state error {} m",
        m.steady_state_error
    );
    assert!(
        m.steady_state_yaw_error <= 6.25e-5,
        "{name}: yaw {}",
        m.steady_state_yaw_error
    );
    // On the sliding surface: S stays in a thin band (sgn chattering at dt = 1e-4).
    for i in 0..3 {
        assert!(
            m.sliding_max[i] <= 1e-2,
            "{name}: S[{i}] max {}",
            m.sliding_max[i]
        );
        assert!(m.sliding_rms[i] <= m.sliding_max[i]);
    }
    assert!(
        m.rmse[0] > m.steady_state_rmse[0],
        "{name}: the transient dominates the RMSE"
    );
    assert_eq!(m.samples, 50_001);
}

#[test]
fn paper_scenario_asmc_rbf() {
    let m = paper_run::<f64, _>(AsmcRbf::paper().unwrap(), 1e-4);
    assert_paper_bounds("ASMC-RBF", &m);
}

#[test]
fn paper_scenario_smc_both_models() {
    for c in [ModelCompensation::Nominal, ModelCompensation::None] {
        let m = paper_run::<f64, _>(Smc::paper(c), 1e-4);
        assert_paper_bounds(&format!("SMC {c:?}"), &m);
    }
}

#[test]
fn paper_scenario_in_f32() {
    let m = paper_run::<f32, _>(AsmcRbf::<f32>::paper().unwrap(), 1e-4);
    assert!(
        m.steady_state_error <= 1e-3,
        "f32 steady state {}",
        m.steady_state_error
    );
    assert!(m.settling_time <= 0.3);
    let m = paper_run::<f32, _>(Smc::<f32>::paper(ModelCompensation::Nominal), 1e-4);
    assert!(
        m.steady_state_error <= 1e-3,
        "f32 SMC steady state {}",
        m.steady_state_error
    );
}

#[test]
fn zero_order_hold_and_decimation() {
    // Controller every 10 steps: the input is constant between samples; the decimated recorder
    // sees every 100th step and the last.
    let config = SimConfig::new(1e-4, 0.5, 1e-3).unwrap();
    assert_eq!(config.control_every(), 10);
    let mut all: Vec<(u64, bool, Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(5002);
    let mut kept: Vec<u64> = Vec::new();
    let mut rec = Tee(
        |s: &Sample<'_, f64>| all.push((s.step, s.control_sample, s.diagnostics.u, s.error())),
        Decimate::new(100, config.steps(), |s: &Sample<'_, f64>| kept.push(s.step)),
    );
    ClosedLoop::new(Plant::default(), AsmcRbf::paper().unwrap(), Circle::paper())
        .run(&start(), &config, &mut rec)
        .unwrap();
    assert_eq!(all.len(), 5001);
    for &(step, control_sample, u, _) in &all {
        assert_eq!(control_sample, step % 10 == 0);
        let sample_step = step - step % 10;
        assert_eq!(u, all[sample_step as usize].2);
    }
    assert_eq!(kept.len(), 51);
    assert_eq!(kept.last(), Some(&5000));
    // Sampled ten times slower, sgn SMC still tracks, with a larger band.
    let last = all.last().unwrap();
    assert!(last.3.fixed_rows::<2>(0).amax() < 5e-3);
}

#[test]
fn constant_disturbance_below_eta_is_rejected() {
    let config = SimConfig::new(1e-4, 3.0, 1e-4).unwrap();
    let mut metrics = MetricsRecorder::new(MetricsSettings::default(), 1e-4).unwrap();
    let plant = Disturbed {
        plant: Plant::default(),
        disturbance: |t: f64, _: &State<f64>| Vector3::new(5.0 * t.sin(), -5.0, 2.0),
    };
    ClosedLoop::new(
        plant,
        Smc::paper(ModelCompensation::Nominal),
        Circle::paper(),
    )
    .run(&start(), &config, &mut metrics)
    .unwrap();
    let m = metrics.metrics();
    assert!(m.steady_state_error <= 1e-4, "{}", m.steady_state_error);
}

#[test]
fn divergence_stops_with_time_and_state() {
    // A controller that pushes ever harder, on a tight bound.
    struct Runaway;
    impl Controller<f64> for Runaway {
        fn update(
            &mut self,
            t: f64,
            _: &State<f64>,
            _: &omnismc::Heading<f64>,
            _: &omnismc::Reference<f64>,
            _: f64,
        ) -> omnismc::Diagnostics<f64> {
            omnismc::Diagnostics {
                u: Vector3::repeat(1e4 * (1.0 + t)),
                ..Default::default()
            }
        }
        fn reset(&mut self) {}
    }
    let config = SimConfig::new(1e-3, 10.0, 1e-3)
        .unwrap()
        .with_state_bound(100.0)
        .unwrap();
    let mut n = 0u64;
    let err = ClosedLoop::new(Plant::default(), Runaway, Circle::paper())
        .run(&start(), &config, &mut |_: &Sample<'_, f64>| n += 1)
        .unwrap_err();
    match err {
        Error::Diverged {
            step,
            time,
            state,
            component,
            bound,
        } => {
            assert!(step > 0 && step < 10_000);
            assert!((time - step as f64 * 1e-3).abs() < 1e-12);
            assert!(state.iter().any(|v| v.abs() > 100.0));
            assert_eq!(bound, 100.0);
            // The first component past the bound is named in the message.
            let first = state
                .iter()
                .position(|v| v.is_nan() || v.abs() > 100.0)
                .unwrap();
            assert_eq!(component, first);
            assert!(err.to_string().contains(omnismc::STATE_NAMES[first]));
            assert_eq!(n, step, "everything before the bad state was recorded");
            assert!(err.to_string().contains("diverged"));
        }
        other => panic!("expected divergence, got {other}"),
    }
}

#[test]
fn timing_is_validated() {
    assert!(SimConfig::new(1e-4, 5.0, 1.5e-4).is_err());
    assert!(SimConfig::new(0.0, 5.0, 1e-4).is_err());
    assert!(SimConfig::new(1e-3, 1e-5, 1e-3).is_err());
    let e = SimConfig::new(1e-4, 5.0, f64::NAN).unwrap_err();
    assert!(e.to_string().contains("control_period"), "{e}");
    let c = SimConfig::<f64>::new(1e-4, 5.0, 1e-3).unwrap();
    assert_eq!(c.steps(), 50_000);
    assert!((c.t_end() - 5.0).abs() < 1e-12);
}

#[test]
fn actuator_limits_clip_and_rate_limit_the_delivered_input() {
    let config = SimConfig::new(1e-4, 0.5, 1e-4)
        .unwrap()
        .with_actuator_limits(Some(60.0), Some(5_000.0))
        .unwrap();
    let step = 5_000.0 * 1e-4;
    assert_eq!(
        config.actuate(
            &Vector3::new(100.0, -100.0, 0.2),
            &Vector3::new(59.9, -10.0, 0.0)
        ),
        Vector3::new(60.0, -10.0 - step, 0.2)
    );
    let mut prev = Vector3::zeros();
    let mut worst_rate: f64 = 0.0;
    let mut worst: f64 = 0.0;
    ClosedLoop::new(Plant::default(), AsmcRbf::paper().unwrap(), Circle::paper())
        .run(&start(), &config, &mut |s: &Sample<'_, f64>| {
            worst = worst.max(s.diagnostics.u.amax());
            worst_rate = worst_rate.max((s.diagnostics.u - prev).amax());
            prev = s.diagnostics.u;
        })
        .unwrap();
    assert!(
        worst <= 60.0 && worst > 59.0,
        "saturates at the limit: {worst}"
    );
    assert!(worst_rate <= step * (1.0 + 1e-12), "rate {worst_rate}");
    assert!(SimConfig::new(1e-4, 1.0, 1e-4)
        .unwrap()
        .with_actuator_limits(Some(-1.0), None)
        .unwrap_err()
        .to_string()
        .contains("input_limit"));
}
