//! Sequential stages pay for their repeated looks (`audit::stages`): a check judged
//! after every stage at Bonferroni's k_L decides wrongly no more often than one
//! look at k would, and a stage is exactly a run with that many replicas.

use granular::audit::{self, claim, measure::Criterion, measure::Verdict, stages};
use granular::studies::Budget;
use rand::{Rng, SeedableRng};
use statrs::distribution::{ContinuousCDF, Normal};

fn phi(x: f64) -> f64 {
    Normal::new(0.0, 1.0).unwrap().cdf(x)
}

/// The verdict and stopping stage of a synthetic check: stage s is the mean of
/// n0·2^(s−1) unit Gaussians about `mu` (the same draws extended, as stages extend
/// replicas), with its standard error estimated from them (n − 1 degrees of
/// freedom), judged against `criterion` at `looks` looks (1: no correction),
/// stopping once decided.
fn synthetic(seed: u64, mu: f64, criterion: &Criterion, cap: usize, looks: usize) -> (Verdict, usize) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n0 = 16;
    let (mut n, mut sum, mut sum2) = (0usize, 0.0, 0.0);
    for stage in 1..=cap {
        while n < stages::replicas(n0, stage) {
            // Box–Muller.
            let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
            let x = mu + libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * std::f64::consts::PI * u2);
            sum += x;
            sum2 += x * x;
            n += 1;
        }
        let mean = sum / n as f64;
        let var = (sum2 - n as f64 * mean * mean) / (n as f64 - 1.0);
        let (v, _) = criterion.judge_looks(mean, libm::sqrt(var / n as f64), n as f64 - 1.0, looks);
        if v != Verdict::Inconclusive {
            return (v, stage);
        }
    }
    (Verdict::Inconclusive, cap)
}

/// At the boundary every decision is wrong: with k_L the rate of wrongly
/// supported checks stays at or below Φ(−k) (3 binomial standard errors of room);
/// judging every look at k instead exceeds it, which is why the rule is needed.
/// Away from the boundary the mean stopping stage is printed.
#[test]
fn repeated_looks_keep_the_rate_of_wrong_decisions() {
    let seeds = 20_000u64;
    let cap = stages::FULL_STAGES;
    for k in [2.0, 3.0] {
        let criterion: Criterion = toml::from_str(&format!("below = 0.0\nk = {k}")).unwrap();
        let bound = phi(-k);
        let room = 3.0 * (bound * (1.0 - bound) / seeds as f64).sqrt();
        let rate = |looks: usize| {
            let wrong = (0..seeds).filter(|&s| synthetic(s, 0.0, &criterion, cap, looks).0 == Verdict::Supported).count();
            wrong as f64 / seeds as f64
        };
        let (paid, unpaid) = (rate(cap), rate(1));
        println!("k = {k}, {cap} looks, true value on the boundary, {seeds} seeds: wrongly supported {paid:.5} with k_L = {:.3} at ∞ dof, the t quantile of n − 1 dof (stated rate Φ(−k) = {bound:.5}, room {room:.5}); {unpaid:.5} judging each look at k", stages::per_look_k(k, cap, f64::INFINITY));
        assert!(paid <= bound + room, "k = {k}: rate {paid} above Φ(−k) = {bound} + {room}");
        if k == 2.0 {
            assert!(unpaid > bound + room, "uncorrected looks should exceed the rate: {unpaid}");
        }
        // Where the check stops when the truth is 1, 2, 4 or 8 final standard
        // errors below the boundary (the final stage has 16·2^5 draws); wrongly
        // contradicted no more often than Φ(−k).
        let final_se = 1.0 / ((16usize << (cap - 1)) as f64).sqrt();
        for distance in [1.0, 2.0, 4.0, 8.0] {
            let runs: Vec<(Verdict, usize)> = (0..2000u64).map(|s| synthetic(1_000_000 + s, -distance * final_se, &criterion, cap, cap)).collect();
            let supported = runs.iter().filter(|r| r.0 == Verdict::Supported).count();
            let contradicted = runs.iter().filter(|r| r.0 == Verdict::Contradicted).count();
            let mean_stage = runs.iter().map(|r| r.1 as f64).sum::<f64>() / runs.len() as f64;
            println!("  truth {distance} final σ below: supported {supported}/2000, contradicted {contradicted}, mean stopping stage {mean_stage:.2} of {cap}");
            let room = 3.0 * (bound * (1.0 - bound) / 2000.0).sqrt();
            assert!(contradicted as f64 / 2000.0 <= bound + room, "a true value below the boundary was contradicted {contradicted} times in 2000");
        }
    }
}

