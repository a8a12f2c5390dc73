//! A hostile user's settings for the sliding-mode family: each refusal names the setting that
//! is wrong with the value that is wrong (the axis, not a neighbour's), in f64 and once rounded
//! to f32, and the ESO's period rule is the core's, for every caller.

use omnismc::scenario::{check_precision, Input, Precision, Scenario};
use omnismc::{Error, Estimator, SlidingModeSettings, Surface};
use serde_json::json;

fn refusal(s: SlidingModeSettings<f64>) -> (&'static str, f64) {
    match s.validate() {
        Err(Error::InvalidParameter { field, value, .. }) => (field, value),
        other => panic!("{s:?}: {other:?}"),
    }
}

#[test]
fn inverted_adaptive_gain_bounds_name_the_axis_and_its_own_eta_max() {
    // Only the third axis is inverted; its η_max (10) is not the smallest (5).
    let mut s = SlidingModeSettings::adaptive_gain_smc();
    if let Estimator::AdaptiveGain {
        eta_min, eta_max, ..
    } = &mut s.estimator
    {
        *eta_min = [1.0, 1.0, 20.0].into();
        *eta_max = [5.0, 5.0, 10.0].into();
    }
    assert_eq!(refusal(s), ("estimator.adaptive_gain.eta_max[2]", 10.0));
    // Equal bounds hold the gain: accepted.
    if let Estimator::AdaptiveGain {
        eta_min, eta_max, ..
    } = &mut s.estimator
    {
        *eta_max = *eta_min;
    }
    assert!(s.validate().is_ok());
}

#[test]
fn the_esos_period_rule_is_the_cores_and_names_the_axis() {
    let mut s = SlidingModeSettings::eso_smc();
    if let Estimator::Eso { bandwidth } = &mut s.estimator {
        *bandwidth = [200.0, 1000.0, 200.0].into();
    }
    // ω₀T = 0.2 and 1.0 at 1 ms: the second axis, at exactly 1/period, is refused.
    assert!(s.check_period(1e-4).is_ok());
    match s.check_period(1e-3) {
        Err(Error::InvalidParameter { field, value, .. }) => {
            assert_eq!((field, value), ("estimator.eso.bandwidth[1]", 1000.0));
        }
        other => panic!("{other:?}"),
    }
    // Without an ESO, no period is refused by it.
    assert!(SlidingModeSettings::<f64>::super_twisting()
        .check_period(10.0)
        .is_ok());
    // The f32 settings follow the same rule.
    assert!(s.cast::<f32>().check_period(1e-3).is_err());
}

#[test]
fn a_setting_that_rounds_out_of_its_interval_in_f32_is_named_by_the_f32_refusal() {
    // 1 − 1e-10 is a power in (0, 1) in f64, and 1 in f32.
    let v = Scenario {
        t_end: 0.05,
        ..Scenario::default()
    }
    .with(&Input::from(
        &json!({"controller": {"sliding_mode": {"surface": {"terminal": {
            "beta": [12.5, 12.5, 29.0], "power": 1.0 - 1e-10, "region": 1e-3
        }}}}}),
    ))
    .unwrap();
    let omnismc::scenario::AnyController::SlidingMode(c) = v.controller() else {
        panic!("not the family's controller")
    };
    assert!(matches!(c.settings().surface, Surface::Terminal { .. }));
    let why = v.f32_refusal().expect("refused in f32");
    assert!(why.contains("surface.terminal.power = 1"), "{why}");
    assert!(why.contains("(0, 1)"), "{why}");
    let e = check_precision(&[v], Precision::F32).unwrap_err();
    assert_eq!(e.field, "precision");
    assert!(e.expected.contains("surface.terminal.power"), "{e}");
    // A plain preset is not refused.
    let ok = Scenario {
        t_end: 0.05,
        ..Scenario::default()
    }
    .with(&Input::from(&json!({"controller": "terminal_smc"})))
    .unwrap();
    assert!(ok.f32_refusal().is_none());
}

#[test]
fn an_adaptive_gain_without_a_law_to_adapt_is_named_without_a_value_it_never_held() {
    let e = Scenario {
        t_end: 0.05,
        ..Scenario::default()
    }
    .with(&Input::from(&json!({"controller": {"sliding_mode": {
        "reaching": {"power_rate": {"k": [60, 60, 60], "alpha": 0.5}},
        "estimator": {"adaptive_gain": {"gamma": [1, 1, 1], "decay": [0, 0, 0], "band": 0.001,
                                        "eta_min": [1, 1, 1], "eta_max": [2, 2, 2]}}
    }}})))
    .unwrap_err();
    assert_eq!(e.field, "controller.sliding_mode.estimator.adaptive_gain");
    assert!(
        e.expected.contains("constant or exponential reaching law"),
        "{e}"
    );
    // The user gave a table, not NaN: no value is shown.
    assert_eq!(e.value, None, "{e}");
    assert!(!e.to_string().contains("nan"), "{e}");
}
