//! The firmware kit over `extern "C"`: wheel encoders read through the observer, the plant's
//! wheel kinematics and wrapped angles, so that a C loop sees the robot as the Rust
//! software-in-the-loop sensor does (`examples/c/firmware_sil.c` reproduces a scenario run at
//! the firmware operating point bit for bit with them).

use omnismc::nalgebra::Vector3;
use omnismc::{encoder_count, wrap_angle, EncoderObserver, State};

use crate::convert::refused;
use crate::ranges;
use crate::storage::{read, read_array, write, write_array, Slot};
use crate::types::*;

/// Builds the wheel-speed observer for three encoders of `counts_per_rev` counts per wheel
/// revolution (≥ 1), sampled every `period` s (in [1e-7, 1e3]: from a 10 MHz loop to one
/// sample per 1000 s), bandwidth `bandwidth` rad/s (in [1e-3, 1e7], the reciprocals; the
/// scenario's default is 1000), in `observer`. Returns `OMNISMC_STATUS_INVALID_PARAMETER`
/// naming the field in `error` (when not NULL: `encoder_resolution`, `control_period` or
/// `encoder_bandwidth`) otherwise; a period of 1e-300 s once gave OK, then NaN speeds.
///
/// # Safety
/// `observer` is NULL or valid; `error` is NULL or points to an `OmnismcParameterError`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_encoder_observer_init(
    observer: *mut OmnismcEncoderObserver,
    counts_per_rev: u32,
    period: f64,
    bandwidth: f64,
    error: *mut OmnismcParameterError,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let Some(slot) = (unsafe { write(observer) }) else {
        return OmnismcStatus::NullPointer;
    };
    // The core's rules first (its names for the fields), then the kit's ranges.
    let built = EncoderObserver::new(counts_per_rev, period, bandwidth).and_then(|o| {
        ranges::PERIOD.check("control_period", period)?;
        ranges::POLE.check("encoder_bandwidth", bandwidth)?;
        Ok(o)
    });
    match built {
        Ok(o) => {
            slot.put(o);
            OmnismcStatus::Ok
        }
        // SAFETY: the caller's contract.
        Err(e) => refused(e, unsafe { write(error) }),
    }
}

/// One sample of the three raw counters `counts` (3 `int32_t`, wrapping as hardware counters
/// do); the estimated wheel speeds, rad/s, into `out` (3 doubles). The first sample sets the
/// reference counts (speeds 0), the second starts the speeds at the counts' difference over one
/// period, as firmware does.
///
/// # Safety
/// `observer` is NULL or valid; `counts` NULL or 3 `int32_t`; `out` NULL or 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn omnismc_encoder_observer_update(
    observer: *mut OmnismcEncoderObserver,
    counts: *const i32,
    out: *mut f64,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let (Some(slot), Some(counts)) = (unsafe { write(observer) }, unsafe {
        read_array::<i32, 3>(counts)
    }) else {
        return OmnismcStatus::NullPointer;
    };
    let Some(o) = slot.get() else {
        return OmnismcStatus::NotInitialised;
    };
    if out.is_null() {
        return OmnismcStatus::NullPointer;
    }
    let w: [f64; 3] = o.update(counts).into();
    // SAFETY: the caller's contract.
    if unsafe { write_array(out, &w) } {
        OmnismcStatus::Ok
    } else {
        OmnismcStatus::NullPointer
    }
}

/// The counter of an encoder of `counts_per_rev` counts per revolution (≥ 1) at wheel angle
/// `angle` rad from its zero (`floor(angle / 2π · counts_per_rev)`, wrapped to 32 bits as the
/// hardware counter), into `out`. Returns `OMNISMC_STATUS_INVALID_PARAMETER` for an angle that
/// is not finite, one whose count is 2^53 or more in magnitude (beyond it a double no longer
/// holds the count exactly), or a resolution of 0.
///
/// # Safety
/// `out` is NULL or points to an `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn omnismc_encoder_count(
    angle: f64,
    counts_per_rev: u32,
    out: *mut i32,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let Some(out) = (unsafe { write(out) }) else {
        return OmnismcStatus::NullPointer;
    };
    // 2^53: the counts a double holds exactly (1e17 rad at 1024 counts gave -1, with OK).
    const EXACT: f64 = 9_007_199_254_740_992.0;
    let counts = angle / core::f64::consts::TAU * f64::from(counts_per_rev);
    if !angle.is_finite() || counts_per_rev == 0 || counts >= EXACT || counts <= -EXACT {
        return OmnismcStatus::InvalidParameter;
    }
    *out = encoder_count(angle, counts_per_rev);
    OmnismcStatus::Ok
}

