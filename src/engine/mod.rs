//! Event-driven DSMC of the homogeneous Boltzmann equation (PHYSICS.md §3).
//!
//! Candidate events arrive at total rate Λ = (N/2)·nσ^(d−1)·β_d·g_max, each a
//! uniformly chosen pair; σ̂ is drawn from the density ∝ (ĝ·σ̂)⁺ and the candidate is
//! accepted with probability |g|/g_max (variant (a): the highest acceptance that is
//! exact). There is no time step: waiting times are exponential. In free cooling,
//! where it pays, candidates come instead from speed tiers with tighter exact bounds
//! per kind of pair ([`tiers`]).
//!
//! The engine is generic over the rule, the forcing, the dimension and the collision
//! kernel (`collision::kernel`: hard spheres by default, or the inelastic Maxwell
//! model, whose candidates are all collisions at a constant rate), and each
//! combination is compiled into its own loop; it stores only what they use
//! (see [`Particles`]). It knows nothing of observables: those read it through
//! [`Engine::snapshot`].

pub mod checkpoint;
pub mod restitution_log;
pub mod tiers;

pub use checkpoint::Checkpoint;
pub use restitution_log::RestitutionLog;
pub use tiers::Tiers;

pub use crate::particles::{huge_page_vec, Particles};
use crate::collision::kernel::{Hard, Kernel};
use crate::collision::{CollisionRule, Context};
use crate::forcing::Forcing;
use crate::geometry::{dot, Dim, Geometry, ImpactSampler};
use crate::rng::{self, Stream};
use serde::{Deserialize, Serialize};

/// Safety factor of the running majorant: after a refresh or an exceedance the
/// bound is set to this multiple of the largest relative speed it must cover.
pub const MAJORANT_SAFETY: f64 = 1.1;

/// Scale-free runs store velocities divided by `scale` and renormalise them to unit
/// stored temperature when it leaves [1/band, band]; this is the default band.
pub const RESCALE_BAND: f64 = 4.0;

/// A driven gas has its own scale (stored T ≈ 1 in reduced units) and is renormalised
/// only when its stored temperature leaves [1/band, band] with this band: a gas that
/// heats or cools without bound (no steady state), never a steady one.
pub const DRIVEN_RESCALE_BAND: f64 = 1e16;

/// Stored |v|² beyond which `run_collisions` returns early for renormalisation (far
/// above any steady state in reduced units, far below overflow).
pub const RENORMALISE_SPEED2: f64 = 1e100;

/// Stored temperature below which a scale-free gas counts as frozen (see `maintain`).
pub const FROZEN_TEMPERATURE: f64 = 1e-20;

/// How many candidates ahead pairs are drawn (and their memory prefetched).
pub const LOOKAHEAD: usize = 8;

/// Running totals of a replica. Energies are physical (unscaled), per whole system.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Counters {
    /// Candidate events drawn.
    pub candidates: u64,
    /// Accepted collisions.
    pub collisions: u64,
    /// Candidates whose |g| exceeded the running majorant, or under speed tiers the
    /// bound of their kind (each a small bias; tiers exceed only by rounding).
    pub majorant_exceedances: u64,
    /// Largest |g|/bound seen in an exceedance (0 if none).
    pub worst_exceedance: f64,
    /// Renormalisations of stored velocities (scale-free runs).
    pub rescalings: u64,
    /// Total kinetic energy lost in collisions, in physical units.
    pub dissipated: f64,
    /// Collisions in which the Coulomb bound set the tangential coefficient (Walton).
    #[serde(default)]
    pub sliding: u64,
    /// Total kinetic energy injected by the forcing's kicks, physical units, for
    /// forcings with `COUNTS_INJECTION` (0 otherwise).
    #[serde(default)]
    pub injected: f64,
}

/// Physical parameters of a run that the engine needs beyond rule and forcing.
#[derive(Clone, Copy, Debug)]
pub struct EngineConfig {
    pub particles: usize,
    /// nσ^(d−1): sets the time unit.
    pub density: f64,
    /// Temperature T = ⟨|v|²⟩/d of the initial Maxwellian.
    pub initial_temperature: f64,
    /// Renormalisation band of scale-free runs (> 1; `RESCALE_BAND` by default).
    pub rescale_band: f64,
    /// Variance of each reduced spin component w = aω of the initial Maxwellian,
    /// T_rot/q (rules with spins only; ignored otherwise).
    pub initial_spin_variance: f64,
}

