//! The crate's one error type.

use core::fmt::{self, Write};

/// What a value was expected to be, for [`Error::InvalidParameter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expected {
    /// Finite (not NaN, not infinite).
    Finite,
    /// Finite and strictly greater than zero.
    Positive,
    /// Finite and greater than or equal to zero.
    NonNegative,
    /// A whole multiple of the integration step (the control period).
    MultipleOfStep,
    /// At least one integration step.
    AtLeastOneStep,
    /// A parameter for which the derived coefficient (named) is finite, and > 0 for b1, b2.
    FiniteCoefficient(&'static str),
    /// At least two points.
    AtLeastTwoPoints,
    /// Strictly increasing.
    Increasing,
    /// As many entries as there are times.
    OnePerTime,
    /// Above what the reference's feed-forward needs (see `Scenario::feedforward`).
    Feasible,
    /// Within the divergence bound `state_bound` (each component's magnitude).
    WithinStateBound,
    /// A decimation that keeps a recorded trace within the scenario layer's `MAX_TRACE_ROWS`.
    TraceFits,
    /// A `dt` and `t_end` that give at most 1e15 integration steps.
    NotTooManySteps,
    /// Times far enough apart that the reference's derivatives stay finite.
    ResolvableTimes,
    /// Parameters whose noise standard deviation `sqrt(power / sample_time)` is finite.
    FiniteNoise,
    /// A leakage σ with `σ · control_period ≤ 1` (a larger one overshoots every sample).
    StableLeakage,
    /// A whole multiple of `dt` from 0 up to the control period.
    DelayWithinPeriod,
    /// A probability in [0, 1).
    Probability,
    /// Set together with another field (named).
    Needs(&'static str),
    /// A trace buffer with room for every row of the run (its rows × the field's values per
    /// row).
    TraceRoom,
    /// A value for which the products the controller forms with it stay finite.
    NoOverflow,
    /// A momentum factor in [0, 1).
    MomentumFactor,
    /// A weight within the adaptation's plausible range, ±`MAX_WEIGHT`.
    PlausibleWeight,
    /// A divergence bound up to `MAX_MEASUREMENT`.
    PlausibleBound,
    /// A learning rate in [0, `MAX_LEARNING_RATE`].
    PlausibleRate,
    /// A leakage rate (σ or σₑ) in [0, `MAX_LEARNING_RATE`] per s.
    PlausibleLeakage,
    /// A value an `f32` holds (a setting of a `float` controller).
    FitsFloat,
    /// A value within a plausible range, as described (the C kit's ranges, checked at init:
    /// `capi/src/ranges.rs`).
    Within(&'static str),
}

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Expected::Finite => "a finite number",
            Expected::Positive => "a finite number > 0",
            Expected::NonNegative => "a finite number >= 0",
            Expected::MultipleOfStep => "a whole multiple (>= 1) of the integration step dt",
            Expected::AtLeastOneStep => "a duration of at least one integration step dt",
            Expected::FiniteCoefficient(name) => {
                return write!(
                    f,
                    "a value for which the plant coefficient {name} it enters is finite{} with the other parameters as given (this one is too small or too large)",
                    if name.contains('b') { " and within [1e-12, 1e12]" } else { " and within ±1e12" }
                )
            }
            Expected::AtLeastTwoPoints => "at least 2 points",
            Expected::Increasing => "strictly increasing times",
            Expected::OnePerTime => "one pose [x, y, phi] per time",
            Expected::Feasible => {
                "a limit the reference can meet: its feed-forward input needs more (see omnismc.feasibility)"
            }
            Expected::WithinStateBound => "a value within state_bound in magnitude",
            Expected::TraceFits => {
                "a decimation that keeps the trace under 10 million rows (raise record_every, or run metrics only)"
            }
            Expected::NotTooManySteps => {
                "a dt and t_end that give at most 1e15 integration steps (t_end / dt)"
            }
            Expected::ResolvableTimes => {
                "times far enough apart that the reference's velocity and acceleration stay finite"
            }
            Expected::FiniteNoise => {
                "a value for which the noise's standard deviation sqrt(power / sample_time) is at \
                 most 1e+05 (a tenth of MAX_MEASUREMENT, beyond which the controllers refuse a \
                 measurement as a glitch)"
            }
            Expected::StableLeakage => {
                "a rate with rate * control_period <= 1 (for e_modification: per m/s of the sliding variable); a larger one overshoots every sample"
            }
            Expected::DelayWithinPeriod => {
                "a whole multiple of dt from 0 up to control_period (a slower controller overruns its period)"
            }
            Expected::Probability => "a probability in [0, 1)",
            Expected::Needs(other) => return write!(f, "a value set together with {other}"),
            Expected::Within(range) => range,
            Expected::MomentumFactor => {
                "a momentum factor in [0, 1) (from 1 on the momentum term grows without bound)"
            }
            Expected::PlausibleWeight => {
                "a weight within ±1e+06, the plausible range of the adaptation (MAX_WEIGHT)"
            }
            Expected::FitsFloat => {
                "a value a float holds: within ±3.4e+38, and 0 or at least 1.2e-38 in magnitude"
            }
            Expected::PlausibleRate => {
                "a learning rate in [0, 1e+06] without a weight_bound (MAX_LEARNING_RATE: beyond \
                 it a sample's step leaves the weights' plausible range and every sample would be \
                 refused)"
            }
            Expected::PlausibleLeakage => {
                "a rate in [0, 1e+06] per s (beyond it rate · period > 1 at any sampling slower \
                 than 1 MHz: every sample's step would overshoot, and be refused)"
            }
            Expected::PlausibleBound => {
                "a bound > 0 and at most 1e+06 (the controllers refuse a measurement beyond it as a glitch: MAX_MEASUREMENT)"
            }
            Expected::NoOverflow => {
                "a value for which the controller's products stay finite (this one overflows them)"
            }
            Expected::TraceRoom => {
                "a buffer (its length given) with room for every trace row: trace_rows x the field's values per row"
            }
        })
    }
}

