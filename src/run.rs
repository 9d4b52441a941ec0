//! From a scene to a report: the one place that picks a monomorphised engine for a
//! scene (`run`), the replica loop, and the merge of replicas in replica order.

use crate::collision::correlated::{Tail, VelocityScale};
use crate::collision::kernel::{Hard, Kernel, Maxwell};
use crate::collision::{CollisionRule, Constant, Correlated, RandomRestitution, Rough, Walton};
use crate::engine::{Checkpoint, Counters, Engine, EngineConfig};
use crate::error::InputError;
use crate::forcing::{Forcing, FreeCooling, Multiplicative, WhiteNoise};
use crate::geometry::{Dim, Geometry, ImpactSampler, Rotation};
use crate::observe::{self, HistogramSpec, Recorder};
use crate::report::{Diagnostics, Report};
use crate::rng::replica_stream;
use crate::scene::{CollisionSpec, ForcingSpec, ScaleSpec, Scene, TailSpec};
use std::sync::Arc;
use crate::theory;
use crate::units::Units;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::{Duration, Instant};
use serde::{Deserialize, Serialize};

/// The range of P(c_x)/P(0) over which the stretched exponent is fitted: the five
/// decades of the experiments (Barrat & Trizac §1), above the histogram's noise.
pub const STRETCHED_RANGE: (f64, f64) = (1e-5, 0.5);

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
    let outcome = execute(scene, progress, None)?;
    match outcome.stopped {
        Some(e) => Err(e),
        None => Ok(outcome.report.expect("a run that did not stop has a report")),
    }
}

/// Runs a scene in its reduced units (`units.rs`) under optional outside control, and
/// converts the report back. A run that stops early (a frozen or runaway gas, an
/// interruption) returns what it had measured with the reason.
pub fn execute(scene: &Scene, progress: Progress<'_>, control: Option<&Control<'_>>) -> Result<Outcome, InputError> {
    let units = Units::of(scene);
    let reduced = units.reduce(scene)?;
    let mut outcome = match reduced.dimension {
        1 => run_in_dimension::<1>(&reduced, progress, control),
        2 => run_in_dimension::<2>(&reduced, progress, control),
        3 => run_in_dimension::<3>(&reduced, progress, control),
        d => unreachable!("dimension {d} passed validation"),
    }?;
    if let Some(report) = outcome.report.as_mut() {
        units.restore(report, scene);
    }
    Ok(outcome)
}

/// The dispatch on the rule for one dimension (then on the forcing, below).
fn run_in_dimension<const D: usize>(scene: &Scene, progress: Progress<'_>, control: Option<&Control<'_>>) -> Result<Outcome, InputError>
where
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    let q = scene.collision.inertia(D);
    match &scene.collision {
        CollisionSpec::Constant { alpha, .. } => with_kernel::<_, D>(scene, Constant { alpha: *alpha }, progress, control),
        CollisionSpec::Random { mu, .. } => {
            let mu = Arc::new(mu.build("scene", &scene.base_dir)?);
            with_kernel::<_, D>(scene, RandomRestitution { mu }, progress, control)
        }
        CollisionSpec::Correlated { alpha0, r, peak, tail, scale, v0, .. } => {
            let rule = Correlated {
                alpha0: *alpha0,
                r: *r,
                peak: *peak,
                tail: match tail {
                    TailSpec::Continuous => Tail::Continuous,
                    TailSpec::Plain => Tail::Plain,
                },
                scale: match scale {
                    ScaleSpec::Thermal => VelocityScale::Thermal,
                    ScaleSpec::Rms => VelocityScale::Rms,
                },
                v0: *v0,
            };
            with_forcing::<_, D>(scene, rule, progress, control)
        }
        CollisionSpec::Rough { alpha_n, alpha_t, .. } => {
            with_forcing::<_, D>(scene, Rough { alpha_n: *alpha_n, alpha_t: *alpha_t, q }, progress, control)
        }
        CollisionSpec::Walton { alpha_n, beta0, friction, .. } => {
            with_forcing::<_, D>(scene, Walton { alpha_n: *alpha_n, beta0: *beta0, friction: *friction, q }, progress, control)
        }
    }
}

/// The dispatch on the collision kernel, for the rules that allow the Maxwell kernel
/// (validation admits it only with free cooling or white noise; only those loops are
/// compiled for it).
fn with_kernel<R, const D: usize>(scene: &Scene, rule: R, progress: Progress<'_>, control: Option<&Control<'_>>) -> Result<Outcome, InputError>
where
    R: CollisionRule<D>,
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    let Some(frequency) = scene.collision.maxwell_frequency() else {
        return with_forcing::<_, D>(scene, rule, progress, control);
    };
    let kernel = Maxwell { frequency };
    match &scene.forcing {
        ForcingSpec::None {} => run_model::<_, _, D, _>(scene, rule, kernel, FreeCooling, progress, control),
        ForcingSpec::WhiteNoise { .. } => run_model::<_, _, D, _>(scene, rule, kernel, white_noise(scene), progress, control),
        ForcingSpec::Multiplicative { .. } => unreachable!("validation refuses the Maxwell kernel with multiplicative driving"),
    }
}

/// The dispatch on the forcing, for a given rule and dimension (hard spheres).
fn with_forcing<R, const D: usize>(scene: &Scene, rule: R, progress: Progress<'_>, control: Option<&Control<'_>>) -> Result<Outcome, InputError>
where
    R: CollisionRule<D>,
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    match &scene.forcing {
        ForcingSpec::None {} => run_model::<_, _, D, _>(scene, rule, Hard, FreeCooling, progress, control),
        ForcingSpec::WhiteNoise { .. } => run_model::<_, _, D, _>(scene, rule, Hard, white_noise(scene), progress, control),
        ForcingSpec::Multiplicative { strength, delta, step } => {
            let substep = step / theory::collision_frequency(reference_temperature(scene), D, scene.density, 0.0);
            run_model::<_, _, D, _>(scene, rule, Hard, Multiplicative::new(*strength, *delta, substep), progress, control)
        }
    }
}

/// The scene's white noise (D and D_rot; zero where it does not act).
fn white_noise(scene: &Scene) -> WhiteNoise {
    let (strength, rotational_strength) = scene.forcing.white_noise().expect("a white-noise scene");
    WhiteNoise { strength, rotational_strength }
}

/// The temperature that sets the sub-step of multiplicative driving: the Maxwellian
/// steady state of the constant rule where it exists, else the initial temperature.
pub fn reference_temperature(scene: &Scene) -> f64 {
    multiplicative_steady_temperature(scene).unwrap_or_else(|| initial_temperature(scene))
}