/// One replica: its particles, its own random stream and its clocks.
#[derive(Clone, Debug)]
pub struct Engine<R, F, const D: usize, K = Hard>
where
    Dim<D>: Geometry,
{
    rule: R,
    /// The collision kernel (hard spheres unless said).
    kernel: K,
    /// The forcing as the scene gives it.
    physical_forcing: F,
    /// The same forcing in the units of the stored velocities (`F::at_scale`).
    forcing: F,
    particles: Particles<D>,
    rng: Stream,
    density: f64,
    rescale_band: f64,
    /// Physical time.
    time: f64,
    /// Physical time of the last sweep (swept forcings only; 0 otherwise).
    last_sweep: f64,
    /// ln(physical velocity / stored velocity): 0 unless F::SCALE_FREE. Kept as a
    /// logarithm so that a gas cooled by hundreds of decades stays representable.
    log_scale: f64,
    /// Running majorant of the stored relative speed |g|.
    g_max: f64,
    /// The pairs of the next `LOOKAHEAD` candidates, drawn ahead so that their memory
    /// is fetched while earlier candidates are processed (a ring starting at
    /// `counters.candidates % LOOKAHEAD`).
    pending: [(u32, u32); LOOKAHEAD],
    counters: Counters,
    /// Σ|v|² of the stored velocities, kept up to date after every collision and
    /// noise kick for rules with `NEEDS_MEAN_SQUARE` (0 otherwise).
    sum_v2: f64,
    /// The restitution coefficients applied, for rules with `LOGS_RESTITUTION`.
    restitution: Option<RestitutionLog>,
    /// The speed tiers of a gas whose velocities change only in collisions
    /// ([`is_tiered`]) where they pay; rebuilt with the majorant.
    tiers: Option<Tiers>,
    /// False after [`Engine::with_single_bound`] (a verification knob, not saved).
    tiers_allowed: bool,
}

/// What observables may read of an engine: velocities brought up to the present,
/// and its clocks and counters.
pub struct Snapshot<'a, const D: usize> {
    /// Stored velocities; physical velocity = exp(`log_scale`) × stored.
    pub velocity: &'a [[f64; D]],
    /// Stored reduced spin components, particle-major (empty without spins); scaled
    /// as the velocities.
    pub spin: &'a [f64],
    pub log_scale: f64,
    pub time: f64,
    pub counters: Counters,
    /// Cumulative log of the restitution coefficients applied (random rules only).
    pub restitution: Option<&'a RestitutionLog>,
}

impl<R, F, const D: usize> Engine<R, F, D>
where
    R: CollisionRule<D>,
    F: Forcing,
    Dim<D>: Geometry + ImpactSampler<D>,
{
    /// A hard-sphere replica started from a Maxwellian drawn from `rng`, shifted to
    /// zero total momentum and scaled to exactly `initial_temperature`.
    pub fn new(rule: R, forcing: F, config: EngineConfig, rng: Stream) -> Self {
        Engine::with_kernel(rule, Hard, forcing, config, rng)
    }

    /// Rebuilds the hard-sphere replica a checkpoint was taken of; `None` if the
    /// checkpoint's dimension or storage does not match this rule and forcing.
    pub fn resume(rule: R, forcing: F, c: &Checkpoint) -> Option<Self> {
        Engine::resume_with_kernel(rule, Hard, forcing, c)
    }
}

