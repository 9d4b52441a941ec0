//! Binary collision rules (PHYSICS.md §4). One file per rule; each states its
//! maths in its doc comment and carries its own property tests.
//!
//! A rule sees the pair only through [`Particles`]: velocities always, spins only
//! if the rule declares `HAS_SPIN` (the engine allocates them only then).

pub mod constant;
pub mod correlated;
pub mod kernel;
pub mod random;
pub mod rough;
pub mod walton;

pub use constant::Constant;
pub use correlated::Correlated;
pub use random::RandomRestitution;
pub use rough::Rough;
pub use walton::Walton;

use crate::particles::Particles;
use crate::geometry::Geometry;
use crate::geometry::Dim;
use crate::rng::Stream;

/// What a collision did, for the engine's energy accounting and observables.
#[derive(Clone, Copy, Debug)]
pub struct Outcome {
    /// Change of kinetic energy (translational and rotational, m = 1), in stored units.
    pub delta_energy: f64,
    /// The normal restitution coefficient applied in this collision.
    pub restitution: f64,
    /// g̃ = |g·σ̂|/v0 where the rule computed it (correlated restitution), else NaN.
    pub reduced_speed: f64,
    /// The Coulomb bound set the tangential coefficient below its sticking value
    /// (Walton's rule; false for every other rule).
    pub sliding: bool,
}

/// What the engine knows of the whole gas at the moment of a collision, for rules
/// that depend on its velocity scale.
#[derive(Clone, Copy, Debug)]
pub struct Context {
    /// ⟨|v|²⟩ of the stored velocities, kept up to date after every collision, and
    /// only for rules with `NEEDS_MEAN_SQUARE` (NaN otherwise).
    pub mean_square: f64,
    /// Physical velocity / stored velocity.
    pub scale: f64,
}

/// A collision rule. `collide` is called once per accepted collision with the
/// impact direction σ̂ (unit vector from i to j) and g·σ̂ > 0, where g = v_i − v_j.
pub trait CollisionRule<const D: usize>: Clone + Send + Sync
where
    Dim<D>: Geometry,
{
    /// Whether particles carry spins for this rule.
    const HAS_SPIN: bool;
    /// Whether the rule reads `Context::mean_square` (the engine then keeps the sum
    /// of |v|² up to date after every collision and noise kick).
    const NEEDS_MEAN_SQUARE: bool;
    /// Whether the restitution coefficient is random, so that the engine logs the
    /// values it applies (the collision-weighted μ(α), PHYSICS.md §6).
    const LOGS_RESTITUTION: bool;

    #[allow(clippy::too_many_arguments)]
    fn collide(
        &self,
        particles: &mut Particles<D>,
        i: usize,
        j: usize,
        sigma: &[f64; D],
        g_normal: f64,
        context: &Context,
        rng: &mut Stream,
    ) -> Outcome;

    /// The reduced moment of inertia q = I/(m a²) of rules with spins (0 otherwise):
    /// the rotational energy of a particle is q|w|²/2 in reduced spins w = aω.
    fn inertia(&self) -> f64 {
        0.0
    }
}

/// Applies the smooth-sphere impulse of a normal restitution coefficient α:
/// v_i' = v_i − ((1+α)/2)(g·σ̂)σ̂, v_j' = v_j + ((1+α)/2)(g·σ̂)σ̂, so that the normal
/// relative velocity becomes −α(g·σ̂) and ΔE = −(1−α²)(g·σ̂)²/4. Shared by every
/// rule without tangential forces (constant, random, correlated restitution).
#[inline(always)]
pub fn smooth_impulse<const D: usize>(
    particles: &mut Particles<D>,
    i: usize,
    j: usize,
    sigma: &[f64; D],
    g_normal: f64,
    alpha: f64,
) -> Outcome
where
    Dim<D>: Geometry,
{
    let impulse = 0.5 * (1.0 + alpha) * g_normal;
    let (mut vi, mut vj) = (particles.velocity[i], particles.velocity[j]);
    for k in 0..D {
        vi[k] -= impulse * sigma[k];
        vj[k] += impulse * sigma[k];
    }
    particles.velocity[i] = vi;
    particles.velocity[j] = vj;
    Outcome { delta_energy: -0.25 * (1.0 - alpha * alpha) * g_normal * g_normal, restitution: alpha, reduced_speed: f64::NAN, sliding: false }
}
