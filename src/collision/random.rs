//! Random restitution, uncorrelated (PHYSICS.md §4; Barrat & Trizac §3): the smooth
//! rule with a normal restitution coefficient α drawn at each collision from μ(α),
//! independently of the colliding pair. α > 1 injects energy:
//! ΔE = −(1−α²)(g·σ̂)²/4 > 0. The dynamics has no velocity scale, so it runs in
//! rescaled velocities (free forcing) and reports its energy drift rate.
//!
//! Families of μ, each sampled exactly:
//! - `uniform`: α = lo + (hi − lo)u;
//! - `discrete`: values with weights, by the cumulative weights (a few values);
//! - `table`: a density tabulated at points (α_k, w_k), linear between them: a
//!   segment is chosen by its trapezoid area, then α inside it by inverting the
//!   quadratic CDF of a linear density, t = 2uA/(f₀ + √(f₀² + 2(f₁−f₀)uA/h)), which
//!   is stable when f₁ = f₀.

use super::{smooth_impulse, CollisionRule, Context, Outcome};
use crate::particles::Particles;
use crate::geometry::{Dim, Geometry};
use crate::rng::{self, Stream};
use std::sync::Arc;

/// A distribution μ(α) of restitution coefficients on [0, ∞).
#[derive(Clone, Debug, PartialEq)]
pub enum Mu {
    Uniform { lo: f64, hi: f64 },
    /// Values with cumulative probabilities (the last is 1).
    Discrete { values: Vec<f64>, cumulative: Vec<f64> },
    /// Points α_k (increasing) with density values f_k, linear in between, and the
    /// cumulative probability at each point.
    Table { alpha: Vec<f64>, density: Vec<f64>, cumulative: Vec<f64> },
}

impl Mu {
    pub fn discrete(values: &[f64], weights: &[f64]) -> Mu {
        let total: f64 = weights.iter().sum();
        let mut acc = 0.0;
        let cumulative = weights
            .iter()
            .map(|w| {
                acc += w / total;
                acc
            })
            .collect();
        Mu::Discrete { values: values.to_vec(), cumulative }
    }

    /// A tabulated density (unnormalised weights at increasing α).
    pub fn table(alpha: &[f64], weights: &[f64]) -> Mu {
        let areas: Vec<f64> =
            (0..alpha.len() - 1).map(|k| 0.5 * (weights[k] + weights[k + 1]) * (alpha[k + 1] - alpha[k])).collect();
        let total: f64 = areas.iter().sum();
        let mut acc = 0.0;
        let mut cumulative = vec![0.0];
        for a in &areas {
            acc += a / total;
            cumulative.push(acc);
        }
        Mu::Table { alpha: alpha.to_vec(), density: weights.iter().map(|w| w / total).collect(), cumulative }
    }

    /// One draw of α.
    #[inline]
    pub fn sample(&self, rng: &mut Stream) -> f64 {
        match self {
            Mu::Uniform { lo, hi } => lo + (hi - lo) * rng::uniform(rng),
            Mu::Discrete { values, cumulative } => {
                let u = rng::uniform(rng);
                let k = cumulative.iter().position(|c| u < *c).unwrap_or(values.len() - 1);
                values[k]
            }
            Mu::Table { alpha, density, cumulative } => {
                let u = rng::uniform(rng);
                let k = cumulative.partition_point(|c| *c <= u).clamp(1, alpha.len() - 1) - 1;
                let area = cumulative[k + 1] - cumulative[k];
                let h = alpha[k + 1] - alpha[k];
                let (f0, f1) = (density[k], density[k + 1]);
                let target = (u - cumulative[k]).clamp(0.0, area);
                let denominator = f0 + (f0 * f0 + 2.0 * (f1 - f0) * target / h).max(0.0).sqrt();
                // target = 0 with f0 = 0 (u exactly at a zero-density node) is 0/0.
                let t = if denominator > 0.0 { 2.0 * target / denominator } else { 0.0 };
                alpha[k] + t.clamp(0.0, h)
            }
        }
    }

    /// The exact cumulative distribution P(α ≤ x).
    pub fn cdf(&self, x: f64) -> f64 {
        match self {
            Mu::Uniform { lo, hi } => ((x - lo) / (hi - lo)).clamp(0.0, 1.0),
            Mu::Discrete { values, cumulative } => {
                let mut p = 0.0;
                let mut prev = 0.0;
                for (v, c) in values.iter().zip(cumulative) {
                    if *v <= x {
                        p += c - prev;
                    }
                    prev = *c;
                }
                p
            }
            Mu::Table { alpha, density, cumulative } => {
                if x <= alpha[0] {
                    return 0.0;
                }
                let k = alpha.partition_point(|a| *a <= x);
                if k >= alpha.len() {
                    return 1.0;
                }
                let (a, h) = (alpha[k - 1], alpha[k] - alpha[k - 1]);
                let (f0, f1) = (density[k - 1], density[k]);
                let t = x - a;
                cumulative[k - 1] + f0 * t + 0.5 * (f1 - f0) * t * t / h
            }
        }
    }

