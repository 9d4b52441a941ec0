//! Stiff and extreme cases (issue 11): units that cannot overflow, no NaN or
//! infinity in any report, scenes without a steady state reported as such, early
//! stops that keep what was measured. The full-budget versions with their numbers
//! are `granular report extreme` (verification/reports/extreme.md).

mod common;
use common::{check, free_cooling, granular, run, thermostat};
use granular::{Report, Scene};

/// Every number in the JSON is finite (serde writes null for NaN and ±inf, so a
/// null that is not an explained "not measured" would show here) and the summary
/// holds no NaN or inf.
fn assert_clean(report: &Report, label: &str) {
    let summary = report.summary();
    for bad in ["NaN", "inf"] {
        assert!(!summary.contains(bad), "{label}: the summary shows {bad}:\n{summary}");
    }
    let json = serde_json::to_value(report).unwrap();
    for (name, e) in json["observables"].as_object().unwrap() {
        let measured = e["mean"].is_number();
        let explained = report.not_measured.contains_key(name.as_str());
        assert!(measured || explained, "{label}: {name} is null without a reason");
        if measured {
            assert!(e["stderr"].is_number(), "{label}: {name} has a mean but no error");
        }
    }
    for (name, t) in json["theory"].as_object().unwrap() {
        assert!(t.is_number(), "{label}: theory {name} is null");
    }
}

fn with(scene: &Scene, f: impl FnOnce(&mut Scene)) -> Scene {
    let mut s = scene.clone();
    f(&mut s);
    s
}

/// D and n only set units: scaling them by 10^±300 (with T0 at its default) gives
/// the same digest, the same a2, kurtosis and histograms bit for bit, and the
/// temperature scaled by (D/n)^(2/3), exact to rounding; where that temperature is
/// not representable it comes as log_temperature. d = 1, 2, 3.
#[test]
fn thermostat_units_cannot_overflow() {
    for d in 1..=3 {
        let base = thermostat(d, 0.7, 300, 2, 10, 5);
        let reference = run(&base);
        for (strength, density) in [(1e300, 1.0), (1e-300, 1.0), (1.0, 1e300), (1.0, 1e-300), (1e300, 1e300), (1e-300, 1e300), (1e300, 1e-300)] {
            let s = with(&base, |s| {
                s.forcing = granular::scene::ForcingSpec::WhiteNoise { strength: Some(strength), on: Default::default(), rotational_strength: None };
                s.density = density;
            });
            let r = run(&s);
            let label = format!("d = {d}, D = {strength:e}, n = {density:e}");
            assert_clean(&r, &label);
            assert_eq!(r.digest, reference.digest, "{label}");
            for name in ["a2", "kurtosis"] {
                assert_eq!(r.observables[name].mean.to_bits(), reference.observables[name].mean.to_bits(), "{label}: {name}");
            }
            assert_eq!(r.histograms["c_x"].counts, reference.histograms["c_x"].counts, "{label}");
            let ln_scale = (2.0 / 3.0) * (libm::log(strength) - libm::log(density));
            let expected_ln = libm::log(reference.observables["temperature"].mean) + ln_scale;
            let measured_ln = match r.observables["temperature"].mean {
                t if t.is_finite() => libm::log(t),
                _ => r.observables["log_temperature"].mean,
            };
            println!("{label}: ln T = {measured_ln:.12} (expected {expected_ln:.12}), digest {}", r.digest);
            assert!((measured_ln - expected_ln).abs() <= 1e-12 * expected_ln.abs().max(1.0), "{label}");
            assert_eq!(r.observables.contains_key("log_temperature"), ln_scale.abs() > 700.0, "{label}");
        }
        // A given T0 scaled with the units: the same physics to rounding (the reduced
        // T0 is computed, not exact, so the digest may differ).
        let given = with(&base, |s| s.initial_temperature = Some(2.0));
        let scaled = with(&given, |s| {
            s.forcing = granular::scene::ForcingSpec::WhiteNoise { strength: Some(1e300), on: Default::default(), rotational_strength: None };
            s.initial_temperature = Some(2e200);
        });
        let (a, b) = (run(&given), run(&scaled));
        let (x, y) = (a.observables["a2"].mean, b.observables["a2"].mean);
        println!("d = {d}, T0 = 2 vs T0 = 2e200 with D = 1e300: a2 {x:e} vs {y:e}");
        assert!((x - y).abs() <= 1e-9 * x.abs(), "d = {d}: {x} vs {y}");
    }
}

