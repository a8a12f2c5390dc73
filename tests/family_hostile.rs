//! A hostile user's settings for the sliding-mode family: each refusal names the setting that
//! is wrong with the value that is wrong (the axis, not a neighbour's), in f64 and once rounded
//! to f32, and the ESO's period rule is the core's, for every caller.

use omnismc::{Error, Estimator, SlidingModeSettings};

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
