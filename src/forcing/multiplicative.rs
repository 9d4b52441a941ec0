//! Multiplicative driving (Cafiero, Luding & Herrmann, PRL 84, 6014, 2000;
//! PHYSICS.md §5): a white noise whose amplitude grows with the particle's speed,
//! dv = √(2D(v)) dW with D(v) = D0|v|^(2δ), in the Itô convention (the amplitude is
//! taken from the velocity before the kick), v measured in the centre-of-mass frame
//! (the engine keeps the gas there at every maintenance). Then
//! d⟨|v|²⟩/dt = 2d·D0⟨|v|^(2δ)⟩, so the energy injected per particle per unit time is
//! d·D0⟨|v|^(2δ)⟩.
//!
//! **Scheme.** Sweeps (a splitting of collisions and forcing): every h of physical
//! time every particle gets one step of the simplified weak Euler scheme (Kloeden &
//! Platen, *Numerical Solution of SDEs*, 1992, §14.1), each component
//! v_a ← v_a ± √(2D0|v|^(2δ)h), the sign a fair coin (one random bit); between two
//! sweeps the collisions run event by event, exactly, on the velocities of the last
//! sweep. Two-point increments have the mean, variance and third moment of a
//! Gaussian one, which is all weak order 1 needs, and cost a bit instead of a
//! Gaussian. The sub-step h = `step`/ν is a fixed fraction of the mean time between
//! two collisions of a particle, ν the Maxwellian collision frequency at the scene's
//! reference temperature ([`crate::theory::multiplicative_stationary_temperature`]
//! for a steady state, the initial temperature otherwise). |v|^δ comes from
//! [`PowerTable`] (relative error < 2·10⁻⁹, far below the O(step) error).
//!
//! Why it is consistent: the generator of the process is the sum of the collision
//! operator and the diffusion operator; alternating their exact flows over h (Lie
//! splitting) is accurate to O(h) per unit time for observables of a smooth
//! distribution, and replacing the diffusion's flow by one weak Euler step adds
//! another O(h) (smooth coefficients with moments of all orders), so every
//! observable carries an error O(h) = O(step), which `granular converge --ladder
//! step` measures and extrapolates to step → 0. A snapshot between two sweeps first
//! gives every particle the step of the elapsed part of h (a shorter Euler step), so
//! all steps stay ≤ h.
//!
//! Why sweeps and not lazy per-particle sub-steps (this module's first scheme, the
//! same order): at step = 0.02 there are 2/step = 100 particle steps per collision
//! either way, but a particle's own sub-steps form one dependency chain
//! (|v|² → |v|^δ → kick → |v|²), which runs at the latency of the chain, while a
//! sweep's steps are independent and run at the CPU's throughput: 2–3× faster. It
//! also keeps the majorant exact: every velocity is current between sweeps, and
//! after each sweep the bound is raised to 2·max|v| (no exceedance is possible).
//!
//! At δ = 0 the amplitude is constant and the forcing is integrated lazily, as the
//! white noise, with the exact N(0, 2D0Δt) increment over any Δt: the scheme is then
//! exact, and draws what `white-noise` draws.
//!
//! **The tail** (derived here; PHYSICS.md §5 marks it unverified). For a fast
//! particle the gain by diffusion balances the loss by collisions, whose rate grows
//! as n·β_d|v|: D0 v^(2δ) P'' ≈ nβ_d v P. With P = exp(−A v^m), P''/P ≈ (A m v^(m−1))²
//! at large v, so 2(m − 1) = 1 − 2δ: m = (3 − 2δ)/2 and A = √(nβ_d/D0)/m in physical
//! units. δ = 0 gives the thermostat's 3/2; the paper's δ = 0.6 gives 0.9,
//! a tail fatter than exponential, reached only far beyond thermal speeds. For
//! 2δ ≥ 3 the injection D0 v^(2δ) outgrows the loss ∝ v³ at high speed: there is no
//! steady state, and the engine reports the runaway instead of numbers.

use super::{Forcing, Sweep};
use crate::geometry::dot;
use crate::rng::Stream;
use rand::RngCore;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct Multiplicative {
    /// D0.
    pub strength: f64,
    /// δ of D(v) = D0|v|^(2δ).
    pub delta: f64,
    /// The sweep interval h (the sub-step), in physical time.
    pub substep: f64,
    /// |v|^δ = (|v|²)^(δ/2), tabulated.
    power: Arc<PowerTable>,
}

impl Multiplicative {
    pub fn new(strength: f64, delta: f64, substep: f64) -> Self {
        Multiplicative { strength, delta, substep, power: Arc::new(PowerTable::new(0.5 * delta)) }
    }
}

/// −1 for a clear bit, +1 for a set one.
const SIGN: [f64; 2] = [-1.0, 1.0];

/// Partial sums of a sweep kept in this many lanes (particle k in lane k mod
/// `LANES`, combined in a fixed order): independent chains of additions, the same
/// bits on every platform.
const LANES: usize = 4;