/// Free cooling: T0 and n scaled by 10^±300 give the same digest and reduced rates
/// bit for bit; the trajectory's ln T and ln t shift by the units exactly.
#[test]
fn free_cooling_units_cannot_overflow() {
    for d in 1..=3 {
        let base = free_cooling(d, 0.6, 300, 2, 10, 5, 2.0);
        let reference = run(&base);
        for (t0, density) in [(1e300, 1.0), (1e-300, 1.0), (1.0, 1e300), (1.0, 1e-300), (1e300, 1e-300), (1e-300, 1e-300)] {
            let s = with(&base, |s| {
                s.initial_temperature = Some(t0);
                s.density = density;
            });
            let r = run(&s);
            let label = format!("d = {d}, T0 = {t0:e}, n = {density:e}");
            assert_clean(&r, &label);
            assert_eq!(r.digest, reference.digest, "{label}");
            for name in ["a2", "kurtosis", "reduced_cooling_rate", "energy_drift_rate"] {
                assert_eq!(r.observables[name].mean.to_bits(), reference.observables[name].mean.to_bits(), "{label}: {name}");
            }
            let (tr, tr0) = (r.trajectory.as_ref().unwrap(), reference.trajectory.as_ref().unwrap());
            let ln_v2 = libm::log(t0);
            let ln_time = -libm::log(density) - 0.5 * ln_v2;
            let last = tr.time.len() - 1;
            let (dt, dtemp) = (tr.ln_time[last] - tr0.ln_time[last], tr.ln_temperature[last] - tr0.ln_temperature[last]);
            println!("{label}: Δln t = {dt:.9} (expect {ln_time:.9}), Δln T = {dtemp:.9} (expect {ln_v2:.9})");
            assert!((dt - ln_time).abs() < 1e-9 && (dtemp - ln_v2).abs() < 1e-9, "{label}");
        }
    }
}

/// α = 1 with white noise: no steady state, reported as such (a warning, the drift,
/// the trajectory, no time-averaged temperature), and the temperature grows at
/// exactly 2D(1 − 1/N) per unit time (the centre-of-mass frame removes 1/N of the
/// noise): measured from the trajectory's slope in independent runs, 4σ.
#[test]
fn elastic_gas_with_noise_heats_as_2dt() {
    let s = thermostat(2, 1.0, 500, 8, 40, 9);
    let s = with(&s, |s| s.initial_temperature = Some(1.0));
    let r = run(&s);
    assert_clean(&r, "α = 1");
    let warned = r.diagnostics.warnings.iter().any(|w| w.contains("no steady state") && w.contains("elastic"));
    assert!(warned, "{:?}", r.diagnostics.warnings);
    assert!(r.observables["temperature"].mean.is_nan() && r.not_measured.contains_key("temperature"));
    assert!(r.observables["energy_drift_rate"].mean > 0.0);
    // The slope of T(t) in independent single-replica runs, and the detection in a
    // run of them together (`studies::extreme::elastic_heating`).
    let (m, se, expected, detected, _) = granular::studies::extreme::elastic_heating(&mut here(), granular::studies::Budget::Quick).unwrap();
    assert!(detected, "the elastic gas was not reported as having no steady state");
    check("dT/dt of an elastic gas under white noise", m, se, expected, granular::studies::extreme::K, 0.0);
}

