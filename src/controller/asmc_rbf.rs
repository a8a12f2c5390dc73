//! The paper's adaptive sliding-mode controller with RBF networks (ASMC-RBF), eqs (20)–(27).

use nalgebra::{SMatrix, SVector, Vector3};

use super::{Controller, Diagnostics, SlidingSurface};
use crate::error::{check, check_each, Error, Expected};
use crate::params::RobotParams;
use crate::plant::{Plant, State};
use crate::rbf::{MomentumWeights, RbfNet};
use crate::real::{lit, Real};
use crate::trajectory::Reference;

/// Neurons per network (Table 3: 5).
pub const NEURONS: usize = 5;
/// Inputs per network: `[eᵢ, ėᵢ, β_d,i, β̇_d,i, β̈_d,i]` (Table 3: 5).
pub const NET_INPUTS: usize = 5;

/// Network and adaptation settings of [`AsmcRbf`] (the sliding surface is passed apart);
/// `paper()` is Table 3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsmcRbfSettings<T> {
    /// Learning rates μ of the three nets `[W (f1 ≈ a1), V (f2 ≈ a2), Z (f3 ≈ a3)]`, ≥ 0
    /// (Table 3: 0.5 each). Units: 1/(m²/s²) of `S·β̇` per second.
    pub learning_rate: Vector3<T>,
    /// Momentum factor α, ≥ 0 (Table 3: 0.05).
    pub momentum: T,
    /// Neuron centres shared by the three nets, column `j` = `c_j` in (scaled) input units
    /// (Table 3: every entry of column j is −1, −0.5, 0, 0.5, 1).
    pub centers: SMatrix<T, NET_INPUTS, NEURONS>,
    /// Neuron widths `b_j` > 0, in (scaled) input units (Table 3: 1).
    pub widths: SVector<T, NEURONS>,
    /// Initial output weights, columns `[W, V, Z]` (Table 3: 0.5 everywhere).
    pub initial_weights: SMatrix<T, NEURONS, 3>,
    /// Per-net input scales, column `i` divides net `i`'s input vector element-wise before the
    /// activations are computed; each > 0 (the paper: 1, i.e. raw SI inputs).
    pub input_scale: SMatrix<T, NET_INPUTS, 3>,
}

