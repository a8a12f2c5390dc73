//! The sliding-mode family's laws at known points, against their defining equations computed by
//! hand here; validation names the field; a refused sample keeps the state.

use nalgebra::Vector3;
use omnismc::controller::family::{sign, signed_power};
use omnismc::{
    Controller, Error, Estimator, Heading, Plant, Reaching, Reference, RobotParams, SlidingMode,
    SlidingModeSettings, State, Surface, Switching,
};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
        "{what}: {a} against {b}"
    );
}

fn close3(a: &Vector3<f64>, b: &Vector3<f64>, what: &str) {
    for i in 0..3 {
        close(a[i], b[i], &format!("{what}[{i}]"));
    }
}

#[test]
fn signed_power_is_the_odd_power() {
    close(signed_power(8.0, 1.0 / 3.0), 2.0, "8^(1/3)");
    close(signed_power(-8.0, 1.0 / 3.0), -2.0, "-8^(1/3)");
    close(signed_power(0.25, 0.5), 0.5, "0.25^(1/2)");
    close(signed_power(-2.0, 1.5), -(2.0f64.powf(1.5)), "-2^(3/2)");
    assert_eq!(signed_power(0.0f64, 0.5).to_bits(), 0.0f64.to_bits());
    assert_eq!(signed_power(-0.0f64, 0.5).to_bits(), 0.0f64.to_bits());
    assert_eq!(sign(-0.0), 0.0);
    assert_eq!(sign(3.0), 1.0);
    assert_eq!(sign(-1e-300), -1.0);
}

#[test]
fn surfaces_at_known_points() {
    let (e, de, i) = (
        v(0.01, -0.02, 0.003),
        v(-0.1, 0.3, 0.05),
        v(1e-3, -2e-3, 5e-4),
    );
    let lambda = v(25.0, 25.0, 58.0);
    // Linear: s = ė + λe, q = λė.
    let t = Surface::Linear { lambda }.terms(&e, &de, &i);
    close3(&t.s, &(de + lambda.component_mul(&e)), "linear s");
    close3(&t.q, &lambda.component_mul(&de), "linear q");
    // Integral: s = ė + λe + k_i ∫e, q = λė + k_i e.
    let k_i = v(100.0, 200.0, 400.0);
    let integral = Surface::Integral {
        lambda,
        k_i,
        integral_bound: v(0.01, 0.01, 0.01),
    };
    let t = integral.terms(&e, &de, &i);
    for a in 0..3 {
        close(
            t.s[a],
            de[a] + lambda[a] * e[a] + k_i[a] * i[a],
            "integral s",
        );
        close(t.q[a], lambda[a] * de[a] + k_i[a] * e[a], "integral q");
    }
    // Terminal, outside the region: s = ė + β|e|^ρ sign e, q = βρ|e|^{ρ−1} ė.
    let (beta, rho, eps) = (v(10.0, 20.0, 30.0), 5.0 / 7.0, 1e-3);
    let terminal = Surface::Terminal {
        beta,
        power: rho,
        region: eps,
    };
    let t = terminal.terms(&e, &de, &i);
    for a in 0..3 {
        let m = e[a].abs();
        close(
            t.s[a],
            de[a] + beta[a] * m.powf(rho) * e[a].signum(),
            "terminal s",
        );
        close(
            t.q[a],
            beta[a] * rho * m.powf(rho - 1.0) * de[a],
            "terminal q",
        );
    }
    // Inside |e| < ε: l₁e + l₂e|e|, l₁ = (2−ρ)ε^{ρ−1}, l₂ = (ρ−1)ε^{ρ−2}.
    let small = v(4e-4, -2e-4, 0.0);
    let (l1, l2) = (
        (2.0 - rho) * eps.powf(rho - 1.0),
        (rho - 1.0) * eps.powf(rho - 2.0),
    );
    let t = terminal.terms(&small, &de, &i);
    for a in 0..3 {
        let x = small[a];
        close(
            t.s[a],
            de[a] + beta[a] * (l1 * x + l2 * x * x.abs()),
            "inside s",
        );
        close(
            t.q[a],
            beta[a] * (l1 + 2.0 * l2 * x.abs()) * de[a],
            "inside q",
        );
    }
    // Nonsingular terminal: s = e + (1/β)|ė|^γ sign ė, q = (β/γ)|ė|^{2−γ} sign ė.
    let gamma = 7.0 / 5.0;
    let t = Surface::NonsingularTerminal { beta, power: gamma }.terms(&e, &de, &i);
    for a in 0..3 {
        let m = de[a].abs();
        close(
            t.s[a],
            e[a] + m.powf(gamma) * de[a].signum() / beta[a],
            "nt s",
        );
        close(
            t.q[a],
            beta[a] / gamma * m.powf(2.0 - gamma) * de[a].signum(),
            "nt q",
        );
    }
    // Fast terminal: s = ė + αe + β|e|^ρ sign e, q = (α + βρ|e|^{ρ−1}) ė.
    let alpha = v(25.0, 30.0, 58.0);
    let fast = Surface::FastTerminal {
        alpha,
        beta,
        power: rho,
        region: eps,
    };
    let t = fast.terms(&e, &de, &i);
    for a in 0..3 {
        let m = e[a].abs();
        let s = de[a] + alpha[a] * e[a] + beta[a] * m.powf(rho) * e[a].signum();
        close(t.s[a], s, "fast s");
        let q = (alpha[a] + beta[a] * rho * m.powf(rho - 1.0)) * de[a];
        close(t.q[a], q, "fast q");
    }
}

