//! Rough particles in the Maxwellian approximation: the coupled balance of the
//! translational and rotational temperatures (Huthmann & Zippelius, PRE 56, R6275,
//! 1997; Luding, Huthmann, McNamara & Zippelius, PRE 58, 3416, 1998; McNamara &
//! Luding, PRE 58, 2247, 1998; PHYSICS.md §6).
//!
//! With T_tr = ⟨|v|²⟩/d, T_rot = q⟨|w|²⟩/d_rot (reduced spins w = aω, I = q m a²),
//! η = q(1+α_t)/(2(1+q)), B = η²/q and C = (η/q)(1 − η/q), averaging the energy
//! changes of the rough rule over independent Maxwellian velocities and spins gives
//!
//! dT_tr/dt = G(−A T_tr + B T_rot),  dT_rot/dt = κG(B T_tr − C T_rot),
//!
//! with, in 3D, G = (16/3)√π nσ² √T_tr, A = (1−α_n²)/4 + η(1−η), κ = 1, and in 2D
//! G = 2√π nσ √T_tr, A = (1−α_n²)/2 + η(1−η), κ = 2 (d_rot = 1 < d = 2). At α_t = −1
//! (η = 0) this is the smooth cooling rate G·A = c_d(1−α_n²)n√T. These coefficients
//! are checked against a seeded Monte Carlo integral of the rule itself in
//! tests/rough.rs.
//!
//! Consequences:
//! - translational white noise (dT_tr/dt += 2D): T_rot/T_tr = B/C =
//!   q(1+α_t)/(1+2q−α_t), independent of α_n and d, and T_tr^(3/2) = 2D/(G₀(A − B²/C))
//!   with G = G₀√T_tr;
//! - free cooling (equal decay rates of both temperatures): R = T_rot/T_tr solves
//!   B R² + (κC − A) R − κB = 0, R = [(A − κC) + √((A − κC)² + 4κB²)]/(2B): in 3D
//!   x + √(x² + 1) with x = (A − C)/(2B), in 2D [(A − 2C) + √((A − 2C)² + 8B²)]/(2B).

use std::f64::consts::PI;

/// The coefficients of the Maxwellian temperature balance of rough particles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughMaxwellian {
    /// G/(nσ^(d−1)√T_tr).
    pub rate: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    /// κ: 2 for discs, 1 for spheres.
    pub kappa: f64,
}

impl RoughMaxwellian {
    /// For dimension 2 or 3, normal α_n, tangential α_t and reduced inertia q.
    pub fn new(dimension: usize, alpha_n: f64, alpha_t: f64, q: f64) -> Self {
        let eta = q * (1.0 + alpha_t) / (2.0 * (1.0 + q));
        let b = eta * eta / q;
        let c = eta / q * (1.0 - eta / q);
        let normal = 1.0 - alpha_n * alpha_n;
        if dimension == 2 {
            RoughMaxwellian { rate: 2.0 * PI.sqrt(), a: normal / 2.0 + eta * (1.0 - eta), b, c, kappa: 2.0 }
        } else {
            RoughMaxwellian { rate: 16.0 / 3.0 * PI.sqrt(), a: normal / 4.0 + eta * (1.0 - eta), b, c, kappa: 1.0 }
        }
    }

    /// (dT_tr/dt, dT_rot/dt) at density nσ^(d−1) = `density`, without forcing.
    pub fn rates(&self, t_tr: f64, t_rot: f64, density: f64) -> (f64, f64) {
        let g = self.rate * density * t_tr.sqrt();
        (g * (-self.a * t_tr + self.b * t_rot), self.kappa * g * (self.b * t_tr - self.c * t_rot))
    }

    /// T_rot/T_tr under white noise on the translations only: B/C. None at α_t = −1,
    /// where spins decouple and keep their initial temperature.
    pub fn ratio_translational_noise(&self) -> Option<f64> {
        (self.c > 0.0).then(|| self.b / self.c)
    }

    /// T_rot/T_tr of the homogeneous cooling state; None at α_t = −1 (decoupled).
    pub fn ratio_free_cooling(&self) -> Option<f64> {
        if self.b <= 0.0 {
            return None;
        }
        let s = self.a - self.kappa * self.c;
        Some((s + (s * s + 4.0 * self.kappa * self.b * self.b).sqrt()) / (2.0 * self.b))
    }

    /// Stationary T_tr under translational white noise of strength D; None where
    /// nothing dissipates (elastic, or α_t = ±1 with α_n = 1).
    pub fn stationary_temperature(&self, strength: f64, density: f64) -> Option<f64> {
        let ratio = self.ratio_translational_noise().unwrap_or(0.0);
        let loss = self.a - self.b * ratio;
        (loss > 0.0).then(|| libm::pow(2.0 * strength / (self.rate * density * loss), 2.0 / 3.0))
    }

