//! The extreme-case report (verification/reports/extreme.md, `granular report
//! extreme`): stiff, degenerate and huge cases, each with what it shows, the
//! measured numbers against an exact or stated expectation, whether the run reached
//! a steady state, and its wall time. tests/extreme.rs runs the same cases at the
//! quick budget through the functions here.

use super::lab::{Halt, Lab};
use super::{built_in, Budget};
use crate::scene::Scene;
use crate::engine::{Engine, EngineConfig, RESCALE_BAND};
use crate::observe::mean_and_stderr;
use crate::report::Report;
use crate::rng::replica_stream;
use crate::run;
use crate::theory;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// One case of the report.
pub struct Case {
    pub name: String,
    /// What the case shows.
    pub shows: &'static str,
    pub measured: String,
    pub expected: String,
    /// Whether the measurement met its expectation (None: nothing to compare with).
    pub pass: Option<bool>,
    /// "yes", "no (…)", or "scaling state" (free cooling).
    pub steady: String,
    pub wall_seconds: f64,
}

/// The standard errors a check allows.
pub const K: f64 = 4.0;

fn pass(measured: f64, stderr: f64, expected: f64, allowance: f64) -> bool {
    (measured - expected).abs() <= K * stderr + allowance
}

fn pm(e: &crate::observe::Estimate) -> String {
    if e.mean.is_finite() {
        format!("{:.5} ± {:.1e}", e.mean, e.stderr)
    } else {
        "not measured".into()
    }
}

/// Whether a report describes a steady state (no drift warning).
pub fn steady(report: &Report) -> String {
    if matches!(report.scene.forcing, crate::scene::ForcingSpec::None {}) {
        return "scaling state (free cooling)".into();
    }
    match report.diagnostics.warnings.iter().find(|w| w.starts_with("no steady state")) {
        Some(_) => format!("no (ln T drifts {} per collision per particle)", pm(&report.observables["energy_drift_rate"])),
        None => "yes".into(),
    }
}

/// Budget sizes: (particles, replicas, samples).
fn size(budget: Budget) -> (usize, usize, usize) {
    match budget {
        Budget::Quick => (1_000, 4, 100),
        Budget::Full => (20_000, 8, 400),
    }
}

/// α = 0 and 10⁻⁶ in d = 1, 2, 3, under white noise and in free cooling: the runs
/// complete with clean numbers; under noise the energy balance (dissipation =
/// dD(1 − 1/N), exact) holds; in free cooling the shape is that of a scaling state.
pub fn totally_inelastic(lab: &mut Lab, budget: Budget) -> Result<Vec<Case>, Halt> {
    let (n, r, samples) = size(budget);
    let mut cases = Vec::new();
    let mut points = Vec::new();
    for alpha in [0.0, 1e-6] {
        for d in 1..=3 {
            for cooling in [false, true] {
                let forcing = if cooling { "kind = \"none\"" } else { "kind = \"white-noise\"\nstrength = 1.0" };
                let scene = super::try_built_in(d, &format!("rule = \"constant\"\nalpha = {alpha}"), forcing, n, r, samples, 900 + d as u64, 20.0).map(|mut s| {
                    if !cooling {
                        s.initial_temperature = None;
                    }
                    s
                });
                points.push((alpha, d, cooling, scene));
            }
        }
    }
    let scenes: Vec<Scene> = points.iter().filter_map(|p| p.3.as_ref().ok().cloned()).collect();
    let mut runs = lab.try_runs(&scenes)?.into_iter();
    for (alpha, d, cooling, scene) in points {
        {
            {
                let name = format!("α = {alpha:e}, d = {d}, {}", if cooling { "free cooling" } else { "white noise" });
                if let Err(e) = scene {
                    cases.push(Case {
                        name,
                        shows: "a scene without a dynamics is refused before it runs",
                        measured: format!("refused (exit {}): {}", e.status, e.message),
                        expected: "refused: rods at α = 0 stick after one collision".into(),
                        pass: Some(e.status == 2 && d == 1 && cooling && alpha == 0.0),
                        steady: "—".into(),
                        wall_seconds: 0.0,
                    });
                    continue;
                }
                let (result, wall_seconds) = runs.next().expect("one run per scene");
                match result {
                    Ok(report) => {
                        let a2 = report.observables["a2"];
                        let (measured, expected, ok) = if cooling {
                            let rate = report.observables["reduced_cooling_rate"];
                            (
                                format!("a2 = {}, ζ/(n√T) = {}", pm(&a2), pm(&rate)),
                                format!("first Sonine a2 = {:.4} (indicative at α = 0)", theory::a2_cooling(alpha, d)),
                                None,
                            )
                        } else {
                            let diss = report.observables["dissipation_rate"];
                            let exact = d as f64 * (1.0 - 1.0 / n as f64);
                            (
                                format!("a2 = {}, dissipation = {}", pm(&a2), pm(&diss)),
                                format!("dissipation = dD(1 − 1/N) = {exact:.5} exactly"),
                                Some(pass(diss.mean, diss.stderr, exact, 0.0)),
                            )
                        };
                        cases.push(Case {
                            name,
                            shows: "the stiffest restitution runs and gives finite numbers",
                            measured,
                            expected,
                            pass: ok,
                            steady: steady(&report),
                            wall_seconds,
                        });
                    }
                    Err(e) => cases.push(Case {
                        name,
                        shows: "the stiffest restitution runs and gives finite numbers",
                        measured: format!("stopped (exit {}): {}", e.status, e.message),
                        expected: "a completed run, or a frozen gas reported as such (rods at α = 0)".into(),
                        pass: Some(e.status == 3 && e.message.contains("froze") && alpha == 0.0),
                        steady: "no (frozen)".into(),
                        wall_seconds,
                    }),
                }
            }
        }
    }
    Ok(cases)
}