#[test]
fn the_terminal_continuation_meets_the_power_with_its_slope() {
    let (rho, eps) = (0.6, 1e-3);
    let surface = Surface::Terminal {
        beta: v(1.0, 1.0, 1.0),
        power: rho,
        region: eps,
    };
    let at = |x: f64| surface.terms(&v(x, x, x), &v(1.0, 1.0, 1.0), &v(0.0, 0.0, 0.0));
    let (inside, outside) = (at(eps * (1.0 - 1e-9)), at(eps));
    // σ(ε) = ε^ρ on both sides; σ'(ε) = ρ ε^{ρ−1} (q = σ'(e) ė with ė = 1).
    // (1e-9 inside the border, the value is (1 − 1e-9)^ρ ≈ 1 − ρ·1e-9 of it.)
    assert!(((inside.s.x - 1.0) / eps.powf(rho) - 1.0).abs() < 1e-8);
    assert!(((outside.s.x - 1.0) / eps.powf(rho) - 1.0).abs() < 1e-12);
    let slope = rho * eps.powf(rho - 1.0);
    assert!(
        (inside.q.x / slope - 1.0).abs() < 1e-6,
        "{}",
        inside.q.x / slope
    );
    assert!((outside.q.x / slope - 1.0).abs() < 1e-12);
    // The factor is bounded by l₁ = (2−ρ) ε^{ρ−1} at e = 0.
    let zero = at(0.0);
    close(zero.q.x, (2.0 - rho) * eps.powf(rho - 1.0), "q at e = 0");
}

#[test]
fn integral_step_is_clamped() {
    let s = Surface::Integral {
        lambda: v(1.0, 1.0, 1.0),
        k_i: v(1.0, 1.0, 1.0),
        integral_bound: v(0.01, 0.01, 0.01),
    };
    let next = s.integrate(&v(0.005, 0.0099, -0.0099), &v(0.1, 1.0, -1.0), 1e-3);
    close3(&next, &v(0.005 + 1e-4, 0.01, -0.01), "∫e");
    // The other surfaces keep none.
    let lin = Surface::Linear {
        lambda: v(1.0, 1.0, 1.0),
    };
    assert_eq!(
        lin.integrate(&v(0.0, 0.0, 0.0), &v(1.0, 1.0, 1.0), 1.0),
        v(0.0, 0.0, 0.0)
    );
}

#[test]
fn reaching_terms_at_known_points() {
    let s = v(0.02, -0.5, 0.0);
    let eta = v(20.0, 10.0, 5.0);
    let none = v(0.0, 0.0, 0.0);
    let constant = Reaching::Constant {
        eta,
        switching: Switching::Saturation(0.05),
    };
    let r = constant.term(&s, &none, &eta);
    close3(&r, &v(20.0 * 0.4, -10.0, 0.0), "constant");
    let k = v(50.0, 60.0, 70.0);
    let exp = Reaching::Exponential {
        eta,
        k,
        switching: Switching::Sign,
    };
    let r = exp.term(&s, &none, &eta);
    close3(
        &r,
        &v(20.0 + 50.0 * 0.02, -10.0 - 60.0 * 0.5, 0.0),
        "exponential",
    );
    let power = Reaching::PowerRate { k, alpha: 0.5 };
    let r = power.term(&s, &none, &eta);
    close3(
        &r,
        &v(50.0 * 0.02f64.sqrt(), -60.0 * 0.5f64.sqrt(), 0.0),
        "power rate",
    );
    // Super-twisting: r = −u_st = k₁|s|^{1/2} sign s − v.
    let (k1, k2) = (v(70.0, 70.0, 70.0), v(2000.0, 1000.0, 500.0));
    let twist = Reaching::SuperTwisting {
        k1,
        k2,
        integrator_bound: v(50.0, 50.0, 1.0),
    };
    let vv = v(3.0, -4.0, 0.9995);
    let r = twist.term(&s, &vv, &eta);
    close3(
        &r,
        &v(
            70.0 * 0.02f64.sqrt() - 3.0,
            -70.0 * 0.5f64.sqrt() + 4.0,
            -0.9995,
        ),
        "super-twisting",
    );
    // Its integrator: v ← clamp(v − T k₂ sign s, ±bound), sign(0) = 0.
    let next = twist.integrate(&vv, &s, 1e-4);
    close3(&next, &v(3.0 - 0.2, -4.0 + 0.1, 0.9995), "v step");
    let next = twist.integrate(&v(49.95, -49.95, 0.0), &v(-1.0, 1.0, 1.0), 1e-3);
    close3(&next, &v(50.0, -50.0, -0.5), "v clamped");
}

