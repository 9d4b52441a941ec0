//! Energy injection between collisions (PHYSICS.md §5). One file per forcing.
//!
//! A forcing with `LAZY = true` is integrated exactly and lazily: each particle
//! keeps the time of its last update, and `advance` brings it from there to the
//! present just before it takes part in a candidate collision or a snapshot.

pub mod multiplicative;
pub mod none;
pub mod white_noise;

pub use multiplicative::Multiplicative;
pub use none::FreeCooling;
pub use white_noise::WhiteNoise;

use crate::rng::Stream;

pub trait Forcing: Clone + Send + Sync {
    /// Particles carry update clocks (only then does the engine allocate them).
    const LAZY: bool;
    /// The dynamics without forcing has no intrinsic velocity scale, so the engine
    /// may store rescaled velocities and renormalise them (free cooling).
    const SCALE_FREE: bool;
    /// The injected energy is not known a priori (multiplicative noise): the engine
    /// adds up the energy change of every kick in `Counters::injected`.
    const COUNTS_INJECTION: bool = false;

    /// Advances one particle's velocity over an interval `dt` of physical time.
    fn advance<const D: usize>(&self, velocity: &mut [f64; D], dt: f64, rng: &mut Stream);

    /// Advances the two particles of a candidate, `a` over `dt_a` then `b` over
    /// `dt_b`, as two calls of `advance` do. A forcing whose integration is a chain
    /// of dependent sub-steps (multiplicative) interleaves the two chains, which the
    /// CPU then runs side by side; `INTERLEAVED` says the engine should call this
    /// instead of `advance` twice.
    #[inline(always)]
    fn advance_pair<const D: usize>(&self, a: &mut [f64; D], dt_a: f64, b: &mut [f64; D], dt_b: f64, rng: &mut Stream) {
        self.advance(a, dt_a, rng);
        self.advance(b, dt_b, rng);
    }

    /// Whether the engine advances candidates with `advance_pair` (see there).
    const INTERLEAVED: bool = false;

    /// Advances one particle's reduced spin components over `dt` (rules with spins
    /// only; nothing for forcings that act on translations alone).
    #[inline(always)]
    fn advance_spin(&self, _spin: &mut [f64], _dt: f64, _rng: &mut Stream) {}

    /// This forcing acting on velocities and spins stored divided by e^`log_scale`
    /// (the engine renormalises a gas that heats or cools without bound), so that
    /// the physical dynamics is unchanged. Computed from the physical forcing and the
    /// scale alone, so that a resumed run gets the same bits; `at_scale(0)` is
    /// `self` exactly.
    fn at_scale(&self, log_scale: f64) -> Self;
}
