//! Analytic results the simulation is checked against (PHYSICS.md §6).
//!
//! This module depends on nothing but maths: an expectation is never computed by
//! the code it checks. Every function names its source.

pub mod maxwell;
pub mod quadrature;
pub mod rough;
pub mod sonine;

pub use rough::RoughMaxwellian;

use statrs::function::gamma::gamma;
use std::f64::consts::PI;

/// β_d = π^((d−1)/2)/Γ((d+1)/2): the angular integral of (ĝ·σ̂)⁺ (1, 2, π).
pub fn beta(d: usize) -> f64 {
    libm::pow(PI, (d as f64 - 1.0) / 2.0) / gamma((d as f64 + 1.0) / 2.0)
}

/// c_d = 2π^((d−1)/2)/(d Γ(d/2)) of the Maxwellian cooling rate (2/√π, √π, 4√π/3).
pub fn cooling_constant(d: usize) -> f64 {
    2.0 * libm::pow(PI, (d as f64 - 1.0) / 2.0) / (d as f64 * gamma(d as f64 / 2.0))
}

/// Why the homogeneous states of smooth particles with constant α (the white-noise
/// steady state, the homogeneous cooling state) have no Sonine coefficients at
/// (α, d), or `None`. Elastic rods (d = 1, α = 1) only exchange velocities: every
/// collisional moment μ_p vanishes, the moment equations read 0 = 0 and select no
/// state (the noise then drives any distribution, slowly, towards a Gaussian). The
/// α → 1 limits of the formulas (a2 → −16/159 heated, −16/63 cooling) are limits,
/// not values at α = 1; the quadrature there returns rounding noise (+1.96).
pub fn undetermined_state(alpha: f64, d: usize) -> Option<&'static str> {
    (d == 1 && alpha == 1.0).then_some(
        "elastic rods (d = 1, α = 1) only exchange velocities: every collisional moment vanishes, the moment equations read 0 = 0 and select no state; the α → 1 limit is not a value at α = 1",
    )
}

/// First-Sonine a2 of the white-noise steady state (van Noije & Ernst, Granular
/// Matter 1, 57, 1998): 16(1−α)(1−2α²) / (73 + 56d − 24dα − 105α + 30(1−α)α²).
/// In d = 1 the denominator is (1−α)(129 + 30α²): the factor (1−α) is cancelled so
/// that α = 1 gives the limit −16/159 instead of 0/0 (a limit: see
/// [`undetermined_state`]).
pub fn a2_heated(alpha: f64, d: usize) -> f64 {
    if d == 1 {
        return 16.0 * (1.0 - 2.0 * alpha * alpha) / (129.0 + 30.0 * alpha * alpha);
    }
    let d = d as f64;
    16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (73.0 + 56.0 * d - 24.0 * d * alpha - 105.0 * alpha + 30.0 * (1.0 - alpha) * alpha * alpha)
}

/// First-Sonine a2 of the homogeneous cooling state (van Noije & Ernst 1998):
/// 16(1−α)(1−2α²) / (9 + 24d − (41 − 8d)α + 30(1−α)α²).
/// In d = 1 the denominator is (1−α)(33 + 30α²), cancelled as for the thermostat.
pub fn a2_cooling(alpha: f64, d: usize) -> f64 {
    if d == 1 {
        return 16.0 * (1.0 - 2.0 * alpha * alpha) / (33.0 + 30.0 * alpha * alpha);
    }
    let d = d as f64;
    16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (9.0 + 24.0 * d - (41.0 - 8.0 * d) * alpha + 30.0 * (1.0 - alpha) * alpha * alpha)
}

/// ζ/(nσ^(d−1)√T) = c_d(1−α²)(1 + 3a2/16): the cooling rate with its first Sonine
/// correction (van Noije & Ernst 1998).
pub fn reduced_cooling_rate(alpha: f64, d: usize, a2: f64) -> f64 {
    cooling_constant(d) * (1.0 - alpha * alpha) * (1.0 + 3.0 * a2 / 16.0)
}

