//! The sliding-mode family's C types: one composite settings struct of three tagged parts
//! (surface, reaching law, estimator: a `kind` and the parameters of every kind, those of the
//! other kinds ignored), the controllers' storage, and the conversions to and from the core's
//! `SlidingModeSettings`.

use core::mem::{align_of, size_of};

use omnismc::nalgebra::Vector3;
use omnismc::{lit, Estimator, Reaching, Scalar, SlidingMode, SlidingModeSettings, Surface};
use omnismc::{Error, Expected, Switching};

use crate::convert::optional;
use crate::storage::Slot;
use crate::types::{OMNISMC_SWITCHING_SATURATION, OMNISMC_SWITCHING_SIGN, OMNISMC_SWITCHING_TANH};

/// Linear surface `s = ė + λ e` (uses `lambda`).
pub const OMNISMC_SURFACE_LINEAR: u32 = 0;
/// Integral surface `s = ė + λ e + k_i ∫e` (uses `lambda`, `k_i`, `integral_bound`).
pub const OMNISMC_SURFACE_INTEGRAL: u32 = 1;
/// Terminal surface `s = ė + β |e|^ρ sign(e)`, continued linearly inside `|e| < ε` (uses
/// `beta`, `power` = ρ, `region` = ε).
pub const OMNISMC_SURFACE_TERMINAL: u32 = 2;
/// Nonsingular terminal surface `s = e + (1/β) |ė|^γ sign(ė)` (uses `beta`, `power` = γ).
pub const OMNISMC_SURFACE_NONSINGULAR_TERMINAL: u32 = 3;
/// Fast terminal surface `s = ė + α e + β |e|^ρ sign(e)` (uses `alpha`, `beta`, `power` = ρ,
/// `region` = ε).
pub const OMNISMC_SURFACE_FAST_TERMINAL: u32 = 4;

/// Constant rate `ṡ = −η sw(s)` (uses `eta`, `switching`, `width`).
pub const OMNISMC_REACHING_CONSTANT: u32 = 0;
/// Exponential `ṡ = −η sw(s) − k s` (uses `eta`, `k`, `switching`, `width`).
pub const OMNISMC_REACHING_EXPONENTIAL: u32 = 1;
/// Power rate `ṡ = −k |s|^α sign(s)` (uses `k`, `alpha`).
pub const OMNISMC_REACHING_POWER_RATE: u32 = 2;
/// Super-twisting `r = k₁ |s|^½ sign(s) − v`, `v̇ = −k₂ sign(s)` (uses `k1`, `k2`,
/// `integrator_bound`).
pub const OMNISMC_REACHING_SUPER_TWISTING: u32 = 3;

/// No model: `Â = 0`, `d̂ = 0`.
pub const OMNISMC_ESTIMATOR_NONE: u32 = 0;
/// The nominal model `Â = A` of the controller's robot.
pub const OMNISMC_ESTIMATOR_NOMINAL: u32 = 1;
/// An extended state observer of the lumped disturbance over the nominal model (uses
/// `bandwidth`).
pub const OMNISMC_ESTIMATOR_ESO: u32 = 2;
/// An adaptive switching gain over the nominal model, for the constant and exponential
/// reaching laws (uses `gamma`, `decay`, `band`, `eta_min`, `eta_max`).
pub const OMNISMC_ESTIMATOR_ADAPTIVE_GAIN: u32 = 3;

/// The most internal state a composition keeps (`omnismc_sliding_mode_state`).
pub const OMNISMC_SLIDING_MODE_STATE_LEN: usize = 12;
const _: () = assert!(OMNISMC_SLIDING_MODE_STATE_LEN == omnismc::controller::family::MAX_INTERNAL);

/// The sliding surface of a family controller, on the error `e = β − β_d` (m, m, rad) and its
/// rate `ė`; arrays are per axis `[x, y, φ]`. Only the fields its `kind` uses are read.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OmnismcSlidingModeSurface {
    /// `OMNISMC_SURFACE_LINEAR`, `_INTEGRAL`, `_TERMINAL`, `_NONSINGULAR_TERMINAL` or
    /// `_FAST_TERMINAL`.
    pub kind: u32,
    /// λ (linear, integral), 1/s, each in [1e-3, 1e7].
    pub lambda: [f64; 3],
    /// `k_i` (integral), 1/s², each in [1e-9, 1e6].
    pub k_i: [f64; 3],
    /// The clamp on `∫e` (integral), m·s, m·s, rad·s, each in [1e-9, 1e6].
    pub integral_bound: [f64; 3],
    /// α (fast terminal), 1/s, each in [1e-3, 1e7].
    pub alpha: [f64; 3],
    /// β (terminal and fast terminal: m^{1−ρ}/s; nonsingular terminal: m^{γ−1}/s^γ; rad for m
    /// on the heading), each in [1e-9, 1e6].
    pub beta: [f64; 3],
    /// The exponent: ρ in (0, 1) (terminal, fast terminal), γ in (1, 2) (nonsingular terminal).
    pub power: f64,
    /// ε, the half-width of the linear region around `e = 0` (terminal, fast terminal), m (rad),
    /// in [1e-9, 1e6].
    pub region: f64,
}