/// The Maxwellian steady state of multiplicative driving with the constant rule.
fn multiplicative_steady_temperature(scene: &Scene) -> Option<f64> {
    match (&scene.collision, &scene.forcing) {
        (CollisionSpec::Constant { alpha, .. }, ForcingSpec::Multiplicative { strength, delta, .. }) => {
            theory::multiplicative_stationary_temperature(*strength, *delta, *alpha, scene.dimension, scene.density)
        }
        _ => None,
    }
}

/// What one replica hands back: its record, and why it stopped early, if it did.
/// All the report needs of it, so it is also what a shard keeps of each unit
/// (`shard.rs`): not the particles.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReplicaResult {
    pub replica: usize,
    pub recorder: Recorder,
    pub counters: Counters,
    pub digest: u64,
    pub bytes_per_particle: usize,
    pub stop: Option<Stop>,
}

/// The state of one replica between two chunks of collisions: enough to continue it
/// with identical bits (its engine, what it has recorded, where it is).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ReplicaState {
    pub replica: usize,
    pub engine: Checkpoint,
    pub recorder: Recorder,
    /// The next snapshot to take (`samples + 1` once the replica is done).
    pub next_snapshot: usize,
}

/// Outside control of a run (the CLI's checkpoints): each replica hands its state to
/// `save` at a chunk boundary at most every `every`, and once more before it stops
/// when `stop` is set (to the exit status the run should end with: 130 for SIGINT,
/// 143 for SIGTERM; 0 means go on); `resume` holds states to continue from
/// (replicas without one start afresh). Neither changes any result.
pub struct Control<'a> {
    pub every: Duration,
    pub stop: &'a AtomicU8,
    pub save: &'a (dyn Fn(ReplicaState) + Sync),
    pub resume: Vec<ReplicaState>,
    /// Run only these replicas (a shard's share, `shard.rs`): the outcome has their
    /// results and no report.
    pub replicas: Option<Vec<usize>>,
}

impl<'a> Control<'a> {
    /// No periodic saves and no stop: `save` gets the final states, `resume` the
    /// states to continue from, `replicas` the share to run.
    pub fn quiet(stop: &'a AtomicU8, save: &'a (dyn Fn(ReplicaState) + Sync), resume: Vec<ReplicaState>, replicas: Option<Vec<usize>>) -> Self {
        Control { every: Duration::from_secs(u64::MAX / 4), stop, save, resume, replicas }
    }
}

/// Runs `replicas` of the scene to their end (or their early stop) and returns
/// their results, in the order given. One shard's share of a sharded job: merged
/// in replica order by [`report_from_results`], they give what one process gives,
/// bit for bit.
pub fn run_replicas(scene: &Scene, replicas: &[usize], progress: Progress<'_>) -> Result<Vec<ReplicaResult>, InputError> {
    let stop = AtomicU8::new(0);
    let control = Control::quiet(&stop, &|_| {}, Vec::new(), Some(replicas.to_vec()));
    Ok(execute(scene, progress, Some(&control))?.results)
}

/// The outcome of a run from the results of all its replicas (as [`run_replicas`]
/// returns them, from any number of shards): the report and the stop of the run in
/// one process, bit for bit, but for `wall_seconds`, given here, and the speed
/// derived from it.
pub fn report_from_results(scene: &Scene, mut results: Vec<ReplicaResult>, wall_seconds: f64) -> Result<Outcome, InputError> {
    results.sort_by_key(|r| r.replica);
    if results.len() != scene.replicas || results.iter().enumerate().any(|(k, r)| r.replica != k) {
        return Err(InputError::new("merge", "", format!("the replicas of {:?} are not 0 … {} once each", scene.name, scene.replicas - 1)));
    }
    let units = Units::of(scene);
    let reduced = units.reduce(scene)?;
    let mut outcome = conclude(&reduced, results, wall_seconds);
    if let Some(report) = outcome.report.as_mut() {
        units.restore(report, scene);
    }
    Ok(outcome)
}

/// A run that ended: its report (absent if it stopped before two averaged
/// snapshots) and, if it stopped early, why (exit status 3, or 130/143 when
/// interrupted).
pub struct Outcome {
    pub report: Option<Report>,
    pub stopped: Option<InputError>,
    /// A shard's share (`Control::replicas`): its replicas' results, no report.
    pub results: Vec<ReplicaResult>,
}

fn run_model<R, F, const D: usize, K>(scene: &Scene, rule: R, kernel: K, forcing: F, progress: Progress<'_>, control: Option<&Control<'_>>) -> Result<Outcome, InputError>
where
    R: CollisionRule<D>,
    F: Forcing,
    K: Kernel<D>,
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    let start = Instant::now();
    let config = EngineConfig {
        particles: scene.particles,
        density: scene.density,
        initial_temperature: initial_temperature(scene),
        rescale_band: scene.sampling.rescale_band,
        initial_spin_variance: if R::HAS_SPIN {
            scene.initial_rotational_temperature.unwrap_or_else(|| initial_temperature(scene)) / rule.inertia()
        } else {
            0.0
        },
    };
    let wanted: Vec<usize> = control.and_then(|c| c.replicas.clone()).unwrap_or_else(|| (0..scene.replicas).collect());
    let results: Vec<Result<ReplicaResult, InputError>> = wanted
        .par_iter()
        .copied()
        .map(|replica| {
            let resumed = control.and_then(|c| c.resume.iter().find(|s| s.replica == replica));
            let (engine, recorder, next) = match resumed {
                Some(state) => {
                    let engine = Engine::<R, F, D, K>::resume_with_kernel(rule.clone(), kernel, forcing.clone(), &state.engine).ok_or_else(|| {
                        InputError::new("checkpoint", format!("replica {replica}"), "its state does not fit this scene's rule, forcing and dimension")
                    })?;
                    (engine, state.recorder.clone(), state.next_snapshot)
                }
                None => {
                    let engine = Engine::<R, F, D, K>::with_kernel(rule.clone(), kernel, forcing.clone(), config, replica_stream(scene.seed, replica as u64));
                    let recorder = new_recorder(scene, &engine);
                    (engine, recorder, 0)
                }
            };
            Ok(run_replica(scene, replica, engine, recorder, next, progress, control))
        })
        .collect();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    if control.is_some_and(|c| c.replicas.is_some()) {
        // A shard's share: the merge makes the report.
        return Ok(Outcome { report: None, stopped: None, results });
    }
    Ok(conclude(scene, results, start.elapsed().as_secs_f64()))
}

