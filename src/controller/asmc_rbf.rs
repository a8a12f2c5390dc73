//! The paper's adaptive sliding-mode controller with RBF networks (ASMC-RBF), eqs (20)–(27).

use nalgebra::{SMatrix, SimdBool, SimdValue, Vector3};

use super::{Controller, Diagnostics, Errors, SlidingSurface};
use crate::error::{Error, Expected};
use crate::params::RobotParams;
use crate::plant::{Heading, Plant, State};
use crate::rbf::{MomentumWeights, RbfNet, MAX_WEIGHT};
use crate::real::{filled, lit, to_f64, zeros, Real, Scalar};
use crate::trajectory::Reference;

mod settings;

#[cfg(feature = "std")]
pub(crate) use settings::data;

pub use settings::{AsmcRbfSettings, INITIAL_WEIGHT_NAMES, INPUT_SCALE_NAMES, NET_INPUTS, NEURONS};

/// ASMC-RBF: the sliding-mode law with `Â` estimated by three Gaussian RBF networks,
/// `f1 = Wᵀh₁ ≈ a1`, `f2 = Vᵀh₂ ≈ a2`, `f3 = Zᵀh₃ ≈ a3` (eqs 24–27), net `i` fed
/// `xᵢ = [eᵢ, ėᵢ, β_d,i, β̇_d,i, β̈_d,i]`.
///
/// Weight update per sample of period `T`, the gradient of `½ SᵀS`'s rate with respect to the
/// weights (the paper says "gradient descent with momentum" and gives no formula):
///
/// * `ΔW = μ₁ T h₁ (S_x ẋ + S_y ẏ)`
/// * `ΔV = μ₂ T h₂ φ̇ (S_y ẋ − S_x ẏ)`
/// * `ΔZ = μ₃ T h₃ S_φ φ̇`
///
/// then `W_k = W_{k−1} + ΔW + α (W_{k−1} − W_{k−2})` (likewise V, Z). As in Liu's reference code,
/// the new weights are formed first and the sample's outputs use them.
///
/// Over any [`Real`]: one run, or several side by side with the same settings
/// ([`AsmcRbf::splat`]), each run's weights its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsmcRbf<T: Real> {
    pub(crate) model: Plant<T>,
    pub(crate) surface: SlidingSurface<T>,
    pub(crate) settings: AsmcRbfSettings<T::Scalar>,
    pub(crate) net: RbfNet<T, NET_INPUTS, NEURONS>,
    pub(crate) inv_scale: SMatrix<T, NET_INPUTS, 3>,
    pub(crate) weights: MomentumWeights<T, NEURONS, 3>,
    /// `(low, high)` of the estimates (see [`AsmcRbfSettings::estimate_range`]).
    pub(crate) range: Option<(Vector3<T>, Vector3<T>)>,
    /// The latest output, held when a measurement is refused.
    last: Diagnostics<T>,
}

