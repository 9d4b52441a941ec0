//! Stochastic thermostat: dv/dt = F_coll + η with ⟨η_a(t)η_b(t')⟩ = 2D δ_ab δ(t − t')
//! on the translational velocity (PHYSICS.md §5), and optionally the same on the
//! reduced spins w = aω with its own strength D_rot.
//!
//! Between collisions each component performs Brownian motion, whose increment
//! over any interval Δt is exactly N(0, 2DΔt): the lazy update has no time-step
//! error. d⟨|v|²⟩/dt = 2dD, so the injection per particle is d·D; on spins, with
//! rotational energy q|w|²/2 and d_rot components (1 for discs, 3 for spheres), it
//! is q·d_rot·D_rot.

use super::Forcing;
use crate::rng::{self, Stream};

#[derive(Clone, Copy, Debug)]
pub struct WhiteNoise {
    /// D, the noise strength on each velocity component (0: no translational noise).
    pub strength: f64,
    /// D_rot on each reduced spin component (0: none, the paper's case).
    pub rotational_strength: f64,
}

impl WhiteNoise {
    /// Noise on translations only (the paper's stochastic thermostat).
    pub fn translational(strength: f64) -> Self {
        WhiteNoise { strength, rotational_strength: 0.0 }
    }

    /// Expected energy injected per particle per unit time: d·D on the velocities,
    /// plus q·d_rot·D_rot on spins of reduced inertia q (0 without spins).
    pub fn injection_rate(&self, dimension: usize, inertia: f64) -> f64 {
        let spin_dimension = match dimension {
            2 => 1.0,
            3 => 3.0,
            _ => 0.0,
        };
        dimension as f64 * self.strength + inertia * spin_dimension * self.rotational_strength
    }
}

impl Forcing for WhiteNoise {
    const LAZY: bool = true;
    const SCALE_FREE: bool = false;

    #[inline(always)]
    fn advance<const D: usize>(&self, velocity: &mut [f64; D], dt: f64, rng: &mut Stream) {
        if self.strength == 0.0 {
            return;
        }
        let amplitude = (2.0 * self.strength * dt).sqrt();
        for v in velocity.iter_mut() {
            *v += amplitude * rng::normal(rng);
        }
    }

    #[inline(always)]
    fn advance_spin(&self, spin: &mut [f64], dt: f64, rng: &mut Stream) {
        if self.rotational_strength == 0.0 {
            return;
        }
        let amplitude = (2.0 * self.rotational_strength * dt).sqrt();
        for w in spin.iter_mut() {
            *w += amplitude * rng::normal(rng);
        }
    }

    /// D has units of velocity²/time: in velocities divided by s it is D/s².
    fn at_scale(&self, log_scale: f64) -> Self {
        let f = libm::exp(-2.0 * log_scale);
        WhiteNoise { strength: self.strength * f, rotational_strength: self.rotational_strength * f }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::replica_stream;

    /// Two lazy steps of Δt/2 and one of Δt give the same law: variance 2DΔt per
    /// component (checked to 5 standard errors, stderr √(2/n) of the variance).
    #[test]
    fn lazy_increments_compose() {
        let noise = WhiteNoise::translational(0.7);
        let (dt, n) = (0.3, 400_000);
        let mut rng = replica_stream(11, 0);
        let (mut one, mut two) = (0.0, 0.0);
        for _ in 0..n {
            let mut a = [0.0; 1];
            noise.advance(&mut a, dt, &mut rng);
            one += a[0] * a[0];
            let mut b = [0.0; 1];
            noise.advance(&mut b, dt / 2.0, &mut rng);
            noise.advance(&mut b, dt / 2.0, &mut rng);
            two += b[0] * b[0];
        }
        let expect = 2.0 * 0.7 * dt;
        for got in [one / n as f64, two / n as f64] {
            let se = expect * (2.0 / n as f64).sqrt();
            println!("increment variance {got:.5} (expect {expect:.5} ± {se:.5})");
            assert!((got - expect).abs() < 5.0 * se);
        }
    }
}
