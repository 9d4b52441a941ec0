//! Rough and Coulomb-frictional particles (PHYSICS.md §4, §6): the rule against the
//! Maxwellian kinetic theory, the orientation of the contact velocity, the smooth
//! limit bit for bit, the temperature ratio over a grid in 2D and 3D, equipartition,
//! Walton's limits and the energy balance with rotational noise.
//!
//! Every statistical check prints PASS/FAIL with measured ± stderr, expectation and
//! tolerance k·σ + allowance (tests/common).

mod common;
use common::{check, run};
use granular::collision::rough::default_inertia;
use granular::collision::{CollisionRule, Constant, Context, Rough};
use granular::engine::{Engine, EngineConfig, Particles, RESCALE_BAND};
use granular::forcing::{FreeCooling, WhiteNoise};
use granular::geometry::{difference, dot, Dim, Geometry, ImpactSampler, Rotation};
use granular::rng::{normal, replica_stream};
use granular::theory::rough::{mean_spin_decay_rate, RoughMaxwellian};
use granular::studies::built_in;
use granular::studies::rough::{maxwellian_ratio, rough_warmup};

/// The Maxwellian temperature equations of theory::rough against a seeded Monte
/// Carlo integral of the rule itself: independent Maxwellian velocities (T_tr) and
/// spins (T_rot), σ̂ drawn as the engine draws it (density ∝ (ĝ·σ̂)⁺), each pair
/// weighted by its collision rate nβ_d|g|. Per particle
/// d⟨X⟩/dt = (nβ_d/2) E[|g|(ΔX_i + ΔX_j)], so dT_tr/dt = (nβ_d/2d) E[|g|Δ(|v_i|²+|v_j|²)]
/// and dT_rot/dt = (q nβ_d/2d_rot) E[|g|Δ(|w_i|²+|w_j|²)]. 10⁶ samples a point;
/// tolerance 4σ of the sample mean, no allowance (the integral is exact).
fn maxwellian_rates<const D: usize>(alpha_n: f64, alpha_t: f64, t_rot: f64, seed: u64)
where
    Dim<D>: Rotation<D> + ImpactSampler<D>,
{
    let q = default_inertia(D);
    let spin_dim = <Dim<D> as Rotation<D>>::SPIN_DIMENSION;
    let rule = Rough { alpha_n, alpha_t, q };
    let context = Context { mean_square: f64::NAN, scale: 1.0 };
    let mut rng = replica_stream(seed, 0);
    let samples = 1_000_000;
    let (mut tr, mut tr2, mut rot, mut rot2) = (0.0, 0.0, 0.0, 0.0);
    let spin_sd = (t_rot / q).sqrt();
    for _ in 0..samples {
        let mut v = vec![[0.0; D]; 2];
        for x in v.iter_mut().flatten() {
            *x = normal(&mut rng);
        }
        let mut p = Particles::<D>::new(v, true, false);
        for w in p.spin.iter_mut() {
            for c in <Dim<D> as Geometry>::spin_components_mut(w) {
                *c = spin_sd * normal(&mut rng);
            }
        }
        let g = difference(&p.velocity[0], &p.velocity[1]);
        let norm = dot(&g, &g).sqrt();
        let (sigma, gn) = Dim::<D>::impact(&mut rng, &g, norm);
        let square = |p: &Particles<D>| {
            let v: f64 = p.velocity.iter().map(|v| dot(v, v)).sum();
            let w: f64 = <Dim<D> as Geometry>::flatten_spins(&p.spin).iter().map(|w| w * w).sum();
            (v, w)
        };
        let before = square(&p);
        rule.collide(&mut p, 0, 1, &sigma, gn, &context, &mut rng);
        let after = square(&p);
        let beta = <Dim<D> as Geometry>::BETA;
        let x = beta / (2.0 * D as f64) * norm * (after.0 - before.0);
        let y = q * beta / (2.0 * spin_dim as f64) * norm * (after.1 - before.1);
        tr += x;
        tr2 += x * x;
        rot += y;
        rot2 += y * y;
    }
    let n = samples as f64;
    let se = |s: f64, s2: f64| ((s2 / n - (s / n) * (s / n)) / n).sqrt();
    let (expect_tr, expect_rot) = RoughMaxwellian::new(D, alpha_n, alpha_t, q).rates(1.0, t_rot, 1.0);
    let label = format!("d={D} α_n={alpha_n} α_t={alpha_t} T_rot={t_rot}");
    check(&format!("{label} dT_tr/dt"), tr / n, se(tr, tr2), expect_tr, 4.0, 0.0);
    check(&format!("{label} dT_rot/dt"), rot / n, se(rot, rot2), expect_rot, 4.0, 0.0);
}

