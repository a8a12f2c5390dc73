//! The plant: the robot's world-frame dynamics, corrected from the paper's eqs (6)–(19).

use nalgebra::{Matrix3, SVector, Vector3};

use nalgebra::SimdBool;

use crate::params::{Coefficients, RobotParams};
use crate::real::{lit, Real, Scalar};

/// The plant state `[x, y, φ, ẋ, ẏ, φ̇]` in the world frame: m, m, rad, m/s, m/s, rad/s.
pub type State<T> = SVector<T, 6>;

/// The world-frame model `β̈ = A(φ̇) β̇ + B(φ) u + d`, with `β = [x, y, φ]`.
///
/// `A(φ̇) = [[a1, −a2 φ̇, 0], [a2 φ̇, a1, 0], [0, 0, a3]]` uses the **true** yaw rate (the
/// paper's eq (19) prints the desired one, a linearisation); `B(φ)` is eq (19) as printed, with
/// the corrected `b2`. It follows from Newton–Euler in the body frame (eqs 6–11), the wheel drive
/// `I_w ẇ + c w = k u − r D` (eq 12) and the inverse kinematics `r w = J v` (eqs 13–15); the test
/// suite re-derives it numerically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant<T> {
    params: RobotParams<T>,
    coeffs: Coefficients<T>,
    /// `J`, rows are wheels: `r wᵢ = J[i] · [v_x, v_y, φ̇]` (body velocity).
    jacobian: Matrix3<T>,
    /// The body-frame input matrix inverse `B_b⁻¹`, where `B(φ) = R_z(φ) B_b`.
    pub(crate) b_body_inverse: Matrix3<T>,
}

/// The pose `[x, y, φ]` of a state.
#[inline(always)]
pub fn pose<T: Real>(state: &State<T>) -> Vector3<T> {
    // By coordinates: the view's `into_owned` goes through an iterator, which over lanes was
    // not always inlined into the step loop.
    Vector3::new(state.x, state.y, state.z)
}

/// The velocity `[ẋ, ẏ, φ̇]` of a state.
#[inline(always)]
pub fn velocity<T: Real>(state: &State<T>) -> Vector3<T> {
    Vector3::new(state.w, state.a, state.b)
}

/// `x + k·h`, entry by entry over the state's slice (nalgebra's operators over lanes were not
/// always inlined into the step loop: a call an operation, measured).
#[inline(always)]
fn plus_scaled<T: Real>(x: &State<T>, k: &State<T>, h: T) -> State<T> {
    let mut out = *x;
    for (o, k) in out.as_mut_slice().iter_mut().zip(k.as_slice()) {
        *o += *k * h;
    }
    out
}

/// The state `[pose, velocity]`.
#[inline(always)]
pub fn state_of<T: Real>(pose: &Vector3<T>, velocity: &Vector3<T>) -> State<T> {
    State::from([pose.x, pose.y, pose.z, velocity.x, velocity.y, velocity.z])
}

/// `J` of eqs (13)–(15) for centre-to-wheel distance `l`.
fn wheel_jacobian<T: Real>(l: T) -> Matrix3<T> {
    let half: T = lit(0.5);
    let s3 = lit::<T>(3.0).simd_sqrt() * half;
    Matrix3::new(-half, s3, l, -half, -s3, l, T::one(), T::zero(), l)
}

/// The rotation about z by `phi` acting on `[x, y, φ]`-shaped vectors.
#[inline]
fn rot_z<T: Real>(phi: T) -> Matrix3<T> {
    let (s, c) = phi.sin_cos_each();
    Matrix3::new(
        c,
        -s,
        T::zero(),
        s,
        c,
        T::zero(),
        T::zero(),
        T::zero(),
        T::one(),
    )
}

/// `m v`, written out column by column (as nalgebra's product sums, from column 0): inlined
/// over lanes.
#[inline(always)]
fn times<T: Real>(m: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    // Row by row, not through a closure or `from_fn`: called three times a closure stayed out
    // of line over lanes (a call a row).
    let [[a0, a1, a2], [b0, b1, b2], [c0, c1, c2]] = m.data.0;
    Vector3::new(
        a0 * v.x + b0 * v.y + c0 * v.z,
        a1 * v.x + b1 * v.y + c1 * v.z,
        a2 * v.x + b2 * v.y + c2 * v.z,
    )
}

