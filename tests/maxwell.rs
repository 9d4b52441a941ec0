//! The inelastic Maxwell model against its exact solution (`theory::maxwell`), with
//! no allowance: every check is |measured − exact| ≤ 4σ, σ from the replicas'
//! series (moments) or from independent runs (cooling law, histograms). The
//! finite-N corrections of T_st and of the cooling law are derived and included;
//! the moments' O(1/N) (b = −2.6 ± 1.6, verification/reports/exact.md) is about 0.1σ
//! at the N used here. The checks are those of `granular report exact`
//! (`studies::exact`) at a small budget. Printed: PASS/FAIL, measured ± error,
//! exact, z.

mod common;

use granular::studies::exact::{self, Check};
use granular::theory::maxwell::one_d;
use granular::Report;

fn runs(scenes: &[granular::Scene]) -> Vec<Report> {
    scenes.iter().map(common::run).collect()
}

fn assert_all(checks: &[Check]) {
    for c in checks {
        println!("{}", c.line());
    }
    assert!(checks.iter().all(Check::passes), "an exact check failed");
}

/// Independent runs of one scene (seeds seed … seed + n − 1).
fn independent(scene: &granular::Scene, n: u64) -> Vec<Report> {
    runs(&(0..n).map(|k| {
        let mut s = scene.clone();
        s.seed += k;
        s
    }).collect::<Vec<_>>())
}

/// White noise: a2, a3 and T_st(N) in d = 1, 2, 3 at α = 0.2, 0.5, 0.8.
#[test]
fn heated_moments() {
    for d in 1..=3 {
        for (k, alpha) in [0.2, 0.5, 0.8].into_iter().enumerate() {
            let report = common::run(&exact::scene(d, alpha, true, 20_000, 2, 150, 1.0, 20.0, 300 + 10 * d as u64 + k as u64));
            assert_all(&exact::moment_checks(&report, alpha));
        }
    }
}

/// The cooling state: a2 (and a3 where ⟨c¹²⟩ is finite) in d = 2 at α = 0.7, 0.9
/// and d = 3 at α = 0.5, 0.9; in d = 1 the moments are reported as not measured,
/// with the reason.
#[test]
fn cooling_moments() {
    for (k, (d, alpha)) in [(2, 0.7), (2, 0.9), (3, 0.5), (3, 0.9)].into_iter().enumerate() {
        let report = common::run(&exact::scene(d, alpha, false, 20_000, 2, 150, 1.0, 40.0, 400 + k as u64));
        let checks = exact::moment_checks(&report, alpha);
        assert!(!checks.is_empty());
        assert_all(&checks);
    }
    let one = common::run(&exact::scene(1, 0.5, false, 2_000, 2, 20, 1.0, 10.0, 450));
    for name in ["a2", "a3", "kurtosis"] {
        let why = &one.not_measured[name];
        println!("d = 1 cooling state, {name}: not measured: {why}");
        assert!(one.observables[name].mean.is_nan() && why.contains("inelastic Maxwell model"));
    }
}

/// Free cooling in time: E[T̄_(k+1)/T̄_k] = q^m per interval, its time m/Λ and the decay
/// rate −Λ ln q, in d = 1, 2, 3 (12 independent runs each).
#[test]
fn cooling_law_in_time() {
    for (d, alpha, seed) in [(1, 0.5, 500), (2, 0.3, 520), (3, 0.8, 540)] {
        let reports = independent(&exact::scene(d, alpha, false, 2_000, 2, 40, 1.0, 10.0, seed), 12);
        assert_all(&exact::cooling_law(&reports, alpha));
    }
}

