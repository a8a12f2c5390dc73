//! Conversions between the C structs and the crate's types, generic over `f32` and `f64`.

use omnismc::controller::{NET_INPUTS, NEURONS};
use omnismc::nalgebra::{SMatrix, SVector};
use omnismc::{
    lit, AsmcRbfSettings, Diagnostics, Error, Reference, RobotParams, Scalar, SlidingSurface,
    Status, Switching,
};

use crate::types::*;

/// `None` for 0 (unset), the value otherwise.
pub(crate) fn optional<T: Scalar>(v: f64) -> Option<T> {
    (v != 0.0).then(|| lit(v))
}

/// The settings' names as the C structs lay them out (`centers[j][i]`: input `i` of neuron
/// `j`), for the checks made here.
const LR: [&str; 3] = ["learning_rate[0]", "learning_rate[1]", "learning_rate[2]"];
const LAMBDA: [&str; 3] = ["lambda[0]", "lambda[1]", "lambda[2]"];
const ETA: [&str; 3] = ["eta[0]", "eta[1]", "eta[2]"];
// The core's tables (entry `[a][b]` names `field[a][b]`), in the C structs' layout here.
use omnismc::controller::{INITIAL_WEIGHT_NAMES as WEIGHTS, INPUT_SCALE_NAMES as SCALES};
use omnismc::rbf::{CENTER_NAMES as CENTERS, WIDTH_NAMES as WIDTHS};

/// Every number of the settings a controller is built from, with its name (C's layout).
pub(crate) fn each_setting(
    p: &OmnismcRobotParams,
    s: &OmnismcSurface,
    a: Option<&OmnismcAsmcRbfSettings>,
    mut f: impl FnMut(&'static str, f64) -> Result<(), Error>,
) -> Result<(), Error> {
    for (name, v) in [
        ("mass", p.mass),
        ("body_inertia", p.body_inertia),
        ("wheel_distance", p.wheel_distance),
        ("drive_gain", p.drive_gain),
        ("wheel_friction", p.wheel_friction),
        ("wheel_inertia", p.wheel_inertia),
        ("wheel_radius", p.wheel_radius),
        ("width", s.width),
    ] {
        f(name, v)?;
    }
    for (names, values) in [(&LAMBDA, &s.lambda), (&ETA, &s.eta)] {
        for (name, v) in names.iter().zip(values) {
            f(name, *v)?;
        }
    }
    let Some(a) = a else {
        return Ok(());
    };
    for (name, v) in LR.iter().zip(&a.learning_rate) {
        f(name, *v)?;
    }
    for (name, v) in WIDTHS.iter().zip(&a.widths) {
        f(name, *v)?;
    }
    for (j, row) in a.centers.iter().enumerate() {
        for (i, v) in row.iter().enumerate() {
            // C's `centers[j][i]` (input `i` of neuron `j`) is the core's `centers[i][j]`,
            // which `refused` names back in C's layout.
            let name = CENTERS.get(i).and_then(|r| r.get(j));
            f(name.copied().unwrap_or("centers"), *v)?;
        }
    }
    for (table, values) in [(&WEIGHTS, &a.initial_weights), (&SCALES, &a.input_scale)] {
        for (names, rows) in table.iter().zip(values) {
            for (name, v) in names.iter().zip(rows) {
                f(name, *v)?;
            }
        }
    }
    for (name, v) in [
        ("momentum", a.momentum),
        ("leakage", a.leakage),
        ("weight_bound", a.weight_bound),
        ("adaptation_band", a.adaptation_band),
        ("e_modification", a.e_modification),
        ("estimate_range", a.estimate_range),
        ("input_limit", a.input_limit),
    ] {
        f(name, v)?;
    }
    Ok(())
}

/// That a setting (a double) is a `float` too: within its range, and not so small that it
/// becomes zero; an error names the setting with its double value (for the `float` controllers,
/// so that `1e39` is not reported as `inf`).
pub(crate) fn fits_float(name: &'static str, v: f64) -> Result<(), Error> {
    let fits = !v.is_finite()
        || v == 0.0
        || (v.abs() <= f64::from(f32::MAX) && v.abs() >= f64::from(f32::MIN_POSITIVE));
    if fits {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field: name,
            value: v,
            expected: omnismc::Expected::FitsFloat,
        })
    }
}

/// The core's name of a setting in C's layout: `centers[k][j]` (input `k` of neuron `j`, as a
/// scenario writes it) is C's `centers[j][k]`.
fn c_field(field: &'static str) -> &'static str {
    let Some(rest) = field.strip_prefix("centers[") else {
        return field;
    };
    let mut index = rest
        .split(['[', ']'])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().ok());
    let (Some(Some(k)), Some(Some(j))) = (index.next(), index.next()) else {
        return field;
    };
    CENTERS
        .get(j)
        .and_then(|r| r.get(k))
        .copied()
        .unwrap_or(field)
}

/// Reports `e` through the optional `error`.
pub(crate) fn refused(e: Error, error: Option<&mut OmnismcParameterError>) -> OmnismcStatus {
    if let (Some(out), Error::InvalidParameter { field, value, .. }) = (error, e) {
        let field = c_field(field);
        out.field = [0; 48];
        // Field names are ASCII; the last byte stays NUL.
        for (o, b) in out.field.iter_mut().take(47).zip(field.bytes()) {
            *o = b as core::ffi::c_char;
        }
        out.value = value;
    }
    OmnismcStatus::InvalidParameter
}

