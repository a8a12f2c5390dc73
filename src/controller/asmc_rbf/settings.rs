//! The settings of [`AsmcRbf`](super::AsmcRbf): the networks' shape, Table 3 and the
//! normalised variant, the operating ranges that scale the inputs, and their validation.

use nalgebra::{Matrix3, RowVector3, SMatrix, SVector, Vector3};

use crate::error::{check, check_each, Error, Expected};
use crate::rbf::{RbfNet, MAX_LEARNING_RATE, MAX_WEIGHT};
use crate::real::{lit, to_f64, Scalar};
use crate::trajectory::Trajectory;

/// Neurons per network (Table 3: 5).
pub const NEURONS: usize = 5;
/// Inputs per network: `[eᵢ, ėᵢ, β_d,i, β̇_d,i, β̈_d,i]` (Table 3: 5).
pub const NET_INPUTS: usize = 5;

/// Network and adaptation settings of [`AsmcRbf`](super::AsmcRbf) (the sliding surface is
/// passed apart); `paper()` is Table 3.
///
/// With the `std` feature it is serde data, the table of a scenario's `[controller.asmc_rbf]`:
/// the fields by name, the matrices as rows (`centers` one row per input, `initial_weights` and
/// `input_scale` one row per net), a missing field Table 3's value, an unknown one refused, and
/// the whole checked by [`AsmcRbfSettings::validate`] as it is read (its error as serde's
/// message).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsmcRbfSettings<T> {
    /// Learning rates μ of the three nets `[W (f1 ≈ a1), V (f2 ≈ a2), Z (f3 ≈ a3)]`, ≥ 0
    /// (Table 3: 0.5 each). Units: 1/(m²/s²) of `S·β̇` per second.
    pub learning_rate: Vector3<T>,
    /// Momentum factor α, ≥ 0 (Table 3: 0.05).
    pub momentum: T,
    /// Neuron centres shared by the three nets, column `j` = `c_j` in (scaled) input units
    /// (Table 3: every entry of column j is −1, −0.5, 0, 0.5, 1).
    pub centers: SMatrix<T, NET_INPUTS, NEURONS>,
    /// Neuron widths `b_j` > 0, in (scaled) input units (Table 3: 1).
    pub widths: SVector<T, NEURONS>,
    /// Initial output weights, columns `[W, V, Z]` (Table 3: 0.5 everywhere).
    pub initial_weights: SMatrix<T, NEURONS, 3>,
    /// Per-net input scales, column `i` divides net `i`'s input vector element-wise before the
    /// activations are computed; each > 0 (the paper: 1, i.e. raw SI inputs).
    pub input_scale: SMatrix<T, NET_INPUTS, 3>,
    /// σ-modification (leakage) σ ≥ 0, a forgetting rate in 1/s: the update becomes
    /// `ΔW = μ T h g − σ T W`, which keeps the weights bounded without persistent excitation
    /// (the paper: 0).
    pub leakage: T,
    /// Projection: after each update every weight is clipped to `[−bound, bound]` (> 0;
    /// `None`: no projection, the paper).
    pub weight_bound: Option<T>,
    /// Adaptation band `s₀` (> 0, m/s; `None`: none, the paper): the gradient step of the
    /// translational nets (W, V) is scaled by `s₀ / max(s₀, ‖(S_x, S_y)‖)` and that of the
    /// rotational net (Z) by `s₀ / max(s₀, |S_φ|)`. On the sliding surface the nets learn at
    /// full rate; while the state is still reaching it (S large: a far start, a shove) the
    /// gradient, which the reaching transient and not the model error dominates, is kept from
    /// winding the weights up. See `docs/adaptation.md`.
    pub adaptation_band: Option<T>,
    /// e-modification `σₑ ≥ 0` (1/m): a leakage in proportion to the distance from the sliding
    /// surface, `ΔW −= σₑ T ‖S‖ W` (`‖(S_x, S_y)‖` for W and V, `|S_φ|` for Z, in m/s). It pulls
    /// the weights back while the state is far from the surface and vanishes on it (the paper:
    /// 0). See `docs/adaptation.md`.
    pub e_modification: T,
    /// Physical range of the estimates, `κ ≥ 1` (`None`: none, the paper). The true
    /// coefficients have known signs: `a1 ≤ 0`, `0 ≤ a2 < 1`, `a3 ≤ 0`. With `κ`, the estimates
    /// are kept in `f1 ∈ [κ·a1 − 1, 0]`, `f2 ∈ [0, 1]`, `f3 ∈ [κ·a3 − 1, 0]` (1/s, 1, 1/s; `aᵢ`
    /// from the controller's model): a net's update that would take its estimate further out
    /// of its range is discarded, and the control law uses the estimate clipped to it. See
    /// `docs/adaptation.md`.
    pub estimate_range: Option<T>,
    /// Anti-windup: the wheel input limit the actuators impose (> 0). A sample whose input
    /// exceeds it in any wheel is clipped to it and does not adapt, so that the weights do not
    /// wind up while the actuators are saturated (`None`: unlimited, the paper).
    pub input_limit: Option<T>,
}

