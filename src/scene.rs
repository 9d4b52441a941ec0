//! Scene files: the TOML schema of DESIGN.md, `--set key=value` overrides, and
//! validation. Unknown keys are errors; every range check names the key and the
//! allowed values. A scene names only what its model uses.

use crate::error::InputError;
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub name: String,
    /// d = 1, 2 or 3.
    pub dimension: usize,
    /// Particles per replica, ≥ 2.
    pub particles: usize,
    /// Independent replicas, each its own random stream.
    #[serde(default = "one")]
    pub replicas: usize,
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// nσ^(d−1): sets the time unit.
    #[serde(default = "unit")]
    pub density: f64,
    /// Temperature of the initial Maxwellian. Default: the first-Sonine stationary
    /// temperature for a thermostat (short warm-up), 1 for free cooling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_temperature: Option<f64>,
    /// T_rot = I⟨|ω|²⟩/d_rot of the initial spins (rough rules only). Default: the
    /// initial translational temperature.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_rotational_temperature: Option<f64>,
    pub collision: CollisionSpec,
    pub forcing: ForcingSpec,
    #[serde(default)]
    pub sampling: Sampling,
    /// Directory of the scene file (tables are read relative to it); not a key.
    #[serde(skip)]
    pub base_dir: std::path::PathBuf,
}

/// `[collision]`: the rule and its parameters.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CollisionSpec {
    /// Smooth spheres, constant normal restitution α ∈ [0, 1].
    Constant {
        alpha: f64,
        #[serde(default, skip_serializing_if = "KernelSpec::is_hard")]
        kernel: KernelSpec,
        /// ν0 of the Maxwell kernel (collisions per particle per unit time).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
    },
    /// Random restitution drawn from μ(α) at each collision, independent of g.
    Random {
        mu: MuSpec,
        #[serde(default, skip_serializing_if = "KernelSpec::is_hard")]
        kernel: KernelSpec,
        /// ν0 of the Maxwell kernel (collisions per particle per unit time).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
    },
    /// The paper's correlated model μ(α | g̃) (PHYSICS.md §4).
    Correlated {
        alpha0: f64,
        #[serde(rename = "R")]
        r: f64,
        /// Probability of α = α0 exactly (default 0).
        #[serde(default, skip_serializing_if = "is_zero")]
        peak: f64,
        #[serde(default)]
        tail: TailSpec,
        #[serde(default)]
        scale: ScaleSpec,
        /// A fixed physical velocity scale instead of the instantaneous one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        v0: Option<f64>,
        #[serde(default, skip_serializing_if = "KernelSpec::is_hard")]
        kernel: KernelSpec,
        /// ν0 of the Maxwell kernel (collisions per particle per unit time).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
    },
    /// Rough spheres: normal α_n ∈ [0, 1], tangential α_t ∈ [−1, 1] (d = 2, 3).
    Rough {
        alpha_n: f64,
        alpha_t: f64,
        /// I/(m a²); default 1/2 (discs), 2/5 (spheres).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        q: Option<f64>,
        #[serde(default, skip_serializing_if = "KernelSpec::is_hard")]
        kernel: KernelSpec,
        /// ν0 of the Maxwell kernel (collisions per particle per unit time).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
    },
    /// Coulomb friction (Walton): α_n, sticking β0 ∈ [−1, 1], friction μ ≥ 0 (d = 2, 3).
    Walton {
        alpha_n: f64,
        beta0: f64,
        friction: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        q: Option<f64>,
        #[serde(default, skip_serializing_if = "KernelSpec::is_hard")]
        kernel: KernelSpec,
        /// ν0 of the Maxwell kernel (collisions per particle per unit time).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
    },
}

/// `collision.kernel`: how often pairs collide (`collision::kernel`).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum KernelSpec {
    /// Inelastic hard spheres: rate ∝ (g·σ̂)⁺ (the default).
    #[default]
    Hard,
    /// The inelastic Maxwell model (Ernst & Brito 2002): a constant collision
    /// frequency ν0 per particle and σ̂ uniform on the sphere.
    Maxwell,
}

impl KernelSpec {
    fn is_hard(&self) -> bool {
        *self == KernelSpec::Hard
    }
}

