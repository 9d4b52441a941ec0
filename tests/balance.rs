//! Stationary balance of the white-noise thermostat, d = 1, 2, 3 (PHYSICS.md §6):
//! no Haff cooling in the steady state.
//!
//! 1. Injection = dissipation exactly. In the centre-of-mass frame the kinetic
//!    energy of the centre of mass (growing by d·D/N per particle per unit time) is
//!    not available to collisions: expectation d·D(1 − 1/N). Tolerance 3σ, no
//!    allowance: the identity is exact.
//! 2. T = T_st computed with the measured a2, T_st = [2D/(c_d(1−α²)(1 + 3a2/16))]^(2/3),
//!    times the finite-N factor ((N−1)/N)^(5/3) of the centre-of-mass frame: only
//!    (N−1)/N of the injection reaches internal motion, and the mean squared
//!    relative velocity over pairs is 2dT·N/(N−1) (Σ_{i<j}|u_i − u_j|² = NΣ|u_i|²
//!    when Σu_i = 0), so T_eff^(3/2) = T_st^(3/2)(N−1)/N with T = T_eff(N−1)/N.
//!    The cooling rate is truncated at first order in the Sonine expansion; the
//!    neglected terms (a2², a3) change ζ by ≲ 10⁻³ relatively at |a2| ≲ 0.05, hence
//!    T by ≲ 0.07 %: allowance 0.1 % of T_st.

mod common;
use common::{check, run, thermostat};
use granular::theory;

fn balance(d: usize, alpha: f64, seed: u64) {
    let scene = thermostat(d, alpha, 10_000, 4, 200, seed);
    let report = run(&scene);
    println!("d = {d}, α = {alpha}: {} collisions in {:.2} s", report.collisions, report.wall_seconds);
    let o = &report.observables;
    let n = scene.particles as f64;
    let diss = o["dissipation_rate"];
    check(&format!("d={d} dissipation rate"), diss.mean, diss.stderr, d as f64 * (1.0 - 1.0 / n), 3.0, 0.0);
    let a2 = o["a2"].mean;
    let t_st = theory::stationary_temperature(1.0, alpha, d, 1.0, a2) * ((n - 1.0) / n).powf(5.0 / 3.0);
    let t = o["temperature"];
    check(&format!("d={d} temperature vs T_st(measured a2 = {a2:.4})"), t.mean, t.stderr, t_st, 3.0, 1e-3 * t_st);
}

#[test]
fn balance_1d() {
    balance(1, 0.8, 11);
}

#[test]
fn balance_2d() {
    balance(2, 0.8, 12);
}

#[test]
fn balance_3d() {
    balance(3, 0.8, 13);
}

/// Error bars must match the scatter of independent replicas: with R = 16 the
/// ratio scatter/stderr has 15 degrees of freedom and lies in [0.55, 1.48] with 99 %
/// probability (χ² quantiles). Near α = 1 (slow energy relaxation) is where a naive
/// estimate fails.
#[test]
fn error_bars_match_replica_scatter() {
    // 1000 snapshots: the run must be longer than 20 τ_int (τ_T ≈ 25) for a reliable estimate.
    let scene = thermostat(2, 0.95, 4_000, 16, 1000, 14);
    let report = run(&scene);
    for name in ["temperature", "dissipation_rate", "a2"] {
        let e = report.observables[name];
        assert!(e.reliable, "{name}: the error estimate is flagged unreliable (then it is clamped and the check one-sided)");
        let ratio = e.stderr_between_replicas.unwrap() / e.stderr;
        println!(
            "{name}: stderr {:.6}, replica scatter {:.6}, ratio {ratio:.3} (99 % band [0.55, 1.48]), τ_int {:.2}, window {}",
            e.stderr,
            e.stderr_between_replicas.unwrap(),
            e.tau_int,
            e.window
        );
        assert!((0.55..=1.48).contains(&ratio), "{name}: error bar does not match the replica scatter");
    }
}
