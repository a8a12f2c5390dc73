//! Wheel speeds from quantised encoder counts, as firmware estimates them.
//!
//! Differencing counts is not enough at control rates: at 1 kHz one count of a 4096-count
//! encoder is 1.5 rad/s of wheel speed. [`EncoderObserver`] is a third-order tracking observer
//! per wheel (angle, speed and acceleration; the critically damped α-β-γ filter, all three poles
//! at `z = e^{−ω_o T}`): it follows a constant acceleration with no steady-state error, and its
//! speed error under a changing one is about `3/ω_o²` times the speed's second derivative (the
//! continuous-time limit). Its input is the raw counter, so
//! counter wrap-around (e.g. a 32-bit timer) is harmless, and its state is kept relative to the
//! latest count, so an `f32` observer does not lose precision as the wheels turn. It starts as
//! firmware does: the first sample sets the reference counts, the second the speed estimate (the
//! counts' difference over one period), so that a robot already moving is seen moving at once.

use nalgebra::Vector3;

use crate::error::{check, Error, Expected};
use crate::real::{lit, zeros, Real, Scalar};

/// Wheel speed observer for three encoders: `update` takes the three counters once per control
/// sample and returns the estimated wheel speeds, rad/s. The filter is written over [`Real`]:
/// the software-in-the-loop sensor runs it for eight lanes at once on the counts each wheel
/// moved ([`EncoderObserver::track`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderObserver<T> {
    /// rad per count, `2π / counts_per_rev`.
    rad_per_count: T,
    /// Sample period `T`, s.
    period: T,
    /// Gains `(g, h/T, 2k/T²)` on the residual (counts).
    gains: (T, T, T),
    /// Counters at the latest sample, or `None` before the first (of [`EncoderObserver::update`]).
    last: Option<[i32; 3]>,
    /// Whether a sample has been taken (the first only sets the reference counts).
    started: bool,
    /// Angle estimate minus the latest count, counts.
    angle: Vector3<T>,
    /// Speed estimate, counts/s.
    speed: Vector3<T>,
    /// Acceleration estimate, counts/s².
    acceleration: Vector3<T>,
    /// Whether the next sample after the first starts the speed estimate from the counts
    /// (false once it did, or when [`EncoderObserver::start_at`] gave the speeds).
    bootstrap: bool,
}

impl<T: Scalar> EncoderObserver<T> {
    /// An observer for encoders of `counts_per_rev` counts per wheel revolution (≥ 1), sampled
    /// every `period` s (> 0), with bandwidth `bandwidth` rad/s (> 0: the poles at
    /// `e^{−bandwidth·period}`).
    pub fn new(counts_per_rev: u32, period: T, bandwidth: T) -> Result<Self, Error> {
        if counts_per_rev == 0 {
            return Err(Error::InvalidParameter {
                field: "encoder_resolution",
                value: 0.0,
                expected: Expected::Positive,
            });
        }
        let period = check("control_period", period, Expected::Positive)?;
        let bandwidth = check("encoder_bandwidth", bandwidth, Expected::Positive)?;
        let theta = (-bandwidth * period).exp();
        let one = T::one();
        let q = one - theta;
        // Critically damped g-h-k filter (Brookner, "Tracking and Kalman filtering made
        // easy", §1.3): g = 1 − θ³, h = 1.5 (1 − θ)² (1 + θ), k = 0.5 (1 − θ)³.
        let g = one - theta * theta * theta;
        let h = lit::<T>(1.5) * q * q * (one + theta);
        let k = lit::<T>(0.5) * q * q * q;
        Ok(Self {
            rad_per_count: T::two_pi() / lit(f64::from(counts_per_rev)),
            period,
            gains: (g, h / period, lit::<T>(2.0) * k / (period * period)),
            last: None,
            started: false,
            angle: Vector3::zeros(),
            speed: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            bootstrap: true,
        })
    }

