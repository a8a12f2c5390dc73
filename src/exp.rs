//! The crate's `f64` exponential: table-driven and branch-free, the same arithmetic in a single
//! run and in every lane, so that the lanes vectorise it and stay bit-identical to single runs.
//!
//! libm's `exp` is a function call with branches: the lanes can only call it lane by lane, and
//! then it dominates a lane-step (docs/benchmarks.md). This one is the algorithm of glibc's and
//! musl's `exp` (ARM's optimized-routines: `x = (k/N) ln 2 + r` with `N = 128`, `2^(k/N)` from
//! a table, a degree-5 polynomial for `exp(r)` on `|r| ≤ ln 2 / 256`, the published
//! coefficients), written without fused multiply-adds (plain IEEE products and sums give the
//! same result on every target and in every vector width) and, for normal results, without
//! branches: the power of two is added to the table entry's exponent bits, off the polynomial's
//! dependency chain. Subnormal and infinite results take a cold path. A table entry's two
//! values are one 16-byte entry (`exp::TABLE`), which no gather instruction loads whole, so
//! that over lanes the compiler reads each lane's entry with scalar loads (two 8-byte ones, as
//! LLVM does it) instead of two gathers; `tests/python/test_no_gathers.py` is what enforces it
//! (docs/architecture.md, "No gathers").
//!
//! Accuracy, measured by the tests against the platform's libm over the whole domain: within
//! [`EXP_ULP`] ulp (0.51 ulp from the correctly rounded value, as published, for normal
//! results); subnormal results are rounded twice, within one unit of the smallest subnormal.

// The constants are the published ones, digit for digit, and the table is generated (its
// entry 64 is √2, as it should be).
#![allow(
    clippy::excessive_precision,
    clippy::unreadable_literal,
    clippy::approx_constant
)]
// Indices are masked to the table's length: in bounds by construction.
#![allow(clippy::indexing_slicing)]

/// The largest difference of [`exp`] from libm's `exp`, in ulp (subnormal results: in units of
/// the smallest subnormal), as the tests measure it.
pub const EXP_ULP: f64 = 1.0;

/// `1.5 · 2⁵²`: adding it rounds to an integer (ties to even) held in the low mantissa bits.
pub(crate) const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Table entries per octave.
const N: usize = 128;

/// Below this `|x|`, `e^x` is a normal number and [`exp_normal`] applies.
pub const NORMAL: f64 = 708.3;

/// `e^x` for `f64`: see the [module documentation](self). `exp(0) = 1` exactly; NaN in, NaN
/// out; below −746, 0; above 709.8, ∞.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if x.abs() < NORMAL {
        exp_normal(x)
    } else {
        exp_outside(x)
    }
}

/// [`exp`] for `|x| <` [`NORMAL`], without a branch (so that the lanes vectorise it); any other
/// argument gives an unspecified value, never a panic.
#[inline(always)]
pub fn exp_normal(x: f64) -> f64 {
    let (k, scale_bits, t) = reduce(x);
    // s = 2^m SCALE[j] by adding m to the exponent bits: k << 45 = (m << 52) + (j << 45), and
    // the table entry has j << 45 taken off.
    let s = f64::from_bits(scale_bits.wrapping_add((k as u64) << 45));
    s + s * t
}

/// [`exp`] for `|x| ≥` [`NORMAL`] and NaN: subnormal results (rounded twice), ∞, 0.
#[cold]
#[inline(never)]
fn exp_outside(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > 709.8 {
        return f64::INFINITY;
    }
    if x < -746.0 {
        return 0.0;
    }
    let (k, scale_bits, t) = reduce(x);
    let j = (k as u64 & (N as u64 - 1)) << 45;
    // 2^m in two steps, m = m₁ + m₂ with m₁ in [−1000, 1000], m₂ = m − m₁ in [−77, 24]: the
    // first product is normal and exact, the last rounds once (to a subnormal, or to ∞).
    let m = k >> N.trailing_zeros();
    let m1 = m.clamp(-1000, 1000);
    let pow2 = |e: i64| f64::from_bits(((e + 1023) as u64) << 52);
    let s = f64::from_bits(scale_bits.wrapping_add(j)) * pow2(m1);
    (s + s * t) * pow2(m - m1)
}

