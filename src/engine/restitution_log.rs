//! Counts of the restitution coefficients a random rule applied: the raw material of
//! the collision-weighted μ(α) and its tail (PHYSICS.md §6). Kept by the engine only
//! for rules with `LOGS_RESTITUTION`; plain counters, like the dissipated energy.

use serde::{Deserialize, Serialize};

/// log10 α from −3 to 3, 20 bins per decade; index 0 is α < 10⁻³ (with α = 0), the
/// last index α ≥ 10³.
pub const ALPHA_LOG10_MIN: f64 = -3.0;
pub const ALPHA_BINS_PER_DECADE: f64 = 20.0;
pub const ALPHA_BINS: usize = 120;
/// log10 g̃ from −5 to 2, 10 bins per decade, with under- and overflow as for α.
pub const SPEED_LOG10_MIN: f64 = -5.0;
pub const SPEED_BINS_PER_DECADE: f64 = 10.0;
pub const SPEED_BINS: usize = 70;
/// Thresholds α_t of the Hill estimates of the tail of μ(α).
pub const HILL_THRESHOLDS: [f64; 5] = [2.0, 5.0, 10.0, 20.0, 50.0];

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct RestitutionLog {
    /// Collisions per α bin (ALPHA_BINS + 2 entries).
    pub alpha: Vec<u64>,
    /// Collisions per (α bin, g̃ bin), α-major ((ALPHA_BINS + 2) × (SPEED_BINS + 2));
    /// empty for rules that do not compute g̃.
    pub joint: Vec<u64>,
    /// For each Hill threshold α_t: collisions with α > α_t, and Σ ln(α/α_t) over them.
    pub hill_count: Vec<u64>,
    pub hill_log_sum: Vec<f64>,
}

impl RestitutionLog {
    pub fn new(joint: bool) -> Self {
        RestitutionLog {
            alpha: vec![0; ALPHA_BINS + 2],
            joint: if joint { vec![0; (ALPHA_BINS + 2) * (SPEED_BINS + 2)] } else { Vec::new() },
            hill_count: vec![0; HILL_THRESHOLDS.len()],
            hill_log_sum: vec![0.0; HILL_THRESHOLDS.len()],
        }
    }

    /// Bin index of x on a log10 grid starting at `min` with `per_decade` bins:
    /// 0 below the grid, `bins + 1` above it.
    fn index(x: f64, min: f64, per_decade: f64, bins: usize) -> usize {
        if x.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return 0;
        }
        let u = (libm::log10(x) - min) * per_decade;
        if u < 0.0 {
            0
        } else if u >= bins as f64 {
            bins + 1
        } else {
            1 + u as usize
        }
    }

    /// The lower edge in α of bin k (1 ≤ k ≤ ALPHA_BINS).
    pub fn alpha_edge(k: usize) -> f64 {
        libm::pow(10.0, ALPHA_LOG10_MIN + (k - 1) as f64 / ALPHA_BINS_PER_DECADE)
    }

    /// The lower edge in g̃ of bin k (1 ≤ k ≤ SPEED_BINS).
    pub fn speed_edge(k: usize) -> f64 {
        libm::pow(10.0, SPEED_LOG10_MIN + (k - 1) as f64 / SPEED_BINS_PER_DECADE)
    }

    #[inline]
    pub fn record(&mut self, alpha: f64, reduced_speed: f64) {
        let a = Self::index(alpha, ALPHA_LOG10_MIN, ALPHA_BINS_PER_DECADE, ALPHA_BINS);
        self.alpha[a] += 1;
        if !self.joint.is_empty() && reduced_speed.is_finite() {
            let g = Self::index(reduced_speed, SPEED_LOG10_MIN, SPEED_BINS_PER_DECADE, SPEED_BINS);
            self.joint[a * (SPEED_BINS + 2) + g] += 1;
        }
        for (k, t) in HILL_THRESHOLDS.iter().enumerate() {
            if alpha > *t {
                self.hill_count[k] += 1;
                self.hill_log_sum[k] += libm::log(alpha / t);
            }
        }
    }
}