/// The reaching law of a family controller: the term `r` so that `ṡ = −r` on the model
/// (`s` in the surface's units: m/s, m/s, rad/s; m, m, rad for the nonsingular terminal one).
/// Only the fields its `kind` uses are read.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OmnismcSlidingModeReaching {
    /// `OMNISMC_REACHING_CONSTANT`, `_EXPONENTIAL`, `_POWER_RATE` or `_SUPER_TWISTING`.
    pub kind: u32,
    /// η (constant, exponential), in the units of `ṡ` (m/s² on the linear surface), each in
    /// [1e-9, 1e6].
    pub eta: [f64; 3],
    /// k: the exponential law's rate, 1/s, each in [1e-3, 1e7]; the power-rate law's gain,
    /// (units of s)^{1−α}/s, each in [1e-9, 1e6].
    pub k: [f64; 3],
    /// `OMNISMC_SWITCHING_SIGN`, `_SATURATION` or `_TANH` (constant, exponential).
    pub switching: u32,
    /// The boundary layer of saturation or tanh switching, units of `s`, in [1e-9, 1e6]
    /// (unused for sign).
    pub width: f64,
    /// α, the power rate's exponent, in (0, 1).
    pub alpha: f64,
    /// k₁ (super-twisting), (units of s)^{1/2}/s, each in [1e-9, 1e6].
    pub k1: [f64; 3],
    /// k₂ (super-twisting), units of s/s², each in [1e-9, 1e6].
    pub k2: [f64; 3],
    /// The clamp on super-twisting's integrator `v`, units of `ṡ`, each in [1e-9, 1e6]
    /// (anti-windup).
    pub integrator_bound: [f64; 3],
}

/// What a family controller knows of the plant beyond `B`. Only the fields its `kind` uses
/// are read.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OmnismcSlidingModeEstimator {
    /// `OMNISMC_ESTIMATOR_NONE`, `_NOMINAL`, `_ESO` or `_ADAPTIVE_GAIN`.
    pub kind: u32,
    /// ω₀, the ESO's bandwidth (both poles at −ω₀), rad/s, each in [1e-3, 1e7] (forward Euler
    /// is stable for ω₀ · period < 1).
    pub bandwidth: [f64; 3],
    /// γ, the adaptive gain's growth rate outside the band, 1/s² (η in m/s², s in m/s), each
    /// in [1e-9, 1e6].
    pub gamma: [f64; 3],
    /// δ, its decay rate inside the band, 1/s², each 0 (hold the gain) or in [1e-9, 1e6].
    pub decay: [f64; 3],
    /// ε, the band on `|s|`, units of `s`, in [1e-9, 1e6].
    pub band: f64,
    /// η_min, the gain's floor and start, units of `ṡ`, each in [1e-9, 1e6].
    pub eta_min: [f64; 3],
    /// η_max, its ceiling, units of `ṡ`, each in [1e-9, 1e6] and ≥ η_min.
    pub eta_max: [f64; 3],
}

/// A sliding-mode controller of the family composed of its parts
/// (`omnismc_sliding_mode_settings_preset` fills the nine presets):
/// `u = B(φ)⁻¹ (β̈_d − q − Â β̇ − d̂ − r)`, `q` the surface's equivalent term.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OmnismcSlidingModeSettings {
    /// The sliding surface.
    pub surface: OmnismcSlidingModeSurface,
    /// The reaching law.
    pub reaching: OmnismcSlidingModeReaching,
    /// The model and disturbance compensation (or adaptive gain).
    pub estimator: OmnismcSlidingModeEstimator,
    /// The output clip `|uᵢ| ≤ input_limit`, input units (> 0; 0: none).
    pub input_limit: f64,
}

/// 64-bit words of an `OmnismcSlidingMode` (118 used today: room to grow without changing the ABI).
pub const OMNISMC_SLIDING_MODE_WORDS: usize = 192;
/// 64-bit words of an `OmnismcSlidingModeF32` (63 used today on a 64-bit host).
pub const OMNISMC_SLIDING_MODE_F32_WORDS: usize = 96;

/// Storage for a family controller (f64), initialised by `omnismc_sliding_mode_init`.
#[repr(C)]
pub struct OmnismcSlidingMode {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_SLIDING_MODE_WORDS],
}

