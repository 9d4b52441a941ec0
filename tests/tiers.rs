//! The speed tiers of free cooling (src/engine/tiers.rs) are an exact majorant: a
//! tiered engine samples the same process as one with the single bound 2·max|v|,
//! with fewer candidates. The first check is against an exact rate; the others
//! compare the two schemes over independent replicas (different seeds, so the
//! difference has the errors of both). All at 4σ with no allowance: the schemes
//! have the same law, so there is no systematic.

use granular::collision::random::Mu;
use granular::collision::rough::default_inertia;
use granular::collision::{CollisionRule, Constant, RandomRestitution, Rough};
use granular::engine::{Counters, Engine, EngineConfig, RESCALE_BAND};
use granular::forcing::FreeCooling;
use granular::geometry::{Dim, Geometry, ImpactSampler};
use granular::observe::mean_and_stderr;
use granular::rng::replica_stream;
use std::sync::Arc;

mod common;
use common::check;

/// 2000 elastic rods, a tenth of them 8 times faster, at unit temperature (so that
/// no renormalisation happens), after one maintenance; and their exact collision
/// rate R = nσ·Σ_{i<j}|v_i − v_j|/(N − 1).
fn elastic_rods(tiered: bool) -> (Engine<Constant, FreeCooling, 1>, f64) {
    let n = 2000;
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let rule = Constant { alpha: 1.0 };
    let mut c = Engine::<_, _, 1>::new(rule, FreeCooling, config, replica_stream(11, 0)).checkpoint();
    for (i, v) in c.velocity.iter_mut().enumerate() {
        if i % 10 == 0 {
            *v *= 8.0;
        }
    }
    let t2 = c.velocity.iter().map(|v| v * v).sum::<f64>() / n as f64;
    c.velocity.iter_mut().for_each(|v| *v /= t2.sqrt());
    let mut sorted = c.velocity.clone();
    sorted.sort_by(f64::total_cmp);
    // Σ_{i<j} |v_i − v_j| = Σ_k v_(k)·(2k − N + 1) over the sorted velocities.
    let pair_sum: f64 = sorted.iter().enumerate().map(|(k, v)| v * (2.0 * k as f64 - n as f64 + 1.0)).sum();
    let rate = pair_sum / (n as f64 - 1.0);
    let mut e = Engine::<_, _, 1>::resume(rule, FreeCooling, &c).expect("same storage");
    if !tiered {
        e = e.with_single_bound();
    }
    e.maintain();
    assert_eq!(e.uses_tiers(), tiered);
    (e, rate)
}

