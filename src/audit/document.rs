//! The audit's outputs: the verdict table (terminal), audit.md with every measured
//! value, criterion and run, audit.json, and the figures of each claim.

use super::{Audit, CheckResult, ClaimResult, Runs};
use crate::audit::claim::{Claim, Plan};
use crate::studies::figures;
use crate::studies::plot::{plot, Axis, Dash, Series, BLACK};
use std::fmt::Write as _;
use std::path::Path;

/// A value and its error, rounded to the error's second significant digit.
pub fn with_error(mean: Option<f64>, stderr: Option<f64>) -> String {
    match (mean, stderr) {
        (Some(m), Some(s)) if s > 0.0 => {
            let digits = 1 - libm::floor(libm::log10(s)) as i32;
            if (0..=8).contains(&digits) {
                let d = digits as usize;
                format!("{m:.d$} ± {s:.d$}")
            } else {
                format!("{m:.3e} ± {s:.1e}")
            }
        }
        (Some(m), Some(_)) => format!("{m:.6} (exact)"),
        (Some(m), None) => format!("{m:.4} ± ?"),
        _ => "—".into(),
    }
}

/// Text for a Markdown table cell: `|` (as in |c_x|) would end the cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The table printed on the terminal.
pub fn table(audit: &Audit) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{:<4} {:<28} {:>22}  {:<28} {:<18} {:>6} {:>9}", "#", "claim", "measured ± stderr", "criterion", "verdict", "stages", "verdict/s");
    for c in &audit.claims {
        let _ = writeln!(
            s,
            "{:<4} {:<28} {:>22}  {:<28} {:<18} {:>6} {:>9.0}",
            c.claim,
            c.id,
            with_error(c.measured, c.stderr),
            c.criterion.split(" (").next().unwrap_or_default(),
            c.verdict.name(),
            c.stages,
            c.decided_after_seconds
        );
        if c.readings.len() > 1 {
            for r in &c.readings {
                let _ = writeln!(s, "{:<4}   {:<34} {:>20}  {:<28} {:<18}", "", format!("· {}", r.name), with_error(r.measured, r.stderr), r.criterion, r.verdict.name());
            }
        }
    }
    let _ = writeln!(s, "\n{} budget, {:.0} s elapsed on {} threads{}", audit.budget.name(), audit.wall_seconds, audit.threads, clock_note(audit));
    let _ = writeln!(s, "stages: replicas doubling until decided; verdict/s: elapsed time when the claim's last check was decided; each look at Bonferroni's k_L for the check's looks, a Student-t quantile of the error's dof (3.51σ for k = 3 over 6 looks at ∞ dof, 3.76 at 50)");
    s
}

/// Whether `--max-seconds` cut the audit short.
fn clock_note(audit: &Audit) -> String {
    match audit.max_seconds {
        Some(m) if audit.stopped_by_clock => format!("; stopped by --max-seconds {m}: the checks it cut are inconclusive"),
        Some(m) => format!("; --max-seconds {m} (not reached)"),
        None => String::new(),
    }
}

/// Writes the figures of every claim into `dir/figures` and records them (paths
/// relative to `dir`) in the claim results.
pub fn write_figures(dir: &Path, audit: &mut Audit, claims: &[Claim], runs: &Runs) -> Result<(), String> {
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| format!("{}: cannot create: {e}", fig_dir.display()))?;
    use rayon::prelude::*;
    // Each claim's figures are files of their own: drawn in parallel.
    audit.claims.par_iter_mut().zip(claims).try_for_each(|(result, claim)| -> Result<(), String> {
        let mut names = Vec::new();
        let mut drawn: Vec<Vec<usize>> = Vec::new();
        for (i, (check, plan)) in result.checks.iter().zip(&claim.checks).enumerate() {
            let Plan::Runs(_) = &plan.plan else { continue };
            let stem = format!("{}-{}", result.id, i + 1);
            // Checks that measure other things of the same runs share their figures.
            let ids: Vec<usize> = check.runs.iter().map(|r| r.run).collect();
            let shared = drawn.contains(&ids);
            drawn.push(ids);
            let reports: Vec<(String, &crate::report::Report)> =
                check.runs.iter().filter_map(|r| runs.report(r.run).map(|rep| (if r.label == "—" { "DSMC".into() } else { r.label.clone() }, rep))).collect();
            if reports.is_empty() {
                continue;
            }
            // Every figure names the model (dimension, convention) and the readings
            // (of every check these runs serve: the distributions are drawn once).
            let mut readings: Vec<String> = Vec::new();
            for other in result.checks.iter().filter(|o| o.runs.iter().map(|r| r.run).eq(check.runs.iter().map(|r| r.run))) {
                readings.extend(other.readings.iter().filter(|r| !readings.contains(r)).cloned().collect::<Vec<_>>());
            }
            let context = format!("{}; {}", check.model, readings_phrase(&readings));
            let title = |what: &str| format!("claim {} ({}), check {}: {what}\n{context}", result.claim, result.id, i + 1);
            if !shared {
                distributions(&fig_dir, &stem, &title, &reports, &mut names)?;
            }
            let spec = &claim.spec.checks[plan.spec];
            if let (Some(sweep), Some(observable)) = (&spec.sweep, spec.measure.swept_observable()) {
                let name = format!("{stem}-sweep.svg");
                sweep_figure(&fig_dir.join(&name), &title(&format!("{observable} against {}", sweep.key)), &sweep.key, observable, &sweep.values, &spec.measure, check, runs)?;
                names.push(format!("figures/{name}"));
            }
        }
        result.figures = names;
        Ok(())
    })
}