impl<T: Real> Plant<T> {
    /// The plant of a (validated) robot.
    pub fn new(params: RobotParams<T>) -> Self {
        let coeffs = params.coefficients();
        let l = params.wheel_distance();
        let jacobian = wheel_jacobian(l);
        // B_b = diag(2 b1, 2 b1, b2/L) Jᵀ and JᵀJ = diag(3/2, 3/2, 3L²), hence
        // B_b⁻¹ = J diag(1/(3 b1), 1/(3 b1), 1/(3 L b2)). Both b's are > 0 for valid params.
        let three: T = lit(3.0);
        let b_body_inverse = jacobian
            * Matrix3::from_diagonal(&Vector3::new(
                T::one() / (three * coeffs.b1),
                T::one() / (three * coeffs.b1),
                T::one() / (three * l * coeffs.b2),
            ));
        Self {
            params,
            coeffs,
            jacobian,
            b_body_inverse,
        }
    }

    /// The physical parameters.
    pub fn params(&self) -> &RobotParams<T> {
        &self.params
    }

    /// The derived coefficients a1 … b2.
    pub fn coefficients(&self) -> &Coefficients<T> {
        &self.coeffs
    }

    /// `A(φ̇)` of eq (19), with the true yaw rate `phi_rate` (rad/s).
    pub fn a_matrix(&self, phi_rate: T) -> Matrix3<T> {
        let Coefficients { a1, a2, a3, .. } = self.coeffs;
        let z = T::zero();
        Matrix3::new(a1, -a2 * phi_rate, z, a2 * phi_rate, a1, z, z, z, a3)
    }

    /// `B(φ)` of eq (19) (with γ₁…γ₄ and the corrected `b2`).
    pub fn b_matrix(&self, phi: T) -> Matrix3<T> {
        let Coefficients { b1, b2, .. } = self.coeffs;
        let (s, c) = phi.sin_cos_each();
        let s3 = lit::<T>(3.0).simd_sqrt();
        let two: T = lit(2.0);
        Matrix3::new(
            b1 * (-s3 * s - c),
            b1 * (s3 * s - c),
            two * b1 * c,
            b1 * (s3 * c - s),
            b1 * (-s3 * c - s),
            two * b1 * s,
            b2,
            b2,
            b2,
        )
    }

    /// `B(φ)⁻¹ = B_b⁻¹ R_z(φ)ᵀ`: `B` is invertible at every φ (det B = 6√3 b1² b2).
    pub fn b_inverse(&self, phi: T) -> Matrix3<T> {
        self.b_body_inverse * rot_z(phi).transpose()
    }

    /// `B(φ)⁻¹ v` without forming the matrix: `B_b⁻¹ (R_z(φ)ᵀ v)`, at the heading φ of
    /// `heading` (its sine and cosine: [`Heading::new`]).
    #[inline(always)]
    pub fn solve_input(&self, heading: &Heading<T>, v: &Vector3<T>) -> Vector3<T> {
        let (s, c) = (heading.sin, heading.cos);
        let body = Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z);
        // `B_body⁻¹ · body` summed from column 0 as nalgebra's product sums it, written out:
        // over lanes nalgebra's product stayed out of line.
        times(&self.b_body_inverse, &body)
    }

    /// The world-frame acceleration `β̈ = A(φ̇) β̇ + B(φ) u + d`, with `heading` the state's φ
    /// and its sine and cosine ([`Heading::of`] `state`).
    ///
    /// `u` is the wheel input (units of the drive gain's input), `d` the disturbance
    /// `[D_fx, D_fy, D_fφ]` in m/s², m/s², rad/s².
    #[inline(always)]
    pub fn acceleration(
        &self,
        heading: &Heading<T>,
        state: &State<T>,
        u: &Vector3<T>,
        d: &Vector3<T>,
    ) -> Vector3<T> {
        accelerate(&self.coeffs, heading, state, u, d)
    }

    /// The state derivative `[ẋ, ẏ, φ̇, ẍ, ÿ, φ̈]`.
    #[inline]
    pub fn derivative(&self, state: &State<T>, u: &Vector3<T>, d: &Vector3<T>) -> State<T> {
        let acc = self.acceleration(&Heading::of(state), state, u, d);
        state_of(&velocity(state), &acc)
    }

    /// One classical RK4 step of length `h` (s) from `(t, x)` with `u` held and the
    /// disturbance `d(t, x)`, `heading` the heading of `x` with its sine and cosine
    /// ([`Heading::of`] `x`). The same arithmetic as [`crate::rk4_step`] on
    /// [`Plant::derivative`], except that the stages' `sin φ`, `cos φ` come from the first
    /// stage's by the angle-addition formula ([`Heading::offset`]): one `sin_cos` a step instead
    /// of four, equal to rounding. Time is shared by every run of `T` (a scalar).
    #[inline(always)]
    pub fn rk4_step<F>(
        &self,
        t: T::Scalar,
        x: &State<T>,
        heading: &Heading<T>,
        u: &Vector3<T>,
        h: T::Scalar,
        d: F,
    ) -> State<T>
    where
        F: FnMut(T::Scalar, &State<T>) -> Vector3<T>,
    {
        let c = &self.coeffs;
        rk4_with(t, x, heading, u, h, [c, c, c], d)
    }
}

