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
//! collisions and a maintenance (as `benches/collisions.rs`), after two collisions
//! per particle of preparation.

use granular::collision::Constant;
use granular::engine::{Engine, EngineConfig, RESCALE_BAND};
use granular::forcing::{Forcing, FreeCooling, WhiteNoise};
use granular::geometry::{Dim, Geometry, ImpactSampler};
use granular::rng::replica_stream;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// Accepted collisions per second of one replica: `per_particle` collisions per
/// particle after two of preparation.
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
    let chunks = (2.0 * per_particle).ceil() as u64;
    let start = Instant::now();
    for _ in 0..chunks {
        let target = e.counters().collisions + chunk;
        e.run_collisions(target).unwrap();
        e.maintain();
    }
    (chunks * chunk) as f64 / start.elapsed().as_secs_f64()
}

/// The reference loop's accepted collisions per second at N = 10⁵, from its own
/// report line (`coll/s: X M`).
fn reference() -> Option<f64> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let binary = manifest.join("target/speed-reference/release/dsmc_speed");
    if !binary.exists() {
        let built = Command::new("cargo")
            .args(["build", "--release", "--manifest-path", "../shared/speed-reference/Cargo.toml", "--target-dir", "target/speed-reference"])
            .current_dir(manifest)
            .status()
            .ok()?;
        if !built.success() {
            return None;
        }
    }
    let out = Command::new(&binary).args(["dsmc", "100000"]).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    println!("reference: {}", text.trim());
    let after = text.split("coll/s:").nth(1)?;
    Some(after.split_whitespace().next()?.parse::<f64>().ok()? * 1e6)
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse.
    let t_st = granular::theory::stationary_temperature(1.0, 0.5, 2, 1.0, granular::theory::a2_heated(0.5, 2));
    let noise = WhiteNoise::translational(1.0);
    let before = reference();
    let mut rates = Vec::new();
    for n in [10_000, 100_000, 1_000_000, 10_000_000] {
        let per_particle = if n >= 10_000_000 { 1.0 } else { 10.0 };
        let r = rate::<_, 2>(n, noise, t_st, per_particle, 0);
        println!("granular 2D white noise, N = {n:>8}: {:.3}·10⁶ collisions/s", r / 1e6);
        rates.push((n, r));
    }
    let cooling = rate::<_, 1>(100_000, FreeCooling, 1.0, 10.0, 0);
    println!("granular 1D free cooling, N = 100000: {:.3}·10⁶ collisions/s", cooling / 1e6);
    let one = rate::<_, 2>(100_000, noise, t_st, 10.0, 0);
    let (two_a, two_b) = std::thread::scope(|s| {
        let a = s.spawn(|| rate::<_, 2>(100_000, noise, t_st, 10.0, 0));
        let b = s.spawn(|| rate::<_, 2>(100_000, noise, t_st, 10.0, 1));
        (a.join().unwrap(), b.join().unwrap())
    });
    println!("2 replicas on 2 threads: {:.3}·10⁶ collisions/s together, {:.2}× one thread ({:.3}·10⁶)", (two_a + two_b) / 1e6, (two_a + two_b) / one, one / 1e6);
    let after = reference();
    match (before, after) {
        (Some(b), Some(a)) => {
            let reference = 0.5 * (a + b);
            println!("reference (mean of the runs before and after): {:.3}·10⁶ collisions/s", reference / 1e6);
            for (n, r) in &rates {
                println!("ratio, 2D white noise, N = {n:>8}: {:.2}×  (target at N = 10⁵: ≥ 5×)", r / reference);
            }
            println!("ratio, 1D free cooling (N = 10⁵) to the reference's 2D rate: {:.2}×  (target ≥ 10×)", cooling / reference);
            let (small, large) = (rates[0].1, rates[3].1);
            println!("cost per collision at N = 10⁷ against N = 10⁴: {:.2}×  (target ≤ 1.5×)", small / large);
        }
        _ => println!("reference loop unavailable (../shared/speed-reference): ratios not computed"),
    }
}
