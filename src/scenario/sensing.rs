//! The sensors of the runs one loop steps ([`LoopSensor`]: one run, or one per lane), written
//! once over [`Real`]: the encoders' wheel angles, their observer, the model's velocity from the
//! wheel speeds, the yaw's wrap and the lost sample's mask are the lanes' arithmetic, so that a
//! lane computes what its run alone computes, bit for bit. Only the random streams are run by
//! run (each run's noise and dropout draws, gathered into `T`).

use nalgebra::{SimdBool, Vector3};
use rand_xoshiro::rand_core::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::sil::ScenarioSensor;
use crate::angle::wrap_angle;
use crate::encoder::EncoderObserver;
use crate::lanes::LANES;
use crate::noise::PoseNoise;
use crate::plant::{Plant, State};
use crate::real::{lit, zeros, Real};
use crate::sim::Sensor;

/// The sensors of the runs one loop steps (one run, or one per lane): each run's
/// [`ScenarioSensor`] (the runs of a lane group share its settings: only the streams, seeds
/// and true plants differ), over `T`, with time in `f64`.
#[derive(Clone, Debug)]
pub(super) struct LoopSensor<T: Real> {
    /// Each run's pose noise, lane by lane (`None` past the runs).
    noise: [Option<PoseNoise<f64>>; LANES],
    any_noise: bool,
    encoders: Option<LoopEncoders<T>>,
    heading_wrap: bool,
    /// The probability of a lost sample, and each run's stream (`None` past the runs).
    dropout: Option<(f64, [Option<Xoshiro256PlusPlus>; LANES])>,
    /// Whether it measures the true state (no field set).
    truth: bool,
}

/// The wheel encoders of the runs: the true plants turn the wheels, the controller's model
/// turns the observer's wheel speeds into a world velocity.
///
/// A counter is `floor(θ / 2π · counts_per_rev)` of the wheel's angle θ; the observer needs
/// only the counts moved between samples. So the angle is kept as the wheel's turn since the
/// latest sample (the trapezoidal rule at every integration step) plus the fraction of a count
/// past the latest count, both small: the counts come out as exactly in `f32` as in `f64`,
/// however far the wheels turn.
#[derive(Clone, Debug)]
struct LoopEncoders<T: Real> {
    truth: Plant<T>,
    model: Plant<T>,
    counts_per_rev: T,
    observer: EncoderObserver<T>,
    /// Counts past the latest count, in [0, 1).
    fraction: Vector3<T>,
    /// The wheels' turn since the latest sample, rad.
    turned: Vector3<T>,
    /// Time and wheel speeds at the previous integration step.
    last: Option<(f64, Vector3<T>)>,
}

impl LoopSensor<f64> {
    /// The sensor of one run alone, in `f64` (its settings checked when it was built).
    pub(super) fn alone(run: &ScenarioSensor) -> Self {
        Self::build(run, &[run], run.encoders.map(|e| e.observer))
    }
}

impl<T: Real> LoopSensor<T> {
    /// The sensors of `runs` (1 to [`LANES`] of them, in lane order, sharing their settings;
    /// the lanes past them padded with the first's true plant). `None` where a run's encoders
    /// do not fit `T` (or there is no run).
    // Never inlined: set-up, once a group (see `LoopPlant::of`).
    #[inline(never)]
    pub(super) fn of(runs: &[&ScenarioSensor]) -> Option<Self> {
        let first = *runs.first()?;
        if !runs.iter().all(|r| r.fits::<T::Scalar>()) {
            return None;
        }
        let observer = match &first.encoders {
            None => None,
            Some(e) => Some(e.observer_in::<T::Scalar>()?.splat()),
        };
        Some(Self::build(first, runs, observer))
    }

    /// [`LoopSensor::of`] with the encoders' `observer` in `T` (if any).
    #[inline(never)]
    fn build(
        first: &ScenarioSensor,
        runs: &[&ScenarioSensor],
        observer: Option<EncoderObserver<T>>,
    ) -> Self {
        let run = |l: usize| runs.get(l).copied();
        let encoders = first.encoders.zip(observer).map(|(e, observer)| {
            let plant = |l: usize, model: bool| -> Plant<T::Scalar> {
                let e = run(l).and_then(|r| r.encoders).unwrap_or(e);
                let p = if model { e.model } else { e.truth };
                p.params().cast().map(Plant::new).unwrap_or_default()
            };
            LoopEncoders {
                truth: Plant::from_fn(|l| plant(l, false)),
                model: Plant::from_fn(|l| plant(l, true)),
                counts_per_rev: lit(f64::from(e.counts_per_rev)),
                observer,
                fraction: zeros(),
                turned: zeros(),
                last: None,
            }
        });
        let stream = |l: usize| run(l).and_then(|r| r.dropout.as_ref()).map(|d| d.1.clone());
        let any_noise = runs.iter().any(|r| r.noise.is_some());
        let truth =
            !any_noise && encoders.is_none() && !first.heading_wrap && first.dropout.is_none();
        Self {
            truth,
            noise: core::array::from_fn(|l| run(l).and_then(|r| r.noise.clone())),
            any_noise,
            encoders,
            heading_wrap: first.heading_wrap,
            dropout: first
                .dropout
                .as_ref()
                .map(|(p, _)| (*p, core::array::from_fn(stream))),
        }
    }

