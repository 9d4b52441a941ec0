//! Multiplicative driving (Cafiero, Luding & Herrmann, PRL 84, 6014, 2000;
//! PHYSICS.md §5): a white noise whose amplitude grows with the particle's speed,
//! dv = √(2D(v)) dW with D(v) = D0|v|^(2δ), in the Itô convention (the amplitude is
//! taken from the velocity before the kick), v measured in the centre-of-mass frame
//! (the engine keeps the gas there at every maintenance). Then
//! d⟨|v|²⟩/dt = 2d·D0⟨|v|^(2δ)⟩, so the energy injected per particle per unit time is
//! d·D0⟨|v|^(2δ)⟩.
//!
//! **Scheme.** Lazy, per particle, as the white noise: when a particle takes part in
//! a candidate (or a snapshot), the interval Δt since its last update is covered by
//! k = ⌈Δt/h⌉ equal sub-steps of Δt/k ≤ h of the simplified weak Euler scheme
//! (Kloeden & Platen, *Numerical Solution of SDEs*, 1992, §14.1): each component
//! v_a ← v_a ± √(2D0|v|^(2δ)Δt/k), the sign a fair coin (one random bit). Two-point
//! increments have the mean, variance and third moment of a Gaussian one, which is
//! all weak order 1 needs, and cost a bit instead of a Gaussian: at step = 0.02 there
//! are about 2/step = 100 sub-steps per collision, so the cost of a sub-step is the
//! cost of the scheme. |v|^δ comes from [`PowerTable`] (relative error < 2·10⁻⁹,
//! far below the O(step) error). The
//! sub-step h = `step`/ν is a fixed fraction of the mean time between two
//! collisions of a particle, ν the Maxwellian collision frequency at the scene's
//! reference temperature ([`crate::theory::multiplicative_stationary_temperature`]
//! for a steady state, the initial temperature otherwise). Why it is consistent:
//! between collisions each particle obeys its own SDE, independent of the others,
//! and the scheme converges weakly at order 1 for smooth coefficients with moments
//! of all orders, so every observable carries an error O(h) (O(step)),
//! which `granular converge --ladder step` measures and extrapolates to step → 0.
//! Collisions happen at the touch times, where the particle is up to date, so the
//! interleaving of collisions and noise is exact. At δ = 0 the amplitude is
//! constant and the increment over Δt is drawn at once as the exact N(0, 2D0Δt):
//! the scheme is then exact, and draws what `white-noise` draws.
//!
//! **The majorant.** Kicks move particles between the engine's majorant refreshes
//! as white noise does; an exceedance is counted and raises the bound, as there.
//!
//! **The tail** (derived here; PHYSICS.md §5 marks it unverified). For a fast
//! particle the gain by diffusion balances the loss by collisions, whose rate grows
//! as n·β_d|v|: D0 v^(2δ) P'' ≈ nβ_d v P. With P = exp(−A v^m), P''/P ≈ (A m v^(m−1))²
//! at large v, so 2(m − 1) = 1 − 2δ: m = (3 − 2δ)/2 and A = √(nβ_d/D0)/m in physical
//! units. δ = 0 gives the thermostat's 3/2; the paper's δ = 0.6 gives 0.9,
//! a tail fatter than exponential, reached only far beyond thermal speeds. For
//! 2δ ≥ 3 the injection D0 v^(2δ) outgrows the loss ∝ v³ at high speed: there is no
//! steady state, and the engine reports the runaway instead of numbers.

use super::Forcing;
use crate::rng::{self, Stream};
use rand::RngCore;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct Multiplicative {
    /// D0.
    pub strength: f64,
    /// δ of D(v) = D0|v|^(2δ).
    pub delta: f64,
    /// The largest sub-step h, in physical time.
    pub substep: f64,
    /// |v|^δ = (|v|²)^(δ/2), tabulated.
    power: Arc<PowerTable>,
}

impl Multiplicative {
    pub fn new(strength: f64, delta: f64, substep: f64) -> Self {
        Multiplicative { strength, delta, substep, power: Arc::new(PowerTable::new(0.5 * delta)) }
    }
}

impl Multiplicative {
    /// The k = ⌈Δt/h⌉ equal sub-steps covering Δt, and their kick scale √(2D0Δt/k).
    #[inline(always)]
    fn substeps(&self, dt: f64) -> (u64, f64) {
        // ⌈Δt/h⌉ ≥ 1 without a call to `ceil` (not inlined on baseline x86-64).
        let x = dt / self.substep;
        let floor = x as u64;
        let k = (floor + ((floor as f64) < x) as u64).max(1);
        (k, (2.0 * self.strength * dt / k as f64).sqrt())
    }