/// Everything that can go wrong in omnismc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// A setting failed validation at construction. `field` names it as the API does.
    InvalidParameter {
        /// The field, e.g. `"mass"` or `"eta[1]"`; empty when the value is the whole input (a
        /// set of parameters that is invalid together).
        field: &'static str,
        /// The offending value (converted to `f64`).
        value: f64,
        /// What the value should have been.
        expected: Expected,
    },
    /// The closed loop left the finite region or the configured state bound.
    Diverged {
        /// The integration step at which the bad state appeared (state index, 0 = initial).
        step: u64,
        /// Simulation time of that state, s.
        time: f64,
        /// The state `[x, y, φ, ẋ, ẏ, φ̇]` that failed the check (SI units).
        state: [f64; 6],
        /// Index of the first component that tripped: not finite, or beyond `bound`.
        component: usize,
        /// The divergence bound `state_bound` in force.
        bound: f64,
    },
    /// The run was asked to stop (e.g. Ctrl-C) before its end.
    Interrupted {
        /// The last integration step run.
        step: u64,
        /// Its time, s.
        time: f64,
    },
    /// A buffer whose size comes from the settings could not be allocated.
    OutOfMemory {
        /// Its size, bytes.
        bytes: u64,
    },
}

/// A number as C's `%.10g` writes it (Python's `f"{x:.10g}"`): at most 10 significant digits,
/// trailing zeros dropped, an exponent beyond 1e10 or below 1e-4 (`1e+300`, `2.5e-07`): every
/// number in a message, never 300 digits.
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Digits(self.0, 10).fmt(f)
    }
}

/// A number as C's `%.{n}g` writes it, `n` significant digits (see [`Num`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Digits(pub f64, pub i32);