fn elastic_rods_keep_their_rate(tiered: bool) {
    let k = 4_000_000u64;
    let (mut e, rate) = elastic_rods(tiered);
    let chunk = (e.particle_count() / 2) as u64;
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

/// Elastic rods (d = 1, α = 1) only exchange velocities, so the set of speeds, and
/// with it the total collision rate R = nσ·(N/2)·⟨|v_i − v_j|⟩ over distinct pairs,
/// never changes: the K-th collision happens at a Gamma(K, R) time, mean K/R,
/// relative standard deviation 1/√K. A tenth of the rods are made 8 times faster,
/// so that one of them takes part in about 58 % of the collisions and two of them in
/// 4 %: counting the tiers' fast–fast pairs once instead of halving their acceptance
/// moves the time by 2.9 %, 59σ (checked by mutating the engine). With the single
/// bound as a control.
#[test]
fn tiers_keep_the_exact_rate_of_elastic_rods() {
    elastic_rods_keep_their_rate(true);
    elastic_rods_keep_their_rate(false);
}

/// Which pairs collide: in the elastic rods above, a collision picks a pair with
/// probability |v_i − v_j|/Σ|v_k − v_l| exactly, so the shares of slow–slow,
/// slow–fast and fast–fast pairs (split at the tiers' u, and at u/2 and 2u, so that
/// errors of opposite sign in two kinds cannot cancel) are known sums over the
/// fixed set of speeds. 2·10⁵ collisions, one at a time; each share at 4σ of its
/// binomial error, no allowance.
#[test]
fn tiers_pick_pairs_in_proportion_to_their_speed() {
    let (mut e, _) = elastic_rods(true);
    let u = e.checkpoint().tiers.expect("tiers in use").threshold2.sqrt();
    let mut previous: Vec<f64> = e.snapshot().velocity.iter().map(|v| v[0]).collect();
    let n = previous.len();
    let splits = [u, 0.5 * u, 2.0 * u];
    // Exact shares of each kind of pair, per split: Σ|g| over the kind / Σ|g|.
    let class = |a: f64, b: f64, c: f64| (a.abs() > c) as usize + (b.abs() > c) as usize;
    let mut exact = [[0.0; 3]; 3];
    for i in 0..n {
        for j in 0..i {
            let g = (previous[i] - previous[j]).abs();
            for (s, &c) in splits.iter().enumerate() {
                exact[s][class(previous[i], previous[j], c)] += g;
            }
        }
    }
    for row in exact.iter_mut() {
        let total: f64 = row.iter().sum();
        row.iter_mut().for_each(|x| *x /= total);
    }
    let k = 200_000u64;
    let mut counts = [[0u64; 3]; 3];
    let start = e.counters().collisions;
    for step in 1..=k {
        e.run_collisions(start + step).unwrap();
        let now = e.snapshot().velocity;
        let changed: Vec<usize> = (0..n).filter(|&i| now[i][0] != previous[i]).collect();
        assert!(changed.len() <= 2, "{changed:?}");
        if changed.len() == 2 {
            let (a, b) = (previous[changed[0]], previous[changed[1]]);
            for (s, &c) in splits.iter().enumerate() {
                counts[s][class(a, b, c)] += 1;
            }
        }
        for &i in &changed {
            previous[i] = now[i][0];
        }
    }
    assert_eq!(e.counters().majorant_exceedances, 0);
    for (s, &c) in splits.iter().enumerate() {
        let seen: u64 = counts[s].iter().sum();
        for (kind, name) in ["slow–slow", "slow–fast", "fast–fast"].iter().enumerate() {
            let p = exact[s][kind];
            let share = counts[s][kind] as f64 / seen as f64;
            check(&format!("elastic rods, split at {:.2}u: share of {name} collisions", c / u), share, (p * (1.0 - p) / seen as f64).sqrt(), p, 4.0, 0.0);
        }
    }
}

/// A tiered run checkpointed in the middle of a chunk (the fast list then has a
/// history of swaps and appends that a fresh build would not reproduce), written
/// to JSON and resumed, continues with exactly the bits of the uninterrupted run.
#[test]
fn tiered_run_resumes_bit_for_bit() {
    let n = 20_000;
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let mut straight = Engine::<_, _, 1>::new(Constant { alpha: 0.3 }, FreeCooling, config, replica_stream(3, 0));
    let chunk = (n / 2) as u64;
    let mut chunks = 0;
    while !straight.uses_tiers() {
        chunks += 1;
        assert!(chunks < 40, "the tiers never paid");
        straight.run_collisions(chunks * chunk).unwrap();
        straight.maintain();
    }
    straight.run_collisions(chunks * chunk + chunk / 3).unwrap();
    // The rest of this chunk runs on these tiers, after the resume as before it.
    assert!(straight.uses_tiers());
    let json = serde_json::to_string(&straight.checkpoint()).unwrap();
    let restored: granular::engine::Checkpoint = serde_json::from_str(&json).unwrap();
    let mut resumed = Engine::<_, _, 1>::resume(Constant { alpha: 0.3 }, FreeCooling, &restored).expect("consistent checkpoint");
    assert_eq!(resumed.digest(), straight.digest());
    for e in [&mut straight, &mut resumed] {
        for k in 1..=3 {
            e.run_collisions((chunks + k) * chunk).unwrap();
            e.maintain();
        }
    }
    println!("digest after resume {:016x}, uninterrupted {:016x}", resumed.digest(), straight.digest());
    assert_eq!(resumed.checkpoint(), straight.checkpoint());
}

/// What one replica gives after `per_particle` collisions per particle (2·collisions/N,
/// as `granular run` counts them: each chunk of N/2 collisions is one): ln of the
/// physical time (the collision rate's integral), ln T and the kurtosis ⟨v_x⁴⟩/⟨v_x²⟩²
/// (the tail), and its counters; and whether the tiers were used. It starts from a
/// Maxwellian, with every `every`-th particle `factor` times faster if `hot` says so
/// (a hot fraction, for which the tiers pay from the start).
fn observe<R: CollisionRule<D> + Clone, const D: usize>(rule: R, hot: Option<(usize, f64)>, tiered: bool, seed: u64, n: usize, per_particle: u64) -> ([f64; 3], Counters, bool)
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 1.0 };
    let mut e = Engine::<_, _, D>::new(rule.clone(), FreeCooling, config, replica_stream(seed, 0));
    if let Some((every, factor)) = hot {
        let mut c = e.checkpoint();
        for (k, v) in c.velocity.chunks_exact_mut(D).enumerate() {
            if k % every == 0 {
                v.iter_mut().for_each(|x| *x *= factor);
            }
        }
        e = Engine::resume(rule, FreeCooling, &c).expect("same storage");
        e.maintain();
    }
    if !tiered {
        e = e.with_single_bound();
    }
    let chunk = (n / 2) as u64;
    let mut used_tiers = e.uses_tiers();
    let first = e.counters().collisions;
    for k in 1..=per_particle {
        e.run_collisions(first + k * chunk).unwrap();
        e.maintain();
        used_tiers |= e.uses_tiers();
    }
    let temperature = e.temperature();
    let s = e.snapshot();
    let (m2, m4) = s.velocity.iter().fold((0.0, 0.0), |(a, b), v| (a + v[0] * v[0], b + v[0].powi(4)));
    let kurtosis = m4 * n as f64 / (m2 * m2);
    ([s.time.ln(), temperature.ln(), kurtosis], s.counters, used_tiers)
}

