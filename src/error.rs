//! The crate's one error type.

use core::fmt;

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
    /// Physical parameters whose derived coefficient (named) is finite, and > 0 for b1, b2.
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
    /// A step that gives at most 1e15 steps over the run.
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
                    "parameters whose derived coefficient {name} is finite{} (some values are too small or too large together)",
                    if name.starts_with('b') { " and > 0" } else { "" }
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
            Expected::NotTooManySteps => "a step that gives at most 1e15 steps over t_end",
            Expected::ResolvableTimes => {
                "times far enough apart that the reference's velocity and acceleration stay finite"
            }
            Expected::FiniteNoise => {
                "a hold time for which the noise's standard deviation sqrt(power / sample_time) is finite"
            }
            Expected::StableLeakage => "a leakage with leakage * control_period <= 1",
            Expected::DelayWithinPeriod => {
                "a whole multiple of dt from 0 up to control_period (a slower controller overruns its period)"
            }
            Expected::Probability => "a probability in [0, 1)",
            Expected::Needs(other) => return write!(f, "a value set together with {other}"),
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

/// The names of the state components `[x, y, φ, ẋ, ẏ, φ̇]`, as errors and traces spell them.
pub const STATE_NAMES: [&str; 6] = ["x", "y", "phi", "xdot", "ydot", "phidot"];

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter {
                field: "",
                value,
                expected,
            } => write!(f, "invalid value {value}: expected {expected}"),
            Error::InvalidParameter {
                field,
                value,
                expected,
            } => write!(f, "invalid {field} = {value}: expected {expected}"),
            Error::Diverged {
                step,
                time,
                state,
                component,
                bound,
            } => {
                let name = STATE_NAMES.get(*component).copied().unwrap_or("?");
                let v = state.get(*component).copied().unwrap_or(f64::NAN);
                let why = if v.is_finite() {
                    "beyond state_bound"
                } else {
                    "not finite"
                };
                write!(
                    f,
                    "simulation diverged at t = {time} s (step {step}): {name} = {v} is {why} ({bound}); state [x, y, phi, xdot, ydot, phidot] = {state:?}"
                )
            }
            Error::Interrupted { step, time } => {
                write!(f, "run interrupted at t = {time} s (step {step})")
            }
            Error::OutOfMemory { bytes } => write!(
                f,
                "cannot allocate {:.3} GB for the trace: raise record_every, or run metrics only (simulate_metrics, trace=False)",
                *bytes as f64 / 1e9
            ),
        }
    }
}

impl core::error::Error for Error {}

/// Checks one scalar setting; returns it unchanged when it passes.
pub(crate) fn check<T: crate::Real>(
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
pub(crate) fn check_each<T: crate::Real, const N: usize>(
    fields: [&'static str; N],
    values: &nalgebra::SVector<T, N>,
    expected: Expected,
) -> Result<(), Error> {
    for (field, value) in fields.iter().zip(values.iter()) {
        check(field, *value, expected)?;
    }
    Ok(())
}
