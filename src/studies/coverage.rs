//! The coverage study (verification/reports/coverage.md, `granular report
//! coverage`): whether each estimator's standard error means what it says.
//!
//! For every estimator a verdict or a golden file uses, a cheap scene is run at
//! many independent seeds, and the value each seed gives is set against the error
//! it reports: the ratio of the seeds' scatter to the root mean square of the
//! reported errors (1 for a calibrated error; its own uncertainty is
//! ratio/√(2(n − 1)) for n seeds), and the coverage of the ±1σ and ±3σ intervals
//! around the truth — the exact value where there is one, else the mean of the
//! other seeds (whose own error enters the interval). Each seed's misses of ±3σ are
//! set against a Student-t error of its own degrees of freedom (`Value::dof`),
//! and the coverage of the interval the audit judges a 3σ criterion with (±k_ν,
//! the t quantile of Φ(3)) is given beside. Calibrated means a ratio in
//! [0.8, 1.25] and the audit's interval covering at least 99 %. The values are computed by the
//! audit's own measures (`audit::measure::Measure::evaluate`), so what is checked
//! is what the verdicts use; values that cannot decide (a caveat: an error that may
//! be underestimated, a fit that did not reach its range) are left out and counted.
//!
//! Then the golden files: under a change of seed only, the p-values of `granular
//! golden` against each scene's reference must be uniform (a Kolmogorov–Smirnov
//! test at 1 %), and a small real change (α + 0.01) must be caught (p < 0.001).
//! And the warm-up of the sixth moment: a3 of the homogeneous cooling state against
//! the warm-up length.

use super::lab::{Halt, Lab};
use super::{free_cooling_scene, Budget};
use crate::audit::measure::{FitKind, Measure, Value};
use crate::golden;
use crate::observe::stats::{ks_uniform, mean_and_stderr};
use crate::report::Report;
use crate::scene::Scene;
use std::fmt::Write as _;
use std::path::Path;

/// One estimator on one cheap scene.
pub struct Case {
    /// The estimator, as the report names it.
    pub estimator: &'static str,
    /// What in the project uses it.
    pub used_by: &'static str,
    pub measure: Measure,
    pub scene: Scene,
    /// A swept key and its values, for the measures over a sweep.
    pub sweep: Option<(&'static str, Vec<f64>)>,
    /// The exact expectation, where there is one.
    pub exact: Option<f64>,
}

/// What the seeds of one case give.
#[derive(Clone, Debug)]
pub struct Row {
    pub estimator: &'static str,
    pub used_by: &'static str,
    pub scene: String,
    pub seeds: usize,
    /// Seeds whose value could not decide (a caveat) or was not measured.
    pub left_out: usize,
    pub mean: f64,
    /// The seeds' standard deviation over the root mean square of their errors.
    pub ratio: f64,
    pub ratio_error: f64,
    pub within_1: f64,
    pub within_3: f64,
    /// Seeds outside ±3σ, and the number expected if each seed's error were a
    /// Student-t error of its own degrees of freedom (Σ 2·T_ν(−3)).
    pub misses_3: usize,
    pub expected_misses_3: f64,
    /// The share within the interval the audit judges a 3σ criterion with: ±k_ν,
    /// the Student-t quantile of Φ(3) for each seed's degrees of freedom
    /// (`audit::stages::per_look_k` at one look).
    pub within_audit: f64,
    /// Mean minus the exact value, with its error (cases with an exact value).
    pub bias: Option<(f64, f64)>,
    pub wall_seconds: f64,
}

impl Row {
    /// Ratio in [0.8, 1.25] and the audit's 3σ interval covering ≥ 99 %.
    pub fn calibrated(&self) -> bool {
        (0.8..=1.25).contains(&self.ratio) && self.within_audit >= 0.99
    }

