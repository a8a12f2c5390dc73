//! Arbitrary floats into the plant, RK4 and every controller's update: nothing may panic, and
//! valid inputs must give finite outputs where the maths is finite.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use omnismc::nalgebra::Vector3;
use omnismc::{
    AsmcRbf, AsmcRbfSettings, Controller, Heading, ModelCompensation, Plant, Reference,
    RobotParams, SlidingSurface, Smc, State, Switching,
};

#[derive(Arbitrary, Debug)]
struct Input {
    params: [f64; 7],
    state: [f64; 6],
    u: [f64; 3],
    d: [f64; 3],
    reference: [f64; 9],
    lambda: [f64; 3],
    eta: [f64; 3],
    switching: (u8, f64),
    learning_rate: [f64; 3],
    momentum: f64,
    widths: [f64; 5],
    period: f64,
    h: f64,
    delta: f64,
    f32_too: bool,
}

fuzz_target!(|inp: Input| {
    let p = inp.params;
    let params = RobotParams::new(p[0], p[1], p[2], p[3], p[4], p[5], p[6])
        .unwrap_or_else(|_| RobotParams::table1());
    let plant = Plant::new(params);
    let x = State::from(inp.state);
    let u = Vector3::from(inp.u);
    let d = Vector3::from(inp.d);
    let dx = plant.derivative(&x, &u, &d);
    // Physical magnitudes (parameters within 1e-6..1e6 of SI, inputs within 1e6) give a finite
    // derivative; beyond that, overflow to ±inf is the honest answer.
    let physical = p.iter().all(|v| (1e-6..=1e6).contains(v))
        && inp
            .state
            .iter()
            .chain(&inp.u)
            .chain(&inp.d)
            .all(|v| v.abs() <= 1e6);
    if physical {
        assert!(dx.iter().all(|v| v.is_finite()), "derivative {dx} at {x}");
    }
    let _ = plant.rk4_step(0.0, &x, &Heading::of(&x), &u, inp.h, |_, _| d);
    let _ = plant.wheel_speeds(&x);
    let _ = plant.kinetic_energy(&x);
    let _ = plant.solve_input(&Heading::new(inp.state[2]), &u);
    let _ = Heading::new(inp.state[2]).offset(inp.delta);

    let r = &inp.reference;
    let reference = Reference {
        position: Vector3::new(r[0], r[1], r[2]),
        velocity: Vector3::new(r[3], r[4], r[5]),
        acceleration: Vector3::new(r[6], r[7], r[8]),
    };
    let switching = match inp.switching.0 % 3 {
        0 => Switching::Sign,
        1 => Switching::Saturation(inp.switching.1),
        _ => Switching::Tanh(inp.switching.1),
    };
    let surface = SlidingSurface {
        lambda: Vector3::from(inp.lambda),
        eta: Vector3::from(inp.eta),
        switching,
    };
    for compensation in [ModelCompensation::Nominal, ModelCompensation::None] {
        if let Ok(mut smc) = Smc::new(params, surface, compensation) {
            let _ = smc.sample(0.0, &x, &reference, inp.period);
        }
    }
    let mut settings = AsmcRbfSettings::paper();
    settings.learning_rate = Vector3::from(inp.learning_rate);
    settings.momentum = inp.momentum;
    settings.widths = inp.widths.into();
    if let Ok(mut asmc) = AsmcRbf::new(params, surface, settings) {
        for k in 0..3 {
            let _ = asmc.sample(k as f64 * inp.period, &x, &reference, inp.period);
        }
        asmc.reset();
    }
    if inp.f32_too {
        let plant32 = Plant::<f32>::default();
        let x32 = x.map(|v| v as f32);
        let _ = plant32.rk4_step(
            0.0,
            &x32,
            &Heading::of(&x32),
            &u.map(|v| v as f32),
            inp.h as f32,
            |_, _| Vector3::zeros(),
        );
        if let Ok(mut asmc) = AsmcRbf::<f32>::paper() {
            let r32 = Reference {
                position: reference.position.map(|v| v as f32),
                velocity: reference.velocity.map(|v| v as f32),
                acceleration: reference.acceleration.map(|v| v as f32),
            };
            let _ = asmc.sample(0.0, &x32, &r32, inp.period as f32);
        }
    }
});
