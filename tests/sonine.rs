//! Sonine a2 of the white-noise steady state against van Noije & Ernst (1998):
//! a2 = 16(1−α)(1−2α²)/(73 + 56d − 24dα − 105α + 30(1−α)α²) (PHYSICS.md §6).
//!
//! Tolerance: 3σ + allowance, allowance = 0.0025 + 2/N for d = 2, 3 (at d = 2,
//! α = 0.8 this is the engine's first acceptance check, with the balance of
//! tests/balance.rs):
//! - the first Sonine approximation neglects a3, … and the a2² terms. This code's
//!   high-precision runs and the independent C reference (verification/README.md)
//!   find the true a2 below the formula by 0.0005–0.002 everywhere in
//!   0.3 ≤ α ≤ 0.95 in d = 2, 3 (−0.0150 ± 0.0001 against −0.0135 at d = 2, α = 0.8);
//!   an absolute allowance is used because the deviation does not vanish where the
//!   formula does (α = 1/√2). This allowance is calibrated, not derived: a second
//!   Sonine theory would replace it;
//! - finite N biases a2 by about −(1 to 1.7)/N (PHYSICS.md §8).
//!
//! In d = 1 the approximation is poor (PHYSICS.md §6): the values are printed, and
//! only the sign is asserted (5σ).

mod common;
use common::{check, run, thermostat};
use granular::theory;

const N: usize = 10_000;

fn measure(d: usize, alpha: f64, seed: u64) -> (f64, f64) {
    let report = run(&thermostat(d, alpha, N, 4, 200, seed));
    let a2 = report.observables["a2"];
    (a2.mean, a2.stderr)
}

fn sonine_scan(d: usize) {
    for (k, alpha) in [0.3, 0.5, 0.6, 0.8, 0.9, 0.95].into_iter().enumerate() {
        let (a2, se) = measure(d, alpha, 100 * d as u64 + k as u64);
        check(&format!("d={d} α={alpha} a2"), a2, se, theory::a2_heated(alpha, d), 3.0, 0.0025 + 2.0 / N as f64);
    }
}

#[test]
fn sonine_a2_2d() {
    sonine_scan(2);
}

#[test]
fn sonine_a2_3d() {
    sonine_scan(3);
}

#[test]
fn sonine_a2_1d_reported() {
    for (k, alpha) in [0.3, 0.5, 0.8, 0.9].into_iter().enumerate() {
        let (a2, se) = measure(1, alpha, 300 + k as u64);
        let sne = theory::a2_heated(alpha, 1);
        println!(
            "REPORT d=1 α={alpha} a2: measured {a2:.5} ± {se:.5}, first Sonine {sne:.5}, Δ = {:+.5} ({:+.1}σ): not asserted, the approximation is poor in 1D",
            a2 - sne,
            (a2 - sne) / se
        );
        assert!(a2.signum() == sne.signum() && a2.abs() > 5.0 * se, "d=1 α={alpha}: sign of a2");
    }
}