    /// Seeds outside the audit's interval.
    pub fn audit_misses(&self) -> usize {
        ((1.0 - self.within_audit) * (self.seeds - self.left_out) as f64).round() as usize
    }
}

fn observable(name: &str) -> Measure {
    Measure::Observable { name: name.into() }
}

/// A scene from its TOML text (the study's scenes are fixed and valid).
fn scene(text: &str) -> Scene {
    Scene::parse(text, "coverage scene", &[]).expect("the coverage scenes are valid")
}

fn thermostat(d: usize, alpha: f64, n: usize, samples: usize, bins: usize) -> Scene {
    scene(&format!(
        "dimension = {d}\nparticles = {n}\nreplicas = 4\n[collision]\nrule = \"constant\"\nalpha = {alpha}\n[forcing]\nkind = \"white-noise\"\nstrength = 1.0\n\
         [sampling]\nwarmup = 20.0\nsamples = {samples}\ninterval = 0.5\nbins = {bins}\n"
    ))
}

/// The cases, in the order of the report.
pub fn cases() -> Vec<Case> {
    let t2 = thermostat(2, 0.8, 2000, 400, 100);
    let moments = |estimator, name: &str| Case { estimator, used_by: "claims 2, 4, 11, 12; goldens", measure: observable(name), scene: t2.clone(), sweep: None, exact: None };
    let cooling = free_cooling_scene(2, 0.8, 2000, 4, 200, 1, 20.0);
    let multiplicative = scene(
        "dimension = 2\nparticles = 2000\nreplicas = 4\n[collision]\nrule = \"constant\"\nalpha = 0.9\n[forcing]\nkind = \"multiplicative\"\nstrength = 1.0\ndelta = 0.6\n\
         [sampling]\nwarmup = 30.0\nsamples = 300\ninterval = 2.0\nbins = 120\nc_max = 6.0\n",
    );
    let correlated = scene(
        "dimension = 1\nparticles = 2000\nreplicas = 4\n[collision]\nrule = \"correlated\"\nalpha0 = 0.85\nR = 3.0\nv0 = 1.0\n[forcing]\nkind = \"none\"\n\
         [sampling]\nwarmup = 50.0\nsamples = 400\ninterval = 0.5\nbins = 200\nc_max = 10.0\n",
    );
    let instantaneous = scene(
        "dimension = 1\nparticles = 1000\nreplicas = 4\n[collision]\nrule = \"correlated\"\nalpha0 = 0.85\nR = 3.0\n[forcing]\nkind = \"none\"\n\
         [sampling]\nwarmup = 50.0\nsamples = 300\ninterval = 0.5\nbins = 200\nc_max = 10.0\n",
    );
    let uncorrelated = scene(
        "dimension = 1\nparticles = 2000\nreplicas = 4\n[collision]\nrule = \"random\"\nmu = { family = \"uniform\", lo = 0.0, hi = 1.6 }\n[forcing]\nkind = \"none\"\n\
         [sampling]\nwarmup = 50.0\nsamples = 400\ninterval = 0.5\nbins = 200\nc_max = 20.0\n",
    );
    let rough = scene(
        "dimension = 2\nparticles = 2000\nreplicas = 4\n[collision]\nrule = \"rough\"\nalpha_n = 0.7\nalpha_t = 0.0\n[forcing]\nkind = \"white-noise\"\nstrength = 1.0\n\
         [sampling]\nwarmup = 40.0\nsamples = 400\ninterval = 0.5\n",
    );
    let multiplicative_steps = {
        let mut s = multiplicative.clone();
        s.sampling.interval = 1.0;
        s
    };
    vec![
        moments("temperature T (moments with τ_int)", "temperature"),
        moments("a2 (moments with τ_int)", "a2"),
        moments("a3 (moments with τ_int)", "a3"),
        moments("kurtosis (moments with τ_int)", "kurtosis"),
        Case {
            estimator: "dissipation rate (rate of totals)",
            used_by: "goldens; balance checks",
            measure: observable("dissipation_rate"),
            scene: t2.clone(),
            sweep: None,
            // The injection d·D in the centre-of-mass frame: (1 − 1/N) of it.
            exact: Some(2.0 * (1.0 - 1.0 / 2000.0)),
        },
        Case { estimator: "a2 of the homogeneous cooling state", used_by: "goldens; tests/free_cooling.rs", measure: observable("a2"), scene: cooling.clone(), sweep: None, exact: None },
        Case { estimator: "energy drift rate d ln T/dτ (free cooling)", used_by: "goldens", measure: observable("energy_drift_rate"), scene: cooling.clone(), sweep: None, exact: None },
        Case { estimator: "reduced cooling rate ζ/(n√T)", used_by: "goldens; tests/free_cooling.rs", measure: observable("reduced_cooling_rate"), scene: cooling, sweep: None, exact: None },
        Case {
            estimator: "ν of the histogram fit over 10⁻⁵ ≤ P/P(0) ≤ 0.5",
            used_by: "claims 1, 5, 6, 7",
            measure: Measure::Exponent { range: [1e-5, 0.5] },
            scene: thermostat(2, 0.6, 4000, 1000, 100),
            sweep: None,
            exact: None,
        },
        Case {
            estimator: "local exponent over 10⁻³ ≤ P/P(0) ≤ 10⁻²",
            used_by: "claim 3",
            measure: Measure::Exponent { range: [1e-3, 1e-2] },
            scene: thermostat(2, 0.6, 4000, 1000, 50),
            sweep: None,
            exact: None,
        },
        Case {
            estimator: "central excess P/P_Gauss − 1, |c_x| ≤ 0.3",
            used_by: "claim 4",
            measure: Measure::CentralExcess,
            scene: thermostat(1, 0.8, 2000, 400, 100),
            sweep: None,
            exact: None,
        },
        Case { estimator: "stretched exponent ν (multiplicative driving)", used_by: "claim 8; goldens", measure: observable("stretched_exponent"), scene: multiplicative.clone(), sweep: None, exact: None },
        Case { estimator: "stretched exponent ν (correlated RRC, fixed v0)", used_by: "claim 10; goldens", measure: observable("stretched_exponent"), scene: correlated.clone(), sweep: None, exact: None },
        Case { estimator: "μ(α) tail exponent n (Hill at the deepest threshold)", used_by: "claim 10; goldens", measure: observable("alpha_tail_exponent"), scene: correlated, sweep: None, exact: None },
        Case { estimator: "Hill exponent of P(c_x) above |c_x| = 3", used_by: "claim 9b", measure: Measure::Hill { threshold: 3.0 }, scene: uncorrelated.clone(), sweep: None, exact: None },
        Case {
            estimator: "power-law exponent (Hill, extrapolated in 1/threshold)",
            used_by: "claim 9",
            measure: observable("power_law_exponent"),
            scene: uncorrelated.clone(),
            sweep: None,
            exact: None,
        },
        Case { estimator: "energy drift rate (random restitution)", used_by: "goldens", measure: observable("energy_drift_rate"), scene: uncorrelated, sweep: None, exact: None },
        Case { estimator: "injection rate of multiplicative driving (from the kicks)", used_by: "goldens", measure: observable("injection_rate"), scene: multiplicative, sweep: None, exact: None },
        Case { estimator: "T_rot/T_tr (rough discs)", used_by: "rough report; goldens", measure: observable("temperature_ratio"), scene: rough, sweep: None, exact: None },
        Case {
            estimator: "crossing α* of the kurtosis (quadratic fit over a sweep)",
            used_by: "claim 8 (its crossing in δ)",
            measure: Measure::Crossing { observable: "kurtosis".into(), level: 0.0, fit: FitKind::Quadratic },
            scene: thermostat(1, 0.7, 1000, 400, 100),
            sweep: Some(("collision.alpha", vec![0.62, 0.66, 0.70, 0.74, 0.78])),
            exact: None,
        },
        Case {
            estimator: "step → 0 extrapolation of ν (multiplicative driving)",
            used_by: "claim 8",
            measure: Measure::Extrapolated { of: Box::new(Measure::Exponent { range: [1e-4, 0.5] }) },
            scene: multiplicative_steps,
            sweep: Some(("forcing.step", vec![0.08, 0.04, 0.02])),
            exact: None,
        },
        Case {
            estimator: "balancing R* from drift rates (linear crossing)",
            used_by: "claim 10",
            measure: Measure::Crossing { observable: "energy_drift_rate".into(), level: 0.0, fit: FitKind::Linear },
            scene: instantaneous,
            sweep: Some(("collision.R", vec![3.0, 3.5, 4.0])),
            exact: None,
        },
        // Last, so that the seeds of the cases above (by their run group) stay as they were.
        // Three points around this scene's own zero (0.697 at N = 2000, 4σ of one
        // seed from either end), so that no seed's zero leaves the swept range: a
        // seed left out for that would cut the tails of the scatter.
        Case {
            estimator: "crossing α* of the kurtosis (linear fit over three points)",
            used_by: "claim 2",
            measure: Measure::Crossing { observable: "kurtosis".into(), level: 0.0, fit: FitKind::Linear },
            scene: thermostat(1, 0.7, 2000, 400, 100),
            sweep: Some(("collision.alpha", vec![0.677, 0.697, 0.717])),
            exact: None,
        },
    ]
}

/// The case whose runs case `k` shares: the first one with the same scene and
/// sweep (the moments of one thermostat, the shares of one cooling run). Their
/// values are correlated with each other, which no row's calibration depends on,
/// and the study costs a third less.
pub fn run_group(cases: &[Case], k: usize) -> usize {
    (0..=k).find(|&j| cases[j].scene == cases[k].scene && cases[j].sweep == cases[k].sweep).expect("k itself matches")
}

/// The scenes of `seeds` independent samples of the cases of run group `group`:
/// sample i, sweep point j has seed base + i·points + j (distinct from every
/// other group's).
pub fn scenes_of(group: usize, c: &Case, seeds: usize) -> Vec<Scene> {
    let points = c.sweep.as_ref().map_or(1, |(_, v)| v.len());
    let base = 100_000 * (group as u64 + 1);
    (0..seeds)
        .flat_map(|i| {
            (0..points).map(move |j| {
                let mut s = c.scene.clone();
                if let Some((key, values)) = &c.sweep {
                    s = s.with(&[format!("{key}={}", values[j])]).expect("the swept values are valid");
                }
                s.seed = base + (i * points + j) as u64;
                s
            })
        })
        .collect()
}

/// The case's row from its samples' reports (in `scenes_of` order; None where a
/// run failed).
pub fn row(c: &Case, reports: &[Option<Report>]) -> Row {
    let points = c.sweep.as_ref().map_or(1, |(_, v)| v.len());
    let mut values: Vec<Value> = Vec::new();
    let mut left_out = 0;
    let mut wall = 0.0;
    for sample in reports.chunks(points) {
        let runs: Vec<(String, Option<f64>, Option<&Report>)> = sample
            .iter()
            .enumerate()
            .map(|(j, r)| (format!("point {j}"), c.sweep.as_ref().map(|(_, v)| v[j]), r.as_ref()))
            .collect();
        wall += sample.iter().flatten().map(|r| r.wall_seconds).sum::<f64>();
        match c.measure.evaluate(&runs).into_iter().next() {
            Some(v) if v.caveat.is_none() && v.mean.is_finite() && v.stderr.is_finite() && v.stderr > 0.0 => values.push(v),
            _ => left_out += 1,
        }
    }
    let n = values.len();
    let xs: Vec<f64> = values.iter().map(|v| v.mean).collect();
    let (mean, se_mean) = mean_and_stderr(&xs);
    let sd = se_mean * (n as f64).sqrt();
    let rms = (values.iter().map(|v| v.stderr * v.stderr).sum::<f64>() / n.max(1) as f64).sqrt();
    let ratio = sd / rms;
    let total: f64 = xs.iter().sum();
    // The truth: the exact value, else the mean of the other seeds with its error.
    let z: Vec<f64> = values
        .iter()
        .map(|v| match c.exact {
            Some(t) => (v.mean - t) / v.stderr,
            None => {
                let others = (total - v.mean) / (n as f64 - 1.0);
                (v.mean - others) / (v.stderr * v.stderr + sd * sd / (n as f64 - 1.0)).sqrt()
            }
        })
        .collect();
    let within = |k: f64| z.iter().filter(|x| x.abs() <= k).count() as f64 / n.max(1) as f64;
    let t_tail = |dof: f64| {
        use statrs::distribution::{ContinuousCDF, StudentsT};
        if dof.is_finite() && dof > 0.0 {
            StudentsT::new(0.0, 1.0, dof).expect("dof > 0").cdf(-3.0)
        } else {
            1.0 - (1.0 + libm::erf(3.0 / std::f64::consts::SQRT_2)) / 2.0
        }
    };
    let expected_misses_3: f64 = values.iter().map(|v| 2.0 * t_tail(v.dof)).sum();
    let within_audit = z.iter().zip(&values).filter(|(x, v)| x.abs() <= crate::audit::stages::per_look_k(3.0, 1, v.dof)).count() as f64 / n.max(1) as f64;
    Row {
        estimator: c.estimator,
        used_by: c.used_by,
        scene: crate::audit::describe_model(&c.scene),
        seeds: n + left_out,
        left_out,
        mean,
        ratio,
        ratio_error: ratio / (2.0 * (n as f64 - 1.0)).sqrt(),
        within_1: within(1.0),
        within_3: within(3.0),
        misses_3: z.iter().filter(|x| x.abs() > 3.0).count(),
        expected_misses_3,
        within_audit,
        bias: c.exact.map(|t| (mean - t, se_mean)),
        wall_seconds: wall,
    }
}

/// Seeds per case, and per golden scene.
pub fn seeds(budget: Budget) -> (usize, usize) {
    match budget {
        Budget::Quick => (40, 20),
        Budget::Full => (100, 50),
    }
}

/// Particle collisions of one seed of a case at or below which the full budget
/// runs [`MANY`] times its seeds (0.1–0.3 s per seed on 2 cores).
const CHEAP_WORK: f64 = 2.5e6;

/// The factor of the cheap cases' seeds in the full budget. At 100 seeds the
/// ≥ 99 % criterion cannot be read: one miss, which a calibrated error gives with
/// a chance of 1 − 0.9973¹⁰⁰ ≈ 24 %, already reads 99.0 %. At 400 it allows 4
/// misses where 1.1 are expected (a false "no" with a chance of 0.5 %).
const MANY: usize = 4;

/// The seeds of case `c`: the budget's seeds per case, [`MANY`] times as many
/// where one seed costs at most [`CHEAP_WORK`] particle collisions (N × replicas ×
/// collisions per particle × sweep points) and the budget is full.
pub fn case_seeds(c: &Case, budget: Budget) -> usize {
    let s = &c.scene;
    let points = c.sweep.as_ref().map_or(1, |(_, v)| v.len());
    let work = (s.particles * s.replicas * points) as f64 * s.collisions_per_particle();
    let per_case = seeds(budget).0;
    if budget == Budget::Full && work <= CHEAP_WORK {
        MANY * per_case
    } else {
        per_case
    }
}

/// One shipped scene's golden p-values under a change of seed.
pub struct GoldenRow {
    pub stem: String,
    pub p_values: Vec<f64>,
    /// The Kolmogorov–Smirnov distance of the p-values from U(0, 1) and its p-value.
    pub ks: (f64, f64),
    /// The reference runs' scatter over their own errors (`Reference::scatter_over_errors`).
    pub term_ratio: f64,
}

/// The seeds of the golden section: 2, 3, … (seed 1 is the golden file's own run).
fn golden_seeds(seeds: usize) -> impl Iterator<Item = u64> {
    2..2 + seeds as u64
}

/// The study: every case, the golden files of the scenes in `scenes_dir`, and the
/// warm-up of a3.
pub fn write_report(lab: &mut Lab, budget: Budget, out: &Path) -> Result<(), Halt> {
    let start = lab.seconds();
    let per_golden = seeds(budget).1;
    let cases = cases();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let stems = golden_stems(&root.join("scenes"))?;
    let mut goldens = Vec::new();
    for stem in &stems {
        let scene = Scene::load(&root.join("scenes").join(format!("{stem}.toml")), &[]).map_err(|e| e.to_string())?;
        let (snapshot, reference) = golden::load(&root.join("golden"), stem).map_err(|e| e.to_string())?;
        goldens.push((stem.clone(), golden::golden_scene(&scene), snapshot, reference));
    }
    let shifted = {
        let s = &goldens.iter().find(|g| g.0 == "thermostat-2d").ok_or_else(|| "no thermostat-2d golden file".to_string())?.1;
        s.with(&["collision.alpha=0.81".into()]).map_err(|e| e.to_string())?
    };
    let warmups = warmup_scenes(budget);
    // Every scene in one batch: one round of a sharded report; each run group once.
    let groups: Vec<usize> = (0..cases.len()).filter(|&k| run_group(&cases, k) == k).collect();
    let mut scenes: Vec<Scene> = groups.iter().flat_map(|&k| scenes_of(k, &cases[k], case_seeds(&cases[k], budget))).collect();
    for (_, s, _, _) in &goldens {
        scenes.extend(golden_seeds(per_golden).map(|seed| Scene { seed, ..s.clone() }));
    }
    scenes.push(shifted);
    scenes.extend(warmups.iter().map(|(_, s)| s.clone()));
    // Only the histogram fits read the per-snapshot series: the other runs drop them.
    let needs_series: Vec<bool> = groups
        .iter()
        .flat_map(|&g| {
            let reads = (0..cases.len()).any(|k| run_group(&cases, k) == g && cases[k].measure.reads_histogram());
            vec![reads; scenes_of(g, &cases[g], case_seeds(&cases[g], budget)).len()]
        })
        .collect();
    let trim = |k: usize, r: &mut Report| {
        if !needs_series.get(k).copied().unwrap_or(false) {
            for h in r.histograms.values_mut() {
                h.series = None;
            }
        }
    };
    let mut results = lab.try_runs_trimmed(&scenes, &trim)?.into_iter().map(|(r, _)| r.ok());
    lab.ready_to_write()?;
    let group_reports: Vec<(usize, Vec<Option<Report>>)> =
        groups.iter().map(|&g| (g, results.by_ref().take(scenes_of(g, &cases[g], case_seeds(&cases[g], budget)).len()).collect())).collect();
    let rows: Vec<Row> = cases
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let group = run_group(&cases, k);
            let (_, reports) = group_reports.iter().find(|(g, _)| *g == group).expect("every group was run");
            row(c, reports)
        })
        .collect();
    let golden_rows: Vec<GoldenRow> = goldens
        .iter()
        .map(|(stem, _, snapshot, reference)| {
            let p_values: Vec<f64> = results.by_ref().take(per_golden).map(|r| r.map_or(f64::NAN, |r| golden::compare(&r, snapshot, reference).p_value)).collect();
            GoldenRow { stem: stem.clone(), ks: ks_uniform(&p_values), p_values, term_ratio: reference.scatter_over_errors() }
        })
        .collect();
    let caught = results.next().flatten().map(|r| {
        let (_, _, snapshot, reference) = goldens.iter().find(|g| g.0 == "thermostat-2d").expect("found above");
        golden::compare(&r, snapshot, reference)
    });
    let warm: Vec<(f64, Option<Report>)> = warmups.iter().map(|(w, _)| (*w, results.next().flatten())).collect();
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let md = document(budget, out, &rows, &golden_rows, caught.as_ref(), &warm, lab.seconds() - start);
    crate::output::write_atomic(&out.join("coverage.md"), md.as_bytes()).map_err(|e| format!("{}: {e}", out.join("coverage.md").display()))?;
    Ok(())
}