/// The scene of the real-run tests: a small 1D thermostat, cheap at every stage.
const SMALL_THERMOSTAT: &str = r#"dimension = 1
particles = 100
replicas = 2
collision = { rule = "constant", alpha = 0.8 }
forcing = { kind = "white-noise", strength = 1.0 }
sampling = { warmup = 10.0, samples = 40, interval = 1.0, bins = 10 }"#;

/// A claims directory with one claim per seed: the dissipation rate of a small 1D
/// thermostat minus its exact value d·D(1 − 1/N) (theory), criterion `below = 0`
/// at k = 2, so the truth sits on the boundary and every decision is wrong.
fn exact_claims(dir: &std::path::Path, seeds: u64) {
    std::fs::create_dir_all(dir).unwrap();
    for s in 0..seeds {
        let text = format!(
            r#"id = "exact-{s}"
claim = 1
source = "tests/stages.rs"
statement = "the dissipation rate is below its exact value"

[[check]]
what = "dissipation rate minus d·D(1 − 1/N)"
measure = {{ kind = "deviation", observable = "dissipation_rate" }}
criterion = {{ below = 0.0, k = 2 }}
why = "the exact value is on the boundary: any decision is wrong"
first = ["seed={seed}"]

[check.scene]
{SMALL_THERMOSTAT}
"#,
            seed = 1 + 1000 * s
        );
        std::fs::write(dir.join(format!("{s:04}.toml")), text).unwrap();
    }
}

/// The same rate through the whole audit (stages of real runs, shared plan,
/// judgement), on a scene whose true value is exact: wrong decisions at most
/// 2Φ(−2) (either side) with 3 binomial standard errors of room.
#[test]
fn an_exact_value_on_the_boundary_is_rarely_decided() {
    let seeds = 1000;
    let dir = std::env::temp_dir().join(format!("granular-stages-{}", std::process::id()));
    exact_claims(&dir, seeds);
    let claims = claim::load_dir(&dir, Budget::Full).unwrap();
    let (result, _) = audit::run(&claims, Budget::Full, "tests", &|_| {});
    std::fs::remove_dir_all(&dir).ok();
    let decided = result.claims.iter().filter(|c| c.verdict != Verdict::Inconclusive).count();
    let mean_stages = result.claims.iter().map(|c| c.stages as f64).sum::<f64>() / seeds as f64;
    let bound = 2.0 * phi(-2.0);
    let room = 3.0 * (bound * (1.0 - bound) / seeds as f64).sqrt();
    let deviations: Vec<f64> = result.claims.iter().filter_map(|c| c.measured).collect();
    let mean_dev = deviations.iter().sum::<f64>() / deviations.len() as f64;
    println!("{seeds} claims, exact value on the boundary: {decided} decided (stated rate ≤ {bound:.4}, room {room:.4}), mean stages {mean_stages:.2} of {}; mean deviation {mean_dev:.2e}", stages::FULL_STAGES);
    assert!((decided as f64) / (seeds as f64) <= bound + room, "{decided} of {seeds} decided");
}

/// Stage s of a scene is the run with that many replicas: same digest, same values.
#[test]
fn a_stage_is_the_run_with_its_replicas() {
    let dir = std::env::temp_dir().join(format!("granular-stage-run-{}", std::process::id()));
    exact_claims(&dir, 1);
    // The criterion cannot be met (the exact value is 0.9): every stage runs.
    let file = dir.join("0000.toml");
    let text = std::fs::read_to_string(&file).unwrap().replace("below = 0.0, k = 2", "inside = [-1e-9, 1e-9], k = 2");
    std::fs::write(&file, text).unwrap();
    let claims = claim::load_dir(&dir, Budget::Quick).unwrap();
    let (result, runs) = audit::run(&claims, Budget::Quick, "tests", &|_| {});
    let check = &result.claims[0].checks[0];
    println!("stages: {:?}", check.stages.iter().map(|s| (s.stage, s.replicas, s.verdict)).collect::<Vec<_>>());
    assert_eq!(check.stages.len(), stages::QUICK_STAGES);
    assert!(check.undecided.as_deref().is_some_and(|u| u.contains("cap")), "{:?}", check.undecided);
    let Some(claim::Plan::Runs(points)) = claims[0].checks.first().map(|c| &c.plan) else { panic!("a run plan") };
    let scene = granular::scene::Scene { replicas: stages::replicas(2, stages::QUICK_STAGES), ..points[0].scene.clone() };
    let direct = granular::run::run(&scene, &|_| {});
    let staged = runs.report(check.runs[0].run).unwrap();
    assert_eq!(staged.digest, direct.digest);
    assert_eq!(staged.replicas, 16);
    let (a, b) = (&staged.observables["dissipation_rate"], &direct.observables["dissipation_rate"]);
    assert_eq!((a.mean.to_bits(), a.stderr.to_bits()), (b.mean.to_bits(), b.stderr.to_bits()));
    std::fs::remove_dir_all(&dir).ok();
}