/// `e^x` for `f32` lanes, in `f32` throughout and without a branch or a table, so that eight
/// lanes fill one AVX2 register and no gather is needed: Cephes' `expf` (`x = k ln 2 + r`, `|r| ≤
/// ln 2 / 2`, its degree-7 polynomial for `e^r` and its coefficients), written without fused
/// multiply-adds, so that every instruction set gives the same bits. `2^k` is applied in two
/// factors, so that subnormal results (rounded twice) and overflow to ∞ come out of the same
/// arithmetic. NaN in, NaN out; below −104, 0; above 88.73, ∞. Within [`EXPF_ULP`] ulp of
/// libm's `expf` (tests).
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    const LOG2E: f32 = core::f32::consts::LOG2_E;
    /// `1.5 · 2²³`: adding it rounds to an integer held in the low mantissa bits.
    const ROUNDER_F32: f32 = 12_582_912.0;
    /// `ln 2` in two parts; the high one has 9 significant bits, so `k · LN2_HI` is exact.
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    const P: [f32; 6] = [
        1.987_569_1e-4,
        1.398_199_9e-3,
        8.333_452e-3,
        4.166_579_6e-2,
        1.666_666_5e-1,
        5.000_000_1e-1,
    ];
    // Beyond [−104, 89] the result is 0 or ∞ anyway; the clamp keeps k small (NaN stays NaN).
    let y = x.clamp(-104.0, 89.0);
    let kr = y * LOG2E + ROUNDER_F32;
    let kd = kr - ROUNDER_F32;
    let k = (kr.to_bits() as i32).wrapping_sub(ROUNDER_F32.to_bits() as i32);
    let r = (y - kd * LN2_HI) - kd * LN2_LO;
    let p = P.iter().skip(1).fold(P[0], |p, c| p * r + *c);
    let e = p * (r * r) + r + 1.0;
    // 2^k = 2^k₁ 2^k₂ with both factors normal: k₁ in [−126, 127], k₂ = k − k₁ in [−24, 1].
    let k1 = k.clamp(-126, 127);
    let pow2 = |m: i32| f32::from_bits((m.wrapping_add(127) as u32) << 23);
    let out = (e * pow2(k1)) * pow2(k.wrapping_sub(k1).clamp(-126, 127));
    if x.is_nan() {
        x
    } else {
        out
    }
}

/// The largest difference of [`exp_f32`] from libm's `expf`, in ulp (subnormal results: in
/// units of the smallest subnormal), as the tests measure it (1 ulp at worst over every 13th
/// `f32` in [−110, 90], 172 million arguments).
pub const EXPF_ULP: f64 = 1.0;

/// `x = k ln 2 / N + r` with `k` the nearest integer to `x N / ln 2` and `|r| ≤ ln 2 / 256`;
/// returns `k`, [`SCALE_BITS`]`[j]` for `j = k mod N` and `t = TAIL[j] + (e^r − 1)`, so that
/// `e^x ≈ 2^(k/N) (1 + t)`. Valid for `|x| < 2⁴³`.
#[inline(always)]
fn reduce(x: f64) -> (i64, u64, f64) {
    /// `N / ln 2`.
    const INV_LN2_N: f64 = 184.6649652337873;
    /// `−ln 2 / N` in two parts; the high one has 36 significant bits, so `k · NEG_LN2_HI_N`
    /// is exact for every `|k| < 2¹⁷`.
    const NEG_LN2_HI_N: f64 = -0.005415212348111709;
    const NEG_LN2_LO_N: f64 = -1.2864023111638346e-14;
    /// `e^r − 1 − r ≈ r² (C2 + r C3) + r⁴ (C4 + r C5)` (absolute error below 2⁻⁶⁵).
    const C2: f64 = 0.49999999999996786;
    const C3: f64 = 0.16666666666665886;
    const C4: f64 = 0.0416666808410674;
    const C5: f64 = 0.008333335853059549;
    let kr = x * INV_LN2_N + ROUNDER;
    let kd = kr - ROUNDER;
    // k as a two's-complement integer from the rounder's mantissa.
    let k = (kr.to_bits() as i64).wrapping_sub(ROUNDER.to_bits() as i64);
    // x − k ln 2 / N: the first difference is exact (Sterbenz), the second carries the rest.
    let r = (x + kd * NEG_LN2_HI_N) + kd * NEG_LN2_LO_N;
    let r2 = r * r;
    let (scale_bits, tail) = entry((k as usize) & (N - 1));
    let t = tail + r + r2 * (C2 + r * C3) + r2 * r2 * (C4 + r * C5);
    (k, scale_bits, t)
}

