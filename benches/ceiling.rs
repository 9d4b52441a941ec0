//! How fast the 2D white-noise candidate can be made without changing what it draws:
//! a throwaway loop of the engine's algorithm with none of its generality, run beside
//! `Engine::run_collisions` and the shipped reference loop (../shared/speed-reference),
//! so that #13's 5× target can be judged against a straightforward rewrite.
//!
//! `bare` is the engine's lazy 2D candidate written as tightly as plainly possible:
//! local slices, no rule, forcing, tier or counter code, the same deviates from
//! `granular::rng` in the same order (pair eight candidates ahead and prefetched,
//! exponential wait, four Gaussians of the two kicks, 32-bit acceptance uniform, the
//! impact sine on acceptance), the same bound and the same maintenance passes (the
//! centre of mass, the spread and 2·max|v − V| every N/2 collisions). `words` is its
//! random part alone: the same deviates per candidate (the impact sine every sixth),
//! no memory, no kicks. Each prints nanoseconds per candidate; `engine` and `bare`
//! also their candidates per collision and their stored temperature averaged over
//! the 40 maintenances of the untimed preparation, which must be close (the same
//! physics at other seeds). (The `Minimal` loop of `benches/collisions.rs`
//! is another thing: the reference's algorithm, nine draws per candidate.)
//!
//! Run: `cargo bench --bench ceiling` (about 1½ minutes): three rounds of the three
//! loops at N = 10⁵, α = 0.5, one thread, in an order rotated by round, with seeds
//! changed by round, and the reference before and after each round. Printed:
//! medians and ranges of the ratios to the reference, of the times per candidate, and
//! of the ratios between the loops within a round. It measures no result of the
//! crate; benches/README.md says what was concluded.

use granular::collision::Constant;
use granular::engine::{huge_page_vec, mean_velocity, prefetch, Engine, EngineConfig, LOOKAHEAD, RESCALE_BAND};
use granular::forcing::WhiteNoise;
use granular::geometry::{Dim, Geometry, ImpactSampler};
use granular::rng::{self, replica_stream, Stream};
use std::hint::black_box;
use std::time::Instant;

mod support;
use support::median_and_range;

const N: usize = 100_000;
const ALPHA: f64 = 0.5;
/// Collisions per measure after as many of preparation: 40 per particle.
const COLLISIONS: u64 = 20 * N as u64;

/// The bare loop's state: what the engine's 2D white-noise loop keeps, and no more.
struct Bare {
    velocity: Vec<[f64; 2]>,
    clock: Vec<f64>,
    pending: [(u32, u32); LOOKAHEAD],
    time: f64,
    bound: f64,
    candidates: u64,
    rng: Stream,
}

impl Bare {
    fn new(temperature: f64, seed: u64) -> Self {
        let mut rng = replica_stream(seed, 0);
        let sd = temperature.sqrt();
        let velocity = huge_page_vec((0..N).map(|_| [sd * rng::normal(&mut rng), sd * rng::normal(&mut rng)]));
        let clock = huge_page_vec(std::iter::repeat_n(0.0, N));
        let mut pending = [(0, 1); LOOKAHEAD];
        for p in pending.iter_mut() {
            let (a, b) = rng::distinct_pair(&mut rng, N as u32);
            *p = (a as u32, b as u32);
        }
        let mut bare = Bare { velocity, clock, pending, time: 0.0, bound: 0.0, candidates: 0, rng };
        bare.maintain();
        bare
    }

    /// The centre of mass to rest and the bound to 2·max|v − V| (stored velocities), in
    /// `Engine::maintain`'s three passes: the mean, the shift with the mean of the
    /// shifted velocities, then the spread (the temperature the engine checks against
    /// its band) with the maximum in four lanes.
    fn maintain(&mut self) {
        let mean = mean_velocity(&self.velocity);
        let mut shifted = [0.0; 2];
        for v in self.velocity.iter_mut() {
            for k in 0..2 {
                v[k] -= mean[k];
                shifted[k] += v[k];
            }
        }
        let centre = shifted.map(|s| s / N as f64);
        let (mut spread, mut max2) = (0.0, [0.0f64; 4]);
        for (k, v) in self.velocity.iter().enumerate() {
            let (x, y) = ((v[0] - centre[0]) * (v[0] - centre[0]), (v[1] - centre[1]) * (v[1] - centre[1]));
            spread += x;
            spread += y;
            max2[k % 4] = max2[k % 4].max(x + y);
        }
        assert!(spread.is_finite());
        self.bound = 2.0 * max2.into_iter().fold(0.0, f64::max).sqrt();
    }

    /// `collisions` accepted collisions, maintaining every N/2; returns the mean stored
    /// temperature after the maintenances if `watch` (an untimed run: it costs a pass).
    fn run(&mut self, collisions: u64, strength: f64, watch: bool) -> f64 {
        let rate_per_gmax = 0.5 * N as f64 * <Dim<2> as Geometry>::BETA;
        let chunk = (N / 2) as u64;
        let mut sum = 0.0;
        for _ in 0..collisions / chunk {
            self.run_chunk(chunk, strength, rate_per_gmax);
            self.maintain();
            if watch {
                sum += self.temperature();
            }
        }
        sum / (collisions / chunk) as f64
    }

