//! From a scene to a report: the one place that picks a monomorphised engine for a
//! scene (`run`), the replica loop, and the merge of replicas in replica order.

use crate::collision::{CollisionRule, Constant};
use crate::engine::{Counters, Engine, EngineConfig};
use crate::error::InputError;
use crate::forcing::{Forcing, FreeCooling, WhiteNoise};
use crate::geometry::{Dim, Geometry, ImpactSampler};
use crate::observe::{self, HistogramSpec, Recorder};
use crate::report::{Diagnostics, Report};
use crate::rng::replica_stream;
use crate::scene::{CollisionSpec, ForcingSpec, Scene};
use crate::theory;
use rayon::prelude::*;
use std::time::Instant;

/// Called with the number of collisions per particle a replica has just completed
/// (from any thread; used only for progress display, never for results).
pub type Progress<'a> = &'a (dyn Fn(f64) + Sync);

/// Runs every replica of a validated scene and merges them. The result does not
/// depend on the number of threads of the current rayon pool. Panics only on a
/// frozen gas (see [`try_run`]), which validation excludes for the shipped models.
pub fn run(scene: &Scene, progress: Progress<'_>) -> Report {
    try_run(scene, progress).unwrap_or_else(|e| panic!("{e}"))
}

/// As [`run`], but a gas that freezes (no pair can collide any more) is an error
/// naming the replica and the collisions per particle it reached.
pub fn try_run(scene: &Scene, progress: Progress<'_>) -> Result<Report, InputError> {
    match scene.dimension {
        1 => run_in_dimension::<1>(scene, progress),
        2 => run_in_dimension::<2>(scene, progress),
        3 => run_in_dimension::<3>(scene, progress),
        d => unreachable!("dimension {d} passed validation"),
    }
}