/// Stationary temperature of the white-noise thermostat from 2D = ζ(T)T:
/// T_st = [2D / (nσ^(d−1) c_d(1−α²)(1 + 3a2/16))]^(2/3).
pub fn stationary_temperature(strength: f64, alpha: f64, d: usize, density: f64, a2: f64) -> f64 {
    libm::pow(2.0 * strength / (density * reduced_cooling_rate(alpha, d, a2)), 2.0 / 3.0)
}

/// Stationary temperature of multiplicative driving D(v) = D0|v|^(2δ) in the
/// Maxwellian approximation (derived from PHYSICS.md §5–6): the injection
/// d·D0⟨|v|^(2δ)⟩, with ⟨|v|^(2δ)⟩ = (2T)^δ Γ(d/2 + δ)/Γ(d/2) for a Maxwellian,
/// balances the dissipation (d/2)c_d(1−α²)nσ^(d−1)T^(3/2), so
/// T^(3/2 − δ) = 2^(1+δ) D0 Γ(d/2+δ)/Γ(d/2) / (c_d(1−α²)nσ^(d−1)).
/// None for 2δ ≥ 3 (no steady state) or α = 1 (nothing dissipates). δ = 0 is the
/// white-noise T_st with a2 = 0.
pub fn multiplicative_stationary_temperature(strength: f64, delta: f64, alpha: f64, d: usize, density: f64) -> Option<f64> {
    if 2.0 * delta >= 3.0 || alpha >= 1.0 {
        return None;
    }
    let df = d as f64;
    let moment = gamma(df / 2.0 + delta) / gamma(df / 2.0);
    let t = libm::pow(2.0, 1.0 + delta) * strength * moment / (reduced_cooling_rate(alpha, d, 0.0) * density);
    Some(libm::pow(t, 1.0 / (1.5 - delta)))
}

/// The exponent m of the multiplicative-driving tail ln P ~ −v^m, m = (3 − 2δ)/2,
/// from the fast-particle balance D0 v^(2δ) P'' ≈ nβ_d v P (derived in
/// `forcing::multiplicative`; PHYSICS.md §5 marks it unverified).
pub fn multiplicative_tail_exponent(delta: f64) -> f64 {
    (3.0 - 2.0 * delta) / 2.0
}

/// Collision frequency per particle, ν = [2π^((d−1)/2)/Γ(d/2)] nσ^(d−1)√T (1 − a2/16)
/// (PHYSICS.md §6, derived; the Maxwellian value for a2 = 0).
pub fn collision_frequency(temperature: f64, d: usize, density: f64, a2: f64) -> f64 {
    2.0 * libm::pow(PI, (d as f64 - 1.0) / 2.0) / gamma(d as f64 / 2.0)
        * density
        * temperature.sqrt()
        * (1.0 - a2 / 16.0)
}

/// Haff's law T(t) = T₀/(1 + ζ(T₀)t/2)², with ζ(T₀) = reduced rate × n√T₀.
pub fn haff_temperature(t: f64, t0: f64, alpha: f64, d: usize, density: f64, a2: f64) -> f64 {
    let zeta0 = reduced_cooling_rate(alpha, d, a2) * density * t0.sqrt();
    t0 / ((1.0 + 0.5 * zeta0 * t) * (1.0 + 0.5 * zeta0 * t))
}

/// Free-cooling decay of ln T per collision per particle τ (dτ/dt = ν):
/// −d ln T/dτ = ζ/ν = (1−α²)/d × (1 + 3a2/16)/(1 − a2/16).
pub fn cooling_per_collision(alpha: f64, d: usize, a2: f64) -> f64 {
    (1.0 - alpha * alpha) / d as f64 * (1.0 + 3.0 * a2 / 16.0) / (1.0 - a2 / 16.0)
}

/// First Sonine approximation of the marginal of one component, c = v/√(2T):
/// P(c) = π^(−1/2) e^(−c²) [1 + a2 (c⁴/2 − 3c²/2 + 3/8)].
pub fn sonine_marginal(c: f64, a2: f64) -> f64 {
    let c2 = c * c;
    libm::exp(-c2) / PI.sqrt() * (1.0 + a2 * (0.5 * c2 * c2 - 1.5 * c2 + 0.375))
}

/// Gaussian reference of the rescaled marginal, π^(−1/2) e^(−c²).
pub fn gaussian_marginal(c: f64) -> f64 {
    sonine_marginal(c, 0.0)
}