impl<R, F, const D: usize, K> Engine<R, F, D, K>
where
    R: CollisionRule<D>,
    F: Forcing,
    K: Kernel<D>,
    Dim<D>: Geometry + ImpactSampler<D>,
{
    /// As [`Engine::new`], with the collision kernel `kernel`.
    pub fn with_kernel(rule: R, kernel: K, forcing: F, config: EngineConfig, mut rng: Stream) -> Self {
        assert!(config.particles >= 2 && config.particles <= u32::MAX as usize);
        let sd = config.initial_temperature.sqrt();
        let mut velocity: Vec<[f64; D]> = huge_page_vec((0..config.particles).map(|_| {
            let mut v = [0.0; D];
            for x in v.iter_mut() {
                *x = sd * rng::normal(&mut rng);
            }
            v
        }));
        // Exactly zero momentum and exactly the initial temperature: a free-cooling
        // run then starts from T0 itself, not from a sample estimate of it (which is
        // off by ~√(2/(Nd)), more than Haff's-law checks can allow).
        let mean = mean_velocity(&velocity);
        for v in velocity.iter_mut() {
            for k in 0..D {
                v[k] -= mean[k];
            }
        }
        let factor = (config.initial_temperature / stored_temperature(&velocity)).sqrt();
        for v in velocity.iter_mut() {
            for x in v.iter_mut() {
                *x *= factor;
            }
        }
        let mut particles = Particles::new(velocity, R::HAS_SPIN, is_lazy(&forcing));
        if R::HAS_SPIN {
            initial_spins::<D>(&mut particles.spin, config.initial_spin_variance, &mut rng::auxiliary_stream(&rng));
        }
        let mut pending = [(0, 0); LOOKAHEAD];
        for p in pending.iter_mut() {
            let (i, j) = rng::distinct_pair(&mut rng, config.particles as u32);
            *p = (i as u32, j as u32);
        }
        let mut engine = Engine {
            rule,
            kernel,
            forcing: forcing.clone(),
            physical_forcing: forcing,
            particles,
            rng,
            density: config.density,
            rescale_band: config.rescale_band,
            time: 0.0,
            last_sweep: 0.0,
            log_scale: 0.0,
            g_max: 0.0,
            pending,
            counters: Counters::default(),
            sum_v2: 0.0,
            restitution: R::LOGS_RESTITUTION.then(|| RestitutionLog::new(R::NEEDS_MEAN_SQUARE)),
            tiers: None,
            tiers_allowed: true,
        };
        engine.refresh_sums();
        engine
    }

    /// This engine with the single bound 2·max|v| from now on, never speed tiers:
    /// for checking that the tiers sample the same process (tests/tiers.rs).
    pub fn with_single_bound(mut self) -> Self {
        self.tiers_allowed = false;
        self.tiers = None;
        self
    }

    /// Whether the candidates are drawn from speed tiers at present.
    pub fn uses_tiers(&self) -> bool {
        self.tiers.is_some()
    }

    pub fn rule(&self) -> &R {
        &self.rule
    }

    /// T = ⟨|v − V|²⟩/d in physical units, of the stored (possibly stale, for lazy
    /// forcings) velocities: for watching a run, not for measuring.
    pub fn temperature(&self) -> f64 {
        stored_temperature(&self.particles.velocity) * libm::exp(2.0 * self.log_scale)
    }

    pub fn counters(&self) -> Counters {
        self.counters
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn particle_count(&self) -> usize {
        self.particles.len()
    }

    /// Whether every stored velocity and its square are finite (a gas can heat beyond
    /// f64 within one chunk, faster than renormalisation follows).
    pub fn is_finite(&self) -> bool {
        self.particles.velocity.iter().all(|v| dot(v, v).is_finite())
    }

    pub fn bytes_per_particle(&self) -> usize {
        self.particles.bytes_per_particle() + self.tiers.as_ref().map_or(0, Tiers::bytes_per_particle)
    }

    /// Runs until `target` accepted collisions in total, or returns `Err(Frozen)` if
    /// no pair can collide any more (all relative velocities zero: rods at α = 0).
    /// No allocation. For forcings
    /// that are neither lazy nor swept the random stream consumed depends on where
    /// calls end (each end draws the elapsed time), so bit-reproducibility holds for
    /// a fixed schedule of calls, as the replica driver and checkpoints use.
    pub fn run_collisions(&mut self, target: u64) -> Result<(), Frozen> {
        if self.g_max <= f64::MIN_POSITIVE {
            return Err(Frozen);
        }
        let n = self.particles.len();
        let scale = libm::exp(self.log_scale);
        let rate_per_gmax = 0.5 * n as f64 * self.density * <Dim<D> as Geometry>::BETA * scale;
        // The Maxwell kernel's candidates are all collisions, at the constant rate Nν0/2.
        let maxwell_wait = 2.0 / (n as f64 * self.kernel.frequency());
        let wait = |bound: f64, tier_rates: Option<tiers::TierRates>| {
            if K::MAXWELL {
                maxwell_wait
            } else {
                1.0 / (rate_per_gmax * tier_rates.map_or(bound, |r| r.effective))
            }
        };
        let Engine { rule, forcing, particles, rng, time, last_sweep, g_max, pending, counters, sum_v2, restitution, tiers, .. } = self;
        let lazy = is_lazy(forcing);
        // Speed tiers (free cooling): the candidate rate and the acceptance scales
        // follow from them and from the bound m = g_max/2 (`Tiers::rates`).
        let mut tier_rates = tiers.as_ref().map(|t| t.rates(0.5 * *g_max, n));
        // A swept forcing: the next sweep is due at `next_sweep` (never otherwise).
        let sweep_interval = if F::SWEPT { forcing.sweep_interval() } else { None };
        let mut next_sweep = sweep_interval.map_or(f64::INFINITY, |h| *last_sweep + h);
        let inv_n = 1.0 / n as f64;
        let mut t = *time;
        let mut bound = *g_max;
        let mut bound2 = bound * bound;
        let mut mean_wait = wait(bound, tier_rates);
        let mut candidates = counters.candidates;
        let mut collisions = counters.collisions;
        // Continued in one chain across calls, so that chunking changes no bit.
        let mut dissipated = counters.dissipated;
        let scale2 = scale * scale;
        // Without a lazy forcing no particle needs the time of a candidate: the time
        // of a run of k candidates at one rate is drawn at once as Gamma(k)/Λ (the sum
        // of k exponential waits), when the rate changes and at the end of the call.
        let mut untimed = 0u64;
        // A gas whose relative velocities have all vanished within this call would
        // reject forever: after this many rejections in a row, stop and let
        // `maintain` refresh the majorant (to zero if the gas has frozen).
        let mut rejections = 0u64;
        let stall = 1u64 << 24;
        while collisions < target {
            if rejections >= stall {
                break;
            }
            if F::SWEPT {
                if let Some(h) = sweep_interval {
                    t += rng::exponential(rng) * mean_wait;
                    if t >= next_sweep {
                        // No candidate before the sweep: the forcing's step, then a
                        // new wait from the sweep at the new rate (exact: the
                        // waits are memoryless).
                        t = next_sweep;
                        next_sweep = t + h;
                        let sweep = apply_sweep::<R, F, D>(forcing, &mut particles.velocity, h, rng, sum_v2, counters, scale2);
                        if 4.0 * sweep.fastest > bound2 {
                            bound = 2.0 * sweep.fastest.sqrt();
                            bound2 = bound * bound;
                            mean_wait = wait(bound, None);
                            if sweep.fastest > RENORMALISE_SPEED2 {
                                break;
                            }
                        }
                        continue;
                    }
                }
            }
            let slot = &mut pending[candidates as usize % LOOKAHEAD];
            let (mut i, mut j) = (slot.0 as usize, slot.1 as usize);
            let (a, b) = rng::distinct_pair(rng, n as u32);
            *slot = (a as u32, b as u32);
            prefetch(&particles.velocity[a]);
            prefetch(&particles.velocity[b]);
            candidates += 1;
            if R::HAS_SPIN {
                prefetch(&particles.spin[a]);
                prefetch(&particles.spin[b]);
            }
            if F::LAZY && lazy {
                prefetch(&particles.clock[a]);
                prefetch(&particles.clock[b]);
                t += rng::exponential(rng) * mean_wait;
                let before = if R::NEEDS_MEAN_SQUARE || F::COUNTS_INJECTION { pair_square(particles, i, j) } else { 0.0 };
                let (dt_i, dt_j) = (t - particles.clock[i], t - particles.clock[j]);
                forcing.advance(&mut particles.velocity[i], dt_i, rng);
                if R::HAS_SPIN {
                    forcing.advance_spin(<Dim<D> as Geometry>::spin_components_mut(&mut particles.spin[i]), dt_i, rng);
                }
                forcing.advance(&mut particles.velocity[j], dt_j, rng);
                if R::HAS_SPIN {
                    forcing.advance_spin(<Dim<D> as Geometry>::spin_components_mut(&mut particles.spin[j]), dt_j, rng);
                }
                particles.clock[i] = t;
                particles.clock[j] = t;
                if R::NEEDS_MEAN_SQUARE || F::COUNTS_INJECTION {
                    let gain = pair_square(particles, i, j) - before;
                    if R::NEEDS_MEAN_SQUARE {
                        *sum_v2 += gain;
                    }
                    if F::COUNTS_INJECTION {
                        counters.injected += 0.5 * gain * scale2;
                    }
                }
            } else if !F::SWEPT || sweep_interval.is_none() {
                untimed += 1;
            }
            // The acceptance threshold on |g| (a uniform times the candidate's
            // bound), the bound's square, and which particles were fast.
            let (threshold, candidate_bound2, fast_before) = match (tiers.as_ref(), tier_rates.as_ref()) {
                // Maxwell: no acceptance test, no bound to exceed.
                _ if K::MAXWELL => (f64::NEG_INFINITY, f64::INFINITY, (false, false)),
                (Some(tiers), Some(r)) if is_tiered::<F, K, D>() => {
                    let w = rng::uniform32(rng);
                    if w < r.p_fast {
                        // Kind B: a fast particle and a uniform partner (the pending
                        // pair's other member if its first is that particle).
                        let s = rng::index(rng, tiers.slots) as usize;
                        if s >= tiers.fast.len() {
                            rejections += 1;
                            continue;
                        }
                        let f = tiers.fast[s] as usize;
                        j = if i == f { j } else { i };
                        i = f;
                        let partner_fast = dot(&particles.velocity[j], &particles.velocity[j]) > tiers.threshold2;
                        let double = if partner_fast { 2.0 } else { 1.0 };
                        (w * r.scale_fast * double, r.bound2_fast * double * double, (true, partner_fast))
                    } else {
                        // Kind A: a uniform pair, rejected (by an infinite threshold,
                        // one branch for both tests) unless both are slow.
                        let u2 = tiers.threshold2;
                        let any_fast = (dot(&particles.velocity[i], &particles.velocity[i]) > u2) | (dot(&particles.velocity[j], &particles.velocity[j]) > u2);
                        let threshold = if any_fast { f64::INFINITY } else { (w - r.p_fast) * r.scale_slow };
                        (threshold, r.bound2_slow, (false, false))
                    }
                }
                _ => (rng::uniform32(rng) * bound, bound2, (false, false)),
            };
            let (vi, vj) = (&particles.velocity[i], &particles.velocity[j]);
            let mut g = [0.0; D];
            for k in 0..D {
                g[k] = vi[k] - vj[k];
            }
            let g2 = dot(&g, &g);
            if !K::MAXWELL && threshold * threshold >= g2 {
                rejections += 1;
                continue;
            }
            rejections = 0;
            let g_norm = g2.sqrt();
            if g2 > candidate_bound2 {
                counters.majorant_exceedances += 1;
                let over = if tier_rates.is_none() { g_norm / bound } else { (g2 / candidate_bound2).sqrt() };
                counters.worst_exceedance = counters.worst_exceedance.max(over);
                // Under tiers an exceedance is rounding at most (their bounds are
                // exact); the single bound is raised.
                if tier_rates.is_none() {
                    if untimed > 0 {
                        t += rng::gamma(rng, untimed as f64) * mean_wait;
                        untimed = 0;
                    }
                    bound = MAJORANT_SAFETY * g_norm;
                    bound2 = bound * bound;
                    mean_wait = wait(bound, None);
                }
            }
            let (sigma, g_normal) = K::impact(rng, &g, g_norm);
            let context = Context { mean_square: if R::NEEDS_MEAN_SQUARE { *sum_v2 * inv_n } else { f64::NAN }, scale };
            let outcome = rule.collide(particles, i, j, &sigma, g_normal, &context, rng);
            if R::NEEDS_MEAN_SQUARE {
                *sum_v2 += 2.0 * outcome.delta_energy;
            }
            if let Some(log) = restitution.as_mut() {
                log.record(outcome.restitution, outcome.reduced_speed);
            }
            dissipated -= outcome.delta_energy * scale2;
            if R::HAS_SPIN {
                counters.sliding += outcome.sliding as u64;
            }
            collisions += 1;
            // A collision can speed a particle up (always slightly; a lot for α > 1):
            // keep 2·max|v| a bound (the centre of mass is at rest since `maintain`
            // and collisions conserve it), so that the fastest pairs, which make the
            // tails, are never under-sampled.
            let (speed2_i, speed2_j) = (dot(&particles.velocity[i], &particles.velocity[i]), dot(&particles.velocity[j], &particles.velocity[j]));
            let fastest = speed2_i.max(speed2_j);
            let mut rates_changed = false;
            if let Some(tiers) = tiers.as_mut().filter(|_| is_tiered::<F, K, D>()) {
                if (speed2_i > tiers.threshold2) != fast_before.0 {
                    rates_changed |= tiers.update(i, speed2_i);
                }
                if (speed2_j > tiers.threshold2) != fast_before.1 {
                    rates_changed |= tiers.update(j, speed2_j);
                }
            }
            let raise = 4.0 * fastest > bound2;
            if raise || rates_changed {
                if raise {
                    bound = 2.0 * fastest.sqrt();
                    bound2 = bound * bound;
                }
                if untimed > 0 {
                    t += rng::gamma(rng, untimed as f64) * mean_wait;
                    untimed = 0;
                }
                tier_rates = tiers.as_ref().map(|t| t.rates(0.5 * bound, n));
                mean_wait = wait(bound, tier_rates);
                if fastest > RENORMALISE_SPEED2 {
                    // A gas heating without bound: return early so that `maintain`
                    // renormalises before anything overflows (where it stops is a
                    // function of the state, so a resumed run stops at the same place).
                    break;
                }
            }
        }
        if untimed > 0 {
            t += rng::gamma(rng, untimed as f64) * mean_wait;
        }
        *time = t;
        if let Some(h) = sweep_interval {
            *last_sweep = next_sweep - h;
        }
        *g_max = bound;
        counters.candidates = candidates;
        counters.collisions = collisions;
        counters.dissipated = dissipated;
        Ok(())
    }

    /// Brings every particle of a lazily forced run up to the present time.
    pub fn synchronise(&mut self) {
        if F::SWEPT && self.forcing.sweep_interval().is_some() {
            // The elapsed part of the sweep interval, as a shorter step; the next
            // sweep is due one interval from now.
            let dt = self.time - self.last_sweep;
            if dt > 0.0 {
                let scale2 = libm::exp(2.0 * self.log_scale);
                let sweep = apply_sweep::<R, F, D>(&self.forcing, &mut self.particles.velocity, dt, &mut self.rng, &mut self.sum_v2, &mut self.counters, scale2);
                self.g_max = self.g_max.max(2.0 * sweep.fastest.sqrt());
            }
            self.last_sweep = self.time;
            return;
        }
        if !is_lazy(&self.forcing) {
            return;
        }
        let t = self.time;
        let p = &mut self.particles;
        let scale2 = libm::exp(2.0 * self.log_scale);
        for k in 0..p.velocity.len() {
            let dt = t - p.clock[k];
            let before = if F::COUNTS_INJECTION { dot(&p.velocity[k], &p.velocity[k]) } else { 0.0 };
            self.forcing.advance(&mut p.velocity[k], dt, &mut self.rng);
            if F::COUNTS_INJECTION {
                self.counters.injected += 0.5 * (dot(&p.velocity[k], &p.velocity[k]) - before) * scale2;
            }
            if R::HAS_SPIN {
                self.forcing.advance_spin(<Dim<D> as Geometry>::spin_components_mut(&mut p.spin[k]), dt, &mut self.rng);
            }
            p.clock[k] = t;
        }
    }

    /// Between runs of collisions: move to the centre-of-mass frame (a Galilean
    /// shift, which changes no relative velocity and no observable, and keeps the
    /// rounding of stored velocities relative to their spread), renormalise a
    /// scale-free run whose stored temperature has left the band, and reset the
    /// majorant to 2 max|v − V| of the stored velocities (it lowers the bound as a
    /// free gas cools). Without lazy forcing (free cooling, sweeps) this bounds every
    /// pair's |g| at this instant and after (collisions and sweeps raise it as they
    /// speed particles up); with it the stored velocities are stale and no strict
    /// bound exists, so an exceedance is possible: each is counted and raises the
    /// bound.
    pub fn maintain(&mut self) {
        let mean = mean_velocity(&self.particles.velocity);
        // The shift and the mean of the shifted velocities in one pass, then the
        // temperature, Σ|v|² and the majorant in another (`spread_about`): three
        // passes over the velocities, which at N = 10⁷ each stream from memory
        // (free cooling adds the two of `Tiers::build`).
        let mut shifted_sum = [0.0; D];
        for v in self.particles.velocity.iter_mut() {
            for k in 0..D {
                v[k] -= mean[k];
                shifted_sum[k] += v[k];
            }
        }
        let n = self.particles.len() as f64;
        let centre = shifted_sum.map(|s| s / n);
        let sums = spread_about(&self.particles.velocity, &centre, R::NEEDS_MEAN_SQUARE);
        let t = sums.spread / (n * D as f64);
        if !t.is_finite() {
            // Overflowed (|v|² beyond f64): renormalising by an infinite factor would
            // zero the gas and report it frozen; left as it is, `is_finite` reports
            // the overflow.
            return;
        }
        if F::SCALE_FREE {
            // The stored temperature was in the band one chunk (one collision per
            // particle) ago and cooling removes at most a fraction of the energy per
            // collision: 10⁻²⁰ of it is left only if the velocities have collapsed onto
            // each other to rounding (rods at α = 0). The gas is frozen; rescaling
            // would only amplify rounding noise.
            if t < FROZEN_TEMPERATURE {
                self.g_max = 0.0;
                self.tiers = None;
                return;
            }
            if !(1.0 / self.rescale_band..=self.rescale_band).contains(&t) {
                self.rescale(t.sqrt());
                self.refresh_sums();
                return;
            }
        } else if t > 0.0 && !(1.0 / DRIVEN_RESCALE_BAND..=DRIVEN_RESCALE_BAND).contains(&t) {
            self.rescale(t.sqrt());
            self.refresh_sums();
            return;
        }
        self.set_sums(&sums);
    }

    /// Divides every stored velocity and spin by `factor` (the physical state is
    /// unchanged: the scale and the forcing absorb it).
    fn rescale(&mut self, factor: f64) {
        for v in self.particles.velocity.iter_mut() {
            for x in v.iter_mut() {
                *x /= factor;
            }
        }
        for w in self.particles.spin.iter_mut() {
            for x in <Dim<D> as Geometry>::spin_components_mut(w) {
                *x /= factor;
            }
        }
        self.log_scale += libm::log(factor);
        self.forcing = self.physical_forcing.at_scale(self.log_scale);
        self.counters.rescalings += 1;
    }

    /// Σ|v|² (it is updated incrementally between maintenances) and the majorant
    /// 2 max|v − V|, recomputed exactly.
    fn refresh_sums(&mut self) {
        let mean = mean_velocity(&self.particles.velocity);
        let sums = spread_about(&self.particles.velocity, &mean, R::NEEDS_MEAN_SQUARE);
        self.set_sums(&sums);
    }

    fn set_sums(&mut self, sums: &Spread) {
        if R::NEEDS_MEAN_SQUARE {
            self.sum_v2 = sums.sum_v2;
        }
        // A gas at rest (all speeds zero) still needs a positive rate.
        self.g_max = (2.0 * sums.max2.sqrt()).max(f64::MIN_POSITIVE);
        if is_tiered::<F, K, D>() && self.tiers_allowed {
            self.tiers = Tiers::build(&self.particles.velocity, 0.5 * self.g_max, self.tiers.take());
        }
    }

    /// Velocities up to the present (lazy forcings are synchronised first).
    pub fn snapshot(&mut self) -> Snapshot<'_, D> {
        self.synchronise();
        Snapshot {
            velocity: &self.particles.velocity,
            spin: <Dim<D> as Geometry>::flatten_spins(&self.particles.spin),
            log_scale: self.log_scale,
            time: self.time,
            counters: self.counters,
            restitution: self.restitution.as_ref(),
        }
    }
}

