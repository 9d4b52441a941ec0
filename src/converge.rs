//! Error against run time: a ladder of budgets for one observable of a scene.
//!
//! Two ladders from the scene's own budget (N particles, S snapshots):
//! - *samples*: S/2^(k) snapshots at fixed N — the statistical error should fall as
//!   (run time)^(−1/2); the fitted exponent of stderr against wall time says whether
//!   it does (and so whether the error bars are consistent across budgets);
//! - *particles*: N/2^(k) particles at fixed S — the finite-N bias, fitted as
//!   value = v∞ + b/N (weighted), gives the N → ∞ extrapolation v∞ with its error
//!   and the size of the bias b/N at the scene's N.
//!
//! A third ladder, *step* (`--ladder step`, multiplicative driving only), halves the
//! integration sub-step `forcing.step` at a fixed budget (each rung its own seed, so
//! that the rungs are independent), and extrapolates value = v0 + b·step (weighted,
//! first order, as Euler–Maruyama's weak error) to step → 0 with its error.
//!
//! The deviation from theory is printed for every rung where the scene has a
//! prediction for the observable.

use crate::error::InputError;
use crate::observe::fit::{linear_fit, LinearFit};
use crate::run::{self, Progress};
use crate::report::Report;
use crate::scene::{ForcingSpec, Scene};
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Rung {
    /// Which ladder: "samples", "particles" or "step".
    pub ladder: &'static str,
    /// The integration sub-step of the rung (multiplicative driving only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    pub particles: usize,
    pub samples: usize,
    pub wall_seconds: f64,
    pub value: f64,
    pub stderr: f64,
    /// (value − theory)/stderr, where the scene has a prediction.
    pub deviation: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Convergence {
    pub observable: String,
    pub theory: Option<f64>,
    pub rungs: Vec<Rung>,
    /// Fitted exponent of stderr ∝ (wall seconds)^p over the samples ladder (−1/2
    /// expected), with its error.
    pub time_exponent: Option<(f64, f64)>,
    /// value = v∞ + b/N over the particles ladder.
    pub extrapolation: Option<Extrapolation>,
    /// value = v0 + b·step over the step ladder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_extrapolation: Option<Extrapolation>,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Extrapolation {
    pub value: f64,
    pub stderr: f64,
    /// b of b/N, with its error.
    pub slope: f64,
    pub slope_stderr: f64,
    /// χ² of the fit and its degrees of freedom.
    pub chi2: f64,
    pub dof: usize,
}

/// One rung to run: its ladder, sub-step (step ladder) and scene.
#[derive(Clone, Debug)]
pub struct RungPlan {
    pub ladder: &'static str,
    pub step: Option<f64>,
    pub scene: Scene,
}

/// The rungs of a ladder (`budget`: samples and particles; `step`: halved sub-steps)
/// for `observable`, validated, before anything runs.
pub fn plan(scene: &Scene, observable: &str, rungs: usize, ladder: &str) -> Result<Vec<RungPlan>, InputError> {
    let step0 = match (ladder, &scene.forcing) {
        ("step", ForcingSpec::Multiplicative { step, .. }) => Some(*step),
        ("step", _) => return Err(InputError::new("--ladder", "step", "the step ladder needs a forcing with an integration step (kind = \"multiplicative\")")),
        _ => None,
    };
    let available = run::observable_names(scene);
    if !available.contains(&observable) {
        return Err(InputError::new("--observable", observable, format!("not measured for this scene; available: {}", available.join(", "))));
    }
    if !(2..=12).contains(&rungs) {
        return Err(InputError::new("--rungs", "", format!("must be in [2, 12] (got {rungs})")));
    }
    let mut plans = Vec::new();
    if let Some(step0) = step0 {
        for k in 0..rungs {
            let mut s = scene.clone();
            let step = step0 / (1u64 << k) as f64;
            if let ForcingSpec::Multiplicative { step: ref mut x, .. } = s.forcing {
                *x = step;
            }
            s.seed = scene.seed.wrapping_add(k as u64);
            s.validate("converge")?;
            plans.push(RungPlan { ladder: "step", step: Some(step), scene: s });
        }
        return Ok(plans);
    }
    let mut budget = |ladder: &'static str, particles: usize, samples: usize| -> Result<(), InputError> {
        let mut s = scene.clone();
        s.particles = particles;
        s.sampling.samples = samples;
        s.validate("converge")?;
        plans.push(RungPlan { ladder, step: None, scene: s });
        Ok(())
    };
    for k in (0..rungs).rev() {
        let samples = scene.sampling.samples >> k;
        if samples >= 8 {
            budget("samples", scene.particles, samples)?;
        }
    }
    for k in (1..rungs).rev() {
        let particles = scene.particles >> k;
        if particles >= 16 {
            budget("particles", particles, scene.sampling.samples)?;
        }
    }
    Ok(plans)
}

/// Runs the two ladders of `rungs` budgets each (the scene's own budget last).
pub fn converge(scene: &Scene, observable: &str, rungs: usize, progress: Progress<'_>) -> Result<Convergence, InputError> {
    run_plan(scene, observable, plan(scene, observable, rungs, "budget")?, progress)
}

/// The step ladder: `rungs` runs at forcing.step = step0, step0/2, …, the scene's
/// budget, seeds seed + k; then value = v0 + b·step, weighted, extrapolated to 0.
pub fn converge_step(scene: &Scene, observable: &str, rungs: usize, progress: Progress<'_>) -> Result<Convergence, InputError> {
    run_plan(scene, observable, plan(scene, observable, rungs, "step")?, progress)
}