    /// One sub-step: each component ± scale·|v|^δ, the sign a fair coin (the
    /// two-point increment of the simplified weak Euler scheme; + for a set bit).
    #[inline(always)]
    fn substep_of<const D: usize>(&self, velocity: &mut [f64; D], scale: f64, bits: &mut Bits, rng: &mut Stream) {
        let v2: f64 = velocity.iter().map(|x| x * x).sum();
        let amplitude = scale * self.power.of(v2);
        let signs = bits.take(D as u32, rng);
        for (k, v) in velocity.iter_mut().enumerate() {
            // A sign from a table, not a branch: a branch on a random bit
            // mispredicts half the time.
            *v += amplitude * SIGN[(signs >> k) as usize & 1];
        }
    }
}

/// −1 for a clear bit, +1 for a set one.
const SIGN: [f64; 2] = [-1.0, 1.0];

/// Random bits from whole 64-bit words of the stream, a few at a time.
struct Bits {
    word: u64,
    left: u32,
}

impl Bits {
    #[inline(always)]
    fn new(rng: &mut Stream) -> Self {
        Bits { word: rng.next_u64(), left: 64 }
    }

    /// `n` ≤ 64 fresh bits in the low bits of the result (a new word when fewer
    /// than `n` are left; the rest of the old one is dropped).
    #[inline(always)]
    fn take(&mut self, n: u32, rng: &mut Stream) -> u64 {
        if self.left < n {
            self.word = rng.next_u64();
            self.left = 64;
        }
        let out = self.word;
        self.word = self.word.checked_shr(n).unwrap_or(0);
        self.left -= n;
        out
    }
}

impl Forcing for Multiplicative {
    const LAZY: bool = true;
    const SCALE_FREE: bool = false;
    const COUNTS_INJECTION: bool = true;

    #[inline(always)]
    fn advance<const D: usize>(&self, velocity: &mut [f64; D], dt: f64, rng: &mut Stream) {
        if dt <= 0.0 {
            return;
        }
        if self.delta == 0.0 {
            // The amplitude is constant: the exact N(0, 2D0Δt) at once (the draws of
            // `white-noise`).
            let amplitude = (2.0 * self.strength * dt).sqrt();
            for v in velocity.iter_mut() {
                *v += amplitude * rng::normal(rng);
            }
            return;
        }
        let (k, scale) = self.substeps(dt);
        let mut bits = Bits::new(rng);
        for _ in 0..k {
            self.substep_of(velocity, scale, &mut bits, rng);
        }
    }

    const INTERLEAVED: bool = true;

    /// The two particles' sub-steps interleaved, one of each in turn while both
    /// have some left: two independent dependency chains (|v|² → |v|^δ → kick) that
    /// the CPU overlaps. The same scheme as `advance`, other draws. At δ = 0, the
    /// exact increments of `advance` in its order (those of `white-noise`).
    #[inline(always)]
    fn advance_pair<const D: usize>(&self, a: &mut [f64; D], dt_a: f64, b: &mut [f64; D], dt_b: f64, rng: &mut Stream) {
        if self.delta == 0.0 || dt_a <= 0.0 || dt_b <= 0.0 {
            self.advance(a, dt_a, rng);
            self.advance(b, dt_b, rng);
            return;
        }
        let ((ka, sa), (kb, sb)) = (self.substeps(dt_a), self.substeps(dt_b));
        let mut bits = Bits::new(rng);
        for _ in 0..ka.min(kb) {
            self.substep_of(a, sa, &mut bits, rng);
            self.substep_of(b, sb, &mut bits, rng);
        }
        for _ in ka.min(kb)..ka {
            self.substep_of(a, sa, &mut bits, rng);
        }
        for _ in ka.min(kb)..kb {
            self.substep_of(b, sb, &mut bits, rng);
        }
    }

    /// D0|v|^(2δ) has units of velocity²/time: in velocities divided by s the
    /// stored D0 is D0·s^(2δ−2) (the sub-step is physical time and stays).
    fn at_scale(&self, log_scale: f64) -> Self {
        Multiplicative { strength: self.strength * libm::exp((2.0 * self.delta - 2.0) * log_scale), ..self.clone() }
    }
}

/// x^p for x ≥ 0 and a fixed p from two tables built with `libm` (transcendental
/// maths stays in libm): with x = m·2^e, m ∈ [1, 2), x^p = m^p·2^(ep); 2^(ep) is
/// tabulated for every normal exponent e and m^p at 4096 points with linear
/// interpolation between them, whose relative error is at most
/// (1/4096)²·p(1−p)/8 ≤ 1.9·10⁻⁹ for 0 ≤ p ≤ 1 (|f''/f| = p(1−p)/m² ≤ p(1−p)). A
/// subnormal x falls back to libm.
#[derive(Clone, Debug)]
pub struct PowerTable {
    p: f64,
    /// m^p at m = 1 + k/4096, k = 0 … 4096 (fixed sizes: the indices below need no
    /// bounds checks).
    mantissa: Box<[f64; MANTISSA_POINTS + 1]>,
    /// 2^(ep) for every biased exponent e.
    exponent: Box<[f64; 2048]>,
}

const MANTISSA_BITS: u32 = 12;
const MANTISSA_POINTS: usize = 1 << MANTISSA_BITS;

