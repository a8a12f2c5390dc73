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

/// The worst `max(|e_x|, |e_y|)` after `from` s of `controller` in `f32` at its control period
/// against the robot `plant` (f32, `dt` s steps), with the wheel input rate limited as the
/// firmware loop limits it; `None` when it cannot be built or leaves the finite range.
#[allow(clippy::too_many_arguments)]
fn worst_error<C: Controller<f32>, R: Trajectory<f32>>(
    mut controller: C,
    reference: &R,
    plant: &[f64; 7],
    start: &[f64; 6],
    dt: f64,
    every: u64,
    t_end: f64,
    from: f64,
    rate_limit: Option<f64>,
) -> Option<f32> {
    let [m, iv, l, k, c, iw, r] = *plant;
    let robot = RobotParams::<f32>::new(lit(m), lit(iv), lit(l), lit(k), lit(c), lit(iw), lit(r)).ok()?;
    let plant = Plant::new(robot);
    let mut x = State::from(start.map(|v| v as f32));
    let (h, period) = (dt as f32, (dt * every as f64) as f32);
    let steps = (t_end / dt) as u64;
    let mut u = Vector3::<f32>::zeros();
    let mut worst = 0.0f32;
    for step in 0..=steps {
        let t = (dt * step as f64) as f32;
        let r = reference.sample(t);
        if step % every == 0 {
            let next = controller.update(t, &x, &r, period).u;
            u = match rate_limit {
                Some(rate) => {
                    let most = rate as f32 * period;
                    next.zip_map(&u, |n, p| n.clamp(p - most, p + most))
                }
                None => next,
            };
        }
        if f64::from(t) >= from {
            worst = worst
                .max((x[0] - r.position.x).abs())
                .max((x[1] - r.position.y).abs());
        }
        x = plant.rk4_step(t, &x, &u, h, |_, _| Vector3::zeros());
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    Some(worst)
}

/// 0 when both exported controllers track to 1 mm, 1 when one does not, 2 when one cannot be
/// built.
fn track_exported() -> i32 {
    use settings::sim as a;
    use settings_smc::sim as b;
    let (Ok(asmc), Ok(circle), Ok(smc), Ok(line)) = (
        settings::controller::<f32>(),
        settings::reference::<f32>(),
        settings_smc::controller::<f32>(),
        settings_smc::reference::<f32>(),
    ) else {
        return 2;
    };
    let runs = [
        worst_error(
            asmc,
            &circle,
            &a::PLANT,
            &a::INITIAL_STATE,
            a::DT,
            a::CONTROL_EVERY,
            a::T_END,
            a::STEADY_STATE_FROM,
            settings::RATE_LIMIT,
        ),
        worst_error(
            smc,
            &line,
            &b::PLANT,
            &b::INITIAL_STATE,
            b::DT,
            b::CONTROL_EVERY,
            b::T_END,
            b::STEADY_STATE_FROM,
            settings_smc::RATE_LIMIT,
        ),
    ];
    match runs {
        [Some(e1), Some(e2)] if e1 <= 1e-3 && e2 <= 1e-3 => 0,
        [Some(_), Some(_)] => 1,
        _ => 2,
    }
}

#[no_mangle]
pub extern "C" fn main(_argc: i32, _argv: *const *const u8) -> i32 {
    match track() {
        0 => track_exported(),
        other => other,
    }
}
