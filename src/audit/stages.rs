//! Sequential stages: a check runs at its first stage (the claim file's `first`
//! overrides), and while its verdict is undecided the audit runs its scenes again
//! with twice the replicas, and so on up to its cap. Stage s of a scene is replicas
//! 0 … R·2^(s−1) − 1 of the same (seed, replica) streams, so it is exactly
//! `granular run` of that scene with `replicas = R·2^(s−1)`, and a stage only adds
//! the replicas the previous one lacks: no collision is simulated twice. A decided
//! check stops; its verdict and values are those of the stage that decided it.
//!
//! **Repeated looks.** Judging after every stage gives a wrong decision more
//! chances. The rule that pays for them is Bonferroni's inequality over the looks
//! a check may take (Bonferroni 1936; e.g. Jennison & Turnbull, *Group Sequential
//! Methods*, 2000, §2.4): with L looks, each judged at
//! k_L = Φ⁻¹(1 − Φ(−k)/L) standard errors instead of the criterion's k,
//! P(any look decides wrongly) ≤ L · Φ(−k_L) = Φ(−k), the rate of one look at k.
//! L is the full budget's number of stages for every budget, so that the quick
//! budget's decisions are the full budget's first decisions (same stage, same
//! data, same k_L). For k = 3 and 6 stages k_L = 3.51 with an exactly known
//! error; an error estimated with ν degrees of freedom is judged at the Student-t
//! quantile instead (4.47 at ν = 15, 3.76 at ν = 50). `tests/stages.rs` checks
//! the rate over 20000 synthetic checks and over 1000 real runs with an exact
//! value.

use crate::budget::Budget;
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

/// Stages of the full budget, unless the check names its own: replicas up to 32×
/// the first stage's.
pub const FULL_STAGES: usize = 6;

/// Stages of the quick budget (the default): up to 8× the first stage's replicas.
pub const QUICK_STAGES: usize = 4;

/// The most stages a claim file may ask for (2^9 = 512× the first replicas).
pub const MOST_STAGES: usize = 10;

/// The stages a check runs at `budget`, given its full budget's `looks`.
pub fn cap(budget: Budget, looks: usize) -> usize {
    match budget {
        Budget::Quick => looks.min(QUICK_STAGES),
        Budget::Full => looks,
    }
}

/// The replicas of stage `stage` (1-based) of a scene whose first stage has `first`.
pub fn replicas(first: usize, stage: usize) -> usize {
    first << (stage - 1)
}

/// Standard normal.
fn normal() -> Normal {
    Normal::new(0.0, 1.0).expect("unit normal")
}

/// The number of standard errors each of `looks` looks is judged at, so that all
/// of them together decide wrongly no more often than one look at `k` with an
/// exactly known error: the quantile 1 − Φ(−k)/looks (Bonferroni) of Student's t
/// with the error's `dof` degrees of freedom (of the normal law for infinite
/// dof), since an error estimated from few independent blocks is itself
/// uncertain (Student 1908). For k = 3 and 6 looks: 3.51 at infinite dof, 4.47
/// at 15, 3.76 at 50.
pub fn per_look_k(k: f64, looks: usize, dof: f64) -> f64 {
    let tail = normal().cdf(-k) / looks.max(1) as f64;
    if dof.is_finite() && dof > 0.0 {
        let t = StudentsT::new(0.0, 1.0, dof).expect("dof > 0");
        -t.inverse_cdf(tail)
    } else {
        -normal().inverse_cdf(tail)
    }
}

/// One stage of a check, as the report shows it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Stage {
    /// 1-based.
    pub stage: usize,
    /// Replicas of each of the check's runs at this stage (the first run's, when
    /// its runs differ).
    pub replicas: usize,
    /// The deciding value at this stage and its standard error.
    pub measured: Option<f64>,
    pub stderr: Option<f64>,
    pub verdict: crate::audit::measure::Verdict,
    /// Wall seconds of the check's runs up to this stage (replicas' times summed).
    pub seconds: f64,
}

/// How many times the budget of the last stage an undecided value would need for
/// its interval to clear the boundary, if its error falls as 1/√budget and its
/// mean stays: ((k·σ)/(|gap| − allowance))², or None when the gap is within the
/// allowance (no budget decides it).
pub fn budget_factor(gap: f64, stderr: f64, k: f64, allowance: f64) -> Option<f64> {
    let room = gap.abs() - allowance;
    (room > 0.0 && stderr > 0.0).then(|| (k * stderr / room).powi(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_look_k_pays_for_the_looks() {
        let n = normal();
        for (k, looks) in [(3.0, 6), (2.0, 4), (3.0, 1)] {
            let kl = per_look_k(k, looks, f64::INFINITY);
            println!("k = {k}, {looks} looks: k_L = {kl:.4}");
            assert!((looks as f64 * n.cdf(-kl) - n.cdf(-k)).abs() < 1e-12);
            for dof in [15.0, 50.0] {
                let t = StudentsT::new(0.0, 1.0, dof).unwrap();
                let kt = per_look_k(k, looks, dof);
                println!("  {dof} dof: {kt:.4}");
                assert!((looks as f64 * t.cdf(-kt) - n.cdf(-k)).abs() < 1e-9 && kt > kl);
            }
        }
        assert!((per_look_k(3.0, 6, f64::INFINITY) - 3.5089).abs() < 1e-3);
    }

    #[test]
    fn stages_double_the_replicas() {
        assert_eq!((1..=4).map(|s| replicas(2, s)).collect::<Vec<_>>(), vec![2, 4, 8, 16]);
        assert_eq!(cap(Budget::Quick, 6), 4);
        assert_eq!(cap(Budget::Quick, 2), 2);
        assert_eq!(cap(Budget::Full, 6), 6);
    }
}
