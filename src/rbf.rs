//! A Gaussian radial-basis-function network and the gradient step with momentum that trains it.

use nalgebra::{SMatrix, SVector, SimdBool};

use crate::error::{check, Error, Expected};
use crate::real::{lit, zeros, Real, Scalar};

/// The largest magnitude an output weight may take: far beyond any a working controller
/// reaches (the paper's start at 0.5, the normalised controller's projection is ±100); a sample
/// whose step would take a weight past it is refused as implausible (a glitch), and settings
/// beyond it are refused.
pub const MAX_WEIGHT: f64 = 1e6;

/// The largest learning rate the ASMC-RBF accepts without a projection (`weight_bound`): far
/// beyond any a working controller uses (the paper's 0.5, the normalised controller's 1000,
/// `tune` searches up to 1e4). Beyond it, an ordinary sample's step leaves ±[`MAX_WEIGHT`], so
/// that every sample would be refused and the controller would hold its first output for
/// good; with a projection every step lands inside its box.
pub const MAX_LEARNING_RATE: f64 = 1e6;

/// The widths' names, `widths[j]` for neuron `j` (the C API's too).
pub const WIDTH_NAMES: [&str; 5] = [
    "widths[0]",
    "widths[1]",
    "widths[2]",
    "widths[3]",
    "widths[4]",
];
/// The centres' names: entry `[a][b]` is `"centers[a][b]"` (a scenario's `centers[k][j]`, input
/// `k` of neuron `j`; the C struct's `centers[j][i]`, input `i` of neuron `j`).
pub const CENTER_NAMES: [[&str; 5]; 5] = [
    [
        "centers[0][0]",
        "centers[0][1]",
        "centers[0][2]",
        "centers[0][3]",
        "centers[0][4]",
    ],
    [
        "centers[1][0]",
        "centers[1][1]",
        "centers[1][2]",
        "centers[1][3]",
        "centers[1][4]",
    ],
    [
        "centers[2][0]",
        "centers[2][1]",
        "centers[2][2]",
        "centers[2][3]",
        "centers[2][4]",
    ],
    [
        "centers[3][0]",
        "centers[3][1]",
        "centers[3][2]",
        "centers[3][3]",
        "centers[3][4]",
    ],
    [
        "centers[4][0]",
        "centers[4][1]",
        "centers[4][2]",
        "centers[4][3]",
        "centers[4][4]",
    ],
];

/// A Gaussian RBF hidden layer with `I` inputs and `J` neurons (eq 23):
/// `h_j(x) = exp(−‖x − c_j‖² / (2 b_j²))`.
///
/// The output layer's weights are kept apart, as adaptation state ([`MomentumWeights`]), so that
/// the network itself is pure settings. Over any [`Real`]: the layer of one run, or the same
/// layer for several runs side by side ([`RbfNet::splat`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RbfNet<T, const I: usize, const J: usize> {
    /// Column `j` is the centre `c_j` of neuron `j`, in input units.
    centers: SMatrix<T, I, J>,
    /// The same centres transposed (column `q`: input `q`'s coordinate of every neuron), so
    /// that one input's differences to all the neurons' centres are contiguous (vectorised).
    by_input: SMatrix<T, J, I>,
    /// `−1 / (2 b_j²)`, precomputed from the widths `b_j`.
    pub(crate) neg_inv_two_width_sq: SVector<T, J>,
}

impl<T: Scalar, const I: usize, const J: usize> RbfNet<T, I, J> {
    /// `centers`: column `j` is `c_j` (finite); `widths`: `b_j` (> 0), in input units.
    pub fn new(centers: SMatrix<T, I, J>, widths: SVector<T, J>) -> Result<Self, Error> {
        for (j, col) in centers.column_iter().enumerate() {
            for (k, c) in col.iter().enumerate() {
                let field = CENTER_NAMES
                    .get(k)
                    .and_then(|r| r.get(j))
                    .copied()
                    .unwrap_or("centers");
                check(field, *c, Expected::Finite)?;
            }
        }
        for (j, b) in widths.iter().enumerate() {
            check(
                WIDTH_NAMES.get(j).copied().unwrap_or("widths"),
                *b,
                Expected::Positive,
            )?;
        }
        let two: T = lit(2.0);
        let neg_inv_two_width_sq = widths.map(|b| -(T::one() / (two * b * b)));
        // A width so small that 1/(2b²) overflows makes h = exp(−∞ · 0) = NaN at its centre.
        for (j, (b, k)) in widths.iter().zip(neg_inv_two_width_sq.iter()).enumerate() {
            if !k.is_finite() {
                return Err(Error::InvalidParameter {
                    field: WIDTH_NAMES.get(j).copied().unwrap_or("widths"),
                    value: crate::real::to_f64(*b),
                    expected: Expected::NoOverflow,
                });
            }
        }
        Ok(Self {
            centers,
            by_input: centers.transpose(),
            neg_inv_two_width_sq,
        })
    }