impl PowerTable {
    pub fn new(p: f64) -> Self {
        let m = MANTISSA_POINTS;
        let mantissa: Vec<f64> = (0..=m).map(|k| libm::pow(1.0 + k as f64 / m as f64, p)).collect();
        let exponent: Vec<f64> = (0..2048).map(|e| libm::pow(2.0, (e as f64 - 1023.0) * p)).collect();
        PowerTable {
            p,
            mantissa: mantissa.into_boxed_slice().try_into().expect("4097 points"),
            exponent: exponent.into_boxed_slice().try_into().expect("2048 exponents"),
        }
    }

    #[inline(always)]
    pub fn of(&self, x: f64) -> f64 {
        let bits = x.to_bits();
        let biased = (bits >> 52) as usize & 0x7ff;
        if biased == 0 || biased == 0x7ff {
            return if x == 0.0 { 0.0 } else { libm::pow(x, self.p) };
        }
        let index = (bits >> (52 - MANTISSA_BITS)) as usize & (MANTISSA_POINTS - 1);
        // Through i64 (the value is below 2⁴⁰): one conversion instruction, where
        // u64 → f64 takes several.
        let rest = (bits & ((1u64 << (52 - MANTISSA_BITS)) - 1)) as i64 as f64 * (1.0 / (1u64 << (52 - MANTISSA_BITS)) as f64);
        let (a, b) = (self.mantissa[index], self.mantissa[index + 1]);
        (a + (b - a) * rest) * self.exponent[biased]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::replica_stream;

    /// δ → 0: the sub-stepped increment over Δt has variance 2D0Δt per component
    /// whatever the number of sub-steps (5σ, stderr √(2/n) of the variance); 23
    /// sub-steps at δ = 10⁻¹² (where |v|^δ = 1 to 10⁻¹¹).
    #[test]
    fn variance_at_small_delta() {
        let f = Multiplicative::new(0.7, 1e-12, 0.013);
        let (dt, n) = (0.3, 200_000);
        let mut rng = replica_stream(12, 0);
        let mut s = 0.0;
        for _ in 0..n {
            let mut v = [0.5; 1];
            f.advance(&mut v, dt, &mut rng);
            s += (v[0] - 0.5) * (v[0] - 0.5);
        }
        let (got, expect) = (s / n as f64, 2.0 * 0.7 * dt);
        let se = expect * (2.0 / n as f64).sqrt();
        println!("δ = 1e-12, 23 sub-steps: increment variance {got:.5} (expect {expect:.5} ± {se:.5})");
        assert!((got - expect).abs() < 5.0 * se);
    }

    /// One Itô sub-step from a fixed v raises E|v|² by exactly 2d·D0|v|^(2δ)h (the
    /// amplitude is taken before the kick): checked at 5σ in 2D.
    #[test]
    fn ito_mean_energy_gain() {
        let f = Multiplicative::new(0.4, 0.6, 0.05);
        let v0 = [1.3, -0.4];
        let v2 = v0[0] * v0[0] + v0[1] * v0[1];
        let expect = 2.0 * 2.0 * 0.4 * libm::pow(v2, 0.6) * 0.05;
        let mut rng = replica_stream(13, 0);
        let n = 400_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let mut v = v0;
            f.advance(&mut v, 0.05, &mut rng);
            let gain = v[0] * v[0] + v[1] * v[1] - v2;
            s += gain;
            s2 += gain * gain;
        }
        let mean = s / n as f64;
        let se = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
        println!("Itô gain {mean:.6} ± {se:.6} (expect {expect:.6})");
        assert!((mean - expect).abs() < 5.0 * se);
    }

    /// The table against libm's pow over 40 decades and several p: relative error
    /// within the bound (1/4096)²·p(1−p)/8 of its doc comment (plus rounding), 0 at 0.
    #[test]
    fn power_table_accuracy() {
        for p in [0.05, 0.3, 0.5, 0.7] {
            let t = PowerTable::new(p);
            let mut worst: f64 = 0.0;
            for k in 0..100_000 {
                let x = libm::exp(-46.0 + 92.0 * k as f64 / 100_000.0);
                worst = worst.max((t.of(x) / libm::pow(x, p) - 1.0).abs());
            }
            let bound = p * (1.0 - p) / (8.0 * 4096.0 * 4096.0) + 1e-15;
            println!("p = {p}: largest relative error {worst:.2e} (bound {bound:.2e})");
            assert!(worst <= bound);
            assert_eq!(t.of(0.0), 0.0);
        }
    }

    /// At δ = 0 one exact Gaussian per component: the same draws as white noise.
    #[test]
    fn delta_zero_draws_what_white_noise_draws() {
        let (mut a, mut b) = ([0.3, -0.2], [0.3, -0.2]);
        let (mut r1, mut r2) = (replica_stream(3, 0), replica_stream(3, 0));
        Multiplicative::new(0.9, 0.0, 0.01).advance(&mut a, 0.37, &mut r1);
        super::super::WhiteNoise::translational(0.9).advance(&mut b, 0.37, &mut r2);
        assert_eq!(a, b);
    }
}
