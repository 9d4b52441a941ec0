//! Checks against exact solutions (`granular report exact`, verification/reports/exact.md):
//! the inelastic Maxwell model (IMM) of Ernst & Brito, `collision::kernel::Maxwell`,
//! whose homogeneous Boltzmann equation is solved exactly (`theory::maxwell`). Each
//! check compares a measurement with an exact value with no allowance: the
//! tolerance is k standard errors, and the finite-N corrections are either derived
//! (the temperature, the cooling law) or below a hundredth of the error (the
//! moments, whose O(1/N) the report measures). The same functions run the quick
//! checks of tests/maxwell.rs.
//!
//! Errors: moments and tail functionals use the run's estimators (`observe`: replica
//! series with τ_int, the delta method over the histogram's series); the cooling
//! law and the histograms compare the mean of independent runs (seeds seed + k) with
//! their scatter (`observe::mean_and_stderr`), the histograms by a χ² over bins with
//! Box's law for the bins' correlation (`golden::box_p_value`).

use super::lab::{Halt, Lab};
use super::plot::{plot, Axis, Dash, Series};
use super::Budget;
use crate::golden::{box_p_value, student_term};
use crate::observe::{mean_and_stderr, Estimate};
use crate::report::Report;
use crate::scene::Scene;
use crate::theory::maxwell::{one_d, Model, State};
use std::fmt::Write as _;
use std::path::Path;

/// Standard errors a check may deviate by.
pub const K: f64 = 4.0;

/// How the model is named in every line of the report.
pub const MODEL: &str = "inelastic Maxwell model (Ernst & Brito: σ̂ uniform, constant collision frequency ν0 = 1)";

/// One exact check: measured ± error against the exact value.
#[derive(Clone, Debug)]
pub struct Check {
    pub name: String,
    pub measured: f64,
    pub stderr: f64,
    pub exact: f64,
    /// Wall seconds of the runs behind it.
    pub seconds: f64,
}

impl Check {
    pub fn z(&self) -> f64 {
        (self.measured - self.exact) / self.stderr
    }

    pub fn passes(&self) -> bool {
        self.z().abs() <= K
    }

    /// One line: PASS/FAIL, the numbers, z.
    pub fn line(&self) -> String {
        format!(
            "{} {}: measured {} ± {}, exact {}, z = {:+.2} (tolerance {K}σ, no allowance)",
            if self.passes() { "PASS" } else { "FAIL" },
            self.name,
            number(self.measured),
            number(self.stderr),
            number(self.exact),
            self.z()
        )
    }
}

/// A scene of the IMM with the constant rule: `forcing` is "none" or "white-noise"
/// (D = 1); T0 = 1 in free cooling, the exact T_st under white noise.
#[allow(clippy::too_many_arguments)]
pub fn scene(d: usize, alpha: f64, heated: bool, n: usize, replicas: usize, samples: usize, interval: f64, warmup: f64, seed: u64) -> Scene {
    let forcing = if heated { "kind = \"white-noise\"\nstrength = 1.0" } else { "kind = \"none\"" };
    let mut s = super::built_in(d, &format!("rule = \"constant\"\nalpha = {alpha}\nkernel = \"maxwell\""), forcing, n, replicas, samples, seed, warmup);
    s.sampling.interval = interval;
    s.name = format!("{}, d = {d}, α = {alpha}, {}", MODEL, if heated { "white noise" } else { "free cooling" });
    if heated {
        s.initial_temperature = None;
    }
    s
}

/// The moment checks of one run: a2 and a3 (where their estimators have a finite
/// variance: the cooling state's power-law tail needs ⟨c⁸⟩, ⟨c¹²⟩ finite) and,
/// under white noise, T_st(N) (exact at N); `alpha` is the theory's α (the
/// mutation test runs another one).
pub fn moment_checks(report: &Report, alpha: f64) -> Vec<Check> {
    let d = report.dimension;
    let heated = report.scene.forcing.white_noise().is_some();
    let model = Model::new(d, alpha);
    let state = if heated { State::Heated } else { State::Cooling };
    let mu = model.scaled_moments(state, 6);
    let label = |what: &str| format!("{what}, d = {d}, α = {alpha}, {}, N = {}", if heated { "white noise" } else { "cooling state" }, report.particles);
    let mut out = Vec::new();
    let mut push = |name: String, e: Estimate, exact: f64| out.push(Check { name, measured: e.mean, stderr: e.stderr, exact, seconds: report.wall_seconds });
    if mu[4].is_some() {
        push(label("a2"), report.observables["a2"], model.a2(state).expect("finite"));
    }
    if mu[6].is_some() {
        push(label("a3"), report.observables["a3"], model.a3(state).expect("finite"));
    }
    if heated {
        push(label("T_st"), report.observables["temperature"], model.stationary_temperature_finite(1.0, 1.0, report.particles));
    }
    out
}

