//! The C-visible types: status codes, settings structs, samples and the fixed-size storage.

use core::mem::{align_of, size_of};

use omnismc::{AsmcRbf, EncoderObserver, Plant, Smc};

/// What a call did.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OmnismcStatus {
    /// Done.
    Ok = 0,
    /// A required pointer was NULL.
    NullPointer = 1,
    /// A setting is out of range (see `OmnismcParameterError`).
    InvalidParameter = 2,
    /// The storage was not initialised by the matching `init`.
    NotInitialised = 3,
    /// `update` refused the sample and held its last output (zero before any good sample);
    /// the controller's state (its weights) is as it was. Refused: a measurement or reference
    /// that is not finite, or a finite one whose output, errors, sliding variable or new
    /// weights are not (a glitch such as a velocity of 1e200). The output is still written,
    /// and never NaN or infinite. A finite glitch within the plausible ranges (a pose up to
    /// ±1e6, a step that keeps the weights within ±1e6) is computed with, as any sample: the
    /// paper's ASMC-RBF settings bound nothing, and one position of 9.9e5 m moves their weights
    /// to ~360 and leaves the tracking 0.05 m off for good (measured). Firmware that can see
    /// such glitches uses the normalised settings (`omnismc_asmc_rbf_settings_normalized`:
    /// `weight_bound` ±100 with σ-modification), which recover from them.
    HeldLast = 4,
}

/// The field a refused setting names, NUL-terminated, and its value.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcParameterError {
    /// The field, e.g. `"learning_rate[0]"`.
    pub field: [core::ffi::c_char; 48],
    /// Its value.
    pub value: f64,
}

/// Robot parameters, SI units (Table 1 of the paper: `omnismc_robot_params_table1`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcRobotParams {
    /// Mass M, kg (> 0).
    pub mass: f64,
    /// Body moment of inertia I_v, kg·m² (> 0).
    pub body_inertia: f64,
    /// Centre-to-wheel distance L, m (> 0).
    pub wheel_distance: f64,
    /// Driving gain k, N·m per input unit (> 0).
    pub drive_gain: f64,
    /// Viscous friction per wheel c, N·m·s/rad (≥ 0).
    pub wheel_friction: f64,
    /// Wheel moment of inertia I_w, kg·m² (≥ 0).
    pub wheel_inertia: f64,
    /// Wheel radius r, m (> 0).
    pub wheel_radius: f64,
}

/// `sgn(S)` switching (the paper).
pub const OMNISMC_SWITCHING_SIGN: u32 = 0;
/// `sat(S / width)` switching.
pub const OMNISMC_SWITCHING_SATURATION: u32 = 1;
/// `tanh(S / width)` switching.
pub const OMNISMC_SWITCHING_TANH: u32 = 2;

/// The sliding surface `S = ė + Λe` and reaching law `η ⊙ sw(S)` (Table 2:
/// `omnismc_surface_paper`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcSurface {
    /// Λ, 1/s (each in [1e-3, 1e7]: time constants from 1000 s to 0.1 µs).
    pub lambda: [f64; 3],
    /// η, m/s², m/s², rad/s² (each in [1e-9, 1e6]).
    pub eta: [f64; 3],
    /// `OMNISMC_SWITCHING_SIGN`, `_SATURATION` or `_TANH`.
    pub switching: u32,
    /// The boundary layer of saturation or tanh switching, m/s (in [1e-9, 1e6]; unused for
    /// sign).
    pub width: f64,
}

/// SMC compensating the nominal model `Â = A` of its model parameters.
pub const OMNISMC_COMPENSATION_NOMINAL: u32 = 0;
/// SMC with `Â = 0`.
pub const OMNISMC_COMPENSATION_NONE: u32 = 1;

/// Network and adaptation settings of the ASMC-RBF (Table 3:
/// `omnismc_asmc_rbf_settings_paper`). Arrays are `[net][...]` for the nets `W, V, Z` (x, y, φ).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcAsmcRbfSettings {
    /// Learning rates μ of `W, V, Z` (≥ 0).
    pub learning_rate: [f64; 3],
    /// Momentum factor α (≥ 0).
    pub momentum: f64,
    /// Neuron centres, `centers[j][i]` = input `i` of neuron `j` (scaled input units).
    pub centers: [[f64; 5]; 5],
    /// Neuron widths `b_j` (each in [1e-9, 1e6], scaled input units).
    pub widths: [f64; 5],
    /// Initial weights, `initial_weights[net][j]`.
    pub initial_weights: [[f64; 5]; 3],
    /// Input scales, `input_scale[net][i]` divides input `i` of that net (> 0).
    pub input_scale: [[f64; 5]; 3],
    /// σ-modification, 1/s (≥ 0).
    pub leakage: f64,
    /// Projection of every weight onto `[−bound, bound]` (> 0; 0: none).
    pub weight_bound: f64,
    /// Adaptation band `s₀`, m/s (> 0; 0: none).
    pub adaptation_band: f64,
    /// e-modification σₑ, 1/m (≥ 0).
    pub e_modification: f64,
    /// Physical range of the estimates κ (> 0; 0: none).
    pub estimate_range: f64,
    /// Anti-windup: the actuators' input limit (> 0; 0: none); the output is clipped to it.
    pub input_limit: f64,
}

/// One reference sample `β_d, β̇_d, β̈_d` for `[x, y, φ]` (m, m, rad and their rates).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct OmnismcReference {
    /// `[x_d, y_d, φ_d]`.
    pub position: [f64; 3],
    /// Its rate.
    pub velocity: [f64; 3],
    /// Its second derivative.
    pub acceleration: [f64; 3],
}

