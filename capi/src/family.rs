//! The sliding-mode family over `extern "C"`: a preset's settings, init (validated, the field
//! named in C's layout), update, reset and the internal state, in `double` and in `float`.

use omnismc::{to_f64, Controller, Error, Expected, Scalar, SlidingMode, SlidingModeSettings};

use crate::convert::{fits_float, robot, CScalar};
use crate::family_types::{self as types, *};
use crate::ranges::{self, Range};
use crate::storage::{read, write, write_array, Slot};
use crate::types::*;

/// `["f[0]", "f[1]", "f[2]"]`.
macro_rules! c3 {
    ($f:literal) => {
        [concat!($f, "[0]"), concat!($f, "[1]"), concat!($f, "[2]")]
    };
}

/// The plausible range a setting is checked against, on top of the core's rules.
#[derive(Clone, Copy)]
enum Rule {
    /// A rate, 1/s or rad/s: `ranges::POLE`.
    Rate,
    /// A gain, bound or width: `ranges::GAIN_OR_WIDTH`.
    Gain,
    /// 0 or a gain.
    GainOrZero,
    /// An exponent or the input limit: the core's rules only.
    Core,
}

/// A setting's check: its C name, its value, its rule.
type Check<'a> = &'a mut dyn FnMut(&'static str, f64, Rule) -> Result<(), Error>;

fn three(f: Check, names: [&'static str; 3], v: &[f64; 3], rule: Rule) -> Result<(), Error> {
    names.iter().zip(v).try_for_each(|(n, v)| f(n, *v, rule))
}

/// Every setting of the surface's kind, checked by `f` (an unknown kind is named).
fn surface_fields(s: &OmnismcSlidingModeSurface, f: Check) -> Result<(), Error> {
    match s.kind {
        OMNISMC_SURFACE_LINEAR => three(f, c3!("surface.lambda"), &s.lambda, Rule::Rate),
        OMNISMC_SURFACE_INTEGRAL => {
            three(f, c3!("surface.lambda"), &s.lambda, Rule::Rate)?;
            three(f, c3!("surface.k_i"), &s.k_i, Rule::Gain)?;
            three(
                f,
                c3!("surface.integral_bound"),
                &s.integral_bound,
                Rule::Gain,
            )
        }
        OMNISMC_SURFACE_TERMINAL | OMNISMC_SURFACE_FAST_TERMINAL => {
            if s.kind == OMNISMC_SURFACE_FAST_TERMINAL {
                three(f, c3!("surface.alpha"), &s.alpha, Rule::Rate)?;
            }
            three(f, c3!("surface.beta"), &s.beta, Rule::Gain)?;
            f("surface.power", s.power, Rule::Core)?;
            f("surface.region", s.region, Rule::Gain)
        }
        OMNISMC_SURFACE_NONSINGULAR_TERMINAL => {
            three(f, c3!("surface.beta"), &s.beta, Rule::Gain)?;
            f("surface.power", s.power, Rule::Core)
        }
        other => Err(unknown("surface.kind", other)),
    }
}

/// Every setting of the reaching law's kind, checked by `f`.
fn reaching_fields(r: &OmnismcSlidingModeReaching, f: Check) -> Result<(), Error> {
    let switching = |f: Check| match r.switching {
        OMNISMC_SWITCHING_SIGN => Ok(()),
        OMNISMC_SWITCHING_SATURATION | OMNISMC_SWITCHING_TANH => {
            f("reaching.width", r.width, Rule::Gain)
        }
        other => Err(unknown("reaching.switching", other)),
    };
    match r.kind {
        OMNISMC_REACHING_CONSTANT => {
            three(f, c3!("reaching.eta"), &r.eta, Rule::Gain)?;
            switching(f)
        }
        OMNISMC_REACHING_EXPONENTIAL => {
            three(f, c3!("reaching.eta"), &r.eta, Rule::Gain)?;
            three(f, c3!("reaching.k"), &r.k, Rule::Rate)?;
            switching(f)
        }
        OMNISMC_REACHING_POWER_RATE => {
            three(f, c3!("reaching.k"), &r.k, Rule::Gain)?;
            f("reaching.alpha", r.alpha, Rule::Core)
        }
        OMNISMC_REACHING_SUPER_TWISTING => {
            three(f, c3!("reaching.k1"), &r.k1, Rule::Gain)?;
            three(f, c3!("reaching.k2"), &r.k2, Rule::Gain)?;
            let b = &r.integrator_bound;
            three(f, c3!("reaching.integrator_bound"), b, Rule::Gain)
        }
        other => Err(unknown("reaching.kind", other)),
    }
}

/// Every setting of the estimator's kind, checked by `f`.
fn estimator_fields(e: &OmnismcSlidingModeEstimator, f: Check) -> Result<(), Error> {
    match e.kind {
        OMNISMC_ESTIMATOR_NONE | OMNISMC_ESTIMATOR_NOMINAL => Ok(()),
        OMNISMC_ESTIMATOR_ESO => three(f, c3!("estimator.bandwidth"), &e.bandwidth, Rule::Rate),
        OMNISMC_ESTIMATOR_ADAPTIVE_GAIN => {
            three(f, c3!("estimator.gamma"), &e.gamma, Rule::Gain)?;
            three(f, c3!("estimator.decay"), &e.decay, Rule::GainOrZero)?;
            f("estimator.band", e.band, Rule::Gain)?;
            three(f, c3!("estimator.eta_min"), &e.eta_min, Rule::Gain)?;
            three(f, c3!("estimator.eta_max"), &e.eta_max, Rule::Gain)
        }
        other => Err(unknown("estimator.kind", other)),
    }
}

/// Every setting the kinds use, checked by `f` in C's order (an unknown kind is named).
fn each_field(c: &OmnismcSlidingModeSettings, f: Check) -> Result<(), Error> {
    surface_fields(&c.surface, f)?;
    reaching_fields(&c.reaching, f)?;
    estimator_fields(&c.estimator, f)?;
    f("input_limit", c.input_limit, Rule::Core)
}

fn unknown(field: &'static str, kind: u32) -> Error {
    Error::InvalidParameter {
        field,
        value: f64::from(kind),
        expected: Expected::Within("one of the kind constants of omnismc.h"),
    }
}

/// The kit's checks of one setting: not subnormal, within its rule's range, and (for a `float`
/// controller) a `float`.
fn check_field<T: Scalar>(name: &'static str, v: f64, rule: Rule) -> Result<(), Error> {
    ranges::not_subnormal(name, v)?;
    if core::mem::size_of::<T>() == 4 {
        fits_float(name, v)?;
    }
    let range: Option<&Range> = match rule {
        Rule::Rate => Some(&ranges::POLE),
        Rule::Gain => Some(&ranges::GAIN_OR_WIDTH),
        Rule::GainOrZero if v != 0.0 => Some(&ranges::GAIN_OR_WIDTH),
        Rule::GainOrZero | Rule::Core => None,
    };
    range.map_or(Ok(()), |r| r.check(name, v))
}

/// The core's field name in C's layout, in two pieces: the kind's segment dropped
/// (`surface.integral.k_i[0]` is C's `surface.k_i[0]`), a switching width named as the
/// struct's field, the adaptive gain's need of a switching law as `estimator.kind`.
fn c_layout(field: &str) -> (&str, &str) {
    if field.starts_with("switching.") {
        return ("reaching.width", "");
    }
    if field == "estimator.adaptive_gain" {
        return ("estimator.kind", "");
    }
    let mut parts = field.splitn(3, '.');
    match (parts.next(), parts.next(), parts.next()) {
        (Some(part), Some(_kind), Some(rest)) => (field.get(..=part.len()).unwrap_or(""), rest),
        _ => (field, ""),
    }
}

/// Reports `e` through the optional `error`, its field in C's layout.
fn refused_in_c(e: Error, error: Option<&mut OmnismcParameterError>) -> OmnismcStatus {
    let (Some(out), Error::InvalidParameter { field, value, .. }) = (error, e) else {
        return OmnismcStatus::InvalidParameter;
    };
    let (head, tail) = c_layout(field);
    out.field = [0; 48];
    // Field names are ASCII; the last byte stays NUL.
    for (o, b) in out
        .field
        .iter_mut()
        .take(47)
        .zip(head.bytes().chain(tail.bytes()))
    {
        *o = b as core::ffi::c_char;
    }
    out.value = value;
    OmnismcStatus::InvalidParameter
}

/// Builds a family controller in `slot`.
///
/// # Safety
/// Every pointer is NULL or valid (`error` may be NULL).
unsafe fn init<T: Scalar, S: Slot<Value = SlidingMode<T>>>(
    slot: *mut S,
    model: *const OmnismcRobotParams,
    settings: *const OmnismcSlidingModeSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let (Some(slot), Some(model), Some(c)) =
        (unsafe { write(slot) }, unsafe { read(model) }, unsafe {
            read(settings)
        })
    else {
        return OmnismcStatus::NullPointer;
    };
    let built = ranges::robot(model)
        .and_then(|()| each_field(c, &mut check_field::<T>))
        .and_then(|()| Ok((robot::<T>(model)?, types::settings::<T>(c)?)))
        .and_then(|(m, s)| SlidingMode::new(m, s));
    match built {
        Ok(built) => {
            slot.put(built);
            OmnismcStatus::Ok
        }
        // SAFETY: the caller's contract.
        Err(e) => refused_in_c(e, unsafe { write(error) }),
    }
}

/// The presets' names, NUL-terminated, in `SlidingModeSettings::presets`' order.
const PRESETS: [&core::ffi::CStr; 9] = [
    c"super_twisting",
    c"integral_smc",
    c"terminal_smc",
    c"nonsingular_terminal_smc",
    c"fast_terminal_smc",
    c"exponential_reaching_smc",
    c"power_rate_smc",
    c"eso_smc",
    c"adaptive_gain_smc",
];

/// The name of preset `index` (0 to 8), NUL-terminated and static; NULL beyond the last.
#[no_mangle]
pub extern "C" fn omnismc_sliding_mode_preset_name(index: usize) -> *const core::ffi::c_char {
    PRESETS.get(index).map_or(core::ptr::null(), |n| n.as_ptr())
}

/// The settings of the preset `name` (`"super_twisting"`, `"integral_smc"`, `"terminal_smc"`,
/// `"nonsingular_terminal_smc"`, `"fast_terminal_smc"`, `"exponential_reaching_smc"`,
/// `"power_rate_smc"`, `"eso_smc"`, `"adaptive_gain_smc"`: gains chosen for the paper's robot
/// and circle, documented in the crate's `controller::family` presets) into `out`. Returns
/// `OMNISMC_STATUS_INVALID_PARAMETER` (`out` untouched, `error` naming `name`) for another
/// name.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string; `out` is NULL or valid; `error` is NULL or
/// points to an `OmnismcParameterError`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_settings_preset(
    name: *const core::ffi::c_char,
    out: *mut OmnismcSlidingModeSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let Some(out) = (unsafe { write(out) }) else {
        return OmnismcStatus::NullPointer;
    };
    if name.is_null() {
        return OmnismcStatus::NullPointer;
    }
    // SAFETY: the caller's contract: a NUL-terminated string.
    let name = unsafe { core::ffi::CStr::from_ptr(name) };
    let found = PRESETS
        .iter()
        .zip(SlidingModeSettings::<f64>::presets())
        .find(|(n, _)| **n == name);
    match found {
        Some((_, (_, s))) => {
            *out = types::settings_of(&s);
            OmnismcStatus::Ok
        }
        None => refused_in_c(
            Error::InvalidParameter {
                field: "name",
                value: f64::NAN,
                expected: Expected::Within(
                    "the name of a preset (omnismc_sliding_mode_preset_name)",
                ),
            },
            // SAFETY: the caller's contract.
            unsafe { write(error) },
        ),
    }
}

/// One sample; a period outside [1e-7, 1e3] s, or one at which an ESO's bandwidth has
/// `ω₀·period ≥ 1` (`SlidingModeSettings::check_period`: its Euler step alternates in sign, and
/// diverges from 2), is refused as one that is not > 0 (the last output held,
/// `OMNISMC_STATUS_INVALID_PARAMETER`).
///
/// # Safety
/// As `controllers::update`.
unsafe fn update<T: CScalar, S: Slot<Value = SlidingMode<T>>>(
    slot: *mut S,
    state: *const T,
    r: *const T::Reference,
    period: T,
    out: *mut T::Diagnostics,
) -> OmnismcStatus {
    // SAFETY: the caller's contract; the reference ends before the update's.
    let observer_fits = unsafe { read(slot.cast_const()) }
        .and_then(|s| s.get_ref())
        .is_none_or(|c| c.settings().check_period(period).is_ok());
    let plausible = observer_fits && ranges::PERIOD.check("period", to_f64(period)).is_ok();
    let period = if plausible { period } else { T::zero() };
    // SAFETY: the caller's contract, passed on.
    unsafe { crate::controllers::update(slot, state, r, period, out) }
}

/// The internal state of the controller in `slot` into `out` (`OMNISMC_SLIDING_MODE_STATE_LEN`
/// numbers, zeros after the used ones), how many are used into `len` (when not NULL).
///
/// # Safety
/// `slot` is NULL or valid; `out` NULL or `OMNISMC_SLIDING_MODE_STATE_LEN` numbers; `len`
/// NULL or valid.
unsafe fn internal_state<T: Scalar, S: Slot<Value = SlidingMode<T>>>(
    slot: *const S,
    out: *mut T,
    len: *mut usize,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let Some(c) = (unsafe { read(slot) }) else {
        return OmnismcStatus::NullPointer;
    };
    let Some(c) = c.get_ref() else {
        return OmnismcStatus::NotInitialised;
    };
    let used = c.adaptation();
    let mut values = [T::zero(); OMNISMC_SLIDING_MODE_STATE_LEN];
    for (o, v) in values.iter_mut().zip(used) {
        *o = *v;
    }
    // SAFETY: the caller's contract.
    if !unsafe { write_array(out, &values) } {
        return OmnismcStatus::NullPointer;
    }
    // SAFETY: the caller's contract.
    if let Some(len) = unsafe { write(len) } {
        *len = used.len();
    }
    OmnismcStatus::Ok
}

/// Builds the family controller of `settings` for the robot `model` (its `B(φ)⁻¹`, and `A`
/// for the nominal, ESO and adaptive-gain estimators) in `controller`. Returns
/// `OMNISMC_STATUS_INVALID_PARAMETER` naming the field in C's layout in `error` (when not
/// NULL: e.g. `surface.k_i[1]`, `reaching.kind`) for an unknown kind, a setting the core
/// refuses (a gain not > 0, an exponent out of its interval, η_max < η_min, an adaptive gain
/// without a constant or exponential reaching law, gains whose products through `B⁻¹`
/// overflow), a subnormal one, or one outside the range its field's documentation gives.
/// Only the fields of the kinds chosen are read.
///
/// # Safety
/// Every pointer is NULL or valid (`error` may be NULL).
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_init(
    controller: *mut OmnismcSlidingMode,
    model: *const OmnismcRobotParams,
    settings: *const OmnismcSlidingModeSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { init(controller, model, settings, error) }
}

/// As `omnismc_sliding_mode_init`, in `float` (the settings rounded to `float`; one that is no
/// `float`, e.g. 1e39, is refused with its double value).
///
/// # Safety
/// As `omnismc_sliding_mode_init`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_f32_init(
    controller: *mut OmnismcSlidingModeF32,
    model: *const OmnismcRobotParams,
    settings: *const OmnismcSlidingModeSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { init(controller, model, settings, error) }
}

