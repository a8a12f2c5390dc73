//! Criterion benches of the core: `cargo bench`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nalgebra::Vector3;
use omnismc::{
    rk4_step, AsmcRbf, Circle, ClosedLoop, Controller, Discard, ModelCompensation, Plant,
    SimConfig, Smc, State, Trajectory,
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
        b.iter(|| smc.update(0.0, black_box(&x), black_box(&r), 1e-4))
    });
    let mut asmc = AsmcRbf::<f64>::paper().unwrap();
    c.bench_function("asmc_rbf_update", |b| {
        b.iter(|| asmc.update(0.0, black_box(&x), black_box(&r), 1e-4))
    });
    let mut asmc32 = AsmcRbf::<f32>::paper().unwrap();
    let x32 = x.map(|v| v as f32);
    let r32 = Circle::<f32>::paper().sample(0.123);
    c.bench_function("asmc_rbf_update_f32", |b| {
        b.iter(|| asmc32.update(0.0, black_box(&x32), black_box(&r32), 1e-4))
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
    group.finish();
}

criterion_group!(benches, bench_core, bench_paper_run);
criterion_main!(benches);