/// The acceleration of eq (19) with the coefficients `coeffs`, at heading `heading` (the
/// state's φ), input `u` and disturbance `d` (see [`Plant::acceleration`]).
#[inline(always)]
fn accelerate<T: Real>(
    coeffs: &Coefficients<T>,
    heading: &Heading<T>,
    state: &State<T>,
    u: &Vector3<T>,
    d: &Vector3<T>,
) -> Vector3<T> {
    let Coefficients {
        a1, a2, a3, b1, b2, ..
    } = *coeffs;
    let v = velocity(state);
    let (vx, vy, w) = (v.x, v.y, v.z);
    // B(φ) u = R_z(φ) B_b u, written out: B_b u = [−b1(u1 + u2 − 2u3), √3 b1 (u1 − u2), b2 Σu].
    let two: T = lit(2.0);
    let s3 = lit::<T>(3.0).simd_sqrt();
    let fx = -b1 * (u.x + u.y - two * u.z);
    let fy = s3 * b1 * (u.x - u.y);
    let (s, c) = (heading.sin, heading.cos);
    Vector3::new(
        a1 * vx - a2 * w * vy + c * fx - s * fy + d.x,
        a1 * vy + a2 * w * vx + s * fx + c * fy + d.y,
        a3 * w + b2 * (u.x + u.y + u.z) + d.z,
    )
}

/// An RK4 stage: the state derivative at `s` (heading `heading`) with the coefficients
/// `coeffs`. A function, not a closure: over lanes LLVM kept a closure called four times out
/// of line, its states passed through memory (+60 % of an exact lane-step's instructions).
#[inline(always)]
fn stage<T: Real>(
    coeffs: &Coefficients<T>,
    heading: &Heading<T>,
    s: &State<T>,
    u: &Vector3<T>,
    d: &Vector3<T>,
) -> State<T> {
    state_of(&velocity(s), &accelerate(coeffs, heading, s, u, d))
}

/// One classical RK4 step as [`Plant::rk4_step`], with the coefficients at t, t + h/2 (two
/// stages) and t + h: `coeffs` (the same three for a fixed plant; a plant whose parameters
/// drift within the step has its own at each).
#[inline(always)]
pub(crate) fn rk4_with<T: Real, F>(
    t: T::Scalar,
    x: &State<T>,
    heading: &Heading<T>,
    u: &Vector3<T>,
    h: T::Scalar,
    coeffs: [&Coefficients<T>; 3],
    mut d: F,
) -> State<T>
where
    F: FnMut(T::Scalar, &State<T>) -> Vector3<T>,
{
    let [c0, c1, c2] = coeffs;
    let half: T::Scalar = lit(0.5);
    let hh = h * half;
    let (h_t, hh_t) = (T::splat(h), T::splat(hh));
    let h1 = *heading;
    let k1 = stage(c0, &h1, x, u, &d(t, x));
    let x2 = plus_scaled(x, &k1, hh_t);
    let k2 = stage(c1, &h1.offset(k1.z * hh_t), &x2, u, &d(t + hh, &x2));
    let x3 = plus_scaled(x, &k2, hh_t);
    let k3 = stage(c1, &h1.offset(k2.z * hh_t), &x3, u, &d(t + hh, &x3));
    let x4 = plus_scaled(x, &k3, h_t);
    let k4 = stage(c2, &h1.offset(k3.z * h_t), &x4, u, &d(t + h, &x4));
    let two: T = lit(2.0);
    // x + (k1 + (k2 + k3)·2 + k4)·h/6, entry by entry in that order.
    // k1 + (k2 + k3)·2 + k4 in that order, two entries at a time (`·1` is exact): a four-way
    // zip of the slices was vectorised into gathers for f32 lanes on AVX-512
    // (tests/python/test_no_gathers.py).
    let one = T::one();
    let pairs = plus_scaled(&k2, &k3, one);
    let sum = plus_scaled(&plus_scaled(&k1, &pairs, two), &k4, one);
    plus_scaled(x, &sum, T::splat(h * lit::<T::Scalar>(1.0 / 6.0)))
}

