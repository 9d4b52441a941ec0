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
use crate::particles::Particles;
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

    /// χ² p-value of values u that should be uniform on (0, 1), in `bins` bins.
    fn uniformity(us: &[f64], bins: usize) -> (f64, f64) {
        let mut counts = vec![0u64; bins];
        for u in us {
            counts[((u * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let e = us.len() as f64 / bins as f64;
        let chi2: f64 = counts.iter().map(|c| (*c as f64 - e).powi(2) / e).sum();
        (chi2, 1.0 - ChiSquared::new((bins - 1) as f64).unwrap().cdf(chi2))
    }

    /// The tail mass ∫_{α0}^∞ f(α) dα by quadrature of the unnormalised density (with
    /// u = α − α0, over u ≤ 40 standard deviations), independently of the erfcx and
    /// erfc closed forms used by the sampler.
    fn tail_mass_by_quadrature(rule: &Correlated, s: f64) -> f64 {
        let a0 = rule.alpha0;
        let f = |u: f64| match rule.tail {
            Tail::Continuous => libm::exp(-(2.0 * a0 * u + u * u) * s),
            Tail::Plain => libm::exp(-(a0 + u) * (a0 + u) * s),
        };
        let top = 40.0 / (2.0 * s).sqrt();
        // Fine panels near u = 0, where the density varies on the scale 1/(2α0 s).
        let knee = (1.0 / (2.0 * a0 * s)).min(top);
        crate::theory::simpson(f, 0.0, knee, 20_000) + crate::theory::simpson(f, knee, top, 20_000)
    }

    /// Sampled α against μ(α | g̃) at g̃ = 10⁻⁴, 0.1, 1, 10 and 300, both tails:
    /// 1. the fraction of tail draws (α > α0) against the tail probability from an
    ///    independent quadrature of the density (binomial, 5σ);
    /// 2. tail draws, conditioned on the tail, against the truncated Gaussian
    ///    1 − erfc(α√s)/erfc(α0√s) (χ², asserted p > 10⁻³, skipped below 500 draws);
    /// 3. flat-part draws against the uniform law on [0, α0] (χ², same rule).
    #[test]
    fn sampling_matches_the_density() {
        for tail in [Tail::Continuous, Tail::Plain] {
            let rule = Correlated { alpha0: 0.85, r: 3.0, peak: 0.0, tail, scale: VelocityScale::Thermal, v0: None };
            for g in [1e-4, 0.1, 1.0, 10.0, 300.0] {
                let s = g * g / rule.r;
                let mut rng = replica_stream(31, (g * 1e4) as u64);
                let n = 200_000;
                let xs: Vec<f64> = (0..n).map(|_| rule.sample(g, &mut rng)).collect();
                let mass = tail_mass_by_quadrature(&rule, s);
                let p_tail = mass / (rule.alpha0 + mass);
                let k = xs.iter().filter(|x| **x > rule.alpha0).count() as f64;
                let sd = (n as f64 * p_tail * (1.0 - p_tail)).sqrt().max(1.0);
                println!(
                    "{tail:?} g̃ = {g}: tail fraction {:.5e}, quadrature {p_tail:.5e} (sampler's closed form {:.5e}), {:+.1}σ",
                    k / n as f64,
                    rule.tail_probability(s),
                    (k - n as f64 * p_tail) / sd
                );
                assert!((k - n as f64 * p_tail).abs() < 5.0 * sd + 1.0, "{tail:?} at g̃ = {g}: wrong tail fraction");
                let root_s = s.sqrt();
                let tail_u: Vec<f64> = xs
                    .iter()
                    .filter(|x| **x > rule.alpha0)
                    .map(|x| 1.0 - libm::exp(-s * (x * x - rule.alpha0 * rule.alpha0)) * erfcx(x * root_s) / erfcx(rule.alpha0 * root_s))
                    .collect();
                let flat_u: Vec<f64> = xs.iter().filter(|x| **x <= rule.alpha0).map(|x| x / rule.alpha0).collect();
                for (part, us) in [("tail", &tail_u), ("flat", &flat_u)] {
                    if us.len() >= 500 {
                        let (chi2, p) = uniformity(us, 20);
                        println!("  {part}: {} draws, χ² = {chi2:.1} for 19 dof, p = {p:.3}", us.len());
                        assert!(p > 1e-3, "{tail:?} at g̃ = {g}: {part} draws do not follow their conditional law");
                    }
                }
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