/// A claim of one or two readings on the small thermostat: check 1 (reading "a") is
/// contradicted within a few stages (the dissipation rate's deviation from its
/// exact value, 0, must exceed 1); check 2 can never be decided (inside ±1e-9) and
/// belongs to `check_2_readings` (reading "b" exists where it is named).
fn moot_claim(dir: &std::path::Path, check_2_readings: &str) {
    std::fs::create_dir_all(dir).unwrap();
    let text = format!(
        r#"id = "moot"
claim = 1
source = "tests/stages.rs"
statement = "two readings"

[[reading]]
name = "a"
why = "checks 1 and 2"

{reading_b}
[[check]]
readings = ["a"]
what = "deviation above 1: contradicted within a few stages"
measure = {{ kind = "deviation", observable = "dissipation_rate" }}
criterion = {{ above = 1.0, k = 2 }}
why = "decided early"
first = ["seed=3"]
[check.scene]
{SMALL_THERMOSTAT}

[[check]]
readings = {check_2_readings}
what = "deviation inside ±1e-9: never decided"
measure = {{ kind = "deviation", observable = "dissipation_rate" }}
criterion = {{ inside = [-1e-9, 1e-9], k = 2 }}
why = "undecidable"
first = ["seed=7"]
[check.scene]
{SMALL_THERMOSTAT}
"#,
        reading_b = if check_2_readings.contains("\"b\"") { "[[reading]]\nname = \"b\"\nwhy = \"check 2 alone\"\n" } else { "" }
    );
    std::fs::write(dir.join("moot.toml"), text).unwrap();
}

/// A check stops once the other checks of its readings decide them, and only then.
#[test]
fn a_check_stops_once_its_readings_are_decided() {
    for (readings, moot) in [(r#"["a"]"#, true), (r#"["a", "b"]"#, false)] {
        let dir = std::env::temp_dir().join(format!("granular-moot-{}-{moot}", std::process::id()));
        moot_claim(&dir, readings);
        let claims = claim::load_dir(&dir, Budget::Quick).unwrap();
        let (result, _) = audit::run(&claims, Budget::Quick, "tests", &|_| {});
        std::fs::remove_dir_all(&dir).ok();
        let claim = &result.claims[0];
        let (first, second) = (&claim.checks[0], &claim.checks[1]);
        println!(
            "check 2 in readings {readings}: check 1 {:?} after {} stage(s), check 2 {:?} after {} stage(s) ({:?}); readings {:?}",
            first.verdict,
            first.stages.len(),
            second.verdict,
            second.stages.len(),
            second.undecided,
            claim.readings.iter().map(|r| (&r.name, r.verdict)).collect::<Vec<_>>()
        );
        assert_eq!(first.verdict, Verdict::Contradicted);
        assert!(first.stages.len() < stages::QUICK_STAGES, "check 1 must be decided before the cap for the test to mean anything");
        assert_eq!(claim.readings[0].verdict, Verdict::Contradicted);
        assert_eq!(second.verdict, Verdict::Inconclusive);
        if moot {
            assert_eq!(second.stages.len(), first.stages.len());
            assert!(second.undecided.as_deref().is_some_and(|u| u.contains("not needed")), "{:?}", second.undecided);
        } else {
            assert_eq!(second.stages.len(), stages::QUICK_STAGES);
            assert!(second.undecided.as_deref().is_some_and(|u| u.contains("cap")), "{:?}", second.undecided);
        }
    }
}