/// "reading X" or "readings X, Y", as tables and figures name them.
fn readings_phrase(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    format!("{} {}", if names.len() == 1 { "reading" } else { "readings" }, quoted.join(", "))
}

/// P(c_x) on both scales, and μ(α) where the runs record it.
fn distributions(
    fig_dir: &Path,
    stem: &str,
    title: &dyn Fn(&str) -> String,
    reports: &[(String, &crate::report::Report)],
    names: &mut Vec<String>,
) -> Result<(), String> {
    let c_x: Vec<(String, &crate::observe::Histogram)> = reports.iter().filter_map(|(l, r)| r.histograms.get("c_x").map(|h| (l.clone(), h))).collect();
    let name = format!("{stem}-pcx-log.svg");
    figures::pcx_log(&fig_dir.join(&name), &title("P(c_x), log-linear"), &c_x)?;
    names.push(format!("figures/{name}"));
    let name = format!("{stem}-pcx-linear.svg");
    figures::pcx_linear(&fig_dir.join(&name), &title("P(c_x), linear"), &c_x)?;
    names.push(format!("figures/{name}"));
    let mu: Vec<(String, &crate::observe::Histogram)> = reports.iter().filter_map(|(l, r)| r.histograms.get("alpha").map(|h| (l.clone(), h))).collect();
    if !mu.is_empty() {
        let name = format!("{stem}-mu.svg");
        figures::mu_loglog(&fig_dir.join(&name), &title("collision-weighted μ(α)"), &mu)?;
        names.push(format!("figures/{name}"));
    }
    Ok(())
}

