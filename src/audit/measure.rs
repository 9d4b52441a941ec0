//! What a check measures from its runs, and how a criterion turns a measured value
//! and its error into a verdict.
//!
//! Every criterion is an interval of the true value (`inside`, `above`, `below`) or
//! its complement (`outside`). The measurement's confidence interval is
//! [m − kσ − a, m + kσ + a], with σ the standard error (from independent replicas
//! and the autocorrelation time) and a the documented systematic allowance. The
//! check is *supported* when the confidence interval lies wholly on the claim's
//! side, *contradicted* when it lies wholly on the other side, and *inconclusive*
//! when it straddles the boundary: the error is too large to decide.

use crate::observe::fit::{linear_fit, quadratic_fit};
use crate::report::Report;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

/// A sweep's (values, means, standard errors), sorted by value, and the fewest
/// degrees of freedom of their errors.
type Columns = (Vec<f64>, Vec<f64>, Vec<f64>, f64);

#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Measure {
    /// An observable of the run report (per run).
    Observable { name: String },
    /// The exponent ν of −ln(P/P(0)) ≈ β|c_x|^ν, fitted to the c_x histogram over
    /// range[0] ≤ P/P(0) ≤ range[1] (per run). A narrow range gives the local exponent.
    Exponent { range: [f64; 2] },
    /// The observable minus the analytic prediction the run report gives for it
    /// (PHYSICS.md §6, computed by `theory`, never by the code it checks).
    Deviation { observable: String },
    /// The sweep value at which a fit of the observable against the swept key
    /// crosses `level`, with its propagated error.
    Crossing {
        observable: String,
        #[serde(default)]
        level: f64,
        #[serde(default)]
        fit: FitKind,
    },
    /// The smallest increase of the observable between consecutive sweep values
    /// (sorted): above 0 means it rises at every step, whatever the shape.
    SmallestStep { observable: String },
    /// A per-run measure `of` fitted linearly against the swept key and evaluated
    /// where the key is 0: the step → 0 limit of a first-order integration error
    /// (sweep over `forcing.step`), with the fit's error; any point's caveat, or a
    /// χ² that rejects the line (`misfit`), makes it undecided.
    Extrapolated { of: Box<Measure> },
    /// The Hill estimate s of P(c_x) ~ |c_x|^(−s) above `threshold` (one of
    /// `observe::tails::VELOCITY_THRESHOLDS`; random rules; per run).
    Hill { threshold: f64 },
    /// The relative excess of P(c_x) over the Gaussian at the centre,
    /// P/P_Gauss − 1 averaged over the bins within |c_x| ≤ 0.3 (per run): negative
    /// when small velocities are underpopulated.
    CentralExcess,
    /// A per-run measure `of` at each sweep value minus its value at the sweep
    /// value `reference`, or, without `reference`, at the check's `baseline` run
    /// (independent seeds, errors added in quadrature).
    Difference {
        of: Box<Measure>,
        #[serde(default)]
        reference: Option<f64>,
    },
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum FitKind {
    #[default]
    Linear,
    Quadratic,
}

