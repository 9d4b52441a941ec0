//! Gauss quadrature rules (Golub & Welsch's nodes found instead by Newton's method
//! on the three-term recurrences, as in Press et al., *Numerical Recipes*, 3rd ed.,
//! §4.6): Gauss–Legendre on [a, b] and Gauss–Hermite for the weight e^(−x²). An
//! n-point rule is exact for polynomials of degree ≤ 2n − 1 (times the weight).

/// (nodes, weights) of the n-point Gauss–Legendre rule on [a, b].
pub fn legendre(n: usize, a: f64, b: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut w) = (vec![0.0; n], vec![0.0; n]);
    let (mid, half) = (0.5 * (b + a), 0.5 * (b - a));
    for i in 0..n.div_ceil(2) {
        // Chebyshev-like first guess, then Newton on P_n.
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut derivative = 0.0;
        for _ in 0..100 {
            let (mut p1, mut p2) = (1.0, 0.0);
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                p1 = ((2 * j + 1) as f64 * z * p2 - j as f64 * p3) / (j + 1) as f64;
            }
            derivative = n as f64 * (z * p1 - p2) / (z * z - 1.0);
            let step = p1 / derivative;
            z -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        x[i] = mid - half * z;
        x[n - 1 - i] = mid + half * z;
        w[i] = 2.0 * half / ((1.0 - z * z) * derivative * derivative);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

/// (nodes, weights) of the n-point Gauss–Hermite rule: Σ w f(x) ≈ ∫ e^(−x²) f(x) dx.
pub fn hermite(n: usize) -> (Vec<f64>, Vec<f64>) {
    let pim4 = std::f64::consts::PI.powf(-0.25);
    let (mut x, mut w) = (vec![0.0; n], vec![0.0; n]);
    let mut z: f64 = 0.0;
    for i in 0..n.div_ceil(2) {
        // Numerical Recipes' first guesses for the largest roots, then from the
        // previous ones.
        z = match i {
            0 => (2.0 * n as f64 + 1.0).sqrt() - 1.85575 * (2.0 * n as f64 + 1.0).powf(-0.16667),
            1 => z - 1.14 * (n as f64).powf(0.426) / z,
            2 => 1.86 * z - 0.86 * x[0],
            3 => 1.91 * z - 0.91 * x[1],
            _ => 2.0 * z - x[i - 2],
        };
        let mut derivative = 0.0;
        for _ in 0..100 {
            // Orthonormal Hermite functions' recurrence.
            let (mut p1, mut p2) = (pim4, 0.0);
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                p1 = z * (2.0 / (j + 1) as f64).sqrt() * p2 - (j as f64 / (j + 1) as f64).sqrt() * p3;
            }
            derivative = (2.0 * n as f64).sqrt() * p2;
            let step = p1 / derivative;
            z -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        x[i] = z;
        x[n - 1 - i] = -z;
        w[i] = 2.0 / (derivative * derivative);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact moments: ∫₀¹ x^k = 1/(k+1) up to degree 2n − 1, and ∫ e^(−x²) x^(2k)
    /// = Γ(k + 1/2).
    #[test]
    fn rules_are_exact_for_polynomials() {
        for n in [1, 2, 5, 12, 40] {
            let (x, w) = legendre(n, 0.0, 1.0);
            for k in 0..2 * n {
                let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k as i32)).sum();
                assert!((s - 1.0 / (k + 1) as f64).abs() < 1e-13, "Legendre n = {n}, k = {k}: {s}");
            }
        }
        for n in [1, 2, 5, 12, 20] {
            let (x, w) = hermite(n);
            for k in 0..n {
                let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(2 * k as i32)).sum();
                let exact = libm::tgamma(k as f64 + 0.5);
                assert!((s / exact - 1.0).abs() < 1e-12, "Hermite n = {n}, k = {k}: {s} against {exact}");
            }
        }
    }
}
