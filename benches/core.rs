//! Criterion benches of the core: `cargo bench`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector3;
use omnismc::{
    rk4_step, AsmcRbf, Circle, ClosedLoop, Controller, Discard, EncoderObserver, ModelCompensation,
    PhaseAccumulator, Plant, SimConfig, Smc, State, Trajectory,
};

fn state() -> State<f64> {
    State::from([0.29, 0.01, -0.02, -0.1, 1.8, -0.6])
}

fn bench_core(c: &mut Criterion) {
    let plant = Plant::<f64>::default();
    let u = Vector3::new(10.0, -4.0, 7.0);
    let d = Vector3::zeros();
    let x = state();
    let reference = Circle::<f64>::paper();
    let r = reference.sample(0.123);

    c.bench_function("plant_derivative", |b| {
        b.iter(|| plant.derivative(black_box(&x), black_box(&u), &d))
    });
    c.bench_function("rk4_step", |b| {
        b.iter(|| rk4_step(|_, s| plant.derivative(s, &u, &d), 0.0, black_box(&x), 1e-4))
    });
    c.bench_function("reference_sample", |b| {
        b.iter(|| reference.sample(black_box(0.123)))
    });
    let mut smc = Smc::paper(ModelCompensation::Nominal);
    c.bench_function("smc_update", |b| {
        b.iter(|| smc.sample(0.0, black_box(&x), black_box(&r), 1e-4))
    });
    let mut asmc = AsmcRbf::<f64>::paper().unwrap();
    c.bench_function("asmc_rbf_update", |b| {
        b.iter(|| asmc.sample(0.0, black_box(&x), black_box(&r), 1e-4))
    });
    let mut asmc32 = AsmcRbf::<f32>::paper().unwrap();
    let x32 = x.map(|v| v as f32);
    let r32 = Circle::<f32>::paper().sample(0.123);
    c.bench_function("asmc_rbf_update_f32", |b| {
        b.iter(|| asmc32.sample(0.0, black_box(&x32), black_box(&r32), 1e-4))
    });
}

fn bench_firmware_kit(c: &mut Criterion) {
    let mut observer = EncoderObserver::<f32>::new(4096, 1e-3, 1000.0).unwrap();
    let mut count = 0i32;
    c.bench_function("encoder_observer_update_f32", |b| {
        b.iter(|| {
            count = count.wrapping_add(7);
            observer.update(black_box([count, -count, 3 * count]))
        })
    });
    let mut phase = PhaseAccumulator::new(0.0, 1.0, 1000).unwrap();
    let circle = Circle::<f32>::paper();
    c.bench_function("phase_accumulator_reference_f32", |b| {
        b.iter(|| {
            phase.advance();
            circle.sample_at(black_box(phase.angle()), 0.0)
        })
    });
}

fn bench_paper_run(c: &mut Criterion) {
    let config = SimConfig::new(1e-4, 10.0, 1e-4).unwrap();
    let x0 = State::from([0.3, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut group = c.benchmark_group("paper_run_10s");
    group.sample_size(10);
    group.throughput(Throughput::Elements(config.steps()));
    group.bench_function("asmc_rbf", |b| {
        b.iter(|| {
            ClosedLoop::new(Plant::default(), AsmcRbf::paper().unwrap(), Circle::paper())
                .run(&x0, &config, &mut Discard)
                .unwrap()
        })
    });
    group.bench_function("smc", |b| {
        b.iter(|| {
            ClosedLoop::new(
                Plant::default(),
                Smc::paper(ModelCompensation::Nominal),
                Circle::paper(),
            )
            .run(&x0, &config, &mut Discard)
            .unwrap()
        })
    });
    group.bench_function("scenario_metrics_only", |b| {
        let sc = omnismc::scenario::Scenario {
            t_end: 10.0,
            ..Default::default()
        }
        .validate()
        .unwrap();
        b.iter(|| sc.run(false).unwrap())
    });
    group.bench_function("scenario_firmware_point_metrics_only", |b| {
        // 1 kHz control, 1 ms delay, 4096-count encoders, wrapped yaw, PWM, 1 % lost samples.
        let sc = omnismc::scenario::Scenario {
            t_end: 10.0,
            control_period: 1e-3,
            compute_delay: Some(1e-3),
            encoder_resolution: Some(4096),
            heading_wrap: true,
            input_limit: Some(300.0),
            pwm_resolution: Some(1000),
            sensor_dropout: Some(0.01),
            ..Default::default()
        }
        .validate()
        .unwrap();
        b.iter(|| sc.run(false).unwrap())
    });
    group.finish();
}

/// The floor: the transcendental calls one closed-loop step of the paper's ASMC-RBF must make:
/// the reference's sin_cos(2πft), the plant's sin_cos(φ) (once a step: the other RK4 stages use
/// the addition formula), the controller's sin_cos(φ) for B(φ)⁻¹, and 15 RBF exp.
fn bench_floor(c: &mut Criterion) {
    let mut x = 0.1f64;
    c.bench_function("transcendental_floor_per_step", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for _ in 0..3 {
                let (s, co) = black_box(x).sin_cos();
                acc += s + co;
            }
            for j in 0..15 {
                acc += omnismc::exp::exp(-black_box(x) * j as f64);
            }
            x = black_box(x + 1e-9);
            acc
        })
    });
}

/// 64 paper runs (ASMC-RBF, 0.5 s each) on one core, their true plants spread ±30 %: one by one
/// and in lanes of each precision. Throughput in simulation steps.
fn bench_lanes(c: &mut Criterion) {
    use omnismc::scenario::{run_lanes, Isa, LaneSettings, Precision, RunControl, Scenario};
    use omnismc::RobotParams;
    let scenarios: Vec<_> = (0..64)
        .map(|i| {
            let f = 1.0 + 0.6 * ((f64::from(i) * 0.618_034).fract() - 0.5);
            Scenario {
                t_end: 0.5,
                seed: u64::from(i as u32),
                plant_params: {
                    let p = RobotParams::<f64>::table1();
                    RobotParams::new(
                        p.mass() * f,
                        p.body_inertia(),
                        p.wheel_distance(),
                        p.drive_gain(),
                        p.wheel_friction() / f,
                        p.wheel_inertia(),
                        p.wheel_radius(),
                    )
                    .unwrap()
                },
                ..Scenario::default()
            }
            .validate()
            .unwrap()
        })
        .collect();
    let steps: u64 = scenarios.iter().map(|s| s.config().steps() + 1).sum();
    let mut g = c.benchmark_group("lanes_64_paper_runs");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(10);
    let control = RunControl::default();
    g.bench_function("one_by_one", |b| {
        b.iter(|| run_lanes(black_box(&scenarios), false, &control, Precision::OneByOne))
    });
    // Each precision on each instruction set this CPU runs (named `exact/avx2` and so on).
    for (name, precision) in [
        ("exact", Precision::Exact),
        ("fast", Precision::Fast),
        ("f32", Precision::F32),
    ] {
        for isa in Isa::available() {
            let settings = LaneSettings {
                precision,
                isa: Some(isa),
            };
            g.bench_function(format!("{name}/{isa}"), |b| {
                b.iter(|| run_lanes(black_box(&scenarios), false, &control, settings))
            });
        }
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_core,
    bench_firmware_kit,
    bench_paper_run,
    bench_floor,
    bench_lanes
);
criterion_main!(benches);
