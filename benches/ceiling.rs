//! How fast the 2D white-noise candidate can be made without changing what it draws:
//! a throwaway loop of the engine's algorithm with none of its generality, run beside
//! `Engine::run_collisions` and the shipped reference loop (../shared/speed-reference),
//! so that #13's 5× target can be judged against what the algorithm allows.
//!
//! `bare` is the engine's lazy 2D candidate written as tightly as plainly possible:
//! local slices, no rule, forcing, tier or counter code, the same deviates from
//! `granular::rng` in the same order (pair eight candidates ahead and prefetched,
//! exponential wait, four Gaussians of the two kicks, 32-bit acceptance uniform, the
//! impact sine on acceptance), the same bound and the same maintenance (the centre of
//! mass and 2·max|v| every N/2 collisions). `words` is its random part alone: the
//! same deviates per candidate, no memory. Both print nanoseconds per candidate and
//! collisions per second; `bare` also prints its stored temperature, which must be
//! close to the engine's (same physics), and its candidates per collision. (The
//! `Minimal` loop of `benches/collisions.rs` is another thing: the reference's
//! algorithm, nine draws per candidate.)
//!
//! Run: `cargo bench --bench ceiling` (about 1¼ minutes): three rounds, each
//! the reference, the engine, `bare` and `words` at N = 10⁵, α = 0.5, one thread;
//! medians and ranges of the ratios to the reference. It measures no result of the
//! crate; benches/README.md says what was concluded.

use granular::collision::Constant;
use granular::engine::{huge_page_vec, prefetch, Engine, EngineConfig, LOOKAHEAD, RESCALE_BAND};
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
    fn new(temperature: f64) -> Self {
        let mut rng = replica_stream(7, 0);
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

    /// The centre of mass to rest and the bound to 2·max|v| (stored velocities), as
    /// `Engine::maintain` does.
    fn maintain(&mut self) {
        let mut mean = [0.0; 2];
        for v in &self.velocity {
            mean[0] += v[0];
            mean[1] += v[1];
        }
        let (mx, my) = (mean[0] / N as f64, mean[1] / N as f64);
        let mut max2 = [0.0f64; 4];
        for (k, v) in self.velocity.iter_mut().enumerate() {
            v[0] -= mx;
            v[1] -= my;
            max2[k % 4] = max2[k % 4].max(v[0] * v[0] + v[1] * v[1]);
        }
        self.bound = 2.0 * max2.into_iter().fold(0.0, f64::max).sqrt();
    }

    /// `collisions` accepted collisions, maintaining every N/2.
    fn run(&mut self, collisions: u64, strength: f64) {
        let rate_per_gmax = 0.5 * N as f64 * <Dim<2> as Geometry>::BETA;
        let chunk = (N / 2) as u64;
        for _ in 0..collisions / chunk {
            self.run_chunk(chunk, strength, rate_per_gmax);
            self.maintain();
        }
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

/// Seconds per candidate of the random part of a lazy 2D candidate alone.
fn words(candidates: u64) -> f64 {
    let mut rng = replica_stream(9, 0);
    let mut sum = 0.0;
    let mut pairs = 0usize;
    let start = Instant::now();
    for _ in 0..candidates {
        let (a, b) = rng::distinct_pair(&mut rng, N as u32);
        pairs ^= a ^ b;
        sum += rng::exponential(&mut rng) + rng::normal(&mut rng) + rng::normal(&mut rng) + rng::normal(&mut rng) + rng::normal(&mut rng) + rng::uniform32(&mut rng);
    }
    let elapsed = start.elapsed().as_secs_f64();
    black_box((sum, pairs));
    elapsed / candidates as f64
}

/// (collisions/s, candidates per collision, stored temperature) of the engine's 2D
/// white-noise loop, as `benches/ratio.rs` measures it.
fn engine(t_st: f64) -> (f64, f64, f64) {
    let config = EngineConfig { particles: N, density: 1.0, initial_temperature: t_st, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let mut e = Engine::<_, _, 2>::new(Constant { alpha: ALPHA }, WhiteNoise::translational(1.0), config, replica_stream(1, 0));
    let chunk = (N / 2) as u64;
    let run = |chunks: u64, e: &mut Engine<_, _, 2>| {
        for _ in 0..chunks {
            let target = e.counters().collisions + chunk;
            e.run_collisions(target).unwrap();
            e.maintain();
        }
    };
    run(COLLISIONS / chunk, &mut e);
    let before = e.counters();
    let start = Instant::now();
    run(COLLISIONS / chunk, &mut e);
    let elapsed = start.elapsed().as_secs_f64();
    let after = e.counters();
    let collisions = (after.collisions - before.collisions) as f64;
    (collisions / elapsed, (after.candidates - before.candidates) as f64 / collisions, e.temperature())
}

fn main() {
    const ROUNDS: usize = 3;
    let t_st = granular::theory::stationary_temperature(1.0, ALPHA, 2, 1.0, granular::theory::a2_heated(ALPHA, 2));
    let mut ratios = (Vec::new(), Vec::new(), Vec::new());
    let mut candidate_ns = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..ROUNDS {
        let Some(reference) = support::reference() else {
            println!("reference loop unavailable (../shared/speed-reference): ratios not computed");
            return;
        };
        let (engine_rate, engine_per_collision, engine_temperature) = engine(t_st);
        let mut bare = Bare::new(t_st);
        bare.run(COLLISIONS, 1.0);
        let (c0, start) = (bare.candidates, Instant::now());
        bare.run(COLLISIONS, 1.0);
        let elapsed = start.elapsed().as_secs_f64();
        let bare_per_collision = (bare.candidates - c0) as f64 / COLLISIONS as f64;
        let bare_rate = COLLISIONS as f64 / elapsed;
        let word_seconds = words(COLLISIONS * 6);
        println!(
            "round {round}: reference {:.3}·10⁶/s; engine {:.3}·10⁶/s ({engine_per_collision:.2} candidates per collision, {:.1} ns each); \
             bare {:.3}·10⁶/s ({bare_per_collision:.2} per collision, {:.1} ns each; stored T {:.4} against the engine's {engine_temperature:.4}); words alone {:.1} ns per candidate",
            reference / 1e6,
            engine_rate / 1e6,
            1e9 / (engine_rate * engine_per_collision),
            bare_rate / 1e6,
            1e9 * elapsed / (bare.candidates - c0) as f64,
            bare.temperature(),
            1e9 * word_seconds,
        );
        ratios.0.push(engine_rate / reference);
        ratios.1.push(bare_rate / reference);
        ratios.2.push(1.0 / (word_seconds * bare_per_collision * reference));
        candidate_ns.0.push(1e9 / (engine_rate * engine_per_collision));
        candidate_ns.1.push(1e9 * elapsed / (bare.candidates - c0) as f64);
        candidate_ns.2.push(1e9 * word_seconds);
    }
    let show = |name: &str, ratio: Vec<f64>, ns: Vec<f64>| {
        let (m, lo, hi) = median_and_range(ratio);
        let (c, clo, chi) = median_and_range(ns);
        println!("{name}: {m:.2}× the reference (rounds {lo:.2}–{hi:.2}); {c:.1} ns per candidate ({clo:.1}–{chi:.1})");
    };
    show("engine, 2D white noise, N = 10⁵", ratios.0, candidate_ns.0);
    show("bare loop, the same draws", ratios.1, candidate_ns.1);
    show("words alone, at the bare loop's candidates per collision", ratios.2, candidate_ns.2);
}
