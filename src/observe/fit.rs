//! Weighted least-squares fits of measured points with errors, and the quantities
//! derived from them with propagated errors (a zero crossing, an extrapolation).

/// y ≈ c0 + c1 (x − x0), fitted with weights 1/σ², with the covariance of (c0, c1)
/// and the χ² of the residuals (ν = n − 2 degrees of freedom).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct LinearFit {
    pub x0: f64,
    pub c0: f64,
    pub c1: f64,
    pub var_c0: f64,
    pub var_c1: f64,
    pub cov: f64,
    pub chi2: f64,
    pub dof: usize,
}

/// √var, with rounding below zero clamped; NaN stays NaN (never a zero error).
fn error_from_variance(var: f64) -> f64 {
    if var.is_nan() {
        f64::NAN
    } else {
        var.max(0.0).sqrt()
    }
}

/// Fits y = c0 + c1 (x − x0). Needs at least two points with distinct x and σ > 0.
pub fn linear_fit(x: &[f64], y: &[f64], sigma: &[f64], x0: f64) -> LinearFit {
    assert!(x.len() >= 2 && x.len() == y.len() && y.len() == sigma.len());
    let (mut s, mut sx, mut sxx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..x.len() {
        let w = 1.0 / (sigma[k] * sigma[k]);
        let u = x[k] - x0;
        s += w;
        sx += w * u;
        sxx += w * u * u;
        sy += w * y[k];
        sxy += w * u * y[k];
    }
    let det = s * sxx - sx * sx;
    let c0 = (sxx * sy - sx * sxy) / det;
    let c1 = (s * sxy - sx * sy) / det;
    let chi2 = (0..x.len()).map(|k| ((y[k] - c0 - c1 * (x[k] - x0)) / sigma[k]).powi(2)).sum();
    LinearFit { x0, c0, c1, var_c0: sxx / det, var_c1: s / det, cov: -sx / det, chi2, dof: x.len() - 2 }
}

impl LinearFit {
    /// The x at which the line crosses zero, x0 − c0/c1, with its error by the delta
    /// method (valid while the slope is many standard errors from zero).
    pub fn root(&self) -> (f64, f64) {
        let r = self.x0 - self.c0 / self.c1;
        // ∂r/∂c0 = −1/c1, ∂r/∂c1 = c0/c1².
        let (a, b) = (-1.0 / self.c1, self.c0 / (self.c1 * self.c1));
        let var = a * a * self.var_c0 + b * b * self.var_c1 + 2.0 * a * b * self.cov;
        (r, error_from_variance(var))
    }

    /// The value at x, with its error.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let u = x - self.x0;
        (self.c0 + self.c1 * u, (self.var_c0 + u * u * self.var_c1 + 2.0 * u * self.cov).max(0.0).sqrt())
    }
}

/// y ≈ c0 + c1 u + c2 u², u = x − x0, fitted with weights 1/σ², with the covariance
/// matrix of (c0, c1, c2) and the χ² of the residuals (ν = n − 3). Used where a
/// straight line is not enough at the precision of the data (the a2(α) crossing).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct QuadraticFit {
    pub x0: f64,
    pub c: [f64; 3],
    pub cov: [[f64; 3]; 3],
    pub chi2: f64,
    pub dof: usize,
}

/// Fits y = c0 + c1 u + c2 u² by the normal equations (3 × 3, solved by Cramer's
/// rule on the inverse). Needs at least three distinct x and σ > 0.
pub fn quadratic_fit(x: &[f64], y: &[f64], sigma: &[f64], x0: f64) -> QuadraticFit {
    assert!(x.len() >= 3 && x.len() == y.len() && y.len() == sigma.len());
    let mut a = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for k in 0..x.len() {
        let w = 1.0 / (sigma[k] * sigma[k]);
        let u = x[k] - x0;
        let p = [1.0, u, u * u];
        for i in 0..3 {
            b[i] += w * p[i] * y[k];
            for j in 0..3 {
                a[i][j] += w * p[i] * p[j];
            }
        }
    }
    let inv = invert3(&a);
    let mut c = [0.0; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i] += inv[i][j] * b[j];
        }
    }
    let chi2 = (0..x.len())
        .map(|k| {
            let u = x[k] - x0;
            ((y[k] - c[0] - c[1] * u - c[2] * u * u) / sigma[k]).powi(2)
        })
        .sum();
    QuadraticFit { x0, c, cov: inv, chi2, dof: x.len() - 3 }
}