/// The free-cooling law of N particles from independent runs (one per report, the
/// same scene but the seed), interval by interval: between snapshots m collisions
/// apart, the replica-mean T̄ obeys E[T̄_(k+1)/T̄_k | the state at k] = q^m exactly,
/// q = 1 − (1−α²)/(d(N−1)), so the ratios less q^m are martingale differences
/// (uncorrelated: their mean's error is s/√n, no τ_int), and each interval's elapsed
/// time is the mean of the replicas' Gamma(m)/Λ, Λ = Nν0/2, independent of the
/// velocities. Checked: the mean ratio against q^m, the mean time against m/Λ, and
/// the decay rate in time −ln(mean ratio)/(mean time) against −Λ ln q (at fixed t,
/// E[T(t)] = T0 e^(−Λ(1−q)t); the snapshots are at fixed collision counts, whence
/// −Λ ln q rather than Λ(1 − q)).
pub fn cooling_law(reports: &[Report], alpha: f64) -> Vec<Check> {
    let r0 = &reports[0];
    let (d, n) = (r0.dimension, r0.particles);
    let nf = n as f64;
    let x = (1.0 - alpha * alpha) / (d as f64 * (nf - 1.0));
    let scene = &r0.scene;
    let m = (scene.snapshot_target(1) - scene.snapshot_target(0)) as f64;
    let rate = 0.5 * nf; // Λ at ν0 = 1
    let seconds: f64 = reports.iter().map(|r| r.wall_seconds).sum();
    let (mut ratios, mut times) = (Vec::new(), Vec::new());
    for r in reports {
        let tr = r.trajectory.as_ref().expect("free cooling has a trajectory");
        for k in 1..tr.time.len() {
            let (a, b) = (tr.temperature[k - 1], tr.temperature[k]);
            if a.is_normal() && b.is_normal() {
                ratios.push(b / a);
                times.push(tr.time[k] - tr.time[k - 1]);
            }
        }
    }
    let (ratio, ratio_se) = mean_and_stderr(&ratios);
    let (time, time_se) = mean_and_stderr(&times);
    let q_power = libm::exp(m * libm::log1p(-x));
    let label = |what: &str| format!("{what}, d = {d}, α = {alpha}, free cooling, N = {n}, {} runs × {} intervals of m = {m:.0} collisions", reports.len(), ratios.len() / reports.len());
    let decay = -libm::log(ratio) / time;
    // Delta method: ratio and time are independent (the waits do not depend on the velocities).
    let decay_se = decay * ((ratio_se / (ratio * libm::log(ratio))).powi(2) + (time_se / time).powi(2)).sqrt();
    vec![
        Check { name: label("E[T̄_(k+1)/T̄_k] against q^m"), measured: ratio, stderr: ratio_se, exact: q_power, seconds },
        Check { name: label("interval time against m/Λ"), measured: time, stderr: time_se, exact: m / rate, seconds },
        Check { name: label("decay rate −d ln T/dt against −Λ ln q"), measured: decay, stderr: decay_se, exact: -rate * libm::log1p(-x), seconds },
    ]
}

/// A χ² of the mean histogram of independent runs against exact bin integrals.
#[derive(Clone, Debug)]
pub struct HistogramTest {
    pub chi2: f64,
    pub bins: usize,
    /// Box's degrees of freedom of the correlated sum.
    pub effective: f64,
    pub p_value: f64,
    /// (centre, mean density, its error, exact mean density) per bin used.
    pub points: Vec<(f64, f64, f64, f64)>,
    /// The largest |z| of a bin.
    pub worst: f64,
    /// The scale s of the exact law P(c/s)/s compared (1 unless fitted), and its
    /// error from the scatter of the runs' own fitted scales.
    pub scale: (f64, f64),
}