#[test]
fn rule_matches_maxwellian_theory() {
    for (k, (an, at, tr)) in [(0.7, 0.0, 0.5), (0.9, 0.5, 2.0), (0.5, -0.5, 1.0), (0.8, 1.0, 0.3)].into_iter().enumerate() {
        maxwellian_rates::<2>(an, at, tr, 10 + k as u64);
        maxwellian_rates::<3>(an, at, tr, 20 + k as u64);
    }
}

/// Orientation of σ̂ in the contact velocity. From spins independent of the
/// velocities but with a nonzero mean ⟨w⟩, the rule changes w_i + w_j by
/// −2(η/q)(σ̂ × g + W_⊥), W = w_i + w_j, W_⊥ its part normal to σ̂. The σ̂ × g term
/// averages to zero for any g (the density of σ̂ is symmetric about ĝ); W_⊥ = W in
/// 2D, and averages to (2/3)W in 3D for isotropic ĝ. Collision partners are
/// independent of the spins, so E[W] = 2⟨w⟩ per collision, N/2 collisions happen
/// per unit of τ (collisions per particle), and
/// d⟨w⟩/dτ = −λ⟨w⟩, λ = 2η/q = (1+α_t)/(1+q) in 2D and (2/3)(1+α_t)/(1+q) in 3D,
/// exactly at τ = 0 for any isotropic velocity distribution (a second, independent
/// Monte Carlo check of this derivation agreed to 0.3 %). A sign slip in g_c
/// (g − W × σ̂) would give +λ, and passes every test that starts from spins
/// symmetric under w → −w. Measured: r(τ) = −ln(⟨w⟩(τ)/⟨w⟩(0))/τ at τ1 = 0.05 and
/// τ2 = 0.1, Richardson-extrapolated to τ → 0 as 2r(τ1) − r(τ2) (velocity–spin
/// correlations bend ln⟨w⟩ at second order in τ); error from the scatter of 8
/// replicas, tolerance 4σ + 1 % of λ for the O(τ²) remainder.
fn mean_spin_relaxation<const D: usize>(alpha_t: f64, seed: u64)
where
    Dim<D>: Rotation<D> + ImpactSampler<D>,
{
    let q = default_inertia(D);
    let n = 100_000;
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0, rescale_band: RESCALE_BAND, initial_spin_variance: 1.0 / q };
    let lambda = mean_spin_decay_rate(D, alpha_t, q);
    let mut estimates = Vec::new();
    for replica in 0..8 {
        let rule = Rough { alpha_n: 0.8, alpha_t, q };
        let engine = Engine::<_, _, D>::new(rule, FreeCooling, config, replica_stream(seed, replica));
        // Shift every spin's first component by 2 thermal widths: all spins of one sign, nearly.
        let mut c = engine.checkpoint();
        let s = <Dim<D> as Rotation<D>>::SPIN_DIMENSION;
        let shift = 2.0 / q.sqrt();
        for w in c.spin.chunks_exact_mut(s) {
            w[0] += shift;
        }
        let mut engine = Engine::<_, _, D>::resume(rule, FreeCooling, &c).expect("same storage");
        let mean_spin = |e: &Engine<Rough, FreeCooling, D>| {
            let c = e.checkpoint();
            (0..n).map(|k| c.spin[k * s]).sum::<f64>() / n as f64
        };
        let w0 = mean_spin(&engine);
        let mut rates = Vec::new();
        for tau in [0.05, 0.1] {
            engine.run_collisions((tau * n as f64 / 2.0) as u64).unwrap();
            let cpp = 2.0 * engine.counters().collisions as f64 / n as f64;
            rates.push(-libm::log(mean_spin(&engine) / w0) / cpp);
        }
        estimates.push(2.0 * rates[0] - rates[1]);
    }
    let (mean, se) = granular::observe::mean_and_stderr(&estimates);
    check(&format!("d={D} α_t={alpha_t}: mean-spin decay rate per collision"), mean, se, lambda, 4.0, 0.01 * lambda);
}