/// Coefficient A of the white-noise high-energy tail P(c) ~ exp(−A c^(3/2)):
/// A = (2/3)·2^(3/4)·√(2β_d / (c_d(1−α²)(1 + 3a2/16))) (van Noije & Ernst 1998; PHYSICS.md §6).
pub fn thermostat_tail_coefficient(alpha: f64, d: usize, a2: f64) -> f64 {
    2.0 / 3.0 * libm::pow(2.0, 0.75) * (2.0 * beta(d) / reduced_cooling_rate(alpha, d, a2)).sqrt()
}

/// Coefficient A of the free-cooling tail P(c) ~ exp(−A c):
/// A(1−α²) = √2 dΓ(d/2)/Γ((d+1)/2) (PHYSICS.md §6, derived).
pub fn cooling_tail_coefficient(alpha: f64, d: usize) -> f64 {
    let df = d as f64;
    2f64.sqrt() * df * gamma(df / 2.0) / gamma((df + 1.0) / 2.0) / (1.0 - alpha * alpha)
}

/// The normalised stretched exponential A exp(−β|c|^ν) with ⟨c²⟩ = 1/2:
/// β = (2Γ(3/ν)/Γ(1/ν))^(ν/2), A = νβ^(1/ν)/(2Γ(1/ν)). Returns (A, β).
pub fn stretched_exponential(nu: f64) -> (f64, f64) {
    let b = libm::pow(2.0 * gamma(3.0 / nu) / gamma(1.0 / nu), nu / 2.0);
    let a = nu * libm::pow(b, 1.0 / nu) / (2.0 * gamma(1.0 / nu));
    (a, b)
}

/// ∫_a^b f by Simpson's rule on `panels` (even) panels.
pub fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let h = (b - a) / panels as f64;
    let mut s = f(a) + f(b);
    for k in 1..panels {
        s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// Roots s > 2 of F(s) = 1 for the power-law tail P(v) ~ |v|^(−s) of the 1D gas with
/// uncorrelated random restitution (PHYSICS.md §6, derived there from the balance of
/// fast particles): F(s) = ∫μ(α)[(|1−α|/2)^(s−2) + ((1+α)/2)^(s−2)]dα, with F(2) = 2.
/// A fast particle of speed v meets a slow one and leaves with (1−α)v/2 while its
/// partner gets (1+α)v/2; a density ∝ v^(−s) is stationary under this loss and gain
/// (in the scale-invariant state, whose rescaling does not change the exponent) when
/// F(s) = 1. F is convex, so it has at most two roots: they are found on either side
/// of F's minimum (sought on (2, 60]), the larger one up to [`TAIL_EXPONENT_MAX`]
/// (a μ with little mass above α = 1 puts it far out: U[0, 1.01] near 1300). The
/// physical exponent is the larger root above 3 (PHYSICS.md §6).
pub fn tail_balance_roots(f: impl Fn(f64) -> f64) -> Vec<f64> {
    let g = |s: f64| f(s) - 1.0;
    let (lo, hi) = (2.0 + 1e-9, 60.0);
    // F is convex (a mixture of exponentials in s): its minimum on [lo, hi] by golden
    // section, then at most one root on each side of it, by bisection. About 200
    // evaluations of F, each an integral over μ.
    let shrink = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - shrink * (b - a), a + shrink * (b - a));
    let (mut gc, mut gd) = (g(c), g(d));
    for _ in 0..80 {
        if gc < gd {
            (b, d, gd) = (d, c, gc);
            c = b - shrink * (b - a);
            gc = g(c);
        } else {
            (a, c, gc) = (c, d, gd);
            d = a + shrink * (b - a);
            gd = g(d);
        }
    }
    let minimum = 0.5 * (a + b);
    let g_min = g(minimum);
    if g_min >= 0.0 {
        return if g_min == 0.0 { vec![minimum] } else { Vec::new() };
    }
    // g changes sign between x0 and x1; 100 halvings reach the float's resolution.
    let bisect = |mut x0: f64, mut x1: f64| {
        let g0 = g(x0);
        for _ in 0..100 {
            let m = 0.5 * (x0 + x1);
            if g(m) * g0 > 0.0 {
                x0 = m;
            } else {
                x1 = m;
            }
        }
        0.5 * (x0 + x1)
    };
    let mut roots = Vec::new();
    if g(lo) > 0.0 {
        roots.push(bisect(lo, minimum));
    }
    // Beyond 60 by doublings: a root cut off there left only the smaller one, near
    // 3, which was then taken for the larger.
    let mut top = hi;
    while g(top) <= 0.0 && top < TAIL_EXPONENT_MAX {
        top = (2.0 * top).min(TAIL_EXPONENT_MAX);
    }
    if g(top) > 0.0 {
        roots.push(bisect(minimum, top));
    }
    roots
}

