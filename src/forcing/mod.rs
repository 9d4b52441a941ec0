//! Energy injection between collisions (PHYSICS.md §5). One file per forcing.
//!
//! A forcing with `LAZY = true` is integrated exactly and lazily: each particle
//! keeps the time of its last update, and `advance` brings it from there to the
//! present just before it takes part in a candidate collision or a snapshot. A
//! forcing with `SWEPT = true` may instead be integrated by sweeps over all
//! particles at fixed intervals (see `Forcing::SWEPT`).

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

    /// The forcing may be integrated by sweeps instead of lazily (multiplicative
    /// driving): every `sweep_interval` of physical time the engine gives every
    /// particle one step of `sweep`, and candidates between two sweeps see the
    /// velocities of the last one (a splitting of collisions and forcing). Only then
    /// does the engine compile the sweep branch into its loop.
    const SWEPT: bool = false;

    /// The sweep interval in physical time, or `None` when this instance is
    /// integrated lazily with `advance` (multiplicative driving at δ = 0, where the
    /// lazy update is exact). Used only when `SWEPT`.
    fn sweep_interval(&self) -> Option<f64> {
        None
    }

    /// One step of length `dt` for every particle, in index order (used only when
    /// `sweep_interval` is `Some`).
    fn sweep<const D: usize>(&self, _velocity: &mut [[f64; D]], _dt: f64, _rng: &mut Stream) -> Sweep {
        Sweep::default()
    }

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

/// What a sweep changed, in stored units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sweep {
    /// Σ(|v'|² − |v|²) over the particles.
    pub gain: f64,
    /// max |v'|² after the sweep.
    pub fastest: f64,
}