/// Tiers against the single bound over 24 replicas each (seeds 5000 + r and
/// 6000 + r: none of them used in tuning or in the checks quoted in
/// benches/README.md).
fn compare<R: CollisionRule<D> + Clone, const D: usize>(name: &str, rule: R, hot: Option<(usize, f64)>, n: usize, per_particle: u64)
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    let replicas = 24;
    let mut runs = [Vec::new(), Vec::new()];
    let mut cost = [0.0, 0.0];
    for (k, tiered) in [false, true].into_iter().enumerate() {
        for r in 0..replicas {
            let (obs, counters, used) = observe::<R, D>(rule.clone(), hot, tiered, 5000 + 1000 * k as u64 + r, n, per_particle);
            assert_eq!(used, tiered, "{name}, replica {r}: tiers in use = {used}");
            assert_eq!(counters.majorant_exceedances, 0, "{name}, replica {r}, tiers = {tiered}");
            runs[k].push(obs);
            cost[k] += counters.candidates as f64 / counters.collisions as f64 / replicas as f64;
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
    compare::<_, 1>("1D, α = 0.3", Constant { alpha: 0.3 }, None, 20_000, 24);
}

/// 1D random restitution, α uniform on [0, 1.6] (rrc-uncorrelated): a power-law
/// tail, and collisions with α > 1 that speed particles up and move them across
/// the threshold both ways.
#[test]
fn tiers_sample_random_restitution() {
    compare::<_, 1>("1D, α ~ U[0, 1.6]", RandomRestitution { mu: Arc::new(Mu::Uniform { lo: 0.0, hi: 1.6 }) }, None, 4000, 24);
}

/// 2D and 3D, where a collision can speed a particle past both its partner and
/// the old max|v| (the bound is raised mid-call), with spins for rough discs: a
/// twentieth of the particles 6 times faster, for two collisions per particle, while
/// the hot fraction relaxes.
#[test]
fn tiers_sample_hot_fractions_in_2d_and_3d() {
    let hot = Some((20, 6.0));
    compare::<_, 2>("2D, α = 0.5, hot fraction", Constant { alpha: 0.5 }, hot, 10_000, 2);
    compare::<_, 3>("3D, α = 0.5, hot fraction", Constant { alpha: 0.5 }, hot, 10_000, 2);
    compare::<_, 2>("2D rough, α_n = 0.7, α_t = 0, hot fraction", Rough { alpha_n: 0.7, alpha_t: 0.0, q: default_inertia(2) }, hot, 10_000, 2);
}
