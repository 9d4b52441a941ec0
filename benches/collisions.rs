//! Accepted collisions per second of the engine, one thread, for d = 1, 2, 3, the
//! constant rule with and without white noise, the rough and Walton rules with
//! white noise in d = 2, 3, N = 10⁴, 10⁵, 10⁶; and the minimal
//! reference loop of PHYSICS.md §8 (strict majorant, uniform σ̂, lazy noise) for the
//! speed ratio. Run: `cargo bench --bench collisions`. Throughput is reported in
//! collisions (elements) per second; bytes per particle are printed once per case.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use granular::collision::{CollisionRule, Constant, Rough, Walton};
use granular::engine::{Engine, EngineConfig};
use granular::forcing::{Forcing, FreeCooling, Multiplicative, WhiteNoise};
use granular::geometry::{Dim, Geometry, ImpactSampler, Rotation};
use granular::rng::{self, replica_stream, Stream};
use std::time::{Duration, Instant};

const SIZES: [usize; 3] = [10_000, 100_000, 1_000_000];

/// Times one collision per particle (N/2 collisions and a maintenance pass) on a copy
/// of an engine prepared four collisions per particle (2N collisions) after a Maxwellian start at
/// `initial_temperature`. Every iteration starts from the same prepared state, so a
/// gas that drifts (free cooling of rods can cluster in velocity over hundreds of
/// collisions per particle) does not change what is measured.
fn bench_engine<R, F, const D: usize>(c: &mut Criterion, name: &str, rule: R, forcing: F, initial_temperature: f64)
where
    R: CollisionRule<D>,
    F: Forcing,
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    let mut group = c.benchmark_group(name);
    // Spins (rough rules) start at the translational temperature, T_rot = q⟨|w|²⟩/d_rot.
    let initial_spin_variance = if R::HAS_SPIN { initial_temperature / rule.inertia() } else { 0.0 };
    group.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    for n in SIZES {
        let config = EngineConfig { particles: n, density: 1.0, initial_temperature, rescale_band: granular::engine::RESCALE_BAND, initial_spin_variance };
        let mut prepared = Engine::<R, F, D>::new(rule.clone(), forcing.clone(), config, replica_stream(1, 0));
        for _ in 0..4 {
            let target = prepared.counters().collisions + n as u64 / 2;
            prepared.run_collisions(target).unwrap();
            prepared.maintain();
        }
        eprintln!("{name}/{n}: {} bytes per particle", prepared.bytes_per_particle());
        let batch = n as u64 / 2;
        let start = prepared.counters().collisions;
        group.throughput(Throughput::Elements(batch));
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter_batched_ref(
                || prepared.clone(),
                |engine| {
                    engine.run_collisions(start + batch).unwrap();
                    engine.maintain();
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

fn engines(c: &mut Criterion) {
    let alpha = 0.5;
    let rule = Constant { alpha };
    let noise = WhiteNoise::translational(1.0);
    // The thermostat starts at its first-Sonine stationary temperature: the
    // benchmark measures the stationary loop.
    let t_st = |d| granular::theory::stationary_temperature(1.0, alpha, d, 1.0, granular::theory::a2_heated(alpha, d));
    bench_engine::<_, _, 1>(c, "constant_free_1d", rule, FreeCooling, 1.0);
    bench_engine::<_, _, 2>(c, "constant_free_2d", rule, FreeCooling, 1.0);
    bench_engine::<_, _, 3>(c, "constant_free_3d", rule, FreeCooling, 1.0);
    bench_engine::<_, _, 1>(c, "constant_white_1d", rule, noise, t_st(1));
    bench_engine::<_, _, 2>(c, "constant_white_2d", rule, noise, t_st(2));
    bench_engine::<_, _, 3>(c, "constant_white_3d", rule, noise, t_st(3));
    // Rough and Walton at the same α_n, started at the smooth T_st (the steady state
    // is reached within the preparation's four collisions per particle to ~10 %).
    let rough = |d| Rough { alpha_n: alpha, alpha_t: 0.0, q: granular::collision::rough::default_inertia(d) };
    bench_engine::<_, _, 2>(c, "rough_white_2d", rough(2), noise, t_st(2));
    bench_engine::<_, _, 3>(c, "rough_white_3d", rough(3), noise, t_st(3));
    let walton = Walton { alpha_n: 0.7, beta0: 0.5, friction: 0.5, q: 0.5 };
    bench_engine::<_, _, 2>(c, "walton_white_2d", walton, noise, t_st(2));
    // The paper's multiplicative case (α = 0.9, δ = 0.6, step 0.02 as the scene's
    // default), against the white noise at the same α.
    let (alpha, delta) = (0.9, 0.6);
    let t = granular::theory::multiplicative_stationary_temperature(1.0, delta, alpha, 2, 1.0).unwrap();
    let substep = 0.02 / granular::theory::collision_frequency(t, 2, 1.0, 0.0);
    bench_engine::<_, _, 2>(c, "multiplicative_2d", Constant { alpha }, Multiplicative::new(1.0, delta, substep), t);
    let t_white = granular::theory::stationary_temperature(1.0, alpha, 2, 1.0, granular::theory::a2_heated(alpha, 2));
    bench_engine::<_, _, 2>(c, "constant_white_2d_alpha_0_9", Constant { alpha }, noise, t_white);
}

/// The minimal loop of PHYSICS.md §8 in 2D: strict majorant 2·max|v| (raised when a
/// noise kick exceeds it), σ̂ uniform on the circle (an angle: cos, sin), acceptance
/// (g·σ̂)⁺/g_max, lazy noise, waiting times −ln u/Λ; 9 draws per candidate.
struct Minimal {
    v: Vec<[f64; 2]>,
    clock: Vec<f64>,
    t: f64,
    vmax: f64,
    rng: Stream,
    collisions: u64,
}

impl Minimal {
    fn new(n: usize) -> Self {
        let mut rng = replica_stream(1, 0);
        let v: Vec<[f64; 2]> = (0..n).map(|_| [rng::normal(&mut rng), rng::normal(&mut rng)]).collect();
        let vmax = v.iter().map(|x| (x[0] * x[0] + x[1] * x[1]).sqrt()).fold(0.0, f64::max);
        Minimal { clock: vec![0.0; n], v, t: 0.0, vmax, rng, collisions: 0 }
    }

    fn run(&mut self, collisions: u64, alpha: f64, d_noise: f64) {
        let n = self.v.len();
        let target = self.collisions + collisions;
        let rate_per_g = 0.5 * n as f64 * 2.0 * std::f64::consts::PI;
        while self.collisions < target {
            let g_max = 2.0 * self.vmax;
            self.t += -libm::log(rng::uniform_open(&mut self.rng)) / (rate_per_g * g_max);
            let i = (rng::uniform(&mut self.rng) * n as f64) as usize;
            let mut j = (rng::uniform(&mut self.rng) * (n - 1) as f64) as usize;
            if j >= i {
                j += 1;
            }
            for p in [i, j] {
                let a = (2.0 * d_noise * (self.t - self.clock[p])).sqrt();
                self.v[p][0] += a * rng::normal(&mut self.rng);
                self.v[p][1] += a * rng::normal(&mut self.rng);
                self.clock[p] = self.t;
                let s = (self.v[p][0] * self.v[p][0] + self.v[p][1] * self.v[p][1]).sqrt();
                self.vmax = self.vmax.max(s);
            }
            let theta = 2.0 * std::f64::consts::PI * rng::uniform(&mut self.rng);
            let s = [libm::cos(theta), libm::sin(theta)];
            let g = [self.v[i][0] - self.v[j][0], self.v[i][1] - self.v[j][1]];
            let gn = g[0] * s[0] + g[1] * s[1];
            if gn <= 0.0 || rng::uniform(&mut self.rng) * g_max >= gn {
                continue;
            }
            let k = 0.5 * (1.0 + alpha) * gn;
            for (c, sc) in s.iter().enumerate() {
                self.v[i][c] -= k * sc;
                self.v[j][c] += k * sc;
            }
            self.collisions += 1;
        }
    }
}

fn minimal_reference(c: &mut Criterion) {
    let mut group = c.benchmark_group("minimal_reference_white_2d");
    group.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    let n = 100_000;
    let mut m = Minimal::new(n);
    m.run(2 * n as u64, 0.5, 1.0);
    let batch = n as u64 / 2;
    group.throughput(Throughput::Elements(batch));
    group.bench_function(BenchmarkId::from_parameter(n), |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                m.run(batch, 0.5, 1.0);
            }
            start.elapsed()
        })
    });
    group.finish();
}

criterion_group!(benches, engines, minimal_reference);
criterion_main!(benches);
