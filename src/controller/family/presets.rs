//! Presets of the family on the paper's robot (Table 1 model) for the paper's circle.
//!
//! How the gains were chosen: first guesses at the scale of Table 2 (the linear parts keep its
//! `Λ = diag(25, 25, 58)` and `η = 20`, so that the presets compare with the paper's SMC), then
//! `examples/family_grid.rs` (`cargo run --release --example family_grid -- <preset>`) runs
//! each with `sim::ClosedLoop` on the paper's run (the 0.3 m circle once a second from rest on
//! its start pose, dt = 1e-4 s, the controller every step, 5 s) on the nominal plant and on one
//! 30 % heavier (mass and body inertia × 1.3), with its gains scaled by ¼, ½, 1, 2 and 4. A
//! preset keeps the guess when every run there tracks to ≤ 1e-4 m and settles within 0.4 s (the
//! paper's SMC: 0.3 s; the integral surface takes 0.34 s, its integral's transient, and ×2 of
//! its `k_i` settles in 0.21 s but tracks to 9.2e-5 m only); the terminal surface's `β` was
//! halved (its transient's peak input) and the
//! adaptive gain's rates lowered (its sign's chattering), as their documentation says. At the
//! presets, steady-state errors nominal / heavier (m): super-twisting 1.9e-8 / 2.4e-7, integral
//! 3.6e-5 / 1.5e-5, terminal 8.3e-6 / 6.4e-6, nonsingular terminal 2.2e-7 / 1.8e-6, fast
//! terminal 1.3e-5 / 8.6e-6, exponential 5.1e-6 / 7.5e-6, power rate 2.1e-8 / 3.1e-6, ESO
//! 7.5e-8 / 7.2e-7, adaptive gain 3.4e-5 / 1.6e-5 (tests/family_presets.rs checks the bounds). In f32 every preset tracks to ≤ 4e-5 m.

use nalgebra::Vector3;

use super::{Estimator, Reaching, SlidingMode, SlidingModeSettings, Surface};
use crate::controller::Switching;
use crate::params::RobotParams;
use crate::real::{lit, Scalar};

fn v3<T: Scalar>(x: f64, y: f64, z: f64) -> Vector3<T> {
    Vector3::new(lit(x), lit(y), lit(z))
}

fn table2_lambda<T: Scalar>() -> Vector3<T> {
    v3(25.0, 25.0, 58.0)
}

fn constant<T: Scalar>() -> Reaching<T> {
    Reaching::Constant {
        eta: v3(20.0, 20.0, 20.0),
        switching: Switching::Sign,
    }
}

fn linear<T: Scalar>() -> Surface<T> {
    Surface::Linear {
        lambda: table2_lambda(),
    }
}