#[test]
fn mean_spin_relaxes_at_the_rate_of_the_rule() {
    mean_spin_relaxation::<2>(0.0, 31);
    mean_spin_relaxation::<2>(0.6, 32);
    mean_spin_relaxation::<3>(0.0, 33);
    mean_spin_relaxation::<3>(0.6, 34);
}

/// α_t = −1 leaves spins untouched, and the translational trajectory is bit-identical
/// to the `constant` rule at α = α_n with the same seed: the velocities, the time and
/// the random stream's position after 2·10⁵ collisions with lazy white noise and
/// maintenance, in 2D and 3D; and, through `run`, the same a2, kurtosis and histogram.
fn smooth_limit<const D: usize>()
where
    Dim<D>: Rotation<D> + ImpactSampler<D>,
{
    let config = EngineConfig { particles: 2000, density: 1.0, initial_temperature: 1.3, rescale_band: RESCALE_BAND, initial_spin_variance: 2.0 };
    let noise = WhiteNoise::translational(0.7);
    let mut rough = Engine::<_, _, D>::new(Rough { alpha_n: 0.75, alpha_t: -1.0, q: default_inertia(D) }, noise, config, replica_stream(5, 0));
    let mut smooth = Engine::<_, _, D>::new(Constant { alpha: 0.75 }, noise, config, replica_stream(5, 0));
    let spins_before = rough.checkpoint().spin;
    for k in 1..=200 {
        rough.run_collisions(k * 1000).unwrap();
        smooth.run_collisions(k * 1000).unwrap();
        rough.maintain();
        smooth.maintain();
    }
    rough.synchronise();
    smooth.synchronise();
    let (a, b) = (rough.checkpoint(), smooth.checkpoint());
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.velocity), bits(&b.velocity), "d={D}: velocities differ");
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    assert_eq!(a.rng.get_word_pos(), b.rng.get_word_pos());
    assert_eq!(a.counters.dissipated.to_bits(), b.counters.dissipated.to_bits());
    assert_eq!(bits(&a.spin), bits(&spins_before), "d={D}: spins changed at α_t = −1");
    println!("PASS d={D}: α_t = −1 velocities, time, stream position and dissipation bit-identical to constant α = 0.75; spins untouched");

    let smooth_scene = built_in(D, "rule = \"constant\"\nalpha = 0.75", "kind = \"white-noise\"\nstrength = 1.0", 2000, 2, 50, 3, 10.0);
    let rough_scene = built_in(D, "rule = \"rough\"\nalpha_n = 0.75\nalpha_t = -1.0", "kind = \"white-noise\"\nstrength = 1.0", 2000, 2, 50, 3, 10.0);
    let (s, r) = (run(&smooth_scene), run(&rough_scene));
    for name in ["a2", "kurtosis"] {
        assert_eq!(s.observables[name].mean.to_bits(), r.observables[name].mean.to_bits(), "{name}");
    }
    assert_eq!(s.observables["temperature"].mean.to_bits(), r.observables["temperature_translational"].mean.to_bits());
    assert_eq!(s.histograms["c_x"].counts, r.histograms["c_x"].counts);
    println!("PASS d={D}: run reports of rough α_t = −1 and constant give the same bits of a2, kurtosis, T and the c_x counts");
}

#[test]
fn smooth_limit_is_bit_identical() {
    smooth_limit::<2>();
    smooth_limit::<3>();
}

/// Vector algebra in 3D; discs are embedded as (x, y, 0) with spins along z.
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Collision moments of a state, computed from PHYSICS.md §4 independently of
/// src/collision: over M random pairs of a snapshot, σ̂ from the density ∝ (ĝ·σ̂)⁺
/// and weight |g| (the DSMC kernel), E_c of Δ(|v_i|² + |v_j|²) and Δ(|w_i|² + |w_j|²)
/// with g_c = g + W × σ̂, g_t = g_c − (g_c·σ̂)σ̂, Δv_i = −η_n g_n − η g_t,
/// Δw_i = Δw_j = −(η/q) σ̂ × g_t, and η = q(1+β)/(2(1+q)) with β = α_t (rough) or
/// min(β0, −1 + μ(1+α_n)(1+1/q)(g·σ̂)/|g_t|) (Walton). Returns the weighted sums
/// (ΔΣ|v|², ΔΣ|w|², 2|Δw|²) per pair and the state's Σ|u|², Σ|w|².
#[derive(Default, Clone, Copy)]
struct Moments {
    dv2: f64,
    dw2: f64,
    gain: f64,
    v2: f64,
    w2: f64,
}