/// The report of all replicas (in replica order) and, if some stopped early, the
/// lowest one's stop with what was measured before it.
fn conclude(scene: &Scene, results: Vec<ReplicaResult>, wall_seconds: f64) -> Outcome {
    let stopped = results.iter().find_map(|r| r.stop.as_ref().map(|s| stop_error(scene, r.replica, s)));
    if stopped.is_none() {
        return Outcome { report: Some(summarise(scene, results, wall_seconds)), stopped: None, results: Vec::new() };
    }
    let report = stopped_report(scene, results, wall_seconds);
    Outcome { stopped: stopped.map(|e| stop_suffix(e, report.is_none())), report, results: Vec::new() }
}

/// What was measured before a stop: every replica cut to the snapshots all of them
/// reached (the estimators need equal lengths), if any was averaged.
fn stopped_report(scene: &Scene, mut results: Vec<ReplicaResult>, wall_seconds: f64) -> Option<Report> {
    let shortest = results.iter().map(|r| r.recorder.time.len()).min().unwrap_or(0);
    (shortest >= 3).then(|| {
        for r in results.iter_mut() {
            r.recorder.truncate(shortest);
        }
        let mut report = summarise(scene, results, wall_seconds);
        report.diagnostics.warnings.push(format!("the run stopped early: these results use the first {} snapshots of every replica", shortest - 1));
        report
    })
}

/// The stop's message, saying so when nothing could be measured.
fn stop_suffix(mut e: InputError, nothing: bool) -> InputError {
    if nothing && e.status == 3 {
        e.message.push_str("; nothing was measured (the run stopped before two averaged snapshots)");
    }
    e
}

/// The empty record of a replica of this scene.
fn new_recorder<R, F, const D: usize, K>(scene: &Scene, engine: &Engine<R, F, D, K>) -> Recorder
where
    R: CollisionRule<D>,
    F: Forcing,
    K: Kernel<D>,
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    let histogram = HistogramSpec { bins: scene.sampling.bins, c_max: scene.sampling.c_max };
    let mut recorder = Recorder::new(D, scene.particles, histogram);
    if R::LOGS_RESTITUTION || heavy_tails(scene) {
        recorder = recorder.with_tails();
    }
    if let ForcingSpec::Multiplicative { delta, .. } = scene.forcing {
        recorder = recorder.with_power_moment(2.0 * delta);
    }
    if R::HAS_SPIN {
        recorder = recorder.with_spins(<Dim<D> as Rotation<D>>::SPIN_DIMENSION, engine.rule().inertia());
    }
    recorder
}

/// The one-line message (and exit status) of a replica's early stop.
fn stop_error(scene: &Scene, replica: usize, stop: &Stop) -> InputError {
    match *stop {
        Stop::Frozen(cpp) => InputError::stopped(
            "run",
            format!("replica {replica} froze after {cpp:.3} collisions per particle: every relative velocity vanished, no pair can collide"),
        ),
        Stop::Runaway { cpp, factor } => InputError::stopped(
            "run",
            format!(
                "no steady state: in replica {replica} the temperature changed by a factor {factor:.1e} from its reference within {cpp:.1} collisions per particle{}",
                match scene.forcing {
                    ForcingSpec::Multiplicative { delta, .. } if 2.0 * delta >= 3.0 => format!(" (2δ = {} ≥ 3: the injection D0|v|^(2δ) outgrows the collisional loss ∝ |v|³ at high speed)", 2.0 * delta),
                    _ => String::new(),
                }
            ),
        ),
        Stop::Overflow(cpp) => InputError::stopped(
            "run",
            format!("replica {replica}: a velocity overflowed f64 within one collision per particle after {cpp:.1} collisions per particle: the fastest particles gain energy without bound faster than renormalisation can follow (a restitution law with mass far above 1); the run cannot continue faithfully"),
        ),
        Stop::Interrupted(status) => InputError {
            status,
            ..InputError::new("run", "", format!("interrupted by {}; the checkpoint holds every replica's state", if status == 130 { "SIGINT" } else { "SIGTERM" }))
        },
    }
}

/// Why a replica stopped before its budget (kept in a shard's part, so that the
/// merge reports the stop exactly as one process does).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Stop {
    /// No pair can collide (collisions per particle reached).
    Frozen(f64),
    /// The temperature left [10⁻⁶, 10⁶] × the reference temperature: no steady state.
    Runaway { cpp: f64, factor: f64 },
    /// A stored velocity became infinite or NaN within one chunk (collisions per
    /// particle reached before that chunk).
    Overflow(f64),
    /// `Control::stop` was set (the exit status: 130 for SIGINT, 143 for SIGTERM).
    Interrupted(u8),
}

/// How far a driven gas's temperature may leave its reference before the run is
/// declared to have no steady state (multiplicative driving).
pub const RUNAWAY_FACTOR: f64 = 1e6;

/// Warm-up, then `samples` snapshots `interval` apart, from snapshot `next` on (0 for
/// a fresh replica). Between snapshots the engine runs in chunks of one collision
/// per particle, with maintenance after each; the chunk boundaries depend only on the
/// collision count, so a replica saved at one and resumed gets the same bits.
fn run_replica<R, F, const D: usize, K>(
    scene: &Scene,
    replica: usize,
    mut engine: Engine<R, F, D, K>,
    mut recorder: Recorder,
    next: usize,
    progress: Progress<'_>,
    control: Option<&Control<'_>>,
) -> ReplicaResult
where
    R: CollisionRule<D>,
    F: Forcing,
    K: Kernel<D>,
    Dim<D>: Geometry + ImpactSampler<D> + Rotation<D>,
{
    let n = scene.particles;
    let chunk = (n as u64 / 2).max(1);
    let watch = matches!(scene.forcing, ForcingSpec::Multiplicative { .. }).then(|| reference_temperature(scene));
    let mut last_save = Instant::now();
    let cpp = |e: &Engine<R, F, D, K>| 2.0 * e.counters().collisions as f64 / n as f64;
    let mut stop = None;
    let mut k = next;
    'snapshots: while k <= scene.sampling.samples {
        let target = scene.snapshot_target(k);
        while engine.counters().collisions < target {
            if let Some(c) = control {
                let status = c.stop.load(Ordering::Relaxed);
                let interrupted = status != 0;
                if interrupted || last_save.elapsed() >= c.every {
                    (c.save)(ReplicaState { replica, engine: engine.checkpoint(), recorder: recorder.clone(), next_snapshot: k });
                    last_save = Instant::now();
                }
                if interrupted {
                    stop = Some(Stop::Interrupted(status));
                    break 'snapshots;
                }
            }
            let before = engine.counters().collisions;
            if engine.run_collisions(target.min(before + chunk)).is_err() {
                stop = Some(Stop::Frozen(2.0 * before as f64 / n as f64));
                break 'snapshots;
            }
            engine.maintain();
            if !engine.is_finite() {
                stop = Some(Stop::Overflow(2.0 * before as f64 / n as f64));
                break 'snapshots;
            }
            if let Some(reference) = watch {
                let factor = engine.temperature() / reference;
                if !(1.0 / RUNAWAY_FACTOR..=RUNAWAY_FACTOR).contains(&factor) {
                    stop = Some(Stop::Runaway { cpp: cpp(&engine), factor });
                    break 'snapshots;
                }
            }
            progress(2.0 * (engine.counters().collisions - before) as f64 / n as f64);
        }
        recorder.record(&engine.snapshot());
        k += 1;
    }
    if let (Some(c), None) = (control, &stop) {
        (c.save)(ReplicaState { replica, engine: engine.checkpoint(), recorder: recorder.clone(), next_snapshot: k });
    }
    ReplicaResult {
        replica,
        counters: engine.counters(),
        digest: engine.digest(),
        bytes_per_particle: engine.bytes_per_particle(),
        recorder,
        stop,
    }
}