/// How far [`tail_balance_roots`] seeks the larger root: a tail |v|^(−s) steeper
/// than this is beyond any run's resolution.
pub const TAIL_EXPONENT_MAX: f64 = 1e4;

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// The values quoted in PHYSICS.md §6, to the digits quoted there.
    #[test]
    fn quoted_values() {
        let cases = [
            (a2_heated(0.5, 2), 0.0356),
            (a2_heated(0.8, 2), -0.0135),
            (a2_heated(0.9, 2), -0.0200),
            (a2_heated(0.5, 3), 0.0256),
            (a2_heated(0.9, 3), -0.0118),
            (a2_heated(0.5, 1), 0.0586),
            (a2_heated(0.9, 1), -0.0647),
            (a2_cooling(0.8, 2), -0.0219),
            (a2_cooling(0.8, 3), -0.0126),
            (a2_heated(1.0, 1), -16.0 / 159.0),
            (a2_cooling(1.0, 1), -16.0 / 63.0),
        ];
        for (got, want) in cases {
            assert!((got - want).abs() < 6e-5, "{got} vs {want}");
        }
        assert_abs_diff_eq!(beta(1), 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(beta(2), 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(beta(3), PI, epsilon = 1e-12);
        assert_abs_diff_eq!(cooling_constant(1), 2.0 / PI.sqrt(), epsilon = 1e-12);
        assert_abs_diff_eq!(cooling_constant(2), PI.sqrt(), epsilon = 1e-12);
        assert_abs_diff_eq!(cooling_constant(3), 4.0 * PI.sqrt() / 3.0, epsilon = 1e-12);
        assert!((thermostat_tail_coefficient(0.9, 2, a2_heated(0.9, 2)) - 3.9).abs() < 0.05);
        let (a, b) = stretched_exponential(1.5);
        assert!((b - 1.3398).abs() < 1e-4 && (a - 0.6731).abs() < 1e-4);
        assert!((cooling_tail_coefficient(0.0, 2) - 3.19).abs() < 0.01);
        assert!((cooling_tail_coefficient(0.0, 3) - 3.76).abs() < 0.01);
        // The cancelled 1D forms agree with the general ones away from α = 1.
        let general = |a: f64| 16.0 * (1.0 - a) * (1.0 - 2.0 * a * a) / (73.0 + 56.0 - 24.0 * a - 105.0 * a + 30.0 * (1.0 - a) * a * a);
        assert!((a2_heated(0.8, 1) - general(0.8)).abs() < 1e-15);
        // Both a2 vanish at 1/√2 in every dimension.
        for d in 1..=3 {
            assert!(a2_heated(0.5f64.sqrt(), d).abs() < 1e-15);
            assert!(a2_cooling(0.5f64.sqrt(), d).abs() < 1e-15);
        }
    }

    /// PHYSICS.md §6: μ uniform on [0, 1.6] has roots 3.43 and 6.94; F(4) = (1+⟨α²⟩)/2.
    #[test]
    fn tail_balance_uniform_mu() {
        let (lo, hi) = (0.0f64, 1.6f64);
        let mean = |f: &dyn Fn(f64) -> f64| simpson(f, lo, hi, 2000) / (hi - lo);
        let f = |s: f64| mean(&|a: f64| libm::pow((1.0 - a).abs() / 2.0, s - 2.0) + libm::pow((1.0 + a) / 2.0, s - 2.0));
        let roots = tail_balance_roots(f);
        println!("roots of F(s) = 1 for μ uniform on [0, 1.6]: {roots:?}");
        assert_eq!(roots.len(), 2);
        assert!((roots[0] - 3.43).abs() < 0.01 && (roots[1] - 6.94).abs() < 0.01);
        let mean_square = mean(&|a| a * a);
        assert!((f(4.0) - (1.0 + mean_square) / 2.0).abs() < 1e-9);
    }

    /// The roots on either side of F's minimum are those a scan of (2, 60] in steps of
    /// 0.01 with bisection finds (the method this one replaced, 30 times slower), for
    /// laws with two roots, one (α ≤ 1: s = 3) and none.
    #[test]
    fn tail_balance_roots_match_a_scan() {
        let scan = |g: &dyn Fn(f64) -> f64| {
            let mut roots = Vec::new();
            let mut a = 2.0 + 1e-9;
            while a < 60.0 {
                let b = a + 0.01;
                if g(a) * g(b) < 0.0 {
                    let (mut lo, mut hi) = (a, b);
                    for _ in 0..60 {
                        let m = 0.5 * (lo + hi);
                        if g(m) * g(a) > 0.0 {
                            lo = m;
                        } else {
                            hi = m;
                        }
                    }
                    roots.push(0.5 * (lo + hi));
                }
                a = b;
            }
            roots
        };
        for (lo, hi) in [(0.0f64, 1.6f64), (0.2, 1.0), (0.9, 1.25), (0.0, 2.5)] {
            let mean = |f: &dyn Fn(f64) -> f64| simpson(f, lo, hi, 400) / (hi - lo);
            let f = |s: f64| mean(&|a: f64| libm::pow((1.0 - a).abs() / 2.0, s - 2.0) + libm::pow((1.0 + a) / 2.0, s - 2.0));
            let (fast, slow) = (tail_balance_roots(f), scan(&|s| f(s) - 1.0));
            println!("μ uniform on [{lo}, {hi}]: roots {fast:?}, scan {slow:?}");
            assert_eq!(fast.len(), slow.len());
            for (x, y) in fast.iter().zip(&slow) {
                assert!((x - y).abs() < 1e-9, "{x} against {y}");
            }
        }
    }

    /// δ = 0 reduces the multiplicative T_st to the white-noise one (a2 = 0), and the
    /// Maxwellian balance holds at δ = 0.6 (injection = dissipation).
    #[test]
    fn multiplicative_temperature() {
        for d in 1..=3 {
            let a = multiplicative_stationary_temperature(0.7, 0.0, 0.8, d, 1.3).unwrap();
            assert!((a - stationary_temperature(0.7, 0.8, d, 1.3, 0.0)).abs() < 1e-12 * a);
            let (delta, df) = (0.6, d as f64);
            let t = multiplicative_stationary_temperature(0.7, delta, 0.8, d, 1.3).unwrap();
            let injection = df * 0.7 * libm::pow(2.0 * t, delta) * gamma(df / 2.0 + delta) / gamma(df / 2.0);
            let dissipation = df / 2.0 * reduced_cooling_rate(0.8, d, 0.0) * 1.3 * libm::pow(t, 1.5);
            assert!((injection - dissipation).abs() < 1e-12 * injection);
        }
        assert!(multiplicative_stationary_temperature(1.0, 1.5, 0.8, 2, 1.0).is_none());
        assert_eq!(multiplicative_tail_exponent(0.6), 0.9);
    }

    /// ζ0/ν = (1−α²)/d for a Maxwellian, independently of the constants' forms.
    #[test]
    fn cooling_rate_over_collision_frequency() {
        for d in 1..=3 {
            let r = reduced_cooling_rate(0.7, d, 0.0) / collision_frequency(1.0, d, 1.0, 0.0);
            assert!((r - 0.51 / d as f64).abs() < 1e-12);
        }
    }

    /// The Sonine marginal is normalised and has ⟨c²⟩ = 1/2 for any a2 (trapezoid rule).
    #[test]
    fn sonine_marginal_moments() {
        let h = 1e-3;
        for a2 in [-0.1, 0.0, 0.05] {
            let (mut m0, mut m2) = (0.0, 0.0);
            for k in -8000..=8000 {
                let c = k as f64 * h;
                let p = sonine_marginal(c, a2);
                m0 += p * h;
                m2 += c * c * p * h;
            }
            assert!((m0 - 1.0).abs() < 1e-9 && (m2 - 0.5).abs() < 1e-9);
        }
    }
}
