//! The command line as a user meets it: the JSON contract of DESIGN.md, `check`,
//! `theory`, `--out`, and every bad-input case (exit status 2, at most three lines
//! on stderr naming the file and the key, no panic, no output file).

use std::path::{Path, PathBuf};

mod common;
use common::granular;

fn scratch(name: &str) -> PathBuf {
    common::scratch("cli", name)
}

const SMALL: &str = r#"
name = "small"
dimension = 2
particles = 400
replicas = 2
seed = 3
[collision]
rule = "constant"
alpha = 0.8
[forcing]
kind = "white-noise"
strength = 1.0
[sampling]
warmup = 3.0
samples = 8
interval = 0.5
"#;

const RRC: &str = r#"
dimension = 1
particles = 400
[collision]
rule = "random"
mu = { family = "uniform", lo = 0.0, hi = 1.6 }
[forcing]
kind = "none"
"#;

const CORRELATED: &str = r#"
dimension = 1
particles = 400
[collision]
rule = "correlated"
alpha0 = 0.85
R = 3.0
[forcing]
kind = "none"
"#;

const ROUGH: &str = r#"
dimension = 2
particles = 400
[collision]
rule = "rough"
alpha_n = 0.7
alpha_t = 0.0
[forcing]
kind = "white-noise"
strength = 1.0
"#;

const WALTON: &str = r#"
dimension = 3
particles = 400
[collision]
rule = "walton"
alpha_n = 0.7
beta0 = 0.5
friction = 0.5
[forcing]
kind = "white-noise"
strength = 1.0
"#;

const MULTIPLICATIVE: &str = r#"
dimension = 2
particles = 400
[collision]
rule = "constant"
alpha = 0.9
[forcing]
kind = "multiplicative"
strength = 1.0
delta = 0.6
"#;

