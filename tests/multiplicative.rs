//! Multiplicative driving D(v) = D0|v|^(2δ) (PHYSICS.md §5; forcing::multiplicative):
//! δ = 0 against the white-noise thermostat, the energy identity in d = 1, 2, 3, the
//! step error that vanishes at δ = 0 and is measured and extrapolated at δ = 0.6, and
//! the runaway at 2δ ≥ 3. Every statistical check prints PASS/FAIL with measured ±
//! stderr, expectation and tolerance k·σ + allowance (tests/common).

mod common;
use common::{check, granular, run};
use granular::studies::built_in;

fn multiplicative(d: usize, alpha: f64, delta: f64, step: f64, size: (usize, usize, usize), seed: u64) -> granular::Scene {
    let (n, r, samples) = size;
    let mut s = built_in(
        d,
        &format!("rule = \"constant\"\nalpha = {alpha}"),
        &format!("kind = \"multiplicative\"\nstrength = 1.0\ndelta = {delta}\nstep = {step}"),
        n,
        r,
        samples,
        seed,
        30.0,
    );
    s.initial_temperature = None;
    s
}

/// |a − b| ≤ 4√(σa² + σb²) for independent runs.
fn same(label: &str, a: granular::observe::Estimate, b: granular::observe::Estimate) {
    check(label, a.mean - b.mean, (a.stderr * a.stderr + b.stderr * b.stderr).sqrt(), 0.0, 4.0, 0.0);
}

/// δ = 0 is the white-noise thermostat of strength D0 (independent seeds, 4σ, no
/// allowance: the scheme is exact there), in 2D at α = 0.8.
#[test]
fn delta_zero_is_white_noise() {
    let size = (5_000, 4, 300);
    let m = run(&multiplicative(2, 0.8, 0.0, 0.02, size, 1));
    let mut w = built_in(2, "rule = \"constant\"\nalpha = 0.8", "kind = \"white-noise\"\nstrength = 1.0", size.0, size.1, size.2, 2, 30.0);
    w.initial_temperature = None;
    let w = run(&w);
    for name in ["temperature", "a2", "kurtosis", "dissipation_rate"] {
        same(&format!("δ = 0 multiplicative − white noise: {name}"), m.observables[name], w.observables[name]);
    }
    // The measured injection of the kicks is d·D0 here.
    let inj = m.observables["injection_rate"];
    check("δ = 0: injection measured from the kicks", inj.mean, inj.stderr, 2.0, 4.0, 0.0);
}

/// The energy identity in the steady state, d = 1, 2, 3 at δ = 0.6, α = 0.9:
/// (a) the injection measured from the kicks equals d·D0⟨|v|^(2δ)⟩ of the snapshots
/// (Itô: each sub-step adds 2dD0|v|^(2δ)h to E|v|² in expectation; the two estimates
/// differ by O(step) in how they sample the state, allowance 1 % of the injection);
/// (b) dissipation = (1 − 1/N) × injection (the centre of mass takes 1/N of it),
/// exact, 4σ. Errors of the two sides are added in quadrature (they are positively
/// correlated, so this is conservative).
#[test]
fn energy_identity() {
    for d in 1..=3 {
        let scene = multiplicative(d, 0.9, 0.6, 0.02, (4_000, 4, 300), 10 + d as u64);
        let r = run(&scene);
        let (inj, moment, diss) = (r.observables["injection_rate"], r.observables["injection_moment"], r.observables["dissipation_rate"]);
        let n = scene.particles as f64;
        check(
            &format!("d={d} injection from kicks − d·D0⟨|v|^(2δ)⟩"),
            inj.mean - moment.mean,
            (inj.stderr.powi(2) + moment.stderr.powi(2)).sqrt(),
            0.0,
            4.0,
            0.01 * moment.mean,
        );
        check(
            &format!("d={d} dissipation − (1 − 1/N)·injection"),
            diss.mean - (1.0 - 1.0 / n) * inj.mean,
            (diss.stderr.powi(2) + inj.stderr.powi(2)).sqrt(),
            0.0,
            4.0,
            0.0,
        );
    }
}