impl Measure {
    /// Checks the parameters against the check's sweep values (none without a
    /// sweep) and whether it has a baseline run. Errors are (key, message).
    pub fn validate(&self, values: &[f64], baseline: bool) -> Result<(), (&'static str, String)> {
        let points = values.len();
        if baseline && !matches!(self, Measure::Difference { reference: None, .. }) {
            return Err(("baseline", "a baseline run is used only by a difference without `reference`".into()));
        }
        let need = |n: usize, what: &str| {
            if points < n {
                Err(("sweep", format!("{what} needs a sweep of at least {n} values")))
            } else {
                Ok(())
            }
        };
        match self {
            Measure::Observable { .. } | Measure::Deviation { .. } | Measure::CentralExcess => Ok(()),
            Measure::Exponent { range: [lo, hi] } => {
                if lo.is_finite() && hi.is_finite() && 0.0 < *lo && lo < hi && *hi <= 1.0 {
                    Ok(())
                } else {
                    Err(("measure.range", format!("[{lo}, {hi}]: need 0 < range[0] < range[1] ≤ 1 (fractions of P(0))")))
                }
            }
            Measure::Crossing { level, fit, .. } => {
                if !level.is_finite() {
                    return Err(("measure.level", format!("{level} is not a finite number")));
                }
                need(if *fit == FitKind::Quadratic { 4 } else { 3 }, "a crossing")
            }
            Measure::SmallestStep { .. } => need(2, "smallest-step"),
            Measure::Extrapolated { of } => {
                if !of.per_run() {
                    return Err(("measure.of", "the extrapolation is taken of a per-run measure (observable, deviation, exponent, hill, central-excess)".into()));
                }
                of.validate(&[], false).map_err(|(_, m)| ("measure.of", m))?;
                if values.iter().any(|v| *v <= 0.0) {
                    return Err(("sweep", "an extrapolation to 0 needs sweep values > 0".into()));
                }
                need(3, "an extrapolation")
            }
            Measure::Hill { threshold } => {
                if crate::observe::tails::VELOCITY_THRESHOLDS.contains(threshold) {
                    Ok(())
                } else {
                    Err(("measure.threshold", format!("{threshold}: the Hill estimates are kept at |c_x| = {:?}", crate::observe::tails::VELOCITY_THRESHOLDS)))
                }
            }
            Measure::Difference { of, reference } => {
                if !of.per_run() {
                    return Err(("measure.of", "the difference is taken of a per-run measure (observable, deviation, exponent, hill, central-excess)".into()));
                }
                of.validate(&[], false).map_err(|(_, m)| ("measure.of", m))?;
                match reference {
                    Some(r) if !values.contains(r) => Err(("measure.reference", format!("{r} is not one of the sweep values {values:?}"))),
                    Some(_) => need(2, "a difference against a sweep value"),
                    None if baseline => Ok(()),
                    None => Err(("measure.reference", "give a sweep value as `reference`, or a [check.baseline] run".into())),
                }
            }
        }
    }

    /// Checks what depends on the scene: the observable must be one the scene's
    /// model reports, the reference one of the sweep values.
    pub fn validate_for(&self, scene: &Scene) -> Result<(), (&'static str, String)> {
        let names = crate::run::observable_names(scene);
        match self {
            Measure::Difference { of, .. } => of.validate_for(scene).map_err(|(_, m)| ("measure.of", m)),
            Measure::Hill { .. } => {
                if !crate::run::random_rule(scene) {
                    Err(("measure", "Hill estimates are kept for the random rules only".into()))
                } else {
                    Ok(())
                }
            }
            Measure::Extrapolated { of } => of.validate_for(scene).map_err(|(_, m)| ("measure.of", m)),
            Measure::Observable { name: o } | Measure::Crossing { observable: o, .. } | Measure::SmallestStep { observable: o } => {
                if names.contains(&o.as_str()) {
                    Ok(())
                } else {
                    Err(("measure", format!("`{o}` is not an observable of this scene's model; it has: {}", names.join(", "))))
                }
            }
            Measure::Deviation { observable } => {
                if !names.contains(&observable.as_str()) {
                    return Err(("measure.observable", format!("`{observable}` is not an observable of this scene's model; it has: {}", names.join(", "))));
                }
                if crate::run::predictions(scene).iter().any(|(k, _, _)| k == observable) {
                    Ok(())
                } else {
                    Err(("measure.observable", format!("there is no analytic prediction of `{observable}` for this scene")))
                }
            }
            Measure::Exponent { .. } | Measure::CentralExcess => Ok(()),
        }
    }

    /// The report observable behind the measure, if it is one (for the figure of
    /// the observable against the swept key).
    pub fn swept_observable(&self) -> Option<&str> {
        match self {
            Measure::Observable { name: o }
            | Measure::Crossing { observable: o, .. }
            | Measure::SmallestStep { observable: o }
            | Measure::Deviation { observable: o } => Some(o),
            Measure::Extrapolated { of } => of.swept_observable(),
            Measure::Difference { of, .. } => of.swept_observable(),
            Measure::Exponent { .. } | Measure::Hill { .. } | Measure::CentralExcess => None,
        }
    }

