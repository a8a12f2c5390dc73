//! # omnismc
//!
//! Adaptive sliding-mode control with RBF neural networks (ASMC-RBF) for a three-wheeled
//! omnidirectional robot: the corrected plant of the paper, classical SMC and the paper's
//! ASMC-RBF, fixed-step RK4, and a closed loop whose step loop allocates nothing.
//!
//! The crate is `#![no_std]`; the default `std` feature links the standard library, and a
//! firmware build uses `--no-default-features --features libm`. Everything is generic over
//! `f32` and `f64`.
//!
//! ```
//! use omnismc::{
//!     AsmcRbf, Circle, ClosedLoop, MetricsRecorder, MetricsSettings, Plant, RobotParams,
//!     SimConfig, State, Trajectory,
//! };
//!
//! // The paper's scenario: Table 1 robot, Tables 2–3 controller, circle (31),
//! // dt = 1e-4 s for 5 s, controller every step, start at rest on (0.3, 0, 0).
//! let plant = Plant::new(RobotParams::<f64>::table1());
//! let controller = AsmcRbf::paper()?;
//! let reference = Circle::paper();
//! let start = reference.sample(0.0).position;
//! let x0 = State::from([start[0], start[1], start[2], 0.0, 0.0, 0.0]);
//! let config = SimConfig::new(1e-4, 5.0, 1e-4)?;
//! let mut metrics = MetricsRecorder::new(MetricsSettings::default(), config.dt())?;
//!
//! ClosedLoop::new(plant, controller, reference).run(&x0, &config, &mut metrics)?;
//!
//! let m = metrics.metrics();
//! assert!(m.settling_time <= 0.3, "settles in {} s", m.settling_time);
//! assert!(m.steady_state_error <= 6.25e-5, "steady-state error {} m", m.steady_state_error);
//! # Ok::<(), omnismc::Error>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// No panics reachable from the public API: no unwrap/expect/panic, no unchecked indexing.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

#[cfg(feature = "std")]
extern crate std;

#[cfg(not(any(feature = "std", feature = "libm")))]
compile_error!("omnismc needs maths: enable the `std` feature (default) or the `libm` feature");

pub mod angle;
pub mod controller;
pub mod encoder;
mod error;
pub mod exp;
pub mod integrate;
pub mod lanes;
mod metrics;
mod noise;
mod params;
pub mod plant;
#[cfg(feature = "python")]
mod py;
pub mod rbf;
mod real;
#[cfg(feature = "std")]
pub mod scenario;
#[cfg(feature = "std")]
pub mod segments;
pub mod sim;
#[cfg(feature = "std")]
mod spline;
pub mod trajectory;
pub mod trig;
mod vec3;

pub use angle::{angle_error, wrap_angle, HeadingUnwrapper, PhaseAccumulator};
pub use controller::{
    AsmcRbf, AsmcRbfSettings, Controller, Diagnostics, Estimator, ModelCompensation, Reaching,
    SlidingMode, SlidingModeSettings, SlidingSurface, Smc, Status, Surface, Switching,
    MAX_MEASUREMENT,
};
pub use encoder::{encoder_count, EncoderObserver};
pub use error::{Error, Expected, Num, STATE_NAMES};
pub use integrate::{rk4, rk4_step};
pub use metrics::{Metrics, MetricsRecorder, MetricsSettings};
/// The linear-algebra crate of the public API (`Vector3`, `SVector`, `SMatrix`).
pub use nalgebra;
pub use noise::PoseNoise;
pub use params::{Coefficients, RobotParams};
pub use plant::{Heading, Plant, State};
pub use real::{lit, to_f64, F32x8, F64x8, Mask8, Real, Scalar};
pub use sim::{
    ClosedLoop, Decimate, Discard, Disturbance, Disturbed, Dynamics, PerfectSensor, Recorder,
    Sample, Sensor, SimConfig, Tee, CHECK_EVERY,
};
#[cfg(feature = "std")]
pub use spline::{SampledReference, Waypoints};
pub use trajectory::{Circle, FigureEight, Line, Reference, Trajectory};

#[cfg(feature = "std")]
pub use scenario::MAX_TRACE_ROWS;

/// The README's Rust example, compiled and run as a doctest (`cargo test`), as written.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