/// α = 1 under white noise: nothing dissipates, T grows at exactly 2D(1 − 1/N) per
/// unit time. The slope of each replica's T(t) (each replica run alone, so that
/// the slopes are independent), K standard errors over replicas.
pub fn elastic_heating(lab: &mut Lab, budget: Budget) -> Result<(f64, f64, f64, bool, Case), Halt> {
    let (n, r, samples) = size(budget);
    let start = lab.seconds();
    let mut detected = 0;
    let mut scenes: Vec<Scene> = (0..r.max(4))
        .map(|k| {
            let mut s = built_in(2, "rule = \"constant\"\nalpha = 1.0", "kind = \"white-noise\"\nstrength = 1.0", n, 1, samples, 950 + k as u64, 5.0);
            s.initial_temperature = Some(1.0);
            s
        })
        .collect();
    // The drift detection, on one run of all the replicas together.
    let mut together = built_in(2, "rule = \"constant\"\nalpha = 1.0", "kind = \"white-noise\"\nstrength = 1.0", n, r.max(4), samples, 949, 5.0);
    together.initial_temperature = Some(1.0);
    scenes.push(together);
    let mut reports = lab.runs(&scenes)?;
    let report_together = reports.pop().expect("the joint run");
    let slopes: Vec<f64> = reports
        .iter()
        .map(|report| {
            let tr = report.trajectory.as_ref().expect("every report has a trajectory");
            let l = tr.time.len() - 1;
            (tr.temperature[l] - tr.temperature[0]) / (tr.time[l] - tr.time[0])
        })
        .collect();
    detected += report_together.diagnostics.warnings.iter().any(|w| w.starts_with("no steady state") && w.contains("elastic")) as usize;
    let (m, se) = mean_and_stderr(&slopes);
    let expected = 2.0 * (1.0 - 1.0 / n as f64);
    let case = Case {
        name: "α = 1, d = 2, white noise".into(),
        shows: "no steady state is reported as such; T(t) grows as 2Dt exactly",
        measured: format!("dT/dt = {m:.5} ± {se:.1e} over {} single-replica runs; the {}-replica run {} no steady state", slopes.len(), r.max(4), if detected == 1 { "reports" } else { "does NOT report" }),
        expected: format!("2D(1 − 1/N) = {expected:.5}; no steady state reported, naming the elastic collisions"),
        pass: Some(pass(m, se, expected, 0.0) && detected == 1),
        steady: steady(&report_together),
        wall_seconds: lab.seconds() - start,
    };
    Ok((m, se, expected, detected == 1, case))
}