/// The c_x histograms of independent runs against `exact(lo, hi)` (the exact
/// probability of a bin): each bin with at least `min_count` counts in every run is
/// a term t = (mean − exact)/(s/√n), Student t with n − 1 dof, carried to χ²₁; the
/// sum's law is Box's, its correlations those of the runs. Only bins within
/// |c_x| ≤ `within` enter.
///
/// With `fit_scale` the exact law is compared up to its scale, P(c/s)/s with s
/// fitted (least squares of the terms, then each run's own s for its error): the
/// shape alone. The 1D cooling state needs it: its per-snapshot normalisation by
/// the N-particle T of a law with ⟨c⁴⟩ = ∞ widens the histogram by a factor that
/// vanishes only slowly with N (the report measures it). The p-value then counts
/// one degree of freedom too many (conservative).
pub fn histogram_test(reports: &[Report], exact: &dyn Fn(f64, f64) -> f64, min_count: u64, fit_scale: bool, within: f64) -> HistogramTest {
    let h0 = &reports[0].histograms["c_x"];
    let n = reports.len() as f64;
    let bins: Vec<usize> = (0..h0.density.len())
        .filter(|&k| h0.edges[k].abs().max(h0.edges[k + 1].abs()) <= within + 1e-9 && reports.iter().all(|r| r.histograms["c_x"].counts[k] >= min_count))
        .collect();
    let scaled = |s: f64, k: usize| exact(h0.edges[k] / s, h0.edges[k + 1] / s) / (h0.edges[k + 1] - h0.edges[k]);
    // The scale minimising Σ((m − e(s))/σ)² over `runs` (golden section on [0.8, 1.25]).
    let fit = |runs: &[&Report]| -> f64 {
        let cost = |s: f64| {
            bins.iter()
                .map(|&k| {
                    let values: Vec<f64> = runs.iter().map(|r| r.histograms["c_x"].density[k]).collect();
                    let m = values.iter().sum::<f64>() / values.len() as f64;
                    let weight = h0.counts[k].max(1) as f64;
                    (m - scaled(s, k)).powi(2) * weight / (m * m)
                })
                .sum::<f64>()
        };
        let (mut a, mut b) = (0.8, 1.25);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..80 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if cost(c) < cost(d) {
                b = d;
            } else {
                a = c;
            }
        }
        0.5 * (a + b)
    };
    let all: Vec<&Report> = reports.iter().collect();
    let scale = if fit_scale {
        let own: Vec<f64> = reports.iter().map(|r| fit(&[r])).collect();
        (fit(&all), mean_and_stderr(&own).1)
    } else {
        (1.0, 0.0)
    };
    let (mut chi2, mut standard, mut points, mut worst) = (0.0, Vec::new(), Vec::new(), 0.0f64);
    for &k in &bins {
        let (lo, hi) = (h0.edges[k], h0.edges[k + 1]);
        let values: Vec<f64> = reports.iter().map(|r| r.histograms["c_x"].density[k]).collect();
        let (m, se) = mean_and_stderr(&values);
        let e = scaled(scale.0, k);
        let t = (m - e) / se;
        chi2 += student_term(t, n - 1.0);
        worst = worst.max(t.abs());
        let s = se * n.sqrt();
        standard.push(values.iter().map(|v| (v - m) / s).collect::<Vec<f64>>());
        points.push((0.5 * (lo + hi), m, se, e));
    }
    let (effective, p_value) = box_p_value(chi2, &standard);
    HistogramTest { chi2, bins: points.len(), effective, p_value, points, worst, scale }
}

/// The 1D cooling state's Hill estimates at each threshold with enough tail values,
/// against the exact Hill functional of 2√2/(π(1 + 2c²)²) at that threshold (no
/// extrapolation: each threshold has its exact value).
pub fn hill_checks(report: &Report) -> Vec<Check> {
    let tails = report.tails.as_ref().expect("the cooling state records its tail");
    tails
        .velocity_hill
        .iter()
        .filter(|h| h.count >= crate::observe::tails::MIN_TAIL_COUNT)
        .map(|h| Check {
            name: format!("Hill exponent of P(c_x) above |c_x| = {}, d = 1, α = {}, cooling state, N = {}", h.threshold, alpha_of(report), report.particles),
            measured: h.exponent.mean,
            stderr: h.exponent.stderr,
            exact: one_d::cooling_hill(h.threshold),
            seconds: report.wall_seconds,
        })
        .collect()
}