/// The default ν0 of the Maxwell kernel: one collision per particle per unit time.
pub const DEFAULT_FREQUENCY: f64 = 1.0;

impl CollisionSpec {
    /// The keys `kernel` and `frequency` as given.
    pub fn kernel(&self) -> (KernelSpec, Option<f64>) {
        let (CollisionSpec::Constant { kernel, frequency, .. }
        | CollisionSpec::Random { kernel, frequency, .. }
        | CollisionSpec::Correlated { kernel, frequency, .. }
        | CollisionSpec::Rough { kernel, frequency, .. }
        | CollisionSpec::Walton { kernel, frequency, .. }) = self;
        (*kernel, *frequency)
    }

    /// ν0 (default 1) if the kernel is the inelastic Maxwell model's.
    pub fn maxwell_frequency(&self) -> Option<f64> {
        match self.kernel() {
            (KernelSpec::Maxwell, f) => Some(f.unwrap_or(DEFAULT_FREQUENCY)),
            (KernelSpec::Hard, _) => None,
        }
    }

    /// Whether particles of this rule spin (rough and Walton).
    pub fn has_spin(&self) -> bool {
        matches!(self, CollisionSpec::Rough { .. } | CollisionSpec::Walton { .. })
    }

    /// Whether collisions leave the spins alone (no tangential impulse ever): rough at
    /// α_t = −1, Walton at β0 = −1 or without friction; smooth rules trivially.
    pub fn spins_decoupled(&self) -> bool {
        match self {
            CollisionSpec::Rough { alpha_t, .. } => *alpha_t == -1.0,
            CollisionSpec::Walton { beta0, friction, .. } => *beta0 == -1.0 || *friction == 0.0,
            _ => true,
        }
    }

    /// Whether no collision dissipates energy.
    pub fn elastic(&self) -> bool {
        match self {
            CollisionSpec::Constant { alpha, .. } => *alpha == 1.0,
            CollisionSpec::Rough { alpha_n, alpha_t, .. } => *alpha_n == 1.0 && (alpha_t.abs() == 1.0),
            CollisionSpec::Walton { alpha_n, .. } => *alpha_n == 1.0 && self.spins_decoupled(),
            CollisionSpec::Random { .. } | CollisionSpec::Correlated { .. } => false,
        }
    }

    /// The reduced moment of inertia q = I/(m a²) in dimension d (0 for smooth rules).
    pub fn inertia(&self, dimension: usize) -> f64 {
        match self {
            CollisionSpec::Rough { q, .. } | CollisionSpec::Walton { q, .. } => {
                q.unwrap_or_else(|| crate::collision::rough::default_inertia(dimension))
            }
            _ => 0.0,
        }
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// `mu = { family = ... }` of the `random` rule.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "family", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MuSpec {
    Uniform { lo: f64, hi: f64 },
    Discrete { values: Vec<f64>, weights: Vec<f64> },
    /// Rows `alpha, weight` of a density, linear between rows; the path is relative to
    /// the scene file. Lines starting with `#` and a non-numeric header are skipped.
    Table { file: String },
}

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum TailSpec {
    /// exp(−(α² − α0²)g̃²/R): continuous at α0.
    #[default]
    Continuous,
    /// exp(−α²g̃²/R).
    Plain,
}

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum ScaleSpec {
    /// v0² = 2T.
    #[default]
    Thermal,
    /// v0² = ⟨|v|²⟩.
    Rms,
}

impl ScaleSpec {
    /// The convention, as reports name it.
    pub fn describe(self) -> &'static str {
        match self {
            ScaleSpec::Thermal => "v0² = 2T (thermal)",
            ScaleSpec::Rms => "v0² = ⟨|v|²⟩ (rms)",
        }
    }
}

