//! Special functions on the simulation path, built on `libm` so that they give the
//! same bits everywhere.

/// The scaled complementary error function erfcx(x) = e^(x²) erfc(x), x ≥ 0, which
/// stays finite where e^(x²) overflows and erfc(x) underflows. Below x = 26 the
/// product of `libm::exp` and `libm::erfc` (relative error up to ~7·10⁻¹⁴ from the
/// rounding of x², amplified by exp); above, the asymptotic series
/// (1/(x√π)) Σ_k (−1)^k (2k−1)!!/(2x²)^k to k = 6 (Abramowitz & Stegun 7.1.23), whose
/// first neglected term is below 10⁻¹⁵ there.
pub fn erfcx(x: f64) -> f64 {
    debug_assert!(x >= 0.0);
    if x < 26.0 {
        libm::exp(x * x) * libm::erfc(x)
    } else {
        let y = 1.0 / (2.0 * x * x);
        let series = 1.0 - y * (1.0 - 3.0 * y * (1.0 - 5.0 * y * (1.0 - 7.0 * y * (1.0 - 9.0 * y * (1.0 - 11.0 * y)))));
        series / (x * std::f64::consts::PI.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values (to 15 digits) from the continued fraction of erfc.
    #[test]
    fn erfcx_values() {
        for (x, want) in [
            (0.0, 1.0),
            (1.0, 0.427_583_576_155_807),
            (10.0, 0.056_140_992_743_822_6),
            (30.0, 0.018_795_888_861_416_7),
            (1e6, 5.641_895_835_474_77e-7),
        ] {
            let got = erfcx(x);
            assert!(((got - want) / want).abs() < 1e-13, "erfcx({x}) = {got}, expected {want}");
        }
        // Continuity across the switch at 26.
        let (a, b) = (erfcx(26.0 - 1e-12), erfcx(26.0));
        assert!(((a - b) / b).abs() < 1e-12);
    }
}
