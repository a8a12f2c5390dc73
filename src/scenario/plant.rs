//! The scenario's true plant (fixed or drifting parameters, plus the disturbance), and the true
//! plants of the runs one loop steps ([`LoopPlant`]: one run, or one per lane).

use std::vec::Vec;

use nalgebra::{SimdValue, Vector3};

use super::DisturbanceSpec;
use crate::lanes::LANES;
use crate::params::{Coefficients, RobotParams};
use crate::plant::{rk4_with, Heading, Plant, State};
use crate::real::{lit, Real};
use crate::sim::{retime, Dynamics};

/// The scenario's true plant: fixed or drifting parameters, plus the disturbance.
#[derive(Clone, Copy, Debug)]
pub(super) struct ScenarioPlant {
    pub(super) initial: Plant<f64>,
    /// The plant at the end of the drift, its start and its duration (s).
    pub(super) drift: Option<(Plant<f64>, f64, f64)>,
    pub(super) disturbance: Option<DisturbanceSpec>,
}

impl ScenarioPlant {
    /// The true plant's parameter sets: at the start, and at the end of a drift.
    pub(super) fn plants(&self) -> Vec<Plant<f64>> {
        let mut v = std::vec![self.initial];
        v.extend(self.drift.map(|(target, _, _)| target));
        v
    }
}

/// The true plants of the runs one loop steps, `T` (one run, or one per lane): each run's
/// [`ScenarioPlant`], with time in `f64`. What differs from run to run (the parameters, the
/// disturbance) is gathered here; the arithmetic is the plant's, over `T`, so that a lane
/// computes what its run alone computes, bit for bit.
#[derive(Clone, Debug)]
pub(super) struct LoopPlant<T: Real> {
    initial: Plant<T>,
    drift: Option<Drift<T>>,
    /// The disturbances that are constant (zero for the runs with none or a varying one).
    constant: Vector3<T>,
    /// The disturbances that vary in time, run by run (evaluated at every stage time).
    varying: [Option<DisturbanceSpec>; LANES],
    any_varying: bool,
}

/// A drift of the runs (the same start and duration; every run drifts from its own initial
/// parameters to its own target).
#[derive(Clone, Debug)]
struct Drift<T: Real> {
    target: Plant<T>,
    /// Every lane's parameters at the drift's start (its own initial ones) and end.
    from: RobotParams<T>,
    to: RobotParams<T>,
    start: f64,
    duration: f64,
}

impl<T: Real> LoopPlant<T> {
    /// The plants of `runs` (1 to [`LANES`] of them, sharing any drift's start and duration; the
    /// lanes past them padded with the first's plant, undisturbed). `None` where a run's plant
    /// does not fit `T` (or there is no run).
    // Never inlined: set-up, once a group; inlined into the vectorised lane loop its per-lane
    // loads became gathers (tests/python/test_no_gathers.py).
    #[inline(never)]
    pub(super) fn of(runs: &[ScenarioPlant]) -> Option<Self> {
        let fits = |p: &Plant<f64>| p.params().cast::<T::Scalar>().is_ok();
        let all = runs.iter().flat_map(|r| r.plants());
        if runs.is_empty() || !all.into_iter().all(|p| fits(&p)) {
            return None;
        }
        Some(Self::build(runs))
    }

    /// [`LoopPlant::of`] of plants that fit `T` (any other is taken as the default plant).
    #[inline(never)]
    fn build(runs: &[ScenarioPlant]) -> Self {
        let plant_of = |p: &RobotParams<f64>| -> Plant<T::Scalar> {
            p.cast().map(Plant::new).unwrap_or_default()
        };
        let run = |l: usize| runs.get(l).or(runs.first());
        let initial: [Plant<T::Scalar>; LANES] = core::array::from_fn(|l| {
            run(l).map_or_else(Plant::default, |r| plant_of(r.initial.params()))
        });
        // Every run's own drift target; the start and duration are the group's (its key).
        let drift = runs
            .first()
            .and_then(|r| r.drift)
            .map(|(_, start, duration)| {
                let ends: [Plant<T::Scalar>; LANES] = core::array::from_fn(|l| {
                    let d = run(l).and_then(|r| r.drift);
                    d.map_or_else(
                        || initial.get(l).copied().unwrap_or_default(),
                        |(target, _, _)| plant_of(target.params()),
                    )
                });
                let target = Plant::from_fn(|l| ends.get(l).copied().unwrap_or_default());
                Drift {
                    from: *Plant::<T>::from_fn(|l| initial.get(l).copied().unwrap_or_default())
                        .params(),
                    to: *target.params(),
                    target,
                    start,
                    duration,
                }
            });
        let disturbance = |l: usize| runs.get(l).and_then(|r| r.disturbance);
        let constant = Vector3::from_fn(|c, _| {
            T::from_fn(|l| {
                let d = disturbance(l).and_then(|d| d.constant());
                d.and_then(|d| d.get(c).copied())
                    .map_or(nalgebra::zero(), nalgebra::convert)
            })
        });
        let varying = core::array::from_fn(|l| disturbance(l).filter(|d| d.constant().is_none()));
        Self {
            initial: Plant::from_fn(|l| initial.get(l).copied().unwrap_or_default()),
            drift,
            constant,
            any_varying: varying.iter().any(Option::is_some),
            varying,
        }
    }

