//! The firmware kit with no standard library: the paper's ASMC-RBF in `f32` on the crate's
//! plant, its reference kept in phase accumulators, for 2 s at 10 kHz. `main` is the C entry
//! point (the host's C runtime calls it; on a microcontroller the reset handler would), and
//! its exit code says whether the loop tracked to 1e-4 m after 1 s.
#![no_std]
#![no_main]

use omnismc::nalgebra::Vector3;
use omnismc::{
    wrap_angle, AsmcRbf, Circle, Controller, PhaseAccumulator, Plant, RobotParams, State,
};

const RATE: u32 = 10_000;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}

/// 0 when the loop tracks to 1e-4 m after 1 s, 1 when it does not, 2 when it cannot start.
fn track() -> i32 {
    let Ok(mut controller) = AsmcRbf::<f32>::paper() else {
        return 2;
    };
    let reference = Circle::<f32>::paper();
    let (Some(mut lap), Some(mut heading)) = (
        PhaseAccumulator::new(0.0, 1.0, RATE),
        PhaseAccumulator::new(
            0.0,
            f64::from(reference.yaw_rate()) / core::f64::consts::TAU,
            RATE,
        ),
    ) else {
        return 2;
    };
    let plant = Plant::new(RobotParams::<f32>::table1());
    let dt = 1.0 / RATE as f32;
    let start = reference.sample_at(0.0, 0.0).position;
    let mut x = State::from([start.x, start.y, start.z, 0.0, 0.0, 0.0]);
    let mut worst = 0.0f32;
    for k in 0..2 * RATE {
        let r = reference.sample_at(lap.angle(), heading.angle());
        let mut measured = x;
        measured[2] = wrap_angle(x[2]);
        let u = controller.update(0.0, &measured, &r, dt).u;
        x = plant.rk4_step(0.0, &x, &u, dt, |_, _| Vector3::zeros());
        lap.advance();
        heading.advance();
        if k >= RATE {
            let r = reference.sample_at(lap.angle(), heading.angle());
            worst = worst
                .max((x[0] - r.position.x).abs())
                .max((x[1] - r.position.y).abs());
        }
    }
    if worst <= 1e-4 {
        0
    } else {
        1
    }
}

#[no_mangle]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    track()
}