/// The step error: at δ = 0 it vanishes (steps 1.0 and 0.01 agree, 4σ: the scheme is
/// exact); at δ = 0.6 the ladder 0.08 → 0.01 is fitted by v0 + b·step, the
/// extrapolation is finite with an error, and the fit is consistent (χ²/dof < 4).
#[test]
fn step_error_vanishes_at_delta_zero_and_is_extrapolated() {
    let coarse = run(&multiplicative(2, 0.8, 0.0, 1.0, (4_000, 4, 300), 20));
    let fine = run(&multiplicative(2, 0.8, 0.0, 0.01, (4_000, 4, 300), 21));
    for name in ["temperature", "kurtosis"] {
        same(&format!("δ = 0: step 1 − step 0.01: {name}"), coarse.observables[name], fine.observables[name]);
    }
    let scene = multiplicative(2, 0.9, 0.6, 0.08, (3_000, 4, 200), 22);
    let c = granular::converge::converge_step(&scene, "kurtosis", 4, &|_| {}).unwrap();
    print!("{}", c.summary());
    let x = c.step_extrapolation.expect("four rungs give a fit");
    assert!(x.value.is_finite() && x.stderr > 0.0);
    assert!(x.chi2 / (x.dof.max(1) as f64) < 4.0, "the linear step law does not fit: χ² = {} for {} dof", x.chi2, x.dof);
    println!("PASS δ = 0.6 kurtosis at step → 0: {:.4} ± {:.4}; slope b = {:.3} ± {:.3}", x.value, x.stderr, x.slope, x.slope_stderr);
}

/// 2δ ≥ 3: the injection outgrows the collisional loss at high speed and the energy
/// runs away; `run` stops with exit status 3 and a one-line "no steady state".
/// Here it runs away in the warm-up, so nothing was measured and no report is
/// written (tests/extreme.rs covers a stop after snapshots, which writes them).
#[test]
fn runaway_is_reported() {
    let dir = common::scratch("multiplicative", "runaway");
    let path = dir.join("runaway.toml");
    std::fs::write(
        &path,
        "dimension = 2\nparticles = 500\n[collision]\nrule = \"constant\"\nalpha = 0.9\n[forcing]\nkind = \"multiplicative\"\nstrength = 1.0\ndelta = 1.6\n[sampling]\nwarmup = 2000.0\nsamples = 10\n",
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = granular(&["run", path.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{}", stderr.trim_end());
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("no steady state") && stderr.contains("2δ = 3.2") && stderr.contains("nothing was measured"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1);
    assert!(!out_dir.join("report.json").exists());
}

/// The tail. The fast-particle balance D0 v^(2δ) P'' ≈ nβ_d v P gives
/// ln P ~ −v^m with m = (3 − 2δ)/2 far out (forcing::multiplicative), 0.9 at δ = 0.6:
/// fatter than the core's Gaussian (2) and than the white noise's 3/2. What can be
/// asserted at reachable depths is the direction: the local exponent of −ln P(c_x)
/// falls with depth, from near 2 at the core towards m; the measured local exponent
/// over the deepest decade is printed beside m as a finding (the asymptote lies far
/// beyond any histogram).
#[test]
fn tail_exponent_falls_towards_the_balance_estimate() {
    let mut scene = multiplicative(2, 0.9, 0.6, 0.02, (20_000, 4, 600), 30);
    scene.sampling.c_max = 8.0;
    scene.sampling.bins = 160;
    let r = run(&scene);
    let h = &r.histograms["c_x"];
    let fit = |lo: f64, hi: f64| granular::observe::tails::stretched_exponent(h, lo, hi);
    let (shallow, _, _) = fit(1e-2, 0.5).expect("the core is always resolved");
    let (deep, bins, deepest) = fit(1e-5, 1e-3).expect("three decades down at this budget");
    let m = granular::theory::multiplicative_tail_exponent(0.6);
    println!(
        "FINDING δ = 0.6, α = 0.9: local exponent {:.3} ± {:.3} over 10⁻²–0.5 P(0), {:.3} ± {:.3} over 10⁻⁵–10⁻³ ({bins} bins, down to {deepest:.1e}); balance estimate for the far tail m = (3 − 2δ)/2 = {m}",
        shallow.mean, shallow.stderr, deep.mean, deep.stderr
    );
    let se = (shallow.stderr.powi(2) + deep.stderr.powi(2)).sqrt();
    let drop = shallow.mean - deep.mean;
    let pass = drop > 3.0 * se;
    println!("{} local exponent falls with depth: shallow − deep = {drop:.4} ± {se:.4}, required > 3σ = {:.4}", if pass { "PASS" } else { "FAIL" }, 3.0 * se);
    assert!(pass);
    assert!(deep.mean > m, "the local exponent is already below the asymptotic {m}: {}", deep.mean);
}
