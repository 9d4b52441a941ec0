//! The only source of randomness: one ChaCha8 stream per (seed, replica), and the
//! few deviates the engine draws from it.
//!
//! Every deviate is built here from raw 32- and 64-bit words, so the values a seed
//! produces depend only on `rand_chacha` (pinned) and on this file, never on the
//! implementation of `rand`'s distributions. Transcendental functions go through
//! the pure-Rust `libm` crate, so the stream of deviates is the same on every
//! platform, compiler flag and build profile.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Version of the random stream and of what the engine draws from it: raise it with
/// every change that alters a digest (CONTRIBUTING.md), so that checkpoints of an
/// older build are refused instead of resumed into different numbers.
pub const STREAM_VERSION: u32 = 5;

/// The generator type of every replica.
pub type Stream = ChaCha8Rng;

/// The stream of replica `replica` of a run seeded with `seed`.
///
/// The 64-bit seed is expanded to the 256-bit ChaCha key by `seed_from_u64`
/// (PCG32 expansion, as documented by `rand_core`); the replica index selects
/// the ChaCha stream (the 64-bit nonce), so replicas never share key-stream words.
pub fn replica_stream(seed: u64, replica: u64) -> Stream {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(replica);
    rng
}

/// A second stream of the same replica, for draws that must not shift the main
/// stream: the initial spins of rough particles, so that a rough run at α_t = −1
/// draws exactly what the smooth run draws. Its ChaCha stream number has the top
/// bit set, which no replica index (< 2⁶³) reaches.
pub fn auxiliary_stream(main: &Stream) -> Stream {
    let mut rng = ChaCha8Rng::from_seed(main.get_seed());
    rng.set_stream(main.get_stream() | (1 << 63));
    rng
}

const TWO_POW_M53: f64 = 1.0 / (1u64 << 53) as f64;
const TWO_POW_M52: f64 = 1.0 / (1u64 << 52) as f64;
const TWO_POW_M32: f64 = 1.0 / (1u64 << 32) as f64;
const TWO_POW_M31: f64 = 1.0 / (1u64 << 31) as f64;
const TWO_POW_M24: f64 = 1.0 / (1u64 << 24) as f64;
const TWO_POW_M23: f64 = 1.0 / (1u64 << 23) as f64;

/// Uniform on [0, 1) with 53 random bits.
#[inline(always)]
pub fn uniform(rng: &mut Stream) -> f64 {
    (rng.next_u64() >> 11) as f64 * TWO_POW_M53
}

/// Uniform on the open interval (0, 1) from one 32-bit word, for the tests of the hot
/// loop against a probability (acceptance of a candidate, a ziggurat wedge): half the
/// random words of [`uniform`], and a probability is resolved to 2⁻³², far below
/// any statistical error a run can reach.
#[inline(always)]
pub fn uniform32(rng: &mut Stream) -> f64 {
    (rng.next_u32() as f64 + 0.5) * TWO_POW_M32
}

/// Uniform on the open interval (−1, 1) from one 32-bit word, symmetric about 0 (the
/// sine of the 2D impact angle).
#[inline(always)]
pub fn symmetric32(rng: &mut Stream) -> f64 {
    symmetric_from_bits(rng.next_u32())
}

/// Two independent uniforms on (−1, 1) from the halves of one 64-bit word (a point
/// of the square, for the 3D impact direction).
#[inline(always)]
pub fn symmetric32_pair(rng: &mut Stream) -> (f64, f64) {
    let word = rng.next_u64();
    (symmetric_from_bits((word >> 32) as u32), symmetric_from_bits(word as u32))
}

/// Maps a 32-bit word to the cell midpoints of (−1, 1), symmetric about 0.
#[inline(always)]
fn symmetric_from_bits(bits: u32) -> f64 {
    (bits as f64 + 0.5) * TWO_POW_M31 - 1.0
}

/// Uniform on the open interval (0, 1) with 52 random bits: safe as the argument of
/// a logarithm ((2⁵² − 1 + 1/2)·2⁻⁵² = 1 − 2⁻⁵³ is exact, so 1 is never reached).
#[inline(always)]
pub fn uniform_open(rng: &mut Stream) -> f64 {
    ((rng.next_u64() >> 12) as f64 + 0.5) * TWO_POW_M52
}

