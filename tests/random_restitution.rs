//! Random restitution (PHYSICS.md §4, §6; Barrat & Trizac §3): uncorrelated μ(α) and
//! the paper's correlated μ(α | g̃), in 1D.
//!
//! Asserted: what the simulation must get right — the power-law tail of P(v) for
//! uncorrelated μ against the larger root of F(s) = 1; the α^(−3) tail of the
//! collision-weighted μ(α) for the correlated rule; error bars that match the
//! scatter of independent replicas; rescaled statistics independent of the
//! renormalisation band. Printed as findings, for the audit: the tail for a μ where
//! F(s) = 1 has no root above 3, and the stretched exponent ν and kurtosis of the
//! correlated model against R (claims 9–11 of PHYSICS.md §7).

mod common;
use common::{check, run};
use granular::Scene;

fn scene(collision: &str, particles: usize, replicas: usize, samples: usize, seed: u64, extra: &[&str]) -> Scene {
    let text = format!(
        "dimension = 1\nparticles = {particles}\nreplicas = {replicas}\nseed = {seed}\n[collision]\n{collision}\n\
         [forcing]\nkind = \"none\"\n[sampling]\nwarmup = 50.0\nsamples = {samples}\ninterval = 0.5\nbins = 200\nc_max = 20.0\n"
    );
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scene::parse(&text, "test scene", &o).expect("valid test scene")
}

/// (a) Uncorrelated μ: the Hill estimates of P(v) extrapolated linearly in 1/t (from
/// the thresholds with ≥ 1000 values) against the larger root of F(s) = 1.
/// Allowance 0.3: the linear extrapolation drops O(1/t²) corrections; an independent
/// DSMC found ≈ 7.1 for the root 6.94 (PHYSICS.md §6), and this code's thresholds
/// 2–6 span a Hill range of about 1.4.
#[test]
fn power_law_tail_matches_the_fast_particle_balance() {
    for (k, (lo, hi)) in [(0.0, 1.6), (0.2, 1.5)].into_iter().enumerate() {
        let s = scene(&format!("rule = \"random\"\nmu = {{ family = \"uniform\", lo = {lo}, hi = {hi} }}"), 20_000, 4, 400, 40 + k as u64, &[]);
        let r = run(&s);
        let root = r.theory["power_law_exponent"];
        let e = r.observables["power_law_exponent"];
        for h in &r.tails.as_ref().unwrap().velocity_hill {
            println!("  μ = U[{lo}, {hi}]: Hill at |c| > {}: {:.3} ± {:.3} ({} values)", h.threshold, h.exponent.mean, h.exponent.stderr, h.count);
        }
        check(&format!("μ = U[{lo}, {hi}] power-law exponent vs larger root of F(s) = 1"), e.mean, e.stderr, root, 3.0, 0.3);
    }
}

/// (b) μ uniform on [0.2, 1.7]: F(s) > 1 for every s > 3, so there is no root and no
/// power law of this kind (PHYSICS.md §6), while the paper's footnote says a power
/// law appears for any μ. Reported: Hill estimates and kurtosis at two N (energy may
/// condense on a few particles, so they may depend on N).
#[test]
fn mu_without_a_root_is_reported() {
    let collision = "rule = \"random\"\nmu = { family = \"uniform\", lo = 0.2, hi = 1.7 }";
    for n in [2_000, 20_000] {
        let r = run(&scene(collision, n, 4, 200, 50, &[]));
        assert!(!r.theory.contains_key("power_law_exponent"), "F(s) = 1 has no root above 3 for U[0.2, 1.7]");
        let hill: Vec<String> = r.tails.as_ref().unwrap().velocity_hill.iter().map(|h| format!("{}: {:.2}±{:.2}", h.threshold, h.exponent.mean, h.exponent.stderr)).collect();
        let k = r.observables["kurtosis"];
        println!(
            "FINDING μ = U[0.2, 1.7], N = {n}: no root of F(s) = 1 above 3; Hill(|c| > t) = [{}]; kurtosis {:.3} ± {:.3}; energy drift {:+.4}/collision",
            hill.join(", "),
            k.mean,
            k.stderr,
            r.observables["energy_drift_rate"].mean
        );
    }
}

