//! The controllers over `extern "C"`: init, update, reset and the adaptation state, in `double`
//! and in `float`. Each entry point is a thin call of one generic function.

use omnismc::{AsmcRbf, Controller, Error, Expected, ModelCompensation, Scalar, Smc, State};

use crate::convert::{
    asmc_rbf_settings, each_setting, fits_float, optional, refused, robot, sliding_surface, CScalar,
};
use crate::ranges;
use crate::storage::{read, read_array, write, write_array, Slot};
use crate::types::*;

/// Builds an ASMC-RBF in `slot`.
///
/// # Safety
/// Every pointer is NULL or valid (`error` may be NULL).
unsafe fn asmc_rbf_init<T: Scalar, S: Slot<Value = AsmcRbf<T>>>(
    slot: *mut S,
    model: *const OmnismcRobotParams,
    surface: *const OmnismcSurface,
    settings: *const OmnismcAsmcRbfSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let (Some(c), Some(model), Some(s), Some(a)) = (
        unsafe { write(slot) },
        unsafe { read(model) },
        unsafe { read(surface) },
        unsafe { read(settings) },
    ) else {
        return OmnismcStatus::NullPointer;
    };
    // A `float` controller's settings must be floats: named with their double values.
    let floats = || match core::mem::size_of::<T>() {
        4 => each_setting(model, s, Some(a), fits_float),
        _ => Ok(()),
    };
    let built = floats()
        .and_then(|()| ranges::controller(model, s, Some(a)))
        .and_then(|()| robot(model))
        .and_then(|m| AsmcRbf::new(m, sliding_surface(s)?, asmc_rbf_settings(a)));
    match built {
        Ok(built) => {
            c.put(built);
            OmnismcStatus::Ok
        }
        // SAFETY: the caller's contract.
        Err(e) => refused(e, unsafe { write(error) }),
    }
}

/// Builds an SMC in `slot`.
///
/// # Safety
/// Every pointer is NULL or valid (`error` may be NULL).
unsafe fn smc_init<T: Scalar, S: Slot<Value = Smc<T>>>(
    slot: *mut S,
    model: *const OmnismcRobotParams,
    surface: *const OmnismcSurface,
    compensation: u32,
    input_limit: f64,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let (Some(slot), Some(model), Some(s)) =
        (unsafe { write(slot) }, unsafe { read(model) }, unsafe {
            read(surface)
        })
    else {
        return OmnismcStatus::NullPointer;
    };
    let compensation = match compensation {
        OMNISMC_COMPENSATION_NOMINAL => Ok(ModelCompensation::Nominal),
        OMNISMC_COMPENSATION_NONE => Ok(ModelCompensation::None),
        other => Err(Error::InvalidParameter {
            field: "compensation",
            value: f64::from(other),
            expected: Expected::Finite,
        }),
    };
    let floats = || match core::mem::size_of::<T>() {
        4 => each_setting(model, s, None, fits_float)
            .and_then(|()| fits_float("input_limit", input_limit)),
        _ => Ok(()),
    };
    let built = compensation.and_then(|c| {
        floats()?;
        ranges::controller(model, s, None)?;
        ranges::not_subnormal("input_limit", input_limit)?;
        let controller = Smc::new(robot(model)?, sliding_surface(s)?, c)?;
        match optional(input_limit) {
            Some(limit) => controller.with_input_limit(limit),
            None => Ok(controller),
        }
    });
    match built {
        Ok(c) => {
            slot.put(c);
            OmnismcStatus::Ok
        }
        // SAFETY: the caller's contract.
        Err(e) => refused(e, unsafe { write(error) }),
    }
}

