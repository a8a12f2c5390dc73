//! The firmware-realism option set the examples measure (issue 33's batch), written once:
//! included by `batch_scaling` and `profile_run` with `#[path]` (not an example of its own).
use omnismc::scenario::{DriftSpec, Scenario};

/// `s` with every firmware-realism option: 2048-count encoders, 2 % of samples lost, the yaw
/// wrapped to ±π, an input limit of 150 quantised by 256-step PWM, a computation delay of one
/// integration step, a rate limit of 1e5 input units/s; and the plant drifting as `drift` says.
pub fn firmware_realism(s: Scenario, drift: DriftSpec) -> Scenario {
    Scenario {
        encoder_resolution: Some(2048),
        sensor_dropout: Some(0.02),
        heading_wrap: true,
        input_limit: Some(150.0),
        pwm_resolution: Some(256),
        compute_delay: Some(s.dt),
        rate_limit: Some(1e5),
        drift: Some(drift),
        ..s
    }
}
