//! #13's tail target, end to end: `scenes/tail-2d.toml` (2D white-noise thermostat,
//! α = 0.6) run as `granular run` runs it, on every core, timed. It prints the c_x
//! where P(c_x) falls to 10⁻⁷ P(0), the largest relative error of the bins above that
//! level (both signs, unfolded) and the wall time, against the targets (≤ 10 %,
//! ≤ 10 minutes on 2 cores). Run: `cargo bench --bench tail`.
//!
//! P(0) is the mean density of the two bins at c_x = 0 (width 0.2: below the true
//! P(0) by about 1 %, which moves the level by less than a bin).

use granular::{run, Scene};
use std::path::Path;
use std::time::Instant;

const LEVEL: f64 = 1e-7;
const MAX_RELATIVE_ERROR: f64 = 0.10;
const MAX_SECONDS: f64 = 600.0;

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/tail-2d.toml");
    let scene = Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    let start = Instant::now();
    let report = run::run(&scene, &|_| {});
    let seconds = start.elapsed().as_secs_f64();
    let h = &report.histograms["c_x"];
    let bins = h.density.len();
    let p0 = 0.5 * (h.density[bins / 2 - 1] + h.density[bins / 2]);
    let centre = |b: usize| 0.5 * (h.edges[b] + h.edges[b + 1]);
    let mut worst: (f64, f64) = (0.0, 0.0);
    let mut deepest = f64::INFINITY;
    let mut above = 0;
    for b in 0..bins {
        let ratio = h.density[b] / p0;
        if ratio >= LEVEL {
            above += 1;
            deepest = deepest.min(ratio);
            let relative = h.stderr[b] / h.density[b];
            if relative > worst.0 {
                worst = (relative, centre(b));
            }
        }
    }
    // Where the positive side crosses the level, log-linearly between bin centres.
    let crossing = (bins / 2..bins - 1).find(|&b| h.density[b] / p0 >= LEVEL && h.density[b + 1] / p0 < LEVEL).map(|b| {
        let (l0, l1) = (libm::log(h.density[b] / p0), libm::log(h.density[b + 1] / p0));
        centre(b) + (libm::log(LEVEL) - l0) / (l1 - l0) * (centre(b + 1) - centre(b))
    });
    println!(
        "tail: {} replicas × N = {} on {} threads, {:.2e} collisions, a2 = {:.5} ± {:.5}",
        report.replicas,
        report.particles,
        rayon::current_num_threads(),
        report.collisions as f64,
        report.observables["a2"].mean,
        report.observables["a2"].stderr
    );
    match crossing {
        Some(c) => println!("P(c_x) = 10⁻⁷ P(0) at c_x = {c:.2}"),
        None => println!("P(c_x) does not fall to 10⁻⁷ P(0) inside the histogram"),
    }
    println!(
        "{above} bins above 10⁻⁷ P(0), the deepest at {deepest:.2e} P(0); largest relative error {:.3} (bin at c_x = {:+.1}; target ≤ {MAX_RELATIVE_ERROR}): {}",
        worst.0,
        worst.1,
        if worst.0 <= MAX_RELATIVE_ERROR && crossing.is_some() { "met" } else { "NOT met" }
    );
    println!(
        "wall time {seconds:.0} s (target ≤ {MAX_SECONDS:.0} s on 2 cores): {}",
        if seconds <= MAX_SECONDS { "met" } else { "NOT met" }
    );
}
