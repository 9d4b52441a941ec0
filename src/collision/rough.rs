//! Rough inelastic hard discs and spheres: constant normal and tangential
//! restitution (Huthmann & Zippelius, PRE 56, R6275, 1997; Luding, Huthmann,
//! McNamara & Zippelius, PRE 58, 3416, 1998; PHYSICS.md §4).
//!
//! Spins are stored reduced, w = aω (a = σ/2, velocity units), with moment of
//! inertia I = q m a² (q = 1/2 uniform discs, 2/5 uniform spheres), so that the
//! rotational energy of a particle is q|w|²/2 (m = 1). With g = v_i − v_j, σ̂ the unit
//! vector from i to j (g·σ̂ > 0) and the contact relative velocity
//!
//! g_c = g + (w_i + w_j) × σ̂,  g_n = (g·σ̂)σ̂,  g_t = g_c − (g_c·σ̂)σ̂,
//!
//! the rule g_n' = −α_n g_n, g_t' = −α_t g_t follows from one impulse J on i (−J on
//! j): Δv_i = J, ΔI ω_i = aσ̂ × J = ΔI ω_j, so Δg_c = 2J_n + 2(1 + 1/q)J_t and
//!
//! J = −η_n g_n − η_t g_t,  η_n = (1+α_n)/2,  η_t = q(1+α_t)/(2(1+q)),
//! Δw_i = Δw_j = (1/q) σ̂ × J = −(η_t/q) σ̂ × g_t,
//! ΔE = −(1−α_n²)(g·σ̂)²/4 − (q/(1+q))(1−α_t²)|g_t|²/4.
//!
//! Linear momentum is conserved (±J), and so is the angular momentum about the
//! contact point (the impulse acts there). α_t = −1 gives η_t = 0: smooth spheres,
//! spins untouched, and exactly the arithmetic of [`super::Constant`].

use super::{CollisionRule, Context, Outcome};
use crate::particles::Particles;
use crate::geometry::{difference, dot, Dim, Geometry, Rotation};
use crate::rng::Stream;

/// The `rough` rule: constant normal and tangential restitution.
#[derive(Clone, Copy, Debug)]
pub struct Rough {
    pub alpha_n: f64,
    /// −1 smooth, 0 no tangential rebound, +1 perfectly rough (elastic reversal).
    pub alpha_t: f64,
    /// I/(m a²).
    pub q: f64,
}

/// The default reduced moment of inertia of a uniform particle: 1/2 for a disc
/// (d = 2), 2/5 for a sphere (d = 3).
pub fn default_inertia(dimension: usize) -> f64 {
    if dimension == 2 {
        0.5
    } else {
        0.4
    }
}

/// g_t of the pair (i, j) at impact σ̂.
#[inline(always)]
pub fn tangential_velocity<const D: usize>(particles: &Particles<D>, i: usize, j: usize, sigma: &[f64; D], g_normal: f64) -> [f64; D]
where
    Dim<D>: Rotation<D>,
{
    let g = difference(&particles.velocity[i], &particles.velocity[j]);
    let w_sum = <Dim<D> as Rotation<D>>::spin_sum(&particles.spin[i], &particles.spin[j]);
    <Dim<D> as Rotation<D>>::contact_tangential(&g, &w_sum, sigma, g_normal)
}

/// Applies the rough-particle impulse with tangential coefficient `alpha_t` to the
/// pair, given g_t (shared by `rough` and `walton`). The normal part is computed
/// exactly as [`super::smooth_impulse`] computes it, and nothing tangential is done
/// when η_t = 0, so that α_t = −1 reproduces the smooth rule bit for bit.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn rough_impulse<const D: usize>(
    particles: &mut Particles<D>,
    i: usize,
    j: usize,
    sigma: &[f64; D],
    g_normal: f64,
    g_t: &[f64; D],
    alpha_n: f64,
    alpha_t: f64,
    q: f64,
) -> Outcome
where
    Dim<D>: Rotation<D>,
{
    let mut outcome = super::smooth_impulse(particles, i, j, sigma, g_normal, alpha_n);
    let eta_t = q * (1.0 + alpha_t) / (2.0 * (1.0 + q));
    if eta_t != 0.0 {
        let (mut vi, mut vj) = (particles.velocity[i], particles.velocity[j]);
        for k in 0..D {
            vi[k] -= eta_t * g_t[k];
            vj[k] += eta_t * g_t[k];
        }
        particles.velocity[i] = vi;
        particles.velocity[j] = vj;
        let dw = <Dim<D> as Rotation<D>>::cross_to_spin(sigma, g_t);
        <Dim<D> as Rotation<D>>::add_scaled(&mut particles.spin[i], -eta_t / q, &dw);
        <Dim<D> as Rotation<D>>::add_scaled(&mut particles.spin[j], -eta_t / q, &dw);
        outcome.delta_energy -= q / (1.0 + q) * (1.0 - alpha_t * alpha_t) * dot(g_t, g_t) / 4.0;
    }
    outcome
}