    /// The neuron centres, column `j` = `c_j`.
    pub fn centers(&self) -> &SMatrix<T, I, J> {
        &self.centers
    }

    /// The widths `b_j`.
    pub fn widths(&self) -> SVector<T, J> {
        let two: T = lit(2.0);
        self.neg_inv_two_width_sq
            .map(|k| (T::one() / (-two * k)).sqrt())
    }

    /// The same layer for the runs of `U` side by side (each run's the same).
    pub fn splat<U: Real<Scalar = T>>(&self) -> RbfNet<U, I, J> {
        RbfNet {
            centers: self.centers.map(U::splat),
            by_input: self.by_input.map(U::splat),
            neg_inv_two_width_sq: self.neg_inv_two_width_sq.map(U::splat),
        }
    }
}

impl<T: Real, const I: usize, const J: usize> RbfNet<T, I, J> {
    /// Hidden-layer activations `h(x)`, each in (0, 1]: [`RbfNet::activations_each`] of one
    /// input.
    #[inline]
    pub fn activations(&self, x: &SVector<T, I>) -> SVector<T, J> {
        self.activations_each(x)
    }

    /// Activations of `K` inputs at once: column `k` of the result is `h(x_k)` for column `k`
    /// of `x` (one net per column, sharing centres and widths).
    ///
    /// Each neuron's `‖x − c_j‖²` is summed from input 0 (as nalgebra's `norm_squared` sums
    /// a vector of five), input by input across all the neurons (which vectorises); then
    /// `−(d² k) = d² (−k)` exactly, the sign folded into the constant; then the `J·K`
    /// exponentials.
    #[inline(always)]
    pub fn activations_each<const K: usize>(&self, x: &SMatrix<T, I, K>) -> SMatrix<T, J, K> {
        let mut out: SMatrix<T, J, K> = zeros();
        self.activations_into(x, &mut out);
        out
    }

    /// [`RbfNet::activations_each`] written into `out` (where a copy of the result costs).
    #[inline(always)]
    pub fn activations_into<const K: usize>(
        &self,
        x: &SMatrix<T, I, K>,
        out: &mut SMatrix<T, J, K>,
    ) {
        // Over the storage's arrays (fixed lengths, fully unrolled), not nalgebra's iterators:
        // over lanes the iterators' bookkeeping kept the loop from vectorising.
        let by_input = &self.by_input.data.0;
        let k = &self.neg_inv_two_width_sq.data.0[0];
        for (h, xk) in out.data.0.iter_mut().zip(x.data.0.iter()) {
            h.fill(T::zero());
            for (xq, c) in xk.iter().zip(by_input.iter()) {
                for (n, cj) in h.iter_mut().zip(c.iter()) {
                    let d = *xq - *cj;
                    *n += d * d;
                }
            }
            for (n, k) in h.iter_mut().zip(k.iter()) {
                *n = (*n * *k).rbf_exp();
            }
        }
    }
}

/// Output weights trained by gradient descent with momentum:
/// `W_k = W_{k−1} + ΔW_k + α (W_{k−1} − W_{k−2})`, for a `J × C` weight matrix (one column per
/// network; `C = 1` for a single net).
///
/// `W_{k−1}` and `W_{k−2}` are kept as separate state and shifted in that order after the new
/// weights are formed, so the momentum term is the true previous step.
/// Over any [`Real`]: one run's weights, or several runs' side by side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumWeights<T, const J: usize, const C: usize = 1> {
    initial: SMatrix<T, J, C>,
    /// `W_{k−1}`.
    pub(crate) current: SMatrix<T, J, C>,
    /// `W_{k−2}`.
    pub(crate) previous: SMatrix<T, J, C>,
}