/// The 1D histograms of P(c_x) against the exact distributions (χ² with Box's
/// p-value over 12 independent runs) and their tails: the cooling state's Hill
/// estimates at each threshold against the exact Hill functional, the white-noise
/// tail rate against the exact bins'.
#[test]
fn one_dimensional_distributions() {
    let mut hcs = exact::scene(1, 0.5, false, 5_000, 2, 200, 1.0, exact::HCS_WARMUP, 600);
    let mut heated = exact::scene(1, 0.5, true, 5_000, 2, 200, 1.0, 20.0, 700);
    (hcs.sampling.bins, hcs.sampling.c_max) = (48, 6.0);
    (heated.sampling.bins, heated.sampling.c_max) = (48, 6.0);
    let hcs_runs = independent(&hcs, 12);
    let heated_runs = independent(&heated, 12);
    let density = one_d::HeatedDensity::new(0.5);
    for (name, t) in [
        ("cooling state (shape: scale fitted)", exact::histogram_test(&hcs_runs, &one_d::cooling_integral, 20, true, 6.0)),
        ("white noise", exact::histogram_test(&heated_runs, &|lo, hi| density.integral(lo, hi), 20, false, 6.0)),
    ] {
        println!("{} 1D {name}, α = 0.5, {}: scale {:.4} ± {:.4}, χ² = {:.1} over {} bins (Box's dof {:.1}), p = {:.4}, largest bin |z| = {:.2}", if t.p_value > 1e-3 { "PASS" } else { "FAIL" }, exact::MODEL, t.scale.0, t.scale.1, t.chi2, t.bins, t.effective, t.p_value, t.worst);
        assert!(t.p_value > 1e-3 && t.bins >= 20);
    }
    let mut tails = exact::hill_checks(&hcs_runs[0]);
    tails.push(exact::tail_rate_check(&heated_runs[0], 0.5, ((2.0, 2.5), (3.0, 3.5))));
    assert!(tails.len() >= 3);
    assert_all(&tails);
}

/// The mutation test: the engine at α·1.01 (α = 0.8: T_st and the cooling rate move
/// by 3.6 %), judged against the theory at α, fails the exact checks (T_st in 2D
/// white noise, the 2D cooling law); the same runs at α pass.
#[test]
fn one_percent_of_alpha_fails() {
    let alpha = 0.8;
    let mutated = alpha * 1.01;
    let heated = common::run(&exact::scene(2, mutated, true, 20_000, 2, 150, 1.0, 20.0, 800));
    let temperature: Vec<Check> = exact::moment_checks(&heated, alpha).into_iter().filter(|c| c.name.starts_with("T_st")).collect();
    for c in &temperature {
        println!("mutation (engine at α = {mutated}): {}", c.line());
    }
    assert!(temperature.iter().all(|c| !c.passes()), "a 1 % change of α passed the T_st check");
    let cooling = independent(&exact::scene(2, mutated, false, 2_000, 2, 40, 1.0, 10.0, 820), 12);
    let law = exact::cooling_law(&cooling, alpha);
    for c in &law {
        println!("mutation (engine at α = {mutated}): {}", c.line());
    }
    assert!(!law[0].passes() && !law[2].passes(), "a 1 % change of α passed the cooling law");
    // The unmutated runs of the same seeds pass.
    assert_all(&exact::moment_checks(&common::run(&exact::scene(2, alpha, true, 20_000, 2, 150, 1.0, 20.0, 800)), alpha));
}

/// The kernel's bad inputs: one line naming the key, exit 2.
#[test]
fn kernel_bad_input() {
    let base = "dimension = 2\nparticles = 100\n[collision]\nrule = \"RULE\"\nKEYS\n[forcing]\nFORCING\n";
    let cases = [
        ("constant", "alpha = 0.5\nkernel = \"soft\"", "kind = \"none\"", "collision"),
        ("constant", "alpha = 0.5\nfrequency = 2.0", "kind = \"none\"", "collision.frequency"),
        ("constant", "alpha = 0.5\nkernel = \"maxwell\"\nfrequency = -1.0", "kind = \"none\"", "collision.frequency"),
        ("correlated", "alpha0 = 0.85\nR = 3.0\nkernel = \"maxwell\"", "kind = \"none\"", "collision.kernel"),
        ("rough", "alpha_n = 0.7\nalpha_t = 0.0\nkernel = \"maxwell\"", "kind = \"none\"", "collision.kernel"),
        ("constant", "alpha = 0.5\nkernel = \"maxwell\"", "kind = \"multiplicative\"\nstrength = 1.0\ndelta = 0.6", "collision.kernel"),
    ];
    for (k, (rule, keys, forcing, key)) in cases.iter().enumerate() {
        let dir = common::scratch("maxwell", &format!("bad{k}"));
        let path = dir.join("scene.toml");
        std::fs::write(&path, base.replace("RULE", rule).replace("KEYS", keys).replace("FORCING", forcing)).unwrap();
        let out = common::granular(&["check", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        println!("{err}");
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1);
        assert!(err.contains(key), "{err}");
    }
}
