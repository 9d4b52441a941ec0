//! The rough-particle report (verification/reports/rough.md): the temperature ratio
//! T_rot/T_tr, a2, a2_rot, a11 and the kurtosis over a grid of (α_n, α_t), in 2D
//! and 3D, under translational white noise and in free cooling, against the
//! Maxwellian theory of PHYSICS.md §6 ([`crate::theory::RoughMaxwellian`]); and the
//! scene builders that tests/rough.rs shares.
//!
//! The Maxwellian closure assumes independent Gaussian velocities and spins; its
//! miss is the finding the report measures, beside the three lowest cumulants that
//! measure the departure from that state: a2 (translational), a2_rot (rotational)
//! and a11 (their correlation). The dynamics itself is checked exactly, without the
//! closure, by the collision-moment identities of tests/rough.rs.

use super::lab::{Halt, Lab};
use super::plot::{plot, Axis, Dash, Series, BLACK};
use super::{built_in, Budget};
use crate::report::Report;
use crate::run;
use crate::scene::Scene;
use crate::theory::RoughMaxwellian;
use std::fmt::Write as _;
use std::path::Path;

/// The (α_n, α_t) grid of the report and the tests.
pub const ALPHA_N: [f64; 3] = [0.5, 0.7, 0.9];
pub const ALPHA_T: [f64; 5] = [-0.5, 0.0, 0.5, 0.8, 1.0];

/// Collisions per particle of warm-up for a rough scene: ten relaxation times of
/// T_rot/T_tr in the Maxwellian theory, at least 40 (the translational shape).
pub fn rough_warmup(d: usize, alpha_n: f64, alpha_t: f64, cooling: bool) -> f64 {
    let m = RoughMaxwellian::new(d, alpha_n, alpha_t, crate::collision::rough::default_inertia(d));
    m.ratio_relaxation_per_collision(cooling).map_or(40.0, |rate| (10.0 / rate).clamp(40.0, 2000.0))
}

/// A white-noise (translational, D = 1) scene of rough particles, started at the
/// Maxwellian stationary temperature, warmed up by [`rough_warmup`].
pub fn rough_thermostat(d: usize, alpha_n: f64, alpha_t: f64, size: (usize, usize, usize), seed: u64) -> Scene {
    let (n, r, samples) = size;
    let warmup = rough_warmup(d, alpha_n, alpha_t, false);
    let mut s = built_in(d, &format!("rule = \"rough\"\nalpha_n = {alpha_n}\nalpha_t = {alpha_t}"), "kind = \"white-noise\"\nstrength = 1.0", n, r, samples, seed, warmup);
    s.initial_temperature = None;
    s
}

/// A free-cooling scene of rough particles from T_tr = T_rot = 1, warmed up by
/// [`rough_warmup`].
pub fn rough_cooling(d: usize, alpha_n: f64, alpha_t: f64, size: (usize, usize, usize), seed: u64) -> Scene {
    let (n, r, samples) = size;
    let warmup = rough_warmup(d, alpha_n, alpha_t, true);
    built_in(d, &format!("rule = \"rough\"\nalpha_n = {alpha_n}\nalpha_t = {alpha_t}"), "kind = \"none\"", n, r, samples, seed, warmup)
}

/// The Maxwellian ratio of a rough scene's steady state (noise) or cooling state.
pub fn maxwellian_ratio(d: usize, alpha_n: f64, alpha_t: f64, cooling: bool) -> Option<f64> {
    let m = RoughMaxwellian::new(d, alpha_n, alpha_t, crate::collision::rough::default_inertia(d));
    if cooling {
        m.ratio_free_cooling()
    } else {
        m.ratio_translational_noise()
    }
}

/// One row of the grid: the run and its comparison.
struct Row {
    alpha_n: f64,
    alpha_t: f64,
    report: Report,
    expected: f64,
}