pub(crate) fn robot<T: Scalar>(p: &OmnismcRobotParams) -> Result<RobotParams<T>, Error> {
    RobotParams::new(
        lit(p.mass),
        lit(p.body_inertia),
        lit(p.wheel_distance),
        lit(p.drive_gain),
        lit(p.wheel_friction),
        lit(p.wheel_inertia),
        lit(p.wheel_radius),
    )
}

pub(crate) fn sliding_surface<T: Scalar>(s: &OmnismcSurface) -> Result<SlidingSurface<T>, Error> {
    let switching = match s.switching {
        OMNISMC_SWITCHING_SIGN => Switching::Sign,
        OMNISMC_SWITCHING_SATURATION => Switching::Saturation(lit(s.width)),
        OMNISMC_SWITCHING_TANH => Switching::Tanh(lit(s.width)),
        other => {
            return Err(Error::InvalidParameter {
                field: "switching",
                value: f64::from(other),
                expected: omnismc::Expected::Finite,
            })
        }
    };
    let surface = SlidingSurface {
        lambda: s.lambda.map(lit).into(),
        eta: s.eta.map(lit).into(),
        switching,
    };
    surface.validate()?;
    Ok(surface)
}

pub(crate) fn asmc_rbf_settings<T: Scalar>(s: &OmnismcAsmcRbfSettings) -> AsmcRbfSettings<T> {
    let by_net = |a: &[[f64; 5]; 3]| -> SMatrix<T, 5, 3> { SMatrix::from_fn(|r, c| lit(a[c][r])) };
    AsmcRbfSettings {
        learning_rate: s.learning_rate.map(lit).into(),
        momentum: lit(s.momentum),
        centers: SMatrix::<T, NET_INPUTS, NEURONS>::from_fn(|i, j| lit(s.centers[j][i])),
        widths: SVector::from(s.widths.map(lit)),
        initial_weights: by_net(&s.initial_weights),
        input_scale: by_net(&s.input_scale),
        leakage: lit(s.leakage),
        weight_bound: optional(s.weight_bound),
        adaptation_band: optional(s.adaptation_band),
        e_modification: lit(s.e_modification),
        estimate_range: optional(s.estimate_range),
        input_limit: optional(s.input_limit),
    }
}

pub(crate) fn settings_of(s: &AsmcRbfSettings<f64>) -> OmnismcAsmcRbfSettings {
    let by_net = |m: &SMatrix<f64, 5, 3>| -> [[f64; 5]; 3] {
        core::array::from_fn(|c| core::array::from_fn(|r| m[(r, c)]))
    };
    OmnismcAsmcRbfSettings {
        learning_rate: s.learning_rate.into(),
        momentum: s.momentum,
        centers: core::array::from_fn(|j| core::array::from_fn(|i| s.centers[(i, j)])),
        widths: s.widths.into(),
        initial_weights: by_net(&s.initial_weights),
        input_scale: by_net(&s.input_scale),
        leakage: s.leakage,
        weight_bound: s.weight_bound.unwrap_or(0.0),
        adaptation_band: s.adaptation_band.unwrap_or(0.0),
        e_modification: s.e_modification,
        estimate_range: s.estimate_range.unwrap_or(0.0),
        input_limit: s.input_limit.unwrap_or(0.0),
    }
}

/// A scalar of the C API with its sample structs (`double` and `float`).
pub(crate) trait CScalar: Scalar {
    /// The reference sample in this scalar.
    type Reference;
    /// The diagnostics in this scalar.
    type Diagnostics: Copy;
    fn reference(r: &Self::Reference) -> Reference<Self>;
    fn reference_of(r: &Reference<Self>) -> Self::Reference;
    fn diagnostics_of(d: &Diagnostics<Self>) -> Self::Diagnostics;
    fn status(d: &Self::Diagnostics) -> OmnismcStatus;
}

fn status_of(s: Status) -> OmnismcStatus {
    match s {
        Status::Ok => OmnismcStatus::Ok,
        Status::HeldLast => OmnismcStatus::HeldLast,
    }
}

macro_rules! c_scalar {
    ($t:ty, $reference:ty, $diagnostics:ty) => {
        impl CScalar for $t {
            type Reference = $reference;
            type Diagnostics = $diagnostics;
            fn reference(r: &$reference) -> Reference<$t> {
                Reference {
                    position: r.position.into(),
                    velocity: r.velocity.into(),
                    acceleration: r.acceleration.into(),
                }
            }
            fn reference_of(r: &Reference<$t>) -> $reference {
                <$reference>::from_parts(r)
            }
            fn diagnostics_of(d: &Diagnostics<$t>) -> $diagnostics {
                <$diagnostics>::from_parts(d)
            }
            fn status(d: &$diagnostics) -> OmnismcStatus {
                d.status
            }
        }

        impl $reference {
            fn from_parts(r: &Reference<$t>) -> Self {
                Self {
                    position: r.position.into(),
                    velocity: r.velocity.into(),
                    acceleration: r.acceleration.into(),
                }
            }
        }

        impl $diagnostics {
            fn from_parts(d: &Diagnostics<$t>) -> Self {
                Self {
                    u: d.u.into(),
                    error: d.error.into(),
                    error_rate: d.error_rate.into(),
                    sliding: d.sliding.into(),
                    estimate: d.estimate.into(),
                    status: status_of(d.status()),
                }
            }
        }
    };
}

c_scalar!(f64, OmnismcReference, OmnismcDiagnostics);
c_scalar!(f32, OmnismcReferenceF32, OmnismcDiagnosticsF32);