/// One control sample of the controller in `slot`.
///
/// # Safety
/// `slot` and `out` are NULL or valid and not aliased; `state` NULL or 6 numbers; `r` NULL or
/// valid.
pub(crate) unsafe fn update<T: CScalar, S: Slot>(
    slot: *mut S,
    state: *const T,
    r: *const T::Reference,
    period: T,
    out: *mut T::Diagnostics,
) -> OmnismcStatus
where
    S::Value: Controller<T>,
{
    // SAFETY: the caller's contract.
    let (Some(slot), Some(x), Some(r), Some(out)) = (
        unsafe { write(slot) },
        unsafe { read_array::<T, 6>(state) },
        unsafe { read(r) },
        unsafe { write(out) },
    ) else {
        return OmnismcStatus::NullPointer;
    };
    let Some(c) = slot.get() else {
        return OmnismcStatus::NotInitialised;
    };
    let d = c.sample(T::zero(), &State::from(x), &T::reference(r), period);
    *out = T::diagnostics_of(&d);
    // A period that is not a finite number > 0 is the caller's mistake, not a sensor's: the
    // sample is refused (the last output held, in `out`) and said so.
    if !(period.is_finite() && period > T::zero()) {
        return OmnismcStatus::InvalidParameter;
    }
    T::status(out)
}

/// The controller in `slot` back to its state at construction.
///
/// # Safety
/// `slot` is NULL or valid.
pub(crate) unsafe fn reset<T: Scalar, S: Slot>(slot: *mut S) -> OmnismcStatus
where
    S::Value: Controller<T>,
{
    // SAFETY: the caller's contract.
    match unsafe { write(slot) }.map(|c| c.get().map(|c| c.reset())) {
        None => OmnismcStatus::NullPointer,
        Some(None) => OmnismcStatus::NotInitialised,
        Some(Some(())) => OmnismcStatus::Ok,
    }
}

/// The 15 output weights of the ASMC-RBF in `slot`, into `out`.
///
/// # Safety
/// `slot` is NULL or valid; `out` NULL or 15 numbers.
unsafe fn weights<T: Scalar, S: Slot<Value = AsmcRbf<T>>>(
    slot: *const S,
    out: *mut T,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let Some(c) = (unsafe { read(slot) }) else {
        return OmnismcStatus::NullPointer;
    };
    let Some(c) = c.get_ref() else {
        return OmnismcStatus::NotInitialised;
    };
    let mut w = [T::zero(); 15];
    for (o, v) in w.iter_mut().zip(c.adaptation()) {
        *o = *v;
    }
    // SAFETY: the caller's contract.
    if unsafe { write_array(out, &w) } {
        OmnismcStatus::Ok
    } else {
        OmnismcStatus::NullPointer
    }
}

/// Builds the ASMC-RBF for the robot `model` (used for `B(φ)⁻¹`) in `controller`. Returns
/// `OMNISMC_STATUS_INVALID_PARAMETER` naming the field in `error` (when not NULL) for a
/// setting the core refuses, a subnormal one (nonzero below 2.2e-308 in magnitude), a Λ
/// outside [1e-3, 1e7] 1/s, or an η, a switching width (saturation, tanh) or an RBF width
/// outside [1e-9, 1e6].
///
/// # Safety
/// Every pointer is NULL or valid (`error` may be NULL).
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_init(
    controller: *mut OmnismcAsmcRbf,
    model: *const OmnismcRobotParams,
    surface: *const OmnismcSurface,
    settings: *const OmnismcAsmcRbfSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { asmc_rbf_init(controller, model, surface, settings, error) }
}

/// As `omnismc_asmc_rbf_init`, in `float` (the settings rounded to `float`).
///
/// # Safety
/// As `omnismc_asmc_rbf_init`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_f32_init(
    controller: *mut OmnismcAsmcRbfF32,
    model: *const OmnismcRobotParams,
    surface: *const OmnismcSurface,
    settings: *const OmnismcAsmcRbfSettings,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { asmc_rbf_init(controller, model, surface, settings, error) }
}

/// Builds a classical SMC for the robot `model` in `smc`: `compensation` is
/// `OMNISMC_COMPENSATION_NOMINAL` or `_NONE`, `input_limit` clips the output (> 0; 0: none).
/// Its settings are refused as `omnismc_asmc_rbf_init`'s.
///
/// # Safety
/// Every pointer is NULL or valid (`error` may be NULL).
#[no_mangle]
pub unsafe extern "C" fn omnismc_smc_init(
    smc: *mut OmnismcSmc,
    model: *const OmnismcRobotParams,
    surface: *const OmnismcSurface,
    compensation: u32,
    input_limit: f64,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { smc_init(smc, model, surface, compensation, input_limit, error) }
}