    /// Whether the measure reads the c_x histogram (and so its per-snapshot series,
    /// for its error).
    pub fn reads_histogram(&self) -> bool {
        match self {
            Measure::Exponent { .. } | Measure::CentralExcess => true,
            Measure::Extrapolated { of } | Measure::Difference { of, .. } => of.reads_histogram(),
            Measure::Observable { .. } | Measure::Deviation { .. } | Measure::Crossing { .. } | Measure::SmallestStep { .. } | Measure::Hill { .. } => false,
        }
    }

    /// Whether the measure gives one value per run (rather than one per sweep).
    pub fn per_run(&self) -> bool {
        matches!(
            self,
            Measure::Observable { .. } | Measure::Deviation { .. } | Measure::Exponent { .. } | Measure::Hill { .. } | Measure::CentralExcess
        )
    }

    /// One line saying what is measured.
    pub fn describe(&self) -> String {
        match self {
            Measure::Observable { name } => name.clone(),
            Measure::Deviation { observable } => format!("{observable} minus its analytic prediction"),
            Measure::Exponent { range: [lo, hi] } => format!("ν of −ln P(c_x) ∝ |c_x|^ν over {lo:e} ≤ P/P(0) ≤ {hi}"),
            Measure::Crossing { observable, level, fit } => format!("where {observable} = {level} ({fit:?} fit)").to_lowercase(),
            Measure::SmallestStep { observable } => format!("smallest step of {observable} between consecutive sweep values"),
            Measure::Extrapolated { of } => format!("{}, extrapolated linearly to a swept value of 0", of.describe()),
            Measure::Hill { threshold } => format!("Hill exponent of P(c_x) above |c_x| = {threshold}"),
            Measure::CentralExcess => format!("P(c_x)/P_Gauss − 1 within |c_x| ≤ {CENTRAL}"),
            Measure::Difference { of, reference: Some(r) } => format!("{} minus its value at {r}", of.describe()),
            Measure::Difference { of, reference: None } => format!("{} minus its value in the baseline run", of.describe()),
        }
    }

