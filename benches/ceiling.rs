//! How fast the engine's candidates can be made without changing what they draw: its
//! two hot loops rewritten as bare loops with none of its generality, run beside
//! `Engine::run_collisions` and the shipped reference loop (../shared/speed-reference),
//! so that #13's 5× and 10× targets can be judged against a plain rewrite.
//!
//! - `bare, 2D white noise`: the lazy 2D candidate written as tightly as plainly
//!   possible (local slices; no rule, forcing, tier or counter code), drawing the same
//!   deviates from `granular::rng` in the same order (the pair eight candidates ahead
//!   and prefetched, the exponential wait, the four Gaussians of the two kicks, the
//!   32-bit acceptance uniform, the impact sine on acceptance), with the same bound and
//!   the same maintenance passes every N/2 collisions.
//! - `bare, 1D free cooling`: the same for the 1D free-cooling loop with its speed
//!   tiers (`engine::Tiers`, used as the engine uses them, and the single bound while
//!   they do not pay), its Gamma shares for untimed candidates, and its maintenance
//!   with renormalisation.
//! - `words alone`: the 2D candidate's deviates (the impact sine every sixth
//!   candidate), with no memory, no kicks and no test.
//! - the 2D white-noise engine and bare loop again at N = 10⁴ and 10⁷ (800 and 2
//!   timed chunks, as `benches/ratio.rs`), for the cost per collision at 10⁷ against
//!   10⁴ (#13's flat-cost target).
//!
//! Each bare loop starts from the engine's checkpoint after the preparation of
//! `benches/ratio.rs` and runs its timed chunks; the bench then asserts that it ends
//! in the engine's state bit for bit (velocities, clocks, pending pairs, bound,
//! candidates, the stream's word position, tiers), so both time the same arithmetic
//! on the same trajectory. (The `Minimal` loop of `benches/collisions.rs` is another
//! thing: the reference's algorithm, nine draws per candidate.)
//!
//! Run: `cargo bench --bench ceiling` (about 3 minutes): three rounds at N = 10⁵
//! (and 10⁴, 10⁷), α = 0.5, one thread, seeds 1–3, the engine or the bare loop first
//! in alternate rounds, the reference before and after each round. Printed: medians
//! and ranges of the ratios to the reference, of the times per candidate, and of the
//! ratios between loops within a round. It measures no result of the crate;
//! benches/README.md says what was concluded.

use granular::collision::Constant;
use granular::engine::{huge_page_vec, mean_velocity, prefetch, Checkpoint, Engine, EngineConfig, Tiers, LOOKAHEAD, RESCALE_BAND};
use granular::forcing::{FreeCooling, WhiteNoise};
use granular::geometry::{Dim, Geometry, ImpactSampler};
use granular::rng::{self, replica_stream, Stream};
use std::hint::black_box;
use std::time::Instant;

mod support;
use support::median_and_range;

const N: usize = 100_000;
const ALPHA: f64 = 0.5;
/// The white noise's D (the engine's unit strength).
const STRENGTH: f64 = 1.0;
const CHUNK: u64 = (N / 2) as u64;
/// Chunks of N/2 collisions before and in a measure, as `benches/ratio.rs` at N = 10⁵.
const PREPARATION_CHUNKS: u64 = 4;
const TIMED_CHUNKS: u64 = 80;

/// Σ|v − c|² and max|v − c|² in `engine::spread_about`'s order (the sum particle by
/// particle and component by component, the maximum in four lanes).
fn spread_and_max<const D: usize>(velocity: &[[f64; D]], centre: &[f64; D]) -> (f64, f64) {
    let mut spread = 0.0;
    let mut lanes = [0.0f64; 4];
    let mut one = |v: &[f64; D]| {
        let mut d2 = 0.0;
        for k in 0..D {
            let x = (v[k] - centre[k]) * (v[k] - centre[k]);
            d2 += x;
            spread += x;
        }
        d2
    };
    let mut chunks = velocity.chunks_exact(4);
    for chunk in &mut chunks {
        for (lane, v) in lanes.iter_mut().zip(chunk) {
            *lane = lane.max(one(v));
        }
    }
    for (lane, v) in lanes.iter_mut().zip(chunks.remainder()) {
        *lane = lane.max(one(v));
    }
    (spread, lanes.into_iter().fold(0.0, f64::max))
}

