use granular::collision::Constant;
use granular::engine::{Engine, EngineConfig};
use granular::forcing::{FreeCooling, WhiteNoise};
use granular::rng::replica_stream;
use std::time::Instant;
fn main() {
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(100000);
    let config = EngineConfig { particles: n, density: 1.0, initial_temperature: 1.0 };
    let mut e = Engine::<_, _, 1>::new(Constant { alpha: 0.5 }, FreeCooling, config, replica_stream(1, 0));
    for k in 0..3000 {
        let t0 = Instant::now();
        let target = e.counters().collisions + n as u64 / 2;
        e.run_collisions(target);
        e.maintain();
        let c = e.counters();
        if k % 300 == 0 { println!("chunk {k}: {:.3} ms, candidates {}, rescalings {}", t0.elapsed().as_secs_f64()*1e3, c.candidates, c.rescalings); }
    }
    let _ = WhiteNoise { strength: 1.0 };
}
