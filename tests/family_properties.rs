//! What the theory says of the family, in closed loop on the paper's robot: super-twisting's
//! finite-time convergence of `s` and `ṡ` with a continuous command, the integral surface's
//! rejection of a constant disturbance, terminal surfaces' faster convergence near the origin.

use nalgebra::Vector3;
use omnismc::{
    Circle, ClosedLoop, Disturbed, Estimator, Plant, Reaching, Reference, RobotParams, Sample,
    SimConfig, SlidingMode, SlidingModeSettings, State, Surface, Switching, Trajectory,
};

const DT: f64 = 1e-4;

fn start() -> State<f64> {
    let p = Circle::<f64>::paper().sample(0.0).position;
    State::from([p[0], p[1], p[2], 0.0, 0.0, 0.0])
}

/// Per control sample: time, sliding variable, input.
type Trace = Vec<(f64, Vector3<f64>, Vector3<f64>, Vector3<f64>)>;

fn trace<P, R>(
    plant: P,
    settings: SlidingModeSettings<f64>,
    reference: R,
    x0: State<f64>,
    t_end: f64,
) -> Trace
where
    P: omnismc::Dynamics<f64>,
    R: Trajectory<f64>,
{
    let config = SimConfig::new(DT, t_end, DT).unwrap();
    let c = SlidingMode::new(RobotParams::table1(), settings).unwrap();
    let mut out = Vec::new();
    ClosedLoop::new(plant, c, reference)
        .run(&x0, &config, &mut |s: &Sample<'_, f64>| {
            out.push((
                s.t,
                s.diagnostics.sliding,
                s.diagnostics.u,
                s.diagnostics.error,
            ));
        })
        .unwrap();
    out
}

fn amax(v: &Vector3<f64>) -> f64 {
    v.amax()
}

#[test]
fn super_twisting_reaches_a_small_band_in_finite_time_with_a_continuous_command() {
    let tr = trace(
        Plant::default(),
        SlidingModeSettings::super_twisting(),
        Circle::paper(),
        start(),
        1.0,
    );
    // Where |s| first stays within the band, and the band on ṡ (by differences) from there.
    let band = 1e-4;
    let last_out = tr.iter().rposition(|(_, s, _, _)| amax(s) > band).unwrap();
    let reached = tr[last_out + 1].0;
    let mut rate: f64 = 0.0;
    let mut jump: f64 = 0.0;
    for w in tr[last_out + 1..].windows(2) {
        rate = rate.max(amax(&((w[1].1 - w[0].1) / DT)));
        jump = jump.max(amax(&(w[1].2 - w[0].2)));
    }
    // The sign SMC at the same Λ, η = 20: its command jumps by 2η through B⁻¹ each sign flip.
    let sign = trace(
        Plant::default(),
        SlidingModeSettings {
            reaching: Reaching::Constant {
                eta: Vector3::repeat(20.0),
                switching: Switching::Sign,
            },
            ..SlidingModeSettings::super_twisting()
        },
        Circle::paper(),
        start(),
        1.0,
    );
    let mut sign_jump: f64 = 0.0;
    for w in sign[5000..].windows(2) {
        sign_jump = sign_jump.max(amax(&(w[1].2 - w[0].2)));
    }
    assert!(reached <= 0.1, "|s| ≤ {band} only from {reached} s");
    assert!(rate <= 2.5, "|ṡ| up to {rate} m/s² in the band");
    assert!(jump <= 5.0, "the command jumps by {jump} between samples");
    assert!(
        sign_jump >= 50.0,
        "the sign law's jumps ({sign_jump}) are the contrast"
    );
}

/// A reference that holds still at the paper's start pose.
struct Still;

impl Trajectory<f64> for Still {
    fn sample(&self, _: f64) -> Reference<f64> {
        Reference::at_rest(Circle::<f64>::paper().sample(0.0).position)
    }
}

fn linear_with(eta: f64, width: f64) -> SlidingModeSettings<f64> {
    SlidingModeSettings {
        surface: Surface::Linear {
            lambda: Vector3::new(25.0, 25.0, 58.0),
        },
        reaching: Reaching::Constant {
            eta: Vector3::repeat(eta),
            switching: Switching::Saturation(width),
        },
        estimator: Estimator::Nominal,
        input_limit: None,
    }
}