#[test]
fn eso_step_and_adaptive_gain_as_written() {
    let w = v(100.0, 200.0, 50.0);
    let (z1, z2) = (v(0.1, -0.2, 0.3), v(1.0, 2.0, -3.0));
    let (y, pred, t) = (v(0.12, -0.25, 0.3), v(5.0, -6.0, 7.0), 1e-4);
    let (n1, n2) = Estimator::observe(&w, (&z1, &z2), &y, &pred, t);
    for a in 0..3 {
        let inn = y[a] - z1[a];
        close(
            n1[a],
            z1[a] + t * (pred[a] + z2[a] + 2.0 * w[a] * inn),
            "z1",
        );
        close(n2[a], z2[a] + t * w[a] * w[a] * inn, "z2");
    }
    let adaptive = Estimator::AdaptiveGain {
        gamma: v(100.0, 100.0, 100.0),
        decay: v(50.0, 0.0, 50.0),
        band: 0.01,
        eta_min: v(1.0, 1.0, 1.0),
        eta_max: v(30.0, 30.0, 30.0),
    };
    // Outside the band: η + T γ|s|; inside: η − T δ|s| (δ = 0 holds); clamped to [1, 30].
    let eta = v(10.0, 10.0, 1.0);
    let next = adaptive.adapt(&eta, &v(-2.0, 0.005, 0.005), 1e-2);
    close3(&next, &v(10.0 + 2.0, 10.0, 1.0), "η step");
    let next = adaptive.adapt(&v(29.9, 1.0, 5.0), &v(1.0, 0.004, 0.008), 0.1);
    close3(&next, &v(30.0, 1.0, 5.0 - 0.1 * 50.0 * 0.008), "η bounds");
}

fn sample() -> (State<f64>, Reference<f64>) {
    let state = State::from([0.31, -0.02, 0.1, 0.2, 1.7, -0.5]);
    let reference = Reference {
        position: v(0.3, 0.0, 0.08),
        velocity: v(0.1, 1.8, -0.6),
        acceleration: v(-11.0, 0.5, 0.0),
    };
    (state, reference)
}

#[test]
fn composed_law_is_the_plant_model_inverse() {
    let (state, r) = sample();
    let model = RobotParams::table1();
    let plant = Plant::new(model);
    let c = plant.coefficients();
    let (e, de) = (
        state.fixed_rows::<3>(0) - r.position,
        state.fixed_rows::<3>(3) - r.velocity,
    );
    let rate = state.fixed_rows::<3>(3).into_owned();
    let a_v = plant.a_matrix(rate.z) * rate;
    for (name, settings) in SlidingModeSettings::<f64>::presets() {
        let mut ctl = SlidingMode::new(model, settings).unwrap();
        let out = ctl.sample(0.0, &state, &r, 1e-4);
        let terms = settings.surface.terms(&e, &de, &v(0.0, 0.0, 0.0));
        let eta = settings.reaching.eta().unwrap_or_else(|| v(0.0, 0.0, 0.0));
        let eta = match settings.estimator {
            Estimator::AdaptiveGain { eta_min, .. } => eta_min,
            _ => eta,
        };
        let reach = settings.reaching.term(&terms.s, &v(0.0, 0.0, 0.0), &eta);
        // The first sample: the ESO starts with z₁ = β̇, z₂ = 0, so d̂ = 0.
        let a_hat = if settings.estimator == Estimator::None {
            v(0.0, 0.0, 0.0)
        } else {
            a_v
        };
        let want = plant.solve_input(
            &omnismc::Heading::new(state[2]),
            &(r.acceleration - terms.q - a_hat - reach),
        );
        close3(&out.u, &want, name);
        close3(&out.sliding, &terms.s, name);
        assert_eq!(out.estimate, v(c.a1, c.a2, c.a3), "{name}");
    }
}