impl Forcing for Multiplicative {
    const LAZY: bool = true;
    const SWEPT: bool = true;
    const SCALE_FREE: bool = false;
    const COUNTS_INJECTION: bool = true;

    /// δ = 0 only (δ > 0 is swept): the exact N(0, 2D0Δt) per component, the draws
    /// of `white-noise`.
    #[inline(always)]
    fn advance<const D: usize>(&self, velocity: &mut [f64; D], dt: f64, rng: &mut Stream) {
        debug_assert_eq!(self.delta, 0.0, "multiplicative driving at δ > 0 is swept");
        if dt > 0.0 {
            super::WhiteNoise::translational(self.strength).advance(velocity, dt, rng);
        }
    }

    fn sweep_interval(&self) -> Option<f64> {
        (self.delta != 0.0).then_some(self.substep)
    }

    /// Each particle: v_a ← v_a ± √(2D0Δt)·|v|^δ with |v| before the kick (Itô), the
    /// signs the bits of one 64-bit word per ⌊64/d⌋ particles, lowest bit first.
    #[inline(always)]
    fn sweep<const D: usize>(&self, velocity: &mut [[f64; D]], dt: f64, rng: &mut Stream) -> Sweep {
        let scale = (2.0 * self.strength * dt).sqrt();
        let mut gain = [0.0; LANES];
        let mut fastest = [0.0f64; LANES];
        for chunk in velocity.chunks_mut(64 / D) {
            let mut bits = rng.next_u64();
            for (k, v) in chunk.iter_mut().enumerate() {
                let before = dot(v, v);
                let amplitude = scale * self.power.of(before);
                for x in v.iter_mut() {
                    // A sign from a table, not a branch: a branch on a random bit
                    // mispredicts half the time.
                    *x += amplitude * SIGN[(bits & 1) as usize];
                    bits >>= 1;
                }
                let after = dot(v, v);
                gain[k % LANES] += after - before;
                fastest[k % LANES] = fastest[k % LANES].max(after);
            }
        }
        Sweep { gain: (gain[0] + gain[1]) + (gain[2] + gain[3]), fastest: fastest[0].max(fastest[1]).max(fastest[2].max(fastest[3])) }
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

    /// One sweep from a fixed v: each component's increment has mean 0 and variance
    /// 2D0|v|^(2δ)h (the amplitude from the velocity before the kick, Itô), so E|v|²
    /// rises by exactly 2d·D0|v|^(2δ)h; the sweep's own gain and fastest speed are
    /// those of its particles. Checked at 5σ in d = 1, 2, 3 (chunks of 64, 32, 21
    /// particles per random word).
    #[test]
    fn sweep_is_an_ito_step() {
        fn one<const D: usize>(v0: [f64; D]) {
            let (strength, delta, h, n) = (0.4, 0.6, 0.05, 300_000);
            let f = Multiplicative::new(strength, delta, h);
            let v2 = dot(&v0, &v0);
            let variance = 2.0 * strength * libm::pow(v2, delta) * h;
            let mut velocity = vec![v0; n];
            let s = f.sweep(&mut velocity, h, &mut replica_stream(13, D as u64));
            let gains: Vec<f64> = velocity.iter().map(|v| dot(v, v) - v2).collect();
            let mean = gains.iter().sum::<f64>() / n as f64;
            let se = (gains.iter().map(|g| (g - mean) * (g - mean)).sum::<f64>() / (n * n) as f64).sqrt();
            let expect = D as f64 * variance;
            println!("d = {D}: Itô gain {mean:.6} ± {se:.6} (expect {expect:.6})");
            assert!((mean - expect).abs() < 5.0 * se);
            // The same sum in another order: equal to rounding.
            let scale = gains.iter().map(|g| g.abs()).sum::<f64>();
            assert!((s.gain - mean * n as f64).abs() < 1e-12 * scale);
            assert_eq!(s.fastest, velocity.iter().map(|v| dot(v, v)).fold(0.0, f64::max));
            for c in 0..D {
                let m = velocity.iter().map(|v| v[c] - v0[c]).sum::<f64>() / n as f64;
                let var = velocity.iter().map(|v| (v[c] - v0[c]) * (v[c] - v0[c])).sum::<f64>() / n as f64;
                // Two-point increments: the square is the variance, to the table's
                // 2·10⁻⁹ (twice: |v|^δ is squared).
                assert!((var - variance).abs() < 5e-9 * variance);
                let se = (variance / n as f64).sqrt();
                assert!(m.abs() < 5.0 * se, "d = {D}, component {c}: mean increment {m} ± {se}");
            }
        }
        one([1.3]);
        one([1.3, -0.4]);
        one([1.3, -0.4, 0.7]);
    }

    /// The forcing is swept exactly when δ > 0.
    #[test]
    fn swept_unless_delta_is_zero() {
        assert_eq!(Multiplicative::new(1.0, 0.6, 0.01).sweep_interval(), Some(0.01));
        assert_eq!(Multiplicative::new(1.0, 0.0, 0.01).sweep_interval(), None);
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
