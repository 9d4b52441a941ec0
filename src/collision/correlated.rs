//! The paper's random-restitution model with correlations (Barrat & Trizac §3;
//! PHYSICS.md §4): α drawn at each collision from μ(α | g̃), g̃ = |g·σ̂|/v0, with
//!
//! μ(α | g̃) ∝ 1 on [0, α0], and for α > α0
//!   `continuous`: exp(−(α² − α0²) g̃²/R)  (continuous at α0), or
//!   `plain`:      exp(−α² g̃²/R),
//!
//! normalised for each g̃, optionally mixed with a point mass `peak` at α0 (the
//! small peak of the molecular-dynamics μ). v0 is the replica's velocity scale at
//! that moment — `thermal` v0² = 2T = 2⟨|v|²⟩/d or `rms` v0² = ⟨|v|²⟩ — or a fixed
//! physical `v0` (a genuine steady state).
//!
//! Exact sampling for every g̃ > 0: with s = g̃²/R the tail is a Gaussian of
//! variance 1/(2s) truncated to α > α0, of mass M = ½√(π/s)·erfcx(α0√s) (continuous)
//! or ½√(π/s)·erfc(α0√s) (plain), against α0 for the flat part. The tail is drawn by
//! Robert's exponential rejection for a normal truncated at c = α0√(2s) (Robert,
//! Stat. Comput. 5, 121, 1995; acceptance ≥ 0.76 for every c), never by rejection
//! from the full normal, so it stays exact and fast as g̃ → ∞ (c → ∞, the tail
//! almost never chosen) and as g̃ → 0 (α ~ √R/g̃, up to 10⁶ and beyond, while
//! α·g̃ stays of order √R).