/// `Engine::maintain` on bare velocities: the shift to the centre of mass, the spread
/// and maximum about the shifted mean, and for a scale-free gas out of [1/4, 4] the
/// division by √T and the spread about the new mean (`refresh_sums`). Returns the
/// bound 2·max|v − V|.
fn maintain<const D: usize>(velocity: &mut [[f64; D]], scale_free: bool) -> f64 {
    let mean = mean_velocity(velocity);
    let mut shifted = [0.0; D];
    for v in velocity.iter_mut() {
        for k in 0..D {
            v[k] -= mean[k];
            shifted[k] += v[k];
        }
    }
    let n = velocity.len();
    let (mut spread, mut max2) = spread_and_max(velocity, &shifted.map(|s| s / n as f64));
    let t = spread / (n * D) as f64;
    if scale_free && !(1.0 / RESCALE_BAND..=RESCALE_BAND).contains(&t) {
        let factor = t.sqrt();
        for v in velocity.iter_mut() {
            for x in v.iter_mut() {
                *x /= factor;
            }
        }
        (spread, max2) = spread_and_max(velocity, &mean_velocity(velocity));
    }
    assert!(spread.is_finite());
    (2.0 * max2.sqrt()).max(f64::MIN_POSITIVE)
}

/// A checkpoint's velocities as vectors.
fn velocities<const D: usize>(c: &Checkpoint) -> Vec<[f64; D]> {
    huge_page_vec(c.velocity.chunks_exact(D).map(|v| std::array::from_fn(|k| v[k])))
}

/// The bare 2D white-noise loop's state, taken from an engine's checkpoint.
struct Bare {
    velocity: Vec<[f64; 2]>,
    clock: Vec<f64>,
    pending: [(u32, u32); LOOKAHEAD],
    time: f64,
    bound: f64,
    candidates: u64,
    rng: Stream,
}

/// A bit pattern of floats, for comparing states exactly.
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// A bare loop that replays the engine's trajectory from one of its checkpoints.
trait BareLoop {
    fn from(c: &Checkpoint) -> Self;
    /// `chunks` chunks of N/2 collisions, each followed by the maintenance.
    fn run(&mut self, chunks: u64);
    /// Whether this is the state of the engine's checkpoint `c`, bit for bit.
    fn same_as(&self, c: &Checkpoint) -> bool;
}

impl BareLoop for Bare {
    fn from(c: &Checkpoint) -> Self {
        Bare {
            velocity: velocities(c),
            clock: huge_page_vec(c.clock.iter().copied()),
            pending: c.pending.clone().try_into().unwrap(),
            time: c.time,
            bound: c.g_max,
            candidates: c.counters.candidates,
            rng: c.rng.clone(),
        }
    }

    fn same_as(&self, c: &Checkpoint) -> bool {
        bits(self.velocity.as_flattened()) == bits(&c.velocity)
            && bits(&self.clock) == bits(&c.clock)
            && self.pending.as_slice() == c.pending.as_slice()
            && self.time.to_bits() == c.time.to_bits()
            && self.bound.to_bits() == c.g_max.to_bits()
            && self.candidates == c.counters.candidates
            && self.rng.get_word_pos() == c.rng.get_word_pos()
    }

    fn run(&mut self, chunks: u64) {
        let n = self.velocity.len();
        let rate_per_gmax = 0.5 * n as f64 * <Dim<2> as Geometry>::BETA;
        for _ in 0..chunks {
            self.run_chunk((n / 2) as u64, rate_per_gmax);
            self.bound = maintain(&mut self.velocity, false);
        }
    }
}