    /// The measured values: one per run for per-run measures, one per value for the
    /// sweep measures. `runs` are (label, sweep value, report); a failed run is None;
    /// a check's baseline run comes last, labelled `baseline`, with no sweep value.
    pub fn evaluate(&self, runs: &[(String, Option<f64>, Option<&Report>)]) -> Vec<Value> {
        let per_run = |f: &dyn Fn(&Report) -> Option<Value>| {
            runs.iter()
                .map(|(label, _, r)| match r.and_then(f) {
                    Some(v) => Value { label: label.clone(), ..v },
                    None => Value::missing(label, "not measurable: see the run's warnings"),
                })
                .collect()
        };
        let series = |name: &str| -> Result<Columns, Value> {
            let mut v: Vec<(f64, f64, f64)> = Vec::new();
            let mut dof = f64::INFINITY;
            for (label, x, r) in runs {
                let Some(e) = r.and_then(|r| r.observables.get(name)) else {
                    return Err(Value::missing("sweep", &format!("{label}: the run failed or has no {name}")));
                };
                if !(e.mean.is_finite() && e.stderr.is_finite() && e.stderr > 0.0) {
                    return Err(Value::missing("sweep", &format!("{label}: {name} has no error bar")));
                }
                if !e.reliable {
                    return Err(Value::missing("sweep", &format!("{label}: the error of {name} may be underestimated (run longer)")));
                }
                // The observable `stretched_exponent` is the `exponent` measure over
                // run::STRETCHED_RANGE: it cannot decide where that measure cannot.
                if name == "stretched_exponent" {
                    let range = [crate::run::STRETCHED_RANGE.0, crate::run::STRETCHED_RANGE.1];
                    let exponent = Measure::Exponent { range };
                    if let Some(why) = exponent.evaluate(&[(label.clone(), *x, *r)])[0].caveat.take() {
                        return Err(Value::missing("sweep", &format!("{label}: {why}")));
                    }
                }
                v.push((x.expect("sweep measures have a sweep"), e.mean, e.stderr));
                dof = dof.min(dof_of(e.dof));
            }
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            Ok((v.iter().map(|p| p.0).collect(), v.iter().map(|p| p.1).collect(), v.iter().map(|p| p.2).collect(), dof))
        };
        match self {
            Measure::Observable { name } => per_run(&|r| {
                let e = r.observables.get(name.as_str())?;
                e.mean.is_finite().then(|| Value::of_estimate(e.mean, e))
            }),
            Measure::Deviation { observable } => per_run(&|r| {
                let e = r.observables.get(observable.as_str())?;
                let t = r.theory.get(observable.as_str())?;
                e.mean.is_finite().then(|| Value { detail: format!("{:.4} against {t:.4}", e.mean), ..Value::of_estimate(e.mean - t, e) })
            }),
            Measure::Exponent { range: [lo, hi] } => per_run(&|r| {
                let (e, bins, deepest) = crate::observe::tails::stretched_exponent(r.histograms.get("c_x")?, *lo, *hi)?;
                // The fit must reach within a decade of the range it was asked for.
                let caveat = (deepest > 10.0 * lo)
                    .then(|| format!("the histogram is precise only down to P/P(0) = {deepest:.1e}, not near {lo:e}: run longer"));
                Some(Value { label: String::new(), mean: e.mean, stderr: e.stderr, dof: dof_of(e.dof), detail: format!("{bins} bins, down to P/P(0) = {deepest:.1e}"), caveat })
            }),
            Measure::CentralExcess => per_run(&|r| {
                let e = crate::observe::tails::central_excess(r.histograms.get("c_x")?, CENTRAL)?;
                Some(Value { detail: format!("bins within |c_x| ≤ {CENTRAL}"), ..Value::of_estimate(e.mean, &e) })
            }),
            Measure::Hill { threshold } => per_run(&|r| {
                let h = r.tails.as_ref()?.velocity_hill.iter().find(|h| h.threshold == *threshold)?;
                h.exponent.mean.is_finite().then(|| Value { detail: format!("{} values above", h.count), ..Value::of_estimate(h.exponent.mean, &h.exponent) })
            }),
            Measure::Crossing { observable, level, fit } => {
                let (x, y, s, points_dof) = match series(observable) {
                    Ok(v) => v,
                    Err(e) => return vec![e],
                };
                let y: Vec<f64> = y.iter().map(|v| v - level).collect();
                let x0 = x.iter().sum::<f64>() / x.len() as f64;
                let ((root, err), chi2, dof) = match fit {
                    FitKind::Linear => {
                        let f = linear_fit(&x, &y, &s, x0);
                        (f.root(), f.chi2, f.dof)
                    }
                    FitKind::Quadratic => {
                        let f = quadratic_fit(&x, &y, &s, x0);
                        (f.root(), f.chi2, f.dof)
                    }
                };
                let caveat = if !root.is_finite() {
                    Some("the fit does not cross the level".to_string())
                } else if !(x[0] <= root && root <= x[x.len() - 1]) {
                    Some(format!("the crossing {root:.4} lies outside the swept range: widen the sweep"))
                } else {
                    misfit(chi2, dof)
                };
                vec![Value { label: "sweep".into(), mean: root, stderr: err, dof: points_dof, detail: format!("χ² = {chi2:.1} for {dof} dof"), caveat }]
            }
            Measure::Extrapolated { of } => {
                let values = of.evaluate(runs);
                let mut points: Vec<(f64, f64, f64)> = Vec::new();
                let mut dof = f64::INFINITY;
                for ((label, x, _), v) in runs.iter().zip(&values) {
                    if let Some(why) = &v.caveat {
                        return vec![Value::missing("sweep → 0", &format!("{label}: {why}"))];
                    }
                    if !(v.mean.is_finite() && v.stderr > 0.0) {
                        return vec![Value::missing("sweep → 0", &format!("{label}: no value with an error bar"))];
                    }
                    points.push((x.expect("sweep measures have a sweep"), v.mean, v.stderr));
                    dof = dof.min(v.dof);
                }
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (x, y, s): (Vec<f64>, Vec<f64>, Vec<f64>) =
                    (points.iter().map(|p| p.0).collect(), points.iter().map(|p| p.1).collect(), points.iter().map(|p| p.2).collect());
                let f = linear_fit(&x, &y, &s, 0.0);
                let points: Vec<String> = x.iter().zip(&y).map(|(a, b)| format!("{b:.4} at {a}")).collect();
                vec![Value {
                    label: "sweep → 0".into(),
                    mean: f.c0,
                    stderr: f.var_c0.sqrt(),
                    dof,
                    detail: format!("slope {:.3} ± {:.3}; χ² = {:.1} for {} dof; {}", f.c1, f.var_c1.sqrt(), f.chi2, f.dof, points.join(", ")),
                    caveat: misfit(f.chi2, f.dof),
                }]
            }
            Measure::SmallestStep { observable } => {
                let (x, y, s, dof) = match series(observable) {
                    Ok(v) => v,
                    Err(e) => return vec![e],
                };
                // Every step is judged: the smallest mean need not be the least certain.
                (1..x.len())
                    .map(|k| Value {
                        label: format!("{} → {}", x[k - 1], x[k]),
                        mean: y[k] - y[k - 1],
                        stderr: (s[k] * s[k] + s[k - 1] * s[k - 1]).sqrt(),
                        dof: welch_dof(s[k], dof, s[k - 1], dof),
                        detail: format!("{:.5} → {:.5}", y[k - 1], y[k]),
                        caveat: None,
                    })
                    .collect()
            }
            Measure::Difference { of, reference } => {
                let values = of.evaluate(runs);
                let k = match reference {
                    Some(x0) => runs.iter().position(|(_, x, _)| *x == Some(*x0)),
                    None => runs.iter().position(|(label, x, _)| x.is_none() && label == BASELINE),
                }
                .expect("validated: the reference is a sweep value or the baseline");
                let base = values[k].clone();
                values
                    .into_iter()
                    .enumerate()
                    .filter(|(j, _)| *j != k)
                    .map(|(_, v)| Value {
                        label: v.label,
                        mean: v.mean - base.mean,
                        stderr: (v.stderr * v.stderr + base.stderr * base.stderr).sqrt(),
                        dof: welch_dof(v.stderr, v.dof, base.stderr, base.dof),
                        detail: format!("{:.5} against {:.5}", v.mean, base.mean),
                        caveat: v.caveat.or_else(|| base.caveat.clone()),
                    })
                    .collect()
            }
        }
    }
}