/// The dispatch on rule × forcing for one dimension.
fn run_in_dimension<const D: usize>(scene: &Scene, progress: Progress<'_>) -> Result<Report, InputError>
where
    Dim<D>: Geometry + ImpactSampler<D>,
{
    match (&scene.collision, &scene.forcing) {
        (CollisionSpec::Constant { alpha }, ForcingSpec::None {}) => {
            run_model::<_, _, D>(scene, Constant { alpha: *alpha }, FreeCooling, progress)
        }
        (CollisionSpec::Constant { alpha }, ForcingSpec::WhiteNoise { strength }) => {
            run_model::<_, _, D>(scene, Constant { alpha: *alpha }, WhiteNoise { strength: *strength }, progress)
        }
    }
}

/// What one replica hands back.
struct ReplicaResult {
    recorder: Recorder,
    counters: Counters,
    digest: u64,
    bytes_per_particle: usize,
}

fn run_model<R, F, const D: usize>(scene: &Scene, rule: R, forcing: F, progress: Progress<'_>) -> Result<Report, InputError>
where
    R: CollisionRule<D>,
    F: Forcing,
    Dim<D>: Geometry + ImpactSampler<D>,
{
    let start = Instant::now();
    let config = EngineConfig {
        particles: scene.particles,
        density: scene.density,
        initial_temperature: initial_temperature(scene),
    };
    let results: Vec<Result<ReplicaResult, InputError>> = (0..scene.replicas)
        .into_par_iter()
        .map(|replica| {
            let rng = replica_stream(scene.seed, replica as u64);
            let engine = Engine::<R, F, D>::new(rule.clone(), forcing.clone(), config, rng);
            run_replica(scene, engine, progress).map_err(|cpp| {
                InputError::new(
                    "run",
                    "",
                    format!("replica {replica} froze after {cpp:.3} collisions per particle: every relative velocity vanished, no pair can collide"),
                )
            })
        })
        .collect();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(summarise(scene, results, start.elapsed().as_secs_f64()))
}

/// Warm-up, then `samples` snapshots `interval` apart. Between snapshots the engine
/// runs in chunks of one collision per particle, with maintenance after each.
/// A frozen gas ends the replica with the collisions per particle it reached.
fn run_replica<R, F, const D: usize>(scene: &Scene, mut engine: Engine<R, F, D>, progress: Progress<'_>) -> Result<ReplicaResult, f64>
where
    R: CollisionRule<D>,
    F: Forcing,
    Dim<D>: Geometry + ImpactSampler<D>,
{
    let n = scene.particles;
    let chunk = (n as u64 / 2).max(1);
    let histogram = HistogramSpec { bins: scene.sampling.bins, c_max: scene.sampling.c_max };
    let mut recorder = Recorder::new(D, n, histogram);
    for k in 0..=scene.sampling.samples {
        let target = scene.snapshot_target(k);
        while engine.counters().collisions < target {
            let before = engine.counters().collisions;
            let frozen = engine.run_collisions(target.min(before + chunk)).is_err();
            if frozen {
                return Err(2.0 * before as f64 / n as f64);
            }
            engine.maintain();
            progress(2.0 * (engine.counters().collisions - before) as f64 / n as f64);
        }
        recorder.record(&engine.snapshot());
    }
    Ok(ReplicaResult {
        counters: engine.counters(),
        digest: engine.digest(),
        bytes_per_particle: engine.bytes_per_particle(),
        recorder,
    })
}

/// The initial temperature: as given, else the first-Sonine stationary temperature
/// of a thermostat (so the warm-up only has to relax the shape), else 1.
pub fn initial_temperature(scene: &Scene) -> f64 {
    if let Some(t) = scene.initial_temperature {
        return t;
    }
    match (&scene.collision, &scene.forcing) {
        (CollisionSpec::Constant { alpha }, ForcingSpec::WhiteNoise { strength }) if *alpha < 1.0 => {
            let a2 = theory::a2_heated(*alpha, scene.dimension);
            theory::stationary_temperature(*strength, *alpha, scene.dimension, scene.density, a2)
        }
        _ => 1.0,
    }
}

/// The observables a run of this scene reports (keys of `Report::observables`).
pub fn observable_names(scene: &Scene) -> Vec<&'static str> {
    let mut names = vec!["a2", "kurtosis"];
    match &scene.forcing {
        ForcingSpec::WhiteNoise { .. } => names.extend(["temperature", "injection_rate", "dissipation_rate"]),
        ForcingSpec::None {} => names.push("reduced_cooling_rate"),
    }
    names
}

/// Analytic predictions of PHYSICS.md §6 that apply to the scene, by observable name.
pub fn predictions(scene: &Scene) -> Vec<(&'static str, f64, &'static str)> {
    let d = scene.dimension;
    let mut out = Vec::new();
    match (&scene.collision, &scene.forcing) {
        (CollisionSpec::Constant { alpha }, ForcingSpec::WhiteNoise { strength }) => {
            let a2 = theory::a2_heated(*alpha, d);
            out.push(("a2", a2, "first Sonine, white-noise steady state (van Noije & Ernst 1998)"));
            out.push(("kurtosis", 3.0 * a2, "3·a2 (isotropic)"));
            if *alpha < 1.0 {
                let t = theory::stationary_temperature(*strength, *alpha, d, scene.density, a2);
                out.push(("temperature", t, "T_st from 2D = ζ(T)T with the Sonine a2"));
                out.push((
                    "tail_coefficient",
                    theory::thermostat_tail_coefficient(*alpha, d, a2),
                    "A of P(c) ~ exp(−A c^(3/2)), far tail",
                ));
            }
            out.push((
                "dissipation_rate",
                d as f64 * strength * (1.0 - 1.0 / scene.particles as f64),
                "= injection d·D(1 − 1/N) in the centre-of-mass frame (exact)",
            ));
        }
        (CollisionSpec::Constant { alpha }, ForcingSpec::None {}) => {
            let a2 = theory::a2_cooling(*alpha, d);
            out.push(("a2", a2, "first Sonine, homogeneous cooling state (van Noije & Ernst 1998)"));
            out.push(("kurtosis", 3.0 * a2, "3·a2 (isotropic)"));
            out.push((
                "reduced_cooling_rate",
                theory::reduced_cooling_rate(*alpha, d, a2),
                "ζ/(n√T) = c_d(1−α²)(1+3a2/16); Haff: T = T0/(1+ζ0 t/2)²",
            ));
            out.push((
                "cooling_per_collision",
                theory::cooling_per_collision(*alpha, d, a2),
                "−d ln T per collision per particle",
            ));
            if *alpha < 1.0 {
                out.push((
                    "tail_coefficient",
                    theory::cooling_tail_coefficient(*alpha, d),
                    "A of P(c) ~ exp(−A c), far tail",
                ));
            }
        }
    }
    out
}

fn summarise(scene: &Scene, results: Vec<ReplicaResult>, wall_seconds: f64) -> Report {
    let (recorders, results): (Vec<Recorder>, Vec<_>) =
        results.into_iter().map(|r| (r.recorder, (r.counters, r.digest, r.bytes_per_particle))).unzip();
    let mut observables = std::collections::BTreeMap::new();
    // The slowest observable sets the least autocorrelation window of all: the
    // temperature in a steady state, the shape (a2) in a cooling state.
    let window = match &scene.forcing {
        ForcingSpec::WhiteNoise { .. } => observe::temperature(&recorders, 0).window,
        ForcingSpec::None {} => observe::a2(&recorders, 0).window,
    };
    observables.insert("a2", observe::a2(&recorders, window));
    observables.insert("kurtosis", observe::kurtosis(&recorders, window));
    let mut trajectory = None;
    match &scene.forcing {
        ForcingSpec::WhiteNoise { strength } => {
            observables.insert("temperature", observe::temperature(&recorders, window));
            observables.insert(
                "injection_rate",
                observe::Estimate::exact(WhiteNoise { strength: *strength }.injection_rate(scene.dimension)),
            );
            observables.insert("dissipation_rate", observe::dissipation_rate(&recorders, window));
        }
        ForcingSpec::None {} => {
            observables.insert("reduced_cooling_rate", observe::reduced_cooling_rate(&recorders, scene.density, window));
            trajectory = Some(observe::trajectory(&recorders));
        }
    }
    let theory = predictions(scene).into_iter().map(|(k, v, _)| (k, v)).collect();
    let mut totals = Counters::default();
    for (c, _, _) in &results {
        totals.candidates += c.candidates;
        totals.collisions += c.collisions;
        totals.majorant_exceedances += c.majorant_exceedances;
        totals.worst_exceedance = totals.worst_exceedance.max(c.worst_exceedance);
        totals.rescalings += c.rescalings;
    }
    let mut digest = crate::engine::checkpoint::Fnv::new();
    for (_, d, _) in &results {
        digest.u64(*d);
    }
    let n = scene.particles as f64;
    let mut warnings = Vec::new();
    for (name, e) in &observables {
        if !e.reliable {
            warnings.push(format!(
                "{name}: the run is short against its correlation time (τ_int = {:.1} snapshot intervals, {} snapshots); its error may be underestimated (raise sampling.samples or sampling.interval)",
                e.tau_int, scene.sampling.samples
            ));
        }
    }
    if let (CollisionSpec::Constant { alpha }, ForcingSpec::WhiteNoise { .. }) = (&scene.collision, &scene.forcing) {
        if *alpha == 1.0 {
            warnings.push("α = 1 with white noise: nothing dissipates, so there is no steady state; T grows as 2Dt and time averages describe no state".into());
        }
    }
    Report {
        scene: scene.clone(),
        seed: scene.seed,
        replicas: scene.replicas,
        particles: scene.particles,
        dimension: scene.dimension,
        collisions: totals.collisions,
        collisions_per_particle: 2.0 * totals.collisions as f64 / (n * scene.replicas as f64),
        wall_seconds,
        digest: format!("{:016x}", digest.0),
        replica_digests: results.iter().map(|(_, d, _)| format!("{d:016x}")).collect(),
        observables,
        theory,
        histograms: [("c_x", observe::c_x_histogram(&recorders, window))].into_iter().collect(),
        trajectory,
        diagnostics: Diagnostics {
            majorant_exceedances: totals.majorant_exceedances,
            worst_exceedance: totals.worst_exceedance,
            rescalings: totals.rescalings,
            candidates: totals.candidates,
            acceptance: totals.collisions as f64 / totals.candidates.max(1) as f64,
            collisions_per_second: totals.collisions as f64 / wall_seconds,
            bytes_per_particle: results[0].2,
            samples_per_replica: scene.sampling.samples,
            warnings,
        },
    }
}
