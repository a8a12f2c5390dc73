//! The controllers in lanes: one set of settings, `L` states. Each lane's arithmetic is that of
//! [`Smc`] and [`AsmcRbf`]'s `update` (see their code), in the same order.

use super::law::{control, errors, usable, ErrorsLanes};
use super::{DiagnosticsLanes, Lane, LaneMath, StateLanes, Vector3Lanes};
use crate::controller::{AsmcRbf, Diagnostics, Smc, NEURONS};
use crate::real::Scalar;
use crate::trajectory::Reference;

/// [`Smc`] in lanes.
#[derive(Clone, Copy, Debug)]
pub struct SmcLanes<T, const L: usize> {
    smc: Smc<T>,
    last: DiagnosticsLanes<T, L>,
}

/// Output weights in lanes, `w[j][i][l]`: neuron `j`, net `i` (W, V, Z), lane `l`.
type WeightLanes<T, const L: usize> = [[Lane<T, L>; 3]; NEURONS];

/// [`AsmcRbf`] in lanes: shared settings and model, weights `W_{k−1}`, `W_{k−2}` per lane.
#[derive(Clone, Copy, Debug)]
pub struct AsmcRbfLanes<T, const L: usize> {
    asmc: AsmcRbf<T>,
    current: WeightLanes<T, L>,
    previous: WeightLanes<T, L>,
    last: DiagnosticsLanes<T, L>,
}

/// A controller of the lanes, as [`crate::scenario::AnyController`] is for one run.
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)] // one per lane group, on the stack of its run
pub enum ControllerLanes<T, const L: usize> {
    /// SMC.
    Smc(SmcLanes<T, L>),
    /// ASMC-RBF.
    AsmcRbf(AsmcRbfLanes<T, L>),
}

impl<T: Scalar, const L: usize> ControllerLanes<T, L> {
    /// Every lane starts as `smc`.
    pub fn smc(smc: Smc<T>) -> Self {
        Self::Smc(SmcLanes {
            last: DiagnosticsLanes::splat(&Diagnostics::default()),
            smc,
        })
    }

    /// Every lane starts as `asmc` (its weights and history copied to each).
    pub fn asmc_rbf(asmc: AsmcRbf<T>) -> Self {
        let w = &asmc.weights;
        let lanes = |m: &nalgebra::SMatrix<T, NEURONS, 3>| -> WeightLanes<T, L> {
            each!(NEURONS, j => each!(3, i => [m[(j, i)]; L]))
        };
        Self::AsmcRbf(AsmcRbfLanes {
            current: lanes(&w.current),
            previous: lanes(&w.previous),
            last: DiagnosticsLanes::splat(&Diagnostics::default()),
            asmc,
        })
    }

    /// Length of one lane's adaptation state (15 for ASMC-RBF, 0 for SMC).
    pub fn adaptation_len(&self) -> usize {
        match self {
            Self::Smc(_) => 0,
            Self::AsmcRbf(_) => 3 * NEURONS,
        }
    }

    /// Lane `l`'s adaptation state as [`Controller::adaptation`](crate::Controller) lays it
    /// out (W, then V, then Z), into `out[..adaptation_len()]`.
    #[inline(always)]
    pub fn adaptation(&self, l: usize, out: &mut [T]) {
        if let Self::AsmcRbf(a) = self {
            for (k, o) in out.iter_mut().take(3 * NEURONS).enumerate() {
                *o = a.current[k % NEURONS][k / NEURONS][l];
            }
        }
    }

    /// One control sample of every lane: measured states `m` with `(sin φ, cos φ)` of their
    /// headings, the shared reference sample, sample period `period` (s).
    #[inline(always)]
    pub fn update<M: LaneMath<T>>(
        &mut self,
        math: M,
        m: &StateLanes<T, L>,
        sc: &(Lane<T, L>, Lane<T, L>),
        r: &Reference<T>,
        period: T,
    ) -> &DiagnosticsLanes<T, L> {
        match self {
            Self::Smc(c) => {
                c.update(m, sc, r, period);
                &c.last
            }
            Self::AsmcRbf(c) => {
                c.update(math, m, sc, r, period);
                &c.last
            }
        }
    }
}