/// Gases that heat without bound through their restitution law (random μ uniform
/// on [0, 5]; the correlated law at R = 100, far above R*) and strongly cooled or
/// stuck ones (α = 0, 10⁻⁶; correlated R = 10⁻³) give clean reports: no NaN, no
/// inf, every null explained.
#[test]
fn extreme_laws_give_clean_reports() {
    let small = |collision: &str, forcing: &str, d: usize| {
        let mut s = granular::studies::built_in(d, collision, forcing, 300, 2, 6, 7, 1.0);
        s.sampling.c_max = 20.0;
        s
    };
    let cases = [
        ("rule = \"random\"\nmu = { family = \"uniform\", lo = 0.0, hi = 5.0 }", "kind = \"none\"", 1),
        ("rule = \"random\"\nmu = { family = \"uniform\", lo = 0.0, hi = 5.0 }", "kind = \"white-noise\"\nstrength = 1.0", 2),
        ("rule = \"correlated\"\nalpha0 = 0.85\nR = 100.0", "kind = \"none\"", 1),
        ("rule = \"correlated\"\nalpha0 = 0.85\nR = 1e-3", "kind = \"none\"", 1),
        ("rule = \"correlated\"\nalpha0 = 0.85\nR = 1000.0", "kind = \"white-noise\"\nstrength = 1.0", 2),
        ("rule = \"constant\"\nalpha = 0.0", "kind = \"white-noise\"\nstrength = 1.0", 3),
        ("rule = \"constant\"\nalpha = 1e-6", "kind = \"none\"", 2),
        ("rule = \"constant\"\nalpha = 0.0", "kind = \"none\"", 3),
    ];
    for (collision, forcing, d) in cases {
        let s = small(collision, forcing, d);
        let label = format!("d = {d}, {collision}, {forcing}").replace('\n', " ");
        match granular::run::try_run(&s, &|_| {}) {
            Ok(r) => {
                assert_clean(&r, &label);
                println!("{label}: ok, a2 = {:.4e}, warnings: {}", r.observables["a2"].mean, r.diagnostics.warnings.len());
            }
            Err(e) => {
                println!("{label}: stopped: {e}");
                assert_eq!(e.status, 3, "{label}: {e}");
            }
        }
    }
}

/// Restitution coefficients up to 1.7·10³⁰⁸ overflow a 1D gas within a few
/// collisions (|v|² = inf, then NaN from inf − inf): every seed stops with status 3
/// and says the gas overflowed, never a panic (the speed tiers of free cooling once
/// indexed their histogram with a NaN's bits) and never "froze" (renormalising by
/// an infinite temperature once zeroed the gas).
#[test]
fn overflowing_restitution_stops_cleanly() {
    for seed in 1..=12 {
        let s = granular::studies::built_in(1, "rule = \"random\"\nmu = { family = \"uniform\", lo = 0.0, hi = 1.7e308 }", "kind = \"none\"", 200, 2, 6, seed, 1.0);
        let e = granular::run::try_run(&s, &|_| {}).expect_err("a gas overflowing f64 cannot be measured");
        println!("seed {seed}: stopped: {e}");
        assert_eq!(e.status, 3, "seed {seed}: {e}");
        assert!(e.to_string().contains("overflowed"), "seed {seed}: {e}");
    }
}