impl<T: Scalar> AsmcRbfSettings<T> {
    /// The fields of the settings table, in the order they are written: a scenario's
    /// `controller.asmc_rbf`, the C API's `OmnismcAsmcRbfSettings` (Python's exports read them
    /// here). Not `input_limit`, which a scenario holds at its top level.
    #[cfg(feature = "std")]
    pub fn table_fields() -> &'static [&'static str] {
        data::without_input_limit()
    }

    /// Table 3 of the paper.
    pub fn paper() -> Self {
        Self {
            learning_rate: Vector3::repeat(lit(0.5)),
            momentum: lit(0.05),
            // Neuron j sits at −1 + 0.5 j on every input: −1, −0.5, 0, 0.5, 1.
            centers: SMatrix::from_fn(|_, j| lit(-1.0 + 0.5 * j as f64)),
            widths: SVector::repeat(T::one()),
            initial_weights: SMatrix::repeat(lit(0.5)),
            input_scale: SMatrix::repeat(T::one()),
            leakage: T::zero(),
            weight_bound: None,
            adaptation_band: None,
            e_modification: T::zero(),
            estimate_range: None,
            input_limit: None,
        }
    }

    /// The normalised variant: each net's inputs divided by `input_scale` (their operating
    /// ranges, so that they span the centres at ±1), weights from zero, a learning rate of 1000
    /// (the nets learn within a fraction of a second), σ-modification 0.01/s, projection
    /// onto ±100 and the estimates kept in their physical range with `κ = 5`.
    /// See `Scenario::input_ranges` for scales derived from a reference.
    pub fn normalized(input_scale: SMatrix<T, NET_INPUTS, 3>) -> Self {
        Self {
            learning_rate: Vector3::repeat(lit(1000.0)),
            initial_weights: SMatrix::zeros(),
            input_scale,
            leakage: lit(0.01),
            weight_bound: Some(lit(100.0)),
            estimate_range: Some(lit(5.0)),
            ..Self::paper()
        }
    }

    /// Operating ranges of the net inputs over `[0, t_end]` (s), column `i` for axis `i`:
    /// `[e, ė, β_d, β̇_d, β̈_d]` ranges, the scales of [`AsmcRbfSettings::normalized`] (what
    /// a scenario's `input_scale = "auto"` uses). The errors' are fixed at 1 cm (0.01 rad) and
    /// 10 cm/s (0.1 rad/s), the tracking band the controller should work in; the reference's
    /// are the largest magnitudes it takes (sampled at 2001 points; 1 where it is identically
    /// 0). Needs no `std`: firmware computes its scales as the analysis does.
    pub fn operating_ranges<R: Trajectory<T> + ?Sized>(
        reference: &R,
        t_end: T,
    ) -> SMatrix<T, NET_INPUTS, 3> {
        let mut peak = Matrix3::<T>::zeros();
        for k in 0..=2000u32 {
            let r = reference.sample(t_end * lit(f64::from(k)) / lit(2000.0));
            let sample = Matrix3::from_columns(&[r.position, r.velocity, r.acceleration]);
            peak = peak.sup(&sample.abs());
        }
        let peak = peak.map(|v| if v > lit(1e-9) { v } else { T::one() });
        SMatrix::<T, NET_INPUTS, 3>::from_rows(&[
            RowVector3::repeat(lit(0.01)),
            RowVector3::repeat(lit(0.1)),
            peak.column(0).transpose(),
            peak.column(1).transpose(),
            peak.column(2).transpose(),
        ])
    }

    /// The same settings in another precision (rounded to nearest).
    pub fn cast<U: Scalar>(&self) -> AsmcRbfSettings<U> {
        let c = |v: T| lit::<U>(to_f64(v));
        AsmcRbfSettings {
            learning_rate: self.learning_rate.map(c),
            momentum: c(self.momentum),
            centers: self.centers.map(c),
            widths: self.widths.map(c),
            initial_weights: self.initial_weights.map(c),
            input_scale: self.input_scale.map(c),
            leakage: c(self.leakage),
            weight_bound: self.weight_bound.map(c),
            adaptation_band: self.adaptation_band.map(c),
            e_modification: c(self.e_modification),
            estimate_range: self.estimate_range.map(c),
            input_limit: self.input_limit.map(c),
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), Error> {
        const RATE_NAMES: [&str; 3] = ["learning_rate[0]", "learning_rate[1]", "learning_rate[2]"];
        check_each(RATE_NAMES, &self.learning_rate, Expected::NonNegative)?;
        // Without a projection: with one (weight_bound) every step lands inside the box.
        for (rate, field) in self.learning_rate.iter().zip(RATE_NAMES) {
            if self.weight_bound.is_none() && *rate > lit(MAX_LEARNING_RATE) {
                return Err(Error::InvalidParameter {
                    field,
                    value: to_f64(*rate),
                    expected: Expected::PlausibleRate,
                });
            }
        }
        check("momentum", self.momentum, Expected::NonNegative)?;
        if self.momentum >= T::one() {
            return Err(Error::InvalidParameter {
                field: "momentum",
                value: to_f64(self.momentum),
                expected: Expected::MomentumFactor,
            });
        }
        let limit: T = lit(MAX_WEIGHT);
        // Named as a scenario writes them: row i for net i, column j for neuron j.
        for (col, names) in self
            .initial_weights
            .column_iter()
            .zip(INITIAL_WEIGHT_NAMES.iter())
        {
            for (w, field) in col.iter().zip(names.iter()) {
                check(field, *w, Expected::Finite)?;
                if w.abs() > limit {
                    return Err(Error::InvalidParameter {
                        field,
                        value: to_f64(*w),
                        expected: Expected::PlausibleWeight,
                    });
                }
            }
        }
        for (col, names) in self.input_scale.column_iter().zip(INPUT_SCALE_NAMES.iter()) {
            for (s, field) in col.iter().zip(names.iter()) {
                check(field, *s, Expected::Positive)?;
            }
        }
        check("leakage", self.leakage, Expected::NonNegative)?;
        check("e_modification", self.e_modification, Expected::NonNegative)?;
        for (field, rate) in [
            ("leakage", self.leakage),
            ("e_modification", self.e_modification),
        ] {
            if rate > lit(MAX_LEARNING_RATE) {
                return Err(Error::InvalidParameter {
                    field,
                    value: to_f64(rate),
                    expected: Expected::PlausibleLeakage,
                });
            }
        }
        if let Some(b) = self.weight_bound {
            check("weight_bound", b, Expected::Positive)?;
            if b > limit {
                return Err(Error::InvalidParameter {
                    field: "weight_bound",
                    value: to_f64(b),
                    expected: Expected::PlausibleWeight,
                });
            }
        }
        if let Some(b) = self.adaptation_band {
            check("adaptation_band", b, Expected::Positive)?;
        }
        if let Some(k) = self.estimate_range {
            check("estimate_range", k, Expected::Positive)?;
        }
        if let Some(u) = self.input_limit {
            check("input_limit", u, Expected::Positive)?;
        }
        RbfNet::new(self.centers, self.widths).map(|_| ())
    }
}