impl<T: Scalar> SlidingModeSettings<T> {
    /// Super-twisting on the linear surface (Table 2's Λ) with the nominal model:
    /// `k₁ = 1.5 √k₂`-scaled gains, `k₂ = 2000`, the integrator clamped to ±50 m/s².
    pub fn super_twisting() -> Self {
        Self {
            surface: linear(),
            reaching: Reaching::SuperTwisting {
                k1: v3(70.0, 70.0, 70.0),
                k2: v3(2000.0, 2000.0, 2000.0),
                integrator_bound: v3(50.0, 50.0, 50.0),
            },
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// An integral surface (Table 2's Λ, `k_i = 100, 100, 400` 1/s², ∫e clamped to ±0.01 m·s)
    /// with Table 2's constant reaching law and the nominal model.
    pub fn integral_smc() -> Self {
        Self {
            surface: Surface::Integral {
                lambda: table2_lambda(),
                k_i: v3(100.0, 100.0, 400.0),
                integral_bound: v3(0.01, 0.01, 0.01),
            },
            reaching: constant(),
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// A terminal surface (`β = 12.5, 12.5, 29`: half Table 2's Λ, which peaked at |u| = 1414
    /// in the transient against 700; `ρ = 5/7`, linear region ε = 1e-3 m) with Table 2's
    /// reaching law and the nominal model.
    pub fn terminal_smc() -> Self {
        Self {
            surface: Surface::Terminal {
                beta: v3(12.5, 12.5, 29.0),
                power: lit(5.0 / 7.0),
                region: lit(1e-3),
            },
            reaching: constant(),
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// A nonsingular terminal surface (`β = 25, 25, 58`, `γ = 7/5`) with a constant reaching law
    /// (η = 20) and the nominal model.
    pub fn nonsingular_terminal_smc() -> Self {
        Self {
            surface: Surface::NonsingularTerminal {
                beta: v3(25.0, 25.0, 58.0),
                power: lit(7.0 / 5.0),
            },
            reaching: constant(),
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// A fast terminal surface (`α` = Table 2's Λ, `β = 5`, `ρ = 5/7`, ε = 1e-3 m) with Table
    /// 2's reaching law and the nominal model.
    pub fn fast_terminal_smc() -> Self {
        Self {
            surface: Surface::FastTerminal {
                alpha: table2_lambda(),
                beta: v3(5.0, 5.0, 5.0),
                power: lit(5.0 / 7.0),
                region: lit(1e-3),
            },
            reaching: constant(),
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// The linear surface with the exponential reaching law (`η = 20`, `k = 50` 1/s, sign) and
    /// the nominal model.
    pub fn exponential_reaching_smc() -> Self {
        Self {
            surface: linear(),
            reaching: Reaching::Exponential {
                eta: v3(20.0, 20.0, 20.0),
                k: v3(50.0, 50.0, 50.0),
                switching: Switching::Sign,
            },
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// The linear surface with the power-rate law (`k = 60`, `α = 0.5`) and the nominal model.
    pub fn power_rate_smc() -> Self {
        Self {
            surface: linear(),
            reaching: Reaching::PowerRate {
                k: v3(60.0, 60.0, 60.0),
                alpha: lit(0.5),
            },
            estimator: Estimator::Nominal,
            input_limit: None,
        }
    }

    /// The linear surface, a constant reaching law with a boundary layer (η = 20,
    /// saturation 0.01 m/s) and an ESO of bandwidth 200 rad/s on each axis.
    pub fn eso_smc() -> Self {
        Self {
            surface: linear(),
            reaching: Reaching::Constant {
                eta: v3(20.0, 20.0, 20.0),
                switching: Switching::Saturation(lit(0.01)),
            },
            estimator: Estimator::Eso {
                bandwidth: v3(200.0, 200.0, 200.0),
            },
            input_limit: None,
        }
    }

    /// The linear surface, sign switching and an adaptive gain (Plestan 2010: `γ = 125` 1/s²,
    /// `δ = γ`, band ε = 1e-3 m/s, η in [5, 60] m/s², from 5) over the nominal model. (Faster
    /// adaptation raised the gain, and with it the sign's chattering at 1e-4 s: `γ = 500` gave
    /// 7.6e-5 m, 2000 from `η_min = 10` 1.1e-4 m.)
    pub fn adaptive_gain_smc() -> Self {
        Self {
            surface: linear(),
            reaching: constant(),
            estimator: Estimator::AdaptiveGain {
                gamma: v3(125.0, 125.0, 125.0),
                decay: v3(125.0, 125.0, 125.0),
                band: lit(1e-3),
                eta_min: v3(5.0, 5.0, 5.0),
                eta_max: v3(60.0, 60.0, 60.0),
            },
            input_limit: None,
        }
    }

    /// Every preset by name (the names `controller_names()` will list).
    pub fn presets() -> [(&'static str, Self); 9] {
        [
            ("super_twisting", Self::super_twisting()),
            ("integral_smc", Self::integral_smc()),
            ("terminal_smc", Self::terminal_smc()),
            ("nonsingular_terminal_smc", Self::nonsingular_terminal_smc()),
            ("fast_terminal_smc", Self::fast_terminal_smc()),
            ("exponential_reaching_smc", Self::exponential_reaching_smc()),
            ("power_rate_smc", Self::power_rate_smc()),
            ("eso_smc", Self::eso_smc()),
            ("adaptive_gain_smc", Self::adaptive_gain_smc()),
        ]
    }
}

impl<T: Scalar> SlidingMode<T> {
    /// The composition `settings` on the Table 1 model (the presets' robot).
    /// (Not validated here: tests/family_presets.rs validates every preset.)
    fn table1(settings: SlidingModeSettings<T>) -> Self {
        Self::build(RobotParams::table1(), settings)
    }

    /// [`SlidingModeSettings::super_twisting`] on the Table 1 model.
    pub fn super_twisting() -> Self {
        Self::table1(SlidingModeSettings::super_twisting())
    }
    /// [`SlidingModeSettings::integral_smc`] on the Table 1 model.
    pub fn integral_smc() -> Self {
        Self::table1(SlidingModeSettings::integral_smc())
    }
    /// [`SlidingModeSettings::terminal_smc`] on the Table 1 model.
    pub fn terminal_smc() -> Self {
        Self::table1(SlidingModeSettings::terminal_smc())
    }
    /// [`SlidingModeSettings::nonsingular_terminal_smc`] on the Table 1 model.
    pub fn nonsingular_terminal_smc() -> Self {
        Self::table1(SlidingModeSettings::nonsingular_terminal_smc())
    }
    /// [`SlidingModeSettings::fast_terminal_smc`] on the Table 1 model.
    pub fn fast_terminal_smc() -> Self {
        Self::table1(SlidingModeSettings::fast_terminal_smc())
    }
    /// [`SlidingModeSettings::exponential_reaching_smc`] on the Table 1 model.
    pub fn exponential_reaching_smc() -> Self {
        Self::table1(SlidingModeSettings::exponential_reaching_smc())
    }
    /// [`SlidingModeSettings::power_rate_smc`] on the Table 1 model.
    pub fn power_rate_smc() -> Self {
        Self::table1(SlidingModeSettings::power_rate_smc())
    }
    /// [`SlidingModeSettings::eso_smc`] on the Table 1 model.
    pub fn eso_smc() -> Self {
        Self::table1(SlidingModeSettings::eso_smc())
    }
    /// [`SlidingModeSettings::adaptive_gain_smc`] on the Table 1 model.
    pub fn adaptive_gain_smc() -> Self {
        Self::table1(SlidingModeSettings::adaptive_gain_smc())
    }
}