/// The grid's (α_n, α_t) points and scenes, in row order.
fn grid(d: usize, cooling: bool, size: (usize, usize, usize), seed: u64) -> Vec<(f64, f64, Scene)> {
    let mut points = Vec::new();
    for (i, &an) in ALPHA_N.iter().enumerate() {
        for (j, &at) in ALPHA_T.iter().enumerate() {
            let k = (i * ALPHA_T.len() + j) as u64;
            let s = if cooling { rough_cooling(d, an, at, size, seed + k) } else { rough_thermostat(d, an, at, size, seed + k) };
            points.push((an, at, s));
        }
    }
    points
}

/// The grid's table; returns the largest relative miss and where it is.
fn table(md: &mut String, rows: &[Row]) -> (f64, f64, f64) {
    let _ = writeln!(md, "| α_n | α_t | T_rot/T_tr | Maxwellian | (R − R_M)/R_M | dev/σ | a2 | a2_rot | a11 | kurtosis | ν of P(c_x) |\n|---|---|---|---|---|---|---|---|---|---|---|");
    let mut worst = (0.0f64, f64::NAN, f64::NAN);
    for r in rows {
        let o = &r.report.observables;
        let ratio = o["temperature_ratio"];
        let rel = ratio.mean / r.expected - 1.0;
        if rel.abs() > worst.0.abs() {
            worst = (rel, r.alpha_n, r.alpha_t);
        }
        let nu = crate::observe::tails::stretched_exponent(&r.report.histograms["c_x"], run::STRETCHED_RANGE.0, run::STRETCHED_RANGE.1);
        let nu = nu.map_or("—".to_string(), |(e, _, _)| crate::audit::document::with_error(Some(e.mean), Some(e.stderr)));
        let _ = writeln!(
            md,
            "| {} | {} | {:.5} ± {:.5} | {:.5} | {:+.4} | {:+.1} | {:.4} ± {:.4} | {:.4} ± {:.4} | {:.4} ± {:.4} | {:.4} ± {:.4} | {nu} |",
            r.alpha_n,
            r.alpha_t,
            ratio.mean,
            ratio.stderr,
            r.expected,
            rel,
            (ratio.mean - r.expected) / ratio.stderr,
            o["a2"].mean,
            o["a2"].stderr,
            o["a2_rotational"].mean,
            o["a2_rotational"].stderr,
            o["a11"].mean,
            o["a11"].stderr,
            o["kurtosis"].mean,
            o["kurtosis"].stderr,
        );
    }
    worst
}

/// T_rot/T_tr against α_t for each α_n, measured, with the Maxwellian curve.
fn ratio_figure(path: &Path, title: &str, d: usize, cooling: bool, rows: &[Row]) -> Result<(), String> {
    let mut series = Vec::new();
    for (k, &an) in ALPHA_N.iter().enumerate() {
        let pts: Vec<&Row> = rows.iter().filter(|r| r.alpha_n == an).collect();
        series.push(Series::measured(
            format!("measured, α_n = {an}"),
            pts.iter().map(|r| (r.alpha_t, r.report.observables["temperature_ratio"].mean)).collect(),
            pts.iter().map(|r| r.report.observables["temperature_ratio"].stderr).collect(),
            k,
        ));
        if cooling {
            let curve: Vec<(f64, f64)> =
                (-50..=100).map(|j| j as f64 / 100.0).filter_map(|at| maxwellian_ratio(d, an, at, true).map(|r| (at, r))).collect();
            series.push(Series::curve(format!("Maxwellian, α_n = {an}"), curve, k, Dash::Solid));
        }
    }
    if !cooling {
        let curve: Vec<(f64, f64)> = (-50..=100).map(|j| j as f64 / 100.0).filter_map(|at| maxwellian_ratio(d, 0.7, at, false).map(|r| (at, r))).collect();
        series.push(Series::curve("Maxwellian q(1+α_t)/(1+2q−α_t), any α_n", curve, BLACK, Dash::Solid));
    }
    plot(path, title, Axis::linear("α_t"), Axis::linear("T_rot / T_tr"), &series)
}

