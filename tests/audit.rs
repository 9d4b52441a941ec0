//! The claims audit as a user meets it: the shipped claim files cover every claim
//! of PHYSICS.md §7 and validate at both budgets; `granular audit --json` keeps its
//! contract and does not depend on the thread count; every claim's model exists
//! (none is `not implemented`); bad claim files exit with status 2 and one line naming the
//! file and the key, before anything runs or is written.

use granular::audit::claim::{load_dir, Plan};
use granular::studies::Budget;
use std::path::{Path, PathBuf};

mod common;
use common::granular;

fn scratch(name: &str) -> PathBuf {
    common::scratch("audit", name)
}

const SCENE: &str = r#"
name = "small thermostat"
dimension = 2
particles = 300
replicas = 4
seed = 5
[collision]
rule = "constant"
alpha = 0.8
[forcing]
kind = "white-noise"
strength = 1.0
[sampling]
warmup = 3.0
samples = 600
interval = 0.5
"#;

/// A small claim with a per-run measure over a sweep and a crossing, and one
/// whose model does not exist.
const CLAIM: &str = r#"
id = "small"
claim = 1
statement = "a test claim"
source = "tests/audit.rs"

[[check]]
what = "kurtosis below 1"
scene = "scenes/scene.toml"
sweep = { key = "collision.alpha", values = [0.6, 0.8, 0.9] }
measure = { kind = "observable", name = "kurtosis" }
criterion = { below = 1.0 }
why = "test"
first = ["sampling.samples=600"]

[[check]]
what = "crossing"
scene = "scenes/scene.toml"
sweep = { key = "collision.alpha", values = [0.6, 0.8, 0.9] }
measure = { kind = "crossing", observable = "kurtosis" }
criterion = { inside = [0.0, 1.0], k = 2 }
why = "test"
first = []
"#;

const PLANNED: &str = r#"
id = "multiplicative"
claim = 8
statement = "multiplicative"
source = "tests/audit.rs"

[[check]]
what = "exponent"
measure = { kind = "exponent", range = [1e-5, 0.5] }
criterion = { inside = [1.9, 2.1] }
why = "test"
first = []
[check.scene]
dimension = 2
particles = 100
collision = { rule = "constant", alpha = 0.9 }
forcing = { kind = "multiplicative", strength = 1.0, delta = 0.6 }
sampling = { warmup = 2.0, samples = 20 }
"#;

fn claims_dir(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = scratch(name);
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::fs::write(dir.join("scenes/scene.toml"), SCENE).unwrap();
    for (file, text) in files {
        std::fs::write(dir.join(file), text).unwrap();
    }
    dir
}

/// Every claim of PHYSICS.md §7 (1 to 12) has a file, and every file loads at both
/// budgets (the paths to the scenes resolve, the observables exist).
#[test]
fn shipped_claims_cover_every_claim_and_validate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/claims");
    for budget in [Budget::Quick, Budget::Full] {
        let claims = load_dir(&dir, budget).unwrap_or_else(|e| panic!("{e}"));
        for n in 1..=12 {
            assert!(claims.iter().any(|c| c.spec.claim == n), "no claim file for claim {n}");
        }
        let missing: Vec<&str> = claims
            .iter()
            .filter(|c| c.checks.iter().any(|p| matches!(p.plan, Plan::NotImplemented(_))))
            .map(|c| c.spec.id.as_str())
            .collect();
        println!("{} claims at the {} budget; not implemented: {missing:?}", claims.len(), budget.name());
        // Every model of the paper exists in this build.
        assert!(missing.is_empty(), "{missing:?}");
    }
}