/// Spins drawn from a Maxwellian of variance `variance` per component, scaled so
/// that their mean square is exactly that (as the velocities are scaled to T0).
fn initial_spins<const D: usize>(spin: &mut [<Dim<D> as Geometry>::Spin], variance: f64, rng: &mut Stream)
where
    Dim<D>: Geometry,
{
    let sd = variance.sqrt();
    let mut sum = 0.0;
    let mut count = 0usize;
    for w in spin.iter_mut() {
        for x in <Dim<D> as Geometry>::spin_components_mut(w) {
            *x = sd * rng::normal(rng);
            sum += *x * *x;
            count += 1;
        }
    }
    if sum > 0.0 {
        let factor = (variance * count as f64 / sum).sqrt();
        for w in spin.iter_mut() {
            for x in <Dim<D> as Geometry>::spin_components_mut(w) {
                *x *= factor;
            }
        }
    }
}

/// One sweep of `dt` (the forcing's step for every particle), keeping Σ|v|² (rules
/// that use it) and the injected energy (`scale2` = (physical/stored)²) up to
/// date; the caller raises the majorant to 2·√`fastest`.
#[inline(always)]
fn apply_sweep<R, F, const D: usize>(
    forcing: &F,
    velocity: &mut [[f64; D]],
    dt: f64,
    rng: &mut Stream,
    sum_v2: &mut f64,
    counters: &mut Counters,
    scale2: f64,
) -> crate::forcing::Sweep
where
    R: CollisionRule<D>,
    F: Forcing,
    Dim<D>: Geometry,
{
    let sweep = forcing.sweep(velocity, dt, rng);
    if R::NEEDS_MEAN_SQUARE {
        *sum_v2 += sweep.gain;
    }
    counters.injected += 0.5 * sweep.gain * scale2;
    sweep
}

