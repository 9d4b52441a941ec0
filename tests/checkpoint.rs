//! Checkpoint/resume from the command line: a run interrupted by SIGINT or SIGTERM
//! saves its state and exits 130/143, one killed by SIGKILL loses at most one
//! interval, and `--resume` gives a report bit-identical to an uninterrupted run.
//! Broken, foreign or truncated checkpoints are refused with exit 2.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

mod common;
use common::granular;

/// Long enough (several seconds on 2 cores) to be interrupted in the middle.
const SCENE: &str = r#"
name = "checkpoint test"
dimension = 2
particles = 40000
replicas = 3
seed = 17
[collision]
rule = "constant"
alpha = 0.7
[forcing]
kind = "white-noise"
strength = 1.0
[sampling]
warmup = 5.0
samples = 300
interval = 0.5
"#;

fn setup(name: &str) -> (PathBuf, String) {
    let dir = common::scratch("checkpoint", name);
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let scene = scene.to_str().unwrap().to_string();
    (dir, scene)
}

fn json_of(out: &std::process::Output) -> serde_json::Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_granular")).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

/// Waits until the checkpoint file has been rewritten at least once after the first
/// write (the run is under way), then a little more.
fn wait_for_progress(file: &Path) {
    let begin = Instant::now();
    let mut first = None;
    while begin.elapsed() < Duration::from_secs(60) {
        if let Ok(m) = std::fs::metadata(file).and_then(|m| m.modified()) {
            match first {
                None => first = Some(m),
                Some(f) if m > f => return,
                _ => {}
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    panic!("the checkpoint {} was never rewritten", file.display());
}

/// The observables, histograms and digests of two reports agree bit for bit.
fn assert_same(a: &serde_json::Value, b: &serde_json::Value) {
    assert_eq!(a["digest"], b["digest"]);
    assert_eq!(a["replica_digests"], b["replica_digests"]);
    assert_eq!(a["observables"], b["observables"]);
    assert_eq!(a["histograms"], b["histograms"]);
    assert_eq!(a["collisions"], b["collisions"]);
}

fn interrupted_then_resumed(signal: &str, status: i32) {
    let (dir, scene) = setup(signal);
    let whole = json_of(&granular(&["run", &scene, "--json"]));
    let file = dir.join("run.ckpt");
    let f = file.to_str().unwrap();
    let child = start(&["run", &scene, "--checkpoint", f, "--every", "0.3", "--json"]);
    wait_for_progress(&file);
    assert!(Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{signal}: status {:?}, stderr {stderr}", out.status.code());
    assert_eq!(out.status.code(), Some(status), "{stderr}");
    assert!(stderr.contains("interrupted"));
    let resumed = json_of(&granular(&["run", "--resume", f, "--json"]));
    println!("digest uninterrupted {} resumed {}", whole["digest"], resumed["digest"]);
    assert_same(&whole, &resumed);
}

#[test]
fn sigint_saves_and_resume_is_bit_identical() {
    interrupted_then_resumed("-INT", 130);
}

#[test]
fn sigterm_saves_and_resume_is_bit_identical() {
    interrupted_then_resumed("-TERM", 143);
}

/// SIGKILL cannot be caught: the last periodic checkpoint is at most about one
/// interval old when the process dies, and resuming from it still reproduces the
/// uninterrupted run.
#[test]
fn sigkill_loses_at_most_one_interval() {
    let (dir, scene) = setup("kill");
    let whole = json_of(&granular(&["run", &scene, "--json"]));
    let file = dir.join("run.ckpt");
    let f = file.to_str().unwrap();
    let every = 0.5;
    let mut child = start(&["run", &scene, "--checkpoint", f, "--every", &every.to_string(), "--json"]);
    wait_for_progress(&file);
    std::thread::sleep(Duration::from_millis(1200));
    child.kill().unwrap();
    let killed_at = SystemTime::now();
    child.wait().unwrap();
    let age = killed_at.duration_since(std::fs::metadata(&file).unwrap().modified().unwrap()).unwrap().as_secs_f64();
    println!("the checkpoint was {age:.2} s old when the run was killed (interval {every} s)");
    // One interval, plus one chunk of collisions and the write itself.
    assert!(age <= every + 0.5, "{age}");
    let resumed = json_of(&granular(&["run", "--resume", f, "--json"]));
    assert_same(&whole, &resumed);
}

/// Truncated, altered, foreign and missing checkpoints, and a fresh run that would
/// overwrite one: exit 2, one line naming the file, nothing written.
#[test]
fn bad_checkpoints_are_refused() {
    let (dir, scene) = setup("bad");
    let file = dir.join("ok.ckpt");
    let f = file.to_str().unwrap();
    // A completed run leaves its final checkpoint; resuming it reproduces the report.
    let whole = json_of(&granular(&["run", &scene, "--set", "sampling.samples=10", "--checkpoint", f, "--json"]));
    let again = json_of(&granular(&["run", "--resume", f, "--json"]));
    assert_same(&whole, &again);
    let bytes = std::fs::read(&file).unwrap();
    let truncated = dir.join("truncated.ckpt");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let altered = dir.join("altered.ckpt");
    let mut b = bytes.clone();
    let k = b.len() / 3;
    b[k] ^= 1;
    std::fs::write(&altered, &b).unwrap();
    let other = dir.join("other.toml");
    std::fs::write(&other, SCENE.replace("alpha = 0.7", "alpha = 0.6")).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["run".into(), "--resume".into(), truncated.display().to_string()], "truncated"),
        (vec!["run".into(), "--resume".into(), altered.display().to_string()], "altered"),
        (vec!["run".into(), other.display().to_string(), "--resume".into(), f.into()], "another scene"),
        (vec!["run".into(), scene.clone(), "--set".into(), "sampling.samples=10".into(), "--set".into(), "seed=2".into(), "--resume".into(), f.into()], "another seed"),
        (vec!["run".into(), "--resume".into(), dir.join("missing.ckpt").display().to_string()], "missing"),
        (vec!["run".into(), "--resume".into(), scene.clone()], "not a checkpoint"),
        (vec!["run".into(), scene.clone(), "--checkpoint".into(), "/nonexistent/dir/x.ckpt".into()], "unwritable"),
        (vec!["run".into(), scene.clone(), "--checkpoint".into(), f.into(), "--every".into(), "0".into()], "interval 0"),
        (vec!["run".into(), scene.clone(), "--checkpoint".into(), dir.join("new.ckpt").display().to_string(), "--every".into(), "1e20".into()], "interval 1e20"),
        (vec!["run".into(), scene.clone(), "--checkpoint".into(), f.into()], "a fresh run onto an existing checkpoint"),
    ];
    for (args, label) in cases {
        let out_dir = dir.join("out");
        let mut args = args;
        args.extend(["--out".into(), out_dir.display().to_string()]);
        let refs: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let o = granular(&refs);
        let stderr = String::from_utf8_lossy(&o.stderr);
        println!("{label}: status {:?}: {}", o.status.code(), stderr.trim());
        assert_eq!(o.status.code(), Some(2), "{label}");
        assert_eq!(stderr.trim().lines().count(), 1, "{label}");
        assert!(!out_dir.join("report.json").exists(), "{label}");
    }
}

/// A full disk: `--out` and `--checkpoint` on a 8 KiB tmpfs. The report cannot be
/// written: exit 2, one line, and no partial file; a checkpoint that cannot be
/// rewritten leaves the previous complete one. Needs root to mount a tmpfs (as in
/// CI); elsewhere it says so and checks nothing.
#[test]
fn full_disk_leaves_no_partial_file() {
    let (dir, scene) = setup("full");
    let mount = dir.join("tiny");
    std::fs::create_dir_all(&mount).unwrap();
    let m = mount.to_str().unwrap();
    let mounted = Command::new("mount").args(["-t", "tmpfs", "-o", "size=8k", "tmpfs", m]).stderr(Stdio::null()).status();
    if !mounted.is_ok_and(|s| s.success()) {
        println!("skipped: cannot mount a tmpfs here (not root?); the atomic writes are still covered by the other tests");
        return;
    }
    let result = std::panic::catch_unwind(|| {
        let out = mount.join("out");
        let o = granular(&["run", &scene, "--set", "sampling.samples=10", "--set", "particles=2000", "--out", out.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        println!("--out on a full disk: status {:?}: {}", o.status.code(), stderr.trim());
        assert_eq!(o.status.code(), Some(2));
        assert_eq!(stderr.trim().lines().count(), 1);
        assert!(stderr.contains("No space left"));
        assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "a partial file was left");
        let ckpt = mount.join("run.ckpt");
        let o = granular(&["run", &scene, "--set", "sampling.samples=10", "--set", "particles=2000", "--checkpoint", ckpt.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        println!("--checkpoint on a full disk: status {:?}: {}", o.status.code(), stderr.trim());
        assert_eq!(o.status.code(), Some(2));
        assert!(o.stdout.starts_with(b"checkpoint test"), "the report is still printed");
        // What is there is a complete earlier checkpoint, or nothing.
        if ckpt.exists() {
            let again = granular(&["run", "--resume", ckpt.to_str().unwrap(), "--checkpoint", dir.join("elsewhere.ckpt").to_str().unwrap()]);
            assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
        }
        let leftovers: Vec<_> = std::fs::read_dir(&mount).unwrap().map(|e| e.unwrap().file_name()).filter(|n| n.to_string_lossy().contains(".tmp")).collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    });
    let _ = Command::new("umount").arg(m).status();
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}