/// Storage for a family controller in `float` (firmware), initialised by
/// `omnismc_sliding_mode_f32_init`.
#[repr(C)]
pub struct OmnismcSlidingModeF32 {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_SLIDING_MODE_F32_WORDS],
}

// The Rust values fit their storage, whose alignment (8) is enough for them.
const _: () = assert!(size_of::<SlidingMode<f64>>() <= 8 * OMNISMC_SLIDING_MODE_WORDS);
const _: () = assert!(size_of::<SlidingMode<f32>>() <= 8 * OMNISMC_SLIDING_MODE_F32_WORDS);
const _: () = assert!(align_of::<SlidingMode<f64>>() <= 8);
const _: () = assert!(align_of::<SlidingMode<f32>>() <= 8);

macro_rules! family_slot {
    ($storage:ty, $value:ty, $tag:expr) => {
        impl Slot for $storage {
            type Value = $value;
            const TAG: u64 = $tag;
            fn parts(&mut self) -> (&mut u64, &mut [u64]) {
                (&mut self.tag, &mut self.storage)
            }
            fn parts_ref(&self) -> (u64, &[u64]) {
                (self.tag, &self.storage)
            }
        }
    };
}

family_slot!(OmnismcSlidingMode, SlidingMode<f64>, 0x4f4d_4e49_534c_4d44); // "OMNISLMD"
family_slot!(
    OmnismcSlidingModeF32,
    SlidingMode<f32>,
    0x4f4d_4e49_534c_3332
); // "OMNISL32"

fn v3<T: Scalar>(a: &[f64; 3]) -> Vector3<T> {
    Vector3::new(lit(a[0]), lit(a[1]), lit(a[2]))
}

/// An unknown tag, named (`surface.kind`, ...).
fn unknown(field: &'static str, kind: u32) -> Error {
    Error::InvalidParameter {
        field,
        value: f64::from(kind),
        expected: Expected::Within("one of the kind constants of omnismc.h"),
    }
}

fn switching<T: Scalar>(r: &OmnismcSlidingModeReaching) -> Result<Switching<T>, Error> {
    match r.switching {
        OMNISMC_SWITCHING_SIGN => Ok(Switching::Sign),
        OMNISMC_SWITCHING_SATURATION => Ok(Switching::Saturation(lit(r.width))),
        OMNISMC_SWITCHING_TANH => Ok(Switching::Tanh(lit(r.width))),
        other => Err(unknown("reaching.switching", other)),
    }
}

/// The core's settings of the C ones (rounded to `T`), or the unknown tag named.
pub(crate) fn settings<T: Scalar>(
    c: &OmnismcSlidingModeSettings,
) -> Result<SlidingModeSettings<T>, Error> {
    let (s, r, e) = (&c.surface, &c.reaching, &c.estimator);
    let surface = match s.kind {
        OMNISMC_SURFACE_LINEAR => Surface::Linear {
            lambda: v3(&s.lambda),
        },
        OMNISMC_SURFACE_INTEGRAL => Surface::Integral {
            lambda: v3(&s.lambda),
            k_i: v3(&s.k_i),
            integral_bound: v3(&s.integral_bound),
        },
        OMNISMC_SURFACE_TERMINAL => Surface::Terminal {
            beta: v3(&s.beta),
            power: lit(s.power),
            region: lit(s.region),
        },
        OMNISMC_SURFACE_NONSINGULAR_TERMINAL => Surface::NonsingularTerminal {
            beta: v3(&s.beta),
            power: lit(s.power),
        },
        OMNISMC_SURFACE_FAST_TERMINAL => Surface::FastTerminal {
            alpha: v3(&s.alpha),
            beta: v3(&s.beta),
            power: lit(s.power),
            region: lit(s.region),
        },
        other => return Err(unknown("surface.kind", other)),
    };
    let reaching = match r.kind {
        OMNISMC_REACHING_CONSTANT => Reaching::Constant {
            eta: v3(&r.eta),
            switching: switching(r)?,
        },
        OMNISMC_REACHING_EXPONENTIAL => Reaching::Exponential {
            eta: v3(&r.eta),
            k: v3(&r.k),
            switching: switching(r)?,
        },
        OMNISMC_REACHING_POWER_RATE => Reaching::PowerRate {
            k: v3(&r.k),
            alpha: lit(r.alpha),
        },
        OMNISMC_REACHING_SUPER_TWISTING => Reaching::SuperTwisting {
            k1: v3(&r.k1),
            k2: v3(&r.k2),
            integrator_bound: v3(&r.integrator_bound),
        },
        other => return Err(unknown("reaching.kind", other)),
    };
    let estimator = match e.kind {
        OMNISMC_ESTIMATOR_NONE => Estimator::None,
        OMNISMC_ESTIMATOR_NOMINAL => Estimator::Nominal,
        OMNISMC_ESTIMATOR_ESO => Estimator::Eso {
            bandwidth: v3(&e.bandwidth),
        },
        OMNISMC_ESTIMATOR_ADAPTIVE_GAIN => Estimator::AdaptiveGain {
            gamma: v3(&e.gamma),
            decay: v3(&e.decay),
            band: lit(e.band),
            eta_min: v3(&e.eta_min),
            eta_max: v3(&e.eta_max),
        },
        other => return Err(unknown("estimator.kind", other)),
    };
    Ok(SlidingModeSettings {
        surface,
        reaching,
        estimator,
        input_limit: optional(c.input_limit),
    })
}