/// Whether the engine keeps speed tiers ([`tiers`]): only where velocities change in
/// collisions alone, so that a particle's stored speed is its speed, and candidates
/// are accepted by |g| (not under the Maxwell kernel, which accepts every one).
fn is_tiered<F: Forcing, K: Kernel<D>, const D: usize>() -> bool
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    !F::LAZY && !F::SWEPT && !K::MAXWELL
}

/// Whether this forcing is integrated lazily (particles carry update clocks).
fn is_lazy<F: Forcing>(forcing: &F) -> bool {
    F::LAZY && !(F::SWEPT && forcing.sweep_interval().is_some())
}

/// |v_i|² + |v_j|².
#[inline(always)]
fn pair_square<const D: usize>(particles: &Particles<D>, i: usize, j: usize) -> f64
where
    Dim<D>: Geometry,
{
    dot(&particles.velocity[i], &particles.velocity[i]) + dot(&particles.velocity[j], &particles.velocity[j])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Constant;
    use crate::forcing::FreeCooling;

    /// Two rods at α = 0 stick after one collision: the engine reports a frozen gas
    /// instead of rejecting candidates forever.
    #[test]
    fn frozen_gas_is_reported() {
        let config = EngineConfig { particles: 2, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
        let mut e = Engine::<_, _, 1>::new(Constant { alpha: 0.0 }, FreeCooling, config, rng::replica_stream(1, 0));
        assert_eq!(e.run_collisions(1), Ok(()));
        e.maintain();
        assert_eq!(e.run_collisions(2), Err(Frozen));
    }
}

/// A hint to fetch `x`'s cache line; it changes no result. Into L2 (`T1`), not L1:
/// at N = 10⁷ perf's samples pile up right after the prefetch instructions, and the
/// T1 hint ran about 9 % faster there (2D white noise) and within the noise at
/// N ≤ 10⁵ (benches/README.md, 2026-12-17, fourth session).
#[inline(always)]
pub fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: prefetching is a hint; it never faults, even for invalid addresses.
    unsafe {
        core::arch::x86_64::_mm_prefetch(x as *const T as *const i8, core::arch::x86_64::_MM_HINT_T1);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// The gas can no longer collide: every relative velocity is zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frozen;

/// Mean of a set of vectors, summed in index order.
pub fn mean_velocity<const D: usize>(velocity: &[[f64; D]]) -> [f64; D] {
    let mut m = [0.0; D];
    for v in velocity {
        for k in 0..D {
            m[k] += v[k];
        }
    }
    for x in m.iter_mut() {
        *x /= velocity.len() as f64;
    }
    m
}

/// ⟨|v − V|²⟩/d of stored velocities.
fn stored_temperature<const D: usize>(velocity: &[[f64; D]]) -> f64 {
    spread_about(velocity, &mean_velocity(velocity), false).spread / (velocity.len() * D) as f64
}

/// What one pass over the velocities gives: Σ|v − c|², Σ|v|² and max|v − c|².
struct Spread {
    spread: f64,
    /// Σ|v|² (0 unless asked for).
    sum_v2: f64,
    max2: f64,
}

/// The sums behind the temperature, the running Σ|v|² and the majorant, in one pass
/// and in a fixed order (Σ|v − c|² component by component in particle order), so
/// that a maintenance and a fresh start give the same bits. The maximum, which is
/// exact in any order, is kept in `MAX_LANES` running maxima (particle k in lane
/// k mod `MAX_LANES`): one chain of `f64::max` per particle was the slowest part of
/// `maintain` (its NaN handling makes each step several instructions long).
fn spread_about<const D: usize>(velocity: &[[f64; D]], centre: &[f64; D], with_sum_v2: bool) -> Spread {
    const MAX_LANES: usize = 4;
    let mut sums = Spread { spread: 0.0, sum_v2: 0.0, max2: 0.0 };
    let mut max2 = [0.0f64; MAX_LANES];
    let spread_one = |sums: &mut Spread, v: &[f64; D]| {
        let mut d2 = 0.0;
        for k in 0..D {
            let x = (v[k] - centre[k]) * (v[k] - centre[k]);
            d2 += x;
            sums.spread += x;
        }
        if with_sum_v2 {
            sums.sum_v2 += dot(v, v);
        }
        d2
    };
    let mut chunks = velocity.chunks_exact(MAX_LANES);
    for chunk in &mut chunks {
        for (lane, v) in max2.iter_mut().zip(chunk) {
            *lane = lane.max(spread_one(&mut sums, v));
        }
    }
    for (lane, v) in max2.iter_mut().zip(chunks.remainder()) {
        *lane = lane.max(spread_one(&mut sums, v));
    }
    sums.max2 = max2.into_iter().fold(0.0, f64::max);
    sums
}
