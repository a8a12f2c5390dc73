//! Three-vector arithmetic written out entry by entry, for the closed loop's step: over lanes
//! nalgebra's operators (`a − b`, `a + b`, `a · k`, `component_mul`, `zip_map`) were kept out
//! of line in the step loop, their vectors passed through memory (callgrind, AVX2: about 150
//! instructions an exact lane-step). Each computes what the operator computes, entry by entry
//! in the same order: the same bits.

use nalgebra::Vector3;

use crate::real::Real;

/// `a − b`.
#[inline(always)]
pub(crate) fn sub<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(a.x - b.x, a.y - b.y, a.z - b.z)
}

/// `a + b`.
#[inline(always)]
pub(crate) fn add<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(a.x + b.x, a.y + b.y, a.z + b.z)
}

/// `a ⊙ b` (nalgebra's `component_mul`).
#[inline(always)]
pub(crate) fn mul_each<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    Vector3::new(a.x * b.x, a.y * b.y, a.z * b.z)
}

/// `a · k`.
#[inline(always)]
pub(crate) fn scale<T: Real>(a: &Vector3<T>, k: T) -> Vector3<T> {
    Vector3::new(a.x * k, a.y * k, a.z * k)
}

/// Run by run, `new` where `pick` is set, `old` elsewhere.
#[inline(always)]
pub(crate) fn select<T: Real>(new: &Vector3<T>, pick: T::Mask, old: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        new.x.select(pick, old.x),
        new.y.select(pick, old.y),
        new.z.select(pick, old.z),
    )
}

#[cfg(test)]
mod tests {
    use nalgebra::{SimdPartialOrd, SimdValue, Vector3};

    use super::{add, mul_each, scale, select, sub};
    use crate::real::{F64x8, Real};

    /// Every helper equals nalgebra's operator bit for bit, in one run and over lanes.
    #[test]
    fn the_helpers_are_nalgebras_operators() {
        let a = Vector3::new(0.1, -2.5e-300, f64::MAX);
        let b = Vector3::new(0.7, 1e-17, 3.0);
        let bits = |v: Vector3<f64>| v.map(f64::to_bits);
        assert_eq!(bits(sub(&a, &b)), bits(a - b));
        assert_eq!(bits(add(&a, &b)), bits(a + b));
        assert_eq!(bits(mul_each(&a, &b)), bits(a.component_mul(&b)));
        assert_eq!(bits(scale(&a, 0.3)), bits(a * 0.3));
        let lanes = |v: Vector3<f64>| v.map(|x| F64x8::from_fn(|l| x * (l as f64 + 1.0)));
        let (la, lb) = (lanes(a), lanes(b));
        let pick = la.x.simd_gt(F64x8::splat(0.25));
        let picked = select(&la, pick, &lb);
        for l in 0..8 {
            let (x, y) = (la.extract(l), lb.extract(l));
            assert_eq!(bits(sub(&la, &lb).extract(l)), bits(x - y));
            assert_eq!(
                bits(mul_each(&la, &lb).extract(l)),
                bits(x.component_mul(&y))
            );
            let want = if pick.extract(l) { x.x } else { y.x };
            assert_eq!(picked.x.extract(l).to_bits(), want.to_bits());
        }
    }
}