    /// One sample of the three counters; returns the wheel speeds, rad/s. The first sample
    /// only sets the reference counts (speed 0, or the speeds given to [`Self::start_at`]); the
    /// second starts the speed estimate at the counts' difference over one period (unless
    /// [`Self::start_at`] gave it), as firmware starts a speed estimate.
    pub fn update(&mut self, counts: [i32; 3]) -> Vector3<T> {
        let moved = self.last.map_or_else(Vector3::zeros, |last| {
            Vector3::from_fn(|i, _| {
                let (now, before) = (counts.get(i), last.get(i));
                let d = now.zip(before).map_or(0, |(n, b)| n.wrapping_sub(*b));
                lit::<T>(f64::from(d))
            })
        });
        self.last = Some(counts);
        self.track(&moved)
    }

    /// The same observer, in its initial state, for the runs of `U` side by side (eight lanes
    /// of `T`): every run with these settings.
    pub fn splat<U: Real<Scalar = T>>(&self) -> EncoderObserver<U> {
        EncoderObserver {
            rad_per_count: U::splat(self.rad_per_count),
            period: U::splat(self.period),
            gains: (
                U::splat(self.gains.0),
                U::splat(self.gains.1),
                U::splat(self.gains.2),
            ),
            last: None,
            started: false,
            angle: zeros(),
            speed: zeros(),
            acceleration: zeros(),
            bootstrap: true,
        }
    }
}

impl<T: Real> EncoderObserver<T> {
    /// One sample given the counts each wheel `moved` since the previous sample (whole numbers;
    /// ignored at the first sample, which only sets the reference); returns the wheel speeds,
    /// rad/s. [`EncoderObserver::update`] is this on the counters' differences.
    #[inline(always)]
    pub fn track(&mut self, moved: &Vector3<T>) -> Vector3<T> {
        if !self.started {
            self.started = true;
            return self.speed();
        }
        let t = self.period;
        if self.bootstrap {
            self.bootstrap = false;
            self.speed = moved.map(|m| m / t);
            return self.speed();
        }
        let (g, h, k) = self.gains;
        let half: T = lit(0.5);
        let states = self
            .angle
            .iter_mut()
            .zip(self.speed.iter_mut())
            .zip(self.acceleration.iter_mut());
        for (&moved, ((a, v), acc)) in moved.iter().zip(states) {
            let predicted = *a + t * *v + half * t * t * *acc;
            let speed = *v + t * *acc;
            let r = moved - predicted;
            *a = predicted + g * r - moved;
            *v = speed + h * r;
            *acc += k * r;
        }
        self.speed()
    }

    /// Starts the observer at known wheel speeds (rad/s), e.g. at rest: the next `update` then
    /// sets the reference counts.
    pub fn start_at(&mut self, speeds: &Vector3<T>) {
        self.reset();
        self.speed = speeds.map(|s| s / self.rad_per_count);
        self.bootstrap = false;
    }

    /// The wheel speed estimates, rad/s.
    pub fn speed(&self) -> Vector3<T> {
        self.speed.map(|s| s * self.rad_per_count)
    }

    /// Back to no sample, estimates zero.
    pub fn reset(&mut self) {
        self.last = None;
        self.started = false;
        self.angle = zeros();
        self.speed = zeros();
        self.acceleration = zeros();
        self.bootstrap = true;
    }
}

