//! Quick timing of the 2D white-noise loop (development aid; benches/ is the reference).
use granular::collision::Constant;
use granular::engine::{Engine, EngineConfig};
use granular::forcing::WhiteNoise;
use granular::rng::replica_stream;
use std::time::Instant;
fn main() {
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(100000);
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.3 };
    let mut e = Engine::<_, _, 2>::new(Constant { alpha: 0.5 }, WhiteNoise { strength: 1.0 }, config, replica_stream(1, 0));
    for _ in 0..2 { let t = e.counters().collisions + n as u64 / 2; e.run_collisions(t).unwrap(); e.maintain(); }
    let t0 = Instant::now();
    let c0 = e.counters().collisions;
    for _ in 0..6 { let t = e.counters().collisions + n as u64 / 2; e.run_collisions(t).unwrap(); e.maintain(); }
    let c = e.counters().collisions - c0;
    println!("N={n}: {:.3e} collisions/s", c as f64 / t0.elapsed().as_secs_f64());
}