fn moments<const D: usize>(v: &[[f64; D]], w: &[f64], beta_of: &dyn Fn(f64, f64) -> f64, alpha_n: f64, q: f64, pairs: usize, rng: &mut granular::rng::Stream) -> Moments
where
    Dim<D>: ImpactSampler<D>,
{
    let n = v.len();
    let spin = |k: usize| if D == 2 { [0.0, 0.0, w[k]] } else { [w[3 * k], w[3 * k + 1], w[3 * k + 2]] };
    let lift = |x: &[f64; D]| [x[0], x[1], if D == 3 { x[2] } else { 0.0 }];
    let mut m = Moments::default();
    let mean = granular::engine::mean_velocity(v);
    for (k, vk) in v.iter().enumerate() {
        let u = difference(vk, &mean);
        m.v2 += dot(&u, &u);
        m.w2 += dot3(spin(k), spin(k));
    }
    for _ in 0..pairs {
        let (i, j) = granular::rng::distinct_pair(rng, n as u32);
        let g = difference(&v[i], &v[j]);
        let norm = dot(&g, &g).sqrt();
        let (sd, gn) = Dim::<D>::impact(rng, &g, norm);
        let (s, g3) = (lift(&sd), lift(&g));
        let big_w = {
            let (a, b) = (spin(i), spin(j));
            [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
        };
        let wxs = cross(big_w, s);
        let gc = [g3[0] + wxs[0], g3[1] + wxs[1], g3[2] + wxs[2]];
        let gcn = dot3(gc, s);
        let gt = [gc[0] - gcn * s[0], gc[1] - gcn * s[1], gc[2] - gcn * s[2]];
        let beta = beta_of(gn, dot3(gt, gt).sqrt());
        let eta = q * (1.0 + beta) / (2.0 * (1.0 + q));
        let eta_n = (1.0 + alpha_n) / 2.0;
        let dvi = [-eta_n * gn * s[0] - eta * gt[0], -eta_n * gn * s[1] - eta * gt[1], -eta_n * gn * s[2] - eta * gt[2]];
        let sxgt = cross(s, gt);
        let dw = [-eta / q * sxgt[0], -eta / q * sxgt[1], -eta / q * sxgt[2]];
        // Δ(|v_i|² + |v_j|²) = 2g·Δv_i + 2|Δv_i|²; Δ(|w_i|² + |w_j|²) = 2W·Δw + 2|Δw|².
        m.dv2 += norm * (2.0 * dot3(g3, dvi) + 2.0 * dot3(dvi, dvi));
        m.dw2 += norm * (2.0 * dot3(big_w, dw) + 2.0 * dot3(dw, dw));
        m.gain += norm * 2.0 * dot3(dw, dw);
    }
    m
}

/// Runs 8 replicas of a rough or Walton scene (engine-level, as `run` does: chunks of
/// half a collision per particle with maintenance), and at each of 100 snapshots
/// after `warmup` collisions per particle evaluates [`moments`] over 20 000 pairs.
/// Returns, per replica, (Σ ΔΣ|w|² / Σ gain, Σ(ΔΣ|w|²/Σw²) / Σ(ΔΣ|v|²/Σv²), mean
/// T_rot/T_tr), the sums over the snapshots. The cooling ratio is a ratio of the
/// sums, not a mean of per-snapshot ratios: that mean is biased where one snapshot's
/// translational cooling rate fluctuates strongly (at α_n = 0.9, α_t = 1 it gave
/// 1.098 ± 0.009 in 3D and 1.040 ± 0.006 in 2D over 20 runs, the ratio of sums
/// 1.013 ± 0.008 and 0.989 ± 0.009 over 6; exact: 1).
#[allow(clippy::too_many_arguments)]
fn replica_moments<R, F, const D: usize>(rule: R, forcing: F, beta_of: &dyn Fn(f64, f64) -> f64, alpha_n: f64, initial_temperature: f64, warmup: f64, seed: u64) -> Vec<(f64, f64, f64)>
where
    R: CollisionRule<D>,
    F: granular::forcing::Forcing,
    Dim<D>: Rotation<D> + ImpactSampler<D>,
{
    let n = 5_000;
    let q = rule.inertia();
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature, rescale_band: RESCALE_BAND, initial_spin_variance: initial_temperature / q };
    let d_rot = <Dim<D> as Rotation<D>>::SPIN_DIMENSION as f64;
    (0..8)
        .map(|replica| {
            let mut engine = Engine::<R, F, D>::new(rule.clone(), forcing.clone(), config, replica_stream(seed, replica));
            let mut mc = replica_stream(seed, 1000 + replica);
            let mut total = Moments::default();
            let (mut ratio, mut spin_cooling, mut cooling) = (0.0, 0.0, 0.0);
            let samples = 100;
            let warm = (2.0 * warmup) as usize;
            for k in 0..(warm + samples) {
                engine.run_collisions((k as u64 + 1) * (n as u64 / 4)).unwrap();
                engine.maintain();
                if k < warm {
                    continue;
                }
                let snap = engine.snapshot();
                let m = moments::<D>(snap.velocity, snap.spin, beta_of, alpha_n, q, 20_000, &mut mc);
                ratio += (q * m.w2 / d_rot) / (m.v2 / D as f64) / samples as f64;
                spin_cooling += m.dw2 / m.w2;
                cooling += m.dv2 / m.v2;
                total.dw2 += m.dw2;
                total.gain += m.gain;
            }
            (total.dw2 / total.gain, spin_cooling / cooling, ratio)
        })
        .collect()
}