impl<T: Scalar> AsmcRbf<T> {
    /// An ASMC-RBF for the robot `model` (used for `B(φ)⁻¹` only; `A` is learned).
    pub fn new(
        model: RobotParams<T>,
        surface: SlidingSurface<T>,
        settings: AsmcRbfSettings<T>,
    ) -> Result<Self, Error> {
        surface.validate()?;
        settings.validate()?;
        let net = RbfNet::new(settings.centers, settings.widths)?;
        let c = model.coefficients();
        let range = settings.estimate_range.map(|k| {
            (
                Vector3::new(k * c.a1 - T::one(), T::zero(), k * c.a3 - T::one()),
                Vector3::new(T::zero(), T::one(), T::zero()),
            )
        });
        let plant = Plant::new(model);
        surface.check_products(&plant)?;
        let overflows = |field: &'static str, value: T| Error::InvalidParameter {
            field,
            value: to_f64(value),
            expected: Expected::NoOverflow,
        };
        if let Some((low, _)) = &range {
            if !(low.x.is_finite() && low.z.is_finite()) {
                return Err(overflows(
                    "estimate_range",
                    settings.estimate_range.unwrap_or(low.x),
                ));
            }
        }
        let inv_scale = settings.input_scale.map(|s| T::one() / s);
        for ((col, inv), names) in settings
            .input_scale
            .column_iter()
            .zip(inv_scale.column_iter())
            .zip(INPUT_SCALE_NAMES.iter())
        {
            for ((s, i), field) in col.iter().zip(inv.iter()).zip(names.iter()) {
                if !i.is_finite() {
                    return Err(overflows(field, *s));
                }
            }
        }
        // A net's estimate sums its weights times activations in (0, 1]: the sum of their
        // magnitudes must be finite, and so must the bound's (every weight at the bound).
        let five: T = lit(NEURONS as f64);
        for w in settings.initial_weights.column_iter() {
            if !w.iter().fold(T::zero(), |sum, v| sum + v.abs()).is_finite() {
                return Err(overflows("initial_weights", w.amax()));
            }
        }
        if let Some(b) = settings.weight_bound.filter(|b| !(*b * five).is_finite()) {
            return Err(overflows("weight_bound", b));
        }
        Ok(Self {
            range,
            last: Diagnostics::default(),
            model: plant,
            surface,
            settings,
            net,
            inv_scale,
            weights: MomentumWeights::new(settings.initial_weights)?,
        })
    }

    /// The paper's controller: Tables 2 and 3 on the Table 1 model.
    pub fn paper() -> Result<Self, Error> {
        Self::new(
            RobotParams::table1(),
            SlidingSurface::paper(),
            AsmcRbfSettings::paper(),
        )
    }

    /// The same controller, in its initial state, in another precision (every setting rounded
    /// to nearest; checked again).
    pub fn cast<U: Scalar>(&self) -> Result<AsmcRbf<U>, Error> {
        AsmcRbf::new(
            self.model.params().cast()?,
            self.surface.cast(),
            self.settings.cast(),
        )
    }

    /// The same controller, in its initial state, for the runs of `U` side by side (eight
    /// lanes of `T`): every run with these settings and the initial weights.
    pub fn splat<U: Real<Scalar = T>>(&self) -> AsmcRbf<U> {
        let mut weights = self.weights;
        weights.reset();
        AsmcRbf {
            model: Plant::from_fn(|_| self.model),
            surface: self.surface.cast(),
            settings: self.settings,
            net: self.net.splat(),
            inv_scale: self.inv_scale.map(U::splat),
            weights: weights.splat(),
            range: self
                .range
                .map(|(lo, hi)| (lo.map(U::splat), hi.map(U::splat))),
            last: Diagnostics::default(),
        }
    }
}

impl<T: Real> AsmcRbf<T> {
    /// The sliding surface and reaching law.
    pub fn surface(&self) -> &SlidingSurface<T> {
        &self.surface
    }

    /// The network and adaptation settings.
    pub fn settings(&self) -> &AsmcRbfSettings<T::Scalar> {
        &self.settings
    }

    /// The hidden layer shared by the three nets.
    pub fn net(&self) -> &RbfNet<T, NET_INPUTS, NEURONS> {
        &self.net
    }

    /// Adaptation state of the weights, columns `[W, V, Z]`.
    pub fn weights(&self) -> &MomentumWeights<T, NEURONS, 3> {
        &self.weights
    }

    /// The (scaled) inputs of the three nets, column `i` for axis `i` (x, y, φ):
    /// `[eᵢ, ėᵢ, β_d,i, β̇_d,i, β̈_d,i] ⊘ scaleᵢ`.
    #[inline(always)]
    pub fn net_inputs(
        &self,
        errors: &Errors<T>,
        reference: &Reference<T>,
    ) -> SMatrix<T, NET_INPUTS, 3> {
        let (e, de, _) = errors;
        let rows = [
            e,
            de,
            &reference.position,
            &reference.velocity,
            &reference.acceleration,
        ];
        let mut x: SMatrix<T, NET_INPUTS, 3> = zeros();
        for (i, (col, inv)) in x
            .data
            .0
            .iter_mut()
            .zip(self.inv_scale.data.0.iter())
            .enumerate()
        {
            for ((xk, row), s) in col.iter_mut().zip(rows.iter()).zip(inv.iter()) {
                *xk = row[i] * *s;
            }
        }
        x
    }

    /// The activations of the three nets for this sample, column `i` = `hᵢ`.
    #[inline(always)]
    pub fn activations(
        &self,
        errors: &Errors<T>,
        reference: &Reference<T>,
    ) -> SMatrix<T, NEURONS, 3> {
        self.net
            .activations_each(&self.net_inputs(errors, reference))
    }

    /// The gradient increments, columns `[ΔW, ΔV, ΔZ]`, for activations `h`, sliding variable
    /// `s`, measured state and sample period (s; see the type's documentation).
    #[inline(always)]
    pub fn gradient(
        &self,
        h: &SMatrix<T, NEURONS, 3>,
        s: &Vector3<T>,
        state: &State<T>,
        period: T::Scalar,
    ) -> SMatrix<T, NEURONS, 3> {
        let mut delta = zeros();
        scale_columns(h, &self.gain(s, state, period), &mut delta);
        delta
    }

