//! Helpers shared by the integration tests that measure maths against libm.

// Each test crate that includes this module uses a part of it.
#![allow(dead_code)]

pub mod lanes;

/// A small seeded generator (xorshift64*), uniform in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// `v` scaled by a factor uniform in `1 ± spread`.
    pub fn around(&mut self, v: f64, spread: f64) -> f64 {
        v * (1.0 + spread * (2.0 * self.next() - 1.0))
    }
    /// Uniform in `[−a, a)`.
    pub fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next() - 1.0)
    }
}

/// The difference of `a` from the reference `b` in units of the spacing at `b` (at least the
/// smallest subnormal).
pub fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let spacing = (f64::from_bits(b.abs().to_bits() + 1) - b.abs()).max(f64::from_bits(1));
    (a - b).abs() / spacing
}
