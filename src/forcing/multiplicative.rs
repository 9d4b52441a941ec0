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
//! k = ⌈Δt/h⌉ equal Euler–Maruyama sub-steps of Δt/k ≤ h, each
//! v ← v + √(2D0|v|^(2δ)Δt/k)·ξ with ξ a fresh standard Gaussian vector. The
//! sub-step h = `step`/ν is a fixed fraction of the mean time between two
//! collisions of a particle, ν the Maxwellian collision frequency at the scene's
//! reference temperature ([`crate::theory::multiplicative_stationary_temperature`]
//! for a steady state, the initial temperature otherwise). Why it is consistent:
//! between collisions each particle obeys its own SDE, independent of the others,
//! and Euler–Maruyama converges weakly at order 1 for smooth coefficients with
//! moments of all orders, so every observable carries an error O(h) (O(step)),
//! which `granular converge --ladder step` measures and extrapolates to step → 0.
//! Collisions happen at the touch times, where the particle is up to date, so the
//! interleaving of collisions and noise is exact. At δ = 0 the amplitude is
//! constant and the k Gaussian increments add up to exactly N(0, 2D0Δt): the scheme
//! is then exact, and agrees in law with `white-noise`.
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

#[derive(Clone, Copy, Debug)]
pub struct Multiplicative {
    /// D0.
    pub strength: f64,
    /// δ of D(v) = D0|v|^(2δ).
    pub delta: f64,
    /// The largest sub-step h, in physical time.
    pub substep: f64,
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
        // δ = 0: the amplitude is constant and the sub-steps' Gaussians add up to one
        // N(0, 2D0Δt) exactly: draw it at once (the same draws as `white-noise`).
        let k = if self.delta == 0.0 { 1.0 } else { (dt / self.substep).ceil().max(1.0) };
        let scale = (2.0 * self.strength * dt / k).sqrt();
        let half_power = 0.5 * self.delta;
        for _ in 0..k as u64 {
            let amplitude = if self.delta == 0.0 {
                scale
            } else {
                // |v|^δ = exp((δ/2) ln|v|²): libm's exp and log, a third of the cost of
                // its pow.
                let v2: f64 = velocity.iter().map(|x| x * x).sum();
                scale * libm::exp(half_power * libm::log(v2))
            };
            for v in velocity.iter_mut() {
                *v += amplitude * rng::normal(rng);
            }
        }
    }

    /// The expected rate needs ⟨|v|^(2δ)⟩ of the state: it is measured (the engine
    /// counts the energy of every kick), so there is no a-priori value.
    fn injection_rate(&self, _dimension: usize, _inertia: f64) -> f64 {
        f64::NAN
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
    fn exact_at_delta_zero() {
        let f = Multiplicative { strength: 0.7, delta: 1e-12, substep: 0.013 };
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
        let f = Multiplicative { strength: 0.4, delta: 0.6, substep: 0.05 };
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
}