/// A run that cannot go on (multiplicative driving with 2δ ≥ 3 runs away) exits 3
/// with one line, after writing what it had measured to --out.
#[test]
fn runaway_stops_with_status_3_after_writing() {
    let dir = common::scratch("extreme", "runaway");
    let scene = dir.join("runaway.toml");
    std::fs::write(
        &scene,
        "dimension = 2\nparticles = 400\nreplicas = 2\n[collision]\nrule = \"constant\"\nalpha = 0.9\n[forcing]\nkind = \"multiplicative\"\nstrength = 1.0\ndelta = 1.5\n[sampling]\nwarmup = 0.05\nsamples = 400\ninterval = 0.05\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = granular(&["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    println!("status {:?}; stderr: {stderr}", o.status.code());
    assert_eq!(o.status.code(), Some(3));
    assert_eq!(stderr.trim().lines().count(), 1);
    assert!(stderr.contains("no steady state") && stderr.contains("2δ"));
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let warnings = report["diagnostics"]["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| w.as_str().unwrap().contains("stopped early")), "{warnings:?}");
    assert!(warnings.iter().any(|w| w.as_str().unwrap().contains("no steady state")), "{warnings:?}");
    assert!(report["observables"]["energy_drift_rate"]["mean"].as_f64().unwrap() > 0.0);
    assert!(report["observables"]["temperature"]["mean"].is_null());
}

/// The smallest gases: a lone pair (N = 2) in free cooling loses exactly the mean
/// of ln(1 − (1 − α²)cos²θ) per collision over the impact-angle law (closed forms in
/// `studies::extreme::pair_log_decay`, checked here by quadrature too), in
/// d = 1 (no variance: 2 ln α), 2 and 3; N = 2 and 3 under noise keep the exact
/// energy balance dissipation = dD(1 − 1/N).
#[test]
fn two_and_three_particles() {
    use granular::studies::extreme::{pair_log_decay, small_systems};
    // The closed forms against a midpoint quadrature of their integrals.
    let alpha: f64 = 0.6;
    let c = 1.0 - alpha * alpha;
    let m = 200_000;
    let q2: f64 = (0..m).map(|k| libm::log(alpha * alpha + c * ((k as f64 + 0.5) / m as f64).powi(2))).sum::<f64>() / m as f64;
    let q3: f64 = (0..m).map(|k| libm::log(1.0 - c * (k as f64 + 0.5) / m as f64)).sum::<f64>() / m as f64;
    println!("pair decay d = 2: closed {:.9}, quadrature {q2:.9}; d = 3: closed {:.9}, quadrature {q3:.9}", pair_log_decay(alpha, 2), pair_log_decay(alpha, 3));
    assert!((pair_log_decay(alpha, 2) - q2).abs() < 1e-8 && (pair_log_decay(alpha, 3) - q3).abs() < 1e-8);
    for (name, measured, stderr, expected, _) in small_systems(&mut here(), granular::studies::Budget::Quick).unwrap() {
        check(&name, measured, stderr, expected, granular::studies::extreme::K, 1e-12);
    }
}

/// Majorant exceedances forced by cutting the majorant at every maintenance: they
/// are counted, and the shifts of T and a2 they cause stay within K σ plus their
/// first-order estimate (each exceedance under-weights one collision by at most
/// 1 − 1/worst: relative shift ≲ rate × (worst − 1)). Every shipped scene has none.
#[test]
fn forced_majorant_exceedances_are_counted_and_their_bias_is_small() {
    use granular::studies::extreme::{forced_exceedances, K};
    for factor in [0.5, 0.2] {
        let (rate, worst, (dt, dt_se), (da, da_se), _) = forced_exceedances(granular::studies::Budget::Quick, factor);
        println!("cut {factor}: {rate:.2e} exceedances per collision, worst {worst:.2}; ΔT/T = {dt:+.2e} ± {dt_se:.1e}, Δa2 = {da:+.2e} ± {da_se:.1e}");
        assert!(rate > 0.0 && worst > 1.0, "no exceedance was forced");
        let estimate = rate * (worst - 1.0);
        check(&format!("ΔT/T with the majorant cut to {factor}"), dt, dt_se, 0.0, K, estimate);
        check(&format!("Δa2 with the majorant cut to {factor}"), da, da_se, 0.0, K, estimate);
    }
    for scene in ["thermostat-2d", "free-cooling-2d", "rough-3d", "multiplicative-2d"] {
        let path = format!("{}/scenes/{scene}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut s = Scene::load(std::path::Path::new(&path), &[]).unwrap();
        s.sampling.samples = s.sampling.samples.min(20);
        let r = run(&s);
        println!("{scene}: {} exceedances", r.diagnostics.majorant_exceedances);
        assert_eq!(r.diagnostics.majorant_exceedances, 0, "{scene}");
    }
}

/// The correlated sampler as g̃ → 0 (down to 10⁻¹⁰⁰): finite draws, and α·g̃ tends
/// to |N(0, R/2)| of mean √(R/π) (4σ).
#[test]
fn correlated_sampler_at_vanishing_speed() {
    for (g, m, se, expected) in granular::studies::extreme::correlated_small_speeds(200_000) {
        if g <= 1e-6 {
            check(&format!("mean α·g̃ at g̃ = {g:e}"), m, se, expected, 4.0, 0.0);
        }
    }
}

/// α = 0.999 in d = 1 from T0 = 4 T_st: a 20-collision warm-up is far shorter than
/// the relaxation, and the drift warning says so.
#[test]
fn too_short_warmup_is_detected() {
    let (tau, tau_se, expected, warned, _) = granular::studies::extreme::slow_relaxation(&mut here(), granular::studies::Budget::Quick, 1).unwrap();
    println!("relaxation time {tau:.1} ± {tau_se:.1} collisions per particle (ODE {expected:.1})");
    assert!(warned, "the too-short warm-up went unnoticed");
}

/// The studies' runs, here.
fn here() -> granular::studies::lab::Lab<'static> {
    granular::studies::lab::Lab::here(&|_| {})
}
