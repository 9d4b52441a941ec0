//! The random-restitution report (verification/reports/rrc.md): the power-law tail of
//! uncorrelated μ against F(s) = 1, the α^(−3) tail of the correlated model, its shape
//! (kurtosis, ν) against R, and the balancing R* (PHYSICS.md §4, §6; claims 9–11).

use super::figures;
use super::lab::{Halt, Lab};
use super::Budget;
use crate::observe::fit::linear_fit;
use crate::report::Report;
use crate::run;
use crate::scene::Scene;
use std::fmt::Write as _;
use std::path::Path;

/// A 1D scale-free random-restitution scene (50 collisions per particle of warm-up,
/// 200 bins over |c_x| ≤ 20); `collision` is the body of [collision], `overrides` are
/// `--set` assignments.
pub fn rrc_scene(collision: &str, particles: usize, replicas: usize, samples: usize, seed: u64, overrides: &[&str]) -> Scene {
    let text = format!(
        "dimension = 1\nparticles = {particles}\nreplicas = {replicas}\nseed = {seed}\n[collision]\n{collision}\n\
         [forcing]\nkind = \"none\"\n[sampling]\nwarmup = 50.0\nsamples = {samples}\ninterval = 0.5\nbins = 200\nc_max = 20.0\n"
    );
    let o: Vec<String> = overrides.iter().map(|x| x.to_string()).collect();
    Scene::parse(&text, "built-in scene", &o).expect("built-in scenes are valid")
}

/// The R at which the correlated model's energy drift vanishes: runs at each R of
/// `grid`, a weighted straight line through the drifts, its zero with the delta-method
/// error. Returns (R*, error, [(R, drift, error)]).
pub fn balancing_r(alpha0: f64, scale: &str, grid: &[f64], size: (usize, usize, usize), seed: u64) -> (f64, f64, Vec<(f64, f64, f64)>) {
    let reports: Vec<Report> = balancing_scenes(alpha0, scale, grid, size, seed).iter().map(|s| run::run(s, &|_| {})).collect();
    balancing_root(grid, &reports)
}

/// The scenes of [`balancing_r`], one per R of `grid`.
pub fn balancing_scenes(alpha0: f64, scale: &str, grid: &[f64], size: (usize, usize, usize), seed: u64) -> Vec<Scene> {
    let (n, r, samples) = size;
    grid.iter()
        .enumerate()
        .map(|(k, big_r)| rrc_scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {big_r}\nscale = \"{scale}\""), n, r, samples, seed + k as u64, &["sampling.c_max=10"]))
        .collect()
}

/// R* from the reports of [`balancing_scenes`].
pub fn balancing_root(grid: &[f64], reports: &[Report]) -> (f64, f64, Vec<(f64, f64, f64)>) {
    let points: Vec<(f64, f64, f64)> = grid
        .iter()
        .zip(reports)
        .map(|(big_r, rep)| {
            let e = rep.observables["energy_drift_rate"];
            (*big_r, e.mean, e.stderr)
        })
        .collect();
    let x: Vec<f64> = points.iter().map(|p| p.0).collect();
    let y: Vec<f64> = points.iter().map(|p| p.1).collect();
    let s: Vec<f64> = points.iter().map(|p| p.2).collect();
    let (root, se) = linear_fit(&x, &y, &s, grid[0]).root();
    (root, se, points)
}

fn hill_table(md: &mut String, report: &Report, which: &str) {
    let tails = report.tails.as_ref().expect("random rules report tails");
    let h = if which == "velocity" { &tails.velocity_hill } else { &tails.alpha_hill };
    let _ = writeln!(md, "| threshold | values above | Hill exponent |\n|---|---|---|");
    for x in h {
        let _ = writeln!(md, "| {} | {} | {:.3} ± {:.3} |", x.threshold, x.count, x.exponent.mean, x.exponent.stderr);
    }
}