/// Runs the grids (one batch) and writes `rough.md` and its figures into `out`.
pub fn write_report(lab: &mut Lab, budget: Budget, out: &Path) -> Result<(), Halt> {
    let start = lab.seconds();
    let size = match budget {
        Budget::Quick => (5_000, 4, 200),
        Budget::Full => (20_000, 8, 800),
    };
    let cases: Vec<(bool, usize)> = [false, true].into_iter().flat_map(|cooling| [2, 3].map(|d| (cooling, d))).collect();
    let grids: Vec<Vec<(f64, f64, Scene)>> = cases.iter().map(|&(cooling, d)| grid(d, cooling, size, 7000 + 100 * d as u64 + if cooling { 50 } else { 0 })).collect();
    let scenes: Vec<Scene> = grids.iter().flatten().map(|(_, _, s)| s.clone()).collect();
    let mut reports = lab.runs(&scenes)?.into_iter();
    lab.ready_to_write()?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let (n, r, samples) = size;
    let mut md = String::new();
    let _ = writeln!(md, "# Rough particles: temperature ratio and shape\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- report rough --budget {} --out {}`.\n", budget.name(), out.display());
    let _ = writeln!(
        md,
        "Rule `rough` (PHYSICS.md §4), q = 1/2 (discs) and 2/5 (spheres). Each point: N = {n}, {r} replicas, {samples} snapshots 0.5 collisions per particle apart after a warm-up of ten Maxwellian relaxation times of the ratio (at least 40 collisions per particle; `studies::rough::rough_warmup`), its own seed. \
         Under white noise (translations only, D = 1) the Maxwellian theory gives T_rot/T_tr = q(1+α_t)/(1+2q−α_t) for every α_n and d; in free cooling the root of the balance of PHYSICS.md §6 \
         (`theory::RoughMaxwellian`). a2 and the kurtosis are those of the translational velocities, a2_rot = (d_rot/(d_rot+2))⟨|w|⁴⟩/⟨|w|²⟩² − 1 that of the reduced spins, \
         a11 = ⟨|u|²|w|²⟩/(⟨|u|²⟩⟨|w|²⟩) − 1 their correlation; the Maxwellian closure assumes all three zero, and its miss is the finding. \
         ν: the effective exponent of P(c_x) over 10⁻⁵ ≤ P/P(0) ≤ 0.5 (2 for a Gaussian; claim 6). The dynamics itself is checked without the closure by the exact collision-moment identities of tests/rough.rs. \
         The third-order Sonine theory of Santos, Kremer & dos Santos (arXiv 1009.6180) is not implemented: this build only has the Maxwellian formulas to compare with.\n"
    );
    let mut summary = Vec::new();
    for (&(cooling, d), points) in cases.iter().zip(&grids) {
        {
            let what = if cooling { "free cooling (homogeneous cooling state)" } else { "white noise on translations" };
            let _ = writeln!(md, "## d = {d}, {what}\n");
            let rows: Vec<Row> = points
                .iter()
                .map(|&(alpha_n, alpha_t, _)| Row {
                    alpha_n,
                    alpha_t,
                    report: reports.next().expect("one report per scene"),
                    expected: maxwellian_ratio(d, alpha_n, alpha_t, cooling).unwrap_or(f64::NAN),
                })
                .collect();
            let (worst, an, at) = table(&mut md, &rows);
            let file = format!("rough-ratio-{}-{d}d.svg", if cooling { "cooling" } else { "noise" });
            ratio_figure(&out.join(&file), &format!("T_rot/T_tr, d = {d}, {what}"), d, cooling, &rows)?;
            let line = format!("d = {d}, {what}: the Maxwellian ratio misses by at most {:+.1} % (at α_n = {an}, α_t = {at})", 100.0 * worst);
            let _ = writeln!(md, "\n![T_rot/T_tr against α_t]({file})\n\n{line}.\n");
            summary.push(line);
        }
    }
    let _ = writeln!(md, "## Summary\n");
    for s in &summary {
        let _ = writeln!(md, "- {s}");
    }
    let _ = writeln!(md, "\nWall time: {:.0} s on {} threads.", lab.seconds() - start, rayon::current_num_threads());
    Ok(crate::output::write_atomic(&out.join("rough.md"), md.as_bytes()).map_err(|e| e.to_string())?)
}