/// The counter of an encoder of `counts_per_rev` counts per revolution at wheel angle `angle`
/// (rad from its zero): `floor(angle / (2π) · counts_per_rev)`, wrapping as a 32-bit counter.
#[inline]
pub fn encoder_count<T: Scalar>(angle: T, counts_per_rev: u32) -> i32 {
    let counts = (angle / T::two_pi() * lit(f64::from(counts_per_rev))).floor();
    // Wrap like the hardware counter: the low 32 bits, as i32.
    (crate::real::to_f64(counts) as i64) as u32 as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_constant_acceleration_without_lag() {
        // Exact (unquantised-to-the-count) angles from a fine encoder: 2²⁰ counts per turn.
        let n = 1 << 20;
        let period = 1e-3;
        let mut obs = EncoderObserver::<f64>::new(n, period, 300.0).expect("valid");
        let accel = 40.0; // rad/s²
        let mut err = 0.0;
        for k in 0..2000 {
            let t = period * f64::from(k);
            let angle = 5.0 * t + 0.5 * accel * t * t;
            let w = obs.update([encoder_count(angle, n), 0, encoder_count(-angle, n)]);
            err = (w.x - (5.0 + accel * t)).abs();
            assert!((w.x + w.z).abs() < 1e-3 * (1.0 + w.x.abs()));
        }
        // One count is 6e-6 rad: the steady-state error is quantisation, not lag.
        assert!(err < 0.05, "speed error {err} rad/s");
    }

    #[test]
    fn a_wheel_already_turning_is_seen_turning_from_the_second_sample() {
        // 4096 counts at 1 kHz (one count a period is 1.53 rad/s), the wheel at 20 rad/s from
        // before the first sample: the speed is within a count a period of it from the second
        // sample on, not the observer's ramp from zero (which took ~28 samples to come within
        // that).
        let (n, period) = (4096, 1e-3);
        let mut obs = EncoderObserver::<f64>::new(n, period, 1000.0).expect("valid");
        let count = core::f64::consts::TAU / f64::from(n) / period;
        for k in 0..40 {
            let angle = 0.3 + 20.0 * period * f64::from(k);
            let w = obs.update([encoder_count(angle, n); 3]);
            if k == 0 {
                assert_eq!(w.x, 0.0);
            } else {
                assert!((w.x - 20.0).abs() <= count, "sample {k}: {} rad/s", w.x);
            }
        }
        // After a reset it starts again from the counts; start_at gives the speeds instead.
        obs.reset();
        obs.update([0; 3]);
        assert!((obs.update([20; 3]).x - 20.0 * count).abs() < 1e-9);
        obs.start_at(&Vector3::repeat(5.0));
        obs.update([0; 3]);
        let w = obs.update([0; 3]);
        assert!(w.x < 5.0 && w.x > 0.0, "{}", w.x);
    }

    #[test]
    fn lag_under_a_changing_acceleration_is_as_documented() {
        // θ = A sin Ωt: the speed's second derivative has amplitude A Ω³, so the speed error
        // should be about 3 A Ω³ / ω_o² once the start-up transient has gone.
        let (n, period, bandwidth) = (1 << 24, 1e-3, 300.0);
        let (a, w) = (10.0, core::f64::consts::TAU);
        let mut obs = EncoderObserver::<f64>::new(n, period, bandwidth).expect("valid");
        let mut worst = 0.0f64;
        for k in 0..3000 {
            let t = period * f64::from(k);
            let est = obs.update([encoder_count(a * (w * t).sin(), n), 0, 0]);
            if t > 1.0 {
                worst = worst.max((est.x - a * w * (w * t).cos()).abs());
            }
        }
        let predicted = 3.0 * a * w * w * w / (bandwidth * bandwidth);
        assert!(
            worst > 0.5 * predicted && worst < 2.0 * predicted,
            "speed error {worst} rad/s, predicted {predicted}"
        );
    }

    #[test]
    fn counter_wrap_around_is_harmless() {
        let mut obs = EncoderObserver::<f32>::new(4096, 1e-3, 300.0).expect("valid");
        let mut count = i32::MAX - 5000;
        let mut w = Vector3::zeros();
        for _ in 0..3000 {
            count = count.wrapping_add(10); // 10 counts/ms = 15.3 rad/s
            w = obs.update([count, -count, 0]);
        }
        let expected = 10.0 * 1000.0 * core::f32::consts::TAU / 4096.0;
        assert!(
            (w.x - expected).abs() < 1e-3 * expected,
            "{} vs {expected}",
            w.x
        );
        assert!((w.y + expected).abs() < 1e-3 * expected);
    }

    #[test]
    fn counts_floor_and_wrap() {
        assert_eq!(encoder_count(0.0, 4096), 0);
        assert_eq!(encoder_count(-1e-9, 4096), -1);
        assert_eq!(encoder_count(core::f64::consts::TAU, 4096), 4096);
        let big = core::f64::consts::TAU * (f64::from(u32::MAX) + 10.0) / 4096.0;
        assert_eq!(encoder_count(big, 4096), 9);
        assert!(EncoderObserver::<f64>::new(0, 1e-3, 1.0).is_err());
    }
}