/// The initial temperature: as given, else the first-Sonine stationary temperature
/// of a thermostat (so the warm-up only has to relax the shape), else 1.
pub fn initial_temperature(scene: &Scene) -> f64 {
    if let Some(t) = scene.initial_temperature {
        return t;
    }
    match (&scene.collision, scene.forcing.white_noise()) {
        (CollisionSpec::Constant { alpha, .. }, Some((strength, _))) if *alpha < 1.0 => match scene.collision.maxwell_frequency() {
            Some(frequency) => theory::maxwell::Model::new(scene.dimension, *alpha).stationary_temperature(strength, frequency),
            None => {
                let a2 = theory::a2_heated(*alpha, scene.dimension);
                theory::stationary_temperature(strength, *alpha, scene.dimension, scene.density, a2)
            }
        },
        (CollisionSpec::Rough { alpha_n, alpha_t, .. }, Some((strength, 0.0))) => {
            let m = theory::RoughMaxwellian::new(scene.dimension, *alpha_n, *alpha_t, scene.collision.inertia(scene.dimension));
            m.stationary_temperature(strength, scene.density).unwrap_or(1.0)
        }
        _ => multiplicative_steady_temperature(scene).unwrap_or(1.0),
    }
}

/// How far ln T may move over the sampled window of a driven run before it counts as
/// drifting, when the drift is also beyond `DRIFT_SIGMAS` standard errors: 2 %. A
/// steady state's T wanders by less over a window long against its correlation
/// time; a window shorter than that (a near-elastic gas) cannot tell a wander from a
/// relaxation and is rightly warned about.
pub const DRIFT_TOLERANCE: f64 = 0.02;

/// Standard errors beyond which a drift of ln T is significant.
pub const DRIFT_SIGMAS: f64 = 5.0;

/// A driven run whose temperature drifts over its sampled window.
struct Drift {
    /// d ln T per collision per particle.
    rate: observe::Estimate,
    warning: String,
}

/// Whether a driven run has no steady state over its sampled window: ln T moves by
/// more than `DRIFT_TOLERANCE` and by more than `DRIFT_SIGMAS` standard errors. The
/// warning names the likely cause. Free cooling drifts by definition (`None`).
fn no_steady_state(scene: &Scene, recorders: &[observe::Recorder], window: usize, ran_away: bool) -> Option<Drift> {
    if matches!(scene.forcing, ForcingSpec::None {}) && !fixed_scale_steady_state(scene) {
        return None;
    }
    let rate = observe::energy_drift_rate(recorders, window);
    let cpp = &recorders[0].collisions_per_particle;
    let span = cpp[cpp.len() - 1] - cpp[0];
    let change = rate.mean * span;
    let drifting = change.abs() > DRIFT_TOLERANCE && rate.mean.abs() > DRIFT_SIGMAS * rate.stderr;
    if !(ran_away || drifting) {
        return None;
    }
    let cause = if ran_away {
        "the run stopped because the temperature ran away (see the exit message)".to_string()
    } else if scene.collision.elastic() {
        "the collisions are elastic: nothing dissipates the injected energy (white noise: T grows as T0 + 2Dt)".to_string()
    } else if change > 0.0 && random_rule(scene) {
        "the restitution law heats on average (random α with enough mass above 1, or correlated R far above R*): collisions inject energy faster than the forcing's scale matters".to_string()
    } else {
        format!(
            "the sampled window starts before the temperature has relaxed: raise sampling.warmup (now {} collisions per particle; the energy relaxes in about 1/(1−α²) collisions per particle), or the model has no steady state",
            scene.sampling.warmup
        )
    };
    let warning = format!(
        "no steady state over the sampled window: ln T drifts by {:+.4e} ± {:.1e} per collision per particle (T changed by a factor {:.3e} over {span:.1} collisions per particle); {cause}; time averages of T and of the rates are withheld, energy_drift_rate and the trajectory are given, and a2, kurtosis and the histograms describe the drifting state's shape",
        rate.mean,
        rate.stderr,
        libm::exp(change)
    );
    Some(Drift { rate, warning })
}

/// Whether an unforced scene has a genuine steady state: the correlated rule with a
/// fixed physical v0 heats slow pairs (α > 1) and cools fast ones, so T settles
/// where the two balance (PHYSICS.md §4).
pub fn fixed_scale_steady_state(scene: &Scene) -> bool {
    matches!(scene.forcing, ForcingSpec::None {}) && matches!(scene.collision, CollisionSpec::Correlated { v0: Some(_), .. })
}

/// Whether the velocity distribution has a power-law tail, so that the report has
/// tail statistics: random restitution, and the inelastic Maxwell model's cooling
/// state (`theory::maxwell`).
pub fn heavy_tails(scene: &Scene) -> bool {
    random_rule(scene) || scene.collision.maxwell_frequency().is_some() && matches!(scene.forcing, ForcingSpec::None {})
}

/// Whether the scene's rule draws random restitution coefficients (heavy tails).
pub fn random_rule(scene: &Scene) -> bool {
    matches!(scene.collision, CollisionSpec::Random { .. } | CollisionSpec::Correlated { .. })
}