impl<const D: usize> CollisionRule<D> for Rough
where
    Dim<D>: Geometry + Rotation<D>,
{
    const HAS_SPIN: bool = true;
    const NEEDS_MEAN_SQUARE: bool = false;
    const LOGS_RESTITUTION: bool = false;

    #[inline(always)]
    fn collide(
        &self,
        particles: &mut Particles<D>,
        i: usize,
        j: usize,
        sigma: &[f64; D],
        g_normal: f64,
        _context: &Context,
        _rng: &mut Stream,
    ) -> Outcome {
        let g_t = tangential_velocity(particles, i, j, sigma, g_normal);
        rough_impulse(particles, i, j, sigma, g_normal, &g_t, self.alpha_n, self.alpha_t, self.q)
    }

    fn inertia(&self) -> f64 {
        self.q
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::ImpactSampler;
    use crate::rng::replica_stream;
    use quickcheck::{quickcheck, TestResult};

    /// Two particles with velocities and spins from quickcheck's integers (kept in a
    /// physical range) and an impact drawn as the engine draws it. Returns the pair
    /// before and after, σ̂ and g·σ̂, or None for a degenerate pair.
    pub(crate) fn pair<const D: usize>(raw: &[i16], seed: u64) -> Option<(Particles<D>, [f64; D], f64)>
    where
        Dim<D>: Rotation<D> + ImpactSampler<D>,
    {
        let s = <Dim<D> as Rotation<D>>::SPIN_DIMENSION;
        if raw.len() < 2 * D + 2 * s {
            return None;
        }
        let x = |k: usize| raw[k] as f64 / 1000.0;
        let v: Vec<[f64; D]> = (0..2).map(|a| std::array::from_fn(|k| x(a * D + k))).collect();
        let mut p = Particles::<D>::new(v, true, false);
        for a in 0..2 {
            let comps = <Dim<D> as Geometry>::spin_components_mut(&mut p.spin[a]);
            for (c, w) in comps.iter_mut().enumerate() {
                *w = x(2 * D + a * s + c);
            }
        }
        let g = difference(&p.velocity[0], &p.velocity[1]);
        let norm = dot(&g, &g).sqrt();
        if norm < 1e-3 {
            return None;
        }
        let mut rng = replica_stream(seed, 0);
        let (sigma, gn) = Dim::<D>::impact(&mut rng, &g, norm);
        Some((p, sigma, gn))
    }

    /// Total energy Σ(|v|² + q|w|²)/2 of the pair.
    pub(crate) fn energy<const D: usize>(p: &Particles<D>, q: f64) -> f64
    where
        Dim<D>: Geometry,
    {
        let spins = <Dim<D> as Geometry>::flatten_spins(&p.spin);
        0.5 * (p.velocity.iter().map(|v| dot(v, v)).sum::<f64>() + q * spins.iter().map(|w| w * w).sum::<f64>())
    }

    /// Angular momentum of particle i about the contact point, r × v + (I/a)ω with
    /// r = −aσ̂ for i and +aσ̂ for j (a = 1 here: lengths in units of a); in 2D its z
    /// component. Returned per particle: each is conserved separately, since the
    /// impulse on a particle acts at that point.
    fn contact_angular_momentum<const D: usize>(p: &Particles<D>, a: usize, sigma: &[f64; D], q: f64) -> Vec<f64>
    where
        Dim<D>: Rotation<D>,
    {
        let sign = if a == 0 { -1.0 } else { 1.0 };
        let mut r = [0.0; D];
        for k in 0..D {
            r[k] = sign * sigma[k];
        }
        let orbital = <Dim<D> as Rotation<D>>::cross_to_spin(&r, &p.velocity[a]);
        let mut total = orbital;
        <Dim<D> as Rotation<D>>::add_scaled(&mut total, q, &p.spin[a]);
        let mut out = <Dim<D> as Geometry>::spin_components(&total).to_vec();
        out.truncate(<Dim<D> as Rotation<D>>::SPIN_DIMENSION);
        out
    }

    /// The properties of the issue, to rounding (relative 1e-12 of the pair's scale).
    fn properties<const D: usize>(an: u16, at: u16, raw: Vec<i16>, seed: u64) -> TestResult
    where
        Dim<D>: Rotation<D> + ImpactSampler<D>,
    {
        let alpha_n = (an % 1001) as f64 / 1000.0;
        let alpha_t = (at % 2001) as f64 / 1000.0 - 1.0;
        let q = default_inertia(D);
        let Some((before, sigma, gn)) = pair::<D>(&raw, seed) else {
            return TestResult::discard();
        };
        let rule = Rough { alpha_n, alpha_t, q };
        let mut after = before.clone();
        let mut rng = replica_stream(seed, 1);
        let context = Context { mean_square: f64::NAN, scale: 1.0 };
        let out = rule.collide(&mut after, 0, 1, &sigma, gn, &context, &mut rng);
        let scale = 1.0 + energy(&before, q);
        let tol = 1e-12 * scale;
        // Momentum.
        for k in 0..D {
            if (before.velocity[0][k] + before.velocity[1][k] - after.velocity[0][k] - after.velocity[1][k]).abs() > tol {
                return TestResult::error("momentum");
            }
        }
        // Angular momentum of each particle about the contact point.
        for a in 0..2 {
            let (l0, l1) = (contact_angular_momentum(&before, a, &sigma, q), contact_angular_momentum(&after, a, &sigma, q));
            if l0.iter().zip(&l1).any(|(x, y)| (x - y).abs() > tol) {
                return TestResult::error(format!("angular momentum of particle {a}: {l0:?} → {l1:?}"));
            }
        }
        // Normal and tangential restitution at the contact point.
        let gt0 = tangential_velocity(&before, 0, 1, &sigma, gn);
        let g1 = difference(&after.velocity[0], &after.velocity[1]);
        let gn1 = dot(&g1, &sigma);
        let gt1 = tangential_velocity(&after, 0, 1, &sigma, gn1);
        if (gn1 + alpha_n * gn).abs() > tol {
            return TestResult::error(format!("g_n' = {gn1}, expected {}", -alpha_n * gn));
        }
        if (0..D).any(|k| (gt1[k] + alpha_t * gt0[k]).abs() > tol) {
            return TestResult::error(format!("g_t' = {gt1:?}, expected −α_t × {gt0:?}"));
        }
        // The energy change of the formula, both measured and reported.
        let expected = -(1.0 - alpha_n * alpha_n) * gn * gn / 4.0 - q / (1.0 + q) * (1.0 - alpha_t * alpha_t) * dot(&gt0, &gt0) / 4.0;
        let measured = energy(&after, q) - energy(&before, q);
        if (measured - expected).abs() > tol || (out.delta_energy - expected).abs() > tol {
            return TestResult::error(format!("ΔE measured {measured}, reported {}, formula {expected}", out.delta_energy));
        }
        TestResult::passed()
    }

    #[test]
    fn rough_properties_2d() {
        quickcheck(properties::<2> as fn(u16, u16, Vec<i16>, u64) -> TestResult);
    }

    #[test]
    fn rough_properties_3d() {
        quickcheck(properties::<3> as fn(u16, u16, Vec<i16>, u64) -> TestResult);
    }

    /// α_t = −1 leaves spins untouched and the velocities bit-identical to the
    /// smooth rule at α = α_n.
    fn smooth_limit<const D: usize>(an: u16, raw: Vec<i16>, seed: u64) -> TestResult
    where
        Dim<D>: Rotation<D> + ImpactSampler<D>,
    {
        let alpha_n = (an % 1001) as f64 / 1000.0;
        let Some((before, sigma, gn)) = pair::<D>(&raw, seed) else {
            return TestResult::discard();
        };
        let context = Context { mean_square: f64::NAN, scale: 1.0 };
        let mut rng = replica_stream(seed, 1);
        let (mut rough, mut smooth) = (before.clone(), before.clone());
        let a = Rough { alpha_n, alpha_t: -1.0, q: default_inertia(D) }.collide(&mut rough, 0, 1, &sigma, gn, &context, &mut rng);
        let b = super::super::Constant { alpha: alpha_n }.collide(&mut smooth, 0, 1, &sigma, gn, &context, &mut rng);
        let same_v = rough.velocity.iter().flatten().zip(smooth.velocity.iter().flatten()).all(|(x, y)| x.to_bits() == y.to_bits());
        let spins0 = <Dim<D> as Geometry>::flatten_spins(&before.spin);
        let spins1 = <Dim<D> as Geometry>::flatten_spins(&rough.spin);
        let same_w = spins0.iter().zip(spins1).all(|(x, y)| x.to_bits() == y.to_bits());
        TestResult::from_bool(same_v && same_w && a.delta_energy.to_bits() == b.delta_energy.to_bits())
    }

    #[test]
    fn smooth_limit_is_bit_identical() {
        quickcheck(smooth_limit::<2> as fn(u16, Vec<i16>, u64) -> TestResult);
        quickcheck(smooth_limit::<3> as fn(u16, Vec<i16>, u64) -> TestResult);
    }
}