/// The wheel angular speeds (rad/s, 3 doubles into `out`) of the state `x` (6 doubles) of the
/// plant in `plant`: `r w = J R(φ)ᵀ β̇`. Returns `OMNISMC_STATUS_INVALID_PARAMETER` (`out`
/// untouched) for a state that is not finite, or whose wheel speeds are not.
///
/// # Safety
/// `plant` is NULL or valid; `x` NULL or 6 doubles; `out` NULL or 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn omnismc_plant_wheel_speeds(
    plant: *const OmnismcPlant,
    x: *const f64,
    out: *mut f64,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let (Some(plant), Some(x)) = (unsafe { read(plant) }, unsafe { read_array::<f64, 6>(x) })
    else {
        return OmnismcStatus::NullPointer;
    };
    let Some(plant) = plant.get_ref() else {
        return OmnismcStatus::NotInitialised;
    };
    if !x.iter().all(|v| v.is_finite()) {
        return OmnismcStatus::InvalidParameter;
    }
    let w: [f64; 3] = plant.wheel_speeds(&State::from(x)).into();
    if !w.iter().all(|v| v.is_finite()) {
        return OmnismcStatus::InvalidParameter;
    }
    // SAFETY: the caller's contract.
    if unsafe { write_array(out, &w) } {
        OmnismcStatus::Ok
    } else {
        OmnismcStatus::NullPointer
    }
}

/// The world velocity `[ẋ, ẏ, φ̇]` (3 doubles into `out`) at heading `phi` rad that gives the
/// wheel speeds `w` (3 doubles, rad/s), by the geometry of the plant in `plant` (e.g. the
/// controller's model, as the software-in-the-loop sensor uses it). Returns
/// `OMNISMC_STATUS_INVALID_PARAMETER` (`out` untouched) for values that are not finite, given
/// or computed (wheel speeds of 1e308 overflow).
///
/// # Safety
/// `plant` is NULL or valid; `w` NULL or 3 doubles; `out` NULL or 3 doubles.
#[no_mangle]
pub unsafe extern "C" fn omnismc_plant_velocity_from_wheel_speeds(
    plant: *const OmnismcPlant,
    phi: f64,
    w: *const f64,
    out: *mut f64,
) -> OmnismcStatus {
    // SAFETY: the caller's contract.
    let (Some(plant), Some(w)) = (unsafe { read(plant) }, unsafe { read_array::<f64, 3>(w) })
    else {
        return OmnismcStatus::NullPointer;
    };
    let Some(plant) = plant.get_ref() else {
        return OmnismcStatus::NotInitialised;
    };
    if !(phi.is_finite() && w.iter().all(|v| v.is_finite())) {
        return OmnismcStatus::InvalidParameter;
    }
    let v: [f64; 3] = plant
        .velocity_from_wheel_speeds(phi, &Vector3::from(w))
        .into();
    if !v.iter().all(|x| x.is_finite()) {
        return OmnismcStatus::InvalidParameter;
    }
    // SAFETY: the caller's contract.
    if unsafe { write_array(out, &v) } {
        OmnismcStatus::Ok
    } else {
        OmnismcStatus::NullPointer
    }
}

/// `angle` wrapped to (−π, π] rad (a yaw as an IMU reports it); NaN stays NaN.
#[no_mangle]
pub extern "C" fn omnismc_wrap_angle(angle: f64) -> f64 {
    wrap_angle(angle)
}