#[test]
fn a_refused_sample_keeps_the_state_and_holds_the_output() {
    let (state, r) = sample();
    for (name, settings) in SlidingModeSettings::<f64>::presets() {
        let mut ctl = SlidingMode::new(RobotParams::table1(), settings).unwrap();
        let first = ctl.sample(0.0, &state, &r, 1e-4);
        let kept: Vec<f64> = ctl.adaptation().to_vec();
        let mut bad = state;
        bad[4] = f64::NAN;
        let held = ctl.sample(1e-4, &bad, &r, 1e-4);
        assert_eq!(held.u, first.u, "{name}");
        assert_eq!(held.status(), omnismc::Status::HeldLast, "{name}");
        assert_eq!(ctl.adaptation(), &kept[..], "{name}");
        let heading = Heading::new(state[2]);
        let again = ctl.update(2e-4, &state, &heading, &r, 1e-4);
        assert!(
            again.is_finite() && again.status() == omnismc::Status::Ok,
            "{name}"
        );
        ctl.reset();
        let fresh = SlidingMode::new(RobotParams::table1(), settings).unwrap();
        assert_eq!(ctl.adaptation(), fresh.adaptation(), "{name}: reset");
    }
}

fn field_of(e: Error) -> &'static str {
    match e {
        Error::InvalidParameter { field, .. } => field,
        other => panic!("expected InvalidParameter, got {other}"),
    }
}

#[test]
fn validation_names_the_field() {
    let model = RobotParams::table1();
    let refused = |s: SlidingModeSettings<f64>| field_of(SlidingMode::new(model, s).unwrap_err());
    let mut s = SlidingModeSettings::terminal_smc();
    if let Surface::Terminal { power, .. } = &mut s.surface {
        *power = 1.0;
    }
    assert_eq!(refused(s), "surface.terminal.power");
    let mut s = SlidingModeSettings::nonsingular_terminal_smc();
    if let Surface::NonsingularTerminal { power, .. } = &mut s.surface {
        *power = 2.5;
    }
    assert_eq!(refused(s), "surface.nonsingular_terminal.power");
    let mut s = SlidingModeSettings::integral_smc();
    if let Surface::Integral { k_i, .. } = &mut s.surface {
        k_i.y = -1.0;
    }
    assert_eq!(refused(s), "surface.integral.k_i[1]");
    let mut s = SlidingModeSettings::super_twisting();
    if let Reaching::SuperTwisting {
        integrator_bound, ..
    } = &mut s.reaching
    {
        integrator_bound.z = f64::NAN;
    }
    assert_eq!(refused(s), "reaching.super_twisting.integrator_bound[2]");
    let mut s = SlidingModeSettings::power_rate_smc();
    s.reaching = Reaching::PowerRate {
        k: v(1.0, 1.0, 1.0),
        alpha: 1.0,
    };
    assert_eq!(refused(s), "reaching.power_rate.alpha");
    let mut s = SlidingModeSettings::adaptive_gain_smc();
    if let Estimator::AdaptiveGain { eta_max, .. } = &mut s.estimator {
        eta_max.x = 0.5;
    }
    assert_eq!(refused(s), "estimator.adaptive_gain.eta_max[0]");
    let mut s = SlidingModeSettings::adaptive_gain_smc();
    s.reaching = SlidingModeSettings::power_rate_smc().reaching;
    assert_eq!(refused(s), "estimator.adaptive_gain");
    let mut s = SlidingModeSettings::eso_smc();
    s.estimator = Estimator::Eso {
        bandwidth: v(1.0, 0.0, 1.0),
    };
    assert_eq!(refused(s), "estimator.eso.bandwidth[1]");
    let mut s = SlidingModeSettings::eso_smc();
    s.input_limit = Some(0.0);
    assert_eq!(refused(s), "input_limit");
    let mut s = SlidingModeSettings::terminal_smc();
    if let Surface::Terminal { region, .. } = &mut s.surface {
        *region = 1e-300;
    }
    assert_eq!(refused(s), "surface.terminal.region");
}

