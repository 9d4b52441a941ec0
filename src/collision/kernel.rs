//! The collision kernel: how often a pair collides and with which impact direction.
//! It is a type parameter of the engine (not a rule: every rule's impulse is the
//! same under either kernel), so that each kernel is compiled into its own loop and
//! the hard-sphere loop pays nothing for the other.
//!
//! - [`Hard`], inelastic hard spheres (PHYSICS.md §3): a pair with relative velocity g
//!   collides at rate (nσ^(d−1)/(N−1)) Θ(g·σ̂)(g·σ̂) dσ̂. The engine draws candidates at
//!   a rate set by a majorant of |g|, σ̂ from the density ∝ (ĝ·σ̂)⁺, and accepts with
//!   |g|/g_max.
//! - [`Maxwell`], the inelastic Maxwell model (IMM) as Ernst & Brito define it
//!   (Europhys. Lett. 58, 182, 2002; J. Stat. Phys. 109, 407, 2002; the same model
//!   in 1D as Ben-Naim & Krapivsky, Phys. Rev. E 61, R5, 2000, and Baldassarri,
//!   Marconi & Puglisi, Europhys. Lett. 58, 14, 2002): the Boltzmann equation
//!   ∂f/∂t = ν0 ∫dw ⟨(1/α) f(v**)f(w**) − f(v)f(w)⟩_σ̂ with ⟨…⟩_σ̂ the average over
//!   σ̂ uniform on the unit sphere (|S^(d−1)| = 2, 2π, 4π) and a collision frequency
//!   ν0 per particle that depends on no velocity. The collision rule is the rule's
//!   own (constant or random α: v_i' = v_i − ((1+α)/2)(g·σ̂)σ̂), so only the rate
//!   and σ̂'s law differ from hard spheres. In the N-particle DSMC every pair
//!   collides at rate ν0/(N−1): candidates arrive at the constant total rate
//!   Λ = Nν0/2 and every candidate is a collision (no majorant, no rejection), so
//!   the time of the K-th collision is Gamma(K)/Λ whatever the velocities.
//!
//! ν0 is the scene key `collision.frequency` (default 1), in inverse units of the
//! scene's time: each particle collides ν0 times per unit time on average.

use crate::geometry::{Dim, Geometry, ImpactSampler};
use crate::rng::Stream;

/// A collision kernel (see the module documentation).
pub trait Kernel<const D: usize>: Copy + Clone + Send + Sync + std::fmt::Debug + 'static
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    /// Whether the collision rate is independent of the velocities (every candidate
    /// is a collision at the total rate `N·frequency/2`).
    const MAXWELL: bool;

    /// Collisions per particle per unit time (Maxwell only; NaN for hard spheres,
    /// whose rate follows |g|).
    fn frequency(&self) -> f64;

    /// σ̂ and g·σ̂ (> 0) of an accepted collision, given g and |g|.
    fn impact(rng: &mut Stream, g: &[f64; D], g_norm: f64) -> ([f64; D], f64);
}

/// Inelastic hard spheres: the rate ∝ (g·σ̂)⁺ of PHYSICS.md §3 (the default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Hard;

impl<const D: usize> Kernel<D> for Hard
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    const MAXWELL: bool = false;

    fn frequency(&self) -> f64 {
        f64::NAN
    }

    #[inline(always)]
    fn impact(rng: &mut Stream, g: &[f64; D], g_norm: f64) -> ([f64; D], f64) {
        Dim::<D>::impact(rng, g, g_norm)
    }
}

/// The inelastic Maxwell model of Ernst & Brito: σ̂ uniform on the sphere, each
/// particle colliding `frequency` times per unit time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Maxwell {
    /// ν0: collisions per particle per unit time, in the units the engine runs in.
    pub frequency: f64,
}

impl<const D: usize> Kernel<D> for Maxwell
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    const MAXWELL: bool = true;

    fn frequency(&self) -> f64 {
        self.frequency
    }

    #[inline(always)]
    fn impact(rng: &mut Stream, g: &[f64; D], _g_norm: f64) -> ([f64; D], f64) {
        Dim::<D>::isotropic_impact(rng, g)
    }
}