/// T_rot/T_tr under translational white noise, over a grid in 2D and 3D. Spins gain
/// and lose energy only in collisions, so in the steady state E_c[Δ(|w_i|² + |w_j|²)]
/// = 0 exactly, whatever the distribution: the relative imbalance against the gain
/// term, computed from the snapshots with the independent formulas of [`moments`],
/// must vanish within 4σ (replica scatter), no allowance. A rule whose tangential
/// impulse, spin kick or pair weighting were off would balance at another state and
/// fail it. The Maxwellian ratio q(1+α_t)/(1+2q−α_t) is printed beside the measured
/// one: its miss (1–3 % on this grid) is the finding, first order in the measured
/// non-Gaussian cumulants a2, a2_rot and a11 (verification/reports/rough.md).
#[test]
fn ratio_under_white_noise() {
    let points: [(f64, f64); 4] = [(0.7, -0.5), (0.7, 0.0), (0.9, 0.5), (0.5, 0.8)];
    for d in [2usize, 3] {
        for (k, &(an, at)) in points.iter().enumerate() {
            let seed = 40 + 10 * d as u64 + k as u64;
            let q = default_inertia(d);
            let m = RoughMaxwellian::new(d, an, at, q);
            let t0 = m.stationary_temperature(1.0, 1.0).unwrap();
            let rule = Rough { alpha_n: an, alpha_t: at, q };
            let beta = move |_: f64, _: f64| at;
            let warmup = rough_warmup(d, an, at, false);
            let rows = if d == 2 {
                replica_moments::<_, _, 2>(rule, WhiteNoise::translational(1.0), &beta, an, t0, warmup, seed)
            } else {
                replica_moments::<_, _, 3>(rule, WhiteNoise::translational(1.0), &beta, an, t0, warmup, seed)
            };
            let (imbalance, se) = granular::observe::mean_and_stderr(&rows.iter().map(|r| r.0).collect::<Vec<_>>());
            check(&format!("d={d} α_n={an} α_t={at} white noise: spin energy balance (gain − loss)/gain"), imbalance, se, 0.0, 4.0, 0.0);
            let (ratio, se) = granular::observe::mean_and_stderr(&rows.iter().map(|r| r.2).collect::<Vec<_>>());
            let expected = m.ratio_translational_noise().unwrap();
            println!(
                "finding d={d} α_n={an} α_t={at}: T_rot/T_tr = {ratio:.5} ± {se:.5}, Maxwellian {expected:.5}, relative miss {:+.2} % ({:+.1}σ)",
                100.0 * (ratio / expected - 1.0),
                (ratio - expected) / se
            );
        }
    }
}