/// The exponential rate of the 1D white-noise tail between two windows of the
/// histogram, ln(P[w1]/P[w2])/(distance), against the same functional of the exact
/// bin integrals (→ a = √8/√(1−α²) far out); its error by the delta method over the
/// histogram's series.
pub fn tail_rate_check(report: &Report, alpha: f64, windows: ((f64, f64), (f64, f64))) -> Check {
    let h = &report.histograms["c_x"];
    let density = one_d::HeatedDensity::new(alpha);
    let inside = |(lo, hi): (f64, f64)| -> Vec<usize> { (0..h.density.len()).filter(|&k| h.edges[k] >= lo - 1e-9 && h.edges[k + 1] <= hi + 1e-9 || -h.edges[k + 1] >= lo - 1e-9 && -h.edges[k] <= hi + 1e-9).collect() };
    let (first, second) = (inside(windows.0), inside(windows.1));
    let distance = 0.5 * (windows.1 .0 + windows.1 .1) - 0.5 * (windows.0 .0 + windows.0 .1);
    let rate = |density: &[f64]| {
        let mass = |bins: &[usize]| bins.iter().map(|&k| density[k]).sum::<f64>();
        libm::log(mass(&first) / mass(&second)) / distance
    };
    let measured = h.functional(rate);
    let exact_mass = |(lo, hi): (f64, f64)| 2.0 * density.integral(lo, hi);
    let exact = libm::log(exact_mass(windows.0) / exact_mass(windows.1)) / distance;
    Check {
        name: format!("tail rate ln(P[{:?}]/P[{:?}])/Δc, d = 1, α = {alpha}, white noise, N = {} (far out: a = {:.4})", windows.0, windows.1, report.particles, density.tail_rate),
        measured: measured.mean,
        stderr: measured.stderr,
        exact,
        seconds: report.wall_seconds,
    }
}

fn alpha_of(report: &Report) -> f64 {
    match report.scene.collision {
        crate::scene::CollisionSpec::Constant { alpha, .. } => alpha,
        _ => f64::NAN,
    }
}

/// Budgets of the report: (N, replicas, snapshots) of a moment run, the number of
/// independent runs of the histogram and cooling-law checks and their N.
struct Sizes {
    n: usize,
    replicas: usize,
    samples: usize,
    runs: usize,
    runs_n: usize,
}

fn sizes(budget: Budget) -> Sizes {
    match budget {
        Budget::Quick => Sizes { n: 20_000, replicas: 2, samples: 200, runs: 12, runs_n: 5_000 },
        Budget::Full => Sizes { n: 100_000, replicas: 4, samples: 400, runs: 32, runs_n: 20_000 },
    }
}

/// The α of the moment checks, per state and dimension: the cooling state only
/// where a2's estimator has a finite variance (s* > 4, `Model::cooling_tail_root`).
const HEATED_ALPHAS: [f64; 3] = [0.2, 0.5, 0.8];
const COOLING_ALPHAS: [(usize, f64); 6] = [(2, 0.7), (2, 0.8), (2, 0.9), (3, 0.5), (3, 0.7), (3, 0.9)];

/// Collisions per particle before the 1D cooling state is sampled: its c⁻⁴ tail
/// forms slowly (the moments of order near 3 relax at λ_s − sλ_1 → 0); after 40 the
/// Hill estimates above |c_x| = 3 were still 2–3σ steep at N = 5000 and 50000, after
/// 200 within 1σ.
pub const HCS_WARMUP: f64 = 200.0;

