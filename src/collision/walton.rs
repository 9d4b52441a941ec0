//! Rough particles with Coulomb friction: Walton's three-parameter model (Walton &
//! Braun, J. Rheol. 30, 949, 1986; Luding et al., PRE 58, 3416, 1998; PHYSICS.md §4).
//!
//! As [`super::Rough`], with the tangential coefficient β of each collision chosen
//! between sticking (β0) and Coulomb sliding. The impulse of the rough rule with
//! coefficient β has |J_t| = q(1+β)/(2(1+q)) |g_t| and |J_n| = (1+α_n)/2 (g·σ̂); the
//! Coulomb bound |J_t| ≤ μ|J_n| (μ = `friction`) holds when
//!
//! 1 + β ≤ μ(1+α_n)(1 + 1/q) (g·σ̂)/|g_t|,
//!
//! so β = min(β0, −1 + μ(1+α_n)(1 + 1/q)(g·σ̂)/|g_t|): sticking at β0 while the bound
//! allows it, sliding (|J_t| = μ|J_n|) otherwise. The two branches meet continuously
//! where the bound equals β0; −1 ≤ β ≤ β0 always. μ = 0 is smooth (β = −1), μ → ∞ is
//! the rough rule at α_t = β0.

use super::rough::{rough_impulse, tangential_velocity};
use super::{CollisionRule, Context, Outcome};
use crate::particles::Particles;
use crate::geometry::{dot, Dim, Geometry, Rotation};
use crate::rng::Stream;

/// The `walton` rule.
#[derive(Clone, Copy, Debug)]
pub struct Walton {
    pub alpha_n: f64,
    /// Tangential restitution while sticking, in [−1, 1].
    pub beta0: f64,
    /// The Coulomb coefficient μ ≥ 0.
    pub friction: f64,
    /// I/(m a²).
    pub q: f64,
}

impl Walton {
    /// β of a collision with normal speed g·σ̂ and tangential contact speed |g_t|,
    /// and whether the Coulomb bound set it (sliding).
    #[inline(always)]
    pub fn tangential_coefficient(&self, g_normal: f64, g_t_norm: f64) -> (f64, bool) {
        // β0 ≥ −1 + bound ⇔ (1 + β0)|g_t| ≥ bound·|g_t|: compared without dividing, so
        // that g_t = 0 (nothing to slide) sticks.
        let bound = self.friction * (1.0 + self.alpha_n) * (1.0 + 1.0 / self.q) * g_normal;
        if (1.0 + self.beta0) * g_t_norm > bound {
            (-1.0 + bound / g_t_norm, true)
        } else {
            (self.beta0, false)
        }
    }
}