/// The same in free cooling: in the homogeneous cooling state both temperatures
/// decay at the same rate per collision, so (E_c[ΔΣ|w|²]/Σ|w|²)/(E_c[ΔΣ|v|²]/Σ|u|²) = 1
/// exactly (4σ, no allowance), and the Maxwellian root of PHYSICS.md §6 is printed
/// beside the measured ratio: the finding is that it misses by up to ~20 % for
/// nearly smooth particles (α_t = −0.5), where the spins are far from Gaussian
/// (a2_rot ≈ 1), and by < 1 % near α_t = 1.
#[test]
fn ratio_in_free_cooling() {
    let points: [(f64, f64); 4] = [(0.7, -0.5), (0.7, 0.0), (0.9, 0.5), (0.9, 1.0)];
    for d in [2usize, 3] {
        for (k, &(an, at)) in points.iter().enumerate() {
            let seed = 140 + 10 * d as u64 + k as u64;
            let q = default_inertia(d);
            let rule = Rough { alpha_n: an, alpha_t: at, q };
            let beta = move |_: f64, _: f64| at;
            let warmup = rough_warmup(d, an, at, true);
            let rows = if d == 2 {
                replica_moments::<_, _, 2>(rule, FreeCooling, &beta, an, 1.0, warmup, seed)
            } else {
                replica_moments::<_, _, 3>(rule, FreeCooling, &beta, an, 1.0, warmup, seed)
            };
            let (rates, se) = granular::observe::mean_and_stderr(&rows.iter().map(|r| r.1).collect::<Vec<_>>());
            check(&format!("d={d} α_n={an} α_t={at} free cooling: rotational/translational decay rate"), rates, se, 1.0, 4.0, 0.0);
            let (ratio, se) = granular::observe::mean_and_stderr(&rows.iter().map(|r| r.2).collect::<Vec<_>>());
            let expected = maxwellian_ratio(d, an, at, true).unwrap();
            println!(
                "finding d={d} α_n={an} α_t={at}: T_rot/T_tr = {ratio:.5} ± {se:.5}, Maxwellian {expected:.5}, relative miss {:+.2} % ({:+.1}σ)",
                100.0 * (ratio / expected - 1.0),
                (ratio - expected) / se
            );
        }
    }
}

/// Walton's rule at the paper's case (α_n = 0.7, β0 = 0.5, μ = 0.5) in 2D and 3D: the
/// steady-state spin balance with β of each collision from the Coulomb formula, as
/// for the rough grid.
#[test]
fn walton_spin_balance() {
    let (an, b0, mu) = (0.7, 0.5, 0.5);
    for d in [2usize, 3] {
        let q = default_inertia(d);
        let rule = granular::collision::Walton { alpha_n: an, beta0: b0, friction: mu, q };
        let beta = move |gn: f64, gt: f64| if gt > 0.0 { b0.min(-1.0 + mu * (1.0 + an) * (1.0 + 1.0 / q) * gn / gt) } else { b0 };
        let t0 = RoughMaxwellian::new(d, an, b0, q).stationary_temperature(1.0, 1.0).unwrap();
        let rows = if d == 2 {
            replica_moments::<_, _, 2>(rule, WhiteNoise::translational(1.0), &beta, an, t0, 40.0, 200 + d as u64)
        } else {
            replica_moments::<_, _, 3>(rule, WhiteNoise::translational(1.0), &beta, an, t0, 40.0, 200 + d as u64)
        };
        let (imbalance, se) = granular::observe::mean_and_stderr(&rows.iter().map(|r| r.0).collect::<Vec<_>>());
        check(&format!("d={d} walton α_n={an} β0={b0} μ={mu}: spin energy balance (gain − loss)/gain"), imbalance, se, 0.0, 4.0, 0.0);
    }
}

/// Perfectly rough elastic particles (α_n = α_t = 1) conserve energy and relax to
/// equipartition from T_rot = 3 T_tr. With zero total momentum the translations have
/// d(N−1) quadratic degrees of freedom and the spins d_rot·N, each with the same mean
/// energy, so T_rot/T_tr = N/(N−1) exactly (1.0005 at N = 2000). Tolerance 4σ, no
/// allowance; also the energy does not drift (4σ around 0).
#[test]
fn perfectly_rough_elastic_equipartition() {
    for d in [2, 3] {
        let mut scene = built_in(d, "rule = \"rough\"\nalpha_n = 1.0\nalpha_t = 1.0", "kind = \"none\"", 2000, 8, 400, 60 + d as u64, 20.0);
        scene.initial_rotational_temperature = Some(3.0);
        let report = run(&scene);
        let e = report.observables["temperature_ratio"];
        let n = scene.particles as f64;
        check(&format!("d={d} equipartition T_rot/T_tr"), e.mean, e.stderr, n / (n - 1.0), 4.0, 0.0);
        let drift = report.observables["energy_drift_rate"];
        check(&format!("d={d} elastic: ln T_tr drift per collision"), drift.mean, drift.stderr, 0.0, 4.0, 0.0);
    }
}

