//! Smooth inelastic hard spheres with a constant normal restitution coefficient.
//!
//! With g = v_i − v_j and impact direction σ̂ (g·σ̂ > 0):
//!
//! v_i' = v_i − ((1+α)/2)(g·σ̂)σ̂,  v_j' = v_j + ((1+α)/2)(g·σ̂)σ̂,  0 ≤ α ≤ 1,
//!
//! so that g'·σ̂ = −α g·σ̂, the tangential relative velocity is unchanged, momentum
//! is conserved exactly and ΔE = −(1−α²)(g·σ̂)²/4 (PHYSICS.md §4).

use super::{smooth_impulse, CollisionRule, Context, Outcome};
use crate::particles::Particles;
use crate::geometry::{Dim, Geometry};
use crate::rng::Stream;

/// The `constant` rule: a fixed normal restitution coefficient.
#[derive(Clone, Copy, Debug)]
pub struct Constant {
    pub alpha: f64,
}

impl<const D: usize> CollisionRule<D> for Constant
where
    Dim<D>: Geometry,
{
    const HAS_SPIN: bool = false;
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
        smooth_impulse(particles, i, j, sigma, g_normal, self.alpha)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Context;
    use crate::geometry::{dot, ImpactSampler};
    use crate::rng::replica_stream;
    use quickcheck::{quickcheck, TestResult};

    /// (v_i, v_j) before, (v_i', v_j') after, σ̂ and the outcome of one collision.
    type Collision<const D: usize> = ([f64; D], [f64; D], [f64; D], [f64; D], [f64; D], Outcome);

    /// One collision of two particles with velocities built from quickcheck's
    /// integers (kept in a physical range), impact drawn as the engine draws it.
    fn collide_once<const D: usize>(alpha: f64, raw: &[i16], seed: u64) -> Option<Collision<D>>
    where
        Dim<D>: Geometry + ImpactSampler<D>,
    {
        if raw.len() < 2 * D {
            return None;
        }
        let mut vi = [0.0; D];
        let mut vj = [0.0; D];
        for k in 0..D {
            vi[k] = raw[k] as f64 / 1000.0;
            vj[k] = raw[D + k] as f64 / 1000.0;
        }
        let mut g = [0.0; D];
        for k in 0..D {
            g[k] = vi[k] - vj[k];
        }
        let norm = dot(&g, &g).sqrt();
        if norm < 1e-3 {
            return None;
        }
        let mut rng = replica_stream(seed, 0);
        let (sigma, gn) = Dim::<D>::impact(&mut rng, &g, norm);
        let mut p = Particles::<D>::new(vec![vi, vj], false, false);
        let context = Context { mean_square: f64::NAN, scale: 1.0 };
        let out = Constant { alpha }.collide(&mut p, 0, 1, &sigma, gn, &context, &mut rng);
        Some((vi, vj, p.velocity[0], p.velocity[1], sigma, out))
    }

    /// The four properties of the issue, in dimension D, to rounding (relative 1e-12).
    fn properties<const D: usize>(alpha_raw: u16, raw: Vec<i16>, seed: u64) -> TestResult
    where
        Dim<D>: Geometry + ImpactSampler<D>,
    {
        let alpha = (alpha_raw % 1001) as f64 / 1000.0;
        let Some((vi, vj, wi, wj, sigma, out)) = collide_once::<D>(alpha, &raw, seed) else {
            return TestResult::discard();
        };
        let scale = dot(&vi, &vi) + dot(&vj, &vj);
        let tol = 1e-12 * scale.max(1.0);
        for k in 0..D {
            // Momentum conserved.
            if ((vi[k] + vj[k]) - (wi[k] + wj[k])).abs() > 1e-12 * scale.sqrt().max(1.0) {
                return TestResult::failed();
            }
        }
        let e_before = 0.5 * scale;
        let e_after = 0.5 * (dot(&wi, &wi) + dot(&wj, &wj));
        let g: Vec<f64> = (0..D).map(|k| vi[k] - vj[k]).collect();
        let gp: Vec<f64> = (0..D).map(|k| wi[k] - wj[k]).collect();
        let gn: f64 = (0..D).map(|k| g[k] * sigma[k]).sum();
        let gpn: f64 = (0..D).map(|k| gp[k] * sigma[k]).sum();
        let expected_de = -(1.0 - alpha * alpha) * gn * gn / 4.0;
        let ok_energy = (e_after - e_before - expected_de).abs() <= tol
            && (out.delta_energy - expected_de).abs() <= tol;
        let ok_normal = (gpn + alpha * gn).abs() <= 1e-12 * gn.abs().max(1.0) * 4.0;
        let ok_elastic = alpha != 1.0 || (e_after - e_before).abs() <= tol;
        TestResult::from_bool(ok_energy && ok_normal && ok_elastic && gn > 0.0)
    }

    #[test]
    fn collision_properties_1d() {
        quickcheck(properties::<1> as fn(u16, Vec<i16>, u64) -> TestResult);
    }
    #[test]
    fn collision_properties_2d() {
        quickcheck(properties::<2> as fn(u16, Vec<i16>, u64) -> TestResult);
    }
    #[test]
    fn collision_properties_3d() {
        quickcheck(properties::<3> as fn(u16, Vec<i16>, u64) -> TestResult);
    }

    /// α = 1 conserves energy to rounding (asserted separately, for a clear failure).
    #[test]
    fn elastic_conserves_energy() {
        fn prop(raw: Vec<i16>, seed: u64) -> TestResult {
            let Some((vi, vj, wi, wj, _, out)) = collide_once::<3>(1.0, &raw, seed) else {
                return TestResult::discard();
            };
            let before = dot(&vi, &vi) + dot(&vj, &vj);
            let after = dot(&wi, &wi) + dot(&wj, &wj);
            TestResult::from_bool((before - after).abs() <= 1e-12 * before && out.delta_energy == 0.0)
        }
        quickcheck(prop as fn(Vec<i16>, u64) -> TestResult);
    }
}
