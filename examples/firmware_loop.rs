//! The controller as firmware runs it: in `f32`, in the user's own loop, with no `ClosedLoop`.
//!
//! The firmware side ([`Firmware`]) gets what a robot's microcontroller gets every 100 µs — the
//! pose from a tracker with the yaw wrapped to ±π as an IMU reports it, and three wheel encoder
//! counters — and returns the three wheel commands. It keeps the reference's lap angle and
//! heading in wrapping 64-bit [`PhaseAccumulator`]s, so `f32` precision does not decay with run
//! time, and estimates wheel speeds with an [`EncoderObserver`]. The world side is the `f64`
//! plant integrated by RK4, the wheel angles integrated beside it.
//!
//! `cargo run --release --example firmware_loop [seconds]` (default 600) runs SMC and the
//! normalised ASMC-RBF this way, and for comparison the same ASMC-RBF with the reference
//! sampled at a float time (`t = k·T`, and `t += T`); it prints the worst position errors from
//! 2 s to 60 s and over the last 60 s, and fails (exit code 1) if a firmware loop with phase
//! accumulators exceeds 1e-4 m.

use std::process::ExitCode;

use omnismc::nalgebra::Vector3;
use omnismc::{
    angle_error, encoder_count, wrap_angle, AsmcRbf, AsmcRbfSettings, Circle, Controller,
    EncoderObserver, ModelCompensation, PhaseAccumulator, Plant, RobotParams, SlidingSurface, Smc,
    State, Trajectory,
};

/// Control rate, Hz (the paper's 1e-4 s period).
const RATE: u32 = 10_000;
/// Encoder counts per wheel revolution: a 4096-line quadrature encoder (16384 counts) on the
/// motor behind a 19:1 gearbox.
const COUNTS: u32 = 16_384 * 19;
/// The encoder observer's bandwidth, rad/s.
const OBSERVER_BANDWIDTH: f32 = 3000.0;

/// How the firmware keeps the reference's time.
#[derive(Clone, Copy, PartialEq)]
enum Clock {
    /// Lap angle and heading in phase accumulators (exact at any run length).
    Phase,
    /// A float time `t = k·T` (loses precision as `t` grows).
    FloatTime,
    /// A float time accumulated, `t += T`, as a first attempt would (drifts).
    Accumulated,
}

/// Everything that runs on the microcontroller, in `f32`.
struct Firmware<C> {
    controller: C,
    reference: Circle<f32>,
    /// The controller's robot model: turns wheel speeds into a body velocity.
    model: Plant<f32>,
    observer: EncoderObserver<f32>,
    lap: PhaseAccumulator,
    heading: PhaseAccumulator,
    clock: Clock,
    ticks: u32,
    period: f32,
    /// The accumulated time of [`Clock::Accumulated`], s.
    time: f32,
}

impl<C: Controller<f32>> Firmware<C> {
    fn new(controller: C, clock: Clock) -> Self {
        let reference = Circle::<f32>::paper();
        let rate = f64::from(RATE);
        let yaw_turns_per_s = f64::from(reference.yaw_rate()) / std::f64::consts::TAU;
        Self {
            controller,
            model: Plant::new(RobotParams::table1()),
            observer: EncoderObserver::new(COUNTS, 1.0 / RATE as f32, OBSERVER_BANDWIDTH)
                .expect("valid observer"),
            lap: PhaseAccumulator::new(0.0, f64::from(reference.frequency()), RATE)
                .expect("lap rate below Nyquist"),
            heading: PhaseAccumulator::new(0.0, yaw_turns_per_s, RATE).expect("yaw rate"),
            reference,
            clock,
            ticks: 0,
            period: (1.0 / rate) as f32,
            time: 0.0,
        }
    }

    /// One control period: pose `[x, y, φ]` (m, m, rad wrapped to ±π) and the three encoder
    /// counters in, wheel commands out.
    fn update(&mut self, pose: [f32; 3], counts: [i32; 3]) -> [f32; 3] {
        let wheels = self.observer.update(counts);
        let v = self.model.velocity_from_wheel_speeds(pose[2], &wheels);
        let state = State::from([pose[0], pose[1], pose[2], v.x, v.y, v.z]);
        // The built-in controllers do not use `t`; it is passed for the trait's sake.
        let t = self.ticks as f32 * self.period;
        let r = match self.clock {
            Clock::Phase => self
                .reference
                .sample_at(self.lap.angle(), self.heading.angle()),
            Clock::FloatTime => self.reference.sample(t),
            Clock::Accumulated => self.reference.sample(self.time),
        };
        let out = self.controller.sample(t, &state, &r, self.period);
        self.lap.advance();
        self.heading.advance();
        self.time += self.period;
        self.ticks = self.ticks.wrapping_add(1);
        out.u.into()
    }
}

/// Worst errors of a run: `max(|e_x|, |e_y|)` (m) from 2 s to 60 s and over the last 60 s, and
/// `|e_φ|` (rad) after 2 s.
#[derive(Clone, Copy)]
struct Worst {
    early: f64,
    late: f64,
    yaw: f64,
}