impl<T: Scalar, const J: usize, const C: usize> MomentumWeights<T, J, C> {
    /// Weights starting at `initial` with no history (`W_{−1} = W_{−2} = initial`).
    pub fn new(initial: SMatrix<T, J, C>) -> Result<Self, Error> {
        for w in initial.iter() {
            check("initial_weights", *w, Expected::Finite)?;
        }
        Ok(Self {
            initial,
            current: initial,
            previous: initial,
        })
    }

    /// The same weights, history and all, for the runs of `U` side by side (each run's the
    /// same).
    pub fn splat<U: Real<Scalar = T>>(&self) -> MomentumWeights<U, J, C> {
        MomentumWeights {
            initial: self.initial.map(U::splat),
            current: self.current.map(U::splat),
            previous: self.previous.map(U::splat),
        }
    }
}

impl<T: Real, const J: usize, const C: usize> MomentumWeights<T, J, C> {
    /// The latest weights `W_{k−1}` (before the next step).
    pub fn current(&self) -> &SMatrix<T, J, C> {
        &self.current
    }

    /// The weights one step older, `W_{k−2}`.
    pub fn previous(&self) -> &SMatrix<T, J, C> {
        &self.previous
    }

    /// The momentum term the next step will add, `α (W_{k−1} − W_{k−2})`.
    pub fn momentum_term(&self, alpha: T) -> SMatrix<T, J, C> {
        (self.current - self.previous) * alpha
    }

    /// The weights one step would give, `W_k = W_{k−1} + ΔW_k + α (W_{k−1} − W_{k−2})`, for
    /// the gradient increment `delta` (already scaled by the learning rate) and momentum factor
    /// `alpha`, without taking the step: [`MomentumWeights::commit`] takes it.
    #[inline(always)]
    pub fn proposal(&self, delta: &SMatrix<T, J, C>, alpha: T) -> SMatrix<T, J, C> {
        // Element by element over the arrays (see `RbfNet::activations_each`).
        let mut next: SMatrix<T, J, C> = zeros();
        let columns = self.current.data.0.iter().zip(self.previous.data.0.iter());
        for ((n, d), (w, p)) in next.data.0.iter_mut().zip(delta.data.0.iter()).zip(columns) {
            for (((n, d), w), p) in n.iter_mut().zip(d.iter()).zip(w.iter()).zip(p.iter()) {
                *n = *w + *d + (*w - *p) * alpha;
            }
        }
        next
    }

    /// Takes the step to `next` (see [`MomentumWeights::proposal`]) for the columns (nets)
    /// and runs where `keep` is set: their `W_{k−2}` becomes `W_{k−1}` and their `W_{k−1}`
    /// becomes `next`. The others stay as they were, history and all (their step is
    /// discarded: a select, column by column).
    #[inline(always)]
    pub fn commit(&mut self, next: &SMatrix<T, J, C>, keep: &[T::Mask; C]) {
        // A loop, not `Iter::fold`: over lanes the fold stayed out of line.
        let mut all = true;
        for k in keep {
            all &= k.all();
        }
        let columns = self
            .current
            .data
            .0
            .iter_mut()
            .zip(self.previous.data.0.iter_mut());
        for (((now, old), next), keep) in columns.zip(next.data.0.iter()).zip(keep.iter()) {
            let elements = now.iter_mut().zip(old.iter_mut()).zip(next.iter());
            if all {
                for ((w, p), n) in elements {
                    (*p, *w) = (*w, *n);
                }
            } else if keep.any() {
                for ((w, p), n) in elements {
                    *p = w.select(*keep, *p);
                    *w = n.select(*keep, *w);
                }
            }
        }
    }

    /// Applies one step with gradient increment `delta` (already scaled by the learning rate)
    /// and momentum factor `alpha`; returns the new weights `W_k`.
    #[inline]
    pub fn step(&mut self, delta: &SMatrix<T, J, C>, alpha: T) -> SMatrix<T, J, C> {
        let next = self.proposal(delta, alpha);
        self.previous = self.current;
        self.current = next;
        next
    }

    /// Back to the initial weights, history cleared.
    pub fn reset(&mut self) {
        self.current = self.initial;
        self.previous = self.initial;
    }
}