fn run_plan(scene: &Scene, observable: &str, plans: Vec<RungPlan>, progress: Progress<'_>) -> Result<Convergence, InputError> {
    let reports = plans.iter().map(|p| run::try_run(&p.scene, progress)).collect::<Result<Vec<_>, _>>()?;
    Ok(finish(scene, observable, &plans, &reports))
}

/// The rungs' values from their reports (in plan order), and the fits.
pub fn finish(scene: &Scene, observable: &str, plans: &[RungPlan], reports: &[Report]) -> Convergence {
    let theory = run::predictions(scene).iter().find(|(k, _, _)| *k == observable).map(|(_, v, _)| *v);
    let mut out: Vec<Rung> = plans
        .iter()
        .zip(reports)
        .map(|(p, r)| {
            let e = r.observables[observable];
            Rung {
                ladder: p.ladder,
                step: p.step,
                particles: p.scene.particles,
                samples: p.scene.sampling.samples,
                wall_seconds: r.wall_seconds,
                value: e.mean,
                stderr: e.stderr,
                deviation: theory.filter(|_| e.stderr > 0.0).map(|t| (e.mean - t) / e.stderr),
            }
        })
        .collect();
    if plans.iter().any(|p| p.ladder == "step") {
        let usable: Vec<&Rung> = out.iter().filter(|r| r.stderr > 0.0 && r.value.is_finite()).collect();
        let step_extrapolation = (usable.len() >= 2).then(|| {
            let x: Vec<f64> = usable.iter().map(|r| r.step.unwrap_or(f64::NAN)).collect();
            let y: Vec<f64> = usable.iter().map(|r| r.value).collect();
            let s: Vec<f64> = usable.iter().map(|r| r.stderr).collect();
            let f: LinearFit = linear_fit(&x, &y, &s, 0.0);
            Extrapolation { value: f.c0, stderr: f.var_c0.sqrt(), slope: f.c1, slope_stderr: f.var_c1.sqrt(), chi2: f.chi2, dof: f.dof }
        });
        return Convergence { observable: observable.to_string(), theory, rungs: out, time_exponent: None, extrapolation: None, step_extrapolation };
    }
    // The scene's own budget closes both ladders.
    if let Some(own) = out.iter().find(|r| r.ladder == "samples" && r.samples == scene.sampling.samples).cloned() {
        out.push(Rung { ladder: "particles", ..own });
    }
    let of = |ladder: &str| out.iter().filter(|r| r.ladder == ladder && r.stderr > 0.0).collect::<Vec<_>>();
    let time_exponent = {
        let s = of("samples");
        (s.len() >= 3).then(|| {
            let x: Vec<f64> = s.iter().map(|r| r.wall_seconds.ln()).collect();
            let y: Vec<f64> = s.iter().map(|r| r.stderr.ln()).collect();
            // ln stderr has an error of about 1/√(2·dof) of the variance estimate;
            // equal weights are enough for the exponent.
            let f = linear_fit(&x, &y, &vec![1.0; x.len()], 0.0);
            let scatter = (f.chi2 / f.dof.max(1) as f64).sqrt();
            (f.c1, f.var_c1.sqrt() * scatter)
        })
    };
    let extrapolation = {
        let p = of("particles");
        (p.len() >= 3).then(|| {
            let x: Vec<f64> = p.iter().map(|r| 1.0 / r.particles as f64).collect();
            let y: Vec<f64> = p.iter().map(|r| r.value).collect();
            let s: Vec<f64> = p.iter().map(|r| r.stderr).collect();
            let f: LinearFit = linear_fit(&x, &y, &s, 0.0);
            Extrapolation { value: f.c0, stderr: f.var_c0.sqrt(), slope: f.c1, slope_stderr: f.var_c1.sqrt(), chi2: f.chi2, dof: f.dof }
        })
    };
    Convergence { observable: observable.to_string(), theory, rungs: out, time_exponent, extrapolation, step_extrapolation: None }
}

impl Convergence {
    pub fn summary(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(s, "convergence of `{}`{}", self.observable, self.theory.map(|t| format!(" (theory {t:.6})")).unwrap_or_default());
        let _ = writeln!(s, "{:<10} {:>9} {:>10} {:>8} {:>10} {:>14} {:>11} {:>8}", "ladder", "step", "particles", "samples", "wall s", "value", "stderr", "dev/σ");
        for r in &self.rungs {
            let dev = r.deviation.map(|d| format!("{d:+.1}")).unwrap_or_default();
            let step = r.step.map(|x| format!("{x:.5}")).unwrap_or_default();
            let _ = writeln!(
                s,
                "{:<10} {:>9} {:>10} {:>8} {:>10.3} {:>14.6} {:>11.2e} {:>8}",
                r.ladder, step, r.particles, r.samples, r.wall_seconds, r.value, r.stderr, dev
            );
        }
        if let Some(x) = self.step_extrapolation {
            let _ = writeln!(
                s,
                "step → 0: {:.6} ± {:.6} (error b·step with b = {:.4} ± {:.4}; χ² = {:.2} for {} dof)",
                x.value, x.stderr, x.slope, x.slope_stderr, x.chi2, x.dof
            );
        }
        if let Some((p, e)) = self.time_exponent {
            let _ = writeln!(s, "statistical error ∝ time^p: p = {p:.3} ± {e:.3} (expected −0.5)");
        }
        if let Some(x) = self.extrapolation {
            let _ = writeln!(
                s,
                "N → ∞: {:.6} ± {:.6} (bias b/N with b = {:.3} ± {:.3}; χ² = {:.2} for {} dof)",
                x.value, x.stderr, x.slope, x.slope_stderr, x.chi2, x.dof
            );
            if let Some(t) = self.theory {
                let _ = writeln!(s, "extrapolation − theory = {:+.6} ({:+.1}σ)", x.value - t, (x.value - t) / x.stderr);
            }
        }
        s
    }
}