    /// Every run's disturbance at time `t`, s.
    #[inline(always)]
    fn disturbance(&self, t: f64) -> Vector3<T> {
        let mut d = self.constant;
        if self.any_varying {
            for (l, spec) in self.varying.iter().enumerate() {
                if let Some(spec) = spec {
                    d.replace(l, spec.at(t).map(nalgebra::convert));
                }
            }
        }
        d
    }

    /// Every run's plant at time `t` (s): drifting, the parameters between the drift's ends run
    /// by run (in `f64`, as the run alone does).
    #[inline]
    fn plant_at(&self, t: f64) -> Plant<T> {
        match &self.drift {
            Some(d) if t >= d.start => {
                if t >= d.start + d.duration {
                    return d.target;
                }
                let s = (t - d.start) / d.duration;
                // Every lane's parameters between its drift's ends, in `T`.
                Plant::new(d.from.lerp(&d.to, lit(s)))
            }
            _ => self.initial,
        }
    }

    /// One RK4 step of `plant` from `(t, x)` with `heading` its sine and cosine, the
    /// disturbance at the stages' times (t, t + h/2 twice, t + h).
    #[inline(always)]
    fn step_on(
        &self,
        plant: &Plant<T>,
        t: f64,
        x: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: f64,
    ) -> State<T> {
        let c = plant.coefficients();
        self.step_with([c, c, c], t, x, heading, u, h)
    }

    /// One RK4 step with the plant's coefficients at t, t + h/2 (two stages) and t + h
    /// (`coeffs`), the disturbance at the stages' times.
    #[inline(always)]
    fn step_with(
        &self,
        coeffs: [&Coefficients<T>; 3],
        t: f64,
        x: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: f64,
    ) -> State<T> {
        let half = h * 0.5;
        let (d0, d1, d2) = (
            self.disturbance(t),
            self.disturbance(t + half),
            self.disturbance(t + h),
        );
        // The stages ask for it at t, t + h/2 twice, and t + h, in order.
        let mut stage = 0usize;
        let disturbance = |_, _: &State<T>| {
            stage += 1;
            match stage {
                1 => d0,
                2 | 3 => d1,
                _ => d2,
            }
        };
        rk4_with(retime(t), x, heading, u, retime(h), coeffs, disturbance)
    }

    /// Every run's coefficients at time `t` (s) of drift `d`: the parameters between the
    /// drift's ends run by run, in `T` (as [`LoopPlant::plant_at`]'s).
    #[inline(always)]
    fn coefficients_at(&self, d: &Drift<T>, t: f64) -> Coefficients<T> {
        if t < d.start {
            return *self.initial.coefficients();
        }
        if t >= d.start + d.duration {
            return *d.target.coefficients();
        }
        d.from
            .lerp(&d.to, lit((t - d.start) / d.duration))
            .coefficients()
    }

    /// One RK4 step within drift `d`: each stage's coefficients at its time (t, t + h/2 for two
    /// stages, t + h).
    #[inline(always)]
    fn step_within_drift(
        &self,
        d: &Drift<T>,
        t: f64,
        x: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: f64,
    ) -> State<T> {
        let half = h * 0.5;
        let (c0, c1, c2) = (
            self.coefficients_at(d, t),
            self.coefficients_at(d, t + half),
            self.coefficients_at(d, t + h),
        );
        self.step_with([&c0, &c1, &c2], t, x, heading, u, h)
    }
}

impl LoopPlant<f64> {
    /// The true plant of one run alone (every plant fits `f64`).
    pub(super) fn alone(run: &ScenarioPlant) -> Self {
        Self::build(core::slice::from_ref(run))
    }
}

impl<T: Real> Dynamics<T, f64> for LoopPlant<T> {
    #[inline]
    fn derivative(&self, t: f64, x: &State<T>, u: &Vector3<T>) -> State<T> {
        self.plant_at(t).derivative(x, u, &self.disturbance(t))
    }

    #[inline(always)]
    fn rk4_step(
        &self,
        t: f64,
        x: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: f64,
    ) -> State<T> {
        if self.drift.is_some() {
            return self.drifting_step(t, x, heading, u, h);
        }
        self.step_on(&self.initial, t, x, heading, u, h)
    }
}

impl<T: Real> LoopPlant<T> {
    /// [`Dynamics::rk4_step`] of drifting plants: each stage's coefficients at its time, or the
    /// drift's ends outside it. Inlined into the step loop as the fixed plants' step is (out of
    /// line it was compiled without the loop's instruction set).
    #[inline(always)]
    fn drifting_step(
        &self,
        t: f64,
        x: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: f64,
    ) -> State<T> {
        match &self.drift {
            // Parameters change within the step: each stage's plant at the stage's time.
            Some(d) if t + h > d.start && t < d.start + d.duration => {
                self.step_within_drift(d, t, x, heading, u, h)
            }
            Some(d) if t >= d.start + d.duration => self.step_on(&d.target, t, x, heading, u, h),
            _ => self.step_on(&self.initial, t, x, heading, u, h),
        }
    }
}