impl MuSpec {
    /// The distribution, reading a table relative to `base` (the scene's directory).
    /// Errors name the key (or the table file and its line) and the allowed values.
    pub fn build(&self, source: &str, base: &Path) -> Result<crate::collision::random::Mu, InputError> {
        use crate::collision::random::Mu;
        let key = "collision.mu";
        match self {
            MuSpec::Uniform { lo, hi } => {
                if !(lo.is_finite() && hi.is_finite() && *lo >= 0.0 && lo < hi) {
                    return Err(InputError::new(source, key, format!("uniform needs finite 0 ≤ lo < hi (got lo = {lo}, hi = {hi})")));
                }
                Ok(Mu::Uniform { lo: *lo, hi: *hi })
            }
            MuSpec::Discrete { values, weights } => {
                if values.is_empty() || values.len() != weights.len() {
                    return Err(InputError::new(source, key, format!("discrete needs as many weights as values, at least one (got {} and {})", values.len(), weights.len())));
                }
                if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                    return Err(InputError::new(source, "collision.mu.values", format!("must be finite numbers ≥ 0 (got {v})")));
                }
                if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
                    return Err(InputError::new(source, "collision.mu.weights", format!("must be finite numbers ≥ 0 (got {w})")));
                }
                if weights.iter().sum::<f64>() <= 0.0 {
                    return Err(InputError::new(source, "collision.mu.weights", "must not all be zero"));
                }
                Ok(Mu::discrete(values, weights))
            }
            MuSpec::Table { file } => {
                let path = base.join(file);
                let name = path.display().to_string();
                let text = std::fs::read_to_string(&path)
                    .map_err(|e| InputError::new(source, "collision.mu.file", format!("cannot read {name}: {e}")))?;
                let (mut alpha, mut weight) = (Vec::new(), Vec::new());
                for (k, line) in text.lines().enumerate() {
                    let line = line.trim();
                    if line.is_empty() || line.starts_with('#') {
                        continue;
                    }
                    let cells: Vec<&str> = line.split([',', ';', '\t', ' ']).filter(|c| !c.is_empty()).collect();
                    let parsed: Option<Vec<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
                    match parsed {
                        Some(v) if v.len() == 2 => {
                            alpha.push(v[0]);
                            weight.push(v[1]);
                        }
                        None if alpha.is_empty() && k == 0 => {} // a header
                        _ => return Err(InputError::new(&name, format!("line {}", k + 1), "expected two numbers `alpha, weight`")),
                    }
                }
                let bad = |m: String| Err(InputError::new(&name, "", m));
                if alpha.len() < 2 {
                    return bad(format!("needs at least two rows `alpha, weight` (got {})", alpha.len()));
                }
                if alpha.iter().any(|a| !(a.is_finite() && *a >= 0.0)) || alpha.windows(2).any(|w| w[1] <= w[0]) {
                    return bad("alpha must be finite, ≥ 0 and strictly increasing".into());
                }
                if weight.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
                    return bad("weights must be finite numbers ≥ 0".into());
                }
                if weight.iter().all(|w| *w == 0.0) {
                    return bad("weights must not all be zero".into());
                }
                Ok(Mu::table(&alpha, &weight))
            }
        }
    }
}

/// `[forcing]`: how energy is injected between collisions.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ForcingSpec {
    /// Free cooling. (A struct variant, so that stray keys are rejected.)
    None {},
    /// White-noise thermostat: strength D > 0 on the velocities and, for rough rules,
    /// optionally D_rot > 0 on the reduced spins.
    WhiteNoise {
        /// D; required when the noise acts on translations.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        strength: Option<f64>,
        #[serde(default, skip_serializing_if = "NoiseOn::is_translation")]
        on: NoiseOn,
        /// D_rot; required when the noise acts on rotations.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rotational_strength: Option<f64>,
    },
    /// Multiplicative driving D(v) = D0|v|^(2δ) on the velocities (Itô), integrated
    /// by sweeps of one weak Euler step every `step` mean collision times
    /// (PHYSICS.md §5; `forcing::multiplicative`).
    Multiplicative {
        /// D0 > 0.
        strength: f64,
        /// δ ≥ 0; 2δ ≥ 3 has no steady state.
        delta: f64,
        /// The sub-step as a fraction of the mean time between two collisions of a
        /// particle, 0 < step ≤ 1.
        #[serde(default = "default_step")]
        step: f64,
    },
}

/// The default sub-step of multiplicative driving (fraction of a collision time).
pub const DEFAULT_STEP: f64 = 0.02;

