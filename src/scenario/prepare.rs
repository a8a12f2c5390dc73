//! What a run needs from its reference, checked and built before it starts: the initial state,
//! the controller (its input scales), the feasibility of the actuator limits.

use std::string::{String, ToString};
use std::{vec, vec::Vec};

use nalgebra::SMatrix;

use super::{controller::AnyController, reference::AnyReference, Input, ParameterError, Scenario};
use crate::controller::NET_INPUTS;
use crate::error::Expected;
use crate::params::RobotParams;
use crate::plant::{Plant, State};
use crate::trajectory::Trajectory;

/// A limit whose margin over the feed-forward's need is below this leaves little for feedback
/// (Python warns with `FeasibilityWarning`).
pub const TIGHT_MARGIN: f64 = 1.25;

/// What a reference asks of the actuators: the feed-forward `u_ff = B(φ_d)⁻¹(β̈_d − A β̇_d)`,
/// on the controller's model and on the true plant. Sampled at every control period over the
/// first [`DENSE_SAMPLES`] periods and at as many more instants spread over the whole run (a
/// Kronecker sequence, so that a periodic reference is seen at all its phases however long the
/// run); the rate is the change over one control period, which is what a rate limit bounds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Feasibility {
    /// `max |u_ff,i|` on the controller's model, input units.
    pub peak_input: f64,
    /// `max |Δu_ff,i| / control_period` on the controller's model, input units per second.
    pub peak_rate: f64,
    /// The same peaks on the true plant (`plant_params`; the larger of its start and drift
    /// target).
    pub plant_peak_input: f64,
    /// See `plant_peak_input`.
    pub plant_peak_rate: f64,
    /// The smallest limit / need ratio over `input_limit` and `rate_limit` on the model;
    /// `None` without limits. Below 1 the scenario is refused; below [`TIGHT_MARGIN`] it is
    /// tight.
    pub margin: Option<f64>,
    /// The same ratio on the true plant: below 1 the reference is out of reach of the real
    /// actuators although the controller's model thinks otherwise (a warning, not an error).
    pub plant_margin: Option<f64>,
}

impl Feasibility {
    /// `self` when its margin on the model is below [`TIGHT_MARGIN`] or the true plant needs
    /// more than a limit; `None` otherwise.
    pub fn tight(self) -> Option<Self> {
        let tight = self.margin.is_some_and(|m| m < TIGHT_MARGIN)
            || self.plant_margin.is_some_and(|m| m < 1.0);
        tight.then_some(self)
    }
}

/// Instants of the feasibility check at the control period from t = 0 (and as many more over
/// the whole run).
pub const DENSE_SAMPLES: u32 = 50_000;

/// `(max |u_ff|, max |Δu_ff| / period)` of `reference` on each of `plants`, into `peaks`
/// (every entry reset first; entries past `plants.len()` stay `(0, 0)`; see [`Feasibility`]). The reference and its heading's sine and cosine are
/// sampled once an instant for every plant: they cost more than a plant's input.
pub(super) fn feedforward_peaks<R: Trajectory<f64> + ?Sized>(
    plants: &[Plant<f64>],
    reference: &R,
    t_end: f64,
    period: f64,
    peaks: &mut [(f64, f64)],
) {
    peaks.iter_mut().for_each(|p| *p = (0.0, 0.0));
    let sample = |t: f64| {
        let r = reference.sample(t);
        (r, crate::Heading::new(r.position.z))
    };
    let mut at = |t: f64| {
        let ((ra, ha), (rb, hb)) = (sample(t), sample(t + period));
        for (plant, (input, rate)) in plants.iter().zip(peaks.iter_mut()) {
            let u = |r: &crate::Reference<f64>, h| {
                let v = r.acceleration - plant.a_matrix(r.velocity.z) * r.velocity;
                plant.solve_input(h, &v)
            };
            let (a, b) = (u(&ra, &ha), u(&rb, &hb));
            *input = input.max(a.amax()).max(b.amax());
            *rate = rate.max((b - a).amax() / period);
        }
    };
    let dense = (t_end / period).min(f64::from(DENSE_SAMPLES)) as u32;
    for k in 0..=dense {
        at(period * f64::from(k));
    }
    // The golden ratio's fractional part: t_k = frac(k·α)·t_end covers [0, t_end] evenly, and
    // so do the phases of any period incommensurate with α·t_end.
    let alpha = 0.618_033_988_749_894_8;
    for k in 1..=DENSE_SAMPLES {
        at((f64::from(k) * alpha).fract() * (t_end - period).max(0.0));
    }
}