    /// Each net's factor of its activations in [`AsmcRbf::gradient`].
    #[inline(always)]
    fn gain(&self, s: &Vector3<T>, state: &State<T>, period: T::Scalar) -> Vector3<T> {
        let v = crate::plant::velocity(state);
        let g = Vector3::new(
            s.x * v.x + s.y * v.y,
            v.z * (s.y * v.x - s.x * v.y),
            s.z * v.z,
        );
        let rate = self.settings.learning_rate.map(T::splat);
        let mut gain = crate::vec3::scale(&crate::vec3::mul_each(&rate, &g), T::splat(period));
        if let Some(band) = self.settings.adaptation_band {
            let band = T::splat(band);
            let scale = |size: T| band / size.simd_max(band);
            let xy = scale((s.x * s.x + s.y * s.y).simd_sqrt());
            gain = Vector3::new(gain.x * xy, gain.y * xy, gain.z * scale(s.z.simd_abs()));
        }
        gain
    }

    /// The control law with the weights `w`: `fᵢ = wᵢ · hᵢ` column by column, clipped to
    /// the estimates' range.
    #[inline(always)]
    fn output(
        &self,
        w: &SMatrix<T, NEURONS, 3>,
        state: &State<T>,
        heading: &Heading<T>,
        reference: &Reference<T>,
        errors: &Errors<T>,
        h: &SMatrix<T, NEURONS, 3>,
    ) -> Diagnostics<T> {
        let mut estimate = estimate_of(w, h);
        if let Some((low, high)) = &self.range {
            estimate = estimate.zip_zip_map(low, high, |f, lo, hi| f.clamp_to(lo, hi));
        }
        self.surface
            .control(&self.model, state, heading, reference, errors, estimate)
    }

    /// The leakage terms of this sample's step: σ-modification `−σ T W` and e-modification
    /// `−σₑ T ‖S‖ W`, per net, added to the gradient `delta`.
    #[inline(always)]
    fn leak(&self, delta: &mut SMatrix<T, NEURONS, 3>, s: &Vector3<T>, period: T) {
        let cfg = &self.settings;
        let w = self.weights.current();
        let zero = nalgebra::zero::<T::Scalar>();
        if cfg.e_modification > zero {
            let xy = (s.x * s.x + s.y * s.y).simd_sqrt();
            let (em, leakage) = (T::splat(cfg.e_modification), T::splat(cfg.leakage));
            let leak = |size: T| (size * em + leakage) * period;
            less_scaled(
                delta,
                w,
                &Vector3::new(leak(xy), leak(xy), leak(s.z.simd_abs())),
            );
        } else if cfg.leakage > zero {
            less_scaled(delta, w, &filled(period * T::splat(cfg.leakage)));
        }
    }
}

// The weight matrices' kernels loop over the storage's arrays (fixed lengths, unrolled), not
// through nalgebra's iterators or operators: over lanes those were left out of line, and not
// vectorised.

/// `out = m · diag(g)`: `m` with column `i` multiplied by `g[i]` (without the 30 products by
/// zero).
#[inline(always)]
fn scale_columns<T: Real>(
    m: &SMatrix<T, NEURONS, 3>,
    g: &Vector3<T>,
    out: &mut SMatrix<T, NEURONS, 3>,
) {
    let [g] = &g.data.0;
    for ((o, m), g) in out.data.0.iter_mut().zip(m.data.0.iter()).zip(g.iter()) {
        for (o, m) in o.iter_mut().zip(m.iter()) {
            *o = *m * *g;
        }
    }
}

/// `delta − m · diag(g)`, in place: column `i` of `delta` less `g[i]` times that of `m`.
#[inline(always)]
fn less_scaled<T: Real>(
    delta: &mut SMatrix<T, NEURONS, 3>,
    m: &SMatrix<T, NEURONS, 3>,
    g: &Vector3<T>,
) {
    let [g] = &g.data.0;
    for ((d, m), g) in delta.data.0.iter_mut().zip(m.data.0.iter()).zip(g.iter()) {
        for (d, m) in d.iter_mut().zip(m.iter()) {
            *d -= *m * *g;
        }
    }
}

/// `fᵢ = wᵢ · hᵢ`, net by net (column by column), summed from neuron 0 as nalgebra sums.
#[inline(always)]
fn estimate_of<T: Real>(w: &SMatrix<T, NEURONS, 3>, h: &SMatrix<T, NEURONS, 3>) -> Vector3<T> {
    // Accumulated in a value, not through a reference into the vector: over lanes that kept
    // the products from vectorising.
    let dot = |w: &[T; NEURONS], h: &[T; NEURONS]| {
        w.iter()
            .zip(h.iter())
            .fold(T::zero(), |f, (w, h)| f + *w * *h)
    };
    let (w, h) = (&w.data.0, &h.data.0);
    Vector3::new(dot(&w[0], &h[0]), dot(&w[1], &h[1]), dot(&w[2], &h[2]))
}

