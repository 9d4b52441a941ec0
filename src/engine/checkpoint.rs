//! The whole state of a replica as plain data: enough to resume it with identical
//! bits (velocities, spins, clocks, time of the last sweep, majorant, scale, time, counters and the RNG's
//! seed, stream and word position), and the digest that identifies it.

use super::{Counters, Engine, Particles, RestitutionLog};
use crate::collision::kernel::Kernel;
use crate::collision::CollisionRule;
use crate::forcing::Forcing;
use crate::geometry::{Dim, Geometry, ImpactSampler};
use crate::rng::Stream;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Checkpoint {
    pub dimension: usize,
    pub density: f64,
    pub rescale_band: f64,
    pub time: f64,
    /// Time of the last sweep (swept forcings; 0 otherwise).
    pub last_sweep: f64,
    pub log_scale: f64,
    pub g_max: f64,
    pub pending: Vec<(u32, u32)>,
    pub counters: Counters,
    /// Velocity components, particle-major.
    pub velocity: Vec<f64>,
    /// Spin components, particle-major (empty for smooth rules).
    pub spin: Vec<f64>,
    /// Lazy-update clocks (empty for forcings that need none).
    pub clock: Vec<f64>,
    pub rng: Stream,
    /// The running Σ|v|² (rules with NEEDS_MEAN_SQUARE; its rounding is part of the
    /// state, so it is stored, not recomputed).
    pub sum_v2: f64,
    pub restitution: Option<RestitutionLog>,
    /// The speed tiers (free cooling only).
    #[serde(default)]
    pub tiers: Option<super::Tiers>,
}

impl<R, F, const D: usize, K> Engine<R, F, D, K>
where
    R: CollisionRule<D>,
    F: Forcing,
    K: Kernel<D>,
    Dim<D>: Geometry + ImpactSampler<D>,
{
    pub fn checkpoint(&self) -> Checkpoint {
        let p = &self.particles;
        Checkpoint {
            dimension: D,
            density: self.density,
            rescale_band: self.rescale_band,
            time: self.time,
            last_sweep: self.last_sweep,
            log_scale: self.log_scale,
            g_max: self.g_max,
            pending: self.pending.to_vec(),
            counters: self.counters,
            velocity: p.velocity.as_flattened().to_vec(),
            spin: p.spin.iter().flat_map(|s| <Dim<D> as Geometry>::spin_components(s).to_vec()).collect(),
            clock: p.clock.clone(),
            rng: self.rng.clone(),
            sum_v2: self.sum_v2,
            restitution: self.restitution.clone(),
            tiers: self.tiers.as_ref().map(super::Tiers::saved),
        }
    }

    /// As [`Engine::resume`], with the collision kernel `kernel` (the one the
    /// checkpointed run used: the checkpoint holds the state, not the model).
    pub fn resume_with_kernel(rule: R, kernel: K, forcing: F, c: &Checkpoint) -> Option<Self> {
        let n = c.velocity.len() / D;
        let spin_len = <Dim<D> as Geometry>::spin_components(&Default::default()).len();
        let spins_ok = if R::HAS_SPIN { c.spin.len() == n * spin_len } else { c.spin.is_empty() };
        let clocks_ok = if super::is_lazy(&forcing) { c.clock.len() == n } else { c.clock.is_empty() };
        let pair_ok = c.pending.len() == super::LOOKAHEAD
            && c.pending.iter().all(|&(i, j)| (i as usize) < n && (j as usize) < n && i != j);
        let log_ok = c.restitution.is_some() == R::LOGS_RESTITUTION;
        let tiers_ok = c.tiers.is_none() || super::is_tiered::<F, K, D>();
        if c.dimension != D || c.velocity.len() != n * D || n < 2 || !spins_ok || !clocks_ok || !pair_ok || !log_ok || !tiers_ok {
            return None;
        }
        let velocity: Vec<[f64; D]> = super::huge_page_vec(c.velocity.chunks_exact(D).map(|x| x.try_into().unwrap()));
        let tiers = match c.tiers.clone() {
            Some(t) => Some(t.restore(&velocity, 0.5 * c.g_max)?),
            None => None,
        };
        let mut particles = Particles::new(velocity, false, false);
        particles.clock = super::huge_page_vec(c.clock.iter().copied());
        if R::HAS_SPIN {
            particles.spin = if spin_len == 0 {
                vec![Default::default(); n]
            } else {
                super::huge_page_vec(c.spin.chunks_exact(spin_len).map(<Dim<D> as Geometry>::spin_from_components))
            };
        }
        Some(Engine {
            rule,
            kernel,
            forcing: forcing.at_scale(c.log_scale),
            physical_forcing: forcing,
            particles,
            rng: c.rng.clone(),
            density: c.density,
            rescale_band: c.rescale_band,
            time: c.time,
            last_sweep: c.last_sweep,
            log_scale: c.log_scale,
            g_max: c.g_max,
            pending: c.pending.clone().try_into().ok()?,
            counters: c.counters,
            sum_v2: c.sum_v2,
            restitution: c.restitution.clone(),
            tiers,
            tiers_allowed: true,
        })
    }

    /// 64-bit FNV-1a digest of the replica's whole state, the digest of its
    /// checkpoint (see [`Checkpoint::digest`]), read in place: at N = 10⁷ a copy of
    /// the state would double the run's memory.
    pub fn digest(&self) -> u64 {
        let p = &self.particles;
        State {
            dimension: D,
            scalars: [self.density, self.rescale_band, self.time, self.log_scale, self.g_max],
            last_sweep: self.last_sweep,
            pending: &self.pending,
            counters: &self.counters,
            velocity: p.velocity.as_flattened(),
            spin: <Dim<D> as Geometry>::flatten_spins(&p.spin),
            clock: &p.clock,
            rng: &self.rng,
            sum_v2: self.sum_v2,
            restitution: self.restitution.as_ref(),
            tiers: self.tiers.as_ref(),
        }
        .digest()
    }
}