fn default_step() -> f64 {
    DEFAULT_STEP
}

/// Which degrees of freedom the white noise drives.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseOn {
    /// Velocities only: the paper's stochastic thermostat.
    #[default]
    Translation,
    /// Reduced spins only.
    Rotation,
    Both,
}

impl NoiseOn {
    fn is_translation(&self) -> bool {
        *self == NoiseOn::Translation
    }
}

impl ForcingSpec {
    /// (D, D_rot) of a white-noise forcing, 0 where the noise does not act.
    pub fn white_noise(&self) -> Option<(f64, f64)> {
        match self {
            ForcingSpec::WhiteNoise { strength, rotational_strength, .. } => {
                Some((strength.unwrap_or(0.0), rotational_strength.unwrap_or(0.0)))
            }
            ForcingSpec::None {} | ForcingSpec::Multiplicative { .. } => None,
        }
    }
}

/// `[sampling]`: when snapshots are taken, in collisions per particle.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// Collisions per particle before the first snapshot.
    #[serde(default = "default_warmup")]
    pub warmup: f64,
    /// Snapshots per replica.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Collisions per particle between snapshots.
    #[serde(default = "default_interval")]
    pub interval: f64,
    /// Bins of the c_x histogram.
    #[serde(default = "default_bins")]
    pub bins: usize,
    /// The histogram covers −c_max ≤ c_x ≤ c_max.
    #[serde(default = "default_c_max")]
    pub c_max: f64,
    /// Scale-free runs renormalise velocities when the stored temperature leaves
    /// [1/band, band] (> 1); rescaled observables do not depend on it.
    #[serde(default = "default_band")]
    pub rescale_band: f64,
}

impl Default for Sampling {
    fn default() -> Self {
        Sampling {
            warmup: default_warmup(),
            samples: default_samples(),
            interval: default_interval(),
            bins: default_bins(),
            c_max: default_c_max(),
            rescale_band: default_band(),
        }
    }
}

fn one() -> usize {
    1
}
fn one_u64() -> u64 {
    1
}
fn unit() -> f64 {
    1.0
}
fn default_warmup() -> f64 {
    20.0
}
fn default_samples() -> usize {
    100
}
fn default_interval() -> f64 {
    0.5
}
fn default_bins() -> usize {
    100
}
fn default_c_max() -> f64 {
    5.0
}
fn default_band() -> f64 {
    crate::engine::RESCALE_BAND
}

/// Largest number of particles per replica (indices are drawn as 32-bit words).
pub const MAX_PARTICLES: usize = 1 << 31;
/// Largest total of accepted collisions per replica that a scene may ask for.
pub const MAX_COLLISIONS: f64 = 1e15;
/// Largest memory a scene may ask for (particles and recorded series), in bytes.
pub const MAX_MEMORY: f64 = 16.0 * (1u64 << 30) as f64;
/// Most replicas a scene may ask for.
pub const MAX_REPLICAS: usize = 1_000_000;

/// Largest free-cooling depth −ln(T_end/T0) a scene may ask for (f64 ends near e^(−709)).
pub const MAX_COOLING_DEPTH: f64 = 600.0;