#[test]
fn audit_json_contract_and_thread_independence() {
    let dir = claims_dir("contract", &[("a.toml", CLAIM), ("b.toml", PLANNED)]);
    let out1 = dir.join("out1");
    let out2 = dir.join("out2");
    let run = |out: &Path, threads: &str| {
        let o = granular(&["audit", "--json", "--claims", dir.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", threads]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("stdout is JSON")
    };
    let a = run(&out1, "1");
    let b = run(&out2, "2");
    let claims = a["claims"].as_array().unwrap();
    assert_eq!(claims.len(), 2);
    for c in claims {
        for key in ["id", "verdict", "measured", "stderr", "criterion", "wall_seconds", "readings", "checks", "figures"] {
            assert!(c.get(key).is_some(), "claim without `{key}`: {c}");
        }
        let v = c["verdict"].as_str().unwrap();
        assert!(["supported", "contradicted", "inconclusive", "not implemented", "depends on reading"].contains(&v), "{v}");
        // A claim file without readings has one, "as worded", with the claim's verdict.
        let readings = c["readings"].as_array().unwrap();
        assert_eq!(readings.len(), 1, "{c}");
        for key in ["name", "verdict", "measured", "stderr", "checks"] {
            assert!(readings[0].get(key).is_some(), "reading without `{key}`: {c}");
        }
        assert_eq!(readings[0]["name"], "as worded");
        assert_eq!(readings[0]["verdict"], c["verdict"]);
        for check in c["checks"].as_array().unwrap() {
            assert_eq!(check["readings"][0], "as worded");
            if check.get("missing_model").is_none() {
                assert!(check["model"].as_str().unwrap().starts_with("d = 2"), "{check}");
            }
        }
    }
    assert_eq!(claims[0]["id"], "small");
    assert_eq!(claims[1]["id"], "multiplicative");
    // The crossing has a value and an error; results do not depend on the threads.
    let crossing = &claims[0]["checks"][1]["values"][0];
    assert!(crossing["mean"].as_f64().is_some_and(f64::is_finite) && crossing["stderr"].as_f64().is_some_and(|s| s > 0.0), "{crossing}");
    for k in 0..2 {
        assert_eq!(a["claims"][0]["checks"][k]["values"], b["claims"][0]["checks"][k]["values"]);
        assert_eq!(a["claims"][0]["checks"][k]["runs"][0]["digest"], b["claims"][0]["checks"][k]["runs"][0]["digest"]);
    }
    // The two checks share their three runs.
    assert_eq!(a["claims"][0]["checks"][0]["runs"][2]["run"], a["claims"][0]["checks"][1]["runs"][2]["run"]);
    for f in ["audit.md", "audit.json"] {
        assert!(out1.join(f).is_file(), "{f} not written");
    }
    let md = std::fs::read_to_string(out1.join("audit.md")).unwrap();
    assert!(md.contains("| 8 | [multiplicative]"), "{md}");
    for f in claims[0]["figures"].as_array().unwrap() {
        assert!(out1.join(f.as_str().unwrap()).is_file(), "figure {f} missing");
    }
    // --only selects by id or number.
    let o = granular(&["audit", "--json", "--claims", dir.to_str().unwrap(), "--out", out1.to_str().unwrap(), "--only", "8"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["claims"].as_array().unwrap().len(), 1);
    assert_eq!(v["claims"][0]["id"], "multiplicative");
}

#[test]
fn plot_writes_the_paper_figures() {
    let dir = claims_dir("plot", &[]);
    let out = dir.join("figs");
    let o = granular(&["plot", dir.join("scenes/scene.toml").to_str().unwrap(), "--sweep", "collision.alpha=0.6,0.9", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["pcx-log.svg", "pcx-linear.svg"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(text.contains("collision.alpha = 0.6") && text.contains("Gaussian") && text.contains("stretched"), "{f}");
    }
    let o = granular(&["plot", "--claim", "nope", "--claims", dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

/// Bad claim files: status 2, one line naming the file and the key, no output.
#[test]
fn bad_claim_files_exit_2_with_a_clear_message() {
    let replace = |from: &str, to: &str| {
        assert!(CLAIM.contains(from), "{from}");
        CLAIM.replacen(from, to, 1)
    };
    let cases: Vec<(String, &str, &str)> = vec![
        (replace("claim = 1", "claim = = 1"), "bad.toml: line", "TOML syntax"),
        (replace("claim = 1", "claim = 1\ncolour = 3"), "bad.toml", "colour"),
        (replace("kind = \"observable\"", "kind = \"median\""), "bad.toml: check[0].measure", "median"),
        (replace("criterion = { below = 1.0 }", "criterion = { below = 1.0, above = 0.0 }"), "check[0].criterion", "exactly one"),
        (replace("criterion = { below = 1.0 }", "criterion = { below = 1.0, k = -1 }"), "check[0].criterion.k", "positive"),
        (replace("criterion = { inside = [0.0, 1.0], k = 2 }", "criterion = { inside = [1.0, 0.0] }"), "check[1].criterion.inside", "lo < hi"),
        (replace("name = \"kurtosis\"", "name = \"power_law_exponent\""), "check[0].measure", "not an observable"),
        (replace("scene = \"scenes/scene.toml\"", "scene = \"missing.toml\""), "check[0].scene", "cannot read the scene file"),
        (replace("id = \"small\"", "id = \"Small Claim\""), "bad.toml: id", "lower-case"),
        (replace("first = []", "first = [\"forcing.strength=-1\"]"), "forcing.strength", "bad.toml"),
        (replace("first = []", "first = []\nstages = 11"), "check[1].stages", "1 to 10"),
        (replace("values = [0.6, 0.8, 0.9] }\nmeasure = { kind = \"crossing\"", "values = [0.6, 0.8] }\nmeasure = { kind = \"crossing\""), "check[1].sweep", "at least 3"),
        (replace("values = [0.6, 0.8, 0.9]", "values = [0.6, nan, 0.9]"), "check[0].sweep.values", "finite"),
        (replace("values = [0.6, 0.8, 0.9]", "values = [0.6, 0.6, 0.9]"), "check[0].sweep.values", "distinct"),
        (replace("what = \"kurtosis below 1\"", "what = \"kurtosis below 1\"\nwhy2 = 1"), "check[0]", "why2"),
        (replace("values = [0.6, 0.8, 0.9]", "values = []"), "check[0].sweep.values", "at least one"),
        (
            replace("measure = { kind = \"observable\", name = \"kurtosis\" }", "measure = { kind = \"difference\", of = { kind = \"observable\", name = \"kurtosis\" }, reference = 0.7 }"),
            "check[0].measure.reference",
            "not one of the sweep values",
        ),
        (
            replace("measure = { kind = \"observable\", name = \"kurtosis\" }", "measure = { kind = \"difference\", of = { kind = \"observable\", name = \"kurtosis\" } }"),
            "check[0].measure.reference",
            "baseline",
        ),
        (replace("measure = { kind = \"observable\", name = \"kurtosis\" }", "measure = { kind = \"hill\", threshold = 3.0 }"), "check[0].measure", "random rules"),
        // Readings: an unknown key, an empty list, a duplicate or missing name, a
        // check naming a reading that does not exist, a reading without a check.
        (format!("{CLAIM}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\ncolour = 1\n"), "reading[0]", "colour"),
        (replace("source = \"tests/audit.rs\"", "source = \"tests/audit.rs\"\nreading = []"), "bad.toml: reading", "empty"),
        (format!("{CLAIM}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\n[[reading]]\nname = \"a\"\nwhy = \"v\"\n"), "reading[1].name", "names two readings"),
        (format!("{CLAIM}\n[[reading]]\nname = \" \"\nwhy = \"w\"\n"), "reading[0].name", "needs a name"),
        (format!("{CLAIM}\n[[reading]]\nname = \"a\"\nwhy = \"\"\n"), "reading[0].why", "say what"),
        (
            format!("{}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\n", replace("what = \"crossing\"", "readings = [\"b\"]\nwhat = \"crossing\"")),
            "check[1].readings",
            "no reading `b`",
        ),
        (
            format!("{}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\n", replace("what = \"crossing\"", "readings = []\nwhat = \"crossing\"")),
            "check[1].readings",
            "empty",
        ),
        (replace("what = \"crossing\"", "readings = [\"a\"]\nwhat = \"crossing\""), "check[1].readings", "declares no [[reading]]"),
        (
            format!(
                "{}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\n[[reading]]\nname = \"b\"\nwhy = \"w\"\n",
                replace("what = \"kurtosis below 1\"", "readings = [\"a\"]\nwhat = \"kurtosis below 1\"").replace("what = \"crossing\"", "readings = [\"a\"]\nwhat = \"crossing\"")
            ),
            "reading[1]",
            "no check",
        ),
        (format!("{CLAIM}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\nset = [\"forcing.strength=-1\"]\n"), "bad.toml", "forcing.strength"),
        (format!("{CLAIM}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\nset = [\"collision.alpha=0.5\"]\n"), "check[0].sweep.key", "which this check sweeps"),
        (format!("{CLAIM}\n[[reading]]\nname = \"a\"\nwhy = \"w\"\nset = [\"sampling.samples=10\"]\n"), "check[0].set", "sets too"),
    ];
    for (text, key, message) in &cases {
        let dir = claims_dir("bad", &[("bad.toml", text)]);
        let out = dir.join("out");
        let o = granular(&["audit", "--claims", dir.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{}", err.trim());
        assert_eq!(o.status.code(), Some(2), "{key}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(key) && err.contains(message), "expected `{key}` and `{message}` in: {err}");
        assert!(!err.contains("panicked"));
        assert!(!out.exists(), "output written for a bad claim file");
    }
    // Directory-level errors: duplicate ids, no claim files, unknown --only.
    let dir = claims_dir("dup", &[("a.toml", CLAIM), ("b.toml", CLAIM)]);
    let o = granular(&["audit", "--claims", dir.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("b.toml: id") && err.contains("a.toml"), "{err}");
    let empty = scratch("empty");
    let o = granular(&["audit", "--claims", empty.to_str().unwrap()]);
    assert!(o.status.code() == Some(2) && String::from_utf8_lossy(&o.stderr).contains("no claim files"));
    let o = granular(&["audit", "--claims", "/nonexistent/claims"]);
    assert!(o.status.code() == Some(2) && String::from_utf8_lossy(&o.stderr).contains("cannot read the claims directory"));
    let dir = claims_dir("only", &[("a.toml", CLAIM)]);
    let o = granular(&["audit", "--claims", dir.to_str().unwrap(), "--only", "nope", "--out", dir.join("out").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("--only: nope") && err.contains("small"), "{err}");
    assert!(!dir.join("out").exists());
}

/// Readings: each is judged on its own checks, with its own scene overrides; the
/// claim is `depends on reading` when they disagree and takes their verdict when
/// they agree; runs shared between readings run once.
#[test]
fn readings_are_judged_separately_and_combined() {
    let claim = r#"
id = "read"
claim = 2
statement = "a test claim with two readings"
source = "tests/audit.rs"

[[reading]]
name = "loose"
why = "the kurtosis is below 1"

[[reading]]
name = "strict"
why = "the kurtosis is below -1, which no thermostat has"

[[reading]]
name = "loose, other α"
why = "the kurtosis is below 1 at α = 0.9"
set = ["collision.alpha=0.9"]

[[check]]
readings = ["loose", "loose, other α"]
what = "kurtosis below 1"
scene = "scenes/scene.toml"
measure = { kind = "observable", name = "kurtosis" }
criterion = { below = 1.0 }
why = "test"
first = []

[[check]]
readings = ["strict"]
what = "kurtosis below -1"
scene = "scenes/scene.toml"
measure = { kind = "observable", name = "kurtosis" }
criterion = { below = -1.0 }
why = "test"
first = []
"#;
    let agree = claim.replace("criterion = { below = -1.0 }", "criterion = { below = 2.0 }").replace("id = \"read\"", "id = \"agree\"");
    let dir = claims_dir("readings", &[("r.toml", claim), ("s.toml", &agree)]);
    let o = granular(&["audit", "--json", "--claims", dir.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["claims"][0];
    println!("{}", serde_json::to_string_pretty(&c["readings"]).unwrap());
    let verdicts: Vec<&str> = c["readings"].as_array().unwrap().iter().map(|r| r["verdict"].as_str().unwrap()).collect();
    assert_eq!(verdicts, ["supported", "contradicted", "supported"]);
    assert_eq!(c["verdict"], "depends on reading");
    // The deciding value is the contradicted reading's, and says so.
    assert!(c["deciding"].as_str().unwrap().starts_with("reading \"strict\""), "{c}");
    assert_eq!(c["measured"], c["readings"][1]["measured"]);
    // Check 1 is judged twice (the third reading changes its scene), check 2 once;
    // the strict reading's check shares the loose one's run.
    let checks = c["checks"].as_array().unwrap();
    assert_eq!(checks.len(), 3);
    assert_eq!(c["readings"][0]["checks"], serde_json::json!([1]));
    assert_eq!(c["readings"][1]["checks"], serde_json::json!([3]));
    assert_eq!(c["readings"][2]["checks"], serde_json::json!([2]));
    assert_eq!(checks[1]["reading_set"], serde_json::json!(["collision.alpha=0.9"]));
    assert_ne!(checks[0]["runs"][0]["digest"], checks[1]["runs"][0]["digest"]);
    assert_eq!(checks[0]["runs"][0]["run"], checks[2]["runs"][0]["run"]);
    // Each reading's value is its own checks' value.
    for r in c["readings"].as_array().unwrap() {
        let k = r["checks"][0].as_u64().unwrap() as usize - 1;
        assert_eq!(r["measured"], checks[k]["values"][0]["mean"], "{r}");
    }
    // Readings that agree give their common verdict.
    assert_eq!(v["claims"][1]["verdict"], "supported");
    let md = std::fs::read_to_string(dir.join("out/audit.md")).unwrap();
    assert!(md.contains("**depends on reading** (loose: supported; strict: contradicted; loose, other α: supported)"), "{md}");
    assert!(md.contains("| strict | 3 |"), "{md}");
    assert!(md.contains("- model: d = 2, smooth, constant α, white noise; reading \"strict\""), "{md}");
}

/// A failed control leaves the claim inconclusive (never contradicted); a fit that
/// does not reach its range cannot decide.
#[test]
fn controls_and_caveats_keep_verdicts_honest() {
    let claim = r#"
id = "controlled"
claim = 1
statement = "a test claim"
source = "tests/audit.rs"

[[check]]
control = true
what = "a control that cannot pass"
scene = "scenes/scene.toml"
measure = { kind = "observable", name = "kurtosis" }
criterion = { above = 10.0 }
why = "test"
first = []

[[check]]
what = "kurtosis below 10"
scene = "scenes/scene.toml"
measure = { kind = "observable", name = "kurtosis" }
criterion = { below = 10.0 }
why = "test"
first = []

[[check]]
what = "an exponent over a range no run reaches"
scene = "scenes/scene.toml"
measure = { kind = "exponent", range = [1e-12, 0.5] }
criterion = { inside = [1.0, 3.0] }
why = "test"
first = []
"#;
    let dir = claims_dir("control", &[("c.toml", claim)]);
    let o = granular(&["audit", "--json", "--claims", dir.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["claims"][0];
    assert_eq!(c["checks"][0]["verdict"], "contradicted");
    assert_eq!(c["checks"][1]["verdict"], "supported");
    assert_eq!(c["checks"][2]["verdict"], "inconclusive");
    assert!(c["checks"][2]["values"][0]["caveat"].as_str().unwrap().contains("precise only down to"), "{c}");
    assert_eq!(c["verdict"], "inconclusive", "a failed control must leave the claim open");
    assert!(c["deciding"].as_str().unwrap().starts_with("check 1"), "the failed control is shown: {c}");
}