/// [`SCALE_BITS`]`[j]` and [`TAIL`]`[j]`, read as one 16-byte entry of [`TABLE`]: no gather
/// instruction loads 16 bytes an element, so over lanes the compiler reads each lane's entry
/// with scalar loads (a gather of two 8-byte tables cost ~27 cycles on some AVX-512 hosts;
/// the gather guard test checks the compiler's choice), and a single run reads both halves
/// from one cache line.
#[inline(always)]
fn entry(j: usize) -> (u64, f64) {
    let e = TABLE[j];
    (e as u64, f64::from_bits((e >> 64) as u64))
}

/// Entry `j`: [`SCALE_BITS`]`[j]` in the low 64 bits, the bits of [`TAIL`]`[j]` in the high.
pub(crate) static TABLE: [u128; N] = {
    let mut table = [0; N];
    let mut j = 0;
    while j < N {
        table[j] = SCALE_BITS[j] as u128 | (TAIL[j].to_bits() as u128) << 64;
        j += 1;
    }
    table
};

/// The bits of [`SCALE`]`[j]` less `j << 45` (see [`exp_normal`]).
const SCALE_BITS: [u64; N] = {
    let mut bits = [0; N];
    let mut j = 0;
    while j < N {
        bits[j] = SCALE[j].to_bits().wrapping_sub((j as u64) << 45);
        j += 1;
    }
    bits
};