#[test]
fn settings_read_back_and_refuse_typos() {
    for (name, s) in SlidingModeSettings::<f64>::presets() {
        let text = serde_json::to_string(&s).unwrap();
        let back: SlidingModeSettings<f64> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s, "{name}: {text}");
        let mut limited = s;
        limited.input_limit = Some(60.0);
        let text = toml::to_string(&limited).unwrap();
        let back: SlidingModeSettings<f64> = toml::from_str(&text).unwrap();
        assert_eq!(back, limited, "{name}: {text}");
        let text = toml::to_string(&s).unwrap();
        assert_eq!(
            toml::from_str::<SlidingModeSettings<f64>>(&text).unwrap(),
            s,
            "{text}"
        );
    }
    let typo = r#"{"surface":{"linear":{"lamda":[1,1,1]}},"reaching":{"power_rate":{"k":[1,1,1],"alpha":0.5}},"estimator":"nominal"}"#;
    let e = serde_json::from_str::<SlidingModeSettings<f64>>(typo).unwrap_err();
    assert!(e.to_string().contains("lamda"), "{e}");
    let typo = r#"{"surface":{"linear":{"lambda":[1,1,1]}},"reaching":{"power_rate":{"k":[1,1,1],"alpha":0.5}},"estimator":"nominal","input_limt":3}"#;
    assert!(serde_json::from_str::<SlidingModeSettings<f64>>(typo).is_err());
}

#[test]
fn cast_and_input_limit() {
    let mut s = SlidingModeSettings::<f64>::eso_smc();
    s.input_limit = Some(5.0);
    let ctl = SlidingMode::new(RobotParams::table1(), s).unwrap();
    let mut f = ctl.cast::<f32>().unwrap();
    assert_eq!(f.settings().input_limit, Some(5.0f32));
    let (state, r) = sample();
    let state = state.map(|x| x as f32);
    let r = Reference {
        position: r.position.map(|x| x as f32),
        velocity: r.velocity.map(|x| x as f32),
        acceleration: r.acceleration.map(|x| x as f32),
    };
    let out = f.sample(0.0, &state, &r, 1e-4);
    assert!(out.u.amax() <= 5.0 && out.u.amax() == 5.0, "{:?}", out.u);
}

#[test]
fn the_eso_steps_with_the_output_it_holds() {
    // z₁ after the first sample: z₁ = β̇ there (ê = 0, z₂ = 0), then z₁ + T (Â β̇ + B u) with
    // the sample's own output u, after the input limit: the input over the coming period.
    let (state, r) = sample();
    let mut s = SlidingModeSettings::<f64>::eso_smc();
    s.input_limit = Some(5.0);
    let mut ctl = SlidingMode::new(RobotParams::table1(), s).unwrap();
    let t = 1e-4;
    let out = ctl.sample(0.0, &state, &r, t);
    assert_eq!(out.u.amax(), 5.0, "the limit is reached: {:?}", out.u);
    let plant = Plant::new(RobotParams::table1());
    let y = state.fixed_rows::<3>(3).into_owned();
    let predicted = plant.acceleration(
        &omnismc::Heading::of(&state),
        &state,
        &out.u,
        &v(0.0, 0.0, 0.0),
    );
    let (z1, z2) = ctl.observer();
    close3(&z1, &(y + predicted * t), "z1");
    assert_eq!(z2, v(0.0, 0.0, 0.0));
    assert_eq!(ctl.adaptation(), [z1.as_slice(), z2.as_slice()].concat());
}

#[test]
fn gains_that_overflow_the_law_are_refused_by_name() {
    let model = RobotParams::table1();
    let refused = |s: SlidingModeSettings<f64>| {
        let e = SlidingMode::new(model, s).unwrap_err();
        assert!(e.to_string().contains("overflow"), "{e}");
        field_of(e)
    };
    let mut s = SlidingModeSettings::super_twisting();
    if let Reaching::SuperTwisting { k2, .. } = &mut s.reaching {
        k2.y = 1e308;
    }
    assert_eq!(refused(s), "reaching.super_twisting.k2[1]");
    let mut s = SlidingModeSettings::fast_terminal_smc();
    if let Surface::FastTerminal { alpha, .. } = &mut s.surface {
        alpha.z = f64::MAX;
    }
    assert_eq!(refused(s), "surface.fast_terminal.alpha[2]");
    let mut s = SlidingModeSettings::eso_smc();
    s.estimator = Estimator::Eso {
        bandwidth: v(1e200, 1.0, 1.0),
    };
    assert_eq!(refused(s), "estimator.eso.bandwidth[0]");
    let mut s = SlidingModeSettings::adaptive_gain_smc();
    if let Estimator::AdaptiveGain { eta_max, .. } = &mut s.estimator {
        eta_max.x = 1e308;
    }
    assert_eq!(refused(s), "estimator.adaptive_gain.eta_max[0]");
}