impl<T: Scalar> Default for AsmcRbfSettings<T> {
    fn default() -> Self {
        Self::paper()
    }
}

/// The initial weights' names, `initial_weights[i][j]` for neuron `j` of net `i`.
pub const INITIAL_WEIGHT_NAMES: [[&str; NEURONS]; 3] = [
    [
        "initial_weights[0][0]",
        "initial_weights[0][1]",
        "initial_weights[0][2]",
        "initial_weights[0][3]",
        "initial_weights[0][4]",
    ],
    [
        "initial_weights[1][0]",
        "initial_weights[1][1]",
        "initial_weights[1][2]",
        "initial_weights[1][3]",
        "initial_weights[1][4]",
    ],
    [
        "initial_weights[2][0]",
        "initial_weights[2][1]",
        "initial_weights[2][2]",
        "initial_weights[2][3]",
        "initial_weights[2][4]",
    ],
];
/// The input scales' names, `input_scale[i][k]` for input `k` of net `i`.
pub const INPUT_SCALE_NAMES: [[&str; NET_INPUTS]; 3] = [
    [
        "input_scale[0][0]",
        "input_scale[0][1]",
        "input_scale[0][2]",
        "input_scale[0][3]",
        "input_scale[0][4]",
    ],
    [
        "input_scale[1][0]",
        "input_scale[1][1]",
        "input_scale[1][2]",
        "input_scale[1][3]",
        "input_scale[1][4]",
    ],
    [
        "input_scale[2][0]",
        "input_scale[2][1]",
        "input_scale[2][2]",
        "input_scale[2][3]",
        "input_scale[2][4]",
    ],
];

