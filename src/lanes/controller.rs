//! The controllers in lanes: one set of settings, `L` states. Each lane's arithmetic is that of
//! [`Smc`] and [`AsmcRbf`]'s `update` (see their code), in the same order.

use nalgebra::Vector3;

use super::{Lane, LaneMath, StateLanes, Vector3Lanes};
use crate::angle::wrap_angle;
use crate::controller::{AsmcRbf, Diagnostics, SlidingSurface, Smc, Status, NEURONS};
use crate::plant::Plant;
use crate::real::Real;
use crate::trajectory::Reference;

/// What the controllers computed at one sample, lane by lane (see [`Diagnostics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiagnosticsLanes<T, const L: usize> {
    /// Wheel inputs.
    pub u: Vector3Lanes<T, L>,
    /// Tracking error `e` (heading modulo 2π).
    pub error: Vector3Lanes<T, L>,
    /// `ė`.
    pub error_rate: Vector3Lanes<T, L>,
    /// Sliding variable `S`.
    pub sliding: Vector3Lanes<T, L>,
    /// Model estimate `[f1, f2, f3]`.
    pub estimate: Vector3Lanes<T, L>,
    /// Whether the lane's sample was refused and its last output held.
    pub held: Lane<bool, L>,
}

impl<T: Real, const L: usize> DiagnosticsLanes<T, L> {
    /// Every lane at `d`.
    pub fn splat(d: &Diagnostics<T>) -> Self {
        let v = |x: &Vector3<T>| [[x.x; L], [x.y; L], [x.z; L]];
        Self {
            u: v(&d.u),
            error: v(&d.error),
            error_rate: v(&d.error_rate),
            sliding: v(&d.sliding),
            estimate: v(&d.estimate),
            held: [d.status == Status::HeldLast; L],
        }
    }

    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Diagnostics<T> {
        let g = |v: &Vector3Lanes<T, L>| Vector3::new(v[0][l], v[1][l], v[2][l]);
        Diagnostics {
            u: g(&self.u),
            error: g(&self.error),
            error_rate: g(&self.error_rate),
            sliding: g(&self.sliding),
            estimate: g(&self.estimate),
            status: if self.held[l] {
                Status::HeldLast
            } else {
                Status::Ok
            },
        }
    }

    /// Lane `l` set to `d`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, d: &Diagnostics<T>) {
        for c in 0..3 {
            self.u[c][l] = d.u[c];
            self.error[c][l] = d.error[c];
            self.error_rate[c][l] = d.error_rate[c];
            self.sliding[c][l] = d.sliding[c];
            self.estimate[c][l] = d.estimate[c];
        }
        self.held[l] = d.status == Status::HeldLast;
    }

    /// Lane by lane: `if pick[l] { other } else { self }`.
    #[inline(always)]
    fn select(&mut self, pick: &Lane<bool, L>, other: &Self) {
        for (a, b) in [
            (&mut self.u, &other.u),
            (&mut self.error, &other.error),
            (&mut self.error_rate, &other.error_rate),
            (&mut self.sliding, &other.sliding),
            (&mut self.estimate, &other.estimate),
        ] {
            for (ac, bc) in a.iter_mut().zip(b.iter()) {
                for ((a, b), p) in ac.iter_mut().zip(bc.iter()).zip(pick.iter()) {
                    *a = if *p { *b } else { *a };
                }
            }
        }
        for ((h, o), p) in self.held.iter_mut().zip(other.held.iter()).zip(pick.iter()) {
            *h = if *p { *o } else { *h };
        }
    }
}

/// `(e, ė, S)` lane by lane ([`SlidingSurface::errors`]).
type ErrorsLanes<T, const L: usize> = (Vector3Lanes<T, L>, Vector3Lanes<T, L>, Vector3Lanes<T, L>);

#[inline(always)]
fn errors<T: Real, const L: usize>(
    surface: &SlidingSurface<T>,
    m: &StateLanes<T, L>,
    r: &Reference<T>,
) -> ErrorsLanes<T, L> {
    let mut e: Vector3Lanes<T, L> = each!(3, c => each!(L, l => m[c][l] - r.position[c]));
    // wrap_angle returns an angle in (−π, π] as it is: only a lane outside needs it.
    let pi = T::pi();
    if e[2].iter().any(|a| *a <= -pi || *a > pi || !a.is_finite()) {
        for v in e[2].iter_mut() {
            *v = wrap_angle(*v);
        }
    }
    let de: Vector3Lanes<T, L> = each!(3, c => each!(L, l => m[3 + c][l] - r.velocity[c]));
    let s = each!(3, c => each!(L, l => de[c][l] + surface.lambda[c] * e[c][l]));
    (e, de, s)
}

