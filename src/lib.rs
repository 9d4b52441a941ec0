//! # granular
//!
//! Direct Simulation Monte Carlo of the homogeneous, mean-field inelastic Boltzmann
//! equation, and a harness that checks it against analytic results and published
//! claims (Barrat & Trizac, Eur. Phys. J. E 2003; see `../shared/PHYSICS.md`).
//!
//! The flow of data:
//!
//! ```text
//! scene.toml ──Scene::load──▶ Scene ──run::run (one dispatch on d × rule × forcing)──▶ Engine<R, F, D>
//!                                        one per replica, its own ChaCha8 stream
//!            Engine::snapshot ──▶ observe::Recorder ──▶ Estimate (mean ± stderr) ──▶ Report (text / JSON)
//!                                                   theory (analytic) ──┘
//! verification/claims/*.toml ──audit::claim──▶ scenes ──run::try_run──▶ Reports ──audit::measure──▶ verdicts
//!                                                        audit::document ──▶ audit.md, audit.json, figures
//! any command's scenes ──shard::deal──▶ units (scene, replica) ──--shard K/N──▶ part files ──granular merge──▶ the same results
//! ```
//!
//! [`studies`] holds the studies behind `granular report` (thermostat, rrc, rough,
//! extreme), each writing one report of the top-level `verification/reports/`.
//!
//! Walls: [`theory`] depends only on maths; [`engine`], [`collision`] and
//! [`forcing`] know nothing of observables or reports; the CLI only parses
//! arguments, calls this library and prints.
//!
//! Determinism: the same scene and seed give bit-identical digests and observables
//! whatever the thread count, build profile or CPU flags: randomness comes only
//! from [`rng`], transcendental functions from `libm`, and replicas are merged in
//! replica order.

pub mod audit;
pub mod budget;
pub mod checkpoint_file;
pub mod collision;
pub mod converge;
pub mod engine;
pub mod error;
pub mod forcing;
pub mod geometry;
pub mod golden;
pub mod observe;
pub mod output;
pub mod particles;
pub mod report;
pub mod rng;
pub mod run;
pub mod scene;
pub mod shard;
pub mod special;
pub mod studies;
pub mod theory;
pub mod units;

pub use error::InputError;
pub use report::Report;
pub use scene::Scene;
