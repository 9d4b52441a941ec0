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
        (r, var.max(0.0).sqrt())
    }

    /// The value at x, with its error.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let u = x - self.x0;
        (self.c0 + self.c1 * u, (self.var_c0 + u * u * self.var_c1 + 2.0 * u * self.cov).max(0.0).sqrt())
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
}