/// The share of a Gaussian within ±3σ.
const THREE_SIGMA: f64 = 0.997_300_203_936_74;

/// P(X ≥ k) for X ~ Binomial(n, p), summed term by term (n is a few hundred).
fn binomial_tail(n: usize, k: usize, p: f64) -> f64 {
    let mut term = libm::pow(1.0 - p, n as f64); // P(X = 0)
    let mut below = 0.0;
    for j in 0..k.min(n + 1) {
        below += term;
        term *= (n - j) as f64 / (j + 1) as f64 * p / (1.0 - p);
    }
    (1.0 - below).max(0.0)
}

/// The stems of the scenes that have golden files (every scene in `dir`).
fn golden_stems(dir: &Path) -> Result<Vec<String>, String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    v.sort();
    Ok(v)
}

/// HCS at d = 3, α = 0.9 (the case of tests/free_cooling.rs) after warm-ups of
/// 2 to 80 collisions per particle, each sampled over the same 25 collisions per
/// particle, each its own seed.
pub fn warmup_scenes(budget: Budget) -> Vec<(f64, Scene)> {
    let replicas = match budget {
        Budget::Quick => 8,
        Budget::Full => 64,
    };
    [2.0, 5.0, 10.0, 20.0, 40.0, 80.0]
        .iter()
        .enumerate()
        .map(|(k, &w)| (w, free_cooling_scene(3, 0.9, 10_000, replicas, 50, 9_000_000 + k as u64, w)))
        .collect()
}