/// Why a fit over a sweep cannot decide: its χ² rejects the fitted curve at
/// `MISFIT_P` (the points' errors are calibrated, verification/reports/coverage.md,
/// so a large χ² is a curve that does not describe them, and the fit's error,
/// which assumes it does, would not be the error of the crossing or the limit).
/// A χ² within reach of chance leaves the fit's error as it is: scaling it by
/// √(χ²/dof) when that exceeds 1, as before, made it 15–20 % too large on average.
fn misfit(chi2: f64, dof: usize) -> Option<String> {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    if dof == 0 {
        return None;
    }
    let p = 1.0 - ChiSquared::new(dof as f64).expect("dof > 0").cdf(chi2);
    (p < MISFIT_P).then(|| format!("the fitted curve does not describe the points (χ² = {chi2:.1} for {dof} dof, p = {p:.1e}): narrow the sweep or fit a higher order"))
}

/// The degrees of freedom an estimate's error is judged with: its own, or, where
/// it has none (a functional of a histogram without its series), the fewest
/// `observe::stats::MIN_DOF` that a reliable error has.
fn dof_of(dof: f64) -> f64 {
    if dof.is_nan() {
        crate::observe::stats::MIN_DOF
    } else {
        dof
    }
}

/// Welch–Satterthwaite degrees of freedom of the error of a difference of two
/// independent estimates (Welch 1947): (s1² + s2²)² / (s1⁴/ν1 + s2⁴/ν2).
fn welch_dof(s1: f64, nu1: f64, s2: f64, nu2: f64) -> f64 {
    let (a, b) = (s1 * s1, s2 * s2);
    let denominator = a * a / nu1 + b * b / nu2;
    if denominator > 0.0 {
        (a + b) * (a + b) / denominator
    } else {
        nu1.min(nu2)
    }
}