/// As `omnismc_smc_init`, in `float`.
///
/// # Safety
/// As `omnismc_smc_init`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_smc_f32_init(
    smc: *mut OmnismcSmcF32,
    model: *const OmnismcRobotParams,
    surface: *const OmnismcSurface,
    compensation: u32,
    input_limit: f64,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { smc_init(smc, model, surface, compensation, input_limit, error) }
}

/// One sample of the ASMC-RBF: measured `state` (6 doubles `[x, y, φ, ẋ, ẏ, φ̇]`), reference
/// sample, sample period `period` s; the output and its signals into `out`. Returns
/// `OMNISMC_STATUS_OK`; `OMNISMC_STATUS_HELD_LAST` for a refused sample (a measurement or
/// reference that is not finite, or one whose computed output, sliding variable or weights are
/// not: the last output is held and the weights kept); `OMNISMC_STATUS_INVALID_PARAMETER` for a
/// `period` that is not a finite number > 0 (the last output is held too).
///
/// # Safety
/// `controller` and `out` are NULL or valid and not aliased; `state` NULL or 6 doubles;
/// `reference` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_update(
    controller: *mut OmnismcAsmcRbf,
    state: *const f64,
    reference: *const OmnismcReference,
    period: f64,
    out: *mut OmnismcDiagnostics,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { update(controller, state, reference, period, out) }
}

/// As `omnismc_asmc_rbf_update`, in `float` (`state`: 6 floats).
///
/// # Safety
/// As `omnismc_asmc_rbf_update`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_f32_update(
    controller: *mut OmnismcAsmcRbfF32,
    state: *const f32,
    reference: *const OmnismcReferenceF32,
    period: f32,
    out: *mut OmnismcDiagnosticsF32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { update(controller, state, reference, period, out) }
}

/// One sample of the SMC (as `omnismc_asmc_rbf_update`).
///
/// # Safety
/// As `omnismc_asmc_rbf_update`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_smc_update(
    smc: *mut OmnismcSmc,
    state: *const f64,
    reference: *const OmnismcReference,
    period: f64,
    out: *mut OmnismcDiagnostics,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { update(smc, state, reference, period, out) }
}

/// One sample of the SMC in `float` (as `omnismc_asmc_rbf_f32_update`).
///
/// # Safety
/// As `omnismc_asmc_rbf_update`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_smc_f32_update(
    smc: *mut OmnismcSmcF32,
    state: *const f32,
    reference: *const OmnismcReferenceF32,
    period: f32,
    out: *mut OmnismcDiagnosticsF32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { update(smc, state, reference, period, out) }
}

/// Back to the state at construction (weights and held output cleared).
///
/// # Safety
/// `controller` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_reset(controller: *mut OmnismcAsmcRbf) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { reset::<f64, _>(controller) }
}

/// As `omnismc_asmc_rbf_reset`, in `float`.
///
/// # Safety
/// `controller` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_f32_reset(
    controller: *mut OmnismcAsmcRbfF32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { reset::<f32, _>(controller) }
}

/// Back to the state at construction (held output cleared).
///
/// # Safety
/// `smc` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_smc_reset(smc: *mut OmnismcSmc) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { reset::<f64, _>(smc) }
}

/// As `omnismc_smc_reset`, in `float`.
///
/// # Safety
/// `smc` is NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn omnismc_smc_f32_reset(smc: *mut OmnismcSmcF32) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { reset::<f32, _>(smc) }
}

/// The ASMC-RBF's output weights `[W, V, Z]` (5 each) after its latest sample, into `out`
/// (15 doubles).
///
/// # Safety
/// `controller` is NULL or valid; `out` NULL or 15 doubles.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_weights(
    controller: *const OmnismcAsmcRbf,
    out: *mut f64,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { weights(controller, out) }
}

/// As `omnismc_asmc_rbf_weights`, in `float` (15 floats).
///
/// # Safety
/// `controller` is NULL or valid; `out` NULL or 15 floats.
#[no_mangle]
pub unsafe extern "C" fn omnismc_asmc_rbf_f32_weights(
    controller: *const OmnismcAsmcRbfF32,
    out: *mut f32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { weights(controller, out) }
}