/// T∞ + A·e^(−s/τ) fitted to (s, T) by least squares: τ by golden-section search,
/// T∞ and A linear at each τ. Returns (τ, T∞).
fn exponential_fit(points: &[(f64, f64)], tau_guess: f64) -> (f64, f64) {
    let fit = |tau: f64| -> (f64, f64, f64) {
        let n = points.len() as f64;
        let (mut se, mut see, mut sy, mut sye) = (0.0, 0.0, 0.0, 0.0);
        for &(x, y) in points {
            let e = libm::exp(-(x - points[0].0) / tau);
            se += e;
            see += e * e;
            sy += y;
            sye += y * e;
        }
        let a = (n * sye - se * sy) / (n * see - se * se);
        let c = (sy - a * se) / n;
        let r = points.iter().map(|&(x, y)| (y - c - a * libm::exp(-(x - points[0].0) / tau)).powi(2)).sum();
        (r, c, a)
    };
    let (mut lo, mut hi) = (0.2 * tau_guess, 5.0 * tau_guess);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if fit(m1).0 < fit(m2).0 {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let tau = 0.5 * (lo + hi);
    (tau, fit(tau).1)
}

/// The relaxation of T at α = 0.999 from T0 = 4 T_st, in collisions per particle τ.
/// With ν ∝ √T and κ = ζ/ν = (1 − α²)/d (Maxwellian), dT/dτ = 2D/ν(T) − κT, i.e.
/// for x = T/T_st − 1: dx/dτ = κ[(1 + x)^(−1/2) − (1 + x)], whose linear rate is
/// (3/2)κ (relaxation time 2/(3κ); 1/(1−α²) sets its scale). The measurement:
/// T∞ + A e^(−τ/τ_fit) fitted from where x first falls below 0.3, in each of eight
/// independent runs (mean ± standard error); the expectation: the same fit applied
/// to the solution of the ODE on the same points, so that the nonlinearity of the
/// window is in the expectation, not in an allowance. In d = 2 near-elastic
/// collisions relax the shape within a few collisions and the ODE should hold; in
/// d = 1 elastic collisions only exchange velocities, the shape relaxes far more
/// slowly than T, and the T-only ODE is not expected to hold (reported, not checked).
/// Eight runs, not four: T's fluctuations relax on the same time τ, so one run's
/// fit scatters by about 6 % (standard deviation 40 over 18 runs of 8 replicas at
/// d = 2), and a standard error from four runs (3 degrees of freedom) is itself
/// unreliable. Four runs once gave 669.4 ± 3.0 against the ODE's 692.6 (a
/// 7.7σ failure); eighteen runs (those four and fourteen more) gave 688.4 ± 9.4.
/// Then the same scene with a 20-collision warm-up: the drift warning must fire.
pub fn slow_relaxation(lab: &mut Lab, budget: Budget, d: usize) -> Result<(f64, f64, f64, bool, Vec<Case>), Halt> {
    let alpha = 0.999;
    let kappa = theory::cooling_per_collision(alpha, d, 0.0);
    let tau = 2.0 / (3.0 * kappa);
    // Particles, replicas per run, runs (the quick budget splits its replicas).
    let (n, r, groups) = match budget {
        Budget::Quick => (1_000, 2, 8u64),
        Budget::Full => (4_000, 8, 8u64),
    };
    let t_st = theory::stationary_temperature(1.0, alpha, d, 1.0, 0.0);
    let span = 8.0 * tau;
    let samples = (span / 2.0) as usize;
    let (mut fits, mut expected_fits) = (Vec::new(), Vec::new());
    let mut last = None;
    let mut scenes: Vec<Scene> = (0..groups)
        .map(|group| {
            let mut s = built_in(d, &format!("rule = \"constant\"\nalpha = {alpha}"), "kind = \"white-noise\"\nstrength = 1.0", n, r, samples, 970 + 10 * d as u64 + group, 0.0);
            s.sampling.interval = 2.0;
            s.initial_temperature = Some(4.0 * t_st);
            s
        })
        .collect();
    let mut short = built_in(d, &format!("rule = \"constant\"\nalpha = {alpha}"), "kind = \"white-noise\"\nstrength = 1.0", n, 4, 200, 971, 20.0);
    short.initial_temperature = Some(4.0 * t_st);
    scenes.push(short);
    let mut runs = lab.try_runs(&scenes)?;
    let (short_report, short_seconds) = runs.pop().expect("the short run");
    let short_report = short_report.map_err(|e| Halt::Failed(e.to_string()))?;
    let relax_seconds: f64 = runs.iter().map(|r| r.1).sum();
    for (report, _) in runs {
        let report = report.map_err(|e| Halt::Failed(e.to_string()))?;
        let tr = report.trajectory.as_ref().expect("every report has a trajectory");
        let late = &tr.temperature[3 * tr.temperature.len() / 4..];
        let t_late = late.iter().sum::<f64>() / late.len() as f64;
        let first = tr.temperature.iter().position(|t| *t < 1.3 * t_late).unwrap_or(0);
        let points: Vec<(f64, f64)> = (first..tr.temperature.len()).map(|k| (tr.collisions_per_particle[k], tr.temperature[k])).collect();
        fits.push(exponential_fit(&points, tau).0);
        // The ODE from the same starting excess, sampled at the same τ (RK4, 20 steps per interval).
        let rhs = |x: f64| kappa * (1.0 / (1.0 + x).sqrt() - (1.0 + x));
        let mut x = points[0].1 / t_late - 1.0;
        let mut ode = vec![(points[0].0, 1.0 + x)];
        for w in points.windows(2) {
            let h = (w[1].0 - w[0].0) / 20.0;
            for _ in 0..20 {
                let k1 = rhs(x);
                let k2 = rhs(x + 0.5 * h * k1);
                let k3 = rhs(x + 0.5 * h * k2);
                let k4 = rhs(x + h * k3);
                x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            ode.push((w[1].0, 1.0 + x));
        }
        expected_fits.push(exponential_fit(&ode, tau).0);
        last = Some(report);
    }
    let ((m, se), (e, _)) = (mean_and_stderr(&fits), mean_and_stderr(&expected_fits));
    let report = last.expect("eight runs");
    let checked = d >= 2;
    let relax = Case {
        name: format!("α = 0.999, d = {d}, white noise, from T0 = 4 T_st"),
        shows: if checked {
            "slow relaxation: the measured relaxation time against the Maxwellian energy balance"
        } else {
            "slow relaxation in d = 1, where collisions barely change the shape: a finding, not a check"
        },
        measured: format!("τ_fit = {m:.1} ± {se:.1} collisions per particle ({groups} runs of {r} replicas)"),
        expected: format!(
            "{e:.1} from the ODE on the same points (linear limit 2/(3κ) = {tau:.1}, κ = (1−α²)/d = {kappa:.5}; 1/(1−α²) = {:.1})",
            1.0 / (1.0 - alpha * alpha)
        ),
        pass: checked.then(|| pass(m, se, e, 0.0)),
        steady: format!("relaxes from 4 T_st by design (then: {})", steady(&report)),
        wall_seconds: relax_seconds,
    };
    let warned = short_report.diagnostics.warnings.iter().any(|w| w.starts_with("no steady state") && w.contains("warmup"));
    let warm = Case {
        name: "the same with a warm-up of 20 collisions per particle".into(),
        shows: "a warm-up far shorter than the relaxation is detected by a warning",
        measured: format!(
            "warning {}; a2 = {} (vs {:.5} theory at steady state)",
            if warned { "fired" } else { "did NOT fire" },
            pm(&short_report.observables["a2"]),
            theory::a2_heated(alpha, 1)
        ),
        expected: "the drift warning names the warm-up".into(),
        pass: Some(warned),
        steady: steady(&short_report),
        wall_seconds: short_seconds,
    };
    Ok((m, se, e, warned, vec![relax, warm]))
}

/// The exact mean change of ln T per collision of a lone pair (N = 2, centre of
/// mass at rest, so T ∝ |g|²): |g'|² = |g|²(1 − (1 − α²)cos²θ) with the impact
/// angle drawn ∝ cos θ. In d = 1 cos θ = 1: 2 ln α. In d = 2 (s = sin θ uniform
/// on [0, 1]): ∫₀¹ ln(α² + (1 − α²)s²) ds = ln 1 − 2 + 2(α/b)·atan(b/α), b = √(1−α²).
/// In d = 3 (u = cos²θ uniform): ∫₀¹ ln(1 − cu) du = −1 − ((1 − c)/c) ln(1 − c),
/// c = 1 − α². One collision is one collision per particle at N = 2.
pub fn pair_log_decay(alpha: f64, d: usize) -> f64 {
    let c = 1.0 - alpha * alpha;
    match d {
        1 => 2.0 * libm::log(alpha),
        2 => {
            let b = c.sqrt();
            -2.0 + 2.0 * (alpha / b) * libm::atan(b / alpha)
        }
        _ => -1.0 - ((1.0 - c) / c) * libm::log(1.0 - c),
    }
}

/// A scene of `n` particles with one collision between snapshots (the least a
/// snapshot interval may hold at N = 2).
fn tiny(d: usize, collision: &str, forcing: &str, n: usize, replicas: usize, samples: usize, seed: u64) -> crate::scene::Scene {
    let text = format!(
        "dimension = {d}\nparticles = {n}\nreplicas = {replicas}\nseed = {seed}\n[collision]\n{collision}\n[forcing]\n{forcing}\n[sampling]\nwarmup = 10.0\nsamples = {samples}\ninterval = 1.0\n"
    );
    crate::scene::Scene::parse(&text, "built-in scene", &[]).expect("a valid small scene")
}

/// A small-system case: (name, measured, stderr, exact value, the case).
pub type SmallSystem = (String, f64, f64, f64, Case);

/// N = 2 in free cooling (the pair's exact decay of ln T per collision, d = 1, 2,
/// 3) and N = 2, 3 under white noise (the exact balance dissipation = dD(1 − 1/N)).
pub fn small_systems(lab: &mut Lab, budget: Budget) -> Result<Vec<SmallSystem>, Halt> {
    let (replicas, samples) = match budget {
        Budget::Quick => (8, 2_000),
        Budget::Full => (64, 20_000),
    };
    let mut out = Vec::new();
    let alpha = 0.6;
    let mut scenes: Vec<Scene> = (1..=3)
        .map(|d| {
            // Free cooling is limited to a decay of e^−600 (scene.rs, MAX_COOLING_DEPTH).
            let cooling_samples = samples.min((0.9 * crate::scene::MAX_COOLING_DEPTH * d as f64 / (1.0 - alpha * alpha)) as usize - 10);
            tiny(d, &format!("rule = \"constant\"\nalpha = {alpha}"), "kind = \"none\"", 2, replicas, cooling_samples, 990 + d as u64)
        })
        .collect();
    let noisy = [(2, 1), (2, 3), (3, 1), (3, 3)];
    scenes.extend(noisy.iter().map(|&(n, d)| tiny(d, "rule = \"constant\"\nalpha = 0.5", "kind = \"white-noise\"\nstrength = 1.0", n, replicas, samples, 995 + (n * d) as u64)));
    let mut reports = lab.runs(&scenes)?.into_iter();
    for d in 1..=3 {
        let report = reports.next().expect("one report per scene");
        let e = report.observables["energy_drift_rate"];
        let expected = pair_log_decay(alpha, d);
        let name = format!("N = 2, d = {d}, α = {alpha}, free cooling");
        let case = Case {
            name: name.clone(),
            shows: "the smallest gas: a lone pair decays exactly as the impact-angle law says",
            measured: format!("d ln T per collision = {}", pm(&e)),
            expected: format!("{expected:.6} (exact)"),
            pass: Some(pass(e.mean, e.stderr, expected, 1e-12)),
            steady: steady(&report),
            wall_seconds: report.wall_seconds,
        };
        out.push((name, e.mean, e.stderr, expected, case));
    }
    for (n, d) in noisy {
        {
            let report = reports.next().expect("one report per scene");
            let e = report.observables["dissipation_rate"];
            let expected = d as f64 * (1.0 - 1.0 / n as f64);
            let name = format!("N = {n}, d = {d}, α = 0.5, white noise");
            let case = Case {
                name: name.clone(),
                shows: "a gas of two or three particles under noise: finite numbers and the exact energy balance",
                measured: format!("dissipation = {}, a2 = {}", pm(&e), pm(&report.observables["a2"])),
                expected: format!("dD(1 − 1/N) = {expected:.5} (exact)"),
                pass: Some(pass(e.mean, e.stderr, expected, 0.0)),
                steady: steady(&report),
                wall_seconds: report.wall_seconds,
            };
            out.push((name, e.mean, e.stderr, expected, case));
        }
    }
    Ok(out)
}

/// Memory per particle and time per collision from N = 10⁴ to N = 10⁷ (10⁶ at the
/// quick budget), 2D white noise, one replica, one thread.
pub fn large_systems(budget: Budget) -> Vec<Case> {
    let largest = match budget {
        Budget::Quick => 1_000_000,
        Budget::Full => 10_000_000,
    };
    let mut cases = Vec::new();
    let mut n = 10_000;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool");
    while n <= largest {
        let start = Instant::now();
        let mut s = built_in(2, "rule = \"constant\"\nalpha = 0.8", "kind = \"white-noise\"\nstrength = 1.0", n, 1, 4, 1000, 2.0);
        s.initial_temperature = None;
        let report = pool.install(|| run::run(&s, &|_| {}));
        cases.push(Case {
            name: format!("N = {n:.0e}, d = 2, white noise, 1 thread"),
            shows: "huge systems: memory per particle and time per collision",
            measured: format!(
                "{} bytes per particle, {:.0} ns per collision, a2 = {}",
                report.diagnostics.bytes_per_particle,
                1e9 / report.diagnostics.collisions_per_second,
                pm(&report.observables["a2"])
            ),
            expected: "24 bytes per particle (velocity + clock)".into(),
            pass: Some(report.diagnostics.bytes_per_particle == 24),
            steady: steady(&report),
            wall_seconds: start.elapsed().as_secs_f64(),
        });
        n *= 10;
    }
    cases
}

/// The laws that heat or barely dissipate: the correlated model at R = 10⁻³ and
/// 10³ (far on both sides of R*), random μ uniform on [0, 2.5] (mass far above 1),
/// in 1D free cooling and under 2D white noise.
pub fn extreme_laws(lab: &mut Lab, budget: Budget) -> Result<Vec<Case>, Halt> {
    let (n, r, samples) = size(budget);
    let mut cases = Vec::new();
    let laws = [
        ("correlated R = 10⁻³", "rule = \"correlated\"\nalpha0 = 0.85\nR = 1e-3"),
        ("correlated R = 10³", "rule = \"correlated\"\nalpha0 = 0.85\nR = 1e3"),
        ("random μ uniform on [0, 2.5]", "rule = \"random\"\nmu = { family = \"uniform\", lo = 0.0, hi = 2.5 }"),
    ];
    let forcings = [(1, "kind = \"none\""), (2, "kind = \"white-noise\"\nstrength = 1.0")];
    let scenes: Vec<Scene> = laws
        .iter()
        .flat_map(|(_, rule)| {
            forcings.iter().map(move |(d, forcing)| {
                let mut s = built_in(*d, rule, forcing, n, r, samples / 2, 1100 + *d as u64, 10.0);
                s.sampling.c_max = 20.0;
                s
            })
        })
        .collect();
    let mut runs = lab.try_runs(&scenes)?.into_iter();
    for (label, _) in laws {
        for (d, _) in forcings {
            let (result, wall_seconds) = runs.next().expect("one run per scene");
            let name = format!("{label}, d = {d}, {}", if d == 1 { "free cooling" } else { "white noise" });
            let (measured, steady_state) = match result {
                Ok(report) => {
                    let drift = report.observables.get("energy_drift_rate").map(pm).unwrap_or_else(|| "—".into());
                    (format!("d ln T/dτ = {drift}, a2 = {}, acceptance {:.3}", pm(&report.observables["a2"]), report.diagnostics.acceptance), steady(&report))
                }
                Err(e) => (format!("stopped (exit {}): {}", e.status, e.message), "no".into()),
            };
            cases.push(Case {
                name,
                shows: "energy that grows or decays without bound: a drift with its error, a clean report",
                measured,
                expected: "finite numbers; a drift where there is no steady state".into(),
                pass: None,
                steady: steady_state,
                wall_seconds,
            });
        }
    }
    Ok(cases)
}

/// Forced majorant exceedances: the same 2D white-noise gas run with its majorant
/// cut to `factor` × its value at every maintenance (through a checkpoint), so that
/// candidates exceed it, against the exact run. Returns the counted exceedances per
/// collision, the worst |g|/g_max, and the shift of T and a2 with their errors
/// (replica scatter of both runs).
pub fn forced_exceedances(budget: Budget, factor: f64) -> (f64, f64, (f64, f64), (f64, f64), Case) {
    use crate::collision::Constant;
    use crate::forcing::WhiteNoise;
    let (n, replicas, samples) = match budget {
        Budget::Quick => (500, 8, 200),
        Budget::Full => (2_000, 16, 1_000),
    };
    let start = Instant::now();
    let alpha = 0.6;
    let a2 = theory::a2_heated(alpha, 2);
    let t0 = theory::stationary_temperature(1.0, alpha, 2, 1.0, a2);
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: t0, rescale_band: RESCALE_BAND, initial_spin_variance: 0.0 };
    let chunk = (n / 2) as u64;
    // Mean T and a2 over snapshots one collision per particle apart, per replica,
    // measured by the observables' own recorder.
    let one = |forced: bool, replica: u64| -> (f64, f64, crate::engine::Counters) {
        let mut e = Engine::<_, _, 2>::new(Constant { alpha }, WhiteNoise::translational(1.0), config, replica_stream(77, replica));
        let mut recorder = crate::observe::Recorder::new(2, n, crate::observe::HistogramSpec { bins: 10, c_max: 5.0 });
        for k in 0..(samples + 20) as u64 {
            if forced {
                let mut c = e.checkpoint();
                c.g_max *= factor;
                e = Engine::resume(Constant { alpha }, WhiteNoise::translational(1.0), &c).expect("same model");
            }
            e.run_collisions((k + 1) * chunk).expect("not frozen");
            e.maintain();
            if k >= 20 {
                recorder.record(&e.snapshot());
            }
        }
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        (mean(&recorder.temperature), mean(&recorder.a2), e.counters())
    };
    let (mut t_exact, mut a_exact, mut t_forced, mut a_forced) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut exceed, mut worst, mut collisions) = (0u64, 0.0f64, 0u64);
    for k in 0..replicas as u64 {
        let (t, a, _) = one(false, k);
        t_exact.push(t);
        a_exact.push(a);
        let (t, a, c) = one(true, 1000 + k);
        t_forced.push(t);
        a_forced.push(a);
        exceed += c.majorant_exceedances;
        worst = worst.max(c.worst_exceedance);
        collisions += c.collisions;
    }
    let ((te, tse), (ae, ase)) = (mean_and_stderr(&t_exact), mean_and_stderr(&a_exact));
    let ((tf, tfe), (af, afe)) = (mean_and_stderr(&t_forced), mean_and_stderr(&a_forced));
    let dt = (tf - te, (tse * tse + tfe * tfe).sqrt());
    let da = (af - ae, (ase * ase + afe * afe).sqrt());
    let rate = exceed as f64 / collisions as f64;
    let case = Case {
        name: format!("majorant cut to {factor} × at every maintenance, d = 2, α = {alpha}"),
        shows: "exceedances are counted, and the bias they cause is measured",
        measured: format!(
            "{rate:.2e} exceedances per collision (worst |g|/g_max {worst:.2}); ΔT/T = {:+.2e} ± {:.1e}, Δa2 = {:+.2e} ± {:.1e}",
            dt.0 / te,
            dt.1 / te,
            da.0,
            da.1
        ),
        expected: "no shift beyond the errors where exceedances are this rare; every shipped scene has none".into(),
        pass: None,
        steady: "yes".into(),
        wall_seconds: start.elapsed().as_secs_f64(),
    };
    (rate, worst, (dt.0 / te, dt.1 / te), da, case)
}

