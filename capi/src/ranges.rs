//! The plausible ranges of the C kit's settings, checked at init (the one place they are
//! written): a value outside them is no setting of a robot a firmware loop drives, and within
//! them the init's arithmetic stays finite. A hostile pass found
//! `omnismc_encoder_observer_init(&o, 4096, 1e-300, 1000, NULL)` returning OK, then NaN speeds.
//!
//! - Every setting: no subnormal number (a nonzero magnitude below 2.2e-308). None is meant,
//!   and FPUs that flush subnormals to zero (Cortex-M with FZ set, x86 with FTZ/DAZ) would run
//!   another controller than the one validated.
//! - A sample period in [1e-7, 1e3] s: from a 10 MHz loop, faster than any microcontroller's
//!   control interrupt, to one sample per 1000 s, slower than any loop that still controls.
//! - The encoder observer's bandwidth and the sliding surface's Λ in [1e-3, 1e7] rad/s (1/s):
//!   the reciprocals of the period's range, from a 1000 s time constant to one of 0.1 µs.
//! - The switching gain η, the switching boundary layer's width and the RBF neurons' widths
//!   within [1e-9, 1e6] (`MAX_MEASUREMENT`, the core's: the controllers refuse a measurement
//!   beyond it as a glitch, so a gain or a width beyond it is beyond anything measured).
//!
//! The core's own rules (> 0, learning rates and leakages up to `MAX_LEARNING_RATE`, weights
//! within `MAX_WEIGHT`, coefficients finite) still apply: these come on top of them.

use omnismc::{Error, Expected, MAX_MEASUREMENT};

use crate::types::{
    OmnismcAsmcRbfSettings, OmnismcRobotParams, OmnismcSurface, OMNISMC_SWITCHING_SIGN,
};

/// A closed range of plausible values, and its description for the error.
pub(crate) struct Range {
    /// The smallest plausible value.
    pub(crate) min: f64,
    /// The largest plausible value.
    pub(crate) max: f64,
    /// What is expected, in the error's words.
    says: &'static str,
}

impl Range {
    /// `Ok` for a value within the range (so finite); else the error naming `field`.
    pub(crate) fn check(&self, field: &'static str, value: f64) -> Result<(), Error> {
        if (self.min..=self.max).contains(&value) {
            Ok(())
        } else {
            Err(Error::InvalidParameter {
                field,
                value,
                expected: Expected::Within(self.says),
            })
        }
    }
}

/// A sample period, s.
pub(crate) const PERIOD: Range = Range {
    min: 1e-7,
    max: 1e3,
    says: "a period in [1e-07, 1e+03] s (from a 10 MHz loop to one sample per 1000 s)",
};

/// The encoder observer's bandwidth, rad/s, and the sliding surface's Λ, 1/s.
pub(crate) const POLE: Range = Range {
    min: 1e-3,
    max: 1e7,
    says: "a rate in [1e-03, 1e+07] per s (the reciprocals of the period's range)",
};

/// The switching gain η, the switching boundary layer's width, the RBF neurons' widths.
pub(crate) const GAIN_OR_WIDTH: Range = Range {
    min: 1e-9,
    max: MAX_MEASUREMENT,
    says: "a value in [1e-09, 1e+06] (MAX_MEASUREMENT: beyond anything the controllers measure)",
};

/// `Ok` unless `value` is subnormal (0 and the core's rules for it are left to the core).
pub(crate) fn not_subnormal(field: &'static str, value: f64) -> Result<(), Error> {
    if value == 0.0 || !value.is_finite() || value.is_normal() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field,
            value,
            expected: Expected::Within(
                "a normal number or 0 (not a subnormal one, below 2.2e-308 in magnitude)",
            ),
        })
    }
}

/// The robot's parameters: none subnormal.
pub(crate) fn robot(p: &OmnismcRobotParams) -> Result<(), Error> {
    // The surface's values here (1 and 0) pass: only the robot's are checked.
    let surface = OmnismcSurface {
        lambda: [1.0; 3],
        eta: [1.0; 3],
        switching: OMNISMC_SWITCHING_SIGN,
        width: 0.0,
    };
    crate::convert::each_setting(p, &surface, None, not_subnormal)
}

/// Every setting a controller is built from: the ranges above by field, none subnormal.
pub(crate) fn controller(
    p: &OmnismcRobotParams,
    s: &OmnismcSurface,
    a: Option<&OmnismcAsmcRbfSettings>,
) -> Result<(), Error> {
    crate::convert::each_setting(p, s, a, |name, v| {
        not_subnormal(name, v)?;
        // The switching width is unused (and unchecked) under sign switching.
        let switching_width = name == "width" && s.switching != OMNISMC_SWITCHING_SIGN;
        if name.starts_with("lambda[") {
            POLE.check(name, v)
        } else if switching_width || name.starts_with("eta[") || name.starts_with("widths[") {
            GAIN_OR_WIDTH.check(name, v)
        } else {
            Ok(())
        }
    })
}
