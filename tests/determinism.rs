//! Determinism contract (DESIGN.md): the same scene and seed give the same digest
//! and observables on any thread count and after a checkpoint/resume; another seed
//! gives another digest.

use granular::collision::Constant;
use granular::engine::{Engine, EngineConfig};
use granular::forcing::WhiteNoise;
use granular::rng::replica_stream;
use granular::{run, Scene};

const SCENE: &str = r#"
dimension = 2
particles = 500
replicas = 3
seed = 42
[collision]
rule = "constant"
alpha = 0.7
[forcing]
kind = "white-noise"
strength = 0.5
[sampling]
warmup = 5.0
samples = 10
interval = 0.5
"#;

fn scene(overrides: &[&str]) -> Scene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scene::parse(SCENE, "determinism", &o).unwrap()
}

fn run_with_threads(s: &Scene, threads: usize) -> granular::Report {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| run::run(s, &|_| {}))
}

#[test]
fn same_seed_same_digest_any_thread_count() {
    let s = scene(&[]);
    let a = run_with_threads(&s, 1);
    let b = run_with_threads(&s, 2);
    let c = run_with_threads(&s, 2);
    println!("digests: {} {} {}", a.digest, b.digest, c.digest);
    assert_eq!(a.digest, b.digest);
    assert_eq!(b.digest, c.digest);
    assert_eq!(a.replica_digests, b.replica_digests);
    // Observables are reduced in replica order: bit-identical too.
    for (k, e) in &a.observables {
        assert_eq!(e.mean.to_bits(), b.observables[k].mean.to_bits(), "{k}");
        assert_eq!(e.stderr.to_bits(), b.observables[k].stderr.to_bits(), "{k}");
    }
    assert_eq!(a.histograms["c_x"].density, b.histograms["c_x"].density);
}

#[test]
fn other_seed_or_replica_count_other_digest() {
    let a = run_with_threads(&scene(&[]), 2);
    let b = run_with_threads(&scene(&["seed=43"]), 2);
    assert_ne!(a.digest, b.digest);
    // Replica r's stream does not depend on how many replicas run beside it.
    let c = run_with_threads(&scene(&["replicas=2"]), 2);
    assert_eq!(a.replica_digests[..2], c.replica_digests[..]);
    assert_ne!(a.digest, c.digest);
    // Different replicas of one run differ.
    assert_ne!(a.replica_digests[0], a.replica_digests[1]);
}

/// A run interrupted by a checkpoint (serialised to JSON and back) continues with
/// exactly the bits of an uninterrupted one.
#[test]
fn checkpoint_resume_is_bit_identical() {
    resume_matches(Constant { alpha: 0.6 }, WhiteNoise::translational(0.8), 0.0, 5);
}

/// A replica checkpointed after 2000 collisions (through JSON) and resumed ends, after
/// 4000, in exactly the state of the uninterrupted one.
fn resume_matches<R: granular::collision::CollisionRule<3> + Copy, F: granular::forcing::Forcing>(rule: R, forcing: F, spin_variance: f64, seed: u64) {
    let config = EngineConfig { particles: 300, density: 1.0, initial_temperature: 1.3, rescale_band: granular::engine::RESCALE_BAND, initial_spin_variance: spin_variance };
    let mut straight = Engine::<_, _, 3>::new(rule, forcing.clone(), config, replica_stream(seed, 1));
    let mut split = straight.clone();
    straight.run_collisions(2000).unwrap();
    straight.maintain();
    straight.run_collisions(4000).unwrap();
    split.run_collisions(2000).unwrap();
    split.maintain();
    let json = serde_json::to_string(&split.checkpoint()).unwrap();
    let restored: granular::engine::Checkpoint = serde_json::from_str(&json).unwrap();
    let mut resumed = Engine::<_, _, 3>::resume(rule, forcing, &restored).unwrap();
    assert_eq!(resumed.digest(), split.digest());
    resumed.run_collisions(4000).unwrap();
    println!("digest after resume {:016x}, uninterrupted {:016x}", resumed.digest(), straight.digest());
    assert_eq!(resumed.checkpoint(), straight.checkpoint());
}

/// The same for Walton spheres with noise on spins and translations (spins, sliding
/// counters) and for multiplicative driving (the counted injection): the resumed
/// run continues bit for bit.
#[test]
fn checkpoint_resume_is_bit_identical_with_spins_and_multiplicative_noise() {
    let walton = granular::collision::Walton { alpha_n: 0.7, beta0: 0.5, friction: 0.5, q: 0.4 };
    resume_matches(walton, WhiteNoise { strength: 0.8, rotational_strength: 0.3 }, 3.0, 6);
    resume_matches(Constant { alpha: 0.9 }, granular::forcing::Multiplicative::new(1.0, 0.6, 0.01), 0.0, 6);
}

/// Chunking of the collision loop is part of the schedule, not of the results: a
/// run in one call equals the same run in many calls without maintenance.
#[test]
fn chunked_loop_equals_single_call() {
    let config = EngineConfig { particles: 200, density: 1.0, initial_temperature: 1.0, rescale_band: granular::engine::RESCALE_BAND, initial_spin_variance: 0.0 };
    let mut one = Engine::<_, _, 2>::new(Constant { alpha: 0.9 }, WhiteNoise::translational(1.0), config, replica_stream(9, 0));
    let mut many = one.clone();
    one.run_collisions(3000).unwrap();
    for target in (100..=3000).step_by(100) {
        many.run_collisions(target).unwrap();
    }
    assert_eq!(one.digest(), many.digest());
}

/// The digest of a small run is a golden value (golden/digest_thermostat_2d_small.snap):
/// any change of the random stream or of the arithmetic, on any platform, changes
/// it. Regenerate only for an intended change (CONTRIBUTING.md).
#[test]
fn digest_matches_golden() {
    let r = run_with_threads(&scene(&[]), 2);
    insta::with_settings!({ snapshot_path => "../golden", prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("digest_thermostat_2d_small", r.digest);
    });
}