    /// Every run's pose-noise offset held at `t`.
    #[inline(always)]
    fn noise_at(&mut self, t: f64) -> Vector3<T> {
        let mut held: Vector3<T> = zeros();
        for (l, noise) in self.noise.iter_mut().enumerate() {
            if let Some(noise) = noise {
                let h = noise.held_at(t);
                for (v, h) in held.iter_mut().zip(h.iter()) {
                    v.replace(l, nalgebra::convert(*h));
                }
            }
        }
        held
    }

    /// Which runs lose this sample: one uniform draw in [0, 1) a run and a sample (from the
    /// top 53 bits), lost or not.
    #[inline(always)]
    fn lost(p: f64, streams: &mut [Option<Xoshiro256PlusPlus>; LANES]) -> T::Mask {
        let lost = T::from_fn(|l| {
            let draw = streams
                .get_mut(l)
                .and_then(Option::as_mut)
                .map(|rng| (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0));
            if draw.is_some_and(|u| u < p) {
                nalgebra::one()
            } else {
                nalgebra::zero()
            }
        });
        lost.simd_gt(T::zero())
    }
}

impl<T: Real> LoopEncoders<T> {
    /// The wheel speeds the observer estimates from the counts moved since the latest sample.
    #[inline(always)]
    fn sample(&mut self) -> Vector3<T> {
        let two_pi = T::simd_two_pi();
        let mut moved: Vector3<T> = zeros();
        let parts = self.fraction.iter_mut().zip(self.turned.iter_mut());
        for (m, (f, turned)) in moved.iter_mut().zip(parts) {
            let at = *f + *turned / two_pi * self.counts_per_rev;
            let counts = at.simd_floor();
            // Past the count by rounding (e.g. −1e-20 + 1 is 1): the next count.
            let rest = at - counts;
            let carry = rest.simd_floor();
            *m = counts + carry;
            *f = rest - carry;
            *turned = T::zero();
        }
        self.observer.track(&moved)
    }
}

impl<T: Real> LoopSensor<T> {
    /// [`Sensor::measure`] with a field set. Forced into the step loop: left out of line it was
    /// compiled without the loop's instruction set (the encoders' `floor` a libm call a lane);
    /// inlined, the exact lane-step went 942 → 911 instructions (docs/benchmarks.md).
    #[inline(always)]
    fn measure_fields(&mut self, t: f64, state: &State<T>) -> State<T> {
        let mut m = *state;
        if self.any_noise {
            let held = self.noise_at(t);
            for (v, h) in m.iter_mut().zip(held.iter()) {
                *v += *h;
            }
        }
        if let Some(e) = &mut self.encoders {
            let w = e.sample();
            let v = e.model.velocity_from_wheel_speeds(m.z, &w);
            m.fixed_rows_mut::<3>(3).copy_from(&v);
        }
        if self.heading_wrap {
            m.z = wrap_angle(m.z);
        }
        if let Some((p, streams)) = &mut self.dropout {
            let lost = Self::lost(*p, streams);
            if lost.any() {
                let nan = T::splat(nalgebra::convert(f64::NAN));
                for v in m.iter_mut() {
                    *v = nan.select(lost, *v);
                }
            }
        }
        m
    }
}

impl<T: Real> LoopEncoders<T> {
    /// The wheels' turn over an integration step to time `t` (s), by the trapezoidal rule.
    #[inline(always)]
    fn observe(&mut self, t: f64, state: &State<T>) {
        let w = self.truth.wheel_speeds(state);
        if let Some((t0, w0)) = self.last {
            self.turned += (w0 + w) * lit::<T>(0.5 * (t - t0));
        }
        self.last = Some((t, w));
    }
}

impl<T: Real> Sensor<T, f64> for LoopSensor<T> {
    #[inline(always)]
    fn observe(&mut self, t: f64, state: &State<T>) {
        if let Some(e) = &mut self.encoders {
            e.observe(t, state);
        }
    }

    #[inline(always)]
    fn measure(&mut self, t: f64, state: &State<T>) -> State<T> {
        if self.truth {
            return *state;
        }
        self.measure_fields(t, state)
    }
}
#[cfg(test)]
mod tests {
    use std::vec::Vec;

