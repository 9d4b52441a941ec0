//! The coverage study, quick: the cheapest run groups of `granular report coverage`
//! (verification/reports/coverage.md) at 40 seeds each. For every estimator the
//! seeds' scatter over the root mean square of their reported errors must be
//! within the calibrated range [0.8, 1.25] widened by 3 of its own standard errors,
//! ratio/√(2(n − 1)) (about 0.11 at 40 seeds: a ratio below 0.47 or above 1.6
//! fails, as the old power-law and drift-rate errors, 2.4 and 1.4 times too large,
//! or the fitted ν's, 4–7 times too small, would), and at most 2 of the 40 seeds
//! may miss the interval the audit judges a 3σ criterion with (±k_ν, the Student-t
//! quantile of Φ(3) at the seed's degrees of freedom; a calibrated error misses it with 0.27 %: the
//! chance of 3 or more is 0.03 %; with 99 % coverage, 0.8 %). The full study, with
//! 100 seeds and every estimator, is the report.

use granular::studies::coverage::{cases, row, run_group, scenes_of};
use granular::studies::lab::Lab;

const SEEDS: usize = 40;

#[test]
fn cheap_estimators_report_the_error_they_have() {
    let all = cases();
    // The run groups of the moments, the homogeneous cooling state, the correlated
    // and the uncorrelated random restitution, and R* from a sweep of drift rates.
    let wanted = ["temperature T", "a2 of the homogeneous cooling state", "stretched exponent ν (correlated", "Hill exponent", "balancing R*"];
    let groups: Vec<usize> = wanted.iter().map(|w| all.iter().position(|c| c.estimator.starts_with(w)).unwrap_or_else(|| panic!("no case {w}"))).collect();
    let quiet = |_: &str| {};
    let mut lab = Lab::here(&quiet);
    let mut failures = Vec::new();
    for &g in &groups {
        let reports: Vec<_> = lab.runs(&scenes_of(g, &all[g], SEEDS)).unwrap().into_iter().map(Some).collect();
        for (k, c) in all.iter().enumerate().filter(|(k, _)| run_group(&all, *k) == g) {
            let r = row(c, &reports);
            let used = r.seeds - r.left_out;
            let misses = r.audit_misses();
            let (lo, hi) = (0.8 - 3.0 * r.ratio_error, 1.25 + 3.0 * r.ratio_error);
            println!(
                "{k:>2} {}: scatter/error {:.3} ± {:.3} (allowed {lo:.2}–{hi:.2}), outside 3σ {} (Student-t expectation {:.2}), outside the audit's interval {misses} of {used} (allowed 2), left out {}",
                c.estimator, r.ratio, r.ratio_error, r.misses_3, r.expected_misses_3, r.left_out
            );
            if !(lo..=hi).contains(&r.ratio) || misses > 2 || used + 4 < SEEDS {
                failures.push(c.estimator);
            }
        }
    }
    assert!(failures.is_empty(), "not calibrated: {failures:?}");
}