/// The χ² p-value below which a sweep's fit is rejected (`misfit`).
pub const MISFIT_P: f64 = 1e-3;

/// The label of a check's baseline run.
pub const BASELINE: &str = "baseline";

/// Half-width of the central region of `central-excess`: the bins within
/// |c_x| ≤ 0.3, where the Gaussian falls by less than 10 %.
const CENTRAL: f64 = 0.3;

/// A measured value with its standard error.
#[derive(Clone, Debug, Serialize)]
pub struct Value {
    pub label: String,
    pub mean: f64,
    pub stderr: f64,
    /// Degrees of freedom of `stderr` (infinite for an exact value): the
    /// criterion's k is taken as a Student-t quantile of them.
    pub dof: f64,
    pub detail: String,
    /// Why the value cannot decide the check (its verdict is then inconclusive):
    /// the fit range was not reached, the crossing was extrapolated, the error may
    /// be underestimated.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub caveat: Option<String>,
}

impl Value {
    fn missing(label: &str, why: &str) -> Self {
        Value { label: label.into(), mean: f64::NAN, stderr: f64::NAN, dof: f64::NAN, detail: String::new(), caveat: Some(why.into()) }
    }

    /// `mean` with the error of the estimate `e`; an error that may be
    /// underestimated (short run) cannot decide.
    fn of_estimate(mean: f64, e: &crate::observe::Estimate) -> Self {
        let caveat = (!e.reliable).then(|| "the error may be underestimated (short run against τ_int): run longer".to_string());
        Value { label: String::new(), mean, stderr: e.stderr, dof: dof_of(e.dof), detail: String::new(), caveat }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    #[serde(rename = "supported")]
    Supported,
    #[serde(rename = "contradicted")]
    Contradicted,
    #[serde(rename = "inconclusive")]
    Inconclusive,
    #[serde(rename = "not implemented")]
    NotImplemented,
    /// The readings of the claim disagree (a claim-level verdict only).
    #[serde(rename = "depends on reading")]
    DependsOnReading,
}

impl Verdict {
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "inconclusive",
            Verdict::NotImplemented => "not implemented",
            Verdict::DependsOnReading => "depends on reading",
        }
    }

    /// The verdict of a claim judged under several readings: theirs when they all
    /// agree; `not implemented` when a reading lacks its model; otherwise
    /// `depends on reading` (a supported or contradicted claim is one that every
    /// reading supports or contradicts).
    pub fn of_readings(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
        let v: Vec<Verdict> = verdicts.into_iter().collect();
        match v.first() {
            None => Verdict::Inconclusive,
            Some(&first) if v.iter().all(|&x| x == first) => first,
            _ if v.contains(&Verdict::NotImplemented) => Verdict::NotImplemented,
            _ => Verdict::DependsOnReading,
        }
    }

    /// The verdict of several checks that must all hold: any contradiction
    /// contradicts, any missing model or undecided check leaves it open; nothing
    /// to judge decides nothing.
    pub fn all(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
        let v: Vec<Verdict> = verdicts.into_iter().collect();
        if v.is_empty() {
            Verdict::Inconclusive
        } else if v.contains(&Verdict::Contradicted) {
            Verdict::Contradicted
        } else if v.contains(&Verdict::NotImplemented) {
            Verdict::NotImplemented
        } else if v.contains(&Verdict::Inconclusive) {
            Verdict::Inconclusive
        } else {
            Verdict::Supported
        }
    }
}

/// Where the true value must lie for the claim to hold (exactly one of `inside`,
/// `outside`, `above`, `below`), the number k of standard errors, and the
/// systematic allowance a (finite N, truncated theory, ...: say which in `why`).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Criterion {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inside: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub above: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below: Option<f64>,
    #[serde(default = "three")]
    pub k: f64,
    #[serde(default)]
    pub allowance: f64,
}

fn three() -> f64 {
    3.0
}