    fn run_chunk(&mut self, target: u64, strength: f64, rate_per_gmax: f64) {
        let (velocity, clock, pending, rng) = (&mut self.velocity[..], &mut self.clock[..], &mut self.pending, &mut self.rng);
        let (mut t, mut bound, mut candidates) = (self.time, self.bound, self.candidates);
        let mut mean_wait = 1.0 / (rate_per_gmax * bound);
        let two_d = 2.0 * strength;
        let half = 0.5 * (1.0 + ALPHA);
        let mut collisions = 0;
        while collisions < target {
            let slot = &mut pending[candidates as usize % LOOKAHEAD];
            let (i, j) = (slot.0 as usize, slot.1 as usize);
            let (a, b) = rng::distinct_pair(rng, N as u32);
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
            if g_norm > bound {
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

    /// Temperature of the stored velocities (stale by their lazy kicks: a check that
    /// the loop runs the engine's physics, not a measurement).
    fn temperature(&self) -> f64 {
        self.velocity.iter().map(|v| v[0] * v[0] + v[1] * v[1]).sum::<f64>() / (2 * N) as f64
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

/// (collisions/s, candidates per collision, mean stored temperature of the untimed
/// preparation) of the engine's 2D white-noise loop: the loop `benches/ratio.rs`
/// measures (here 40 chunks of N/2 collisions after 40 of preparation).
fn engine(t_st: f64, seed: u64) -> (f64, f64, f64) {
    let config = EngineConfig { particles: N, density: 1.0, initial_temperature: t_st, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let mut e = Engine::<_, _, 2>::new(Constant { alpha: ALPHA }, WhiteNoise::translational(1.0), config, replica_stream(seed, 0));
    let chunk = (N / 2) as u64;
    let run = |chunks: u64, e: &mut Engine<_, _, 2>, watch: bool| {
        let mut sum = 0.0;
        for _ in 0..chunks {
            let target = e.counters().collisions + chunk;
            e.run_collisions(target).unwrap();
            e.maintain();
            if watch {
                sum += e.temperature();
            }
        }
        sum / chunks as f64
    };
    let temperature = run(COLLISIONS / chunk, &mut e, true);
    let before = e.counters();
    let start = Instant::now();
    run(COLLISIONS / chunk, &mut e, false);
    let elapsed = start.elapsed().as_secs_f64();
    let after = e.counters();
    let collisions = (after.collisions - before.collisions) as f64;
    (collisions / elapsed, (after.candidates - before.candidates) as f64 / collisions, temperature)
}

/// One round's measures: (collisions/s, ns per candidate) of the engine and of the
/// bare loop, and the words alone as a collision rate (at the bare loop's
/// candidates per collision) and in ns per candidate.
struct Round {
    engine: (f64, f64),
    bare: (f64, f64),
    words_rate: f64,
    words_ns: f64,
}

fn round(t_st: f64, round: usize) -> Round {
    let seed = round as u64;
    let mut engine_result = None;
    let mut bare_result = None;
    let mut word_seconds = None;
    // The three loops in a rotated order, so that a drift of the VM within the round
    // does not always fall on the same one.
    for step in 0..3 {
        match (step + round) % 3 {
            0 => {
                let (rate, per_collision, temperature) = engine(t_st, 1 + seed);
                println!("  engine (seed {}): {:.3}·10⁶/s, {per_collision:.2} candidates per collision, {:.1} ns each, mean stored T {temperature:.4}", 1 + seed, rate / 1e6, 1e9 / (rate * per_collision));
                engine_result = Some((rate, 1e9 / (rate * per_collision)));
            }
            1 => {
                let mut bare = Bare::new(t_st, 7 + seed);
                let temperature = bare.run(COLLISIONS, 1.0, true);
                let (c0, start) = (bare.candidates, Instant::now());
                bare.run(COLLISIONS, 1.0, false);
                let elapsed = start.elapsed().as_secs_f64();
                let per_collision = (bare.candidates - c0) as f64 / COLLISIONS as f64;
                let ns = 1e9 * elapsed / (bare.candidates - c0) as f64;
                println!("  bare (seed {}): {:.3}·10⁶/s, {per_collision:.2} candidates per collision, {ns:.1} ns each, mean stored T {temperature:.4}", 7 + seed, COLLISIONS as f64 / elapsed / 1e6);
                bare_result = Some((COLLISIONS as f64 / elapsed, ns, per_collision));
            }
            _ => {
                let seconds = words(COLLISIONS * 6, 9 + seed);
                println!("  words alone: {:.1} ns per candidate", 1e9 * seconds);
                word_seconds = Some(seconds);
            }
        }
    }
    let (bare_rate, bare_ns, bare_per_collision) = bare_result.unwrap();
    let words_seconds = word_seconds.unwrap();
    Round { engine: engine_result.unwrap(), bare: (bare_rate, bare_ns), words_rate: 1.0 / (words_seconds * bare_per_collision), words_ns: 1e9 * words_seconds }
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
    show("engine, 2D white noise, N = 10⁵, against the reference", rounds.iter().map(|(r, m)| m.engine.0 / r).collect(), "×");
    show("bare loop, the same draws, against the reference", rounds.iter().map(|(r, m)| m.bare.0 / r).collect(), "×");
    show("words alone, at the bare loop's candidates per collision, against the reference", rounds.iter().map(|(r, m)| m.words_rate / r).collect(), "×");
    show("ns per candidate: engine", rounds.iter().map(|(_, m)| m.engine.1).collect(), " ns");
    show("ns per candidate: bare loop", rounds.iter().map(|(_, m)| m.bare.1).collect(), " ns");
    show("ns per candidate: words alone", rounds.iter().map(|(_, m)| m.words_ns).collect(), " ns");
    show("bare loop's time per candidate over the engine's, within a round", rounds.iter().map(|(_, m)| m.bare.1 / m.engine.1).collect(), "");
    show("words' time per candidate over the bare loop's, within a round", rounds.iter().map(|(_, m)| m.words_ns / m.bare.1).collect(), "");
}
