//! The heading `Controller::update` takes: a heading whose sine or cosine is not finite
//! refuses the sample (the output held, the state kept) in every built-in controller, as a
//! lost measurement does; and `Controller::sample` is `update` with the state's own heading.

use omnismc::controller::{Controller, SlidingMode, SlidingModeSettings, Status};
use omnismc::{AsmcRbf, Circle, Heading, ModelCompensation, RobotParams, Smc, State, Trajectory};

/// Every built-in controller on the Table 1 robot.
fn controllers() -> Vec<(String, Box<dyn Controller<f64>>)> {
    let mut all: Vec<(String, Box<dyn Controller<f64>>)> = vec![
        (
            "smc".into(),
            Box::new(Smc::<f64>::paper(ModelCompensation::Nominal)),
        ),
        (
            "asmc_rbf".into(),
            Box::new(AsmcRbf::<f64>::paper().unwrap()),
        ),
    ];
    for (name, settings) in SlidingModeSettings::<f64>::presets() {
        let c = SlidingMode::new(RobotParams::table1(), settings).unwrap();
        all.push((name.into(), Box::new(c)));
    }
    all
}

#[test]
fn a_heading_that_is_not_finite_refuses_the_sample() {
    let r = Circle::paper().sample(0.1);
    let mut x = State::<f64>::zeros();
    x[0] = 0.3;
    x[2] = 0.4;
    x[3] = 0.1;
    let bad = [
        Heading::new(f64::NAN),
        Heading::new(f64::INFINITY),
        Heading {
            phi: 0.4,
            sin: f64::NAN,
            cos: 0.4f64.cos(),
        },
        Heading {
            phi: 0.4,
            sin: 0.4f64.sin(),
            cos: f64::NEG_INFINITY,
        },
    ];
    for (name, mut c) in controllers() {
        // A first sample with the state's heading, then the refused one holds its output.
        let first = c.sample(0.1, &x, &r, 1e-3);
        assert_eq!(first.status(), Status::Ok, "{name}");
        for h in &bad {
            let held = c.update(0.1, &x, h, &r, 1e-3);
            assert_eq!(held.status(), Status::HeldLast, "{name}: {h:?}");
            assert_eq!(held.u, first.u, "{name}: {h:?}");
        }
        // The state was kept: the next good sample is the one a fresh controller's second is.
        let (_, mut fresh) = controllers().into_iter().find(|(n, _)| *n == name).unwrap();
        fresh.sample(0.1, &x, &r, 1e-3);
        let a = c.sample(0.101, &x, &r, 1e-3);
        let b = fresh.sample(0.101, &x, &r, 1e-3);
        assert_eq!(a.u, b.u, "{name}");
    }
}

#[test]
fn sample_is_update_with_the_states_heading() {
    let r = Circle::paper().sample(0.2);
    let mut x = State::<f64>::zeros();
    x[0] = 0.29;
    x[2] = -2.5;
    x[5] = 0.3;
    for ((name, mut a), (_, mut b)) in controllers().into_iter().zip(controllers()) {
        let u = a.sample(0.2, &x, &r, 1e-3).u;
        let v = b.update(0.2, &x, &Heading::of(&x), &r, 1e-3).u;
        assert_eq!(u, v, "{name}");
    }
}

#[test]
fn a_heading_of_another_angle_is_used_as_it_is() {
    let r = Circle::paper().sample(0.2);
    let mut x = State::<f64>::zeros();
    x[0] = 0.29;
    x[2] = 0.4;
    for ((name, mut a), (_, mut b)) in controllers().into_iter().zip(controllers()) {
        let own = a.sample(0.2, &x, &r, 1e-3);
        let other = b.update(0.2, &x, &Heading::new(0.4 + 1.0), &r, 1e-3);
        // Not refused, and not the state's input: the errors are the same, the input is not.
        assert_eq!(other.status(), Status::Ok, "{name}");
        assert_eq!(other.error, own.error, "{name}");
        assert!((other.u - own.u).norm() > 1e-6 * own.u.norm(), "{name}");
    }
}