/// Exact uniform index in [0, n) from a 32-bit word (Lemire 2019, "Fast random
/// integer generation in an interval"), drawing a fresh word on the rare rejection.
#[inline(always)]
fn index_from(mut word: u32, n: u32, rng: &mut Stream) -> u32 {
    let mut m = word as u64 * n as u64;
    if (m as u32) < n {
        let threshold = n.wrapping_neg() % n;
        while (m as u32) < threshold {
            word = (rng.next_u64() >> 32) as u32;
            m = word as u64 * n as u64;
        }
    }
    (m >> 32) as u32
}

/// An exact uniform index in [0, n), n ≥ 1, from one 32-bit word in the common case.
#[inline(always)]
pub fn index(rng: &mut Stream, n: u32) -> u32 {
    let word = rng.next_u32();
    index_from(word, n, rng)
}

/// A uniformly chosen ordered pair of distinct indices in [0, n), n ≥ 2, from one word
/// in the common case.
#[inline(always)]
pub fn distinct_pair(rng: &mut Stream, n: u32) -> (usize, usize) {
    let word = rng.next_u64();
    let i = index_from((word >> 32) as u32, n, rng);
    let mut j = index_from(word as u32, n - 1, rng);
    if j >= i {
        j += 1;
    }
    (i as usize, j as usize)
}

/// Gamma(shape, 1) deviate for shape ≥ 1 (Marsaglia & Tsang, ACM TOMS 26(3), 2000):
/// with d = shape − 1/3, c = 1/√(9d), x ~ N(0,1), v = (1 + cx)³, accept dv when
/// ln u < x²/2 + d − dv + d ln v. Exact; about one normal and one uniform per draw.
/// The sum of k standard exponentials is Gamma(k, 1).
pub fn gamma(rng: &mut Stream, shape: f64) -> f64 {
    debug_assert!(shape >= 1.0);
    let d = shape - 1.0 / 3.0;
    let c = 1.0 / (9.0 * d).sqrt();
    loop {
        let x = normal(rng);
        let v = 1.0 + c * x;
        if v <= 0.0 {
            continue;
        }
        let v = v * v * v;
        let u = uniform_open(rng);
        if libm::log(u) < 0.5 * x * x + d - d * v + d * libm::log(v) {
            return d * v;
        }
    }
}

// NORMAL_X, NORMAL_F, EXP_X, EXP_F: layer tables computed by build.rs with `libm`.
include!(concat!(env!("OUT_DIR"), "/ziggurat_tables.rs"));

const NORMAL_R: f64 = 3.654_152_885_361_009;
const EXP_R: f64 = 7.697_117_470_131_05;

/// One draw of a 256-layer ziggurat for a monotone decreasing density f on [0, ∞)
/// (Marsaglia & Tsang, J. Stat. Softw. 5(8), 2000; the one-word variant of Doornik,
/// "An improved ziggurat method", 2005, as in `rand_distr`): the low 8 bits of a
/// 32-bit word pick the layer, its high 24 bits the abscissa. `x[0] = v/f(r)` (the
/// base strip with its tail), `x[1] = r`, `x[i+1] = f⁻¹(v/x[i] + f(x[i]))` (equal
/// areas v), `x[256] = 0`. Returns `Err(u)` for the base strip's tail, which the
/// caller samples.
///
/// Why 24 bits are enough: within a layer the abscissa takes the 2²⁴ cell midpoints
/// (k + ½)·2⁻²⁴ of (0, 1) (of (−1, 1), (2k + 1)·2⁻²⁴ − 1, symmetric about 0 and never
/// 0) instead of a continuum. A layer's second moment is then low by a relative
/// 2⁻⁴⁸ at most (midpoint rule), its split between rectangle and wedge is off by at
/// most half a cell, and the distribution function at any point by at most half a
/// cell's mass (2⁻²⁵ of 2⁻⁸) in each of the 256 layers: the Kolmogorov distance to
/// the exact law is ≤ 2⁻²⁵ ≈ 3·10⁻⁸, far below the statistical error of any
/// probability a run of this crate measures (≥ 10⁻⁶). One 32-bit word per deviate
/// instead of a 64-bit one halves the random words of the lazy kicks (measured:
/// benches/README.md).
#[inline(always)]
fn ziggurat(
    rng: &mut Stream,
    symmetric: bool,
    x: &[f64; 257],
    f: &[f64; 257],
    density: impl Fn(f64) -> f64,
) -> Result<f64, f64> {
    loop {
        let bits = rng.next_u32();
        let i = (bits & 0xff) as usize;
        let cell = (bits >> 8) as f64 + 0.5;
        let u = if symmetric { cell * TWO_POW_M23 - 1.0 } else { cell * TWO_POW_M24 };
        let z = u * x[i];
        if z.abs() < x[i + 1] {
            return Ok(z);
        }
        if i == 0 {
            return Err(u);
        }
        if f[i + 1] + (f[i] - f[i + 1]) * uniform32(rng) < density(z) {
            return Ok(z);
        }
    }
}