impl Bare {
    fn run_chunk(&mut self, target: u64, rate_per_gmax: f64) {
        let (velocity, clock, pending, rng) = (&mut self.velocity[..], &mut self.clock[..], &mut self.pending, &mut self.rng);
        let n = velocity.len() as u32;
        let (mut t, mut bound, mut candidates) = (self.time, self.bound, self.candidates);
        let mut mean_wait = 1.0 / (rate_per_gmax * bound);
        let two_d = 2.0 * STRENGTH;
        let half = 0.5 * (1.0 + ALPHA);
        let mut collisions = 0;
        while collisions < target {
            let slot = &mut pending[candidates as usize % LOOKAHEAD];
            let (i, j) = (slot.0 as usize, slot.1 as usize);
            let (a, b) = rng::distinct_pair(rng, n);
            *slot = (a as u32, b as u32);
            prefetch(&velocity[a]);
            prefetch(&velocity[b]);
            prefetch(&clock[a]);
            prefetch(&clock[b]);
            candidates += 1;
            t += rng::exponential(rng) * mean_wait;
            let (si, sj) = ((two_d * (t - clock[i])).sqrt(), (two_d * (t - clock[j])).sqrt());
            let vi = [velocity[i][0] + si * rng::normal(rng), velocity[i][1] + si * rng::normal(rng)];
            let vj = [velocity[j][0] + sj * rng::normal(rng), velocity[j][1] + sj * rng::normal(rng)];
            velocity[i] = vi;
            velocity[j] = vj;
            clock[i] = t;
            clock[j] = t;
            let threshold = rng::uniform32(rng) * bound;
            let g = [vi[0] - vj[0], vi[1] - vj[1]];
            let g2 = g[0] * g[0] + g[1] * g[1];
            if threshold * threshold >= g2 {
                continue;
            }
            let g_norm = g2.sqrt();
            if g2 > bound * bound {
                bound = 1.1 * g_norm;
                mean_wait = 1.0 / (rate_per_gmax * bound);
            }
            let (sigma, g_normal) = Dim::<2>::impact(rng, &g, g_norm);
            let h = half * g_normal;
            velocity[i] = [vi[0] - h * sigma[0], vi[1] - h * sigma[1]];
            velocity[j] = [vj[0] + h * sigma[0], vj[1] + h * sigma[1]];
            collisions += 1;
            let fastest = (velocity[i][0] * velocity[i][0] + velocity[i][1] * velocity[i][1]).max(velocity[j][0] * velocity[j][0] + velocity[j][1] * velocity[j][1]);
            if 4.0 * fastest > bound * bound {
                bound = 2.0 * fastest.sqrt();
                mean_wait = 1.0 / (rate_per_gmax * bound);
            }
        }
        (self.time, self.bound, self.candidates) = (t, bound, candidates);
    }
}

/// The bare 1D free-cooling loop's state, taken from an engine's checkpoint: its
/// speed tiers (`engine::Tiers`, used as the engine uses them; the single bound while
/// they do not pay), its Gamma shares for untimed candidates, its maintenance with
/// renormalisation. Time is kept in stored units (the engine's is physical; the
/// draws are the same).
struct BareCooling {
    velocity: Vec<[f64; 1]>,
    pending: [(u32, u32); LOOKAHEAD],
    tiers: Option<Tiers>,
    bound: f64,
    time: f64,
    candidates: u64,
    rng: Stream,
}

impl BareLoop for BareCooling {
    fn from(c: &Checkpoint) -> Self {
        let velocity = velocities(c);
        let tiers = c.tiers.clone().map(|t| t.restore(&velocity, 0.5 * c.g_max).expect("the engine's tiers"));
        BareCooling { velocity, pending: c.pending.clone().try_into().unwrap(), tiers, bound: c.g_max, time: 0.0, candidates: c.counters.candidates, rng: c.rng.clone() }
    }

