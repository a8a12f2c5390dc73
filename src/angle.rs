//! Angles for firmware: wrapping, unwrapping and a phase accumulator whose precision does not
//! decay with time.
//!
//! An IMU reports yaw wrapped to (−π, π] while the reference heading `φ_d = ω_φ t` grows
//! without bound; the controllers' heading error is therefore taken modulo 2π
//! ([`wrap_angle`] of `φ − φ_d`, see [`crate::SlidingSurface::errors`]). Time kept as an `f32`
//! loses precision as it grows (at 600 s one ulp is 61 µs, i.e. 0.1 mm on the paper's circle);
//! a [`PhaseAccumulator`] keeps a periodic reference's phase as a wrapping 64-bit integer, exact
//! at any run length.

use nalgebra::SimdBool;

use crate::real::{lit, Real, Scalar};

/// `a` wrapped to (−π, π], rad (run by run). Exact (returns `a` itself) when `a` is already in
/// range.
#[inline(always)]
pub fn wrap_angle<T: Real>(a: T) -> T {
    let pi = T::simd_pi();
    let inside = a.simd_gt(-pi) & a.simd_le(pi);
    if inside.all() {
        return a;
    }
    let two_pi = T::simd_two_pi();
    let r = a - two_pi * (a / two_pi).simd_round();
    // r ≤ −π and r > π cannot both hold after the first correction: the else-if, as selects.
    let r = (r + two_pi).select(r.simd_le(-pi), r);
    let r = (r - two_pi).select(r.simd_gt(pi), r);
    a.select(inside, r)
}

/// The heading error `φ − φ_d` modulo 2π, in (−π, π], rad: the short way round, whether either
/// angle is wrapped or not.
#[inline]
pub fn angle_error<T: Real>(phi: T, phi_d: T) -> T {
    wrap_angle(phi - phi_d)
}

/// Unwraps a wrapped heading measurement into a continuous one: each sample moves the heading
/// by the short-way difference from the previous sample, so the result follows the robot
/// through any number of turns (as long as it turns less than π between samples).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadingUnwrapper<T> {
    /// `(last wrapped sample, turns)`, or `None` before the first sample.
    last: Option<(T, i32)>,
}

impl<T: Scalar> HeadingUnwrapper<T> {
    /// An unwrapper with no sample yet (its first output is its first input).
    pub fn new() -> Self {
        Self { last: None }
    }

    /// The continuous heading (rad) for the wrapped measurement `wrapped` (rad, any range); a
    /// non-finite sample is returned as it is and does not change the state.
    pub fn update(&mut self, wrapped: T) -> T {
        if !wrapped.is_finite() {
            return wrapped;
        }
        let turns = match self.last {
            None => 0,
            Some((last, turns)) => {
                let jump = wrapped - last;
                if jump > T::pi() {
                    turns - 1
                } else if jump < -T::pi() {
                    turns + 1
                } else {
                    turns
                }
            }
        };
        self.last = Some((wrapped, turns));
        wrapped + T::two_pi() * lit(f64::from(turns))
    }

    /// Whole turns counted so far (positive counter-clockwise).
    pub fn turns(&self) -> i32 {
        self.last.map_or(0, |(_, n)| n)
    }

    /// Back to no sample.
    pub fn reset(&mut self) {
        self.last = None;
    }
}

/// A phase that advances by a fixed angle every sample, kept as a wrapping 64-bit integer (one
/// turn = 2⁶⁴), as a direct digital synthesiser does: `f` turns per second at `rate` samples
/// per second. Its angle is exact to 2⁻⁶⁴ turn per sample at any run length, and is read in
/// (−π, π] rad; keeping time in a float instead loses a bit of phase every time `t` doubles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PhaseAccumulator {
    phase: u64,
    step: u64,
    initial: u64,
}

/// 2⁶⁴ as an `f64` (one turn of the accumulator).
const TURN: f64 = 18_446_744_073_709_551_616.0;

impl PhaseAccumulator {
    /// Phase starting at `start` rad, advancing `frequency` turns per second (Hz, any sign) at
    /// `sample_rate` samples per second (> 0; firmware knows its rate as a whole number). The
    /// step is computed once in `f64` (software `f64` on a microcontroller without a double FPU
    /// is fine here: it runs once). Returns `None` unless `|frequency| < sample_rate / 2` and
    /// `start` is finite.
    pub fn new(start: f64, frequency: f64, sample_rate: u32) -> Option<Self> {
        let per_sample = frequency / f64::from(sample_rate);
        let in_range = per_sample.is_finite() && per_sample.abs() < 0.5;
        if sample_rate == 0 || !in_range || !start.is_finite() {
            return None;
        }
        let to_fixed = |turns: f64| -> u64 {
            // The fractional turn in [−0.5, 0.5) as a signed fixed-point number, two's
            // complement: wrapping is then the integer's own.
            let frac = turns - <f64 as nalgebra::ComplexField>::round(turns);
            (frac * TURN) as i64 as u64
        };
        let initial = to_fixed(start / core::f64::consts::TAU);
        Some(Self {
            phase: initial,
            step: to_fixed(per_sample),
            initial,
        })
    }

    /// The current phase angle, in (−π, π] rad (to within one unit of the scalar's rounding).
    #[inline]
    pub fn angle<T: Scalar>(&self) -> T {
        let signed = self.phase as i64;
        lit::<T>(signed as f64) * lit::<T>(core::f64::consts::TAU / TURN)
    }

    /// Advances by one sample.
    #[inline]
    pub fn advance(&mut self) {
        self.phase = self.phase.wrapping_add(self.step);
    }

    /// Back to the start phase.
    pub fn reset(&mut self) {
        self.phase = self.initial;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn wrap_is_identity_in_range_and_lands_in_range() {
        for a in [0.0, 1.0, -3.0, PI, -PI + 1e-12] {
            assert_eq!(wrap_angle(a), a);
        }
        assert_eq!(wrap_angle(-PI), PI);
        for k in -50..50 {
            let a = 0.3 + 2.0 * PI * f64::from(k);
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI);
            assert!((w - 0.3).abs() < 1e-12, "{a} -> {w}");
        }
        assert_eq!(angle_error(PI - 0.1, -PI + 0.1), -0.2 + 2.0 * PI - 2.0 * PI);
    }

    #[test]
    fn unwrapper_follows_many_turns() {
        let mut u = HeadingUnwrapper::new();
        for k in 0..20_000 {
            let phi = -0.01 * f64::from(k);
            let got = u.update(wrap_angle(phi));
            assert!((got - phi).abs() < 1e-9, "step {k}: {got} vs {phi}");
        }
        assert_eq!(u.turns(), -32);
        assert!(u.update(f64::NAN).is_nan());
    }

    #[test]
    fn accumulator_keeps_phase_exactly() {
        // 1 Hz at 1 kHz: after 600 s (600 000 samples) it is back at the start phase.
        let mut p = PhaseAccumulator::new(0.25, 1.0, 1000).expect("valid");
        for _ in 0..600_000 {
            p.advance();
        }
        assert!((p.angle::<f64>() - 0.25).abs() < 1e-12);
        assert!((p.angle::<f32>() - 0.25).abs() < 1e-7);
        let mut q = PhaseAccumulator::new(0.0, -0.1, 1000).expect("valid");
        for _ in 0..2500 {
            q.advance();
        }
        assert!((q.angle::<f64>() + 0.25 * 2.0 * PI).abs() < 1e-12);
        assert!(PhaseAccumulator::new(0.0, 600.0, 1000).is_none());
        assert!(PhaseAccumulator::new(f64::NAN, 1.0, 1000).is_none());
    }
}