/// An [`AsmcRbfSettings`] as serde data: the one reader and writer of its table, which a
/// scenario's `[controller.asmc_rbf]` uses too (with its `input_scale` and without
/// `input_limit`, see `scenario::AsmcRbfSpec`).
#[cfg(feature = "std")]
pub(crate) mod data {
    use core::fmt;
    use core::marker::PhantomData;

    use nalgebra::{SMatrix, SVector, Vector3};
    use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
    use serde::ser::SerializeStruct;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    use super::{AsmcRbfSettings, NEURONS};
    use crate::real::Scalar;

    /// The fields of the table, in the order they are written; `input_limit` last, the one a
    /// scenario's table does not have (its limit is the scenario's `input_limit`).
    pub(crate) static FIELDS: [&str; 12] = [
        "learning_rate",
        "momentum",
        "centers",
        "widths",
        "initial_weights",
        "input_scale",
        "leakage",
        "weight_bound",
        "adaptation_band",
        "e_modification",
        "estimate_range",
        "input_limit",
    ];

    /// Every field but `input_limit`: the table of a scenario's controller.
    pub(crate) fn without_input_limit() -> &'static [&'static str] {
        FIELDS.split_last().map_or(&[], |(_, rest)| rest)
    }

    /// A matrix whose column `i` belongs to net `i` as rows, row `i` for net `i`.
    pub(crate) fn net_rows<T: Scalar, const R: usize>(m: &SMatrix<T, R, 3>) -> [[T; R]; 3] {
        core::array::from_fn(|i| {
            core::array::from_fn(|k| m.get((k, i)).copied().unwrap_or(T::zero()))
        })
    }

    /// The matrix of [`net_rows`] back: column `i` is row `i`.
    pub(crate) fn from_net_rows<T: Scalar, const R: usize>(rows: &[[T; R]; 3]) -> SMatrix<T, R, 3> {
        SMatrix::from_fn(|k, i| {
            rows.get(i)
                .and_then(|r| r.get(k))
                .copied()
                .unwrap_or(T::zero())
        })
    }

    /// A field's name, one of the list (else serde's unknown-field error, at that key).
    pub(crate) struct Key(pub(crate) &'static [&'static str]);

    impl<'de> DeserializeSeed<'de> for Key {
        type Value = &'static str;
        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
            d.deserialize_identifier(self)
        }
    }

    impl Visitor<'_> for Key {
        type Value = &'static str;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("field identifier")
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<&'static str, E> {
            let known = self.0.iter().copied().find(|name| *name == v);
            known.ok_or_else(|| E::unknown_field(v, self.0))
        }
    }

    impl<T: Scalar> AsmcRbfSettings<T> {
        /// Reads the value of the field `key` (one of [`FIELDS`]) from `map` into `self`.
        pub(crate) fn read<'de, A: MapAccess<'de>>(
            &mut self,
            key: &str,
            map: &mut A,
        ) -> Result<(), A::Error>
        where
            T: Deserialize<'de>,
        {
            match key {
                "learning_rate" => self.learning_rate = Vector3::from(map.next_value::<[T; 3]>()?),
                "momentum" => self.momentum = map.next_value()?,
                "centers" => {
                    let rows: [[T; NEURONS]; super::NET_INPUTS] = map.next_value()?;
                    self.centers = SMatrix::from_fn(|k, j| {
                        rows.get(k)
                            .and_then(|r| r.get(j))
                            .copied()
                            .unwrap_or(T::zero())
                    });
                }
                "widths" => self.widths = SVector::from(map.next_value::<[T; NEURONS]>()?),
                "initial_weights" => self.initial_weights = from_net_rows(&map.next_value()?),
                "input_scale" => self.input_scale = from_net_rows(&map.next_value()?),
                "leakage" => self.leakage = map.next_value()?,
                "weight_bound" => self.weight_bound = map.next_value()?,
                "adaptation_band" => self.adaptation_band = map.next_value()?,
                "e_modification" => self.e_modification = map.next_value()?,
                "estimate_range" => self.estimate_range = map.next_value()?,
                "input_limit" => self.input_limit = map.next_value()?,
                _ => {
                    map.next_value::<de::IgnoredAny>()?;
                }
            }
            Ok(())
        }

        /// Writes every field but `input_limit` into `out`, `input_scale` as given.
        pub(crate) fn write<M: SerializeStruct>(
            &self,
            out: &mut M,
            input_scale: &impl Serialize,
        ) -> Result<(), M::Error>
        where
            T: Serialize,
        {
            let [learning_rate] = self.learning_rate.data.0;
            let [widths] = self.widths.data.0;
            let centers: [[T; NEURONS]; super::NET_INPUTS] = core::array::from_fn(|k| {
                core::array::from_fn(|j| self.centers.get((k, j)).copied().unwrap_or(T::zero()))
            });
            out.serialize_field("learning_rate", &learning_rate)?;
            out.serialize_field("momentum", &self.momentum)?;
            out.serialize_field("centers", &centers)?;
            out.serialize_field("widths", &widths)?;
            out.serialize_field("initial_weights", &net_rows(&self.initial_weights))?;
            out.serialize_field("input_scale", input_scale)?;
            out.serialize_field("leakage", &self.leakage)?;
            out.serialize_field("weight_bound", &self.weight_bound)?;
            out.serialize_field("adaptation_band", &self.adaptation_band)?;
            out.serialize_field("e_modification", &self.e_modification)?;
            out.serialize_field("estimate_range", &self.estimate_range)
        }
    }

    impl<T: Scalar + Serialize> Serialize for AsmcRbfSettings<T> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut out = s.serialize_struct("AsmcRbfSettings", FIELDS.len())?;
            self.write(&mut out, &net_rows(&self.input_scale))?;
            out.serialize_field("input_limit", &self.input_limit)?;
            out.end()
        }
    }

    impl<'de, T: Scalar + Deserialize<'de>> Deserialize<'de> for AsmcRbfSettings<T> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct Table<T>(PhantomData<T>);
            impl<'de, T: Scalar + Deserialize<'de>> Visitor<'de> for Table<T> {
                type Value = AsmcRbfSettings<T>;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    f.write_str("struct AsmcRbfSettings")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                    let mut settings = AsmcRbfSettings::paper();
                    while let Some(key) = map.next_key_seed(Key(&FIELDS))? {
                        settings.read(key, &mut map)?;
                    }
                    settings.validate().map_err(de::Error::custom)?;
                    Ok(settings)
                }
            }
            d.deserialize_struct("AsmcRbfSettings", &FIELDS, Table(PhantomData))
        }
    }
}
