//! The speed tiers of free cooling (src/engine/tiers.rs) are an exact majorant: a
//! tiered engine samples the same process as one with the single bound 2·max|v|,
//! with fewer candidates. The first check is against an exact rate; the others
//! compare the two schemes over independent replicas (different seeds, so the
//! difference has the errors of both). All at 4σ with no allowance: the schemes
//! have the same law, so there is no systematic.

use granular::collision::random::Mu;
use granular::collision::{CollisionRule, Constant, RandomRestitution};
use granular::engine::{Engine, EngineConfig, RESCALE_BAND};
use granular::forcing::FreeCooling;
use granular::observe::mean_and_stderr;
use granular::rng::replica_stream;
use std::sync::Arc;

mod common;
use common::check;

/// Elastic rods (d = 1, α = 1) only exchange velocities, so the set of speeds, and
/// with it the total collision rate R = nσ·(N/2)·⟨|v_i − v_j|⟩ over distinct pairs,
/// never changes: the K-th collision happens at a Gamma(K, R) time, mean K/R,
/// relative standard deviation 1/√K. A tenth of the rods are made 8 times faster,
/// so that one of them takes part in about 58 % of the collisions and two of them in
/// 4 %: counting the tiers' fast–fast pairs once instead of halving their acceptance
/// moves the time by 2.9 %, 59σ (checked by mutating the engine). With the single bound as
/// a control.
fn elastic_rods_keep_their_rate(tiered: bool) {
    let (n, k) = (2000, 4_000_000u64);
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let rule = Constant { alpha: 1.0 };
    let mut c = Engine::<_, _, 1>::new(rule, FreeCooling, config, replica_stream(11, 0)).checkpoint();
    for (i, v) in c.velocity.iter_mut().enumerate() {
        if i % 10 == 0 {
            *v *= 8.0;
        }
    }
    // Unit temperature, so that no renormalisation happens.
    let t2 = c.velocity.iter().map(|v| v * v).sum::<f64>() / n as f64;
    c.velocity.iter_mut().for_each(|v| *v /= t2.sqrt());
    let mut sorted = c.velocity.clone();
    sorted.sort_by(f64::total_cmp);
    // Σ_{i<j} |v_i − v_j| = Σ_k v_(k)·(2k − N + 1) over the sorted velocities.
    let pair_sum: f64 = sorted.iter().enumerate().map(|(k, v)| v * (2.0 * k as f64 - n as f64 + 1.0)).sum();
    let rate = 0.5 * n as f64 * pair_sum / (0.5 * n as f64 * (n as f64 - 1.0));
    let mut e = Engine::<_, _, 1>::resume(rule, FreeCooling, &c).expect("same storage");
    if !tiered {
        e = e.with_single_bound();
    }
    e.maintain();
    assert_eq!(e.uses_tiers(), tiered);
    let chunk = (n / 2) as u64;
    while e.counters().collisions < k {
        e.run_collisions((e.counters().collisions + chunk).min(k)).unwrap();
        e.maintain();
        assert_eq!(e.uses_tiers(), tiered);
    }
    let c = e.counters();
    let label = if tiered { "tiers" } else { "single bound" };
    println!("{label}: {:.2} candidates per collision, {} exceedances", c.candidates as f64 / c.collisions as f64, c.majorant_exceedances);
    check(&format!("elastic rods, {label}: time of collision {k} × R/{k}"), e.time() * rate / k as f64, 1.0 / (k as f64).sqrt(), 1.0, 4.0, 0.0);
    assert_eq!(c.majorant_exceedances, 0);
}

#[test]
fn tiers_keep_the_exact_rate_of_elastic_rods() {
    elastic_rods_keep_their_rate(true);
    elastic_rods_keep_their_rate(false);
}

/// What one replica gives after `per_particle` collisions per particle: ln of the
/// physical time (the collision rate's integral), ln T and the kurtosis ⟨v⁴⟩/⟨v²⟩²
/// (the tail), and the candidates per collision.
fn observe<R: CollisionRule<1> + Clone>(rule: R, tiered: bool, seed: u64, n: usize, per_particle: u64) -> ([f64; 3], f64, bool) {
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let mut e = Engine::<_, _, 1>::new(rule, FreeCooling, config, replica_stream(seed, 0));
    if !tiered {
        e = e.with_single_bound();
    }
    let chunk = (n / 2) as u64;
    let mut used_tiers = false;
    for k in 1..=2 * per_particle {
        e.run_collisions(k * chunk).unwrap();
        e.maintain();
        used_tiers |= e.uses_tiers();
    }
    let temperature = e.temperature();
    let s = e.snapshot();
    let (m2, m4) = s.velocity.iter().fold((0.0, 0.0), |(a, b), v| (a + v[0] * v[0], b + v[0].powi(4)));
    let kurtosis = m4 * n as f64 / (m2 * m2);
    let c = s.counters;
    ([s.time.ln(), temperature.ln(), kurtosis], c.candidates as f64 / c.collisions as f64, used_tiers)
}

fn compare<R: CollisionRule<1> + Clone>(name: &str, rule: R, n: usize) {
    let (per_particle, replicas) = (12, 24);
    let mut runs = [Vec::new(), Vec::new()];
    let mut cost = [0.0, 0.0];
    for (k, tiered) in [false, true].into_iter().enumerate() {
        for r in 0..replicas {
            let (obs, candidates, used) = observe(rule.clone(), tiered, 1000 * k as u64 + r, n, per_particle);
            assert_eq!(used, tiered, "{name}, replica {r}: tiers in use = {used}");
            runs[k].push(obs);
            cost[k] += candidates / replicas as f64;
        }
    }
    println!("{name}: candidates per collision {:.2} with the single bound, {:.2} with tiers", cost[0], cost[1]);
    assert!(cost[1] < 0.8 * cost[0], "{name}: the tiers did not cut the candidates");
    for (q, label) in ["ln t", "ln T", "kurtosis"].iter().enumerate() {
        let column = |k: usize| runs[k].iter().map(|o| o[q]).collect::<Vec<f64>>();
        let (a, sa) = mean_and_stderr(&column(0));
        let (b, sb) = mean_and_stderr(&column(1));
        check(&format!("{name}: {label} after {per_particle} collisions per particle, tiers against single bound"), b, sa.hypot(sb), a, 4.0, 0.0);
    }
}

/// 1D free cooling at α = 0.3: its overpopulated tail makes the tiers pay.
#[test]
fn tiers_sample_constant_restitution_free_cooling() {
    compare("1D, α = 0.3", Constant { alpha: 0.3 }, 20_000);
}

/// 1D random restitution, α uniform on [0, 1.6] (rrc-uncorrelated): a power-law
/// tail, and collisions with α > 1 that speed particles up and move them across
/// the threshold both ways.
#[test]
fn tiers_sample_random_restitution() {
    compare("1D, α ~ U[0, 1.6]", RandomRestitution { mu: Arc::new(Mu::Uniform { lo: 0.0, hi: 1.6 }) }, 4000);
}
