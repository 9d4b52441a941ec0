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

use granular::studies::rrc::{balancing_r, rrc_scene as scene};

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
        // Without forcing the majorant 2·max|v| is strict: no pair may exceed it.
        assert_eq!(r.diagnostics.majorant_exceedances, 0);
        let root = r.theory["power_law_exponent"];
        let e = r.observables["power_law_exponent"];
        for h in &r.tails.as_ref().unwrap().velocity_hill {
            println!("  μ = U[{lo}, {hi}]: Hill at |c| > {}: {:.3} ± {:.3} ({} values)", h.threshold, h.exponent.mean, h.exponent.stderr, h.count);
        }
        check(&format!("μ = U[{lo}, {hi}] power-law exponent vs larger root of F(s) = 1"), e.mean, e.stderr, root, 3.0, 0.3);
        // With s < 9 the time average of v⁴ has no standard error, and ⟨v⁶⟩ has none
        // (s < 13) or does not exist (s < 7): a2, kurtosis and a3 are not measured,
        // and the report says why.
        for name in ["a2", "kurtosis", "a3"] {
            let why = r.not_measured.get(name).cloned().unwrap_or_default();
            println!("  μ = U[{lo}, {hi}], s = {root:.3}: {name}: {why}");
            assert!(r.observables[name].mean.is_nan() && why.contains("diverges"), "{name} of a tail |v|^(−{root:.2}) must not be reported");
        }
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
            "FINDING μ = U[0.2, 1.7], N = {n}: no root of F(s) = 1 above 3; Hill(|c| > t) = [{}]; kurtosis {:.3} ± {:.3} (the error bar is not trustworthy: the fourth moment's variance diverges for tails this heavy); energy drift {:+.4}/collision",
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
            let window = |lo, hi| granular::observe::tails::stretched_exponent(h, lo, hi).map(|(e, _, _)| format!("{:.3} ± {:.3}", e.mean, e.stderr)).unwrap_or("-".into());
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
        // An unreliable estimate is clamped to the replica scatter: the ratio could not
        // exceed 1, and the check would be one-sided.
        assert!(e.reliable, "{name}: the error estimate is flagged unreliable");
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

/// (e) The balancing R*: with the instantaneous v0 the model is scale invariant and
/// the temperature drifts unless R = R*, where heating and cooling balance (PHYSICS.md
/// §4). For α0 = 0.85 and 0.9 and both velocity scales: the drift per collision at
/// four R around R*, a weighted straight line, its zero R* with error; kurtosis and
/// ν at R* printed. Asserted: R*(rms) = 2 R*(thermal) (in 1D v0² differs by 2, which
/// is R ↔ 2R, exactly), within 3σ; and the fixed-v0 variant at R = R*(thermal),
/// v0 = 1 settles where 2T = v0² (so that its g̃ is the instantaneous one at R*), with
/// the kurtosis of the instantaneous model at R*.
#[test]
fn balancing_r_star() {
    let r_star = |alpha0: f64, scale: &str, grid: [f64; 4], seed: u64| -> (f64, f64) {
        let (root, se, points) = balancing_r(alpha0, scale, &grid, (10_000, 4, 200), seed);
        println!("  α0 = {alpha0}, {scale}: (R, drift ± error) = {:?}", points.iter().map(|p| format!("{}: {:+.4} ± {:.4}", p.0, p.1, p.2)).collect::<Vec<_>>());
        (root, se)
    };
    for (k, alpha0) in [0.85, 0.9].into_iter().enumerate() {
        let seed = 100 + 20 * k as u64;
        let thermal = r_star(alpha0, "thermal", [3.2, 3.4, 3.6, 3.8], seed);
        let rms = r_star(alpha0, "rms", [6.4, 6.8, 7.2, 7.6], seed + 10);
        let at = run(&scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {}", thermal.0), 10_000, 4, 200, seed + 5, &["sampling.c_max=10"]));
        let kurt = at.observables["kurtosis"];
        let nu = at.observables["stretched_exponent"];
        println!(
            "FINDING α0 = {alpha0}: R* = {:.3} ± {:.3} (v0² = 2T), {:.3} ± {:.3} (v0² = ⟨v²⟩); at R*: kurtosis {:.4} ± {:.4}, ν {:.3} ± {:.3}; the paper's range is 2 ≤ R ≤ 4",
            thermal.0, thermal.1, rms.0, rms.1, kurt.mean, kurt.stderr, nu.mean, nu.stderr
        );
        let combined = (rms.1 * rms.1 / 4.0 + thermal.1 * thermal.1).sqrt();
        check(&format!("α0 = {alpha0}: R*(rms)/2 − R*(thermal)"), rms.0 / 2.0 - thermal.0, combined, 0.0, 3.0, 0.0);
        if k == 0 {
            let fixed = run(&scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {}\nv0 = 1.0", thermal.0), 10_000, 4, 200, seed + 6, &["sampling.c_max=10"]));
            let tr = fixed.trajectory.as_ref().unwrap();
            let half = tr.temperature.len() / 2;
            let t_ss = tr.temperature[half..].iter().sum::<f64>() / (tr.temperature.len() - half) as f64;
            let t_se = tr.temperature_stderr[half..].iter().map(|s| s.unwrap()).sum::<f64>() / (tr.temperature.len() - half) as f64;
            // T_ss = (v0²/2)·R_used/R*_true: the error of R* moves it by 0.5·σ(R*)/R*.
            check("fixed v0 = 1 at R*: steady T (2T = v0²)", t_ss, t_se, 0.5, 3.0, 3.0 * 0.5 * thermal.1 / thermal.0);
            let kf = fixed.observables["kurtosis"];
            let se = (kf.stderr * kf.stderr + kurt.stderr * kurt.stderr).sqrt();
            // dK/dR ≈ 0.35 (kurtosis 0.37 at R = 3, 0.72 at R = 4): the error of R* enters too.
            check("fixed v0 at R*: kurtosis vs instantaneous model at R*", kf.mean, se, kurt.mean, 3.0, 3.0 * 0.35 * thermal.1);
        }
    }
}
