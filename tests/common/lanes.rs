//! Lane groups for the lanes' tests: variations of a scenario.

use omnismc::scenario::{ControllerSpec, DisturbanceSpec, Scenario, SinusoidSpec, ValidScenario};
use omnismc::{MetricsSettings, RobotParams};

use super::Rng;

/// `n` variations of `base`: random true plants, starts, seeds and disturbances.
pub fn variations(base: &Scenario, n: usize, seed: u64) -> Vec<ValidScenario> {
    let mut r = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    (0..n)
        .map(|i| {
            let p = RobotParams::<f64>::table1();
            // Drawn in this order (the seeds' plants as they were).
            let mass = r.around(p.mass(), 0.3);
            let body_inertia = r.around(p.body_inertia(), 0.3);
            let wheel_friction = r.around(p.wheel_friction(), 0.3);
            let wheel_inertia = r.around(p.wheel_inertia(), 0.3);
            let drive_gain = r.around(p.drive_gain(), 0.2);
            let plant = RobotParams::new(
                mass,
                body_inertia,
                p.wheel_distance(),
                drive_gain,
                wheel_friction,
                wheel_inertia,
                p.wheel_radius(),
            )
            .unwrap();
            let disturbance = match i % 3 {
                0 => None,
                1 => Some(DisturbanceSpec::Sinusoid(SinusoidSpec {
                    offset: [r.sym(0.5), r.sym(0.5), r.sym(0.5)],
                    ..Default::default()
                })),
                _ => Some(DisturbanceSpec::Sinusoid(SinusoidSpec {
                    offset: [r.sym(0.2), 0.0, r.sym(0.2)],
                    amplitude: [r.sym(1.0), r.sym(1.0), 0.0],
                    frequency: [r.around(1.0, 0.5), 2.0, 0.0],
                    phase: [r.sym(3.0), 0.0, 0.0],
                })),
            };
            let initial_state = (i % 2 == 1).then(|| {
                [
                    0.3 + r.sym(0.02),
                    r.sym(0.02),
                    r.sym(0.05),
                    r.sym(0.1),
                    r.sym(0.1),
                    0.0,
                ]
            });
            Scenario {
                plant_params: plant,
                seed: 1000 + i as u64,
                disturbance,
                initial_state,
                ..base.clone()
            }
            .validate()
            .unwrap()
        })
        .collect()
}

pub fn base(controller: &str) -> Scenario {
    Scenario {
        t_end: 0.3,
        record_every: 7,
        controller: ControllerSpec::preset(controller).unwrap(),
        metrics: MetricsSettings {
            steady_state_from: 0.1,
            ..Default::default()
        },
        ..Scenario::default()
    }
}