impl fmt::Display for Digits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Digits(x, digits) = *self;
        let digits = digits.clamp(1, 17);
        if !x.is_finite() {
            return f.write_str(if x.is_nan() {
                "nan"
            } else if x > 0.0 {
                "inf"
            } else {
                "-inf"
            });
        }
        if x == 0.0 {
            return f.write_str(if x.is_sign_negative() { "-0" } else { "0" });
        }
        // The decimal exponent after rounding to `digits` significant digits.
        let mut buf = FmtBuf::new();
        let _ = write!(buf, "{:.*e}", (digits - 1) as usize, x);
        let text = buf.as_str();
        let (mantissa, exp) = text.split_once('e').unwrap_or((text, "0"));
        let exp: i32 = exp.parse().unwrap_or(0);
        let trim = |s: &str| -> usize {
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').len()
            } else {
                s.len()
            }
        };
        if (-4..digits).contains(&exp) {
            let mut plain = FmtBuf::new();
            let _ = write!(plain, "{:.*}", (digits - 1 - exp).max(0) as usize, x);
            let p = plain.as_str();
            f.write_str(p.get(..trim(p)).unwrap_or(p))
        } else {
            let m = mantissa.get(..trim(mantissa)).unwrap_or(mantissa);
            let sign = if exp < 0 { '-' } else { '+' };
            write!(f, "{m}e{sign}{:02}", exp.unsigned_abs())
        }
    }
}

/// A small stack buffer to format into (no_std: no `String`).
struct FmtBuf {
    bytes: [u8; 64],
    len: usize,
}

impl FmtBuf {
    fn new() -> Self {
        Self {
            bytes: [0; 64],
            len: 0,
        }
    }
    fn as_str(&self) -> &str {
        core::str::from_utf8(self.bytes.get(..self.len).unwrap_or(&[])).unwrap_or("")
    }
}

impl fmt::Write for FmtBuf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let dst = self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?;
        dst.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// The names of the state components `[x, y, φ, ẋ, ẏ, φ̇]`, as errors and traces spell them.
pub const STATE_NAMES: [&str; 6] = ["x", "y", "phi", "xdot", "ydot", "phidot"];

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                field: "",
                value,
                expected,
            } => write!(f, "invalid value {}: expected {expected}", Num(*value)),
            Error::InvalidParameter {
                field,
                value,
                expected,
            } => write!(f, "invalid {field} = {}: expected {expected}", Num(*value)),
            Error::Diverged {
                step,
                time,
                state,
                component,
                bound,
            } => {
                let name = STATE_NAMES.get(*component).copied().unwrap_or("?");
                let v = state.get(*component).copied().unwrap_or(f64::NAN);
                let [a, b, c, d, e, g] = state.map(Num);
                write!(
                    f,
                    "simulation diverged at t = {} s (step {step}): {name} = {} ",
                    Num(*time),
                    Num(v)
                )?;
                if v.is_finite() {
                    write!(f, "is beyond state_bound = {}", Num(*bound))?;
                } else {
                    f.write_str("is not finite")?;
                }
                write!(
                    f,
                    "; state [x, y, phi, xdot, ydot, phidot] = [{a}, {b}, {c}, {d}, {e}, {g}]"
                )
            }
            Error::Interrupted { step, time } => {
                write!(f, "run interrupted at t = {} s (step {step})", Num(*time))
            }
            Error::OutOfMemory { bytes } => {
                // In the unit that reads ("0.000 GB" said nothing of a small trace).
                let b = *bytes as f64;
                let (size, unit) = match b {
                    _ if b >= 1e9 => (b / 1e9, "GB"),
                    _ if b >= 1e6 => (b / 1e6, "MB"),
                    _ => (b, "bytes"),
                };
                write!(
                    f,
                    "cannot allocate {} {unit} for the trace: raise record_every, or run metrics only (simulate_metrics, trace=False)",
                    Digits(size, 3)
                )
            }
        }
    }
}

impl core::error::Error for Error {}

/// Checks one scalar setting; returns it unchanged when it passes.
pub(crate) fn check<T: crate::Scalar>(
    field: &'static str,
    value: T,
    expected: Expected,
) -> Result<T, Error> {
    let ok = value.is_finite()
        && match expected {
            Expected::Positive => value > T::zero(),
            Expected::NonNegative => value >= T::zero(),
            _ => true,
        };
    if ok {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            field,
            value: crate::real::to_f64(value),
            expected,
        })
    }
}

/// Checks each entry of a fixed-size vector; `fields[i]` names entry `i`.
pub(crate) fn check_each<T: crate::Scalar, const N: usize>(
    fields: [&'static str; N],
    values: &nalgebra::SVector<T, N>,
    expected: Expected,
) -> Result<(), Error> {
    for (field, value) in fields.iter().zip(values.iter()) {
        check(field, *value, expected)?;
    }
    Ok(())
}