fn document(budget: Budget, out: &Path, rows: &[Row], goldens: &[GoldenRow], caught: Option<&golden::Comparison>, warm: &[(f64, Option<Report>)], seconds: f64) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Coverage: do the error bars mean what they say?\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- report coverage --budget {} --out {}` ({seconds:.0} s on 2 cores). The method is in `src/studies/coverage.rs`.\n", budget.name(), out.display());
    let _ = writeln!(
        md,
        "Each estimator runs at many independent seeds on a cheap scene (at the full budget 100, and 400 where a seed costs at most 2.5·10⁶ particle collisions, so that the 99 % criterion is read from more than one miss: `coverage::case_seeds`); each seed's value and reported error are those the audit's measures compute. \
         *scatter/error* is the seeds' standard deviation over the root mean square of their errors, ± its uncertainty ratio/√(2(n − 1)); \
         *within 1σ / 3σ* the share of seeds whose interval holds the truth (the exact value where one is given, else the mean of the other seeds, whose error enters the interval; \
         a calibrated Gaussian error gives 68.3 % and 99.7 %; *misses (t)*: the seeds outside 3σ, and in brackets the number a Student-t error of each seed's degrees of freedom would give, Σ 2T_ν(−3); \
         *audit's interval (misses, p)*: the share within ±k_ν, the Student-t quantile of Φ(3) at each seed's degrees of freedom, the interval a 3σ criterion is judged with (`audit::stages`), its misses and the chance of at least that many if its coverage were 99.73 %). \
         Calibrated: scatter/error in [0.8, 1.25] and the audit's interval covering ≥ 99 %. *s per seed*: the runs' wall time per seed (runs are shared by the estimators of one scene). \
         *left out*: seeds whose value could not decide a verdict (its error flagged unreliable, or its fit short of its range), as the audit leaves them out.\n"
    );
    let _ = writeln!(md, "## Estimators\n");
    let _ = writeln!(md, "| estimator | used by | scene | seeds (left out) | mean | scatter/error | within 1σ | within 3σ (misses (t)) | audit's interval (misses, p) | calibrated | s per seed |\n|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let bias = r.bias.map(|(b, e)| format!(" (exact: bias {b:+.2e} ± {e:.1e})")).unwrap_or_default();
        let used = r.seeds - r.left_out;
        let misses = r.audit_misses();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} ({}) | {:.6}{bias} | {:.3} ± {:.3} | {:.1} % | {:.1} % ({} ({:.1})) | {:.1} % ({misses}, {:.2}) | {} | {:.1} |",
            r.estimator,
            r.used_by,
            r.scene,
            r.seeds,
            r.left_out,
            r.mean,
            r.ratio,
            r.ratio_error,
            100.0 * r.within_1,
            100.0 * r.within_3,
            r.misses_3,
            r.expected_misses_3,
            100.0 * r.within_audit,
            binomial_tail(used, misses, 1.0 - THREE_SIGMA),
            if r.calibrated() { "yes" } else { "**no**" },
            r.wall_seconds / r.seeds.max(1) as f64
        );
    }
    let _ = writeln!(md, "\n## Golden files under a change of seed\n");
    let _ = writeln!(
        md,
        "`granular golden SCENE --seed s` for s = 2 … {}, against the committed reference of {} runs (`golden/*.reference.json`). \
         Uniform p-values: the Kolmogorov–Smirnov test against U(0, 1) passes at 1 % (p_KS > 0.01). \
         *scalars' scatter/error*: over the reference's scalar observables, the root mean square of the reference runs' scatter over their own errors (the χ² uses the scatter; below 1 where the errors of this small budget, flagged unreliable for their few degrees of freedom, fall back to the larger of two estimates).\n",
        goldens.first().map_or(0, |g| g.p_values.len() + 1),
        golden::REFERENCE_RUNS
    );
    let _ = writeln!(md, "| scene | seeds | smallest p | median p | KS distance | p_KS | uniform | scalars' scatter/error |\n|---|---|---|---|---|---|---|---|");
    for g in goldens {
        let mut p = g.p_values.clone();
        p.sort_by(f64::total_cmp);
        let _ = writeln!(
            md,
            "| {} | {} | {:.4} | {:.3} | {:.3} | {:.3} | {} | {:.3} |",
            g.stem,
            p.len(),
            p.first().copied().unwrap_or(f64::NAN),
            p.get(p.len() / 2).copied().unwrap_or(f64::NAN),
            g.ks.0,
            g.ks.1,
            if g.ks.1 > 0.01 { "yes" } else { "**no**" },
            g.term_ratio
        );
    }
    if let Some(c) = caught {
        let _ = writeln!(
            md,
            "\nA small real change: thermostat-2d with α = 0.81 instead of 0.8 gives χ² = {:.1} for {} terms, p = {:.2e} ({}; largest term: {}).",
            c.chi2,
            c.dof,
            c.p_value,
            if c.p_value < 1e-3 { "caught" } else { "**not caught**" },
            c.worst
        );
    }
    let _ = writeln!(md, "\n## Warm-up of the sixth moment\n");
    let _ = writeln!(
        md,
        "The homogeneous cooling state at d = 3, α = 0.9 (tests/free_cooling.rs), N = 10⁴, sampled over 25 collisions per particle after each warm-up, each its own seed; \
         a3 against the longest warm-up's value (a warm-up effect would show as a trend that settles).\n"
    );
    let _ = writeln!(md, "| warm-up (collisions per particle) | a3 | a3 − a3(longest) | a2 |\n|---|---|---|---|");
    let last = warm.last().and_then(|(_, r)| r.as_ref()).map(|r| r.observables["a3"]);
    for (w, r) in warm {
        let Some(r) = r else { continue };
        let (a3, a2) = (r.observables["a3"], r.observables["a2"]);
        let diff = last.map(|l| format!("{:+.5} ± {:.5}", a3.mean - l.mean, (a3.stderr * a3.stderr + l.stderr * l.stderr).sqrt())).unwrap_or_default();
        let _ = writeln!(md, "| {w} | {:.5} ± {:.5} | {diff} | {:.5} ± {:.5} |", a3.mean, a3.stderr, a2.mean, a2.stderr);
    }
    // The verdict of the table: the largest departure from the longest warm-up.
    let departures: Vec<(f64, f64)> = match last {
        Some(l) => warm
            .iter()
            .filter_map(|(w, r)| {
                let a3 = r.as_ref()?.observables["a3"];
                let se = (a3.stderr * a3.stderr + l.stderr * l.stderr).sqrt();
                (se > 0.0).then(|| (*w, (a3.mean - l.mean) / se))
            })
            .collect(),
        None => Vec::new(),
    };
    if let Some(&(w, z)) = departures.iter().take(departures.len().saturating_sub(1)).max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) {
        let _ = writeln!(
            md,
            "\nThe largest departure from the longest warm-up is {z:+.1}σ (warm-up {w}): {}.",
            if z.abs() <= 3.0 { "no warm-up effect is resolved, and the scene's warm-up stands" } else { "**a warm-up effect**: the scene needs a longer warm-up" }
        );
    }
    md
}