/// The observable against the swept value, with the theory of the run reports
/// where they have one (the first-Sonine kurtosis, for example). A crossing also
/// shows its fitted curve, the level it crosses (where not 0, which every linear
/// axis through 0 draws), the crossing with its 95 % band, and, for a2 or the
/// kurtosis of smooth particles with constant α against α, every Sonine order the
/// reports quote (`theory::sonine::a2_orders`). A key or observable spanning
/// decades goes on a log axis. An extrapolation to 0 shows its fitted line and the
/// value at 0 with its error.
#[allow(clippy::too_many_arguments)]
fn sweep_figure(path: &Path, title: &str, key: &str, observable: &str, values: &[f64], measure: &crate::audit::measure::Measure, check: &CheckResult, runs: &Runs) -> Result<(), String> {
    use crate::audit::measure::{FitKind, Measure};
    let mut points = Vec::new();
    let mut theory = Vec::new();
    let mut scene = None;
    for (r, &x) in check.runs.iter().zip(values) {
        if let Some(rep) = runs.report(r.run) {
            if let Some(e) = rep.observables.get(observable).filter(|e| e.mean.is_finite() && e.stderr.is_finite()) {
                points.push((x, e.mean, e.stderr));
            }
            if let Some(t) = rep.theory.get(observable) {
                theory.push((x, *t));
            }
            scene.get_or_insert(&rep.scene);
        }
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let measured: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.1)).collect();
    let error: Vec<f64> = points.iter().map(|p| p.2).collect();
    let (lo, hi) = (values.iter().copied().fold(f64::INFINITY, f64::min), values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    // An extrapolation to 0 is drawn to 0, on a linear axis.
    let extrapolated = matches!(measure, Measure::Extrapolated { of } if matches!(of.as_ref(), Measure::Observable { name } if name == observable));
    let x_axis = if extrapolated { Axis::linear(key) } else { Axis::for_values(key, values) };
    let y_axis = Axis::for_values(observable, &measured.iter().map(|p| p.1).collect::<Vec<_>>());
    let grid = x_axis.grid(lo, hi, 40);
    let mut series = vec![Series::measured("DSMC", measured.clone(), error.clone(), 0)];
    // Every quoted Sonine order, where it applies, else the reports' own theory.
    // The higher orders' quadrature is costly (about a second a point at order 5 in
    // d = 3) and the curves are smooth: nine points across the sweep.
    let coarse = x_axis.grid(lo, hi, 8);
    let orders = scene.and_then(|s| sonine_orders(s, key, observable, &coarse));
    match orders {
        Some(curves) => {
            for (k, (label, points)) in curves.into_iter().enumerate() {
                series.push(Series::curve(label, points, [BLACK, 4, 2][k % 3], [Dash::Solid, Dash::Dashed, Dash::DashDot][k % 3]));
            }
        }
        None if !theory.is_empty() => series.push(Series::curve("analytic prediction (PHYSICS.md §6)", theory, BLACK, Dash::Solid)),
        None => {}
    }
    if let (Measure::Crossing { level, fit, .. }, Some(v)) = (measure, check.values.first()) {
        if measured.len() >= 3 && v.value.mean.is_finite() {
            // The same fit as the measure (observe::fit, about the sweep's mean).
            let (x, y): (Vec<f64>, Vec<f64>) = measured.iter().map(|&(a, b)| (a, b - level)).unzip();
            let s = &error;
            let x0 = x.iter().sum::<f64>() / x.len() as f64;
            let curve: Vec<(f64, f64)> = match fit {
                FitKind::Linear => {
                    let f = crate::observe::fit::linear_fit(&x, &y, s, x0);
                    grid.iter().map(|&g| (g, level + f.at(g).0)).collect()
                }
                FitKind::Quadratic => {
                    let f = crate::observe::fit::quadratic_fit(&x, &y, s, x0);
                    grid.iter().map(|&g| (g, level + f.c[0] + f.c[1] * (g - x0) + f.c[2] * (g - x0) * (g - x0))).collect()
                }
            };
            series.push(Series::curve(format!("{} fit", if *fit == FitKind::Linear { "linear" } else { "quadratic" }), curve, 1, Dash::Dotted));
            if *level != 0.0 {
                series.push(Series::curve(format!("level {observable} = {level}"), vec![(lo, *level), (hi, *level)], BLACK, Dash::Dashed));
            }
            let (m, se) = (v.value.mean, v.value.stderr);
            series.push(Series::x_band(format!("crossing at {} (band: 95 %)", with_error(Some(m), Some(se))), m, m - 1.96 * se, m + 1.96 * se, 1));
        }
    }
    if let (true, Some(v)) = (extrapolated, check.values.first()) {
        if measured.len() >= 2 && v.value.mean.is_finite() && v.value.stderr.is_finite() {
            // The measure's own fit: a straight line through the points, weighted by
            // their errors, whose value at 0 is the extrapolation.
            let (x, y): (Vec<f64>, Vec<f64>) = measured.iter().copied().unzip();
            let f = crate::observe::fit::linear_fit(&x, &y, &error, 0.0);
            series.push(Series::curve("linear fit", x_axis.grid(0.0, hi, 40).into_iter().map(|g| (g, f.at(g).0)).collect(), 1, Dash::Dotted));
            series.push(Series::measured(
                format!("{key} → 0: {}", with_error(Some(v.value.mean), Some(v.value.stderr))),
                vec![(0.0, v.value.mean)],
                vec![v.value.stderr],
                1,
            ));
        }
    }
    plot(path, title, x_axis, y_axis, &series)
}

/// A labelled curve.
type Curve = (String, Vec<(f64, f64)>);