impl Scene {
    /// Reads, overrides and validates a scene file.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, InputError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(&source, "", format!("cannot read the scene file: {e}")))?;
        Scene::parse_in(&text, &source, overrides, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses scene text; `source` names it in errors; tables are read relative to
    /// the current directory.
    pub fn parse(text: &str, source: &str, overrides: &[String]) -> Result<Scene, InputError> {
        Scene::parse_in(text, source, overrides, Path::new("."))
    }

    /// Parses scene text whose tables are relative to `base`.
    pub fn parse_in(text: &str, source: &str, overrides: &[String], base: &Path) -> Result<Scene, InputError> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let line = e.span().map(|s| 1 + text.as_bytes()[..s.start.min(text.len())].iter().filter(|&&b| b == b'\n').count());
            let key = line.map(|l| format!("line {l}")).unwrap_or_default();
            InputError::new(source, key, format!("TOML syntax error: {}", e.message()))
        })?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        Scene::from_table(table, source, base)
    }

    /// This scene with `key=value` overrides applied (as `--set` applies them to a
    /// file), validated again.
    pub fn with(&self, overrides: &[String]) -> Result<Scene, InputError> {
        let toml::Value::Table(mut table) = toml::Value::try_from(self).expect("scenes serialise to TOML") else {
            unreachable!("a scene serialises to a table")
        };
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let source = if self.name.is_empty() { "scene" } else { self.name.as_str() };
        Scene::from_table(table, source, &self.base_dir)
    }

    /// Deserialises and validates a parsed scene table (overrides already applied);
    /// `source` names it in errors and tables are read relative to `base`.
    pub fn from_table(table: toml::Table, source: &str, base: &Path) -> Result<Scene, InputError> {
        let mut scene: Scene = serde_path_to_error::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
            let mut key = e.path().to_string();
            if key == "." {
                key = String::new();
            }
            let message = e.into_inner().message().to_string();
            // Inside tagged tables serde loses the path of a bad value: find the key
            // that holds it (an unknown variant, or a string where a number belongs).
            let bad_string = message
                .strip_prefix("unknown variant `")
                .and_then(|m| m.split('`').next())
                .or_else(|| message.strip_prefix("invalid type: string \"").and_then(|m| m.split('"').next()));
            if let Some(value) = bad_string {
                if let Some(found) = find_string(&table, value, "") {
                    key = found;
                }
            }
            InputError::new(source, key, explain(&message))
        })?;
        scene.base_dir = base.to_path_buf();
        scene.validate(source)?;
        Ok(scene)
    }

    /// Range checks that the schema cannot express. Non-finite numbers (TOML allows
    /// `nan` and `inf`) are rejected everywhere.
    pub fn validate(&self, source: &str) -> Result<(), InputError> {
        let err = |key: &str, msg: String| Err(InputError::new(source, key, msg));
        if !(1..=3).contains(&self.dimension) {
            return err("dimension", format!("must be 1, 2 or 3 (got {})", self.dimension));
        }
        if !(2..=MAX_PARTICLES).contains(&self.particles) {
            return err("particles", format!("must be in [2, {MAX_PARTICLES}] (got {})", self.particles));
        }
        if !(1..=MAX_REPLICAS).contains(&self.replicas) {
            return err("replicas", format!("must be in [1, {MAX_REPLICAS}] (got {})", self.replicas));
        }
        positive(source, "density", self.density)?;
        if let Some(t) = self.initial_temperature {
            positive(source, "initial_temperature", t)?;
        }
        if let Some(t) = self.initial_rotational_temperature {
            if !self.collision.has_spin() {
                return err("initial_rotational_temperature", "applies only to rules with spins (rough, walton); remove it".into());
            }
            if !(t.is_finite() && t >= 0.0) {
                return err("initial_rotational_temperature", format!("must be a finite number ≥ 0 (got {t})"));
            }
        }
        if self.collision.has_spin() && self.dimension == 1 {
            return err("collision.rule", "rough and walton need spinning particles: dimension must be 2 or 3 (rods in d = 1 cannot rotate)".into());
        }
        match &self.collision {
            CollisionSpec::Constant { alpha, .. } => in_range(source, "collision.alpha", *alpha, 0.0, 1.0)?,
            CollisionSpec::Random { mu, .. } => {
                mu.build(source, &self.base_dir)?;
            }
            CollisionSpec::Correlated { alpha0, r, peak, v0, .. } => {
                in_range(source, "collision.alpha0", *alpha0, 0.0, 1.0)?;
                positive(source, "collision.R", *r)?;
                if !(peak.is_finite() && (0.0..1.0).contains(peak)) {
                    return err("collision.peak", format!("must be a finite number in [0, 1) (got {peak})"));
                }
                if let Some(v) = v0 {
                    positive(source, "collision.v0", *v)?;
                }
            }
            CollisionSpec::Rough { alpha_n, alpha_t, q, .. } => {
                in_range(source, "collision.alpha_n", *alpha_n, 0.0, 1.0)?;
                in_range(source, "collision.alpha_t", *alpha_t, -1.0, 1.0)?;
                inertia(source, *q)?;
            }
            CollisionSpec::Walton { alpha_n, beta0, friction, q, .. } => {
                in_range(source, "collision.alpha_n", *alpha_n, 0.0, 1.0)?;
                in_range(source, "collision.beta0", *beta0, -1.0, 1.0)?;
                if !(friction.is_finite() && *friction >= 0.0) {
                    return err("collision.friction", format!("must be a finite number ≥ 0 (got {friction})"));
                }
                inertia(source, *q)?;
            }
        }
        self.validate_kernel(source)?;
        match &self.forcing {
            ForcingSpec::None {} => {}
            ForcingSpec::Multiplicative { strength, delta, step } => {
                positive(source, "forcing.strength", *strength)?;
                if !(delta.is_finite() && *delta >= 0.0) {
                    return err("forcing.delta", format!("must be a finite number ≥ 0 (got {delta})"));
                }
                if !(step.is_finite() && *step > 0.0 && *step <= 1.0) {
                    return err("forcing.step", format!("must be a finite number in (0, 1], a fraction of the mean collision time (got {step})"));
                }
            }
            ForcingSpec::WhiteNoise { strength, on, rotational_strength } => {
                let translation = matches!(on, NoiseOn::Translation | NoiseOn::Both);
                let rotation = matches!(on, NoiseOn::Rotation | NoiseOn::Both);
                match (translation, strength) {
                    (true, Some(d)) => positive(source, "forcing.strength", *d)?,
                    (true, None) => return err("forcing.strength", "missing: white noise on translations needs its strength D, a finite number > 0".into()),
                    (false, Some(_)) => return err("forcing.strength", "not used with on = \"rotation\" (the noise then acts on spins only); remove it or set on = \"both\"".into()),
                    (false, None) => {}
                }
                if rotation && !self.collision.has_spin() {
                    return err("forcing.on", "noise on rotation needs spinning particles (collision.rule = \"rough\" or \"walton\"); allowed here: \"translation\"".into());
                }
                match (rotation, rotational_strength) {
                    (true, Some(d)) => positive(source, "forcing.rotational_strength", *d)?,
                    (true, None) => return err("forcing.rotational_strength", "missing: white noise on rotation needs its strength D_rot, a finite number > 0".into()),
                    (false, Some(_)) => return err("forcing.rotational_strength", "not used unless on = \"rotation\" or \"both\"; remove it or set forcing.on".into()),
                    (false, None) => {}
                }
            }
        }
        let s = &self.sampling;
        if !s.warmup.is_finite() || s.warmup < 0.0 {
            return err("sampling.warmup", format!("must be a finite number ≥ 0 (got {})", s.warmup));
        }
        positive(source, "sampling.interval", s.interval)?;
        if !(1..=10_000_000).contains(&s.samples) {
            return err("sampling.samples", format!("must be in [1, 10000000] (got {})", s.samples));
        }
        if !(1..=1_000_000).contains(&s.bins) {
            return err("sampling.bins", format!("must be in [1, 1000000] (got {})", s.bins));
        }
        positive(source, "sampling.c_max", s.c_max)?;
        if !(s.rescale_band.is_finite() && s.rescale_band > 1.0) {
            return err("sampling.rescale_band", format!("must be a finite number > 1 (got {})", s.rescale_band));
        }
        if s.interval * self.particles as f64 / 2.0 < 1.0 {
            return err(
                "sampling.interval",
                format!("must give at least one collision between snapshots: interval ≥ 2/N = {:.3e}", 2.0 / self.particles as f64),
            );
        }
        let spin_words = if self.collision.has_spin() { if self.dimension == 2 { 1.0 } else { 3.0 } } else { 0.0 };
        let memory = self.replicas as f64 * self.particles as f64 * 8.0 * (self.dimension as f64 + 1.0 + spin_words)
            + self.replicas as f64 * (s.samples as f64 + 1.0) * (s.bins as f64 + 8.0) * 8.0;
        if memory > MAX_MEMORY {
            return err(
                "particles",
                format!(
                    "replicas × particles and replicas × samples × bins need ≈ {:.1} GiB; at most {:.0} GiB allowed",
                    memory / (1u64 << 30) as f64,
                    MAX_MEMORY / (1u64 << 30) as f64
                ),
            );
        }
        let total = (s.warmup + s.samples as f64 * s.interval) * self.particles as f64 / 2.0;
        // (Under the Maxwell kernel time grows linearly with the collisions, whatever T.)
        let hard = self.collision.maxwell_frequency().is_none();
        if let (ForcingSpec::None {}, CollisionSpec::Constant { alpha, .. }, true) = (&self.forcing, &self.collision, hard) {
            // Free cooling lowers ln T by about (1−α²)/d per collision per particle.
            // T itself is stored through its logarithm, but the physical time grows as
            // T^(−1/2) and is kept as a plain number: beyond e^(−600) it would approach
            // the range of f64.
            let depth = (1.0 - alpha * alpha) / self.dimension as f64 * (s.warmup + s.samples as f64 * s.interval);
            if depth > MAX_COOLING_DEPTH {
                return err(
                    "sampling",
                    format!(
                        "free cooling over {} collisions per particle would lower T by e^(−{depth:.0}), and its time (∝ T^(−1/2)) would approach the range of f64; allowed: (1−α²)/d × (warmup + samples × interval) ≤ {MAX_COOLING_DEPTH}",
                        s.warmup + s.samples as f64 * s.interval
                    ),
                );
            }
            if *alpha == 0.0 && self.dimension == 1 {
                return err("collision.alpha", "must be > 0 for free cooling in d = 1: at α = 0 colliding rods stick and the gas freezes".into());
            }
        }
        if total > MAX_COLLISIONS {
            return err(
                "sampling",
                format!("asks for {total:.3e} collisions per replica; at most {MAX_COLLISIONS:e} allowed"),
            );
        }
        Ok(())
    }

    /// `collision.kernel` and `collision.frequency`: the Maxwell kernel only with the
    /// rules whose restitution does not depend on the relative velocity (constant,
    /// random), and only with free cooling or white noise.
    fn validate_kernel(&self, source: &str) -> Result<(), InputError> {
        let err = |key: &str, msg: &str| Err(InputError::new(source, key, msg.to_string()));
        let (kernel, frequency) = self.collision.kernel();
        if kernel == KernelSpec::Hard {
            return match frequency {
                Some(_) => err("collision.frequency", "applies only to kernel = \"maxwell\" (hard spheres collide at a rate set by |g|); remove it"),
                None => Ok(()),
            };
        }
        match &self.collision {
            CollisionSpec::Correlated { .. } => {
                return err("collision.kernel", "\"maxwell\" does not apply to rule = \"correlated\": its μ(α | g̃) is the paper's law for hard-sphere collisions, weighted by |g|, and no inelastic Maxwell model with it is published; allowed here: \"hard\"");
            }
            CollisionSpec::Rough { .. } | CollisionSpec::Walton { .. } => {
                return err("collision.kernel", "\"maxwell\" applies to the smooth rules constant and random only (no rough inelastic Maxwell model is implemented); allowed here: \"hard\"");
            }
            CollisionSpec::Constant { .. } | CollisionSpec::Random { .. } => {}
        }
        if matches!(self.forcing, ForcingSpec::Multiplicative { .. }) {
            return err("collision.kernel", "\"maxwell\" runs with forcing.kind = \"none\" or \"white-noise\" (multiplicative driving's sub-step is set by the hard-sphere collision time); allowed here: \"hard\"");
        }
        if let Some(f) = frequency {
            positive(source, "collision.frequency", f)?;
        }
        Ok(())
    }

    /// Accepted collisions per replica at which snapshot k (0 = end of warm-up) is taken.
    pub fn snapshot_target(&self, k: usize) -> u64 {
        let cpp = self.sampling.warmup + k as f64 * self.sampling.interval;
        (cpp * self.particles as f64 / 2.0).ceil() as u64
    }

    /// Collisions per particle of one replica: warm-up and sampled window.
    pub fn collisions_per_particle(&self) -> f64 {
        self.sampling.warmup + self.sampling.samples as f64 * self.sampling.interval
    }

    /// Total accepted collisions per replica.
    pub fn total_collisions(&self) -> u64 {
        self.snapshot_target(self.sampling.samples)
    }
}

