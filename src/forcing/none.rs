//! No forcing: free cooling (homogeneous cooling state), dT/dt = −ζT, whose
//! Maxwellian-order solution is Haff's law T(t) = T₀/(1 + ζ(T₀)t/2)² (PHYSICS.md §5).

use super::Forcing;
use crate::rng::Stream;

#[derive(Clone, Copy, Debug)]
pub struct FreeCooling;

impl Forcing for FreeCooling {
    const LAZY: bool = false;
    const SCALE_FREE: bool = true;

    #[inline(always)]
    fn advance<const D: usize>(&self, _velocity: &mut [f64; D], _dt: f64, _rng: &mut Stream) {}

    fn at_scale(&self, _log_scale: f64) -> Self {
        *self
    }
}