impl<T: Scalar, const L: usize> SmcLanes<T, L> {
    #[inline(always)]
    fn update(
        &mut self,
        m: &StateLanes<T, L>,
        sc: &(Lane<T, L>, Lane<T, L>),
        r: &Reference<T>,
        period: T,
    ) {
        let smc = &self.smc;
        let errors = errors(&smc.surface, m, r);
        let est = smc.estimate;
        let estimate = [[est.x; L], [est.y; L], [est.z; L]];
        let mut out = control(&smc.surface, &smc.model, sc, m, r, &errors, &estimate);
        // Refused: unusable inputs, or a law's result (before the clip) not finite.
        let mut ok = usable(m, r, period);
        for (o, f) in ok.iter_mut().zip(out.finite()) {
            *o = *o && f;
        }
        if let Some(limit) = smc.input_limit {
            for v in out.u.iter_mut().flatten() {
                *v = v.clamp(-limit, limit);
            }
        }
        if ok.iter().any(|u| !u) {
            let held = DiagnosticsLanes {
                held: [true; L],
                ..self.last
            };
            out.select(&ok.map(|u| !u), &held);
        }
        self.last = out;
    }
}

impl<T: Scalar, const L: usize> AsmcRbfLanes<T, L> {
    /// `fᵢ = Σⱼ w[j][i] h[j][i]` per lane, summed as nalgebra's `row_sum` does (from 0).
    #[inline(always)]
    fn estimate(w: &WeightLanes<T, L>, h: &WeightLanes<T, L>) -> Vector3Lanes<T, L> {
        let mut f = [[T::zero(); L]; 3];
        for (wj, hj) in w.iter().zip(h.iter()) {
            for ((fi, wi), hi) in f.iter_mut().zip(wj.iter()).zip(hj.iter()) {
                for ((f, w), h) in fi.iter_mut().zip(wi.iter()).zip(hi.iter()) {
                    *f += *w * *h;
                }
            }
        }
        f
    }