/// One sample of the family controller: measured `state` (6 doubles `[x, y, φ, ẋ, ẏ, φ̇]`),
/// reference sample, sample period `period` s; the output and its signals into `out`. Returns
/// `OMNISMC_STATUS_OK`; `OMNISMC_STATUS_HELD_LAST` for a refused sample (a measurement or
/// reference that is not finite or beyond ±1e6, or one whose output, errors, sliding variable
/// or new internal state are not finite: the last output is held, the state kept);
/// `OMNISMC_STATUS_INVALID_PARAMETER` for a `period` outside [1e-7, 1e3] s (NaN, 0, negative,
/// subnormal) or, with an ESO, one at which a bandwidth has `ω₀·period ≥ 1` (its Euler step
/// alternates in sign there, and diverges from 2): the last output is held too.
///
/// # Safety
/// `controller` and `out` are NULL or valid and not aliased; `state` NULL or 6 doubles;
/// `reference` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_update(
    controller: *mut OmnismcSlidingMode,
    state: *const f64,
    reference: *const OmnismcReference,
    period: f64,
    out: *mut OmnismcDiagnostics,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { update(controller, state, reference, period, out) }
}

/// As `omnismc_sliding_mode_update`, in `float` (`state`: 6 floats).
///
/// # Safety
/// As `omnismc_sliding_mode_update`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_f32_update(
    controller: *mut OmnismcSlidingModeF32,
    state: *const f32,
    reference: *const OmnismcReferenceF32,
    period: f32,
    out: *mut OmnismcDiagnosticsF32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { update(controller, state, reference, period, out) }
}