/// `2^(j/N)` rounded to the nearest `f64`, `j = 0 … N − 1`. Generated with Python's `decimal`
/// at 60 digits: `v = Decimal(2) ** (Decimal(j) / 128)`, `SCALE[j] = float(v)`, `TAIL[j] =
/// float(v / Decimal(SCALE[j]) - 1)` (the tests check the result against libm's `exp`).
#[rustfmt::skip]
const SCALE: [f64; N] = [
    1.0, 1.0054299011128027, 1.0108892860517005, 1.016378314910953, 1.0218971486541166,
    1.0274459491187637, 1.0330248790212284, 1.0386341019613787, 1.0442737824274138,
    1.0499440858006872, 1.0556451783605572, 1.061377227289262, 1.0671404006768237,
    1.0729348675259756, 1.0787607977571199, 1.0846183622133092, 1.0905077326652577,
    1.0964290818163769, 1.102382583307841, 1.1083684117236787, 1.1143867425958924,
    1.1204377524096067, 1.1265216186082418, 1.1326385195987192, 1.1387886347566916,
    1.1449721444318042, 1.1511892299529827, 1.1574400736337511, 1.1637248587775775,
    1.1700437696832502, 1.1763969916502812, 1.182784710984341, 1.189207115002721,
    1.1956643920398273, 1.202156731452703, 1.2086843236265816, 1.215247359980469,
    1.2218460329727576, 1.22848053610687, 1.2351510639369334, 1.241857812073484, 1.2486009771892048,
    1.255380757024691, 1.2621973503942507, 1.2690509571917332, 1.275941778396392,
    1.2828700160787783, 1.2898358734066657, 1.2968395546510096, 1.3038812651919358,
    1.3109612115247644, 1.318079601266064, 1.3252366431597413, 1.3324325470831615,
    1.339667524053303, 1.3469417862329458, 1.3542555469368927, 1.3616090206382248,
    1.3690024229745905, 1.3764359707545302, 1.383909881963832, 1.3914243757719262,
    1.3989796725383112, 1.4065759938190154, 1.4142135623730951, 1.4218926021691656,
    1.42961333839197, 1.4373759974489824, 1.4451808069770467, 1.4530279958490526, 1.460917794180647,
    1.4688504333369818, 1.4768261459394993, 1.4848451658727524, 1.4929077282912648,
    1.5010140696264256, 1.5091644275934228, 1.5173590411982147, 1.5255981507445384,
    1.533881997840956, 1.5422108254079407, 1.550584877685, 1.559004400237837, 1.567469639965553,
    1.5759808451078865, 1.5845382652524937, 1.593142151342267, 1.6017927556826934,
    1.6104903319492543, 1.6192351351948637, 1.6280274218573478, 1.6368674497669644,
    1.645755478153965, 1.6546917676561943, 1.6636765803267364, 1.6727101796415966,
    1.681792830507429, 1.6909247992693053, 1.7001063537185235, 1.709337763100463, 1.718619298122478,
    1.7279512309618377, 1.7373338352737062, 1.746767386199169, 1.7562521603732995,
    1.7657884359332727, 1.7753764925265212, 1.785016611318935, 1.7947090750031072,
    1.804454167806624, 1.8142521755003989, 1.8241033854070534, 1.8340080864093424,
    1.843966568958626, 1.8539791250833855, 1.864046048397789, 1.8741676341103, 1.8843441790323345,
    1.8945759815869656, 1.9048633418176741, 1.9152065613971474, 1.925605943636125,
    1.9360617934922943, 1.9465744175792332, 1.9571441241754002, 1.9677712232331759,
    1.978456026387951, 1.9891988469672663,
];
/// `2^(j/N) / SCALE[j] − 1` rounded to the nearest `f64`: what the rounding of `SCALE[j]` lost, relative.
#[rustfmt::skip]
const TAIL: [f64; N] = [
    0.0, 9.447885451727066e-17, -1.507066976926039e-17, -5.679155082825012e-17,
    4.9997448722726326e-17, -4.823683599994895e-17, 7.357846871247418e-18, 5.773230223741951e-17,
    8.189317638195515e-17, 5.326891139980878e-17, 1.6665881442326747e-18, -1.128113245461828e-17,
    -7.402825309426177e-17, -3.578659767309563e-18, -6.170654745608695e-17, 2.919139999949279e-17,
    -2.7939114859515733e-17, -5.399285355184285e-17, 4.776959425256223e-17, -7.927701432338473e-17,
    9.341710609905046e-17, -5.534520675707472e-17, 4.585670326662351e-17, 2.8582430411116143e-17,
    7.826573258636076e-17, 4.053626906769216e-17, 2.823784425951061e-17, -7.882802262487991e-17,
    3.2904726646008416e-17, -1.5792094703347882e-18, 4.721368121170128e-17, 1.3045277096919659e-17,
    3.3484623336251524e-17, 3.8611199774925664e-17, 5.527550048505249e-17, -3.927184172445234e-17,
    -6.346552106729483e-17, -8.684417614865944e-17, -1.5456342819397733e-17, -8.70763476495455e-17,
    3.750854201303127e-17, -6.616854503526488e-17, -5.346099009198751e-18, -2.443726321015018e-17,
    2.1023049675215714e-18, 7.771067937501065e-17, 1.3357510088834541e-17, 6.938291696959204e-17,
    1.9572585293112036e-17, 6.632256961675804e-17, -5.478069123926778e-17, -4.140839310392624e-17,
    -2.1571477251208752e-17, -3.8287766552120535e-17, 6.663804589232195e-17, 2.3936187400285282e-17,
    5.68648095791174e-17, 1.1264523354521684e-18, 7.007875046906994e-17, -5.0119214278381254e-17,
    -4.8923067513522756e-17, -3.5260089953269434e-17, -6.872303720902018e-17, 5.001446664133532e-18,
    -6.835808657661922e-17, -1.1307344092910212e-17, -8.416011634717156e-18,
    -2.9247977035436566e-17, -2.092304381843353e-17, -3.9778645875427124e-17,
    -3.833464968654295e-17, 5.763611164480894e-17, -2.3591094770850053e-17, 7.260074661098575e-17,
    9.50689710108796e-18, -4.272956133839906e-17, -6.735219232374683e-17, -2.8396044410430936e-17,
    -7.226635472101257e-17, 5.786121003395918e-17, 5.1548301170786783e-17, -9.416257568878152e-18,
    2.4253985766689806e-17, -6.604314051707707e-17, -6.432131775424189e-18, -1.2204007601863921e-17,
    -6.336161863401293e-17, -3.7800879246373815e-17, 1.5341410053603723e-17, 1.2932855580427452e-17,
    -4.123367330661149e-17, 4.703083974463456e-17, -6.152602891550265e-17, 5.827849326195279e-17,
    3.540948262646183e-17, -3.2741571320938764e-17, 4.875160526227062e-17, -5.718569790077838e-17,
    -4.719539664590972e-18, -5.773451958805706e-17, -1.0772487078934056e-17, -6.221808618533911e-17,
    1.821405440362259e-17, -6.155536546227639e-17, 1.685487290628973e-17, 5.3581249177694816e-17,
    3.621615935336894e-17, 8.588379527574144e-18, 1.01562190116415e-17, -2.869134889187244e-17,
    -5.495118966122005e-17, -5.56965572431627e-17, 1.790126907604513e-17, -3.2211766346200164e-17,
    5.265370768556274e-17, 3.5089866402403033e-17, -3.266924100901318e-17, -4.3657593008079375e-17,
    1.7963932659833022e-17, 3.4300925275214166e-17, -5.545065618639427e-17, -5.149009745457733e-17,
    5.336805878514151e-17, 3.498978661192973e-17, 4.5784915277060095e-17, -5.241934575393899e-17,
    2.0414278897578303e-17, 4.124842848606488e-18,
];