/// (c) Correlated rule: μ(α) ~ α^(−n) with n = 3 (PHYSICS.md §6), Hill at the largest α
/// threshold with ≥ 1000 collisions. Allowance 0.1: the tail is α^(−3)(1 + O(α⁻²)) at
/// finite α (the flat part and the Gaussian cut enter at α ~ 1).
#[test]
fn correlated_alpha_tail_is_cubic() {
    for (k, (alpha0, r)) in [(0.85, 3.0), (0.9, 2.0)].into_iter().enumerate() {
        let s = scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {r}"), 20_000, 4, 400, 60 + k as u64, &[]);
        let rep = run(&s);
        for h in &rep.tails.as_ref().unwrap().alpha_hill {
            println!("  α0 = {alpha0}, R = {r}: Hill at α > {}: {:.3} ± {:.3} ({} collisions)", h.threshold, h.exponent.mean, h.exponent.stderr, h.count);
        }
        let e = rep.observables["alpha_tail_exponent"];
        check(&format!("α0 = {alpha0}, R = {r}: tail exponent of μ(α)"), e.mean, e.stderr, 3.0, 3.0, 0.1);
    }
}

/// (d) ν (two fit windows) and kurtosis of the correlated model against R, printed for
/// the audit (claims 10, 11); and error bars against the scatter of 16 replicas.
#[test]
fn correlated_shape_against_r_is_reported() {
    for alpha0 in [0.85, 0.9] {
        for r in [2.0, 3.0, 4.0] {
            let rep = run(&scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {r}"), 10_000, 4, 200, 70, &["sampling.c_max=10"]));
            let h = &rep.histograms["c_x"];
            let window = |lo, hi| granular::observe::tails::stretched_exponent(h, lo, hi).map(|(e, _)| format!("{:.3} ± {:.3}", e.mean, e.stderr)).unwrap_or("-".into());
            let k = rep.observables["kurtosis"];
            println!(
                "FINDING α0 = {alpha0}, R = {r}: kurtosis {:.4} ± {:.4}; ν over 10⁻²–0.5 P(0): {}, over 10⁻⁵–10⁻² P(0): {}; drift {:+.4} ± {:.4}/collision",
                k.mean,
                k.stderr,
                window(1e-2, 0.5),
                window(1e-5, 1e-2),
                rep.observables["energy_drift_rate"].mean,
                rep.observables["energy_drift_rate"].stderr
            );
        }
    }
    let rep = run(&scene("rule = \"correlated\"\nalpha0 = 0.85\nR = 3.0", 4_000, 16, 200, 71, &["sampling.c_max=10"]));
    for name in ["kurtosis", "energy_drift_rate", "alpha_tail_exponent"] {
        let e = rep.observables[name];
        let ratio = e.stderr_between_replicas.unwrap() / e.stderr;
        println!("{name}: stderr {:.5}, replica scatter {:.5}, ratio {ratio:.2} (99 % band [0.55, 1.48])", e.stderr, e.stderr_between_replicas.unwrap());
        assert!((0.55..=1.48).contains(&ratio), "{name}: error bar does not match the scatter of replicas");
    }
}

/// Rescaled statistics do not depend on the renormalisation band (4 against 1.5):
/// kurtosis and energy drift equal within 3σ of their difference (independent seeds).
#[test]
fn rescaling_band_changes_nothing() {
    let collision = "rule = \"correlated\"\nalpha0 = 0.85\nR = 3.0";
    let a = run(&scene(collision, 10_000, 4, 200, 80, &["sampling.c_max=10"]));
    let b = run(&scene(collision, 10_000, 4, 200, 81, &["sampling.c_max=10", "sampling.rescale_band=1.5"]));
    assert!(b.diagnostics.rescalings > 3 * a.diagnostics.rescalings);
    for name in ["kurtosis", "energy_drift_rate"] {
        let (x, y) = (a.observables[name], b.observables[name]);
        let se = (x.stderr * x.stderr + y.stderr * y.stderr).sqrt();
        println!("{name}: band 4: {:.5} ± {:.5}, band 1.5: {:.5} ± {:.5} ({:+.1}σ)", x.mean, x.stderr, y.mean, y.stderr, (x.mean - y.mean) / se);
        assert!((x.mean - y.mean).abs() < 3.0 * se, "{name} depends on the rescaling band");
    }
}