use super::{smooth_impulse, CollisionRule, Context, Outcome};
use crate::engine::Particles;
use crate::geometry::{Dim, Geometry};
use crate::rng::{self, Stream};
use crate::special::erfcx;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tail {
    Continuous,
    Plain,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VelocityScale {
    /// v0² = 2T (the v0 that makes ⟨c_x²⟩ = 1/2).
    Thermal,
    /// v0² = ⟨|v|²⟩.
    Rms,
}

/// The `correlated` rule.
#[derive(Clone, Copy, Debug)]
pub struct Correlated {
    pub alpha0: f64,
    pub r: f64,
    /// Probability of α = α0 exactly.
    pub peak: f64,
    pub tail: Tail,
    pub scale: VelocityScale,
    /// A fixed physical v0 instead of the replica's instantaneous scale.
    pub v0: Option<f64>,
}

/// The smallest s = g̃²/R used: below it (g̃ ≲ 10⁻¹⁵⁰) the tail is drawn at this s,
/// a cut far beyond any collision a run can see.
const S_MIN: f64 = 1e-300;

impl Correlated {
    /// Probability that α falls in the tail α > α0, for s = g̃²/R (without the peak).
    pub fn tail_probability(&self, s: f64) -> f64 {
        let s = s.max(S_MIN);
        let x = self.alpha0 * s.sqrt();
        let half_width = 0.5 * (std::f64::consts::PI / s).sqrt();
        let mass = match self.tail {
            Tail::Continuous => half_width * erfcx(x),
            Tail::Plain => half_width * libm::erfc(x),
        };
        if mass.is_infinite() {
            1.0
        } else {
            mass / (self.alpha0 + mass)
        }
    }

    /// One draw of α from μ(α | g̃).
    pub fn sample(&self, g_tilde: f64, rng: &mut Stream) -> f64 {
        if self.peak > 0.0 && rng::uniform(rng) < self.peak {
            return self.alpha0;
        }
        let s = (g_tilde * g_tilde / self.r).max(S_MIN);
        if rng::uniform(rng) < self.tail_probability(s) {
            let sd = 1.0 / (2.0 * s).sqrt();
            sd * truncated_normal_tail(rng, self.alpha0 / sd)
        } else {
            self.alpha0 * rng::uniform(rng)
        }
    }
}

/// Z ~ N(0, 1) conditioned on Z > c ≥ 0, by Robert's exponential rejection:
/// z = c + E/λ with λ = (c + √(c² + 4))/2, accepted when ln u ≤ −(z − λ)²/2.
fn truncated_normal_tail(rng: &mut Stream, c: f64) -> f64 {
    let lambda = 0.5 * (c + (c * c + 4.0).sqrt());
    loop {
        let z = c + rng::exponential(rng) / lambda;
        if libm::log(rng::uniform_open(rng)) <= -0.5 * (z - lambda) * (z - lambda) {
            return z;
        }
    }
}

impl<const D: usize> CollisionRule<D> for Correlated
where
    Dim<D>: Geometry,
{
    const HAS_SPIN: bool = false;
    const NEEDS_MEAN_SQUARE: bool = true;
    const LOGS_RESTITUTION: bool = true;

    #[inline(always)]
    fn collide(
        &self,
        particles: &mut Particles<D>,
        i: usize,
        j: usize,
        sigma: &[f64; D],
        g_normal: f64,
        context: &Context,
        rng: &mut Stream,
    ) -> Outcome {
        let v0 = match self.v0 {
            Some(v0) => v0 / context.scale,
            None => match self.scale {
                VelocityScale::Thermal => (2.0 * context.mean_square / D as f64).sqrt(),
                VelocityScale::Rms => context.mean_square.sqrt(),
            },
        };
        let g_tilde = g_normal / v0;
        let alpha = self.sample(g_tilde, rng);
        Outcome { reduced_speed: g_tilde, ..smooth_impulse(particles, i, j, sigma, g_normal, alpha) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::replica_stream;
    use statrs::distribution::{ChiSquared, ContinuousCDF};

    /// The exact CDF of μ(α | g̃) (without peak), for the χ² bins.
    fn cdf(rule: &Correlated, s: f64, a: f64) -> f64 {
        let p_tail = rule.tail_probability(s);
        let a0 = rule.alpha0;
        if a <= a0 {
            (1.0 - p_tail) * a / a0
        } else {
            // Tail: P(α > a | tail) = erfc(a√s)/erfc(a0√s), computed as a ratio of
            // erfcx to stay finite: e^(−s(a² − a0²)) erfcx(a√s)/erfcx(a0√s).
            let ratio = libm::exp(-s * (a * a - a0 * a0)) * erfcx(a * s.sqrt()) / erfcx(a0 * s.sqrt());
            (1.0 - p_tail) + p_tail * (1.0 - ratio)
        }
    }

    /// Sampled α against the exact density at g̃ = 10⁻⁴, 0.1, 1, 10, in bins of equal
    /// probability; χ² and p-value printed, asserted p > 10⁻³.
    #[test]
    fn sampling_matches_the_density() {
        for tail in [Tail::Continuous, Tail::Plain] {
            let rule = Correlated { alpha0: 0.85, r: 3.0, peak: 0.0, tail, scale: VelocityScale::Thermal, v0: None };
            for g in [1e-4, 0.1, 1.0, 10.0] {
                let s = g * g / rule.r;
                let mut rng = replica_stream(31, (g * 1e4) as u64);
                let n = 200_000;
                let mut xs: Vec<f64> = (0..n).map(|_| rule.sample(g, &mut rng)).collect();
                xs.sort_by(f64::total_cmp);
                // Bin edges at the sample quantiles of a fixed grid of the exact CDF.
                let bins = 40;
                let mut counts = vec![0u64; bins];
                for x in &xs {
                    let u = cdf(&rule, s, *x);
                    counts[((u * bins as f64) as usize).min(bins - 1)] += 1;
                }
                let e = n as f64 / bins as f64;
                let chi2: f64 = counts.iter().map(|c| (*c as f64 - e).powi(2) / e).sum();
                let p = 1.0 - ChiSquared::new((bins - 1) as f64).unwrap().cdf(chi2);
                println!(
                    "{tail:?} g̃ = {g}: P(tail) = {:.4e}, max α = {:.3e}, χ² = {chi2:.1} for {} dof, p = {p:.3}",
                    rule.tail_probability(s),
                    xs[n - 1],
                    bins - 1
                );
                assert!(p > 1e-3, "{tail:?} at g̃ = {g}: samples do not follow μ(α|g̃)");
            }
        }
    }

    /// At small g̃ the tail reaches α ~ √R/g̃ while α·g̃ stays of order √R.
    #[test]
    fn small_speed_tail_scales_as_one_over_g() {
        let rule = Correlated { alpha0: 0.9, r: 2.0, peak: 0.0, tail: Tail::Continuous, scale: VelocityScale::Thermal, v0: None };
        let mut rng = replica_stream(32, 0);
        let g = 1e-6;
        let n = 20_000;
        let mean: f64 = (0..n).map(|_| rule.sample(g, &mut rng) * g).sum::<f64>() / n as f64;
        // Half-normal of standard deviation √(R/2)/g̃: ⟨α g̃⟩ → √(R/π) = 0.798 as g̃ → 0.
        let expect = (rule.r / std::f64::consts::PI).sqrt();
        println!("⟨α g̃⟩ at g̃ = 1e-6: {mean:.4} (expect {expect:.4})");
        assert!((mean - expect).abs() < 0.02);
    }
}
