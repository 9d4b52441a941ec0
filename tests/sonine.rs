//! a2 and a3 of the white-noise steady state against the second Sonine
//! approximation (`theory::sonine`: f = φ(1 + a2S2 + a3S3), quadratic version; its
//! collisional moments by quadrature, checked there against the closed forms and
//! by Monte Carlo).
//!
//! Tolerance: kσ + allowance (k = 3 at the precise budget, 4 in the scan: see
//! `scan`), with nothing fitted to simulations:
//! - the theory's own truncation estimate (`sonine::second_with_truncation`): the
//!   move of a2 (a3) when a4 is admitted, plus the move due to the quadratic terms;
//! - finite N: 2/N (a2 is biased by −(1 to 1.7)/N, PHYSICS.md §8; the same bound
//!   is assumed for a3, whose bias is not known separately).
//!
//! The first Sonine formula of van Noije & Ernst (checked in `theory::sonine`) is
//! no longer the expectation: it misses the measured a2 by 10–20 % (0.0015 at
//! d = 2, α = 0.8), which the calibrated allowance of 0.0025 used to cover.
//!
//! The mutation check: the engine run at an α perturbed so that the second Sonine
//! a2 changes by 5 % (d = 2 near α = 0.8) must fail the same check at the budget
//! of `precise_2d_alpha_0_8`, and the unperturbed run must pass it.

mod common;
use common::{check, run, thermostat, within};
use granular::theory::sonine::{second_with_truncation, State};

const N: usize = 10_000;

fn measure(d: usize, alpha: f64, n: usize, replicas: usize, samples: usize, seed: u64) -> (granular::observe::Estimate, granular::observe::Estimate) {
    let report = run(&thermostat(d, alpha, n, replicas, samples, seed));
    (report.observables["a2"], report.observables["a3"])
}

/// Whether a2 and a3 at `alpha_run` pass the second Sonine check of `alpha_theory`
/// at k standard errors.
fn second_sonine(d: usize, alpha_theory: f64, alpha_run: f64, k: f64, (n, replicas, samples): (usize, usize, usize), seed: u64, assert: bool) -> bool {
    let (a2, a3) = measure(d, alpha_run, n, replicas, samples, seed);
    let t = second_with_truncation(alpha_theory, d, State::Heated);
    let finite_n = 2.0 / n as f64;
    let cases = [("a2", a2, t.a2, t.a2_truncation), ("a3", a3, t.a3, t.a3_truncation)];
    let mut all = true;
    for (name, e, expected, truncation) in cases {
        let label = format!("d={d} α={alpha_run} {name} vs second Sonine at α={alpha_theory} (truncation {truncation:.6}, finite N {finite_n:.6})");
        if assert {
            check(&label, e.mean, e.stderr, expected, k, truncation + finite_n);
        } else {
            all &= within(&label, e.mean, e.stderr, expected, k, truncation + finite_n);
        }
    }
    all
}

/// The scan: N = 10⁴, 4 replicas, 400 snapshots (200 collisions per particle) at
/// 4σ: the autocorrelation-corrected error of so short a run is itself uncertain
/// (six seeds at d = 2, α = 0.9 and 200 snapshots quoted 0.42–1.01·10⁻³ against a
/// scatter of 0.6·10⁻³ between them).
fn scan(d: usize) {
    for (k, alpha) in [0.3, 0.5, 0.6, 0.8, 0.9, 0.95].into_iter().enumerate() {
        second_sonine(d, alpha, alpha, 4.0, (N, 4, 400), 100 * d as u64 + k as u64, true);
    }
}

#[test]
fn second_sonine_1d() {
    scan(1);
}

#[test]
fn second_sonine_2d() {
    scan(2);
}

#[test]
fn second_sonine_3d() {
    scan(3);
}

/// The budget at which a 5 % change of a2 is resolved: N = 2·10⁴, 8 replicas,
/// 3200 snapshots (σ(a2) ≈ 9·10⁻⁵ against a tolerance of about 5·10⁻⁴).
const PRECISE: (usize, usize, usize) = (20_000, 8, 3200);

#[test]
fn precise_2d_alpha_0_8() {
    second_sonine(2, 0.8, 0.8, 3.0, PRECISE, 801, true);
}

/// The mutation check: a2 of the second Sonine approximation at α' is 5 % more
/// negative than at α = 0.8 (found by bisection on the theory); the engine run
/// at α' must fail the check made for α = 0.8.
#[test]
fn a_five_percent_change_of_a2_is_caught() {
    let target = 1.05 * second_with_truncation(0.8, 2, State::Heated).a2;
    let (mut lo, mut hi) = (0.8, 0.9);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if second_with_truncation(mid, 2, State::Heated).a2 > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mutated = 0.5 * (lo + hi);
    println!("α' = {mutated:.5}: second Sonine a2 {:.6} against {:.6} at α = 0.8 (5 %)", second_with_truncation(mutated, 2, State::Heated).a2, target / 1.05);
    let caught = !second_sonine(2, 0.8, mutated, 3.0, PRECISE, 801, false);
    println!("{} the mutated engine (α = {mutated:.5} for α = 0.8) fails the second Sonine check", if caught { "PASS" } else { "FAIL" });
    assert!(caught, "a 5 % change of a2 passed the check");
}