    /// The control output with weights `w` (the estimate clipped to its range).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn output(
        &self,
        w: &WeightLanes<T, L>,
        h: &WeightLanes<T, L>,
        sc: &(Lane<T, L>, Lane<T, L>),
        m: &StateLanes<T, L>,
        r: &Reference<T>,
        errors: &ErrorsLanes<T, L>,
    ) -> DiagnosticsLanes<T, L> {
        let a = &self.asmc;
        let mut estimate = Self::estimate(w, h);
        if let Some((low, high)) = &a.range {
            for (i, row) in estimate.iter_mut().enumerate() {
                for f in row.iter_mut() {
                    *f = f.clamp(low[i], high[i]);
                }
            }
        }
        control(&a.surface, &a.model, sc, m, r, errors, &estimate)
    }

    /// The RBF activations `h[j][i][l]` of neuron `j` of net `i` in lane `l`: the exponents
    /// `‖x − c_j‖² · (−1/(2b_j²))` of [`crate::rbf::RbfNet::activations`] (the squares summed
    /// in order from row 0), then `exp`. The net inputs are `[e, ė, β_d, β̇_d, β̈_d] ⊘ scale`,
    /// the reference rows shared by every lane.
    #[inline(always)]
    fn activations<M: LaneMath<T>>(
        &self,
        math: M,
        (e, de, _): &ErrorsLanes<T, L>,
        r: &Reference<T>,
    ) -> WeightLanes<T, L> {
        let a = &self.asmc;
        let inv = &a.inv_scale;
        let shared = [r.position, r.velocity, r.acceleration];
        let mut h = [[[T::zero(); L]; 3]; NEURONS];
        for (j, hj) in h.iter_mut().enumerate() {
            let c = a.net.centers().column(j);
            let k = a.net.neg_inv_two_width_sq[j];
            for (i, hji) in hj.iter_mut().enumerate() {
                let sq: [T; 3] = each!(3, q => {
                    let d = shared[q][i] * inv[(2 + q, i)] - c[2 + q];
                    d * d
                });
                let (s0, s1) = (inv[(0, i)], inv[(1, i)]);
                for (l, out) in hji.iter_mut().enumerate() {
                    let d0 = e[i][l] * s0 - c[0];
                    let d1 = de[i][l] * s1 - c[1];
                    let mut n = d0 * d0;
                    n += d1 * d1;
                    n += sq[0];
                    n += sq[1];
                    n += sq[2];
                    *out = n * k;
                }
            }
        }
        for row in h.iter_mut() {
            math.exp(row);
        }
        h
    }

    #[inline(always)]
    fn update<M: LaneMath<T>>(
        &mut self,
        math: M,
        m: &StateLanes<T, L>,
        sc: &(Lane<T, L>, Lane<T, L>),
        r: &Reference<T>,
        period: T,
    ) {
        let errors = errors(&self.asmc.surface, m, r);
        let h = self.activations(math, &errors, r);
        let cfg = &self.asmc.settings;
        let s = &errors.2;
        // Gradient gains per net: μ T (S_x ẋ + S_y ẏ), μ T φ̇ (S_y ẋ − S_x ẏ), μ T S_φ φ̇.
        let (vx, vy, w) = (&m[3], &m[4], &m[5]);
        let lr = cfg.learning_rate;
        let mut gain: Vector3Lanes<T, L> = [
            each!(L, l => lr[0] * (s[0][l] * vx[l] + s[1][l] * vy[l]) * period),
            each!(L, l => lr[1] * (w[l] * (s[1][l] * vx[l] - s[0][l] * vy[l])) * period),
            each!(L, l => lr[2] * (s[2][l] * w[l]) * period),
        ];
        if let Some(band) = cfg.adaptation_band {
            for l in 0..L {
                let xy = band / (s[0][l] * s[0][l] + s[1][l] * s[1][l]).sqrt().max(band);
                gain[0][l] *= xy;
                gain[1][l] *= xy;
                gain[2][l] *= band / s[2][l].abs().max(band);
            }
        }
        let cur = &self.current;
        let mut delta: WeightLanes<T, L> =
            each!(NEURONS, j => each!(3, i => each!(L, l => h[j][i][l] * gain[i][l])));
        // σ-modification: ΔW −= σ T W; e-modification: ΔW −= σₑ T ‖S‖ W, per net.
        if cfg.e_modification > T::zero() {
            let leak: Vector3Lanes<T, L> = each!(3, i => each!(L, l => {
                let size = if i < 2 {
                    (s[0][l] * s[0][l] + s[1][l] * s[1][l]).sqrt()
                } else {
                    s[2][l].abs()
                };
                (size * cfg.e_modification + cfg.leakage) * period
            }));
            for (dj, cj) in delta.iter_mut().zip(cur.iter()) {
                for ((di, ci), li) in dj.iter_mut().zip(cj.iter()).zip(leak.iter()) {
                    for ((d, c), k) in di.iter_mut().zip(ci.iter()).zip(li.iter()) {
                        *d -= *c * *k;
                    }
                }
            }
        } else if cfg.leakage > T::zero() {
            let k = period * cfg.leakage;
            for (dj, cj) in delta.iter_mut().zip(cur.iter()) {
                for (di, ci) in dj.iter_mut().zip(cj.iter()) {
                    for (d, c) in di.iter_mut().zip(ci.iter()) {
                        *d -= *c * k;
                    }
                }
            }
        }
        // W_k = W_{k−1} + ΔW + α (W_{k−1} − W_{k−2}) in place: `previous` becomes W_{k−1},
        // and `older` keeps W_{k−2}, so that a lane can go back (a net's update discarded,
        // saturation, a refused sample: any lane may be refused once its output is computed).
        let ok_in = usable(m, r, period);
        let older = self.previous;
        let alpha = cfg.momentum;
        let bound = cfg.weight_bound;
        for ((cj, pj), dj) in self
            .current
            .iter_mut()
            .zip(self.previous.iter_mut())
            .zip(delta.iter())
        {
            for ((ci, pi), di) in cj.iter_mut().zip(pj.iter_mut()).zip(dj.iter()) {
                for ((c, p), d) in ci.iter_mut().zip(pi.iter_mut()).zip(di.iter()) {
                    let w = *c;
                    let mut next = w + *d + (w - *p) * alpha;
                    if let Some(b) = bound {
                        next = next.clamp(-b, b);
                    }
                    *p = w;
                    *c = next;
                }
            }
        }
        // The new weights must be plausible, within ±MAX_WEIGHT (checked before any net goes
        // back, as AsmcRbf::update_at checks its proposal).
        let limit: T = crate::lit(crate::rbf::MAX_WEIGHT);
        let mut plausible = [true; L];
        for wj in self.current.iter() {
            for wi in wj.iter() {
                for (p, w) in plausible.iter_mut().zip(wi.iter()) {
                    *p &= w.abs() <= limit;
                }
            }
        }
        // Nets (i, l) whose update was discarded: already back to (W_{k−1}, W_{k−2}).
        let mut kept = [[false; L]; 3];
        if let Some((low, high)) = self.asmc.range {
            // A net whose estimate this update takes further out of its range keeps its weights.
            let was = Self::estimate(&self.previous, &h);
            let now = Self::estimate(&self.current, &h);
            for i in 0..3 {
                for l in 0..L {
                    let (n, w) = (now[i][l], was[i][l]);
                    let out_now = (low[i] - n).max(n - high[i]).max(T::zero());
                    let out_was = (low[i] - w).max(w - high[i]).max(T::zero());
                    if out_now > out_was {
                        kept[i][l] = true;
                        for j in 0..NEURONS {
                            self.current[j][i][l] = self.previous[j][i][l];
                            self.previous[j][i][l] = older[j][i][l];
                        }
                    }
                }
            }
        }
        let mut out = self.output(&self.current, &h, sc, m, r, &errors);
        let mut saturated = [false; L];
        let limit = self.asmc.settings.input_limit;
        if let Some(limit) = limit {
            for u in out.u.iter() {
                for (s, u) in saturated.iter_mut().zip(u.iter()) {
                    *s = *s || u.abs() > limit;
                }
            }
            if saturated.iter().any(|s| *s) {
                // Saturated lanes keep the weights of the last sample (anti-windup).
                self.restore(&saturated, &mut kept, &older);
                let held = self.output(&self.current, &h, sc, m, r, &errors);
                out.select(&saturated, &held);
            }
        }
        // Refused lanes: unusable inputs, or a computed output (before the clip) that is not
        // finite (as `AsmcRbf::update_at`, which says why the weights are then finite too);
        // nothing they computed is kept.
        let mut ok = ok_in;
        for ((o, f), p) in ok.iter_mut().zip(out.finite()).zip(plausible.iter()) {
            *o = *o && f && *p;
        }
        if let (Some(limit), true) = (limit, saturated.iter().any(|s| *s)) {
            for c in out.u.iter_mut() {
                for (u, s) in c.iter_mut().zip(saturated.iter()) {
                    if *s {
                        *u = u.clamp(-limit, limit);
                    }
                }
            }
        }
        if ok.iter().any(|u| !u) {
            let refused = ok.map(|u| !u);
            let held = DiagnosticsLanes {
                held: [true; L],
                ..self.last
            };
            out.select(&refused, &held);
            self.restore(&refused, &mut kept, &older);
        }
        self.last = out;
    }

    /// Lanes where `pick` back to the weights before this sample, `(W_{k−1}, W_{k−2})`: in
    /// `previous` and `older` after the step, except for nets already `kept` there.
    #[inline(always)]
    fn restore(
        &mut self,
        pick: &Lane<bool, L>,
        kept: &mut [Lane<bool, L>; 3],
        older: &WeightLanes<T, L>,
    ) {
        for i in 0..3 {
            for l in 0..L {
                if pick[l] && !kept[i][l] {
                    kept[i][l] = true;
                    for j in 0..NEURONS {
                        self.current[j][i][l] = self.previous[j][i][l];
                        self.previous[j][i][l] = older[j][i][l];
                    }
                }
            }
        }
    }
}