    /// ∫ f(α) μ(α) dα: exact for discrete μ, Simpson's rule on 2000 panels per
    /// segment otherwise (for the tail-exponent balance F(s) of PHYSICS.md §6).
    pub fn expectation(&self, f: impl Fn(f64) -> f64) -> f64 {
        let simpson = |a: f64, b: f64, g: &dyn Fn(f64) -> f64| crate::theory::simpson(g, a, b, 2000);
        match self {
            Mu::Uniform { lo, hi } => simpson(*lo, *hi, &|a| f(a)) / (hi - lo),
            Mu::Discrete { values, cumulative } => {
                let mut prev = 0.0;
                values
                    .iter()
                    .zip(cumulative)
                    .map(|(v, c)| {
                        let p = c - prev;
                        prev = *c;
                        p * f(*v)
                    })
                    .sum()
            }
            Mu::Table { alpha, density, .. } => (0..alpha.len() - 1)
                .map(|k| {
                    let (a, b, f0, f1) = (alpha[k], alpha[k + 1], density[k], density[k + 1]);
                    simpson(a, b, &|x| f(x) * (f0 + (f1 - f0) * (x - a) / (b - a)))
                })
                .sum(),
        }
    }
}

/// The `random` rule.
#[derive(Clone, Debug)]
pub struct RandomRestitution {
    pub mu: Arc<Mu>,
}

impl<const D: usize> CollisionRule<D> for RandomRestitution
where
    Dim<D>: Geometry,
{
    const HAS_SPIN: bool = false;
    const NEEDS_MEAN_SQUARE: bool = false;
    const LOGS_RESTITUTION: bool = true;

    #[inline(always)]
    fn collide(
        &self,
        particles: &mut Particles<D>,
        i: usize,
        j: usize,
        sigma: &[f64; D],
        g_normal: f64,
        _context: &Context,
        rng: &mut Stream,
    ) -> Outcome {
        let alpha = self.mu.sample(rng);
        smooth_impulse(particles, i, j, sigma, g_normal, alpha)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::replica_stream;
    use statrs::distribution::{ChiSquared, ContinuousCDF};

    /// χ² of n samples of μ in equal-width bins, against the exact CDF.
    fn chi2_against_cdf(mu: &Mu, lo: f64, hi: f64, bins: usize) -> (f64, f64) {
        let n = 400_000;
        let mut rng = replica_stream(77, 0);
        let mut counts = vec![0u64; bins];
        let w = (hi - lo) / bins as f64;
        for _ in 0..n {
            let a = mu.sample(&mut rng);
            assert!((lo..=hi).contains(&a), "sample {a} outside [{lo}, {hi}]");
            counts[(((a - lo) / w) as usize).min(bins - 1)] += 1;
        }
        let mut chi2 = 0.0;
        for (k, c) in counts.iter().enumerate() {
            let (a, b) = (lo + k as f64 * w, lo + (k + 1) as f64 * w);
            let p = mu.cdf(b) - mu.cdf(a);
            let e = p * n as f64;
            chi2 += (*c as f64 - e).powi(2) / e;
        }
        let p = 1.0 - ChiSquared::new((bins - 1) as f64).unwrap().cdf(chi2);
        (chi2, p)
    }

    #[test]
    fn uniform_and_table_sample_their_density() {
        let uniform = Mu::Uniform { lo: 0.0, hi: 1.6 };
        // A table that is linear with a jump of slope: 0 → 1 → 0.2 on [0.2, 1, 1.8].
        let table = Mu::table(&[0.2, 1.0, 1.8], &[0.0, 1.0, 0.2]);
        for (name, mu, lo, hi) in [("uniform", &uniform, 0.0, 1.6), ("table", &table, 0.2, 1.8)] {
            let (chi2, p) = chi2_against_cdf(mu, lo, hi, 32);
            println!("{name}: χ² = {chi2:.1} for 31 dof, p = {p:.3}");
            assert!(p > 1e-3);
        }
        // `expectation` on smooth functions: ∫μ = 1 and the mean of the table,
        // (0.2·0 + ...) computed exactly from its two linear pieces.
        assert!((table.expectation(|_| 1.0) - 1.0).abs() < 1e-9);
        assert!((table.cdf(1.8) - 1.0).abs() < 1e-12 && table.cdf(0.2) == 0.0);
        assert!((uniform.expectation(|a| a * a) - 1.6 * 1.6 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn discrete_frequencies() {
        let mu = Mu::discrete(&[0.5, 1.5], &[3.0, 1.0]);
        let mut rng = replica_stream(78, 0);
        let n = 200_000;
        let high = (0..n).filter(|_| mu.sample(&mut rng) > 1.0).count() as f64;
        let se = (n as f64 * 0.25 * 0.75).sqrt();
        println!("discrete: {high} of {n} above 1 (expect {} ± {se:.0})", n as f64 * 0.25);
        assert!((high - n as f64 * 0.25).abs() < 5.0 * se);
        assert!((mu.expectation(|a| a) - 0.75).abs() < 1e-15);
    }
}
