//! The checkpoint file of `granular run --checkpoint`: the scene, the build's random
//! stream version, and the latest saved state of every replica, with a checksum.
//!
//! Layout (all integers little-endian):
//!
//! ```text
//! "granular checkpoint\n"     magic, 20 bytes
//! u64 header length, header   JSON: format, stream version, crate version, scene, base directory
//! u64 states length, states   bincode of Vec<ReplicaState> (f64 as raw bits: exact)
//! u64 FNV-1a 64 of every byte before it
//! ```
//!
//! Part files of sharded jobs use the same framing ([`frame`], [`unframe`]).
//!
//! A file is written whole to a temporary and renamed (`output::write_atomic`), so a
//! crash leaves the previous checkpoint intact. Reading refuses, with one line
//! naming the file, a wrong magic, a bad checksum (truncated or altered), another
//! format or stream version, or a scene that differs from the one given.

use crate::engine::checkpoint::Fnv;
use crate::error::InputError;
use crate::run::ReplicaState;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::Path;

const MAGIC: &[u8; 20] = b"granular checkpoint\n";

/// Version of this file layout.
pub const FORMAT: u32 = 3;

/// The framing shared by checkpoints and part files (`shard.rs`): magic bytes, then
/// the header and the states, each after its u64 length, then the FNV-1a 64 of all
/// bytes before it.
pub fn frame(magic: &[u8], header: &[u8], states: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(magic.len() + 24 + header.len() + states.len());
    out.extend_from_slice(magic);
    for section in [header, states] {
        out.extend_from_slice(&(section.len() as u64).to_le_bytes());
        out.extend_from_slice(section);
    }
    let mut h = Fnv::new();
    h.bytes(&out);
    out.extend_from_slice(&h.0.to_le_bytes());
    out
}

/// The header and states sections of a framed file, checked: magic, checksum,
/// section lengths, nothing after the last section. `what` names the kind of file
/// and `remedy` what to do about a corrupted one, in the one-line errors.
pub fn unframe<'a>(bytes: &'a [u8], magic: &[u8], source: &str, what: &str, remedy: &str) -> Result<(&'a [u8], &'a [u8]), InputError> {
    let bad = |why: String| InputError::new(source, "", why);
    if bytes.len() < magic.len() + 24 || &bytes[..magic.len()] != magic {
        return Err(bad(format!("not a granular {what} (wrong magic bytes or too short)")));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut h = Fnv::new();
    h.bytes(body);
    if h.0.to_le_bytes() != sum {
        return Err(bad(format!("checksum mismatch: the file is truncated or corrupted; {remedy}")));
    }
    let mut at = magic.len();
    let mut section = || -> Result<&'a [u8], InputError> {
        let len = body.get(at..at + 8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")) as usize);
        let slice = len.and_then(|len| body.get(at + 8..(at + 8).checked_add(len)?));
        let slice = slice.ok_or_else(|| bad("inconsistent section lengths".into()))?;
        at += 8 + slice.len();
        Ok(slice)
    };
    let (header, states) = (section()?, section()?);
    if at != body.len() {
        return Err(bad("bytes after the last section".into()));
    }
    Ok((header, states))
}

#[derive(Serialize, Deserialize)]
struct Header {
    format: u32,
    stream_version: u32,
    crate_version: String,
    scene: Scene,
    base_dir: String,
}

/// A run's saved state: its scene and the replicas saved so far (replicas not in the
/// list have not started).
#[derive(Clone, Debug, PartialEq)]
pub struct RunCheckpoint {
    pub scene: Scene,
    pub replicas: Vec<ReplicaState>,
}

impl RunCheckpoint {
    pub fn to_bytes(&self) -> Vec<u8> {
        let header = Header {
            format: FORMAT,
            stream_version: crate::rng::STREAM_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            scene: self.scene.clone(),
            base_dir: self.scene.base_dir.display().to_string(),
        };
        let header = serde_json::to_vec(&header).expect("a scene serialises");
        let states = bincode::serialize(&self.replicas).expect("replica states serialise");
        frame(MAGIC, &header, &states)
    }

    /// Parses a checkpoint; `source` names the file in errors.
    pub fn from_bytes(bytes: &[u8], source: &str) -> Result<Self, InputError> {
        let bad = |why: String| InputError::new(source, "", why);
        let (header, states) = unframe(bytes, MAGIC, source, "checkpoint", "resume from an intact copy or start again")?;
        let header: Header = serde_json::from_slice(header).map_err(|e| bad(format!("unreadable header: {e}")))?;
        if header.format != FORMAT || header.stream_version != crate::rng::STREAM_VERSION {
            return Err(bad(format!(
                "written by a build with file format {} and random-stream version {} (granular {}); this build has {FORMAT} and {}: resuming would not reproduce the run",
                header.format,
                header.stream_version,
                header.crate_version,
                crate::rng::STREAM_VERSION
            )));
        }
        let replicas: Vec<ReplicaState> = bincode::deserialize(states).map_err(|e| bad(format!("unreadable replica states: {e}")))?;
        let mut scene = header.scene;
        scene.base_dir = header.base_dir.into();
        scene.validate(source)?;
        let mut seen = vec![false; scene.replicas];
        for r in &replicas {
            if r.replica >= scene.replicas || std::mem::replace(&mut seen[r.replica], true) {
                return Err(bad(format!("replica {} is out of range or saved twice", r.replica)));
            }
        }
        Ok(RunCheckpoint { scene, replicas })
    }

    pub fn read(path: &Path) -> Result<Self, InputError> {
        let source = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| InputError::new(&source, "", format!("cannot read the checkpoint: {e}")))?;
        Self::from_bytes(&bytes, &source)
    }

    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        crate::output::write_atomic(path, &self.to_bytes())
    }
}