fn positive(source: &str, key: &str, x: f64) -> Result<(), InputError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(InputError::new(source, key, format!("must be a finite number > 0 (got {x})")))
    }
}

/// The optional reduced moment of inertia q = I/(ma²): 0 < q ≤ 1 (all mass on the
/// surface of a disc gives 1; a sphere's shell 2/3).
fn inertia(source: &str, q: Option<f64>) -> Result<(), InputError> {
    match q {
        Some(q) if !(q.is_finite() && q > 0.0 && q <= 1.0) => {
            Err(InputError::new(source, "collision.q", format!("must be a finite number in (0, 1] (I = q m a²; got {q})")))
        }
        _ => Ok(()),
    }
}

fn in_range(source: &str, key: &str, x: f64, lo: f64, hi: f64) -> Result<(), InputError> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(InputError::new(source, key, format!("must be a finite number in [{lo}, {hi}] (got {x})")))
    }
}

/// The dotted key of the first string value equal to `value` in a table.
fn find_string(table: &toml::Table, value: &str, prefix: &str) -> Option<String> {
    for (k, v) in table {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::String(s) if s == value => return Some(key),
            toml::Value::Table(t) => {
                if let Some(found) = find_string(t, value, &key) {
                    return Some(found);
                }
            }
            _ => {}
        }
    }
    None
}

