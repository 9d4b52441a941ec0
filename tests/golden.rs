//! Golden files (golden/*.snap, insta): every scene in scenes/ at the golden budget
//! of `granular::golden`. Two levels: the exact snapshot (same bits), and a χ² of
//! the counts and scalars against the stored ones (same physics), with its p-value.
//! Regenerate only for an intended change: `INSTA_UPDATE=always cargo test --release
//! --test golden` (CONTRIBUTING.md).

use granular::golden::{compare, golden_scene, Golden};
use granular::{run, Scene};
use std::path::{Path, PathBuf};

fn scenes() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

fn stored(stem: &str) -> Golden {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("golden").join(format!("{stem}.snap"));
    Golden::from_snapshot(&std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("no golden file {}", path.display())))
        .expect("a golden snapshot body")
}

fn golden_run(path: &Path, overrides: &[&str]) -> granular::Report {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = Scene::load(path, &o).unwrap();
    run::run(&golden_scene(&scene), &|_| {})
}

#[test]
fn every_scene_matches_its_golden_file() {
    for path in scenes() {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let report = golden_run(&path, &[]);
        let record = Golden::of(&report);
        insta::with_settings!({ snapshot_path => "../golden", prepend_module_to_snapshot => false }, {
            insta::assert_json_snapshot!(stem.clone(), record);
        });
        let c = compare(&report, &stored(&stem));
        println!("{stem}: exact {}, χ² = {:.1} for {} terms, p = {:.3}", c.exact, c.chi2, c.dof, c.p_value);
        assert!(c.exact && c.p_value > 1e-3);
    }
}

/// At the golden budget the χ² separates a change of physics (α shifted by 0.05)
/// from a change of bits only (another seed): p < 10⁻³ against p > 10⁻³.
#[test]
fn compatibility_check_separates_physics_from_bits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    for (stem, shifted) in [("thermostat-2d", "collision.alpha=0.85"), ("free-cooling-2d", "collision.alpha=0.85"), ("rrc-correlated", "collision.alpha0=0.9")] {
        let path = root.join(format!("{stem}.toml"));
        let golden = stored(stem);
        let other_seed = compare(&golden_run(&path, &["seed=12345"]), &golden);
        let other_physics = compare(&golden_run(&path, &[shifted]), &golden);
        println!(
            "{stem}: another seed: exact {}, p = {:.3} (χ² {:.1}/{}); {shifted}: p = {:.2e} (χ² {:.1}/{}; worst: {})",
            other_seed.exact, other_seed.p_value, other_seed.chi2, other_seed.dof, other_physics.p_value, other_physics.chi2, other_physics.dof, other_physics.worst
        );
        assert!(!other_seed.exact && other_seed.p_value > 1e-3, "{stem}: same physics judged different");
        assert!(other_physics.p_value < 1e-3, "{stem}: changed physics judged compatible");
    }
}
