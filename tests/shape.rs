//! Shape of the rescaled distribution P(c_x), c_x = v_x/√(2T), and its invariance.
//!
//! 1. Scale invariance (claim 12 of PHYSICS.md §7): the thermostat at D = 1 and at
//!    D = 1000 (T_st 100 times larger, time 10 times faster) gives the same rescaled
//!    histogram and a2. Independent seeds, so that the comparison is honest: χ² of
//!    the bin differences over bins with P > 10⁻³ (errors of both runs), p-value
//!    printed, asserted p > 0.001; a2 equal within 3σ of the difference. No
//!    allowance: the invariance is exact.
//! 2. The first-Sonine marginal P(c) = π^(−1/2) e^(−c²)[1 + a2(c⁴/2 − 3c²/2 + 3/8)]
//!    with the measured a2, averaged over each bin (Simpson), against the 2D
//!    histogram at α = 0.8: χ² over bins with P > 10⁻³, p-value printed. The
//!    marginal neglects a3, …: at this precision the p-value is a finding, and the
//!    assertion is that the Sonine form is closer than the Gaussian.

mod common;
use common::{run, thermostat};
use granular::theory;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// χ² over bins where both densities exceed `floor`, with its p-value.
fn chi2(a: &[f64], ea: &[f64], b: &[f64], eb: &[f64], floor: f64) -> (f64, usize, f64) {
    let mut chi2 = 0.0;
    let mut bins = 0;
    for k in 0..a.len() {
        if a[k] > floor && b[k] > floor {
            chi2 += (a[k] - b[k]).powi(2) / (ea[k] * ea[k] + eb[k] * eb[k]);
            bins += 1;
        }
    }
    (chi2, bins, 1.0 - ChiSquared::new(bins as f64).unwrap().cdf(chi2))
}

#[test]
fn rescaled_statistics_do_not_depend_on_the_noise_strength() {
    let one = thermostat(2, 0.8, 10_000, 4, 200, 31);
    let mut thousand = thermostat(2, 0.8, 10_000, 4, 200, 32);
    thousand.forcing = granular::scene::ForcingSpec::WhiteNoise { strength: Some(1000.0), on: Default::default(), rotational_strength: None };
    let (r1, r2) = (run(&one), run(&thousand));
    println!(
        "T: {:.5} at D = 1, {:.5} at D = 1000 (ratio {:.3}, expected 1000^(2/3) = 100)",
        r1.observables["temperature"].mean,
        r2.observables["temperature"].mean,
        r2.observables["temperature"].mean / r1.observables["temperature"].mean
    );
    let (a, b) = (r1.observables["a2"], r2.observables["a2"]);
    let se = (a.stderr * a.stderr + b.stderr * b.stderr).sqrt();
    println!("a2: {:.5} ± {:.5} (D = 1) and {:.5} ± {:.5} (D = 1000): Δ = {:.1}σ", a.mean, a.stderr, b.mean, b.stderr, (a.mean - b.mean) / se);
    assert!((a.mean - b.mean).abs() < 3.0 * se);
    let (h1, h2) = (&r1.histograms["c_x"], &r2.histograms["c_x"]);
    let (c2, bins, p) = chi2(&h1.density, &h1.stderr, &h2.density, &h2.stderr, 1e-3);
    println!("histograms D = 1 vs D = 1000: χ² = {c2:.1} over {bins} bins, p = {p:.3}");
    assert!(p > 1e-3, "the rescaled histogram depends on D");
}

/// Simpson average of f over [a, b].
fn bin_average(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    theory::simpson(f, a, b, 8) / (b - a)
}

#[test]
fn histogram_against_first_sonine_marginal() {
    let report = run(&thermostat(2, 0.8, 10_000, 4, 200, 33));
    let a2 = report.observables["a2"].mean;
    let h = &report.histograms["c_x"];
    let edges = &h.edges;
    let sonine: Vec<f64> = (0..h.density.len()).map(|k| bin_average(|c| theory::sonine_marginal(c, a2), edges[k], edges[k + 1])).collect();
    let gauss: Vec<f64> = (0..h.density.len()).map(|k| bin_average(theory::gaussian_marginal, edges[k], edges[k + 1])).collect();
    let zero = vec![0.0; sonine.len()];
    let (c_s, bins, p_s) = chi2(&h.density, &h.stderr, &sonine, &zero, 1e-3);
    let (c_g, _, p_g) = chi2(&h.density, &h.stderr, &gauss, &zero, 1e-3);
    println!("FINDING 2D α=0.8, a2 = {a2:.5}: first-Sonine marginal χ² = {c_s:.1} over {bins} bins (p = {p_s:.3e}); Gaussian χ² = {c_g:.1} (p = {p_g:.3e})");
    for k in (0..h.density.len()).step_by(5).filter(|&k| h.density[k] > 1e-4) {
        println!(
            "  c ∈ [{:+.1}, {:+.1}): P = {:.5} ± {:.5}, Sonine {:.5} ({:+.1}σ), Gauss {:.5} ({:+.1}σ)",
            edges[k],
            edges[k + 1],
            h.density[k],
            h.stderr[k],
            sonine[k],
            (h.density[k] - sonine[k]) / h.stderr[k],
            gauss[k],
            (h.density[k] - gauss[k]) / h.stderr[k]
        );
    }
    assert!(c_s < c_g, "the first-Sonine marginal must describe the histogram better than the Gaussian");
}