/// Rewrites serde's messages for the cases users meet most.
fn explain(message: &str) -> String {
    if let Some(rest) = message.strip_prefix("unknown variant") {
        format!("unknown value{rest}")
    } else {
        message.to_string()
    }
}

/// Applies `key.path=value` to the parsed table. The value is read as a TOML value
/// (`0.7`, `true`, `"x"`); anything that is not one is taken as a string.
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), InputError> {
    let bad = |msg: &str| InputError::new("--set", assignment, msg.to_string());
    let (key, raw) = assignment.split_once('=').ok_or_else(|| bad("expected key=value"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(bad("expected a dotted key such as collision.alpha"));
    }
    let value: toml::Value = format!("v = {}", raw.trim())
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.trim().to_string()));
    let parts: Vec<&str> = key.split('.').collect();
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current.entry(part.to_string()).or_insert_with(|| toml::Value::Table(Default::default()));
        current = entry.as_table_mut().ok_or_else(|| bad(&format!("`{part}` is not a table")))?;
    }
    current.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
dimension = 2
particles = 100
[collision]
rule = "constant"
alpha = 0.8
[forcing]
kind = "white-noise"
strength = 1.0
"#;

    fn parse(text: &str, overrides: &[&str]) -> Result<Scene, InputError> {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Scene::parse(text, "s.toml", &o)
    }

    #[test]
    fn defaults_and_overrides() {
        let s = parse(GOOD, &["collision.alpha=0.7", "sampling.samples=3"]).unwrap();
        assert_eq!(s.collision, CollisionSpec::Constant { alpha: 0.7, kernel: KernelSpec::Hard, frequency: None });
        assert_eq!(s.sampling.samples, 3);
        assert_eq!(s.replicas, 1);
        assert_eq!(s.density, 1.0);
    }

    #[test]
    fn errors_name_the_key() {
        let cases: [(&str, &[&str], &str); 6] = [
            (GOOD, &["collision.alpha=1.5"], "collision.alpha"),
            (GOOD, &["collision.alpha=nan"], "collision.alpha"),
            (GOOD, &["collision.alpah=0.5"], "collision"),
            (GOOD, &["forcing.strength=-1"], "forcing.strength"),
            (GOOD, &["dimension=4"], "dimension"),
            (GOOD, &["collision.rule=\"bogus\""], "collision"),
        ];
        for (text, o, key) in cases {
            let e = parse(text, o).unwrap_err();
            println!("{e}");
            assert!(e.key.starts_with(key), "{e}");
            assert!(!e.to_string().contains('\n'));
        }
        let e = parse("dimension = = 2", &[]).unwrap_err();
        assert_eq!(e.key, "line 1");
        let e = parse("dimension = 2\n= 3", &[]).unwrap_err();
        assert_eq!(e.key, "line 2");
    }
}