fn invert3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    // Cofactor of m[j][i] (transpose) over the determinant.
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let (r0, r1) = ((j + 1) % 3, (j + 2) % 3);
            let (c0, c1) = ((i + 1) % 3, (i + 2) % 3);
            (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det
        })
    })
}

impl QuadraticFit {
    /// The zero of the fitted parabola nearest x0 (Newton from the linear estimate),
    /// with its error by the delta method: ∂u/∂c_k = −u^k/(c1 + 2c2u). NaN when the
    /// parabola has no zero that Newton's method reaches.
    pub fn root(&self) -> (f64, f64) {
        let [c0, c1, c2] = self.c;
        let mut u = -c0 / c1;
        let mut converged = false;
        for _ in 0..50 {
            let step = (c0 + c1 * u + c2 * u * u) / (c1 + 2.0 * c2 * u);
            u -= step;
            if step.abs() <= 1e-14 * (1.0 + u.abs()) {
                converged = true;
                break;
            }
        }
        if !converged || !u.is_finite() {
            return (f64::NAN, f64::NAN);
        }
        let slope = c1 + 2.0 * c2 * u;
        let g = [-1.0 / slope, -u / slope, -u * u / slope];
        let mut var = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                var += g[i] * self.cov[i][j] * g[j];
            }
        }
        (self.x0 + u, error_from_variance(var))
    }

    /// Slope at the root, with its error.
    pub fn slope_at(&self, x: f64) -> (f64, f64) {
        let u = x - self.x0;
        let var = self.cov[1][1] + 4.0 * u * self.cov[1][2] + 4.0 * u * u * self.cov[2][2];
        (self.c[1] + 2.0 * self.c[2] * u, error_from_variance(var))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_and_root() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|v| 2.0 - 0.5 * v).collect();
        let f = linear_fit(&x, &y, &[0.1; 4], 1.0);
        assert!((f.c0 - 1.5).abs() < 1e-12 && (f.c1 + 0.5).abs() < 1e-12 && f.chi2 < 1e-20);
        assert!((f.root().0 - 4.0).abs() < 1e-12);
        // Errors of an unweighted line: var(c1) = σ²/Σ(x − x̄)² = 0.01/5.
        assert!((f.var_c1 - 0.002).abs() < 1e-12);
        assert!((f.at(4.0).0).abs() < 1e-12);
    }

    #[test]
    fn exact_parabola_and_root() {
        let x = [0.0, 0.5, 1.0, 1.5, 2.0];
        let y: Vec<f64> = x.iter().map(|v| (v - 1.2) * (v + 3.0)).collect();
        let f = quadratic_fit(&x, &y, &[0.01; 5], 1.0);
        assert!(f.chi2 < 1e-18);
        assert!((f.root().0 - 1.2).abs() < 1e-12);
        // The covariance of an exact line fitted as a parabola: c2's variance is
        // positive and the root's error finite.
        assert!(f.cov[2][2] > 0.0 && f.root().1.is_finite());
        // Compared with the linear fit on a straight line, both give the same root.
        let yl: Vec<f64> = x.iter().map(|v| 0.3 - 0.7 * v).collect();
        let q = quadratic_fit(&x, &yl, &[0.01; 5], 0.5);
        assert!((q.root().0 - 0.3 / 0.7).abs() < 1e-12 && q.c[2].abs() < 1e-12);
    }
}