/// The observables a run of this scene reports (keys of `Report::observables`):
/// the one list `summarise` fills.
pub fn observable_names(scene: &Scene) -> Vec<&'static str> {
    let mut names = vec!["a2", "a3", "kurtosis"];
    let spin = scene.collision.has_spin();
    if spin {
        names.extend(["temperature_translational", "temperature_rotational", "temperature_ratio", "a2_rotational", "a11"]);
    }
    if matches!(scene.collision, CollisionSpec::Walton { .. }) {
        names.push("sliding_fraction");
    }
    match &scene.forcing {
        ForcingSpec::WhiteNoise { .. } if spin => names.extend(["injection_rate", "dissipation_rate"]),
        ForcingSpec::WhiteNoise { .. } => names.extend(["temperature", "injection_rate", "dissipation_rate"]),
        ForcingSpec::Multiplicative { .. } => {
            if !spin {
                names.push("temperature");
            }
            names.extend(["injection_rate", "injection_moment", "dissipation_rate", "stretched_exponent"]);
        }
        ForcingSpec::None {} => {
            if fixed_scale_steady_state(scene) {
                names.push("temperature");
            }
            names.push("energy_drift_rate");
            if scene.collision.maxwell_frequency().is_some() {
                // The inelastic Maxwell model's cooling state has a power-law tail.
                names.push("power_law_exponent");
            } else if matches!(scene.collision, CollisionSpec::Constant { .. }) {
                names.push("reduced_cooling_rate");
            }
        }
    }
    match scene.collision {
        CollisionSpec::Random { .. } => names.extend(["power_law_exponent", "stretched_exponent"]),
        CollisionSpec::Correlated { .. } => names.extend(["alpha_tail_exponent", "stretched_exponent"]),
        CollisionSpec::Constant { .. } | CollisionSpec::Rough { .. } | CollisionSpec::Walton { .. } => {}
    }
    names
}

/// The analytic predictions of a scene (PHYSICS.md §6): the valid ones as (name,
/// value, source), and those its model has but not at this point (a singular
/// formula, no steady state) as (name, reason). A value is never both, and never
/// given where it is not valid.
#[derive(Clone, Debug, Default)]
pub struct Predictions {
    pub valid: Vec<(&'static str, f64, &'static str)>,
    pub absent: Vec<(&'static str, String)>,
}

impl Predictions {
    fn push(&mut self, name: &'static str, value: f64, source: &'static str) {
        self.valid.push((name, value, source));
    }