/// The paper's reference (31), generalised: a circle of `radius` m, `frequency` laps per
/// second, heading turning at `yaw_rate` rad/s (`omnismc_circle_paper`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcCircle {
    /// m (> 0).
    pub radius: f64,
    /// Hz (≥ 0).
    pub frequency: f64,
    /// rad/s.
    pub yaw_rate: f64,
}

/// What a controller computed at one sample.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcDiagnostics {
    /// Wheel inputs to hold until the next sample.
    pub u: [f64; 3],
    /// Tracking error `β − β_d` (heading modulo 2π), m, m, rad.
    pub error: [f64; 3],
    /// Its rate.
    pub error_rate: [f64; 3],
    /// Sliding variable `S`.
    pub sliding: [f64; 3],
    /// The model estimate `[f1, f2, f3]`.
    pub estimate: [f64; 3],
    /// `OMNISMC_STATUS_OK` or `OMNISMC_STATUS_HELD_LAST`.
    pub status: OmnismcStatus,
}

/// One reference sample in `float` (see `OmnismcReference`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct OmnismcReferenceF32 {
    /// `[x_d, y_d, φ_d]`.
    pub position: [f32; 3],
    /// Its rate.
    pub velocity: [f32; 3],
    /// Its second derivative.
    pub acceleration: [f32; 3],
}

/// What a `float` controller computed at one sample (see `OmnismcDiagnostics`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct OmnismcDiagnosticsF32 {
    /// Wheel inputs to hold until the next sample.
    pub u: [f32; 3],
    /// Tracking error `β − β_d` (heading modulo 2π), m, m, rad.
    pub error: [f32; 3],
    /// Its rate.
    pub error_rate: [f32; 3],
    /// Sliding variable `S`.
    pub sliding: [f32; 3],
    /// The model estimate `[f1, f2, f3]`.
    pub estimate: [f32; 3],
    /// `OMNISMC_STATUS_OK` or `OMNISMC_STATUS_HELD_LAST`.
    pub status: OmnismcStatus,
}

/// 64-bit words of an `OmnismcAsmcRbf` (room to grow without changing the ABI).
pub const OMNISMC_ASMC_RBF_WORDS: usize = 256;
/// 64-bit words of an `OmnismcSmc`.
pub const OMNISMC_SMC_WORDS: usize = 80;
/// 64-bit words of an `OmnismcPlant`.
pub const OMNISMC_PLANT_WORDS: usize = 40;

/// 64-bit words of an `OmnismcEncoderObserver`.
pub const OMNISMC_ENCODER_OBSERVER_WORDS: usize = 32;

/// 64-bit words of an `OmnismcAsmcRbfF32`.
pub const OMNISMC_ASMC_RBF_F32_WORDS: usize = 128;
/// 64-bit words of an `OmnismcSmcF32`.
pub const OMNISMC_SMC_F32_WORDS: usize = 40;

/// Storage for an ASMC-RBF controller (f64), initialised by `omnismc_asmc_rbf_init`.
#[repr(C)]
pub struct OmnismcAsmcRbf {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_ASMC_RBF_WORDS],
}

/// Storage for a classical SMC (f64), initialised by `omnismc_smc_init`.
#[repr(C)]
pub struct OmnismcSmc {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_SMC_WORDS],
}

/// Storage for the plant (f64), initialised by `omnismc_plant_init`.
#[repr(C)]
pub struct OmnismcPlant {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_PLANT_WORDS],
}

/// Storage for the wheel-speed observer of three encoders (f64), initialised by
/// `omnismc_encoder_observer_init`.
#[repr(C)]
pub struct OmnismcEncoderObserver {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_ENCODER_OBSERVER_WORDS],
}

/// Storage for an ASMC-RBF controller in `float` (firmware), initialised by
/// `omnismc_asmc_rbf_f32_init`.
#[repr(C)]
pub struct OmnismcAsmcRbfF32 {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_ASMC_RBF_F32_WORDS],
}

/// Storage for a classical SMC in `float` (firmware), initialised by `omnismc_smc_f32_init`.
#[repr(C)]
pub struct OmnismcSmcF32 {
    pub(crate) tag: u64,
    pub(crate) storage: [u64; OMNISMC_SMC_F32_WORDS],
}

// The Rust values fit their storage, whose alignment (8) is enough for them.
const _: () = assert!(size_of::<AsmcRbf<f64>>() <= 8 * OMNISMC_ASMC_RBF_WORDS);
const _: () = assert!(size_of::<Smc<f64>>() <= 8 * OMNISMC_SMC_WORDS);
const _: () = assert!(size_of::<Plant<f64>>() <= 8 * OMNISMC_PLANT_WORDS);
const _: () = assert!(align_of::<AsmcRbf<f64>>() <= 8);
const _: () = assert!(align_of::<Smc<f64>>() <= 8);
const _: () = assert!(align_of::<Plant<f64>>() <= 8);
const _: () = assert!(size_of::<EncoderObserver<f64>>() <= 8 * OMNISMC_ENCODER_OBSERVER_WORDS);
const _: () = assert!(align_of::<EncoderObserver<f64>>() <= 8);
const _: () = assert!(size_of::<AsmcRbf<f32>>() <= 8 * OMNISMC_ASMC_RBF_F32_WORDS);
const _: () = assert!(size_of::<Smc<f32>>() <= 8 * OMNISMC_SMC_F32_WORDS);
const _: () = assert!(align_of::<AsmcRbf<f32>>() <= 8);
const _: () = assert!(align_of::<Smc<f32>>() <= 8);