/// Standard normal deviate N(0, 1) by the 256-layer ziggurat.
#[inline(always)]
pub fn normal(rng: &mut Stream) -> f64 {
    match ziggurat(rng, true, &NORMAL_X, &NORMAL_F, |z| libm::exp(-0.5 * z * z)) {
        Ok(z) => z,
        Err(u) => normal_tail(rng, u),
    }
}

/// Standard exponential deviate Exp(1) by the 256-layer ziggurat.
#[inline(always)]
pub fn exponential(rng: &mut Stream) -> f64 {
    match ziggurat(rng, false, &EXP_X, &EXP_F, |z| libm::exp(-z)) {
        Ok(z) => z,
        // Memoryless tail: r + Exp(1).
        Err(_) => EXP_R - libm::log(uniform_open(rng)),
    }
}

/// Normal tail beyond r (Marsaglia 1964), the sign taken from the layer's u.
#[cold]
fn normal_tail(rng: &mut Stream, u: f64) -> f64 {
    loop {
        let x = libm::log(uniform_open(rng)) / NORMAL_R;
        let y = libm::log(uniform_open(rng));
        if -2.0 * y >= x * x {
            return if u < 0.0 { x - NORMAL_R } else { NORMAL_R - x };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moments of n deviates: mean, variance, skewness, excess kurtosis.
    fn moments(n: usize, mut draw: impl FnMut() -> f64) -> [f64; 4] {
        let xs: Vec<f64> = (0..n).map(|_| draw()).collect();
        let m = xs.iter().sum::<f64>() / n as f64;
        let c = |k: i32| xs.iter().map(|x| (x - m).powi(k)).sum::<f64>() / n as f64;
        let var = c(2);
        [m, var, c(3) / var.powf(1.5), c(4) / (var * var) - 3.0]
    }

    #[test]
    fn ziggurat_tables_close_at_the_top() {
        // The recursion must end at the mode: the last layer is where f reaches 1,
        // and the layer areas v/x[i] + f(x[i]) of the last step must be ≈ 1.
        for (x, f) in [(&NORMAL_X, &NORMAL_F), (&EXP_X, &EXP_F)] {
            assert!(x[255] > 0.0 && x[255] < 0.3, "x[255] = {}", x[255]);
            assert_eq!(f[256], 1.0);
            assert!((f[255] + (x[0] * f[1]) / x[255] - 1.0).abs() < 1e-9, "top layer area mismatch");
        }
    }

    /// Standard errors of the sample moments of a normal law with n draws:
    /// mean 1/√n, variance √(2/n), skewness √(6/n), excess kurtosis √(24/n).
    #[test]
    fn normal_moments() {
        let n = 2_000_000;
        let mut rng = replica_stream(7, 0);
        let [m, v, s, k] = moments(n, || normal(&mut rng));
        let nf = n as f64;
        for (name, got, want, se) in [
            ("mean", m, 0.0, 1.0 / nf.sqrt()),
            ("variance", v, 1.0, (2.0 / nf).sqrt()),
            ("skewness", s, 0.0, (6.0 / nf).sqrt()),
            ("kurtosis", k, 0.0, (24.0 / nf).sqrt()),
        ] {
            println!("normal {name}: {got:.5} (expect {want}, stderr {se:.5})");
            assert!((got - want).abs() < 5.0 * se, "{name} = {got}, expected {want} ± 5×{se}");
        }
    }

    /// Exp(1): mean 1 (stderr 1/√n), variance 1 (stderr √(8/n)), tail P(X > 10) = e⁻¹⁰.
    #[test]
    fn exponential_moments_and_tail() {
        let n = 2_000_000;
        let mut rng = replica_stream(8, 0);
        let xs: Vec<f64> = (0..n).map(|_| exponential(&mut rng)).collect();
        let nf = n as f64;
        let m = xs.iter().sum::<f64>() / nf;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / nf;
        println!("exponential mean {m:.5} var {v:.5}");
        assert!((m - 1.0).abs() < 5.0 / nf.sqrt());
        assert!((v - 1.0).abs() < 5.0 * (8.0 / nf).sqrt());
        let beyond = xs.iter().filter(|&&x| x > 8.0).count() as f64;
        let expect = nf * libm::exp(-8.0);
        println!("exponential beyond 8: {beyond} (expect {expect:.1})");
        assert!((beyond - expect).abs() < 5.0 * expect.sqrt());
    }

    /// Normal tail: counts beyond 3.5 (inside the ziggurat tail r ≈ 3.65 and beyond it).
    #[test]
    fn normal_tail_counts() {
        let n = 4_000_000;
        let mut rng = replica_stream(9, 0);
        let mut beyond = [0usize; 2];
        for _ in 0..n {
            let x = normal(&mut rng).abs();
            if x > 3.5 {
                beyond[0] += 1;
            }
            if x > 4.0 {
                beyond[1] += 1;
            }
        }
        for (c, p) in beyond.iter().zip([4.652_581_580_710_5e-4, 6.334_248_366_623_996e-5]) {
            let expect = n as f64 * p;
            println!("normal tail: {c} (expect {expect:.1})");
            assert!((*c as f64 - expect).abs() < 5.0 * expect.sqrt());
        }
    }

    /// Gamma(k): mean k, variance k (stderr of the sample variance ≈ k√(2/n) for
    /// large k); for k = 1 it is Exp(1).
    #[test]
    fn gamma_moments() {
        let mut rng = replica_stream(10, 0);
        for k in [1.0, 3.0, 1e4, 1e8] {
            let n = 200_000;
            let xs: Vec<f64> = (0..n).map(|_| gamma(&mut rng, k)).collect();
            let nf = n as f64;
            let m = xs.iter().sum::<f64>() / nf;
            let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / nf;
            println!("gamma({k}): mean {m:.4} var {v:.4}");
            assert!((m - k).abs() < 5.0 * (k / nf).sqrt());
            // Var of the sample variance: (μ4 − σ⁴)/n = (2k² + 6k)/n.
            assert!((v - k).abs() < 5.0 * ((2.0 * k * k + 6.0 * k) / nf).sqrt());
        }
    }

    #[test]
    fn pairs_are_distinct_and_uniform() {
        let n = 5u32;
        let mut rng = replica_stream(1, 0);
        let mut counts = [[0u32; 5]; 5];
        let draws = 200_000;
        for _ in 0..draws {
            let (i, j) = distinct_pair(&mut rng, n);
            assert_ne!(i, j);
            counts[i][j] += 1;
        }
        let expect = draws as f64 / 20.0;
        let chi2: f64 = (0..5)
            .flat_map(|i| (0..5).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| (counts[i][j] as f64 - expect).powi(2) / expect)
            .sum();
        // 19 degrees of freedom: P(χ² > 43.8) = 0.001.
        println!("pair χ² = {chi2:.1} (19 dof)");
        assert!(chi2 < 43.8);
    }

    /// The 32-bit uniforms take the cell midpoints of their interval: in range, the
    /// symmetric ones symmetric about 0, and mean and variance those of the uniform
    /// law (1/2 and 1/12 on (0, 1), 0 and 1/3 on (−1, 1), stderr √(var/n) of the
    /// mean and √((m4 − var²)/n) of the variance, 5 of them).
    #[test]
    fn uniforms_from_32_bits() {
        assert_eq!(symmetric_from_bits(0), -symmetric_from_bits(u32::MAX));
        assert!(symmetric_from_bits(u32::MAX) < 1.0 && symmetric_from_bits(0) > -1.0);
        let n = 1_000_000;
        let mut rng = replica_stream(12, 0);
        for (name, mean, var, m4, draw) in [
            ("uniform32", 0.5, 1.0 / 12.0, 1.0 / 80.0, uniform32 as fn(&mut Stream) -> f64),
            ("symmetric32", 0.0, 1.0 / 3.0, 1.0 / 5.0, symmetric32 as fn(&mut Stream) -> f64),
        ] {
            let xs: Vec<f64> = (0..n).map(|_| draw(&mut rng)).collect();
            assert!(xs.iter().all(|x| if mean == 0.0 { x.abs() < 1.0 } else { *x > 0.0 && *x < 1.0 }));
            let m = xs.iter().sum::<f64>() / n as f64;
            let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64;
            let (se_m, se_v) = ((var / n as f64).sqrt(), ((m4 - var * var) / n as f64).sqrt());
            println!("{name}: mean {m:.5} (expect {mean} ± {se_m:.5}), variance {v:.5} (expect {var:.5} ± {se_v:.5})");
            assert!((m - mean).abs() < 5.0 * se_m && (v - var).abs() < 5.0 * se_v);
        }
    }

    /// Value stability (as `rand_distr`'s tests): the first deviates of seed 1,
    /// replica 0, bit for bit (53- and 32-bit uniforms, normal, exponential, 32-bit
    /// symmetric uniforms alone and in a pair, Gamma, pair of indices). Every digest
    /// and golden file depends on them; a change here is a change of the stream
    /// (raise `STREAM_VERSION` and follow CONTRIBUTING.md's golden workflow), never a
    /// refactoring.
    #[test]
    fn deviates_are_value_stable() {
        let mut rng = replica_stream(1, 0);
        let bits = |x: f64| format!("{:016x}", x.to_bits());
        let mut got = Vec::new();
        for _ in 0..3 {
            got.push(format!("u {}", bits(uniform(&mut rng))));
            got.push(format!("w {}", bits(uniform32(&mut rng))));
            got.push(format!("n {}", bits(normal(&mut rng))));
            got.push(format!("e {}", bits(exponential(&mut rng))));
            got.push(format!("s {}", bits(symmetric32(&mut rng))));
            let (a, b) = symmetric32_pair(&mut rng);
            got.push(format!("q {} {}", bits(a), bits(b)));
            got.push(format!("g {}", bits(gamma(&mut rng, 2.5))));
            let (i, j) = distinct_pair(&mut rng, 100_003);
            got.push(format!("p {i} {j}"));
        }
        let expected = [
            "u 3fd9c2533aa32902", "w 3fef81d1cd700000", "n bfe83232ee532810", "e 3fdb8129323f2a02", "s 3fc8b82b03800000", "q bfe1f69608e00000 bfccf7f2bd800000", "g 40081abaa47ba23b", "p 49610 71063",
            "u 3fe6b8a911cec13b", "w 3fc38a1fa1400000", "n c0034e2203813945", "e 400ac5a23b872b9f", "s bfe4dfe5bde00000", "q bfee3cef23a00000 3fda72a858400000", "g 4000dd946cf07983", "p 9946 83540",
            "u 3fd0e40682fe7a78", "w 3fdca9bef8a00000", "n bfba4bbf1a7c3b16", "e 3ffaf978c148c244", "s bfdc217712c00000", "q 3fef6d130c600000 bfeda6f208a00000", "g 4011e798747d3fe3", "p 25779 94714",
        ];
        println!("{}", got.join("\n"));
        assert_eq!(got, expected, "the deviates of stream version {STREAM_VERSION} changed");
    }

    #[test]
    fn replicas_and_seeds_give_different_streams() {
        let a = replica_stream(1, 0).next_u64();
        assert_ne!(a, replica_stream(1, 1).next_u64());
        assert_ne!(a, replica_stream(2, 0).next_u64());
        assert_eq!(a, replica_stream(1, 0).next_u64());
    }
}