/// Compares two independent runs' observables: |a − b| ≤ 4√(σa² + σb²).
fn same_physics(label: &str, a: &granular::Report, b: &granular::Report, names: &[(&str, &str)]) {
    for (na, nb) in names {
        let (x, y) = (a.observables[na], b.observables[nb]);
        let se = (x.stderr * x.stderr + y.stderr * y.stderr).sqrt();
        check(&format!("{label}: {na} − {nb}"), x.mean - y.mean, se, 0.0, 4.0, 0.0);
    }
}

/// Walton's limits (statistically, independent seeds): friction → ∞ is `rough` at
/// α_t = β0 (the Coulomb bound never binds: sliding fraction 0), friction 0 is
/// smooth at α = α_n (the bound always binds, β = −1, spins keep T_rot0 exactly).
#[test]
fn walton_limits() {
    let forcing = "kind = \"white-noise\"\nstrength = 1.0";
    let size = (5_000, 4, 300);
    let (n, r, samples) = size;
    for d in [2, 3] {
        let sticky = run(&built_in(d, "rule = \"walton\"\nalpha_n = 0.7\nbeta0 = 0.4\nfriction = 1e9", forcing, n, r, samples, 80 + d as u64, 30.0));
        let rough = run(&built_in(d, "rule = \"rough\"\nalpha_n = 0.7\nalpha_t = 0.4", forcing, n, r, samples, 90 + d as u64, 30.0));
        assert_eq!(sticky.observables["sliding_fraction"].mean, 0.0);
        same_physics(
            &format!("d={d} walton μ=1e9 vs rough α_t=β0"),
            &sticky,
            &rough,
            &[("temperature_translational", "temperature_translational"), ("temperature_ratio", "temperature_ratio"), ("a2", "a2"), ("kurtosis", "kurtosis")],
        );
        let frictionless = run(&built_in(d, "rule = \"walton\"\nalpha_n = 0.7\nbeta0 = 0.4\nfriction = 0.0", forcing, n, r, samples, 100 + d as u64, 30.0));
        let smooth = run(&built_in(d, "rule = \"constant\"\nalpha = 0.7", forcing, n, r, samples, 110 + d as u64, 30.0));
        same_physics(&format!("d={d} walton μ=0 vs constant α=α_n"), &frictionless, &smooth, &[("temperature_translational", "temperature"), ("a2", "a2"), ("kurtosis", "kurtosis")]);
        let t_rot = frictionless.observables["temperature_rotational"];
        assert_eq!(frictionless.observables["sliding_fraction"].mean, 1.0, "d={d}: μ = 0 slides always");
        assert!((t_rot.mean - 1.0).abs() < 1e-12, "d={d}: spins of a frictionless walton gas changed (T_rot = {})", t_rot.mean);
        println!("PASS d={d}: walton μ = 0 slides in every collision and keeps T_rot = {:.15}", t_rot.mean);
    }
}

/// The energy identity with noise on spins: dissipation = d·D(1 − 1/N) + q·d_rot·D_rot
/// in the steady state (the spins' centre is not removed), for noise on rotation only
/// and on both. Tolerance 4σ, no allowance: the identity is exact.
#[test]
fn energy_balance_with_rotational_noise() {
    for d in [2, 3] {
        for (k, forcing) in ["kind = \"white-noise\"\non = \"rotation\"\nrotational_strength = 0.5", "kind = \"white-noise\"\non = \"both\"\nstrength = 1.0\nrotational_strength = 2.0"]
            .into_iter()
            .enumerate()
        {
            let scene = built_in(d, "rule = \"rough\"\nalpha_n = 0.8\nalpha_t = 0.2", forcing, 5_000, 4, 300, 120 + 2 * d as u64 + k as u64, 40.0);
            let report = run(&scene);
            let e = report.observables["dissipation_rate"];
            let expected = report.theory["dissipation_rate"];
            let injection = report.observables["injection_rate"].mean;
            println!("d={d} {}: injection {injection}", forcing.replace('\n', ", "));
            check(&format!("d={d} dissipation = injection, noise {}", if k == 0 { "on rotation" } else { "on both" }), e.mean, e.stderr, expected, 4.0, 0.0);
        }
    }
}