/// Runs everything and writes `rrc.md` and its figures into `out`: one batch of the
/// scenes that depend on nothing, then one of those at the measured R* (a sharded
/// job takes two rounds).
pub fn write_report(lab: &mut Lab, budget: Budget, out: &Path) -> Result<(), Halt> {
    let start = lab.seconds();
    let size = match budget {
        Budget::Quick => (10_000, 4, 200),
        Budget::Full => (20_000, 8, 800),
    };
    let (n, r, samples) = size;
    const UNCORRELATED: [(f64, f64); 2] = [(0.0, 1.6), (0.2, 1.5)];
    const ALPHA0: [f64; 2] = [0.85, 0.9];
    const R_GRID: [f64; 3] = [2.0, 3.0, 4.0];
    const THERMAL: [f64; 4] = [3.2, 3.4, 3.6, 3.8];
    const RMS: [f64; 4] = [6.4, 6.8, 7.2, 7.6];
    let mut first: Vec<Scene> = UNCORRELATED
        .iter()
        .enumerate()
        .map(|(k, (lo, hi))| rrc_scene(&format!("rule = \"random\"\nmu = {{ family = \"uniform\", lo = {lo}, hi = {hi} }}"), n, r, samples, 2000 + k as u64, &[]))
        .collect();
    let heavy = [n / 10, n];
    first.extend(heavy.iter().enumerate().map(|(k, &particles)| rrc_scene("rule = \"random\"\nmu = { family = \"uniform\", lo = 0.2, hi = 1.7 }", particles, r, samples, 2100 + k as u64, &[])));
    for alpha0 in ALPHA0 {
        for big_r in R_GRID {
            first.push(rrc_scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {big_r}"), n, r, samples, 2200, &["sampling.c_max=10"]));
        }
    }
    for (k, alpha0) in ALPHA0.into_iter().enumerate() {
        first.extend(balancing_scenes(alpha0, "thermal", &THERMAL, size, 2300 + 10 * k as u64));
        first.extend(balancing_scenes(alpha0, "rms", &RMS, size, 2400 + 10 * k as u64));
    }
    let mut reports = lab.runs(&first)?.into_iter();
    let uncorrelated: Vec<Report> = reports.by_ref().take(UNCORRELATED.len()).collect();
    let heavy_reports: Vec<Report> = reports.by_ref().take(heavy.len()).collect();
    let grid_reports: Vec<Report> = reports.by_ref().take(ALPHA0.len() * R_GRID.len()).collect();
    let stars: Vec<((f64, f64), (f64, f64))> = ALPHA0
        .iter()
        .map(|_| {
            let thermal: Vec<Report> = reports.by_ref().take(THERMAL.len()).collect();
            let rms: Vec<Report> = reports.by_ref().take(RMS.len()).collect();
            let (t, t_se, _) = balancing_root(&THERMAL, &thermal);
            let (m, m_se, _) = balancing_root(&RMS, &rms);
            ((t, t_se), (m, m_se))
        })
        .collect();
    // The second stage: the runs at the measured R*, and a long one for the figures.
    let long = match budget {
        Budget::Quick => (20_000, 4, 400),
        Budget::Full => (100_000, 8, 1000),
    };
    let (alpha0_figures, r_star) = (ALPHA0[0], stars[0].0 .0);
    let mut second: Vec<Scene> = ALPHA0
        .iter()
        .zip(&stars)
        .enumerate()
        .map(|(k, (alpha0, ((thermal, _), _)))| rrc_scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0}\nR = {thermal}"), n, r, samples, 2500 + k as u64, &["sampling.c_max=10"]))
        .collect();
    second.push(rrc_scene(&format!("rule = \"correlated\"\nalpha0 = {alpha0_figures}\nR = {r_star}"), long.0, long.1, long.2, 2600, &["sampling.c_max=8"]));
    let mut at_star_reports = lab.runs(&second)?;
    let long_report = at_star_reports.pop().expect("the long run");
    lab.ready_to_write()?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let name = if budget == Budget::Full { "full" } else { "quick" };
    let mut md = String::new();
    let _ = writeln!(md, "# Random restitution: tails, shape and balance\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- report rrc --budget {name} --out {}`.", out.display());
    let _ = writeln!(md, "1D, no forcing (scale-invariant runs in rescaled velocities). Each point: N = {n}, {r} replicas, {samples} snapshots 0.5 collisions per particle apart after 50 of warm-up. Hill estimates: s − 1 = count/Σ ln(x/t) above a threshold t (PHYSICS.md §8).\n");

    // 1. Uncorrelated μ.
    let _ = writeln!(md, "## Uncorrelated μ(α): power-law tail of P(v)\n");
    for ((lo, hi), rep) in UNCORRELATED.into_iter().zip(&uncorrelated) {
        let e = rep.observables["power_law_exponent"];
        let root = rep.theory.get("power_law_exponent").copied().unwrap_or(f64::NAN);
        let _ = writeln!(md, "### μ uniform on [{lo}, {hi}]\n\nLarger root of F(s) = 1: **{root:.3}**; Hill estimates extrapolated linearly in 1/t over the thresholds with ≥ 1000 values: **{:.3} ± {:.3}** ({:+.1}σ; the linear extrapolation itself carries a systematic error of about ±0.3, the allowance of tests/random_restitution.rs).\n", e.mean, e.stderr, (e.mean - root) / e.stderr);
        hill_table(&mut md, rep, "velocity");
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "### μ uniform on [0.2, 1.7]: no root of F(s) = 1 above 3\n\nThe paper's footnote says a power law appears for any μ. Here F(s) > 1 for all s > 3:\n\n| N | kurtosis | energy drift per collision | Hill at t = 2, 4, 8 |\n|---|---|---|---|");
    for (particles, rep) in heavy.into_iter().zip(&heavy_reports) {
        let h = &rep.tails.as_ref().unwrap().velocity_hill;
        let at = |t: f64| h.iter().find(|x| x.threshold == t).map(|x| format!("{:.2} ± {:.2}", x.exponent.mean, x.exponent.stderr)).unwrap_or("-".into());
        let k = rep.observables["kurtosis"];
        let _ = writeln!(md, "| {particles} | {:.1} ± {:.1} | {:+.4} | {}, {}, {} |", k.mean, k.stderr, rep.observables["energy_drift_rate"].mean, at(2.0), at(4.0), at(8.0));
    }
    let _ = writeln!(md, "\nThe Hill estimates keep rising with the threshold and the kurtosis grows with N (energy condenses on a few fast particles): no N-independent power law.\n");

    // 2. Correlated: R grid and R*.
    let _ = writeln!(md, "## Correlated μ(α | g̃): shape against R\n");
    let _ = writeln!(md, "ν from ln(−ln(P/P0)) against ln|c| over 10⁻²–0.5 P(0) and 10⁻⁵–10⁻² P(0); kurtosis ⟨c⁴⟩/⟨c²⟩² − 3 (the normalised stretched exponential with ν = 3/2 has 0.762, the Gaussian 0).\n");
    let _ = writeln!(md, "| α0 | R | kurtosis | ν (core) | ν (tail) | energy drift / collision | n of μ(α) |\n|---|---|---|---|---|---|---|");
    let mut grid_reports = grid_reports.iter();
    for alpha0 in ALPHA0 {
        for big_r in R_GRID {
            let rep = grid_reports.next().expect("one report per point");
            let h = &rep.histograms["c_x"];
            let nu = |lo, hi| crate::observe::tails::stretched_exponent(h, lo, hi).map(|(e, _, _)| format!("{:.3} ± {:.3}", e.mean, e.stderr)).unwrap_or("-".into());
            let o = &rep.observables;
            let _ = writeln!(
                md,
                "| {alpha0} | {big_r} | {:.4} ± {:.4} | {} | {} | {:+.4} ± {:.4} | {:.3} ± {:.3} |",
                o["kurtosis"].mean,
                o["kurtosis"].stderr,
                nu(1e-2, 0.5),
                nu(1e-5, 1e-2),
                o["energy_drift_rate"].mean,
                o["energy_drift_rate"].stderr,
                o["alpha_tail_exponent"].mean,
                o["alpha_tail_exponent"].stderr
            );
        }
    }
    let _ = writeln!(md, "\n## The balancing R*\n\nWith the instantaneous v0 the temperature drifts unless R = R*. In 1D v0² = 2T (`thermal`) and v0² = ⟨v²⟩ (`rms`) differ by 2, which is R ↔ 2R.\n");
    let _ = writeln!(md, "| α0 | R* (v0² = 2T) | R* (v0² = ⟨v²⟩) | R*(rms)/2R*(thermal) | kurtosis at R* | ν at R* | distance to ν = 3/2 law (decades) |\n|---|---|---|---|---|---|---|");
    for ((alpha0, ((thermal, thermal_se), (rms, rms_se))), rep) in ALPHA0.into_iter().zip(stars.iter().copied()).zip(&at_star_reports) {
        let o = &rep.observables;
        let _ = writeln!(
            md,
            "| {alpha0} | {thermal:.3} ± {thermal_se:.3} | {rms:.3} ± {rms_se:.3} | {:.4} | {:.4} ± {:.4} | {:.3} ± {:.3} | {:.2} |",
            rms / (2.0 * thermal),
            o["kurtosis"].mean,
            o["kurtosis"].stderr,
            o["stretched_exponent"].mean,
            o["stretched_exponent"].stderr,
            rep.tails.as_ref().unwrap().stretched_reference_distance
        );
    }

    // 3. Figures at R*, α0 = 0.85, with a long run for the far tail.
    let (alpha0, rep) = (alpha0_figures, &long_report);
    let mu = &rep.histograms["alpha"];
    let label = format!("DSMC, {} velocity samples", long.0 * long.1 * long.2);
    figures::mu_loglog(&out.join("rrc-mu.svg"), &format!("collision-weighted μ(α), α0 = {alpha0}, R* = {r_star:.3}"), &[(label.clone(), mu)])?;
    let h = &rep.histograms["c_x"];
    figures::pcx_log(&out.join("rrc-pcx.svg"), &format!("P(c_x), correlated RRC at R* = {r_star:.3}, α0 = {alpha0}"), &[(label.clone(), h)])?;
    figures::pcx_linear(&out.join("rrc-pcx-linear.svg"), &format!("P(c_x), correlated RRC at R* = {r_star:.3}, α0 = {alpha0}"), &[(label, h)])?;
    let p0 = crate::observe::tails::central_density(h);
    let floor = h.density.iter().filter(|d| **d > 0.0).fold(f64::INFINITY, |m, d| m.min(*d)) / p0;
    let _ = writeln!(
        md,
        "\n## Figures (α0 = {alpha0} at R* = {r_star:.3}; N = {}, {} replicas, {} snapshots)\n\nThe smallest resolved P/P(0) is {floor:.1e}. μ(α) tail exponent: {:.3} ± {:.3}; ν = {:.3} ± {:.3}; kurtosis {:.4} ± {:.4}.\n\n![μ(α)](rrc-mu.svg)\n\n![P(c_x)](rrc-pcx.svg)\n\n![P(c_x), linear](rrc-pcx-linear.svg)\n",
        long.0,
        long.1,
        long.2,
        rep.observables["alpha_tail_exponent"].mean,
        rep.observables["alpha_tail_exponent"].stderr,
        rep.observables["stretched_exponent"].mean,
        rep.observables["stretched_exponent"].stderr,
        rep.observables["kurtosis"].mean,
        rep.observables["kurtosis"].stderr,
    );
    hill_table(&mut md, rep, "alpha");
    let _ = writeln!(md, "\nTotal wall time: {:.0} s on {} threads.", lab.seconds() - start, rayon::current_num_threads());
    Ok(crate::output::write_atomic(&out.join("rrc.md"), md.as_bytes()).map_err(|e| format!("{}: {e}", out.display()))?)
}