    fn absent(&mut self, names: &[&'static str], why: &str) {
        self.absent.extend(names.iter().map(|n| (*n, why.to_string())));
    }
}

/// The valid predictions of [`theory`].
pub fn predictions(scene: &Scene) -> Vec<(&'static str, f64, &'static str)> {
    theory(scene).valid
}

/// Analytic predictions of PHYSICS.md §6 that apply to the scene, by observable name,
/// in the scene's units; a value that is not representable is given as its natural
/// logarithm under `log_<name>`.
pub fn theory(scene: &Scene) -> Predictions {
    let units = Units::of(scene);
    let Ok(reduced) = units.reduce(scene) else { return Predictions::default() };
    let p = reduced_predictions(&reduced);
    let valid = p
        .valid
        .into_iter()
        .map(|(k, v, note)| match crate::units::dimension(k) {
            None => (k, v, note),
            Some((a, b)) => {
                let ln_u = units.ln_unit(a, b);
                match crate::units::physical(v, ln_u) {
                    Some(x) => (k, x, note),
                    None => (crate::units::log_name(k), libm::log(v) + ln_u, note),
                }
            }
        })
        .collect();
    Predictions { valid, absent: p.absent }
}

/// Largest R (on the thermal scale v0² = 2T) at which the correlated rule's
/// α^(−3) tail is a prediction for the measured Hill exponent: the asymptote needs
/// thresholds α ≫ √R, and the estimator's thresholds stop at α = 50. Measured with
/// scenes/rrc-correlated.toml at 200 snapshots: 2.989 ± 0.033 at R = 3,
/// 2.965 ± 0.022 at R = 10, 2.365 ± 0.006 at R = 30, 2.095 ± 0.004 at R = 100.
const ALPHA_TAIL_LARGEST_R: f64 = 10.0;

/// Why a driven elastic gas has no steady state.
const ELASTIC_NO_STEADY_STATE: &str = "elastic (α = 1): nothing dissipates the injected energy, T grows without bound and there is no steady state";

/// Why spins that collisions never touch have no steady state under noise on them.
const SPINS_DECOUPLED_UNDER_NOISE: &str = "no tangential impulse (rough α_t = −1, Walton β0 = −1 or no friction): nothing dissipates the noise on the spins, T_rot grows without bound and there is no steady state";

/// The predictions of a scene in its own units (no conversion).
fn reduced_predictions(scene: &Scene) -> Predictions {
    let d = scene.dimension;
    let mut out = Predictions::default();
    let maxwell = scene.collision.maxwell_frequency();
    match (&scene.collision, &scene.forcing) {
        // The inelastic Maxwell model: its exact results replace the hard-sphere ones.
        (CollisionSpec::Constant { alpha, .. }, _) if maxwell.is_some() => {
            let strength = scene.forcing.white_noise().map(|(d, _)| d);
            out.valid.extend(theory::maxwell::predictions(d, *alpha, strength, maxwell.unwrap_or(1.0), scene.particles));
        }
        (_, _) if maxwell.is_some() => {}
        (CollisionSpec::Constant { alpha, .. }, ForcingSpec::WhiteNoise { strength: Some(strength), .. }) => {
            let a2 = theory::a2_heated(*alpha, d);
            match theory::sonine::second(*alpha, d, theory::sonine::State::Heated) {
                Ok((second, factor)) => {
                    out.push("a2", a2, "first Sonine, white-noise steady state (van Noije & Ernst 1998)");
                    out.push("kurtosis", 3.0 * a2, "3·a2 (isotropic)");
                    out.push("a2_second_sonine", second.a2, "second Sonine, quadratic version (theory::sonine)");
                    out.push("a3_second_sonine", second.a3, "second Sonine, quadratic version (theory::sonine)");
                    if *alpha < 1.0 {
                        let t = theory::stationary_temperature(*strength, *alpha, d, scene.density, a2);
                        out.push("temperature", t, "T_st from 2D = ζ(T)T with the Sonine a2");
                        let maxwell = theory::stationary_temperature(*strength, *alpha, d, scene.density, 0.0);
                        out.push("temperature_second_sonine", maxwell * libm::pow(factor, -2.0 / 3.0), "T_st with μ2(a2, a3) of the second Sonine approximation");
                        out.push("tail_coefficient", theory::thermostat_tail_coefficient(*alpha, d, a2), "A of P(c) ~ exp(−A c^(3/2)), far tail");
                    }
                }
                Err(why) => out.absent(&["a2", "kurtosis", "a2_second_sonine", "a3_second_sonine"], why),
            }
            if *alpha == 1.0 {
                out.absent(&["temperature", "temperature_second_sonine", "tail_coefficient"], ELASTIC_NO_STEADY_STATE);
            }
        }
        (CollisionSpec::Constant { alpha, .. }, ForcingSpec::None {}) if theory::sonine::cooling_outside_regime(*alpha, d).is_some() => {
            let why = theory::sonine::cooling_outside_regime(*alpha, d).expect("guarded");
            out.absent(&["a2", "kurtosis", "a2_second_sonine", "a3_second_sonine", "reduced_cooling_rate", "reduced_cooling_rate_second_sonine", "energy_drift_rate"], &why);
            out.push("tail_coefficient", theory::cooling_tail_coefficient(*alpha, d), "A of P(c) ~ exp(−A c), far tail");
        }
        (CollisionSpec::Constant { alpha, .. }, ForcingSpec::None {}) => {
            let a2 = theory::a2_cooling(*alpha, d);
            let second = theory::sonine::second(*alpha, d, theory::sonine::State::Cooling);
            if second.is_ok() {
                out.push("a2", a2, "first Sonine, homogeneous cooling state (van Noije & Ernst 1998)");
                out.push("kurtosis", 3.0 * a2, "3·a2 (isotropic)");
            }
            // Exact at α = 1 whatever the distribution: nothing dissipates.
            out.push("reduced_cooling_rate", theory::reduced_cooling_rate(*alpha, d, a2), "ζ/(n√T) = c_d(1−α²)(1+3a2/16); Haff: T = T0/(1+ζ0 t/2)²");
            match second {
                Ok((second, factor)) => {
                    out.push("a2_second_sonine", second.a2, "second Sonine, quadratic version (theory::sonine)");
                    out.push("a3_second_sonine", second.a3, "second Sonine, quadratic version (theory::sonine)");
                    if *alpha < 1.0 {
                        out.push("reduced_cooling_rate_second_sonine", theory::reduced_cooling_rate(*alpha, d, 0.0) * factor, "ζ/(n√T) with μ2(a2, a3) of the second Sonine approximation");
                    }
                }
                Err(why) => out.absent(&["a2", "kurtosis", "a2_second_sonine", "a3_second_sonine"], why),
            }
            out.push("energy_drift_rate", -theory::cooling_per_collision(*alpha, d, a2), "d ln T per collision per particle = −ζ/ν (first Sonine)");
            if *alpha < 1.0 {
                out.push("tail_coefficient", theory::cooling_tail_coefficient(*alpha, d), "A of P(c) ~ exp(−A c), far tail");
            } else {
                let why = "elastic (α = 1): no collision cools the gas, there is no homogeneous cooling state and no exponential tail (A ∝ 1/(1 − α²) diverges)";
                out.absent(&["reduced_cooling_rate_second_sonine", "tail_coefficient"], why);
            }
        }
        // Only results expected to hold are predictions: the Maxwellian estimate of the
        // drift, −(1 − ⟨α²⟩)/d, is off by tens of σ for these non-Gaussian laws, and the
        // experiments' ν = 1.5 is a claim to audit, not a theory.
        (CollisionSpec::Random { mu, .. }, _) => {
            if let Ok(mu) = mu.build("scene", &scene.base_dir) {
                if d == 1 {
                    let f = |s: f64| mu.expectation(|a| libm::pow((1.0 - a).abs() / 2.0, s - 2.0) + libm::pow((1.0 + a) / 2.0, s - 2.0));
                    // Without mass above α = 1, F(s) ≤ 1 beyond 3 (F ≡ 1 for elastic rods,
                    // where every s solves it); with some, F grows without bound and a
                    // root exists, if not below the largest exponent sought.
                    let above_one = 1.0 - mu.cdf(1.0);
                    let roots = if above_one > 0.0 { theory::tail_balance_roots(f) } else { Vec::new() };
                    match roots.into_iter().rfind(|r| *r > 3.0 + 1e-6) {
                        Some(root) => out.push("power_law_exponent", root, "larger root of F(s) = 1 (fast-particle balance, PHYSICS.md §6)"),
                        None if above_one == 0.0 => out.absent(&["power_law_exponent"], "μ has no mass above α = 1: F(s) ≤ 1 for every s > 3 (s = 3 is the momentum root, PHYSICS.md §6), so no power-law tail is predicted"),
                        None if f(theory::TAIL_EXPONENT_MAX) < 1.0 => out.absent(
                            &["power_law_exponent"],
                            &format!("the larger root of F(s) = 1 lies above s = {:.0e} (μ has {above_one:.2e} of its mass above α = 1): a tail that steep is beyond any run", theory::TAIL_EXPONENT_MAX),
                        ),
                        None => out.absent(&["power_law_exponent"], "F(s) = 1 has no root above 3 (PHYSICS.md §6): no power-law tail is predicted, and the moments grow with N"),
                    }
                }
            }
        }
        (CollisionSpec::Correlated { r, scale, v0, .. }, _) => {
            // With a fixed v0 the state settles at the balancing R* whatever R (claim 10).
            let thermal_r = match (v0, scale) {
                (Some(_), _) => None,
                (None, ScaleSpec::Thermal) => Some(*r),
                (None, ScaleSpec::Rms) => Some(*r * d as f64 / 2.0),
            };
            match thermal_r {
                Some(r) if r > ALPHA_TAIL_LARGEST_R => out.absent(
                    &["alpha_tail_exponent"],
                    &format!("outside its regime: μ(α) ~ α^(−3) is the asymptote α ≫ √R of the small-g̃ collisions, and at R = {r} (thermal scale) the Hill estimates at the thresholds a run reaches (α ≤ 50) are far from it (2.99, 2.97, 2.36, 2.09 measured at R = 3, 10, 30, 100, α0 = 0.85)"),
                ),
                _ => out.push("alpha_tail_exponent", 3.0, "μ(α) ~ α^(−3): collision-weighted g̃ density ∝ g̃ near 0 (PHYSICS.md §6)"),
            }
        }
        (CollisionSpec::Rough { alpha_n, alpha_t, .. }, forcing) => {
            let m = theory::RoughMaxwellian::new(d, *alpha_n, *alpha_t, scene.collision.inertia(d));
            // (The Maxwellian ratios are None exactly where the spins decouple.)
            let decoupled = "α_t = −1: no tangential impulse, the spins decouple and keep their initial temperature";
            let spin_noise = forcing.white_noise().is_some_and(|(_, rotational)| rotational > 0.0);
            let ratio = match forcing {
                _ if scene.collision.spins_decoupled() && spin_noise => Err(SPINS_DECOUPLED_UNDER_NOISE),
                _ if scene.collision.spins_decoupled() => Err(decoupled),
                _ if spin_noise => Err("noise on the spins: the Maxwellian balance is implemented for translational noise and free cooling only"),
                ForcingSpec::WhiteNoise { .. } => m.ratio_translational_noise().map(|r| (r, "T_rot/T_tr = q(1+α_t)/(1+2q−α_t): Maxwellian balance of spins (PHYSICS.md §6)")).ok_or(decoupled),
                ForcingSpec::None {} => m.ratio_free_cooling().map(|r| (r, "T_rot/T_tr of the homogeneous cooling state, Maxwellian (PHYSICS.md §6)")).ok_or(decoupled),
                // Not the cooling state's ratio, which it gave before.
                ForcingSpec::Multiplicative { .. } => Err("multiplicative driving: the Maxwellian spin balance assumes Gaussian velocities, and this state is far from Gaussian (as for T_st of smooth particles, no prediction)"),
            };
            match ratio {
                Ok((r, source)) => out.push("temperature_ratio", r, source),
                Err(why) => out.absent(&["temperature_ratio"], why),
            }
        }
        // Multiplicative driving: its Maxwellian T_st is only a starting point (the
        // distribution is far from Gaussian), and the tail law is checked as a finding.
        (CollisionSpec::Walton { .. }, _)
        | (CollisionSpec::Constant { .. }, ForcingSpec::WhiteNoise { strength: None, .. } | ForcingSpec::Multiplicative { .. }) => {}
    }
    if let Some((strength, rotational)) = scene.forcing.white_noise() {
        // Random restitution independent of g loses energy in proportion to 1 − ⟨α²⟩.
        let heating = match &scene.collision {
            CollisionSpec::Random { mu, .. } => mu.build("scene", &scene.base_dir).is_ok_and(|m| m.expectation(|a| a * a) >= 1.0),
            _ => false,
        };
        if scene.collision.elastic() {
            out.absent(&["dissipation_rate"], ELASTIC_NO_STEADY_STATE);
        } else if rotational > 0.0 && scene.collision.spins_decoupled() {
            out.absent(&["dissipation_rate"], SPINS_DECOUPLED_UNDER_NOISE);
        } else if heating {
            out.absent(&["dissipation_rate"], "⟨α²⟩ ≥ 1: collisions do not dissipate on average, so nothing balances the injection and there is no steady state");
        } else {
            let q = scene.collision.inertia(d);
            let spin_dimension = if d == 2 { 1.0 } else { 3.0 };
            // Scale-invariant restitution that can heat: whether a steady state exists
            // depends on R against R*, which only a run finds.
            let source = match scene.collision {
                CollisionSpec::Correlated { v0: None, .. } => "= injection d·D(1 − 1/N) in the centre-of-mass frame (exact in a steady state: with an instantaneous v0 there is one only below the balancing R*, which the audit measures; a drifting run withholds the measurement)",
                _ => "= injection d·D(1 − 1/N) in the centre-of-mass frame, + q·d_rot·D_rot on spins (exact)",
            };
            out.push("dissipation_rate", d as f64 * strength * (1.0 - 1.0 / scene.particles as f64) + q * spin_dimension * rotational, source);
        }
    }
    out
}

/// Why a moment of P(v) cannot be reported for a power-law tail P(v) ~ |v|^(−s) (s
/// the larger root of F(s) = 1, predicted for random restitution in d = 1), or
/// `None`. ⟨v^k⟩ exists only for s > k + 1, and its time average has a standard error
/// only if ⟨v^2k⟩ exists, s > 2k + 1; a2 and the kurtosis are of order 4, a3 of
/// order 6. Beyond, a printed value would describe no population value, or its
/// error bar no standard error: at the golden budget rrc-uncorrelated (s = 6.94)
/// gave a3 = −68 at one seed and −11 to −15, each "± 1–3", at others. A μ without a
/// root, such as U[0.2, 1.7], has no predicted tail and keeps its moments, which
/// grow with N (verification/reports/rrc.md).
fn diverging_moment(name: &str, s: f64, source: &str) -> Option<String> {
    let order = match name {
        "a2" | "kurtosis" => 4.0,
        "a3" => 6.0,
        _ => return None,
    };
    let (moment, what) = if s <= order + 1.0 {
        (order, "the moment does not exist")
    } else if s <= 2.0 * order + 1.0 {
        (2.0 * order, "its time average has no standard error")
    } else {
        return None;
    };
    Some(format!("⟨v^{moment}⟩ diverges for the tail |v|^(−s), s = {s:.3} ({source}): {what}"))
}

fn summarise(scene: &Scene, results: Vec<ReplicaResult>, wall_seconds: f64) -> Report {
    let ran_away = results.iter().any(|r| matches!(r.stop, Some(Stop::Runaway { .. } | Stop::Overflow(_))));
    let (recorders, results): (Vec<Recorder>, Vec<_>) =
        results.into_iter().map(|r| (r.recorder, (r.counters, r.digest, r.bytes_per_particle))).unzip();
    // The slowest observable sets the least autocorrelation window of all: the
    // temperature in a steady state, the shape (a2) in a scale-free run.
    let spin = scene.collision.has_spin();
    let mut window = match &scene.forcing {
        ForcingSpec::WhiteNoise { .. } | ForcingSpec::Multiplicative { .. } => observe::temperature(&recorders, 0).window,
        ForcingSpec::None {} => observe::a2(&recorders, 0).window,
    };
    if spin {
        // Spins may relax far more slowly than the translations (α_t near −1).
        window = window.max(observe::temperature_ratio(&recorders, 0).window);
    }
    let c_x = observe::c_x_histogram(&recorders, window);
    let (velocity_hill, alpha_hill) = if random_rule(scene) {
        (observe::tails::velocity_hill(&recorders, window), observe::tails::alpha_hill(&recorders, window))
    } else if heavy_tails(scene) {
        (observe::tails::velocity_hill(&recorders, window), Vec::new())
    } else {
        (Vec::new(), Vec::new())
    };
    let stretched = observe::tails::stretched_exponent(&c_x, STRETCHED_RANGE.0, STRETCHED_RANGE.1);
    let stretched_distance = observe::tails::stretched_reference_distance(&c_x, STRETCHED_RANGE.0, STRETCHED_RANGE.1);
    let mut observables = std::collections::BTreeMap::new();
    let mut missing = Vec::new();
    let predicted = reduced_predictions(scene);
    let theory: std::collections::BTreeMap<_, _> = predicted.valid.into_iter().map(|(k, v, _)| (k, v)).collect();
    let theory_absent: std::collections::BTreeMap<_, _> = predicted.absent.into_iter().collect();
    // Where the tail comes from, for the message of a moment that diverges.
    let tail_source = if scene.collision.maxwell_frequency().is_some() { "inelastic Maxwell model, theory::maxwell" } else { "the larger root of F(s) = 1, PHYSICS.md §6" };
    let tail_exponent = theory.get("power_law_exponent").map(|s| (*s, tail_source));
    for name in observable_names(scene) {
        if let Some(why) = tail_exponent.and_then(|(s, note)| diverging_moment(name, s, note)) {
            missing.push((name, why));
            observables.insert(name, observe::Estimate::missing());
            continue;
        }
        let e = match name {
            "a2" => Some(observe::a2(&recorders, window)),
            "kurtosis" => Some(observe::kurtosis(&recorders, window)),
            "a3" => Some(observe::a3(&recorders, window)),
            "temperature" | "temperature_translational" => Some(observe::temperature(&recorders, window)),
            "temperature_rotational" => Some(observe::temperature_rotational(&recorders, window)),
            "temperature_ratio" => Some(observe::temperature_ratio(&recorders, window)),
            "a2_rotational" => Some(observe::a2_rotational(&recorders, window)),
            "a11" => Some(observe::a11(&recorders, window)),
            "sliding_fraction" => Some(observe::sliding_fraction(&recorders, window)),
            "injection_rate" => match scene.forcing {
                ForcingSpec::Multiplicative { .. } => Some(observe::injection_rate(&recorders, window)),
                _ => Some(observe::Estimate::exact(white_noise(scene).injection_rate(scene.dimension, scene.collision.inertia(scene.dimension)))),
            },
            "injection_moment" => match scene.forcing {
                ForcingSpec::Multiplicative { strength, .. } => {
                    let e = observe::power_moment(&recorders, window);
                    let k = scene.dimension as f64 * strength;
                    Some(observe::Estimate { mean: k * e.mean, stderr: k * e.stderr, stderr_between_replicas: e.stderr_between_replicas.map(|s| k * s), ..e })
                }
                _ => None,
            },
            "dissipation_rate" => Some(observe::dissipation_rate(&recorders, window)),
            "reduced_cooling_rate" => Some(observe::reduced_cooling_rate(&recorders, scene.density, window)),
            "energy_drift_rate" => Some(observe::energy_drift_rate(&recorders, window)),
            "alpha_tail_exponent" => observe::tails::alpha_tail_exponent(&recorders, window),
            "power_law_exponent" => observe::tails::power_law_exponent(&recorders, window),
            "stretched_exponent" => stretched.map(|(e, _, _)| e),
            other => unreachable!("observable {other} has no estimator"),
        };
        // An estimate that the data cannot support (too few tail values, degenerate
        // or overflowing series) is null, and the summary and warnings say why.
        let e = match e {
            None => Err(format!(
                "too few values in the tail (fewer than {} above the thresholds, or the fit range holds fewer than 3 bins); run longer or with more particles",
                observe::tails::MIN_TAIL_COUNT
            )),
            Some(x) if x.mean.is_finite() && x.stderr.is_finite() => Ok(x),
            Some(_) if name == "temperature" || name == "temperature_translational" => {
                // A temperature beyond f64 even in reduced units (a gas heating without
                // bound): its logarithm is still measured.
                let log = crate::units::log_name(name);
                observables.insert(log, observe::log_temperature(&recorders, window));
                Err(format!("not representable in f64; see {log}"))
            }
            Some(x) => Err(format!("the estimate is not finite (mean {}, error {}): the data are degenerate", x.mean, x.stderr)),
        };
        match e {
            Ok(x) => {
                observables.insert(name, x);
            }
            Err(why) => {
                missing.push((name, why));
                observables.insert(name, observe::Estimate::missing());
            }
        }
    }
    let drift = no_steady_state(scene, &recorders, window, ran_away);
    if let Some(d) = &drift {
        for name in ["temperature", "temperature_translational", "temperature_rotational", "dissipation_rate", "injection_moment"] {
            if observables.get(name).is_some_and(|e| e.mean.is_finite()) {
                observables.insert(name, observe::Estimate::missing());
                missing.push((name, "no steady state: a time average of a drifting quantity describes no state (see energy_drift_rate and the trajectory)".into()));
            }
        }
        // White-noise injection is exact; a measured one is a time average.
        if matches!(scene.forcing, ForcingSpec::Multiplicative { .. }) {
            observables.insert("injection_rate", observe::Estimate::missing());
            missing.push(("injection_rate", "no steady state: a time average of a drifting quantity describes no state".into()));
        }
        observables.insert("energy_drift_rate", d.rate);
    }
    let trajectory = Some(observe::trajectory(&recorders));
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
    let mut not_measured = std::collections::BTreeMap::new();
    for (name, why) in &missing {
        warnings.push(format!("{name}: not measured: {why}"));
        not_measured.insert(*name, why.clone());
    }
    if let Some(d) = &drift {
        warnings.push(d.warning.clone());
    }
    // Spins that collisions never touch (α_t = −1; Walton with β0 = −1 or μ = 0) and
    // no noise drives keep their initial values: their series are constant in time,
    // and their errors are the scatter of the initial spins between replicas.
    let frozen_spins = scene.collision.has_spin()
        && scene.collision.spins_decoupled()
        && scene.forcing.white_noise().is_none_or(|(_, rotational)| rotational == 0.0);
    let rotational = ["temperature_rotational", "a2_rotational", "a11"];
    if frozen_spins {
        warnings.push("the collisions never change the spins (no tangential impulse) and no noise drives them: the rotational observables describe the initial spins, and their errors are the scatter between replicas".into());
    }
    for (name, e) in &observables {
        let explained = missing.iter().any(|(m, _)| m == name) || frozen_spins && rotational.contains(name);
        if !e.reliable && !explained {
            warnings.push(format!(
                "{name}: the run is short against its correlation time (τ_int = {:.1} snapshot intervals, {} snapshots); its error may be underestimated (raise sampling.samples or sampling.interval)",
                e.tau_int, recorders[0].samples()
            ));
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
        not_measured,
        theory,
        theory_absent,
        histograms: {
            let mut h = std::collections::BTreeMap::new();
            if random_rule(scene) {
                h.insert("alpha", observe::tails::alpha_histogram(&recorders, window));
            }
            h.insert("c_x", c_x);
            h
        },
        tails: heavy_tails(scene).then(|| crate::report::Tails {
            velocity_hill,
            alpha_hill,
            stretched_range: STRETCHED_RANGE,
            stretched_bins: stretched.map_or(0, |(_, n, _)| n),
            stretched_reference_distance: stretched_distance,
            alpha_speed_joint: observe::tails::joint(&recorders),
        }),
        trajectory,
        diagnostics: Diagnostics {
            majorant_exceedances: totals.majorant_exceedances,
            worst_exceedance: totals.worst_exceedance,
            rescalings: totals.rescalings,
            candidates: totals.candidates,
            acceptance: totals.collisions as f64 / totals.candidates.max(1) as f64,
            collisions_per_second: totals.collisions as f64 / wall_seconds,
            bytes_per_particle: results[0].2,
            samples_per_replica: recorders[0].samples(),
            warnings,
        },
    }
}