    /// (But for the time, which the engine keeps in physical units.)
    fn same_as(&self, c: &Checkpoint) -> bool {
        bits(self.velocity.as_flattened()) == bits(&c.velocity)
            && self.pending.as_slice() == c.pending.as_slice()
            && self.bound.to_bits() == c.g_max.to_bits()
            && self.candidates == c.counters.candidates
            && self.rng.get_word_pos() == c.rng.get_word_pos()
            && self.tiers.as_ref().map(Tiers::saved) == c.tiers
    }

    fn run(&mut self, chunks: u64) {
        for _ in 0..chunks {
            self.run_chunk(CHUNK);
            self.bound = maintain(&mut self.velocity, true);
            self.tiers = Tiers::build(&self.velocity, 0.5 * self.bound, self.tiers.take());
        }
    }
}

impl BareCooling {

    fn run_chunk(&mut self, target: u64) {
        let rate_per_gmax = 0.5 * N as f64 * <Dim<1> as Geometry>::BETA;
        let (velocity, pending, rng, tiers) = (&mut self.velocity[..], &mut self.pending, &mut self.rng, &mut self.tiers);
        let (mut t, mut bound, mut candidates) = (self.time, self.bound, self.candidates);
        let mut rates = tiers.as_ref().map(|tiers| tiers.rates(0.5 * bound, N));
        let mut mean_wait = 1.0 / (rate_per_gmax * rates.map_or(bound, |r| r.effective));
        let half = 0.5 * (1.0 + ALPHA);
        let (mut collisions, mut untimed) = (0, 0u64);
        while collisions < target {
            let slot = &mut pending[candidates as usize % LOOKAHEAD];
            let (mut i, mut j) = (slot.0 as usize, slot.1 as usize);
            let (a, b) = rng::distinct_pair(rng, N as u32);
            *slot = (a as u32, b as u32);
            prefetch(&velocity[a]);
            prefetch(&velocity[b]);
            candidates += 1;
            untimed += 1;
            let (threshold, fast_before) = match (tiers.as_ref(), rates.as_ref()) {
                (Some(tiers), Some(rates)) => {
                    let u2 = tiers.threshold2;
                    let w = rng::uniform32(rng);
                    if w < rates.p_fast {
                        let s = rng::index(rng, tiers.slots) as usize;
                        if s >= tiers.fast.len() {
                            continue;
                        }
                        let f = tiers.fast[s] as usize;
                        j = if i == f { j } else { i };
                        i = f;
                        let partner_fast = velocity[j][0] * velocity[j][0] > u2;
                        let double = if partner_fast { 2.0 } else { 1.0 };
                        (w * rates.scale_fast * double, (true, partner_fast))
                    } else {
                        let any_fast = (velocity[i][0] * velocity[i][0] > u2) | (velocity[j][0] * velocity[j][0] > u2);
                        (if any_fast { f64::INFINITY } else { (w - rates.p_fast) * rates.scale_slow }, (false, false))
                    }
                }
                _ => (rng::uniform32(rng) * bound, (false, false)),
            };
            let g = velocity[i][0] - velocity[j][0];
            if threshold * threshold >= g * g {
                continue;
            }
            if rates.is_none() && g * g > bound * bound {
                // Rounding only (the single bound covers every stored pair): raised
                // as the engine does.
                t += rng::gamma(rng, untimed as f64) * mean_wait;
                untimed = 0;
                bound = 1.1 * g.abs();
                mean_wait = 1.0 / (rate_per_gmax * bound);
            }
            let impulse = half * g;
            velocity[i][0] -= impulse;
            velocity[j][0] += impulse;
            collisions += 1;
            let (speed2_i, speed2_j) = (velocity[i][0] * velocity[i][0], velocity[j][0] * velocity[j][0]);
            let mut rates_changed = false;
            if let Some(tiers) = tiers.as_mut() {
                if (speed2_i > tiers.threshold2) != fast_before.0 {
                    rates_changed |= tiers.update(i, speed2_i);
                }
                if (speed2_j > tiers.threshold2) != fast_before.1 {
                    rates_changed |= tiers.update(j, speed2_j);
                }
            }
            let fastest = speed2_i.max(speed2_j);
            let raise = 4.0 * fastest > bound * bound;
            if raise || rates_changed {
                if raise {
                    bound = 2.0 * fastest.sqrt();
                }
                if untimed > 0 {
                    t += rng::gamma(rng, untimed as f64) * mean_wait;
                    untimed = 0;
                }
                rates = tiers.as_ref().map(|tiers| tiers.rates(0.5 * bound, N));
                mean_wait = 1.0 / (rate_per_gmax * rates.map_or(bound, |r| r.effective));
            }
        }
        if untimed > 0 {
            t += rng::gamma(rng, untimed as f64) * mean_wait;
        }
        (self.time, self.bound, self.candidates) = (t, bound, candidates);
    }
}