    use super::LoopSensor;
    use crate::encoder::{encoder_count, EncoderObserver};
    use crate::plant::{Plant, State};
    use crate::scenario::sil::ScenarioSensor;
    use crate::scenario::Scenario;
    use crate::sim::Sensor;
    use crate::RobotParams;

    const DT: f64 = 1e-4;
    const EVERY: usize = 10;

    /// A scenario with 2048-count encoders at 1 kHz.
    fn sensor() -> ScenarioSensor {
        let s = Scenario {
            control_period: DT * EVERY as f64,
            encoder_resolution: Some(2048),
            ..Scenario::default()
        };
        let plant = Plant::new(RobotParams::table1());
        ScenarioSensor::of(&s, 0, plant, plant).expect("valid")
    }

    /// The measured yaw rates of a robot spinning at `rate(k)` rad/s for `steps` steps.
    fn yaw_rates<T: crate::real::Scalar>(
        mut sensor: LoopSensor<T>,
        steps: usize,
        rate: impl Fn(usize) -> f64,
    ) -> Vec<f64> {
        let mut out = Vec::new();
        for k in 0..steps {
            let t = DT * k as f64;
            let mut x = State::<T>::zeros();
            x[5] = nalgebra::convert(rate(k));
            sensor.observe(t, &x);
            if k % EVERY == 0 {
                out.push(crate::real::to_f64(sensor.measure(t, &x)[5]));
            }
        }
        out
    }

    /// The counts are the floor of the wheel's angle, as an observer fed the counters of the
    /// angle from the start (in `f64`) sees them: the same speeds, sample by sample.
    #[test]
    fn the_counts_are_those_of_the_wheel_angle() {
        let s = sensor();
        let rate = |k: usize| 3.0 * (k as f64 * 3e-4).sin();
        let got = yaw_rates(LoopSensor::<f64>::alone(&s), 20_000, rate);
        // The reference: wheel angles from the start (trapezoidal rule), counted by floor.
        let plant = Plant::new(RobotParams::<f64>::table1());
        let enc = s.encoders.expect("encoders");
        let mut observer =
            EncoderObserver::<f64>::new(2048, DT * EVERY as f64, 1000.0).expect("ok");
        let (mut angle, mut last) = (nalgebra::Vector3::zeros(), None);
        let mut want = Vec::new();
        for k in 0..20_000 {
            let mut x = State::<f64>::zeros();
            x[5] = rate(k);
            let w = plant.wheel_speeds(&x);
            if let Some(w0) = last {
                angle += (w0 + w) * (0.5 * DT);
            }
            last = Some(w);
            if k % EVERY == 0 {
                let counts = [angle.x, angle.y, angle.z].map(|a| encoder_count(a, 2048));
                let v = enc
                    .model
                    .velocity_from_wheel_speeds(0.0, &observer.update(counts));
                want.push(v.z);
            }
        }
        let same = got
            .iter()
            .zip(&want)
            .filter(|(a, b)| (*a - *b).abs() < 1e-9)
            .count();
        // A count boundary met within rounding may fall either side: rare.
        assert!(
            same * 1000 >= 999 * want.len(),
            "{same} of {} samples agree",
            want.len()
        );
    }

    /// After the wheels have turned thousands of radians, an `f32` sensor counts what the
    /// `f64` one counts, up to a count where `f32`'s rounding of the wheels' speed moves a
    /// boundary: no drift of the mean. (An angle accumulated from the start in `f32` rounds
    /// every 0.02 rad increment to a whole number of its ulps, ~1e-4 rad at 2000 rad: a bias
    /// of ~0.1 % in the speeds.)
    #[test]
    fn f32_encoders_stay_exact_as_the_wheels_turn() {
        let s = sensor();
        let rate = |_| 50.0; // rad/s: the wheels at ~200 rad/s, 4000 rad in 20 s
        let wide = yaw_rates(LoopSensor::<f64>::alone(&s), 200_000, rate);
        let narrow = yaw_rates(LoopSensor::<f32>::of(&[&s]).expect("fits"), 200_000, rate);
        let late = |v: &[f64]| {
            let half = v.get(v.len() / 2..).unwrap_or_default();
            half.iter().sum::<f64>() / half.len() as f64
        };
        let (a, b) = (late(&wide), late(&narrow));
        assert!(
            (a - 50.0).abs() < 1e-3 && (b - 50.0).abs() < 1e-3,
            "means {a}, {b} rad/s"
        );
        let worst = wide.iter().zip(&narrow).map(|(a, b)| (a - b).abs());
        // One count of one wheel in one sample moves the yaw rate by ~0.4 rad/s.
        assert!(worst.fold(0.0, f64::max) < 1.0);
    }
}