impl<T: Real> Plant<T> {
    /// The plant of run `i` of `f(i)` for every run of `T` (a scalar: `f(0)`): eight true
    /// plants side by side, from their scalar plants.
    pub fn from_fn(f: impl Fn(usize) -> Plant<T::Scalar>) -> Self {
        let at = |g: &dyn Fn(&Plant<T::Scalar>) -> T::Scalar| T::from_fn(|i| g(&f(i)));
        let p = |g: fn(&RobotParams<T::Scalar>) -> T::Scalar| at(&|q| g(q.params()));
        let c = |g: fn(&Coefficients<T::Scalar>) -> T::Scalar| at(&|q| g(q.coefficients()));
        let entry = |m: &Matrix3<T::Scalar>, r: usize, k: usize| match m.get((r, k)) {
            Some(v) => *v,
            None => nalgebra::zero(),
        };
        let jacobian = Matrix3::from_fn(|r, k| at(&|q| entry(&q.jacobian, r, k)));
        let b_body_inverse = Matrix3::from_fn(|r, k| at(&|q| entry(&q.b_body_inverse, r, k)));
        Self {
            params: RobotParams::from_parts(
                p(RobotParams::mass),
                p(RobotParams::body_inertia),
                p(RobotParams::wheel_distance),
                p(RobotParams::drive_gain),
                p(RobotParams::wheel_friction),
                p(RobotParams::wheel_inertia),
                p(RobotParams::wheel_radius),
            ),
            coeffs: Coefficients {
                a1: c(|k| k.a1),
                a2: c(|k| k.a2),
                a2_body: c(|k| k.a2_body),
                a3: c(|k| k.a3),
                b1: c(|k| k.b1),
                b2: c(|k| k.b2),
            },
            jacobian,
            b_body_inverse,
        }
    }

    /// Wheel angular speeds `w` (rad/s) of eqs (13)–(15): `r w = J [v_x, v_y, φ̇]`, with the body
    /// velocity `v = R(φ)ᵀ [ẋ, ẏ]`.
    #[inline(always)]
    pub fn wheel_speeds(&self, state: &State<T>) -> Vector3<T> {
        let (s, c) = pose(state).z.sin_cos_each();
        let v = velocity(state);
        // Written out (R(φ)'s zeros skipped): over lanes, nalgebra's 3×3 products were not
        // inlined in the loop, their matrices copied through memory.
        let body = Vector3::new(c * v.x + s * v.y, c * v.y - s * v.x, v.z);
        times(&self.jacobian, &body) / self.params.wheel_radius()
    }

    /// The inverse of [`Plant::wheel_speeds`]: the world velocity `[ẋ, ẏ, φ̇]` at heading `phi`
    /// that gives the wheel speeds `w` (rad/s).
    #[inline(always)]
    pub fn velocity_from_wheel_speeds(&self, phi: T, w: &Vector3<T>) -> Vector3<T> {
        // J⁻¹ = diag(2/3, 2/3, 1/(3L²)) Jᵀ.
        let l = self.params.wheel_distance();
        let two_thirds: T = lit(2.0 / 3.0);
        let scale = Vector3::new(two_thirds, two_thirds, T::one() / (lit::<T>(3.0) * l * l));
        let body =
            times(&self.jacobian.transpose(), w).component_mul(&scale) * self.params.wheel_radius();
        let (s, c) = phi.sin_cos_each();
        Vector3::new(c * body.x - s * body.y, s * body.x + c * body.y, body.z)
    }