impl Checkpoint {
    /// FNV-1a (64 bit) over the little-endian bytes of every field in a fixed order:
    /// the same bits give the same digest on every platform.
    pub fn digest(&self) -> u64 {
        State {
            dimension: self.dimension,
            scalars: [self.density, self.rescale_band, self.time, self.log_scale, self.g_max],
            last_sweep: self.last_sweep,
            pending: &self.pending,
            counters: &self.counters,
            velocity: &self.velocity,
            spin: &self.spin,
            clock: &self.clock,
            rng: &self.rng,
            sum_v2: self.sum_v2,
            restitution: self.restitution.as_ref(),
            tiers: self.tiers.as_ref(),
        }
        .digest()
    }
}

/// A replica's state borrowed from an engine or a checkpoint: one digest for both.
struct State<'a> {
    dimension: usize,
    /// Density, rescale band, time, log scale, majorant.
    scalars: [f64; 5],
    last_sweep: f64,
    pending: &'a [(u32, u32)],
    counters: &'a Counters,
    velocity: &'a [f64],
    spin: &'a [f64],
    clock: &'a [f64],
    rng: &'a Stream,
    sum_v2: f64,
    restitution: Option<&'a RestitutionLog>,
    tiers: Option<&'a super::Tiers>,
}

impl State<'_> {
    fn digest(&self) -> u64 {
        let mut h = Fnv::new();
        h.u64(self.dimension as u64);
        for x in self.scalars {
            h.f64(x);
        }
        let c = self.counters;
        for x in [c.candidates, c.collisions, c.majorant_exceedances, c.rescalings] {
            h.u64(x);
        }
        for &(i, j) in self.pending {
            h.u64(i as u64);
            h.u64(j as u64);
        }
        h.f64(c.worst_exceedance);
        h.f64(c.dissipated);
        for part in [self.velocity, self.spin, self.clock] {
            h.u64(part.len() as u64);
            for &x in part {
                h.f64(x);
            }
        }
        h.bytes(&self.rng.get_seed());
        h.u64(self.rng.get_stream());
        h.bytes(&self.rng.get_word_pos().to_le_bytes());
        h.f64(self.sum_v2);
        // Only rules with spins can slide, and only forcings that count their
        // injection have one: the digests of the other models stay as they were.
        if !self.spin.is_empty() {
            h.u64(c.sliding);
        }
        if c.injected != 0.0 {
            h.f64(c.injected);
        }
        if self.last_sweep != 0.0 {
            h.f64(self.last_sweep);
        }
        if let Some(log) = self.restitution {
            for x in log.alpha.iter().chain(&log.joint).chain(&log.hill_count) {
                h.u64(*x);
            }
            for x in &log.hill_log_sum {
                h.f64(*x);
            }
        }
        // The tiers of free cooling, when it keeps them (no other model does).
        if let Some(t) = self.tiers {
            h.f64(t.threshold2);
            h.u64(t.slots as u64);
            for &k in &t.fast {
                h.u64(k as u64);
            }
        }
        h.0
    }
}

/// Fowler–Noll–Vo 1a, 64-bit.
pub struct Fnv(pub u64);

impl Fnv {
    pub fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    pub fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
}

impl Default for Fnv {
    fn default() -> Self {
        Self::new()
    }
}
