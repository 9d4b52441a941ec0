//! The speed ratios of #13, measured in one run beside the shipped reference loop
//! (`../shared/speed-reference`, built into target/speed-reference if missing):
//! absolute speeds on these machines vary threefold from day to day, ratios do not.
//! Run: `cargo bench --bench ratio`. Prints, one thread unless said:
//! - the reference's 2D white-noise rate at N = 10⁵ (`dsmc_speed dsmc 100000`);
//! - granular's 2D white noise (α = 0.5, from its first-Sonine T_st) at
//!   N = 10⁴ … 10⁷ and its ratio to the reference;
//! - granular's 1D free cooling at N = 10⁵ against the reference's 2D rate;
//! - two replicas of the 2D loop on two threads against one.
//!
//! Each granular rate is accepted collisions per second over whole chunks of N/2
//! collisions and a maintenance (as `benches/collisions.rs`), after four collisions
//! per particle of preparation. Three rounds alternate with the reference; each
//! ratio is the median over the rounds, with its range (about 3.5 minutes).

use granular::collision::Constant;
use granular::engine::{Engine, EngineConfig, RESCALE_BAND};
use granular::forcing::{Forcing, FreeCooling, WhiteNoise};
use granular::geometry::{Dim, Geometry, ImpactSampler};
use granular::rng::replica_stream;
use std::time::Instant;

mod support;

/// Accepted collisions per second of one replica: `per_particle` collisions per
/// particle (2·collisions/N, as `granular run` counts them: each chunk of N/2
/// collisions is one per particle) after four of preparation.
fn rate<F: Forcing, const D: usize>(n: usize, forcing: F, temperature: f64, per_particle: f64, replica: u64) -> f64
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: temperature, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let mut e = Engine::<_, _, D>::new(Constant { alpha: 0.5 }, forcing, config, replica_stream(1, replica));
    let chunk = (n / 2) as u64;
    for _ in 0..4 {
        let target = e.counters().collisions + chunk;
        e.run_collisions(target).unwrap();
        e.maintain();
    }
    let chunks = per_particle.ceil() as u64;
    let start = Instant::now();
    for _ in 0..chunks {
        let target = e.counters().collisions + chunk;
        e.run_collisions(target).unwrap();
        e.maintain();
    }
    (chunks * chunk) as f64 / start.elapsed().as_secs_f64()
}

/// Collisions per particle of one measure: at least 4·10⁶ collisions (about a second;
/// shorter measures at N = 10⁴ scattered threefold), two per particle at N = 10⁷.
fn per_particle(n: usize) -> f64 {
    (8e6 / n as f64).max(2.0)
}

/// One round of granular's measures: the 2D white-noise rates at each N, 1D free
/// cooling, one replica on one thread and two on two.
struct Round {
    white_noise: Vec<(usize, f64)>,
    cooling: f64,
    one: f64,
    two: f64,
}

fn round(t_st: f64) -> Round {
    let noise = WhiteNoise::translational(1.0);
    let mut white_noise = Vec::new();
    for n in [10_000, 100_000, 1_000_000, 10_000_000] {
        let r = rate::<_, 2>(n, noise, t_st, per_particle(n), 0);
        println!("granular 2D white noise, N = {n:>8}: {:.3}·10⁶ collisions/s", r / 1e6);
        white_noise.push((n, r));
    }
    let cooling = rate::<_, 1>(100_000, FreeCooling, 1.0, per_particle(100_000), 0);
    println!("granular 1D free cooling, N = 100000: {:.3}·10⁶ collisions/s", cooling / 1e6);
    let one = rate::<_, 2>(100_000, noise, t_st, per_particle(100_000), 0);
    let (two_a, two_b) = std::thread::scope(|s| {
        let a = s.spawn(|| rate::<_, 2>(100_000, noise, t_st, per_particle(100_000), 0));
        let b = s.spawn(|| rate::<_, 2>(100_000, noise, t_st, per_particle(100_000), 1));
        (a.join().unwrap(), b.join().unwrap())
    });
    println!("2 replicas on 2 threads: {:.3}·10⁶ collisions/s together, {:.2}× one thread ({:.3}·10⁶)", (two_a + two_b) / 1e6, (two_a + two_b) / one, one / 1e6);
    Round { white_noise, cooling, one, two: two_a + two_b }
}

/// Median and range of the per-round ratios, as printed.
fn spread(values: Vec<f64>) -> String {
    let (median, lo, hi) = support::median_and_range(values);
    format!("{median:.2}× (rounds {lo:.2}–{hi:.2})")
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse. This VM's speed drifts by
    // ±30 % within minutes, so the reference and granular alternate: `ROUNDS`
    // rounds, the reference before and after each, every ratio taken within its
    // round (against the mean of the two reference runs around it) and reported
    // as the median and range over the rounds.
    const ROUNDS: usize = 3;
    let t_st = granular::theory::stationary_temperature(1.0, 0.5, 2, 1.0, granular::theory::a2_heated(0.5, 2));
    let Some(mut before) = support::reference() else {
        println!("reference loop unavailable (../shared/speed-reference): ratios not computed");
        return;
    };
    let mut rounds = Vec::new();
    for _ in 0..ROUNDS {
        let measured = round(t_st);
        let Some(after) = support::reference() else {
            println!("reference loop failed: ratios not computed");
            return;
        };
        rounds.push((0.5 * (before + after), measured));
        before = after;
    }
    let references: Vec<f64> = rounds.iter().map(|(r, _)| *r).collect();
    println!("reference per round (mean of the runs around it): {}", references.iter().map(|r| format!("{:.3}", r / 1e6)).collect::<Vec<_>>().join(", ") + "·10⁶ collisions/s");
    for (k, n) in [10_000, 100_000, 1_000_000, 10_000_000].iter().enumerate() {
        let ratios = rounds.iter().map(|(r, m)| m.white_noise[k].1 / r).collect();
        println!("ratio, 2D white noise, N = {n:>8}: {}  (#13's retired target at N = 10⁵: 5×; must not regress)", spread(ratios));
    }
    println!("ratio, 1D free cooling (N = 10⁵) to the reference's 2D rate: {}  (#13's retired target: 10×)", spread(rounds.iter().map(|(r, m)| m.cooling / r).collect()));
    println!("2 replicas on 2 threads against one: {}  (target ≥ 1.8×)", spread(rounds.iter().map(|(_, m)| m.two / m.one).collect()));
    println!("cost per collision at N = 10⁷ against N = 10⁴: {}  (#13's retired target: 1.5×)", spread(rounds.iter().map(|(_, m)| m.white_noise[0].1 / m.white_noise[3].1).collect()));
}