#[test]
fn the_integral_surface_removes_a_constant_disturbances_offset() {
    let d = Vector3::new(3.0, -3.0, 1.0);
    let plant = || Disturbed {
        plant: Plant::default(),
        disturbance: move |_: f64, _: &State<f64>| d,
    };
    let linear = linear_with(20.0, 0.05);
    let integral = SlidingModeSettings {
        surface: Surface::Integral {
            lambda: Vector3::new(25.0, 25.0, 58.0),
            k_i: Vector3::new(100.0, 100.0, 400.0),
            integral_bound: Vector3::repeat(0.01),
        },
        ..linear
    };
    let tail = |tr: &Trace| {
        tr[tr.len() - 10_000..]
            .iter()
            .fold(Vector3::zeros(), |m: Vector3<f64>, (_, _, _, e)| {
                m.zip_map(e, |m, e| m.max(e.abs()))
            })
    };
    let off = tail(&trace(plant(), linear, Circle::paper(), start(), 4.0));
    let gone = tail(&trace(plant(), integral, Circle::paper(), start(), 4.0));
    // Inside the boundary layer the linear surface settles at s = φd/η, so e = φd/(ηλ).
    for i in 0..3 {
        let expected = 0.05 * d[i].abs() / (20.0 * [25.0, 25.0, 58.0][i]);
        assert!(
            off[i] > 0.5 * expected,
            "axis {i}: linear offset {} against {expected}",
            off[i]
        );
        assert!(
            gone[i] < 0.05 * off[i],
            "axis {i}: integral {} against linear {}",
            gone[i],
            off[i]
        );
    }
}

#[test]
fn terminal_surfaces_converge_faster_than_linear_near_the_origin() {
    // From rest 1 mm (1 mrad) off a still reference; equal gains: λ = α = β.
    let p = Circle::<f64>::paper().sample(0.0).position;
    let x0 = State::from([p[0] + 1e-3, p[1] - 1e-3, p[2] + 1e-3, 0.0, 0.0, 0.0]);
    let lambda = Vector3::new(25.0, 25.0, 58.0);
    let base = linear_with(20.0, 1e-3);
    let terminal = SlidingModeSettings {
        surface: Surface::Terminal {
            beta: lambda,
            power: 5.0 / 7.0,
            region: 1e-6,
        },
        ..base
    };
    let fast = SlidingModeSettings {
        surface: Surface::FastTerminal {
            alpha: lambda,
            beta: lambda,
            power: 5.0 / 7.0,
            region: 1e-6,
        },
        ..base
    };
    // The time after which every axis's error stays below 1 % of where it started.
    let settle = |s: SlidingModeSettings<f64>| {
        let tr = trace(Plant::default(), s, Still, x0, 0.5);
        let last = tr.iter().rposition(|(_, _, _, e)| e.amax() > 1e-5).unwrap();
        tr[last + 1].0
    };
    let (linear, terminal, fast) = (settle(base), settle(terminal), settle(fast));
    println!("settle: linear {linear} s, terminal {terminal} s, fast terminal {fast} s");
    // Linear: e = e₀ e^{−λt} on the surface, 1 % after ln(100)/25 = 0.18 s. Terminal: the
    // origin in finite time |e₀|^{1−ρ}/(β(1−ρ)) = 0.02 s.
    assert!(linear > 0.15, "linear {linear}");
    assert!(
        terminal < 0.5 * linear,
        "terminal {terminal} against linear {linear}"
    );
    assert!(
        fast < 0.5 * linear,
        "fast terminal {fast} against linear {linear}"
    );
}

#[test]
fn the_eso_estimates_a_constant_disturbance_and_the_control_cancels_it() {
    let d = Vector3::new(3.0, -3.0, 1.0);
    let plant = Disturbed {
        plant: Plant::default(),
        disturbance: move |_: f64, _: &State<f64>| d,
    };
    let config = SimConfig::new(DT, 2.0, DT).unwrap();
    let c = SlidingMode::new(RobotParams::table1(), SlidingModeSettings::eso_smc()).unwrap();
    let (mut z2, mut worst) = (Vector3::zeros(), 0.0f64);
    ClosedLoop::new(plant, c, Circle::paper())
        .run(&start(), &config, &mut |s: &Sample<'_, f64>| {
            // The adaptation slice of an ESO composition: z₁ (3), then z₂ (3).
            z2 = Vector3::from_column_slice(&s.adaptation[3..6]);
            if s.t >= 1.0 {
                worst = worst.max(s.diagnostics.error.amax());
            }
        })
        .unwrap();
    assert!(
        (z2 - d).amax() < 0.03 * d.amax(),
        "z₂ = {z2:?} against d = {d:?}"
    );
    // Cancelled: the boundary layer's offset φd/(ηλ) = 3e-4 m does not appear.
    assert!(worst < 3e-5, "error {worst} under the disturbance");
}