/// Back to the state at construction (integral, integrator, observer or adapted gain, and the
/// held output cleared).
///
/// # Safety
/// `controller` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_reset(
    controller: *mut OmnismcSlidingMode,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { crate::controllers::reset::<f64, _>(controller) }
}

/// As `omnismc_sliding_mode_reset`, in `float`.
///
/// # Safety
/// `controller` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_f32_reset(
    controller: *mut OmnismcSlidingModeF32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { crate::controllers::reset::<f32, _>(controller) }
}

/// The internal state after the latest sample into `out` (`OMNISMC_SLIDING_MODE_STATE_LEN`
/// doubles): those the composition keeps, in this order, then zeros: the integral `∫e`
/// (integral surface; m·s, m·s, rad·s), super-twisting's integrator `v` (units of `ṡ`), the
/// ESO's `z₁` (m/s, m/s, rad/s) and `z₂` (m/s², m/s², rad/s²) or the adapted gain η (units of
/// `ṡ`); how many it keeps into `len` (when not NULL: 0, 3 or 6).
///
/// # Safety
/// `controller` is NULL or valid; `out` NULL or `OMNISMC_SLIDING_MODE_STATE_LEN` doubles;
/// `len` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_state(
    controller: *const OmnismcSlidingMode,
    out: *mut f64,
    len: *mut usize,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { internal_state(controller, out, len) }
}

/// As `omnismc_sliding_mode_state`, in `float`.
///
/// # Safety
/// As `omnismc_sliding_mode_state` (`out`: floats).
#[no_mangle]
pub unsafe extern "C" fn omnismc_sliding_mode_f32_state(
    controller: *const OmnismcSlidingModeF32,
    out: *mut f32,
    len: *mut usize,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { internal_state(controller, out, len) }
}