    /// G/ν: the rate's prefactor over the Maxwellian collision frequency per particle
    /// ν = 2√π n√T (2D), 4√π n√T (3D), so that rates are per collision per particle.
    fn per_collision(&self) -> f64 {
        self.rate / if self.kappa == 2.0 { 2.0 * PI.sqrt() } else { 4.0 * PI.sqrt() }
    }

    /// The cooling rate of ln T_tr per collision per particle in the homogeneous
    /// cooling state, −d ln T_tr/dτ = G(A − B R)/ν.
    pub fn cooling_per_collision(&self) -> Option<f64> {
        self.ratio_free_cooling().map(|r| self.per_collision() * (self.a - self.b * r))
    }

    /// How fast R = T_rot/T_tr approaches its stationary value, per collision per
    /// particle (the balance linearised about it). Free cooling: dR/dτ =
    /// (G/ν)(κB + (A − κC)R − BR²), whose slope at the root is
    /// −(G/ν)√((A − κC)² + 4κB²); translational noise (T_tr held): κ(G/ν)C. None
    /// where spins decouple (α_t = −1). Runs need a warm-up of several times its
    /// inverse: 14 collisions per particle for spheres at α_n = 0.7, α_t = −0.5.
    pub fn ratio_relaxation_per_collision(&self, cooling: bool) -> Option<f64> {
        if self.b <= 0.0 {
            return None;
        }
        let s = self.a - self.kappa * self.c;
        Some(self.per_collision() * if cooling { (s * s + 4.0 * self.kappa * self.b * self.b).sqrt() } else { self.kappa * self.c })
    }
}

/// The spin relaxation rate of [`RoughMaxwellian`] in collisions per particle: with
/// spins independent of velocities, the mean spin decays as d⟨w⟩/dτ = −λ⟨w⟩ with
/// λ = (1+α_t)/(1+q) in 2D and (2/3)(1+α_t)/(1+q) in 3D (derived in tests/rough.rs).
pub fn mean_spin_decay_rate(dimension: usize, alpha_t: f64, q: f64) -> f64 {
    let two_d = (1.0 + alpha_t) / (1.0 + q);
    if dimension == 2 {
        two_d
    } else {
        2.0 / 3.0 * two_d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// PHYSICS.md §6: spheres at α_n = 0.9, α_t = 0 cool with R ≈ 0.574; the noise
    /// ratio is (1+α_t)/(4−2α_t) for discs and 2(1+α_t)/(9−5α_t) for spheres; the
    /// smooth limit is the smooth cooling rate c_d(1−α²).
    #[test]
    fn quoted_values() {
        let r = RoughMaxwellian::new(3, 0.9, 0.0, 0.4).ratio_free_cooling().unwrap();
        assert!((r - 0.574).abs() < 5e-4, "{r}");
        for at in [-0.5, 0.0, 0.5, 1.0] {
            let discs = RoughMaxwellian::new(2, 0.7, at, 0.5).ratio_translational_noise().unwrap();
            let spheres = RoughMaxwellian::new(3, 0.7, at, 0.4).ratio_translational_noise().unwrap();
            assert!((discs - (1.0 + at) / (4.0 - 2.0 * at)).abs() < 1e-14);
            assert!((spheres - 2.0 * (1.0 + at) / (9.0 - 5.0 * at)).abs() < 1e-14);
        }
        for d in [2, 3] {
            let m = RoughMaxwellian::new(d, 0.8, -1.0, if d == 2 { 0.5 } else { 0.4 });
            let smooth = super::super::reduced_cooling_rate(0.8, d, 0.0);
            assert!((m.rate * m.a - smooth).abs() < 1e-14);
            assert!(m.ratio_free_cooling().is_none() && m.ratio_translational_noise().is_none());
            // Both ratios solve their balances.
            let m = RoughMaxwellian::new(d, 0.7, 0.3, 0.45);
            let r = m.ratio_free_cooling().unwrap();
            let (dt, dr) = m.rates(1.0, r, 1.0);
            assert!((dt - dr / r).abs() < 1e-12, "equal decay rates");
            // The relaxation rate is the slope of dR/dτ at the root (numerically).
            let f = |x: f64| {
                let (dt, dr) = m.rates(1.0, x, 1.0);
                (dr - x * dt) / m.rate / m.per_collision().recip()
            };
            let h = 1e-6;
            let slope = (f(r + h) - f(r - h)) / (2.0 * h);
            assert!((slope + m.ratio_relaxation_per_collision(true).unwrap()).abs() < 1e-6, "slope {slope}");
            let t = m.stationary_temperature(1.3, 0.7).unwrap();
            let (dt, dr) = m.rates(t, m.ratio_translational_noise().unwrap() * t, 0.7);
            assert!((dt + 2.0 * 1.3).abs() < 1e-12 && dr.abs() < 1e-12);
        }
    }
}