/// Seconds per candidate of the random part of a lazy 2D candidate alone: pair,
/// wait, four Gaussians, acceptance uniform, and the impact sine every sixth
/// candidate (one per collision at about six candidates per collision).
fn words(candidates: u64, seed: u64) -> f64 {
    let mut rng = replica_stream(seed, 0);
    let mut sum = 0.0;
    let mut pairs = 0usize;
    let start = Instant::now();
    for k in 0..candidates {
        let (a, b) = rng::distinct_pair(&mut rng, N as u32);
        pairs ^= a ^ b;
        sum += rng::exponential(&mut rng) + rng::normal(&mut rng) + rng::normal(&mut rng) + rng::normal(&mut rng) + rng::normal(&mut rng) + rng::uniform32(&mut rng);
        if k % 6 == 0 {
            sum += rng::symmetric32(&mut rng);
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    black_box((sum, pairs));
    elapsed / candidates as f64
}

/// `chunks` chunks of N/2 collisions and a maintenance each, as `benches/ratio.rs`.
fn run_engine<F: granular::forcing::Forcing, const D: usize>(e: &mut Engine<Constant, F, D>, chunks: u64)
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    let chunk = (e.particle_count() / 2) as u64;
    for _ in 0..chunks {
        let target = e.counters().collisions + chunk;
        e.run_collisions(target).unwrap();
        e.maintain();
    }
}

/// A measure of one loop: collisions per second, nanoseconds per candidate and
/// candidates per collision.
#[derive(Clone, Copy)]
struct Measure {
    rate: f64,
    ns: f64,
    per_collision: f64,
}

fn measure(candidates: u64, collisions: u64, elapsed: f64) -> Measure {
    let collisions = collisions as f64;
    Measure { rate: collisions / elapsed, ns: 1e9 * elapsed / candidates as f64, per_collision: candidates as f64 / collisions }
}

/// Seconds `f` takes.
fn timed(f: impl FnOnce()) -> f64 {
    let start = Instant::now();
    f();
    start.elapsed().as_secs_f64()
}

/// Seconds taken by `engine` and by `bare`, run in the order `bare_first` says.
fn timed_pair(bare_first: bool, engine: impl FnOnce(), bare: impl FnOnce()) -> (f64, f64) {
    if bare_first {
        let b = timed(bare);
        (timed(engine), b)
    } else {
        let e = timed(engine);
        (e, timed(bare))
    }
}

/// The engine, prepared as `benches/ratio.rs` prepares it (four chunks), then `chunks`
/// timed chunks of it and of the bare loop `B` started from its checkpoint, in the
/// order `bare_first` says; the bare loop must end in the engine's state, bit for bit.
fn replay<F, B, const D: usize>(mut e: Engine<Constant, F, D>, chunks: u64, bare_first: bool) -> (Measure, Measure)
where
    F: granular::forcing::Forcing,
    B: BareLoop,
    Dim<D>: Geometry + ImpactSampler<D>,
{
    run_engine(&mut e, PREPARATION_CHUNKS);
    let start_state = e.checkpoint();
    let mut bare = B::from(&start_state);
    let (engine_seconds, bare_seconds) = timed_pair(bare_first, || run_engine(&mut e, chunks), || bare.run(chunks));
    let end_state = e.checkpoint();
    assert!(bare.same_as(&end_state), "the bare {D}D loop left the engine's trajectory at N = {}", e.particle_count());
    let candidates = end_state.counters.candidates - start_state.counters.candidates;
    let collisions = end_state.counters.collisions - start_state.counters.collisions;
    (measure(candidates, collisions, engine_seconds), measure(candidates, collisions, bare_seconds))
}

/// 2D white noise at N = `n` from T_st.
fn white_noise(t_st: f64, seed: u64, bare_first: bool, n: usize, chunks: u64) -> (Measure, Measure) {
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: t_st, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let e = Engine::<_, _, 2>::new(Constant { alpha: ALPHA }, WhiteNoise::translational(STRENGTH), config, replica_stream(seed, 0));
    replay::<_, Bare, 2>(e, chunks, bare_first)
}

/// 1D free cooling at N = 10⁵ from T = 1.
fn cooling(seed: u64, bare_first: bool) -> (Measure, Measure) {
    let config = EngineConfig { particles: N, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let e = Engine::<_, _, 1>::new(Constant { alpha: ALPHA }, FreeCooling, config, replica_stream(seed, 0));
    replay::<_, BareCooling, 1>(e, TIMED_CHUNKS, bare_first)
}

/// One round's measures.
struct Round {
    engine: Measure,
    bare: Measure,
    /// Seconds per candidate of the words alone.
    words: f64,
    engine_cooling: Measure,
    bare_cooling: Measure,
    /// The 2D white-noise loops at N = 10⁴ and 10⁷ (engine, bare).
    small: (Measure, Measure),
    large: (Measure, Measure),
}

fn round(t_st: f64, round: usize) -> Round {
    let seed = 1 + round as u64;
    // Which of the engine and the bare loop goes first alternates by round.
    let bare_first = round % 2 == 1;
    let (engine, bare) = white_noise(t_st, seed, bare_first, N, TIMED_CHUNKS);
    let show = |name: &str, m: &Measure| println!("  {name} (seed {seed}): {:.3}·10⁶/s, {:.2} candidates per collision, {:.1} ns each", m.rate / 1e6, m.per_collision, m.ns);
    show("engine, 2D white noise", &engine);
    show("bare, 2D white noise, the same trajectory", &bare);
    let words = words(6 * TIMED_CHUNKS * CHUNK, seed);
    println!("  words alone: {:.1} ns per candidate", 1e9 * words);
    let (engine_cooling, bare_cooling) = cooling(seed, !bare_first);
    show("engine, 1D free cooling", &engine_cooling);
    show("bare, 1D free cooling, the same trajectory", &bare_cooling);
    // The flat-cost measure of `benches/ratio.rs`: 800 chunks at N = 10⁴, 2 at 10⁷.
    let small = white_noise(t_st, seed, bare_first, 10_000, 800);
    show("engine, 2D white noise, N = 10⁴", &small.0);
    show("bare, 2D white noise, N = 10⁴", &small.1);
    let large = white_noise(t_st, seed, !bare_first, 10_000_000, 2);
    show("engine, 2D white noise, N = 10⁷", &large.0);
    show("bare, 2D white noise, N = 10⁷", &large.1);
    Round { engine, bare, words, engine_cooling, bare_cooling, small, large }
}

fn main() {
    // Three rounds, the reference before and after each (as `benches/ratio.rs`); each
    // ratio against the mean of the two reference runs around its round, and the
    // ratios between the loops taken within a round. Medians and ranges.
    const ROUNDS: usize = 3;
    let t_st = granular::theory::stationary_temperature(1.0, ALPHA, 2, 1.0, granular::theory::a2_heated(ALPHA, 2));
    let Some(mut before) = support::reference() else {
        println!("reference loop unavailable (../shared/speed-reference): ratios not computed");
        return;
    };
    let mut rounds = Vec::new();
    for k in 0..ROUNDS {
        println!("round {k}:");
        let measured = round(t_st, k);
        let Some(after) = support::reference() else {
            println!("reference loop failed: ratios not computed");
            return;
        };
        rounds.push((0.5 * (before + after), measured));
        before = after;
    }
    let show = |name: &str, values: Vec<f64>, unit: &str| {
        let (m, lo, hi) = median_and_range(values);
        println!("{name}: {m:.2}{unit} (rounds {lo:.2}–{hi:.2})");
    };
    println!("both bare loops ended in the engine's state, bit for bit, in every round");
    show("2D white noise, N = 10⁵, engine against the reference", rounds.iter().map(|(r, m)| m.engine.rate / r).collect(), "×");
    show("2D white noise, bare loop against the reference", rounds.iter().map(|(r, m)| m.bare.rate / r).collect(), "×");
    show("words alone, at the loops' candidates per collision, against the reference", rounds.iter().map(|(r, m)| 1.0 / (m.words * m.engine.per_collision * r)).collect(), "×");
    show("ns per candidate, engine", rounds.iter().map(|(_, m)| m.engine.ns).collect(), " ns");
    show("ns per candidate, bare loop", rounds.iter().map(|(_, m)| m.bare.ns).collect(), " ns");
    show("ns per candidate, words alone", rounds.iter().map(|(_, m)| 1e9 * m.words).collect(), " ns");
    show("bare loop's time over the engine's, within a round", rounds.iter().map(|(_, m)| m.bare.ns / m.engine.ns).collect(), "");
    show("words' time per candidate over the bare loop's, within a round", rounds.iter().map(|(_, m)| 1e9 * m.words / m.bare.ns).collect(), "");
    show("1D free cooling, N = 10⁵, engine against the reference's 2D rate", rounds.iter().map(|(r, m)| m.engine_cooling.rate / r).collect(), "×");
    show("1D free cooling, bare loop against the reference's 2D rate", rounds.iter().map(|(r, m)| m.bare_cooling.rate / r).collect(), "×");
    show("ns per candidate, 1D free cooling, engine", rounds.iter().map(|(_, m)| m.engine_cooling.ns).collect(), " ns");
    show("ns per candidate, 1D free cooling, bare loop", rounds.iter().map(|(_, m)| m.bare_cooling.ns).collect(), " ns");
    show("bare loop's time over the engine's, 1D free cooling, within a round", rounds.iter().map(|(_, m)| m.bare_cooling.ns / m.engine_cooling.ns).collect(), "");
    show("cost per collision at N = 10⁷ against N = 10⁴, 2D white noise, engine", rounds.iter().map(|(_, m)| m.small.0.rate / m.large.0.rate).collect(), "×");
    show("cost per collision at N = 10⁷ against N = 10⁴, 2D white noise, bare loop", rounds.iter().map(|(_, m)| m.small.1.rate / m.large.1.rate).collect(), "×");
    show("ns per candidate at N = 10⁴, engine", rounds.iter().map(|(_, m)| m.small.0.ns).collect(), " ns");
    show("ns per candidate at N = 10⁴, bare", rounds.iter().map(|(_, m)| m.small.1.ns).collect(), " ns");
    show("ns per candidate at N = 10⁷, engine", rounds.iter().map(|(_, m)| m.large.0.ns).collect(), " ns");
    show("ns per candidate at N = 10⁷, bare", rounds.iter().map(|(_, m)| m.large.1.ns).collect(), " ns");
    show("candidates per collision at N = 10⁷ over N = 10⁴, within a round", rounds.iter().map(|(_, m)| m.large.0.per_collision / m.small.0.per_collision).collect(), "");
    show("ns per candidate at N = 10⁷ over N = 10⁴, engine, within a round", rounds.iter().map(|(_, m)| m.large.0.ns / m.small.0.ns).collect(), "");
    show("ns per candidate at N = 10⁷ over N = 10⁴, bare, within a round", rounds.iter().map(|(_, m)| m.large.1.ns / m.small.1.ns).collect(), "");
}