impl<const D: usize> CollisionRule<D> for Walton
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
        let (beta, sliding) = self.tangential_coefficient(g_normal, dot(&g_t, &g_t).sqrt());
        Outcome { sliding, ..rough_impulse(particles, i, j, sigma, g_normal, &g_t, self.alpha_n, beta, self.q) }
    }

    fn inertia(&self) -> f64 {
        self.q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::rough::tests::{energy, pair};
    use crate::collision::rough::Rough;
    use crate::geometry::ImpactSampler;
    use crate::rng::replica_stream;
    use quickcheck::{quickcheck, TestResult};

    fn rule(raw: (u16, u16, u16)) -> Walton {
        Walton {
            alpha_n: (raw.0 % 1001) as f64 / 1000.0,
            beta0: (raw.1 % 2001) as f64 / 1000.0 - 1.0,
            friction: (raw.2 % 3001) as f64 / 1000.0,
            q: 0.5,
        }
    }

    /// −1 ≤ β ≤ β0 always; sticking gives β0 exactly and leaves |J_t| ≤ μ|J_n|;
    /// sliding gives |J_t| = μ|J_n| to rounding.
    #[test]
    fn branches_and_bounds() {
        fn prop(raw: (u16, u16, u16), gn: u16, gt: u16) -> TestResult {
            let w = rule(raw);
            let (gn, gt) = (gn as f64 / 100.0 + 1e-3, gt as f64 / 100.0);
            let (beta, sliding) = w.tangential_coefficient(gn, gt);
            let jt = w.q * (1.0 + beta) / (2.0 * (1.0 + w.q)) * gt;
            let jn = (1.0 + w.alpha_n) / 2.0 * gn;
            let in_range = (-1.0..=w.beta0).contains(&beta);
            let ok = if sliding { (jt - w.friction * jn).abs() <= 1e-12 * (1.0 + jn) } else { beta == w.beta0 && jt <= w.friction * jn * (1.0 + 1e-12) };
            TestResult::from_bool(in_range && ok)
        }
        quickcheck(prop as fn((u16, u16, u16), u16, u16) -> TestResult);
    }

    /// β is continuous where the branches meet: just below and just above the
    /// switching ratio |g_t|/(g·σ̂) the two β differ by O(ε).
    #[test]
    fn continuous_at_the_switch() {
        for (an, b0, mu) in [(0.7, 0.5, 0.5), (0.9, -0.2, 0.1), (0.3, 1.0, 2.0)] {
            let w = Walton { alpha_n: an, beta0: b0, friction: mu, q: 0.4 };
            let gn = 1.3;
            // Switch where (1 + β0)|g_t| = μ(1+α_n)(1+1/q)g·σ̂.
            let gt_switch = mu * (1.0 + an) * (1.0 + 1.0 / w.q) * gn / (1.0 + b0);
            let eps = 1e-9;
            let (below, s0) = w.tangential_coefficient(gn, gt_switch * (1.0 - eps));
            let (above, s1) = w.tangential_coefficient(gn, gt_switch * (1.0 + eps));
            println!("α_n {an}, β0 {b0}, μ {mu}: β = {below} (sticking {}) | {above} (sliding {s1})", !s0);
            assert!(!s0 && s1);
            assert!((below - above).abs() < 1e-7, "jump {}", below - above);
        }
    }

    /// The full collision keeps the rough rule's conservation laws and ΔE formula at
    /// the β it chose, in 2D and 3D.
    fn energy_at_beta<const D: usize>(raw: (u16, u16, u16), v: Vec<i16>, seed: u64) -> TestResult
    where
        Dim<D>: Rotation<D> + ImpactSampler<D>,
    {
        let w = Walton { q: crate::collision::rough::default_inertia(D), ..rule(raw) };
        let Some((before, sigma, gn)) = pair::<D>(&v, seed) else {
            return TestResult::discard();
        };
        let gt = tangential_velocity(&before, 0, 1, &sigma, gn);
        let (beta, _) = w.tangential_coefficient(gn, dot(&gt, &gt).sqrt());
        let context = Context { mean_square: f64::NAN, scale: 1.0 };
        let mut rng = replica_stream(seed, 1);
        let (mut a, mut b) = (before.clone(), before.clone());
        let out = w.collide(&mut a, 0, 1, &sigma, gn, &context, &mut rng);
        Rough { alpha_n: w.alpha_n, alpha_t: beta, q: w.q }.collide(&mut b, 0, 1, &sigma, gn, &context, &mut rng);
        let expected = -(1.0 - w.alpha_n * w.alpha_n) * gn * gn / 4.0 - w.q / (1.0 + w.q) * (1.0 - beta * beta) * dot(&gt, &gt) / 4.0;
        let tol = 1e-12 * (1.0 + energy(&before, w.q));
        let same = a.velocity == b.velocity && <Dim<D> as Geometry>::flatten_spins(&a.spin) == <Dim<D> as Geometry>::flatten_spins(&b.spin);
        TestResult::from_bool(same && (energy(&a, w.q) - energy(&before, w.q) - expected).abs() <= tol && (out.delta_energy - expected).abs() <= tol)
    }

    #[test]
    fn walton_is_rough_at_its_beta() {
        quickcheck(energy_at_beta::<2> as fn((u16, u16, u16), Vec<i16>, u64) -> TestResult);
        quickcheck(energy_at_beta::<3> as fn((u16, u16, u16), Vec<i16>, u64) -> TestResult);
    }
}