/// Refuses a reference the robot cannot follow within the scenario's state bound: one whose
/// position or velocity leaves it, or whose acceleration is not finite, over the run (a data
/// reference: over its samples). A line at 1e300 m/s, samples 1e-15 s apart or near 1e300 m
/// are refused here, naming the reference, rather than met as a divergence.
pub(super) fn check_reference(
    s: &Scenario,
    reference: &AnyReference,
) -> Result<(), ParameterError> {
    use nalgebra::Vector3;
    let peaks = match reference {
        AnyReference::Samples(r) => r.peaks(),
        AnyReference::Waypoints(r) => r.peaks(),
        other => {
            let mut peaks = [Vector3::<f64>::zeros(); 3];
            for k in 0..=2000u32 {
                let r = other.sample(s.t_end * f64::from(k) / 2000.0);
                for (p, v) in peaks
                    .iter_mut()
                    .zip([r.position, r.velocity, r.acceleration])
                {
                    *p = p.zip_map(&v, |p, v| {
                        if p.is_nan() || !v.is_finite() {
                            f64::NAN
                        } else {
                            p.max(v.abs())
                        }
                    });
                }
            }
            peaks
        }
    };
    let names = ["position", "velocity", "acceleration"];
    for ((peak, name), bounded) in peaks.iter().zip(names).zip([true, true, false]) {
        for (i, v) in peak.iter().enumerate() {
            if v.is_nan() || (bounded && *v > s.state_bound) {
                let within = if bounded {
                    std::format!(" and within state_bound ({})", crate::Num(s.state_bound))
                } else {
                    std::string::String::new()
                };
                return Err(ParameterError::new(
                    std::format!("reference.{}", s.reference.kind()),
                    super::Input::Float(*v),
                    std::format!(
                        "a reference whose {name} stays finite{within} over the run (its {name}[{i}] reaches {}; a robot that followed it would diverge)",
                        crate::Num(*v)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The initial state: `initial_state`, or at rest on `reference`'s pose at t = 0; each
/// component within `state_bound`.
pub(super) fn start_state<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    reference: &R,
) -> Result<State<f64>, ParameterError> {
    let start = match s.initial_state {
        Some(x) => x,
        None => {
            let p = reference.sample(0.0).position;
            [p.x, p.y, p.z, 0.0, 0.0, 0.0]
        }
    };
    for (i, v) in start.iter().enumerate() {
        if v.is_nan() || v.abs() > s.state_bound {
            // At rest on the reference's start pose when no initial state is given: then it is
            // the reference's value that is out of bounds.
            let (field, why) = match s.initial_state {
                Some(_) => (std::format!("initial_state[{i}]"), String::new()),
                None => (
                    std::format!("reference position[{i}]"),
                    String::from(" (the reference at t = 0 s, where the run starts)"),
                ),
            };
            return Err(ParameterError::new(
                field,
                Input::Float(*v),
                Expected::WithinStateBound.to_string() + &why,
            ));
        }
    }
    Ok(State::from(start))
}

/// The scenario's controller for `reference` (`input_scale = "auto"` takes its ranges).
pub(super) fn build_controller<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    model: RobotParams<f64>,
    period: f64,
    reference: &R,
) -> Result<AnyController, ParameterError> {
    let ranges = if s.controller.needs_ranges() {
        Some(input_ranges(reference, s.t_end))
    } else {
        None
    };
    s.controller
        .build(model, s.surface, s.input_limit, period, ranges)
}

/// The feasibility of `reference` on the model and the true `plants` (see [`Feasibility`]).
pub(super) fn feasibility_of<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    model: RobotParams<f64>,
    plants: &[Plant<f64>],
    period: f64,
    reference: &R,
) -> Feasibility {
    // The model first, then the true plants (its start and drift target).
    let all: Vec<Plant<f64>> = core::iter::once(Plant::new(model))
        .chain(plants.iter().copied())
        .collect();
    let mut peaks = vec![(0.0, 0.0); all.len()];
    feedforward_peaks(&all, reference, s.t_end, period, &mut peaks);
    let (peak_input, peak_rate) = peaks.first().copied().unwrap_or_default();
    let (plant_peak_input, plant_peak_rate) = peaks
        .iter()
        .skip(1)
        .fold((0.0f64, 0.0f64), |(a, b), (c, d)| (a.max(*c), b.max(*d)));
    let margin = |input: f64, rate: f64| {
        [
            s.input_limit.map(|l| l / input.max(1e-300)),
            s.rate_limit.map(|l| l / rate.max(1e-300)),
        ]
        .into_iter()
        .flatten()
        .reduce(f64::min)
    };
    Feasibility {
        peak_input,
        peak_rate,
        plant_peak_input,
        plant_peak_rate,
        margin: margin(peak_input, peak_rate),
        plant_margin: margin(plant_peak_input, plant_peak_rate),
    }
}

/// With actuator limits: the feasibility, or the limit the reference's feed-forward exceeds
/// on the model refused. Without: `None` (nothing to check).
pub(super) fn check_limits<R: Trajectory<f64> + ?Sized>(
    s: &Scenario,
    model: RobotParams<f64>,
    plants: &[Plant<f64>],
    period: f64,
    reference: &R,
) -> Result<Option<Feasibility>, ParameterError> {
    if s.input_limit.is_none() && s.rate_limit.is_none() {
        return Ok(None);
    }
    let f = feasibility_of(s, model, plants, period, reference);
    let refuse = |field: &str, v: f64| {
        ParameterError::new(field, Input::Float(v), Expected::Feasible.to_string())
    };
    if let Some(limit) = s.input_limit.filter(|l| f.peak_input > *l) {
        return Err(refuse("input_limit", limit));
    }
    if let Some(limit) = s.rate_limit.filter(|l| f.peak_rate > *l) {
        return Err(refuse("rate_limit", limit));
    }
    Ok(Some(f))
}

/// What a run needs that depends on its reference (see [`ValidScenario::parts_for`](super::ValidScenario::parts_for)).
#[derive(Clone, Debug)]
pub struct RunParts {
    /// The initial state.
    pub start: State<f64>,
    /// The scenario's controller for this reference.
    pub controller: AnyController,
    /// The feasibility of the actuator limits (`None` without limits).
    pub feasibility: Option<Feasibility>,
}

/// The operating ranges `input_scale = "auto"` uses ([`AsmcRbfSettings::operating_ranges`]).
pub(super) fn input_ranges<R: Trajectory<f64> + ?Sized>(
    reference: &R,
    t_end: f64,
) -> SMatrix<f64, NET_INPUTS, 3> {
    crate::AsmcRbfSettings::operating_ranges(reference, t_end)
}
