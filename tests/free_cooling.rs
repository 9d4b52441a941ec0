//! Free cooling (homogeneous cooling state), PHYSICS.md §5–6.
//!
//! 1. Haff's law T(t) = T0/(1 + ζ0 (t − t0)/2)², ζ0 = c_d(1−α²)(1 + 3a2/16)·n√T0,
//!    with a2 the measured HCS value, from the end of a 5-collision warm-up (the
//!    shape relaxes from the initial Maxwellian within a few collisions) over 25
//!    collisions per particle, at every snapshot. Tolerance per point: 3σ (replica
//!    scatter of T) + allowance: the cooling rate is truncated at first Sonine order
//!    (relative error ≲ 10⁻³, which moves T by at most 2 × 10⁻³ relatively) plus the
//!    propagated error of a2.
//! 2. The HCS a2 and a3 against the second Sonine approximation (quadratic version,
//!    `theory::sonine`), 3σ + the theory's truncation estimate (the move when a4 is
//!    admitted plus that of the quadratic terms) + 2/N (finite N). It replaces the
//!    first Sonine formula of van Noije & Ernst with its calibrated allowance of
//!    30 % + 0.002: at d = 2, α = 0.8 this code and the independent C reference
//!    find −0.0260 ± 0.0004 against −0.0219 there (verification/README.md), and
//!    the second Sonine a2 is −0.0255 ± 0.0007 (truncation).
//! 3. The measured reduced cooling rate ζ/(n√T) against c_d(1−α²)(1 + 3a2/16) with the
//!    measured a2: 3σ + 10⁻³ relative (first Sonine truncation of ζ).

mod common;
use common::{check, free_cooling, run};
use granular::theory;

fn hcs(d: usize, alpha: f64, seed: u64) {
    let n = 10_000;
    let scene = free_cooling(d, alpha, n, 8, 50, seed, 5.0);
    let report = run(&scene);
    let o = &report.observables;
    let a2 = o["a2"];
    let tr = report.trajectory.as_ref().unwrap();
    println!("d={d} α={alpha}: {} collisions in {:.2} s, T from {:.4} to {:.3e}", report.collisions, report.wall_seconds, tr.temperature[0], tr.temperature.last().unwrap());

    let second = theory::sonine::second_with_truncation(alpha, d, theory::sonine::State::Cooling);
    let a3 = o["a3"];
    for (name, e, expected, truncation) in [("a2", a2, second.a2, second.a2_truncation), ("a3", a3, second.a3, second.a3_truncation)] {
        check(&format!("d={d} α={alpha} HCS {name} vs second Sonine (truncation {truncation:.6})"), e.mean, e.stderr, expected, 3.0, truncation + 2.0 / n as f64);
    }

    let zeta = theory::reduced_cooling_rate(alpha, d, a2.mean);
    let z = o["reduced_cooling_rate"];
    check(&format!("d={d} α={alpha} ζ/(n√T) vs c_d(1−α²)(1+3a2/16)"), z.mean, z.stderr, zeta, 3.0, 1e-3 * zeta);

    let (t0, temp0) = (tr.time[0], tr.temperature[0]);
    let zeta0 = zeta * temp0.sqrt();
    let zeta_error = theory::cooling_constant(d) * (1.0 - alpha * alpha) * 3.0 / 16.0 * a2.stderr / zeta;
    let mut worst: f64 = 0.0;
    for k in 1..tr.time.len() {
        let x = 0.5 * zeta0 * (tr.time[k] - t0);
        let haff = temp0 / ((1.0 + x) * (1.0 + x));
        let lever = 2.0 * x / (1.0 + x);
        let allowance = haff * lever * (1e-3 + 3.0 * zeta_error);
        let se = tr.temperature_stderr[k].unwrap();
        let dev = (tr.temperature[k] - haff).abs() / (3.0 * se + allowance);
        worst = worst.max(dev);
        if k % 10 == 0 || dev > 1.0 {
            println!(
                "  snapshot {k}: t = {:.3}, T = {:.6e} ± {:.2e}, Haff {:.6e}, |Δ|/tolerance = {dev:.2}",
                tr.time[k], tr.temperature[k], se, haff
            );
        }
    }
    println!("{} d={d} α={alpha} Haff's law: worst |Δ|/tolerance over {} snapshots = {worst:.2}", if worst <= 1.0 { "PASS" } else { "FAIL" }, tr.time.len() - 1);
    assert!(worst <= 1.0, "T(t) departs from Haff's law");
}

#[test]
fn haff_2d() {
    hcs(2, 0.8, 21);
}

#[test]
fn haff_3d() {
    hcs(3, 0.9, 22);
}