/// The control law of [`SlidingSurface::control`] with `estimate` per lane; `B(φ)⁻¹` of the
/// controller's `model` with `(sin φ, cos φ)` of the measured headings.
#[inline(always)]
fn control<T: Real, const L: usize>(
    surface: &SlidingSurface<T>,
    model: &Plant<T>,
    (sin, cos): &(Lane<T, L>, Lane<T, L>),
    m: &StateLanes<T, L>,
    r: &Reference<T>,
    (e, de, s): &ErrorsLanes<T, L>,
    estimate: &Vector3Lanes<T, L>,
) -> DiagnosticsLanes<T, L> {
    let (vx, vy, w) = (&m[3], &m[4], &m[5]);
    let ahv: Vector3Lanes<T, L> = [
        each!(L, l => estimate[0][l] * vx[l] - estimate[1][l] * w[l] * vy[l]),
        each!(L, l => estimate[1][l] * w[l] * vx[l] + estimate[0][l] * vy[l]),
        each!(L, l => estimate[2][l] * w[l]),
    ];
    let sw = surface.switching;
    let v: Vector3Lanes<T, L> = each!(3, c => each!(L, l => r.acceleration[c]
        - surface.lambda[c] * de[c][l]
        - ahv[c][l]
        - surface.eta[c] * sw.apply(s[c][l])));
    // Plant::solve_input: B_b⁻¹ (R_z(φ)ᵀ v), the product in nalgebra's order.
    let body: Vector3Lanes<T, L> = [
        each!(L, l => cos[l] * v[0][l] + sin[l] * v[1][l]),
        each!(L, l => -sin[l] * v[0][l] + cos[l] * v[1][l]),
        v[2],
    ];
    let b = &model.b_body_inverse;
    let u = each!(3, i => each!(L, l => b[(i, 0)] * body[0][l]
        + b[(i, 1)] * body[1][l]
        + b[(i, 2)] * body[2][l]));
    DiagnosticsLanes {
        u,
        error: *e,
        error_rate: *de,
        sliding: *s,
        estimate: *estimate,
        held: [false; L],
    }
}

/// Whether each lane's measurement is usable ([`Diagnostics::usable`]: every value finite).
#[inline(always)]
fn usable<T: Real, const L: usize>(m: &StateLanes<T, L>, r: &Reference<T>) -> Lane<bool, L> {
    let reference = Diagnostics::usable(&crate::plant::State::zeros(), r);
    let mut ok = [reference; L];
    for c in m.iter() {
        for (o, v) in ok.iter_mut().zip(c.iter()) {
            *o = *o && v.is_finite();
        }
    }
    ok
}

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

impl<T: Real, const L: usize> ControllerLanes<T, L> {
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
                c.update(m, sc, r);
                &c.last
            }
            Self::AsmcRbf(c) => {
                c.update(math, m, sc, r, period);
                &c.last
            }
        }
    }
}

impl<T: Real, const L: usize> SmcLanes<T, L> {
    #[inline(always)]
    fn update(&mut self, m: &StateLanes<T, L>, sc: &(Lane<T, L>, Lane<T, L>), r: &Reference<T>) {
        let smc = &self.smc;
        let errors = errors(&smc.surface, m, r);
        let est = smc.estimate;
        let estimate = [[est.x; L], [est.y; L], [est.z; L]];
        let mut out = control(&smc.surface, &smc.model, sc, m, r, &errors, &estimate);
        if let Some(limit) = smc.input_limit {
            for v in out.u.iter_mut().flatten() {
                *v = v.clamp(-limit, limit);
            }
        }
        let ok = usable(m, r);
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

impl<T: Real, const L: usize> AsmcRbfLanes<T, L> {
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
            let c = a.net.centers.column(j);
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
        // and `older` keeps W_{k−2} when a lane may have to go back (a net's update discarded,
        // saturation, a refused sample).
        let ok = usable(m, r);
        let may_restore =
            self.asmc.range.is_some() || cfg.input_limit.is_some() || ok.iter().any(|u| !u);
        let older = if may_restore {
            Some(self.previous)
        } else {
            None
        };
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
        // Nets (i, l) whose update was discarded: already back to (W_{k−1}, W_{k−2}).
        let mut kept = [[false; L]; 3];
        if let (Some((low, high)), Some(older)) = (self.asmc.range, &older) {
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
        if let (Some(limit), Some(older)) = (self.asmc.settings.input_limit, &older) {
            let mut saturated = [false; L];
            for u in out.u.iter() {
                for (s, u) in saturated.iter_mut().zip(u.iter()) {
                    *s = *s || u.abs() > limit;
                }
            }
            if saturated.iter().any(|s| *s) {
                // Saturated lanes keep the weights of the last sample and clip the input.
                self.restore(&saturated, &mut kept, older);
                let mut held = self.output(&self.current, &h, sc, m, r, &errors);
                for v in held.u.iter_mut().flatten() {
                    *v = v.clamp(-limit, limit);
                }
                out.select(&saturated, &held);
            }
        }
        if let Some(older) = older.filter(|_| ok.iter().any(|u| !u)) {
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