/// The correlated sampler as g̃ → 0: draws stay finite, and α·g̃ approaches
/// |N(0, R/2)| (the tail's Gaussian of variance R/(2g̃²)), of mean √(R/π).
pub fn correlated_small_speeds(draws: usize) -> Vec<(f64, f64, f64, f64)> {
    use crate::collision::correlated::{Correlated, Tail, VelocityScale};
    let rule = Correlated { alpha0: 0.85, r: 2.0, peak: 0.0, tail: Tail::Continuous, scale: VelocityScale::Thermal, v0: None };
    let mut rng = replica_stream(31, 0);
    let mut out = Vec::new();
    for g in [1e-3, 1e-6, 1e-12, 1e-100] {
        let xs: Vec<f64> = (0..draws).map(|_| rule.sample(g, &mut rng) * g).collect();
        assert!(xs.iter().all(|x| x.is_finite()));
        let (m, se) = mean_and_stderr(&xs);
        out.push((g, m, se, (rule.r / std::f64::consts::PI).sqrt()));
    }
    out
}

fn table(md: &mut String, cases: &[Case]) {
    let _ = writeln!(md, "| case | shows | measured | expected | check | steady state | wall s |");
    let _ = writeln!(md, "|---|---|---|---|---|---|---|");
    for c in cases {
        let check = match c.pass {
            Some(true) => "pass",
            Some(false) => "**FAIL**",
            None => "—",
        };
        let _ = writeln!(md, "| {} | {} | {} | {} | {check} | {} | {:.1} |", c.name, c.shows, c.measured, c.expected, c.steady, c.wall_seconds);
    }
    let _ = writeln!(md);
}