/// Runs the study and writes `exact.md` and its figures into `out`.
pub fn write_report(lab: &mut Lab, budget: Budget, out: &Path) -> Result<(), Halt> {
    let start = lab.seconds();
    let z = sizes(budget);
    let mut scenes = Vec::new();
    for d in 1..=3 {
        for (k, &alpha) in HEATED_ALPHAS.iter().enumerate() {
            scenes.push(scene(d, alpha, true, z.n, z.replicas, z.samples, 1.0, 20.0, 100 + 10 * d as u64 + k as u64));
        }
    }
    for (k, &(d, alpha)) in COOLING_ALPHAS.iter().enumerate() {
        scenes.push(scene(d, alpha, false, z.n, z.replicas, z.samples, 1.0, 40.0, 200 + k as u64));
    }
    // The size of the neglected O(1/N): the same white-noise case at N = 2000.
    let small = 2_000;
    scenes.push(scene(2, 0.5, true, small, z.replicas, 5 * z.samples, 1.0, 20.0, 150));
    let moment_count = scenes.len() - 1;
    // Independent runs: the 1D cooling state (α = 0.5) and white noise (α = 0.5),
    // and free cooling in 2D and 3D for the law in time.
    // The 1D cooling state's far tail fills slowly (moments near the diverging order
    // relax at the rate λ_s − sλ_1 → 0): a warm-up of 200 collisions per particle.
    let runs = |d: usize, alpha: f64, heated: bool, seed: u64, samples: usize, n: usize| -> Vec<Scene> {
        let warmup = if d == 1 && !heated { HCS_WARMUP } else { 40.0 };
        (0..z.runs as u64)
            .map(|k| {
                let mut s = scene(d, alpha, heated, n, 2, samples, 1.0, warmup, seed + k);
                // The cooling state's c⁻⁴ tail is resolved far out: twice the range.
                let wide = d == 1 && !heated;
                s.sampling.bins = if wide { 96 } else { 48 };
                s.sampling.c_max = if wide { 12.0 } else { 6.0 };
                s
            })
            .collect()
    };
    let families = [
        runs(1, 0.5, false, 1000, 400, z.runs_n),
        runs(1, 0.5, true, 2000, 400, z.runs_n),
        runs(2, 0.3, false, 3000, 60, z.runs_n),
        runs(3, 0.8, false, 4000, 60, z.runs_n),
        runs(1, 0.5, false, 5000, 400, z.runs_n / 10),
    ];
    for f in &families {
        scenes.extend(f.iter().cloned());
    }
    let reports = lab.runs(&scenes)?;
    lab.ready_to_write()?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let (moment_reports, rest) = reports.split_at(moment_count);
    let (size_reports, rest) = rest.split_at(1);
    let family = |k: usize| &rest[k * z.runs..(k + 1) * z.runs];

    let mut md = String::new();
    let _ = writeln!(md, "# Checks against exact solutions: the inelastic Maxwell model\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- report exact --budget {} --out {}`.\n", budget.name(), out.display());
    let _ = writeln!(
        md,
        "Model: the {MODEL} (`collision::kernel`, `theory::maxwell`). Its homogeneous Boltzmann equation closes moment by moment, so each value below is exact: every check is |measured − exact| ≤ {K}σ with no allowance. The finite-N corrections of the temperature and of the cooling law are derived and included; those of the moments (O(1/N)) are not, and the section on finite N measures them: at the N used they are about a tenth of the error.\n"
    );
    let mut all: Vec<Check> = Vec::new();

    let _ = writeln!(md, "## Moments: a2, a3 and T_st\n");
    let _ = writeln!(md, "Each run: N = {}, {} replicas, {} snapshots 1 collision per particle apart after 20 (white noise) or 40 (free cooling) of warm-up; errors from the replicas' series with τ_int (`observe`). The cooling state is checked only where the estimator of a2 has a finite variance (⟨c⁸⟩ finite: s* > 4, f ~ c^(−d−2s*)), and a3 where ⟨c¹²⟩ is finite; in d = 1 and at α ≤ 0.3 its moments diverge or their time averages have no standard error (below).\n", z.n, z.replicas, z.samples);
    let _ = writeln!(md, "| check | measured ± error | exact | z | wall s |\n|---|---|---|---|---|");
    let mut index = 0;
    for _dimension in 1..=3 {
        for &alpha in &HEATED_ALPHAS {
            let checks = moment_checks(&moment_reports[index], alpha);
            index += 1;
            table_rows(&mut md, &checks);
            all.extend(checks);
        }
    }
    for &(_, alpha) in &COOLING_ALPHAS {
        let checks = moment_checks(&moment_reports[index], alpha);
        index += 1;
        table_rows(&mut md, &checks);
        all.extend(checks);
    }
    let _ = writeln!(md, "\nIn d = 1 the cooling state's ⟨c⁴⟩ is infinite (f ~ c⁻⁴): `granular run` reports a2, a3 and the kurtosis as not measured, with that reason. In d = 2 at α = 0.3 (s* = {:.3}) a2 exists but its estimator's variance does not: see the section on finite N.\n", Model::new(2, 0.3).cooling_tail_root().unwrap_or(f64::NAN));

    // The cooling law in time.
    let _ = writeln!(md, "## Free cooling in time\n");
    let _ = writeln!(md, "With ν0 = 1 each pair collides at rate 1/(N−1), so E[T] after K collisions is T_K0·q^(K−K0), q = 1 − (1−α²)/(d(N−1)), and the K collisions take Gamma(K)/Λ, Λ = N/2: in time, E[T(t)] = T0 exp(−Λ(1−q)t), the model's Haff law (exponential, where hard spheres' is a power law). {} independent runs of N = {} (2 replicas each) per case, every interval of one collision per particle a term: the ratios less q^m are martingale differences, so the error of their mean is their scatter over √n.\n", z.runs, z.runs_n);
    let _ = writeln!(md, "| check | measured ± error | exact | z | wall s |\n|---|---|---|---|---|");
    for (k, alpha) in [(0usize, 0.5), (2, 0.3), (3, 0.8)] {
        let checks = cooling_law(family(k), alpha);
        table_rows(&mut md, &checks);
        all.extend(checks);
    }
    // T(t) figure for d = 2.
    {
        let reports = family(2);
        let tr0 = reports[0].trajectory.as_ref().expect("trajectory");
        let points = tr0.time.len();
        let (mut measured, mut errors) = (Vec::new(), Vec::new());
        for j in 0..points {
            let values: Vec<f64> = reports.iter().map(|r| r.trajectory.as_ref().unwrap().ln_temperature[j] - r.trajectory.as_ref().unwrap().ln_temperature[0]).collect();
            let times: Vec<f64> = reports.iter().map(|r| r.trajectory.as_ref().unwrap().time[j]).collect();
            measured.push((mean_and_stderr(&times).0, mean_and_stderr(&values).0));
            errors.push(mean_and_stderr(&values).1);
        }
        let n = reports[0].particles as f64;
        let lambda = 0.5 * n * (1.0 - 0.09) / (2.0 * (n - 1.0));
        let t0 = measured[0].0;
        let exact: Vec<(f64, f64)> = measured.iter().map(|(t, _)| (*t, -lambda * (t - t0))).collect();
        plot(
            &out.join("exact-cooling-2d.svg"),
            &format!("free cooling, d = 2, α = 0.3: ln T(t)/T(t0)\n{MODEL}, N = {}, mean of {} runs", reports[0].particles, reports.len()),
            Axis::linear("t"),
            Axis::linear("ln T/T0"),
            &[Series::measured("DSMC", measured, errors, 0), Series::curve("exact: −Λ(1−q)(t − t0)", exact, 1, Dash::Solid)],
        )?;
        let _ = writeln!(md, "\n![ln T against t, d = 2](exact-cooling-2d.svg)\n");
    }

    // Histograms.
    let _ = writeln!(md, "## The 1D velocity distributions\n");
    let _ = writeln!(md, "P(c_x), c_x = v/√(2T_snapshot), from {} independent runs of N = {} (2 replicas, 400 snapshots each, after 200 (cooling state) or 40 collisions per particle) against the exact bin integrals: the cooling state 2√2/(π(1 + 2c²)²) (Baldassarri, Marconi & Puglisi 2002) and the white-noise state of Ben-Naim & Krapivsky's product, inverted as in Santos & Ernst (2003) (`theory::maxwell::one_d`, to about 1e-14). Every bin with ≥ 20 counts in each run is a term; the χ² of the mean against the exact values has Box's law for the bins' correlations (their common normalisation by T).\n", z.runs, z.runs_n);
    let hcs = histogram_test(family(0), &one_d::cooling_integral, 20, true, 6.0);
    let hcs_small = histogram_test(family(4), &one_d::cooling_integral, 20, true, 6.0);
    let hcs_wide = histogram_test(family(0), &one_d::cooling_integral, 20, true, 12.0);
    let heated_density = one_d::HeatedDensity::new(0.5);
    let heated = histogram_test(family(1), &|lo, hi| heated_density.integral(lo, hi), 20, false, 6.0);
    let unscaled = histogram_test(family(0), &one_d::cooling_integral, 20, false, 6.0);
    let _ = writeln!(md, "A histogram passes at p > 10⁻³.\n");
    let _ = writeln!(md, "| state | N | scale s of P(c/s)/s | bins | χ² | Box's dof | p-value | largest bin \\|z\\| | wall s |\n|---|---|---|---|---|---|---|---|---|");
    for (name, t, k) in [
        ("cooling state, α = 0.5, shape (s fitted), \\|c_x\\| ≤ 6", &hcs, 0),
        ("cooling state, α = 0.5, shape (s fitted), \\|c_x\\| ≤ 6", &hcs_small, 4),
        ("cooling state, α = 0.5, shape (s fitted), \\|c_x\\| ≤ 12", &hcs_wide, 0),
        ("cooling state, α = 0.5, s = 1, \\|c_x\\| ≤ 6", &unscaled, 0),
        ("white noise, α = 0.5, s = 1", &heated, 1),
    ] {
        let seconds: f64 = family(k).iter().map(|r| r.wall_seconds).sum();
        let _ = writeln!(md, "| {name} | {} | {:.4} ± {:.4} | {} | {:.1} | {:.1} | {:.2e} | {:.2} | {seconds:.1} |", family(k)[0].particles, t.scale.0, t.scale.1, t.bins, t.chi2, t.effective, t.p_value, t.worst);
    }
    let _ = writeln!(md, "\nThe white-noise histogram agrees with the exact law as it stands. The cooling state's agrees in shape, but each snapshot is normalised by its own N-particle T, and with ⟨c⁴⟩ = ∞ that T is dominated by a few fast particles: most snapshots have a T below the mean and the pooled histogram is wider by the factor s, which falls from {:.4} at N = {} to {:.4} at N = {} (s − 1 ∝ N^(−{:.2}) between the two; the law of this correction is not derived here). The exact law is the N → ∞ limit of the shape and of s alike. Beyond |c_x| ≈ 8 the measured tail falls a few per cent below the exact one (the figure; the Hill estimates above 12 and 16 of the next section): that part of the c⁻⁴ tail fills slowest (the moments of order near 3 relax at λ_s − sλ_1 → 0), and over |c_x| ≤ 12 the shape test fails at this warm-up. It is reported, not asserted.\n", hcs_small.scale.0, family(4)[0].particles, hcs.scale.0, family(0)[0].particles, libm::log((hcs_small.scale.0 - 1.0) / (hcs.scale.0 - 1.0)) / libm::log(10.0));
    for (file, title, t) in [("exact-hcs-1d.svg", "cooling state, d = 1, α = 0.5", &hcs), ("exact-white-noise-1d.svg", "white noise, d = 1, α = 0.5", &heated)] {
        let curve = if t.scale.0 == 1.0 { "exact".to_string() } else { format!("exact shape P(c/s)/s, s = {:.4}", t.scale.0) };
        let measured = Series::measured("DSMC", t.points.iter().map(|p| (p.0, p.1)).collect(), t.points.iter().map(|p| p.2).collect(), 0);
        let exact = Series::curve(curve, t.points.iter().map(|p| (p.0, p.3)).collect(), 1, Dash::Solid);
        plot(&out.join(file), &format!("P(c_x), {title}\n{MODEL}, to the deepest bin with ≥ 20 counts in every run"), Axis::linear("c_x = v_x/√(2T)"), Axis::log("P(c_x)"), &[measured, exact])?;
        let _ = writeln!(md, "\n![{title}]({file})");
    }

    // Tails.
    let _ = writeln!(md, "\n## Tails\n");
    let _ = writeln!(md, "The cooling state's tail c⁻⁴: the Hill estimate at each threshold with ≥ 1000 values above it (four of the runs, each with its own error) against the exact Hill functional of the exact density at that threshold; the white-noise tail e^(−a|c|), a = √8/√(1−α²): the log-ratio of two tail windows against the same functional of the exact bins.\n");
    let _ = writeln!(md, "| check | measured ± error | exact | z | wall s |\n|---|---|---|---|---|");
    let mut tail_checks = Vec::new();
    for r in family(0).iter().take(4) {
        tail_checks.extend(hill_checks(r));
    }
    for r in family(1).iter().take(4) {
        tail_checks.push(tail_rate_check(r, 0.5, ((2.0, 2.5), (3.0, 3.5))));
    }
    table_rows(&mut md, &tail_checks);
    all.extend(tail_checks);
    let _ = writeln!(md, "\nBen-Naim & Krapivsky's free-cooling exponents σ of P(v) ~ v^(−σ) (σ = d + 2s*, s* the root of λ_s = sλ_1, `Model::cooling_tail_exponent`):\n");
    let _ = writeln!(md, "| α | d = 1 | d = 2 | d = 3 |\n|---|---|---|---|");
    for alpha in [0.0, 0.3, 0.5, 0.7, 0.9] {
        let cell = |d: usize| Model::new(d, alpha).cooling_tail_exponent().map_or("—".into(), |s| format!("{s:.4}"));
        let _ = writeln!(md, "| {alpha} | {} | {} | {} |", cell(1), cell(2), cell(3));
    }
    for (k, d, alpha) in [(2usize, 2usize, 0.3), (3, 3, 0.8)] {
        let r = &family(k)[0];
        if let (Some(t), Some(exact)) = (r.tails.as_ref(), Model::new(d, alpha).cooling_marginal_exponent()) {
            let hills: Vec<String> = t.velocity_hill.iter().map(|h| format!("{}: {:.3} ± {:.3}", h.threshold, h.exponent.mean, h.exponent.stderr)).collect();
            let _ = writeln!(md, "\nd = {d}, α = {alpha} (one run): Hill estimates of P(c_x) by threshold {}; the marginal's asymptotic exponent is 1 + 2s* = {exact:.4} (Hill estimates approach it from below as the threshold grows; not asserted, finite thresholds sit below the limit).", hills.join(", "));
        }
    }

    let _ = writeln!(md, "\n## Finite N\n");
    let large = &moment_reports[HEATED_ALPHAS.len() + 1];
    let exact = Model::new(2, 0.5).a2(State::Heated).expect("finite");
    let at = |r: &Report| r.observables["a2"];
    let (a_small, a_large) = (at(&size_reports[0]), at(large));
    let slope = (a_small.mean - exact) * small as f64;
    let _ = writeln!(
        md,
        "White noise, d = 2, α = 0.5: a2 = {:.6} ± {:.6} at N = {small} and {:.6} ± {:.6} at N = {}, exact {exact:.6} (N → ∞): a2 − exact ≈ b/N with b = {slope:.2} ± {:.2}, so at N = {} the neglected correction is {:.1e}, {:.2} of the error there.\n",
        a_small.mean, a_small.stderr, a_large.mean, a_large.stderr, z.n, a_small.stderr * small as f64, z.n, slope / z.n as f64, (slope / z.n as f64).abs() / a_large.stderr
    );
    let root = Model::new(2, 0.3).cooling_tail_root().unwrap_or(f64::NAN);
    let _ = writeln!(
        md,
        "Cooling state, d = 2, α = 0.3: s* = {root:.3}, so ⟨c⁴⟩ is finite (exact a2 = {:.4}) but ⟨c⁶⟩ and ⟨c⁸⟩ are not: a2's time average has no standard error, and `granular run` reports it as not measured, with that reason. A finite-N gas lacks the tail beyond its fastest particle, which carries a share ∝ N^(2/s* − 1) = N^({:.2}) of ⟨c⁴⟩: no check is possible there at any affordable N.\n",
        Model::new(2, 0.3).a2(State::Cooling).unwrap_or(f64::NAN),
        2.0 / root - 1.0
    );

    let failed = all.iter().filter(|c| !c.passes()).count();
    let _ = writeln!(md, "\n## Summary\n\n{} checks, {failed} outside {K}σ; histograms within |c_x| ≤ 6: p = {:.3} (cooling state, shape), {:.3} (white noise). Total wall time: {:.0} s on {} threads.", all.len(), hcs.p_value, heated.p_value, lab.seconds() - start, rayon::current_num_threads());
    Ok(crate::output::write_atomic(&out.join("exact.md"), md.as_bytes()).map_err(|e| format!("{}: {e}", out.display()))?)
}

fn table_rows(md: &mut String, checks: &[Check]) {
    for c in checks {
        let _ = writeln!(md, "| {} | {} ± {} | {} | {:+.2} | {:.1} |", c.name.replace('|', "\\|"), number(c.measured), number(c.stderr), number(c.exact), c.z(), c.seconds);
    }
}

/// Six decimals, or six significant digits for small values.
fn number(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:.6e}")
    } else {
        format!("{x:.6}")
    }
}