/// The rough rules' observables and theory in the JSON report, and their memory:
/// 8 bytes per particle more than smooth in 2D (one spin), 24 in 3D.
#[test]
fn rough_rules_report_spins() {
    let dir = scratch("rough");
    for (name, text, extra) in [("rough.toml", ROUGH, 8), ("walton.toml", WALTON, 24)] {
        let scene = write_scene(&dir, name, text);
        let out = granular(&["run", &scene, "--json", "--set", "sampling.samples=20", "--set", "sampling.warmup=5"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for k in ["temperature_translational", "temperature_rotational", "temperature_ratio", "a2", "kurtosis", "a2_rotational", "a11", "injection_rate", "dissipation_rate"] {
            assert!(v["observables"][k]["mean"].is_f64(), "{name}: no {k}");
        }
        assert!(v["observables"].get("temperature").is_none(), "{name}: a rough scene names its two temperatures");
        let d = v["dimension"].as_u64().unwrap() as usize;
        let smooth_bytes = 8 * (d + 1);
        assert_eq!(v["diagnostics"]["bytes_per_particle"].as_u64().unwrap() as usize, smooth_bytes + extra, "{name}");
        if name == "walton.toml" {
            assert!(v["observables"]["sliding_fraction"]["mean"].is_f64());
        } else {
            assert!((v["theory"]["temperature_ratio"].as_f64().unwrap() - 0.25).abs() < 1e-12);
        }
    }
}

/// A table μ read relative to the scene file, and the random rules' JSON.
#[test]
fn random_rules_run_and_report_tails() {
    let dir = scratch("rrc");
    std::fs::write(dir.join("mu.csv"), "alpha,weight\n# a triangle\n0.0,0\n0.8,1\n1.6,0\n").unwrap();
    let scene = write_scene(&dir, "table.toml", &RRC.replace("mu = { family = \"uniform\", lo = 0.0, hi = 1.6 }", "mu = { family = \"table\", file = \"mu.csv\" }"));
    let out = granular(&["run", &scene, "--json", "--set", "sampling.samples=20", "--set", "sampling.warmup=5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["observables"]["energy_drift_rate"]["mean"].is_f64());
    assert!(v["tails"]["velocity_hill"].is_array());
    assert!(v["histograms"]["alpha"]["density"].is_array());
    let c = write_scene(&dir, "correlated.toml", CORRELATED);
    let out = granular(&["run", &c, "--json", "--set", "sampling.samples=20", "--set", "sampling.warmup=5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["tails"]["alpha_speed_joint"]["counts"].is_array());
    assert_eq!(v["theory"]["alpha_tail_exponent"], 3.0);
}

fn write_scene(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn json_contract() {
    let dir = scratch("json");
    let scene = write_scene(&dir, "small.toml", SMALL);
    let out = granular(&["run", &scene, "--json", "--set", "collision.alpha=0.75"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is exactly one JSON document");
    for key in [
        "scene",
        "seed",
        "replicas",
        "particles",
        "dimension",
        "collisions",
        "collisions_per_particle",
        "wall_seconds",
        "digest",
        "observables",
        "theory",
        "histograms",
        "diagnostics",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["scene"]["collision"]["alpha"], 0.75, "overrides are applied to the scene as run");
    let digest = v["digest"].as_str().unwrap();
    assert!(digest.len() == 16 && digest.chars().all(|c| c.is_ascii_hexdigit()));
    for k in ["temperature", "a2", "kurtosis", "injection_rate", "dissipation_rate"] {
        let o = &v["observables"][k];
        assert!(o["mean"].is_f64() && o["stderr"].is_f64(), "{k}: {o}");
    }
    assert_eq!(v["observables"]["injection_rate"]["mean"], 2.0);
    let h = &v["histograms"]["c_x"];
    let bins = h["density"].as_array().unwrap().len();
    assert_eq!(h["edges"].as_array().unwrap().len(), bins + 1);
    assert_eq!(h["stderr"].as_array().unwrap().len(), bins);
    assert!(v["diagnostics"]["majorant_exceedances"].is_u64());
    assert!(v["diagnostics"]["rescalings"].is_u64());
    assert!(v["theory"]["a2"].is_f64() && v["theory"]["temperature"].is_f64());
    // The observables are exactly those `run::observable_names` announces.
    let scene_v = granular::Scene::load(std::path::Path::new(&scene), &["collision.alpha=0.75".to_string()]).unwrap();
    let mut names: Vec<&str> = granular::run::observable_names(&scene_v);
    names.sort();
    let mut keys: Vec<&str> = v["observables"].as_object().unwrap().keys().map(|k| k.as_str()).collect();
    keys.sort();
    assert_eq!(names, keys);
    // Same seed, same digest, through the CLI and with another thread count.
    let again = granular(&["run", &scene, "--json", "--set", "collision.alpha=0.75", "--threads", "1"]);
    let w: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(v["digest"], w["digest"]);
}

#[test]
fn free_cooling_reports_trajectory_in_physical_units() {
    let dir = scratch("cooling");
    let text = SMALL.replace("kind = \"white-noise\"\nstrength = 1.0", "kind = \"none\"");
    let scene = write_scene(&dir, "cool.toml", &text);
    let out = granular(&["run", &scene, "--json", "--set", "sampling.samples=40"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = v["trajectory"]["temperature"].as_array().unwrap();
    let first = t[0].as_f64().unwrap();
    let last = t[t.len() - 1].as_f64().unwrap();
    // 20 collisions per particle at α = 0.8 in 2D cool by about exp(−0.18·20) ≈ 0.03.
    assert!(last < 0.1 * first, "T falls from {first} to {last}");
    assert!(v["diagnostics"]["rescalings"].as_u64().unwrap() > 0);
    assert!(v["observables"].get("temperature").is_none(), "no stationary temperature in free cooling");
    assert!(v["observables"]["reduced_cooling_rate"]["mean"].is_f64());
}

/// Seeds are u64: values beyond TOML's i64 range are accepted on the command line.
#[test]
fn large_seed_is_accepted() {
    let dir = scratch("seed");
    let scene = write_scene(&dir, "small.toml", SMALL);
    let out = granular(&["run", &scene, "--json", "--seed", "18446744073709551615"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seed"].as_u64(), Some(u64::MAX));
}

/// `converge` prints a ladder; in JSON the rungs carry the keys of the contract.
#[test]
fn converge_ladder() {
    let dir = scratch("converge");
    let scene = write_scene(&dir, "small.toml", &SMALL.replace("samples = 8", "samples = 32"));
    let out = granular(&["converge", &scene, "--observable", "temperature", "--rungs", "3", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rungs = v["rungs"].as_array().unwrap();
    assert!(rungs.len() >= 5);
    for r in rungs {
        for k in ["wall_seconds", "particles", "samples", "value", "stderr"] {
            assert!(r.get(k).is_some(), "rung without {k}: {r}");
        }
    }
    let bad = granular(&["converge", &scene, "--observable", "bogus"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("available: a2"));
}

#[test]
fn summary_check_theory_and_out() {
    let dir = scratch("summary");
    let scene = write_scene(&dir, "small.toml", SMALL);
    let out = granular(&["run", &scene]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("a2") && text.contains("digest") && text.contains("±"), "{text}");
    assert!(out.stderr.is_empty(), "no progress bar when stderr is not a terminal");
    // The summary names the model as run, overrides included.
    let out = granular(&["run", &scene, "--set", "collision.alpha=0.75"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("collision: rule = constant, alpha = 0.75; forcing: kind = white-noise"), "{text}");

    let out = granular(&["check", &scene]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("ok:"));

    let out = granular(&["theory", &scene, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["a2"].as_f64().unwrap() - granular::theory::a2_heated(0.8, 2)).abs() < 1e-15);

    let target = dir.join("results");
    let out = granular(&["run", &scene, "--out", target.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(target.join("report.json")).unwrap()).unwrap();
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(written["digest"], printed["digest"]);
    assert!(target.join("summary.txt").exists());
    let leftovers: Vec<_> = std::fs::read_dir(&target)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// Each case: scene text (or none for a missing file), extra arguments, and words
/// the one-line error must contain.
#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let dir = scratch("bad");
    let cases: Vec<(&str, String, Vec<&str>, Vec<&str>)> = vec![
        ("syntax", "dimension = = 2".into(), vec![], vec!["line 1", "TOML"]),
        ("nan", SMALL.replace("alpha = 0.8", "alpha = nan"), vec![], vec!["collision.alpha", "[0, 1]"]),
        ("inf", SMALL.replace("strength = 1.0", "strength = inf"), vec![], vec!["forcing.strength", "> 0"]),
        ("alpha-high", SMALL.replace("alpha = 0.8", "alpha = 1.2"), vec![], vec!["collision.alpha", "[0, 1]"]),
        ("alpha-low", SMALL.into(), vec!["--set", "collision.alpha=-0.1"], vec!["collision.alpha"]),
        ("n-small", SMALL.replace("particles = 400", "particles = 1"), vec![], vec!["particles", "[2,"]),
        ("n-negative", SMALL.replace("particles = 400", "particles = -5"), vec![], vec!["particles"]),
        ("dimension", SMALL.replace("dimension = 2", "dimension = 4"), vec![], vec!["dimension", "1, 2 or 3"]),
        ("strength", SMALL.replace("strength = 1.0", "strength = -1.0"), vec![], vec!["forcing.strength", "> 0"]),
        ("rule", SMALL.replace("rule = \"constant\"", "rule = \"sticky\""), vec![], vec!["collision.rule", "sticky", "constant"]),
        ("forcing", SMALL.replace("kind = \"white-noise\"", "kind = \"shaker\""), vec![], vec!["forcing.kind", "shaker", "white-noise"]),
        ("unknown-key", SMALL.replace("seed = 3", "seed = 3\ncolour = \"red\""), vec![], vec!["colour"]),
        ("unknown-nested", SMALL.replace("alpha = 0.8", "alpha = 0.8\nbeta = 1"), vec![], vec!["collision", "beta"]),
        ("stray-key", SMALL.replace("kind = \"white-noise\"", "kind = \"none\""), vec![], vec!["forcing", "strength"]),
        ("type", SMALL.replace("particles = 400", "particles = \"many\""), vec![], vec!["particles"]),
        ("missing-key", SMALL.replace("alpha = 0.8", ""), vec![], vec!["collision", "alpha"]),
        ("bad-set", SMALL.into(), vec!["--set", "collision.alpha"], vec!["--set", "key=value"]),
        ("samples", SMALL.into(), vec!["--set", "sampling.samples=0"], vec!["sampling.samples"]),
        ("interval", SMALL.into(), vec!["--set", "sampling.interval=0"], vec!["sampling.interval"]),
        ("threads", SMALL.into(), vec!["--threads", "0"], vec!["--threads"]),
        ("interval-tiny", SMALL.into(), vec!["--set", "sampling.interval=0.001"], vec!["sampling.interval", "2/N"]),
        ("memory", SMALL.into(), vec!["--set", "particles=2000000000", "--set", "replicas=64"], vec!["particles", "GiB"]),
        ("cooling-depth", SMALL.replace("kind = \"white-noise\"\nstrength = 1.0", "kind = \"none\""), vec!["--set", "sampling.samples=100000"], vec!["sampling", "e^(−"]),
        ("rods-stick", SMALL.replace("kind = \"white-noise\"\nstrength = 1.0", "kind = \"none\"").replace("dimension = 2", "dimension = 1"), vec!["--set", "collision.alpha=0"], vec!["collision.alpha", "freezes"]),
        ("mu-lo-hi", RRC.replace("lo = 0.0, hi = 1.6", "lo = 1.2, hi = 0.4"), vec![], vec!["collision.mu", "lo < hi"]),
        ("mu-weights", RRC.replace("mu = { family = \"uniform\", lo = 0.0, hi = 1.6 }", "mu = { family = \"discrete\", values = [0.5, 1.5], weights = [1.0, -2.0] }"), vec![], vec!["collision.mu.weights", "≥ 0"]),
        ("mu-table", RRC.replace("mu = { family = \"uniform\", lo = 0.0, hi = 1.6 }", "mu = { family = \"table\", file = \"no-such-mu.csv\" }"), vec![], vec!["collision.mu.file", "no-such-mu.csv"]),
        ("mu-family", RRC.replace("family = \"uniform\"", "family = \"gamma\""), vec![], vec!["collision.mu.family", "gamma", "uniform"]),
        ("rrc-r", CORRELATED.replace("R = 3.0", "R = 0.0"), vec![], vec!["collision.R", "> 0"]),
        ("rrc-alpha0", CORRELATED.replace("alpha0 = 0.85", "alpha0 = 1.2"), vec![], vec!["collision.alpha0", "[0, 1]"]),
        ("rrc-peak", CORRELATED.into(), vec!["--set", "collision.peak=1.0"], vec!["collision.peak", "[0, 1)"]),
        ("rrc-tail", CORRELATED.into(), vec!["--set", "collision.tail=\"fat\""], vec!["collision.tail", "fat"]),
        ("band", SMALL.into(), vec!["--set", "sampling.rescale_band=1.0"], vec!["sampling.rescale_band", "> 1"]),
        ("rough-alpha-n", ROUGH.replace("alpha_n = 0.7", "alpha_n = 1.5"), vec![], vec!["collision.alpha_n", "[0, 1]"]),
        ("rough-alpha-t", ROUGH.replace("alpha_t = 0.0", "alpha_t = -1.5"), vec![], vec!["collision.alpha_t", "[-1, 1]"]),
        ("rough-alpha-t-type", ROUGH.replace("alpha_t = 0.0", "alpha_t = \"rough\""), vec![], vec!["collision", "alpha_t"]),
        ("rough-missing", ROUGH.replace("alpha_t = 0.0", ""), vec![], vec!["collision", "alpha_t"]),
        ("rough-unknown", ROUGH.replace("alpha_t = 0.0", "alpha_t = 0.0\nbeta0 = 0.5"), vec![], vec!["collision", "beta0"]),
        ("rough-q", ROUGH.into(), vec!["--set", "collision.q=0"], vec!["collision.q", "(0, 1]"]),
        ("rough-q-nan", ROUGH.into(), vec!["--set", "collision.q=nan"], vec!["collision.q", "(0, 1]"]),
        ("rough-1d", ROUGH.replace("dimension = 2", "dimension = 1"), vec![], vec!["collision.rule", "dimension must be 2 or 3"]),
        ("rough-t-rot", ROUGH.replace("particles = 400", "particles = 400\ninitial_rotational_temperature = -1.0"), vec![], vec!["initial_rotational_temperature", "≥ 0"]),
        ("smooth-t-rot", SMALL.replace("seed = 3", "seed = 3\ninitial_rotational_temperature = 1.0"), vec![], vec!["initial_rotational_temperature", "rough, walton"]),
        ("walton-beta0", WALTON.replace("beta0 = 0.5", "beta0 = 1.1"), vec![], vec!["collision.beta0", "[-1, 1]"]),
        ("walton-friction", WALTON.replace("friction = 0.5", "friction = -0.1"), vec![], vec!["collision.friction", "≥ 0"]),
        ("walton-friction-inf", WALTON.replace("friction = 0.5", "friction = inf"), vec![], vec!["collision.friction", "finite"]),
        ("walton-missing", WALTON.replace("friction = 0.5", ""), vec![], vec!["collision", "friction"]),
        ("walton-mu", WALTON.replace("friction = 0.5", "mu = 0.5"), vec![], vec!["collision", "mu"]),
        ("walton-1d", WALTON.replace("dimension = 3", "dimension = 1"), vec![], vec!["collision.rule", "dimension must be 2 or 3"]),
        ("noise-on", ROUGH.into(), vec!["--set", "forcing.on=\"spin\""], vec!["forcing.on", "spin", "rotation"]),
        ("noise-rotation-no-strength", ROUGH.into(), vec!["--set", "forcing.on=\"both\""], vec!["forcing.rotational_strength", "missing"]),
        ("noise-rotation-stray-strength", ROUGH.replace("strength = 1.0", "on = \"rotation\"\nstrength = 1.0\nrotational_strength = 1.0"), vec![], vec!["forcing.strength", "not used"]),
        ("noise-translation-no-strength", ROUGH.replace("strength = 1.0", "on = \"both\"\nrotational_strength = 1.0"), vec![], vec!["forcing.strength", "missing"]),
        ("noise-rotational-negative", ROUGH.replace("strength = 1.0", "on = \"both\"\nstrength = 1.0\nrotational_strength = -2.0"), vec![], vec!["forcing.rotational_strength", "> 0"]),
        ("noise-rotational-unused", ROUGH.replace("strength = 1.0", "strength = 1.0\nrotational_strength = 1.0"), vec![], vec!["forcing.rotational_strength", "not used"]),
        ("mult-delta", MULTIPLICATIVE.replace("delta = 0.6", "delta = -0.1"), vec![], vec!["forcing.delta", "≥ 0"]),
        ("mult-delta-nan", MULTIPLICATIVE.replace("delta = 0.6", "delta = nan"), vec![], vec!["forcing.delta", "finite"]),
        ("mult-step-zero", MULTIPLICATIVE.into(), vec!["--set", "forcing.step=0"], vec!["forcing.step", "(0, 1]"]),
        ("mult-step-large", MULTIPLICATIVE.into(), vec!["--set", "forcing.step=1.5"], vec!["forcing.step", "(0, 1]"]),
        ("mult-strength-missing", MULTIPLICATIVE.replace("strength = 1.0", ""), vec![], vec!["forcing", "strength"]),
        ("mult-strength", MULTIPLICATIVE.replace("strength = 1.0", "strength = 0.0"), vec![], vec!["forcing.strength", "> 0"]),
        ("mult-delta-missing", MULTIPLICATIVE.replace("delta = 0.6", ""), vec![], vec!["forcing", "delta"]),
        ("mult-unknown", MULTIPLICATIVE.replace("delta = 0.6", "delta = 0.6\nexponent = 2"), vec![], vec!["forcing", "exponent"]),
        ("mult-type", MULTIPLICATIVE.replace("delta = 0.6", "delta = \"0.6\""), vec![], vec!["forcing.delta"]),
        ("noise-rotation-smooth", SMALL.into(), vec!["--set", "forcing.on=\"both\"", "--set", "forcing.rotational_strength=1.0"], vec!["forcing.on", "spinning"]),
        ("missing-file", String::new(), vec![], vec!["cannot read", "does-not-exist.toml"]),
    ];
    for (name, text, extra, words) in cases {
        let path = if name == "missing-file" {
            dir.join("does-not-exist.toml").display().to_string()
        } else {
            write_scene(&dir, &format!("{name}.toml"), &text)
        };
        let out_dir = dir.join(format!("out-{name}"));
        let mut args = vec!["run", path.as_str(), "--out", out_dir.to_str().unwrap()];
        args.extend(extra.iter());
        let out = granular(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        println!("{name}: {}", stderr.trim_end());
        assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
        assert!(stderr.lines().count() <= 3, "{name}: too long: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        if name != "bad-set" && name != "threads" {
            assert!(stderr.contains(&path), "{name}: the message names the file: {stderr}");
        }
        for w in words {
            assert!(stderr.contains(w), "{name}: expected `{w}` in: {stderr}");
        }
        assert!(out.stdout.is_empty(), "{name}: nothing on stdout");
        assert!(!out_dir.join("report.json").exists(), "{name}: no output file");
        // `check` rejects the same input the same way.
        let mut check = vec!["check", path.as_str()];
        check.extend(extra.iter().filter(|a| **a != "--threads" && **a != "0"));
        if name != "threads" {
            assert_eq!(granular(&check).status.code(), Some(2), "{name}: check");
        }
    }
}

/// Degenerate histograms (one, two or three bins) still give a report: found by
/// tests/hostile_input.rs (a one-bin histogram indexed the bin left of c = 0).
#[test]
fn tiny_histograms_run() {
    for scene in ["scenes/multiplicative-2d.toml", "scenes/rrc-correlated.toml", "scenes/thermostat-1d.toml"] {
        for bins in ["1", "2", "3"] {
            let o = granular(&["run", scene, "--set", &format!("sampling.bins={bins}"), "--set", "replicas=2", "--set", "particles=400", "--set", "sampling.samples=20"]);
            assert!(o.status.success(), "{scene} with {bins} bins: {}", String::from_utf8_lossy(&o.stderr));
        }
    }
}