impl<T: Real> Controller<T> for AsmcRbf<T> {
    /// Run by run: a run's sample is refused (its output held, its weights kept) when its
    /// inputs are not usable, or its output, errors, sliding variable or estimate are not
    /// finite, or its new weights are not plausible; a net's step is discarded when it takes
    /// its estimate further out of range, and every net's when the run's input saturates.
    #[inline(always)]
    fn update(
        &mut self,
        _t: T::Scalar,
        state: &State<T>,
        heading: &Heading<T>,
        reference: &Reference<T>,
        period: T::Scalar,
    ) -> Diagnostics<T> {
        let usable = Diagnostics::usable(state, reference, period);
        if usable.none() {
            return self.last.held();
        }
        let errors = self.surface.errors(state, reference);
        // Written in place (over lanes a copy of a 5 × 3 matrix is a kilobyte).
        let mut h = zeros();
        self.net
            .activations_into(&self.net_inputs(&errors, reference), &mut h);
        let p = T::splat(period);
        let mut delta = zeros();
        scale_columns(&h, &self.gain(&errors.2, state, period), &mut delta);
        self.leak(&mut delta, &errors.2, p);
        let cfg = &self.settings;
        let w = self.weights.current();
        // The step is proposed, and taken (per net) only once the sample is accepted.
        let mut next = self.weights.proposal(&delta, T::splat(cfg.momentum));
        if let Some(bound) = cfg.weight_bound {
            let b = T::splat(bound);
            for w in next.data.0.iter_mut().flatten() {
                *w = w.clamp_to(-b, b);
            }
        }
        let mut keep = [T::Mask::splat(true); 3];
        let mut used = None;
        if let Some((low, high)) = &self.range {
            // A net whose estimate this update takes further out of its range keeps its weights.
            let outside = |f: Vector3<T>| {
                f.zip_zip_map(low, high, |f, lo, hi| {
                    (lo - f).simd_max(f - hi).simd_max(T::zero())
                })
            };
            let was = outside(estimate_of(w, &h));
            let now = outside(estimate_of(&next, &h));
            for (i, ((keep, now), was)) in
                keep.iter_mut().zip(now.iter()).zip(was.iter()).enumerate()
            {
                let grows = now.simd_gt(*was);
                if grows.any() {
                    *keep = !grows;
                    let used = used.get_or_insert(next);
                    // Net i's column back to its weights (by iterators: no index to check).
                    if let (Some(u), Some(w)) = (used.data.0.get_mut(i), w.data.0.get(i)) {
                        for (u, w) in u.iter_mut().zip(w.iter()) {
                            *u = w.select(grows, *u);
                        }
                    }
                }
            }
        }
        let used = used.as_ref().unwrap_or(&next);
        let mut out = self.output(used, state, heading, reference, &errors, &h);
        let mut saturated = T::Mask::splat(false);
        if let Some(limit) = cfg.input_limit {
            let limit = T::splat(limit);
            // A loop, not `Iter::fold`: over lanes the fold stayed out of line.
            for u in out.u.iter() {
                saturated = saturated | u.simd_abs().simd_gt(limit);
            }
            if saturated.any() {
                // Saturated: keep the weights of the last sample (anti-windup).
                keep = keep.map(|k| k & !saturated);
                let held = self.output(w, state, heading, reference, &errors, &h);
                out = held.select(saturated, out);
            }
        }
        // What the sample computed must be finite (the output before any clip, the errors,
        // the sliding variable, the estimate) and its new weights plausible (within
        // ±MAX_WEIGHT, which NaN is not): else it is refused and nothing it computed is kept.
        // A finite but absurd measurement, reference or period (a velocity of 1e100) makes a
        // step of that size, and is refused here rather than left in the weights.
        let ok = usable & out.finite() & super::within(next.as_slice(), lit(MAX_WEIGHT));
        if let (true, Some(limit)) = (saturated.any(), cfg.input_limit) {
            let limit = T::splat(limit);
            out.u = out
                .u
                .map(|u| u.clamp_to(-limit, limit).select(saturated, u));
        }
        self.weights.commit(&next, &keep.map(|k| k & ok));
        out.accept(ok, &mut self.last)
    }

    fn reset(&mut self) {
        self.weights.reset();
        self.last = Diagnostics::default();
    }

    /// The output weights after the latest sample: `W`, then `V`, then `Z` (5 each).
    fn adaptation(&self) -> &[T] {
        self.weights.current().as_slice()
    }
}
