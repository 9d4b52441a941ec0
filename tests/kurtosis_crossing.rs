//! The kurtosis sign change (PHYSICS.md §6, claim 2 of §7): within the first Sonine
//! approximation a2 vanishes at α0 = 1/√2 in every dimension, negative above.
//!
//! For d = 1, 2, 3: a2 at six α around 1/√2, a weighted parabola
//! a2 = c0 + c1 u + c2 u², u = α − 1/√2 (a straight line is not enough at the
//! precision of the full report: its χ² reached 22 for 5 dof in d = 3), the
//! crossing α* with its error (delta method) and 95 % interval, and the verdict
//! whether 1/√2 lies inside. Whether the exact crossing is 1/√2 is a finding,
//! printed, not asserted. Asserted: the sign of a2 at α = 0.65 (positive) and 0.76
//! (negative), each by ≥ 5σ; a2 falling through zero (slope at the root negative by
//! ≥ 5σ); a parabola that describes the points (χ² below its 99.9 % quantile).

mod common;
use common::{run, thermostat};
use granular::observe::fit::quadratic_fit;

const ALPHAS: [f64; 6] = [0.66, 0.68, 0.70, 0.72, 0.74, 0.76];

fn crossing(d: usize) {
    let x0 = 0.5f64.sqrt();
    let (mut y, mut s) = (Vec::new(), Vec::new());
    for (k, alpha) in ALPHAS.iter().enumerate() {
        let a2 = run(&thermostat(d, *alpha, 10_000, 4, 400, 500 + 10 * d as u64 + k as u64)).observables["a2"];
        println!("d={d} α={alpha}: a2 = {:.5} ± {:.5}", a2.mean, a2.stderr);
        y.push(a2.mean);
        s.push(a2.stderr);
    }
    let fit = quadratic_fit(&ALPHAS, &y, &s, x0);
    let (root, se) = fit.root();
    let (slope, slope_se) = fit.slope_at(root);
    let inside = (root - x0).abs() <= 1.96 * se;
    println!(
        "FINDING d={d}: α* = {root:.4} ± {se:.4} (95 % interval [{:.4}, {:.4}]); 1/√2 = {x0:.4} is {} it ({:+.1}σ); slope at α* {slope:.4} ± {slope_se:.4}, χ² = {:.2} for {} dof",
        root - 1.96 * se,
        root + 1.96 * se,
        if inside { "inside" } else { "OUTSIDE" },
        (root - x0) / se,
        fit.chi2,
        fit.dof
    );
    // χ²(3 dof) exceeds 16.27 with probability 0.001.
    assert!(fit.chi2 < 16.27, "d={d}: a parabola does not describe a2(α) near the crossing");
    assert!(slope < 0.0 && slope.abs() > 5.0 * slope_se, "d={d}: a2 must fall through zero");

    for (alpha, sign) in [(0.65, 1.0), (0.76, -1.0)] {
        let a2 = run(&thermostat(d, alpha, 10_000, 4, 400, 600 + 10 * d as u64 + (alpha * 100.0) as u64)).observables["a2"];
        println!("d={d} α={alpha}: a2 = {:.5} ± {:.5} ({:+.1}σ)", a2.mean, a2.stderr, a2.mean / a2.stderr);
        assert!(sign * a2.mean > 5.0 * a2.stderr, "d={d}, α={alpha}: the sign of a2 is not established at 5σ");
    }
}

#[test]
fn crossing_1d() {
    crossing(1);
}

#[test]
fn crossing_2d() {
    crossing(2);
}

#[test]
fn crossing_3d() {
    crossing(3);
}