/// The Sonine orders of a2 at one point, and the point: (α's bits, d, heated).
type Orders = [(&'static str, f64); 3];
type OrdersKey = (u64, usize, bool);

/// For a2 or the kurtosis (3·a2) of smooth particles with constant α, swept over
/// α, white noise or free cooling: each quoted Sonine order on `grid`.
fn sonine_orders(scene: &crate::scene::Scene, key: &str, observable: &str, grid: &[f64]) -> Option<Vec<Curve>> {
    use crate::scene::{CollisionSpec, ForcingSpec};
    use crate::theory::sonine::{a2_orders, State};
    let factor = match observable {
        "a2" => 1.0,
        "kurtosis" => 3.0,
        _ => return None,
    };
    let state = match (&scene.collision, &scene.forcing) {
        (CollisionSpec::Constant { .. }, ForcingSpec::WhiteNoise { strength: Some(_), .. }) => State::Heated,
        (CollisionSpec::Constant { .. }, ForcingSpec::None {}) => State::Cooling,
        _ => return None,
    };
    if key != "collision.alpha" {
        return None;
    }
    // Checks judged under two readings draw the same sweep: each point once.
    static DONE: std::sync::Mutex<Vec<(OrdersKey, Option<Orders>)>> = std::sync::Mutex::new(Vec::new());
    let orders_at = |alpha: f64| {
        let key = (alpha.to_bits(), scene.dimension, state == State::Heated);
        if let Some((_, v)) = DONE.lock().expect("not poisoned").iter().find(|(k, _)| *k == key) {
            return *v;
        }
        let v = a2_orders(alpha, scene.dimension, state).ok();
        DONE.lock().expect("not poisoned").push((key, v));
        v
    };
    let mut curves: Vec<Curve> = Vec::new();
    for &alpha in grid {
        let Some(orders) = orders_at(alpha) else { continue };
        for (k, (name, a2)) in orders.iter().enumerate() {
            if curves.len() <= k {
                curves.push((format!("{name}, {observable} = {}", if factor == 1.0 { "a2" } else { "3·a2" }), Vec::new()));
            }
            curves[k].1.push((alpha, factor * a2));
        }
    }
    Some(curves)
}

/// audit.md: the verdict table, then every claim with its checks, values, runs and
/// figures.
pub fn markdown(audit: &Audit) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Claims audit: Barrat & Trizac, random inelasticity and velocity fluctuations in a driven granular gas\n");
    let _ = writeln!(
        s,
        "Generated by `cargo run --release -- audit --budget {}` from `{}`. The whole audit took **{:.0} s** of elapsed time on {} threads{}.\n",
        audit.budget.name(),
        audit.claims_dir,
        audit.wall_seconds,
        audit.threads,
        clock_note(audit)
    );
    let _ = writeln!(s, "Stages: {}. Source of the rule: Bonferroni's inequality (e.g. Jennison & Turnbull, *Group Sequential Methods*, 2000); `tests/stages.rs` checks its rate of wrong decisions.\n", crate::audit::LOOKS_RULE);
    let _ = writeln!(
        s,
        "Verdicts: a value's confidence interval is m ± (kσ + a), σ its standard error (independent replicas, autocorrelation-corrected) and a the stated systematic allowance. \
         *supported*: the interval lies on the claim's side of the criterion; *contradicted*: wholly on the other side; *inconclusive*: it straddles the boundary; \
         *not implemented*: the model does not exist in this build yet. Under each reading (a model the claim's words admit) the claim is supported only if every check of that reading is; \
         the claim is supported or contradicted only when every reading agrees, otherwise it *depends on reading* and the row lists each reading's verdict. The measured value shown is the deciding one.\n"
    );
    let _ = writeln!(s, "| # | claim | measured ± stderr | at | criterion | verdict | stages | verdict after (s) | run time (s) |\n|---|---|---|---|---|---|---|---|---|");
    for c in &audit.claims {
        let _ = writeln!(
            s,
            "| {} | [{}](#{}) | {} | {} | {} | {} | {} | {:.0} | {:.1} |",
            c.claim,
            c.id,
            c.id,
            with_error(c.measured, c.stderr),
            cell(&c.deciding),
            cell(&c.criterion),
            cell(&verdict_cell(c)),
            c.stages,
            c.decided_after_seconds,
            c.wall_seconds
        );
    }
    let _ = writeln!(s, "\n*Verdict after*: the audit's elapsed time when the claim's last check was decided (its time to verdict). Run times are the sums of the replicas the verdict uses, which ran in parallel with the others' (shared runs count in each claim).");
    for c in &audit.claims {
        claim_section(&mut s, c);
    }
    s
}

/// The verdict, and each reading's when there are several.
pub fn verdict_cell(c: &ClaimResult) -> String {
    let mut text = format!("**{}**", c.verdict.name());
    if c.readings.len() > 1 {
        let each: Vec<String> = c.readings.iter().map(|r| format!("{}: {}", r.name, r.verdict.name())).collect();
        text.push_str(&format!(" ({})", each.join("; ")));
    }
    text
}

fn claim_section(s: &mut String, c: &ClaimResult) {
    let _ = writeln!(s, "\n## {}\n", c.id);
    let _ = writeln!(s, "**Claim {}** ({}), from `{}`:\n", c.claim, c.source, c.file);
    let _ = writeln!(s, "> {}\n", c.statement.trim());
    let _ = writeln!(s, "**Verdict: {}.**", c.verdict.name());
    if c.readings.len() > 1 || c.readings.iter().any(|r| !r.why.is_empty()) {
        let _ = writeln!(s, "\nReadings (the models the claim's words admit; each is judged on its own checks):\n");
        let _ = writeln!(s, "| reading | checks | measured ± stderr | at | criterion | verdict |\n|---|---|---|---|---|---|");
        for r in &c.readings {
            let checks: Vec<String> = r.checks.iter().map(|k| k.to_string()).collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | **{}** |",
                cell(&r.name),
                checks.join(", "),
                with_error(r.measured, r.stderr),
                cell(&r.deciding),
                cell(&r.criterion),
                r.verdict.name()
            );
        }
        let _ = writeln!(s);
        for r in &c.readings {
            let _ = writeln!(s, "- *{}*: {}", r.name, r.why.trim());
        }
    }
    for (i, k) in c.checks.iter().enumerate() {
        let control = if k.control { " (control: it must pass for the claim to be decided)" } else { "" };
        let _ = writeln!(s, "\n### Check {}: {} — {}{control}\n", i + 1, k.what, k.verdict.name());
        if let Some(m) = &k.missing_model {
            let _ = writeln!(s, "Not run: this build has no {m}. The check is kept so that it runs as soon as the model exists.\n");
        }
        let set = if k.reading_set.is_empty() { String::new() } else { format!(" (its overrides: `{}`)", k.reading_set.join("`, `")) };
        let _ = writeln!(s, "- model: {}; {}{set}", if k.model.is_empty() { "—" } else { &k.model }, readings_phrase(&k.readings));
        let _ = writeln!(s, "- measured: {}\n- criterion: {}\n- why: {}", k.measure, k.criterion, k.why.trim());
        if !k.stages.is_empty() {
            let each: Vec<String> = k
                .stages
                .iter()
                .map(|g| format!("{} ({} replicas, {:.0} s): {} {}", g.stage, g.replicas, g.seconds, with_error(g.measured, g.stderr), g.verdict.name()))
                .collect();
            let _ = writeln!(s, "- stages (cap {} of {} looks): {}", k.cap, k.looks, each.join("; "));
        }
        if let Some(why) = &k.undecided {
            let _ = writeln!(s, "- undecided: {why}");
        }
        let _ = writeln!(s);
        if !k.values.is_empty() {
            let _ = writeln!(s, "| point | measured ± stderr | verdict | note |\n|---|---|---|---|");
            for v in &k.values {
                let m = Some(v.value.mean).filter(|x| x.is_finite());
                let e = Some(v.value.stderr).filter(|x| x.is_finite());
                let note = match &v.value.caveat {
                    Some(c) if v.value.detail.is_empty() => c.clone(),
                    Some(c) => format!("{}; **{c}**", v.value.detail),
                    None => v.value.detail.clone(),
                };
                let _ = writeln!(s, "| {} | {} | {} | {} |", cell(&v.value.label), with_error(m, e), v.verdict.name(), cell(&note));
            }
        }
        if !k.runs.is_empty() {
            let _ = writeln!(s, "\nRuns:\n\n| point | N | replicas | snapshots | collisions | wall (s) | digest |\n|---|---|---|---|---|---|---|");
            for r in &k.runs {
                let _ = writeln!(s, "| {} | {} | {} | {} | {:.3e} | {:.1} | `{}` |", cell(&r.label), r.particles, r.replicas, r.samples, r.collisions as f64, r.wall_seconds, r.digest);
            }
            for r in &k.runs {
                for w in &r.warnings {
                    let _ = writeln!(s, "\n- warning ({}): {w}", r.label);
                }
            }
        }
    }
    if !c.figures.is_empty() {
        let _ = writeln!(s, "\nFigures:\n");
        for f in &c.figures {
            let _ = writeln!(s, "![{f}]({f})");
        }
    }
}
