//! References: each one's velocity and acceleration are the derivatives of its position
//! (checked by central differences), waypoints are met at rest, the spline reproduces data.

use omnismc::nalgebra::Vector3;
use omnismc::{Circle, FigureEight, Line, SampledReference, Trajectory, Waypoints};

/// Max over t of the central-difference mismatch of velocity and acceleration, relative.
fn derivative_mismatch<R: Trajectory<f64>>(r: &R, t0: f64, t1: f64) -> f64 {
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for k in 0..=400 {
        let t = t0 + (t1 - t0) * k as f64 / 400.0;
        let (a, b, c) = (r.sample(t - h), r.sample(t), r.sample(t + h));
        let v = (c.position - a.position) / (2.0 * h);
        let acc = (c.velocity - a.velocity) / (2.0 * h);
        let scale = 1.0 + b.velocity.amax() + b.acceleration.amax();
        worst = worst
            .max((v - b.velocity).amax() / scale)
            .max((acc - b.acceleration).amax() / scale);
    }
    worst
}

#[test]
fn built_in_references_are_consistent() {
    assert!(derivative_mismatch(&Circle::<f64>::paper(), 0.0, 3.0) < 1e-7);
    let line = Line::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.5, 0.25, -0.1)).unwrap();
    assert!(derivative_mismatch(&line, 0.0, 3.0) < 1e-7);
    assert!((line.sample(2.0).position - Vector3::new(1.1, 0.3, 0.1)).amax() < 1e-15);
    let eight = FigureEight::new(0.4, 0.3, 0.5, 0.2).unwrap();
    assert!(derivative_mismatch(&eight, 0.0, 3.0) < 1e-7);
    // It crosses itself at the origin twice per lap.
    assert!(eight.sample(0.0).position.fixed_rows::<2>(0).norm() < 1e-15);
    assert!(eight.sample(1.0).position.fixed_rows::<2>(0).norm() < 1e-12);
    assert!(FigureEight::new(0.0, 0.3, 0.5, 0.0).is_err());
}

#[test]
fn waypoints_are_met_at_rest_with_a_smooth_law() {
    let times = vec![0.0, 1.0, 2.5, 3.0];
    let points = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.5, 0.2, 0.3),
        Vector3::new(0.1, 0.6, -0.2),
        Vector3::new(0.1, 0.6, 0.0),
    ];
    let w = Waypoints::new(times.clone(), points.clone()).unwrap();
    for (t, p) in times.iter().zip(&points) {
        let r = w.sample(*t);
        assert!((r.position - p).amax() < 1e-12);
        assert!(r.velocity.amax() < 1e-12 && r.acceleration.amax() < 1e-9);
    }
    // Smooth inside the segments and across the waypoints.
    assert!(derivative_mismatch(&w, 0.01, 2.99) < 1e-6);
    assert_eq!(w.sample(10.0).position, points[3]);
    assert!(Waypoints::new(vec![0.0, 0.0], points[..2].to_vec()).is_err());
    assert!(Waypoints::new(vec![0.0, 1.0], points[..1].to_vec()).is_err());
}

#[test]
fn sampled_reference_reproduces_the_data_and_its_derivatives() {
    // Samples of a circle every 10 ms: the spline's derivatives approach the true ones.
    let circle = Circle::<f64>::paper();
    let times: Vec<f64> = (0..=200).map(|k| k as f64 * 0.01).collect();
    let values: Vec<Vector3<f64>> = times.iter().map(|t| circle.sample(*t).position).collect();
    let s = SampledReference::new(times.clone(), values.clone()).unwrap();
    for (t, v) in times.iter().zip(&values).skip(1).take(198) {
        assert!((s.sample(*t).position - v).amax() < 1e-12);
    }
    for k in 20..180 {
        let t = k as f64 * 0.01 + 0.004;
        let (got, want) = (s.sample(t), circle.sample(t));
        assert!(
            (got.position - want.position).amax() < 1e-7,
            "position at {t}"
        );
        assert!(
            (got.velocity - want.velocity).amax() < 1e-4,
            "velocity at {t}"
        );
        assert!(
            (got.acceleration - want.acceleration).amax() < 0.05,
            "acceleration at {t}"
        );
    }
    assert!(derivative_mismatch(&s, 0.05, 1.95) < 1e-5);
    // Outside the data: the end pose at rest.
    assert_eq!(s.sample(5.0).velocity, Vector3::zeros());
    assert!(SampledReference::new(vec![0.0, 1.0, 0.5], values[..3].to_vec()).is_err());
    let e = SampledReference::new(vec![0.0, f64::NAN], values[..2].to_vec()).unwrap_err();
    assert!(e.to_string().contains("times"), "{e}");
}