/// One row of the report: its name, the run, and whether the 1e-4 m bound applies.
type Row<'a> = (&'a str, Box<dyn FnOnce() -> Worst + 'a>, bool);

/// Runs `seconds` of the world against `firmware`.
fn run<C: Controller<f32>>(mut firmware: Firmware<C>, seconds: u32) -> Worst {
    let plant = Plant::new(RobotParams::<f64>::table1());
    let truth = Circle::<f64>::paper();
    let dt = 1.0 / f64::from(RATE);
    let start = truth.sample(0.0).position;
    let mut x = State::from([start.x, start.y, start.z, 0.0, 0.0, 0.0]);
    let mut wheel_angle = Vector3::<f64>::zeros();
    let mut wheel_speed = plant.wheel_speeds(&x);
    let mut worst = Worst {
        early: 0.0,
        late: 0.0,
        yaw: 0.0,
    };
    let late_from = f64::from(seconds.saturating_sub(60).max(2));
    let steps = u64::from(seconds) * u64::from(RATE);
    for k in 0..steps {
        let t = k as f64 * dt;
        let pose = [x[0] as f32, x[1] as f32, wrap_angle(x[2]) as f32];
        let counts = wheel_angle.map(|a| encoder_count(a, COUNTS));
        let u = firmware.update(pose, [counts.x, counts.y, counts.z]);
        let u = Vector3::new(f64::from(u[0]), f64::from(u[1]), f64::from(u[2]));
        x = plant.rk4_step(t, &x, &omnismc::Heading::of(&x), &u, dt, |_, _| {
            Vector3::zeros()
        });
        let next_speed = plant.wheel_speeds(&x);
        wheel_angle += (wheel_speed + next_speed) * (0.5 * dt);
        wheel_speed = next_speed;
        let r = truth.sample(t + dt);
        if t + dt >= 2.0 {
            let e = x.fixed_rows::<3>(0) - r.position;
            let e_xy = e.x.abs().max(e.y.abs());
            if t + dt <= 60.0 {
                worst.early = worst.early.max(e_xy);
            }
            if t + dt >= late_from {
                worst.late = worst.late.max(e_xy);
            }
            worst.yaw = worst.yaw.max(angle_error(x[2], r.position.z).abs());
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Worst {
                early: f64::INFINITY,
                late: f64::INFINITY,
                yaw: f64::INFINITY,
            };
        }
    }
    worst
}

fn normalised_asmc_rbf() -> AsmcRbf<f32> {
    // The net input scales from the reference, computed on the target (no std): over one
    // heading turn, since the firmware's reference heading is wrapped to ±π.
    let scales = AsmcRbfSettings::operating_ranges(&Circle::<f32>::paper(), 5.0);
    AsmcRbf::new(
        RobotParams::table1(),
        SlidingSurface::paper(),
        AsmcRbfSettings::normalized(scales),
    )
    .expect("valid settings")
}

fn main() -> ExitCode {
    let seconds: u32 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("seconds: a whole number"))
        .unwrap_or(600);
    println!(
        "firmware loop in f32 at {} kHz, {COUNTS} counts/rev, observer {OBSERVER_BANDWIDTH} rad/s, {seconds} s",
        RATE / 1000
    );
    println!(
        "{:<44} {:>12} {:>12} {:>12}",
        "max |e_x|,|e_y| (m), max |e_φ| (rad)", "2-60 s", "last 60 s", "e_φ"
    );
    let mut ok = true;
    let runs: [Row; 4] = [
        (
            "SMC, phase accumulators",
            Box::new(|| {
                let smc = Smc::paper(ModelCompensation::Nominal);
                run(Firmware::new(smc, Clock::Phase), seconds)
            }),
            true,
        ),
        (
            "ASMC-RBF (normalised), phase accumulators",
            Box::new(|| run(Firmware::new(normalised_asmc_rbf(), Clock::Phase), seconds)),
            true,
        ),
        (
            "ASMC-RBF (normalised), float time t = k·T",
            Box::new(|| {
                run(
                    Firmware::new(normalised_asmc_rbf(), Clock::FloatTime),
                    seconds,
                )
            }),
            false,
        ),
        (
            "ASMC-RBF (normalised), float time t += T",
            Box::new(|| {
                run(
                    Firmware::new(normalised_asmc_rbf(), Clock::Accumulated),
                    seconds,
                )
            }),
            false,
        ),
    ];
    for (name, go, checked) in runs {
        let w = go();
        let e = w.early.max(w.late);
        let verdict = if !checked {
            "(for comparison)"
        } else if e <= 1e-4 {
            "ok (<= 1e-4 m)"
        } else {
            ok = false;
            "MISSED (> 1e-4 m)"
        };
        println!(
            "{name:<44} {:>12.3e} {:>12.3e} {:>12.3e}  {verdict}",
            w.early, w.late, w.yaw
        );
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