///
/// The sections are asked for before any is used, so that a sharded job runs all
/// their scenes in one round; the cases that are not scenes (the timings of one
/// process, the engine-level exceedance experiment, the sampler's draws) run here,
/// or in the merge of a sharded job.
pub fn write_report(lab: &mut Lab, budget: Budget, out: &Path) -> Result<(), Halt> {
    let start = lab.seconds();
    let inelastic = totally_inelastic(lab, budget);
    let heating = elastic_heating(lab, budget);
    let relaxation: Vec<_> = [1, 2].into_iter().map(|d| slow_relaxation(lab, budget, d)).collect();
    let small = small_systems(lab, budget);
    let laws = extreme_laws(lab, budget);
    let (inelastic, heating, small, laws) = (inelastic?, heating?, small?, laws?);
    let relaxation = relaxation.into_iter().collect::<Result<Vec<_>, _>>()?;
    let large = lab.local(|| large_systems(budget))?;
    let small_speeds = lab.local(|| correlated_small_speeds(1_000_000))?;
    let exceedances = lab.local(|| vec![forced_exceedances(budget, 0.5).4, forced_exceedances(budget, 0.2).4])?;
    lab.ready_to_write()?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: cannot create: {e}", out.display()))?;
    let mut md = String::new();
    let _ = writeln!(md, "# Extreme cases\n");
    let _ = writeln!(md, "Regenerate with `cargo run --release -- report extreme --budget {} --out {}`. Checks allow {K} standard errors (replica scatter) and no allowance unless stated; \"—\" marks a case with nothing exact to compare with, reported for its numbers. tests/extreme.rs runs the same functions at the quick budget.\n", budget.name(), out.display());
    let _ = writeln!(md, "## Units\n\nEvery scene runs in its own reduced units (`src/units.rs`): D (or D0) and the density become 1, T0 is divided by its unit. A scene and the same scene with D, n or T0 scaled by 10^±300 give the same digest (tests/extreme.rs checks every combination in d = 1, 2, 3, thermostat and free cooling); a physical value that f64 cannot hold is reported as `log_<name>`.\n");
    let mut all = Vec::new();
    let mut section = |md: &mut String, title: &str, intro: &str, cases: Vec<Case>| {
        let _ = writeln!(md, "## {title}\n");
        if !intro.is_empty() {
            let _ = writeln!(md, "{intro}");
        }
        table(md, &cases);
        all.extend(cases);
    };
    section(&mut md, "Totally inelastic and nearly so", "", inelastic);
    section(&mut md, "Elastic collisions under noise", "", vec![heating.4]);
    section(&mut md, "Slow relaxation", "", relaxation.into_iter().flat_map(|x| x.4).collect());
    section(&mut md, "Two and three particles", "", small.into_iter().map(|x| x.4).collect());
    section(&mut md, "Large systems", "", large);
    section(&mut md, "Laws that heat or barely dissipate", "", laws);
    let _ = writeln!(md, "The correlated sampler as g̃ → 0 (α·g̃ → |N(0, R/2)|, mean √(R/π), R = 2; 10⁶ draws each):\n");
    let _ = writeln!(md, "| g̃ | mean α·g̃ | expected |\n|---|---|---|");
    for (g, m, se, e) in small_speeds {
        let _ = writeln!(md, "| {g:e} | {m:.5} ± {se:.1e} | {e:.5} (g̃ → 0) |");
    }
    let _ = writeln!(md);
    section(
        &mut md,
        "Majorant exceedances",
        "Every shipped scene and every case above counts its exceedances in `diagnostics.majorant_exceedances`; with white noise the stale stored velocities make them possible but none occurred in the shipped goldens. Here they are forced by cutting the majorant at every maintenance, and their effect is measured against the exact run (each of T and a2 averaged over snapshots, errors from the replica scatter of both runs). tests/extreme.rs sets the shifts beside the first-order estimate rate × (worst |g|/g_max − 1) of the relative shift (each exceedance under-weights one collision by at most that factor: an estimate, not a bound).\n",
        exceedances,
    );
    let failed: Vec<&str> = all.iter().filter(|c| c.pass == Some(false)).map(|c| c.name.as_str()).collect();
    let _ = writeln!(
        md,
        "## Summary\n\n{} cases, {} checked, {} failed{}. Total wall time {:.0} s.",
        all.len(),
        all.iter().filter(|c| c.pass.is_some()).count(),
        failed.len(),
        if failed.is_empty() { String::new() } else { format!(": {}", failed.join("; ")) },
        lab.seconds() - start
    );
    Ok(crate::output::write_atomic(&out.join("extreme.md"), md.as_bytes()).map_err(|e| format!("{}: {e}", out.display()))?)
}