impl Criterion {
    /// The interval and whether the claim wants the value inside it (false: outside).
    fn interval(&self) -> ([f64; 2], bool) {
        match (self.inside, self.outside, self.above, self.below) {
            (Some(i), None, None, None) => (i, true),
            (None, Some(o), None, None) => (o, false),
            (None, None, Some(a), None) => ([a, f64::INFINITY], true),
            (None, None, None, Some(b)) => ([f64::NEG_INFINITY, b], true),
            _ => unreachable!("validated: exactly one bound"),
        }
    }

    /// Errors are (key, message).
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let set = [self.inside.is_some(), self.outside.is_some(), self.above.is_some(), self.below.is_some()];
        if set.iter().filter(|b| **b).count() != 1 {
            return Err(("", "give exactly one of inside = [lo, hi], outside = [lo, hi], above = x, below = x".into()));
        }
        for (key, range) in [("inside", self.inside), ("outside", self.outside)] {
            if let Some([lo, hi]) = range {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err((key, format!("[{lo}, {hi}]: need finite lo < hi")));
                }
            }
        }
        for (key, bound) in [("above", self.above), ("below", self.below)] {
            if let Some(b) = bound.filter(|b| !b.is_finite()) {
                return Err((key, format!("{b} is not a finite number")));
            }
        }
        if !(self.k.is_finite() && self.k > 0.0) {
            return Err(("k", format!("{}: the number of standard errors must be positive", self.k)));
        }
        if !(self.allowance.is_finite() && self.allowance >= 0.0) {
            return Err(("allowance", format!("{}: the systematic allowance must be ≥ 0", self.allowance)));
        }
        Ok(())
    }

    pub fn describe(&self) -> String {
        let ([lo, hi], inside) = self.interval();
        let bound = match (lo.is_finite(), hi.is_finite(), inside) {
            (true, true, true) => format!("in [{lo}, {hi}]"),
            (true, true, false) => format!("outside [{lo}, {hi}]"),
            (true, false, _) => format!("> {lo}"),
            _ => format!("< {hi}"),
        };
        if self.allowance > 0.0 {
            format!("{bound} at {}σ + {}", self.k, self.allowance)
        } else {
            format!("{bound} at {}σ", self.k)
        }
    }

    /// As [`Criterion::judge`], each of `looks` looks at the k that pays for them,
    /// as a Student-t quantile of the error's `dof` ([`super::stages::per_look_k`]).
    pub fn judge_looks(&self, mean: f64, stderr: f64, dof: f64, looks: usize) -> (Verdict, f64) {
        Criterion { k: super::stages::per_look_k(self.k, looks, dof), ..self.clone() }.judge(mean, stderr)
    }

    /// As [`Criterion::describe`], with the k each of `looks` looks is judged at.
    pub fn describe_looks(&self, looks: usize) -> String {
        if looks <= 1 {
            return self.describe();
        }
        format!("{} ({looks} looks: {:.2}σ at ∞ dof)", self.describe(), super::stages::per_look_k(self.k, looks, f64::INFINITY))
    }

    /// The signed distance of `mean` from the boundary it must clear (None when the
    /// criterion has two boundaries and `mean` lies between them on the wrong
    /// side of neither: the nearest one counts).
    pub fn gap(&self, mean: f64) -> Option<f64> {
        if !mean.is_finite() {
            return None;
        }
        let ([lo, hi], _) = self.interval();
        let d = [lo, hi].iter().filter(|b| b.is_finite()).map(|b| mean - b).min_by(|a, b| a.abs().total_cmp(&b.abs()));
        d
    }

    /// The verdict for a measured value, and the slack: how far the confidence
    /// interval is from the boundary (≥ 0 when decided, in the measured units).
    pub fn judge(&self, mean: f64, stderr: f64) -> (Verdict, f64) {
        if !(mean.is_finite() && stderr.is_finite() && stderr >= 0.0) {
            return (Verdict::Inconclusive, f64::NAN);
        }
        let half = self.k * stderr + self.allowance;
        let (lo_ci, hi_ci) = (mean - half, mean + half);
        let ([lo, hi], want_inside) = self.interval();
        let within = lo <= lo_ci && hi_ci <= hi;
        let apart = hi_ci < lo || lo_ci > hi;
        // Distance from the confidence interval to the nearest boundary.
        let slack = if within {
            (lo_ci - lo).min(hi - hi_ci)
        } else if apart {
            (lo - hi_ci).max(lo_ci - hi)
        } else {
            0.0
        };
        let verdict = match (within, apart, want_inside) {
            (true, _, true) | (_, true, false) => Verdict::Supported,
            (_, true, true) | (true, _, false) => Verdict::Contradicted,
            _ => Verdict::Inconclusive,
        };
        (verdict, slack)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(text: &str) -> Criterion {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn verdicts_follow_the_confidence_interval() {
        let inside = c("inside = [1.9, 2.1]\nk = 3");
        assert_eq!(inside.judge(2.0, 0.01).0, Verdict::Supported);
        assert_eq!(inside.judge(2.08, 0.01).0, Verdict::Inconclusive);
        assert_eq!(inside.judge(2.2, 0.01).0, Verdict::Contradicted);
        assert_eq!(inside.judge(2.0, 0.1).0, Verdict::Inconclusive);
        let outside = c("outside = [1.9, 2.1]");
        assert_eq!(outside.judge(2.0, 0.01).0, Verdict::Contradicted);
        assert_eq!(outside.judge(1.5, 0.01).0, Verdict::Supported);
        let above = c("above = 0.0\nallowance = 0.1");
        assert_eq!(above.judge(0.5, 0.1).0, Verdict::Supported);
        assert_eq!(above.judge(0.3, 0.1).0, Verdict::Inconclusive);
        assert_eq!(above.judge(-0.5, 0.1).0, Verdict::Contradicted);
        assert_eq!(above.judge(f64::NAN, 0.1).0, Verdict::Inconclusive);
        let (_, slack) = above.judge(0.5, 0.1);
        assert!((slack - 0.1).abs() < 1e-12);
    }

    /// Calibrates the binning allowance of the exponent claims: the exact bin
    /// averages of the Gaussian marginal, on the scenes' bins (width 0.1, and 0.2
    /// for the deep tail), fitted as the runs are, give ν = 2 to within 0.002 over
    /// the experiments' range and 0.01 over the deep tail.
    #[test]
    fn a_binned_gaussian_has_exponent_two() {
        for (bins, range, allowance) in [(100, [1e-5, 0.5], 0.002), (50, [1e-6, 1e-3], 0.01), (100, [1e-3, 0.5], 0.002)] {
            let edges: Vec<f64> = (0..=bins).map(|k| -5.0 + 10.0 * k as f64 / bins as f64).collect();
            let density: Vec<f64> =
                (0..bins).map(|k| 0.5 * (libm::erf(edges[k + 1]) - libm::erf(edges[k])) / (edges[k + 1] - edges[k])).collect();
            let stderr = density.iter().map(|d| 0.01 * d).collect();
            let h = crate::observe::Histogram { edges, density, stderr, outside: 0.0, counts: vec![0; bins], count_stderr: vec![0.0; bins], series: None };
            let (nu, n, _) = crate::observe::tails::stretched_exponent(&h, range[0], range[1]).unwrap();
            println!("bins {bins}, range {range:?}: ν = {:.5} from {n} bins (allowance {allowance})", nu.mean);
            assert!((nu.mean - 2.0).abs() < allowance, "{}", nu.mean);
        }
    }

    #[test]
    fn bad_criteria_are_rejected() {
        for text in ["above = 1.0\nbelow = 2.0", "k = 3", "inside = [2.0, 1.0]", "above = 1.0\nk = 0", "below = 1.0\nallowance = -1"] {
            assert!(c(text).validate().is_err(), "{text}");
        }
    }

    #[test]
    fn all_checks_must_hold() {
        use Verdict::*;
        assert_eq!(Verdict::all([Supported, Supported]), Supported);
        assert_eq!(Verdict::all([Supported, Inconclusive]), Inconclusive);
        assert_eq!(Verdict::all([Inconclusive, Contradicted]), Contradicted);
        assert_eq!(Verdict::all([Supported, NotImplemented]), NotImplemented);
        assert_eq!(Verdict::all([]), Inconclusive);
    }
}
