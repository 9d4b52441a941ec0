//! Hostile input: every shipped scene and claim file mutated at random (keys dropped,
//! duplicated, renamed, retyped; numbers replaced by NaN, ±inf, 1e308, −0, huge
//! integers; strings by unicode and 10⁶-character values; files truncated). The
//! property: no panic, exit status 0 or 2 (3 for a valid scene whose run cannot go
//! on), on 2 a single line naming the file, and no file written.
//!
//! The 400 cases are drawn from a fixed stream, so CI is deterministic; set
//! GRANULAR_FUZZ_SEED to another number to explore other mutants. A failure prints
//! the case's seed, and `mutate(text, seed)` rebuilds the same file from it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

mod common;
use common::granular;

/// Values a number or string may become.
const HOSTILE: &[&str] = &[
    "nan", "inf", "-inf", "+inf", "1e308", "-1e308", "-0.0", "0", "-1", "9223372036854775807", "-9223372036854775808",
    "1e-320", "4.9e-324", "\"\"", "\"Ω≈ç√∫˜µ≤≥÷ 😀 \\u0000\"", "true", "[]", "[1, 2]", "{}", "{ a = 1 }", "0x10", "1_000",
    "18446744073709551616",
];

fn shipped_files() -> Vec<(PathBuf, bool)> {
    let mut files = Vec::new();
    for (dir, claim) in [("scenes", false), ("verification/claims", true)] {
        let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        v.sort();
        files.extend(v.into_iter().map(|p| (p, claim)));
    }
    files
}

/// Lines of the form `key = value` (the mutable ones), by index.
fn assignments(lines: &[String]) -> Vec<usize> {
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains('=') && t.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        })
        .map(|(k, _)| k)
        .collect()
}

/// One or two random mutations of `text`, all determined by `seed`.
fn mutate(text: &str, seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..rng.random_range(1..=2) {
        let targets = assignments(&lines);
        if targets.is_empty() {
            break;
        }
        let k = targets[rng.random_range(0..targets.len())];
        let (key, value) = {
            let (a, b) = lines[k].split_once('=').unwrap();
            (a.trim().to_string(), b.trim().to_string())
        };
        match rng.random_range(0..8) {
            0 => {
                lines.remove(k);
            }
            1 => {
                let copy = lines[k].clone();
                lines.insert(k, copy);
            }
            2 => lines[k] = format!("{key}{} = {value}", ["x", "_", "Ü", "2"][rng.random_range(0..4)]),
            3 | 4 => lines[k] = format!("{key} = {}", HOSTILE[rng.random_range(0..HOSTILE.len())]),
            5 => lines[k] = format!("{key} = \"{}\"", "ẞ".repeat(rng.random_range(1..=1_000_000))),
            6 => lines[k] = format!("{key} = {}", value.replace(|c: char| c.is_ascii_digit(), &rng.random_range(0..10).to_string())),
            _ => {
                // Truncate the whole file at a random character.
                let joined = lines.join("\n");
                let cut = rng.random_range(0..=joined.chars().count());
                return joined.chars().take(cut).collect();
            }
        }
    }
    lines.join("\n")
}

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = walk(dir);
    v.sort();
    v
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.flat_map(|e| {
                let p = e.unwrap().path();
                if p.is_dir() {
                    walk(&p)
                } else {
                    vec![p]
                }
            })
            .collect()
        })
        .unwrap_or_default()
}

/// How many cases ended with each (command, exit status): printed, so that a run
/// shows the mutants reached both the errors and the runs.
static TALLY: std::sync::Mutex<std::collections::BTreeMap<(&'static str, i32), usize>> = std::sync::Mutex::new(std::collections::BTreeMap::new());

/// The property for one case; `Err` says what broke.
fn case(seed: u64, pick: usize) -> Result<(), String> {
    let files = shipped_files();
    let (original, claim) = &files[pick % files.len()];
    let text = std::fs::read_to_string(original).unwrap();
    let mutated = mutate(&text, seed);
    let dir = common::scratch("hostile", &format!("{seed:016x}"));
    let file = dir.join(original.file_name().unwrap());
    std::fs::write(&file, &mutated).unwrap();
    let f = file.to_str().unwrap();
    let mut outputs = Vec::new();
    let check = if *claim { granular(&["check", "--claim", f]) } else { granular(&["check", f]) };
    outputs.push(("check", check.clone()));
    if !*claim && check.status.success() {
        // A valid mutant also runs, at a tiny budget, with an --out directory.
        let out = dir.join("out");
        let small = ["particles=200", "replicas=1", "sampling.warmup=0.5", "sampling.samples=3", "sampling.interval=0.5"];
        let mut args = vec!["run", f, "--threads", "1", "--out", out.to_str().unwrap()];
        for s in &small {
            args.extend(["--set", s]);
        }
        outputs.push(("run", granular(&args)));
    }
    for (what, o) in &outputs {
        *TALLY.lock().unwrap().entry((what, o.status.code().unwrap_or(-1))).or_default() += 1;
        let stderr = String::from_utf8_lossy(&o.stderr);
        let label = format!("{what} {} mutated with seed {seed:#x}", original.display());
        match o.status.code() {
            Some(0) => {}
            Some(2) | Some(3) => {
                let lines: Vec<&str> = stderr.trim().lines().collect();
                if lines.len() != 1 {
                    return Err(format!("{label}: {} lines on stderr: {stderr}", lines.len()));
                }
                if !lines[0].starts_with("error: ") || (o.status.code() == Some(2) && !lines[0].contains(f)) {
                    return Err(format!("{label}: the message does not name the file: {stderr}"));
                }
                let written: Vec<PathBuf> = files_in(&dir).into_iter().filter(|p| p != &file).collect();
                if o.status.code() == Some(2) && !written.is_empty() {
                    return Err(format!("{label}: exit 2 but files were written: {written:?}"));
                }
            }
            other => return Err(format!("{label}: exit status {other:?} (a panic is 101): {stderr}")),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

#[test]
fn mutated_scenes_and_claims_never_panic() {
    let stream = std::env::var("GRANULAR_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(20261216u64);
    println!("cases from GRANULAR_FUZZ_SEED = {stream}");
    let mut rng = ChaCha8Rng::seed_from_u64(stream);
    for _ in 0..400 {
        let (seed, pick) = (rng.random::<u64>(), rng.random::<u64>() as usize);
        if let Err(e) = case(seed, pick) {
            panic!("{e}");
        }
    }
    let tally = TALLY.lock().unwrap();
    println!("(command, exit status) → cases: {tally:?}");
    // Both outcomes must occur, or the mutations test nothing.
    assert!(tally.get(&("check", 0)).is_some() && tally.get(&("check", 2)).is_some() && tally.get(&("run", 0)).is_some());
}

/// Every shipped file itself is valid (so that the mutants start from good input).
#[test]
fn shipped_files_are_valid() {
    for (file, claim) in shipped_files() {
        let f = file.to_str().unwrap();
        let o = if claim { granular(&["check", "--claim", f]) } else { granular(&["check", f]) };
        assert!(o.status.success(), "{f}: {}", String::from_utf8_lossy(&o.stderr));
    }
}