/// The C settings of the core's (the fields of the other kinds zero).
pub(crate) fn settings_of(s: &SlidingModeSettings<f64>) -> OmnismcSlidingModeSettings {
    let a = |v: &Vector3<f64>| -> [f64; 3] { (*v).into() };
    let mut c = OmnismcSlidingModeSettings {
        input_limit: s.input_limit.unwrap_or(0.0),
        ..Default::default()
    };
    let cs = &mut c.surface;
    match s.surface {
        Surface::Linear { lambda } => cs.lambda = a(&lambda),
        Surface::Integral {
            lambda,
            k_i,
            integral_bound,
        } => {
            cs.kind = OMNISMC_SURFACE_INTEGRAL;
            (cs.lambda, cs.k_i, cs.integral_bound) = (a(&lambda), a(&k_i), a(&integral_bound));
        }
        Surface::Terminal {
            beta,
            power,
            region,
        } => {
            cs.kind = OMNISMC_SURFACE_TERMINAL;
            (cs.beta, cs.power, cs.region) = (a(&beta), power, region);
        }
        Surface::NonsingularTerminal { beta, power } => {
            cs.kind = OMNISMC_SURFACE_NONSINGULAR_TERMINAL;
            (cs.beta, cs.power) = (a(&beta), power);
        }
        Surface::FastTerminal {
            alpha,
            beta,
            power,
            region,
        } => {
            cs.kind = OMNISMC_SURFACE_FAST_TERMINAL;
            (cs.alpha, cs.beta, cs.power, cs.region) = (a(&alpha), a(&beta), power, region);
        }
    }
    let cr = &mut c.reaching;
    let sw = |cr: &mut OmnismcSlidingModeReaching, s: &Switching<f64>| {
        (cr.switching, cr.width) = match *s {
            Switching::Sign => (OMNISMC_SWITCHING_SIGN, 0.0),
            Switching::Saturation(w) => (OMNISMC_SWITCHING_SATURATION, w),
            Switching::Tanh(w) => (OMNISMC_SWITCHING_TANH, w),
        };
    };
    match s.reaching {
        Reaching::Constant { eta, switching } => {
            cr.eta = a(&eta);
            sw(cr, &switching);
        }
        Reaching::Exponential { eta, k, switching } => {
            cr.kind = OMNISMC_REACHING_EXPONENTIAL;
            (cr.eta, cr.k) = (a(&eta), a(&k));
            sw(cr, &switching);
        }
        Reaching::PowerRate { k, alpha } => {
            cr.kind = OMNISMC_REACHING_POWER_RATE;
            (cr.k, cr.alpha) = (a(&k), alpha);
        }
        Reaching::SuperTwisting {
            k1,
            k2,
            integrator_bound,
        } => {
            cr.kind = OMNISMC_REACHING_SUPER_TWISTING;
            (cr.k1, cr.k2, cr.integrator_bound) = (a(&k1), a(&k2), a(&integrator_bound));
        }
    }
    let ce = &mut c.estimator;
    match s.estimator {
        Estimator::None => ce.kind = OMNISMC_ESTIMATOR_NONE,
        Estimator::Nominal => ce.kind = OMNISMC_ESTIMATOR_NOMINAL,
        Estimator::Eso { bandwidth } => {
            ce.kind = OMNISMC_ESTIMATOR_ESO;
            ce.bandwidth = a(&bandwidth);
        }
        Estimator::AdaptiveGain {
            gamma,
            decay,
            band,
            eta_min,
            eta_max,
        } => {
            ce.kind = OMNISMC_ESTIMATOR_ADAPTIVE_GAIN;
            (ce.gamma, ce.decay, ce.band) = (a(&gamma), a(&decay), band);
            (ce.eta_min, ce.eta_max) = (a(&eta_min), a(&eta_max));
        }
    }
    c
}
