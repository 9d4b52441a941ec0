//! Helpers shared by the benches that repeat a measure in rounds (this VM's speed
//! drifts within minutes, so a single timing says little).

use std::path::Path;
use std::process::Command;

/// Median, smallest and largest of a few per-round values (at least one).
pub fn median_and_range(mut values: Vec<f64>) -> (f64, f64, f64) {
    values.sort_by(f64::total_cmp);
    let k = values.len();
    let median = if k % 2 == 1 { values[k / 2] } else { 0.5 * (values[k / 2 - 1] + values[k / 2]) };
    (median, values[0], values[k - 1])
}

/// The reference loop's accepted collisions per second at N = 10⁵, from its own
/// report line (`coll/s: X M`). (Not every bench that shares this module uses it.)
#[allow(dead_code)]
pub fn reference() -> Option<f64> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let binary = manifest.join("target/speed-reference/release/dsmc_speed");
    if !binary.exists() {
        let built = Command::new("cargo")
            .args(["build", "--release", "--manifest-path", "../shared/speed-reference/Cargo.toml", "--target-dir", "target/speed-reference"])
            .current_dir(manifest)
            .status()
            .ok()?;
        if !built.success() {
            return None;
        }
    }
    let out = Command::new(&binary).args(["dsmc", "100000"]).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    println!("reference: {}", text.trim());
    let after = text.split("coll/s:").nth(1)?;
    Some(after.split_whitespace().next()?.parse::<f64>().ok()? * 1e6)
}