    /// Kinetic energy of body and wheels, J:
    /// `½ M (ẋ² + ẏ²) + ½ I_v φ̇² + ½ I_w Σ wᵢ²`.
    pub fn kinetic_energy(&self, state: &State<T>) -> T {
        let p = &self.params;
        let half: T = lit(0.5);
        let w = self.wheel_speeds(state);
        let v = velocity(state);
        half * (p.mass() * (v.x * v.x + v.y * v.y)
            + p.body_inertia() * v.z * v.z
            + p.wheel_inertia() * w.norm_squared())
    }

    /// Power delivered by the drives net of wheel friction, W: `Σ (k uᵢ − c wᵢ) wᵢ`. With no
    /// disturbance, `dE/dt` equals this exactly.
    pub fn drive_power(&self, state: &State<T>, u: &Vector3<T>) -> T {
        let p = &self.params;
        let w = self.wheel_speeds(state);
        (u * p.drive_gain() - w * p.wheel_friction()).dot(&w)
    }
}

/// A heading angle with its sine and cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heading<T> {
    /// φ, rad.
    pub phi: T,
    /// sin φ.
    pub sin: T,
    /// cos φ.
    pub cos: T,
}

impl<T: Real> Heading<T> {
    /// `phi` with its sine and cosine ([`Real::sin_cos_each`]: for `f64` the crate's
    /// [`crate::trig::sin_cos`], for `f32` libm's, for `f32` lanes the `f64` one rounded).
    #[inline(always)]
    pub fn new(phi: T) -> Self {
        let (sin, cos) = phi.sin_cos_each();
        Self { phi, sin, cos }
    }

    /// The heading of `state` (its φ, `state[2]`), with its sine and cosine.
    #[inline(always)]
    pub fn of(state: &State<T>) -> Self {
        Self::new(pose(state).z)
    }

    /// The heading `phi + delta`. For `|delta| ≤ 1e-3` rad (an RK4 stage at any sensible step)
    /// by the addition formula with Taylor series of `sin δ` to δ⁵ and `cos δ` to δ⁶, whose
    /// truncation (≤ δ⁷/5040 ≈ 2e-25) is far below `f64` rounding; otherwise directly (lanes:
    /// the runs whose offset is larger, selected).
    #[inline(always)]
    pub fn offset(&self, delta: T) -> Self {
        let far = delta.simd_abs().simd_gt(lit(1e-3));
        if far.none() {
            return self.offset_small(delta);
        }
        let exact = Self::new(self.phi + delta);
        if far.all() {
            return exact;
        }
        let small = self.offset_small(delta);
        Self {
            phi: exact.phi.select(far, small.phi),
            sin: exact.sin.select(far, small.sin),
            cos: exact.cos.select(far, small.cos),
        }
    }

    /// [`Heading::offset`] by the Taylor series, for `|delta| ≤ 1e-3` rad.
    #[inline(always)]
    pub(crate) fn offset_small(&self, delta: T) -> Self {
        let d2 = delta * delta;
        let one = T::one();
        let sd = delta * (one - d2 * lit::<T>(1.0 / 6.0) * (one - d2 * lit::<T>(1.0 / 20.0)));
        let cd = one
            - d2 * lit::<T>(0.5)
                * (one - d2 * lit::<T>(1.0 / 12.0) * (one - d2 * lit::<T>(1.0 / 30.0)));
        Self {
            phi: self.phi + delta,
            sin: self.sin * cd + self.cos * sd,
            cos: self.cos * cd - self.sin * sd,
        }
    }
}

impl<T: Scalar> Plant<T> {
    /// Open-loop RK4 with `u` and the disturbance `d` held: the states at `0, dt, 2·dt, …`,
    /// starting with `x0` (an endless iterator: take what you need). `dt` must be > 0.
    pub fn integrate_held(
        &self,
        x0: &State<T>,
        u: &Vector3<T>,
        d: &Vector3<T>,
        dt: T,
    ) -> Result<impl Iterator<Item = State<T>> + '_, crate::Error> {
        let dt = crate::error::check("dt", dt, crate::Expected::Positive)?;
        let (u, d) = (*u, *d);
        let mut k = 0u64;
        Ok(core::iter::successors(Some(*x0), move |x| {
            let t = dt * crate::lit::<T>(k as f64);
            k = k.saturating_add(1);
            Some(self.rk4_step(t, x, &Heading::of(x), &u, dt, |_, _| d))
        }))
    }
}

impl<T: Scalar> Default for Plant<T> {
    fn default() -> Self {
        Self::new(RobotParams::table1())
    }
}