impl<T: Real> AsmcRbfSettings<T> {
    /// Table 3 of the paper.
    pub fn paper() -> Self {
        let levels = [-1.0, -0.5, 0.0, 0.5, 1.0];
        Self {
            learning_rate: Vector3::repeat(lit(0.5)),
            momentum: lit(0.05),
            centers: SMatrix::from_fn(|_, j| lit(levels[j])),
            widths: SVector::repeat(T::one()),
            initial_weights: SMatrix::repeat(lit(0.5)),
            input_scale: SMatrix::repeat(T::one()),
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        check_each(
            ["learning_rate[0]", "learning_rate[1]", "learning_rate[2]"],
            &self.learning_rate,
            Expected::NonNegative,
        )?;
        check("momentum", self.momentum, Expected::NonNegative)?;
        for w in self.initial_weights.iter() {
            check("initial_weights", *w, Expected::Finite)?;
        }
        for s in self.input_scale.iter() {
            check("input_scale", *s, Expected::Positive)?;
        }
        RbfNet::new(self.centers, self.widths).map(|_| ())
    }
}

impl<T: Real> Default for AsmcRbfSettings<T> {
    fn default() -> Self {
        Self::paper()
    }
}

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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsmcRbf<T> {
    model: Plant<T>,
    surface: SlidingSurface<T>,
    settings: AsmcRbfSettings<T>,
    net: RbfNet<T, NET_INPUTS, NEURONS>,
    inv_scale: SMatrix<T, NET_INPUTS, 3>,
    weights: [MomentumWeights<T, NEURONS>; 3],
}

impl<T: Real> AsmcRbf<T> {
    /// An ASMC-RBF for the robot `model` (used for `B(φ)⁻¹` only; `A` is learned).
    pub fn new(
        model: RobotParams<T>,
        surface: SlidingSurface<T>,
        settings: AsmcRbfSettings<T>,
    ) -> Result<Self, Error> {
        surface.validate()?;
        settings.validate()?;
        let net = RbfNet::new(settings.centers, settings.widths)?;
        let column = |i: usize| MomentumWeights::new(settings.initial_weights.column(i).into());
        Ok(Self {
            model: Plant::new(model),
            surface,
            settings,
            net,
            inv_scale: settings.input_scale.map(|s| T::one() / s),
            weights: [column(0)?, column(1)?, column(2)?],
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

    /// The sliding surface and reaching law.
    pub fn surface(&self) -> &SlidingSurface<T> {
        &self.surface
    }

    /// The network and adaptation settings.
    pub fn settings(&self) -> &AsmcRbfSettings<T> {
        &self.settings
    }

    /// The hidden layer shared by the three nets.
    pub fn net(&self) -> &RbfNet<T, NET_INPUTS, NEURONS> {
        &self.net
    }

    /// Adaptation state of `[W, V, Z]`.
    pub fn weights(&self) -> &[MomentumWeights<T, NEURONS>; 3] {
        &self.weights
    }

    /// The (scaled) input vector of net `axis` (0 = x, 1 = y, 2 = φ).
    pub fn net_input(
        &self,
        axis: usize,
        errors: &super::Errors<T>,
        reference: &Reference<T>,
    ) -> SVector<T, NET_INPUTS> {
        let (e, de, _) = errors;
        let i = axis.min(2);
        SVector::<T, NET_INPUTS>::from([
            e[i],
            de[i],
            reference.position[i],
            reference.velocity[i],
            reference.acceleration[i],
        ])
        .component_mul(&self.inv_scale.column(i))
    }

    /// The activations `[h₁, h₂, h₃]` of the three nets for this sample.
    pub fn activations(
        &self,
        errors: &super::Errors<T>,
        reference: &Reference<T>,
    ) -> [SVector<T, NEURONS>; 3] {
        [0, 1, 2].map(|i| self.net.activations(&self.net_input(i, errors, reference)))
    }

    /// The gradient increments `[ΔW, ΔV, ΔZ]` for activations `h`, sliding variable `s`,
    /// measured state and sample period (see the type's documentation).
    pub fn gradient(
        &self,
        h: &[SVector<T, NEURONS>; 3],
        s: &Vector3<T>,
        state: &State<T>,
        period: T,
    ) -> [SVector<T, NEURONS>; 3] {
        let (vx, vy, w) = (state[3], state[4], state[5]);
        let mu = self.settings.learning_rate * period;
        let g = [s[0] * vx + s[1] * vy, w * (s[1] * vx - s[0] * vy), s[2] * w];
        [0, 1, 2].map(|i| h[i] * (mu[i] * g[i]))
    }
}

impl<T: Real> Controller<T> for AsmcRbf<T> {
    #[inline]
    fn update(
        &mut self,
        _t: T,
        state: &State<T>,
        reference: &Reference<T>,
        period: T,
    ) -> Diagnostics<T> {
        let surface = self.surface;
        let errors = surface.errors(state, reference);
        let h = self.activations(&errors, reference);
        let delta = self.gradient(&h, &errors.2, state, period);
        let alpha = self.settings.momentum;
        let mut weights = SMatrix::<T, NEURONS, 3>::zeros();
        let mut estimate = Vector3::zeros();
        for i in 0..3 {
            let w = self.weights[i].step(&delta[i], alpha);
            estimate[i] = w.dot(&h[i]);
            weights.set_column(i, &w);
        }
        let mut out = surface.control(&self.model, state, reference, &errors, estimate);
        out.weights = weights;
        out
    }

    fn reset(&mut self) {
        for w in &mut self.weights {
            w.reset();
        }
    }
}
