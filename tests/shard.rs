//! Sharded jobs as a user runs them: `--shard K/N` for run, audit, plot --sweep,
//! converge and report (in rounds), then `granular merge`, give exactly what one process gives (digests,
//! observables, errors, histograms, verdicts; wall times aside), whatever N and
//! thread count; a missing, duplicated, foreign, corrupted or other-build part is
//! refused with exit 2 and a message naming the files; a stopped replica is
//! reported by the merge as one process reports it. The real Slurm cluster and GNU
//! parallel are exercised by .ci/cluster.

use std::path::{Path, PathBuf};

mod common;
use common::granular;

fn scratch(name: &str) -> PathBuf {
    common::scratch("shard", name)
}

fn ok(o: &std::process::Output) -> String {
    assert!(o.status.success(), "status {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_str(&ok(o)).expect("JSON on stdout")
}

const RUN: [&str; 6] = ["run", "scenes/rrc-correlated.toml", "--set", "replicas=5", "--set", "sampling.samples=40"];

fn shards(args: &[&str], n: usize, out: &Path, threads: &str) {
    for k in 0..n {
        let shard = format!("{k}/{n}");
        ok(&granular(&[args, &["--shard", &shard, "--out", out.to_str().unwrap(), "--threads", threads]].concat()));
    }
}

/// The fields of a run report that one process fixes (not its wall time).
fn run_fields(v: &serde_json::Value) -> Vec<serde_json::Value> {
    ["digest", "replica_digests", "collisions", "observables", "not_measured", "theory", "histograms", "tails", "trajectory"].iter().map(|k| v[k].clone()).collect()
}

#[test]
fn sharded_run_merges_to_the_single_process_report() {
    let single = json(&granular(&[&RUN[..], &["--json"]].concat()));
    for (n, threads) in [(1, "2"), (2, "1"), (3, "2"), (5, "1"), (7, "1")] {
        let dir = scratch(&format!("run-{n}"));
        shards(&RUN, n, &dir, threads);
        let merged = json(&granular(&["merge", dir.to_str().unwrap(), "--json"]));
        assert_eq!(run_fields(&merged), run_fields(&single), "N = {n}");
        println!("N = {n} shards ({threads} threads each): digest {} as one process", merged["digest"]);
    }
    // --out writes report.json and summary.txt as `run --out` does.
    let dir = scratch("run-out");
    shards(&RUN, 2, &dir.join("parts"), "1");
    ok(&granular(&["merge", dir.join("parts").to_str().unwrap(), "--out", dir.join("merged").to_str().unwrap()]));
    let written: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("merged/report.json")).unwrap()).unwrap();
    assert_eq!(run_fields(&written), run_fields(&single));
    assert!(dir.join("merged/summary.txt").is_file());
}

#[test]
fn sharded_audit_sweep_and_converge_merge_to_the_single_process_results() {
    // An audit subset: shared runs, a sweep and three readings, two stages (the
    // shards run every stage the merge may take).
    let audit = ["audit", "--only", "4", "--only", "11", "--stages", "2"];
    let dir = scratch("audit");
    let single = json(&granular(&[&audit[..], &["--json", "--out", dir.join("single").to_str().unwrap()]].concat()));
    shards(&audit, 3, &dir.join("parts"), "1");
    let merged = json(&granular(&["merge", dir.join("parts").to_str().unwrap(), "--json", "--out", dir.join("merged").to_str().unwrap()]));
    let strip = |v: &serde_json::Value| -> Vec<serde_json::Value> {
        v["claims"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                let mut c = c.clone();
                c["wall_seconds"] = 0.into();
                c["decided_after_seconds"] = 0.into();
                for k in c["checks"].as_array_mut().unwrap() {
                    k["decided_after_seconds"] = 0.into();
                    for r in k["runs"].as_array_mut().unwrap() {
                        r["wall_seconds"] = 0.into();
                    }
                    for s in k["stages"].as_array_mut().unwrap() {
                        s["seconds"] = 0.into();
                    }
                }
                c
            })
            .collect()
    };
    assert_eq!(strip(&merged), strip(&single));
    assert_eq!(merged["claims_dir"], single["claims_dir"]);
    for f in merged["claims"][1]["figures"].as_array().unwrap() {
        assert!(dir.join("merged").join(f.as_str().unwrap()).is_file(), "{f}");
    }
    println!("audit --only 4 --only 11 in 3 shards: {:?}", merged["claims"].as_array().unwrap().iter().map(|c| c["verdict"].clone()).collect::<Vec<_>>());

    // plot --sweep: the same figures (the SVG text is a function of the reports).
    let sweep = ["plot", "scenes/thermostat-2d.toml", "--sweep", "collision.alpha=0.6,0.9", "--set", "replicas=3", "--set", "sampling.samples=30"];
    let one = dir.join("sweep-one");
    ok(&granular(&[&sweep[..], &["--out", one.to_str().unwrap()]].concat()));
    shards(&sweep, 4, &dir.join("sweep-parts"), "1");
    let two = dir.join("sweep-merged");
    ok(&granular(&["merge", dir.join("sweep-parts").to_str().unwrap(), "--out", two.to_str().unwrap()]));
    for f in ["pcx-log.svg", "pcx-linear.svg"] {
        assert_eq!(std::fs::read(one.join(f)).unwrap(), std::fs::read(two.join(f)).unwrap(), "{f}");
    }

    // converge: the same rungs' values and errors.
    let conv = ["converge", "scenes/thermostat-2d.toml", "--observable", "a2", "--rungs", "3", "--set", "replicas=2", "--set", "sampling.samples=40"];
    let single = json(&granular(&[&conv[..], &["--json"]].concat()));
    shards(&conv, 2, &dir.join("conv-parts"), "1");
    let merged = json(&granular(&["merge", dir.join("conv-parts").to_str().unwrap(), "--json"]));
    let values = |v: &serde_json::Value| v["rungs"].as_array().unwrap().iter().map(|r| (r["value"].clone(), r["stderr"].clone(), r["particles"].clone())).collect::<Vec<_>>();
    assert_eq!(values(&merged), values(&single));
    assert_eq!(merged["extrapolation"], single["extrapolation"]);
}

/// Bad parts and bad --shard values: exit 2, one line naming what is wrong, no output.
#[test]
fn bad_parts_are_refused() {
    let dir = scratch("bad");
    let a = dir.join("a");
    shards(&RUN, 3, &a, "1");
    let part = |k: usize| a.join(format!("part-{k:05}-of-00003.granular"));
    let other = dir.join("other");
    shards(&["run", "scenes/thermostat-2d.toml", "--set", "replicas=3", "--set", "sampling.samples=20"], 3, &other, "1");
    let resharded = dir.join("four");
    shards(&RUN, 4, &resharded, "1");
    let corrupt = dir.join("corrupt.granular");
    let mut bytes = std::fs::read(part(1)).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 1;
    std::fs::write(&corrupt, &bytes).unwrap();
    let truncated = dir.join("truncated.granular");
    std::fs::write(&truncated, &std::fs::read(part(1)).unwrap()[..100]).unwrap();
    // Another build: the header's stream version changed, the checksum made right.
    let foreign_build = dir.join("build.granular");
    std::fs::write(&foreign_build, rewrite_header(&std::fs::read(part(2)).unwrap(), "\"stream_version\":", "\"stream_version\":9")).unwrap();
    let p = |x: &Path| x.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![p(&part(0)), p(&part(1))], "missing units: scene 0"),
        (vec![p(&part(0)), p(&part(1)), p(&part(2)), p(&part(2))], "overlapping parts"),
        (vec![p(&part(0)), p(&part(1)), p(&part(2)), p(&resharded.join("part-00000-of-00004.granular"))], "overlapping parts"),
        (vec![p(&part(0)), p(&other.join("part-00001-of-00003.granular"))], "another job"),
        (vec![p(&part(0)), p(&corrupt), p(&part(2))], "checksum mismatch"),
        (vec![p(&part(0)), p(&truncated), p(&part(2))], "corrupt"),
        (vec![p(&part(0)), p(&part(1)), p(&foreign_build)], "another build"),
        (vec![p(&dir.join("nothing.granular"))], "cannot read the part file"),
        (vec![p(&dir.join("empty-dir"))], "no part files"),
    ];
    std::fs::create_dir_all(dir.join("empty-dir")).unwrap();
    for (args, message) in &cases {
        let out = dir.join("merged");
        let mut all = vec!["merge".to_string()];
        all.extend(args.iter().cloned());
        all.extend(["--out".into(), p(&out)]);
        let o = granular(&all.iter().map(String::as_str).collect::<Vec<_>>());
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{}", err.trim());
        assert_eq!(o.status.code(), Some(2), "{message}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(message) || (*message == "corrupt" && (err.contains("too short") || err.contains("checksum"))), "expected `{message}` in: {err}");
        assert!(!out.exists(), "output written for bad parts");
    }
    // The missing units are listed by scene and replica.
    let o = granular(&["merge", &p(&part(0)), &p(&part(1))]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("replicas") && err.contains("shards 0/3, 1/3") && err.contains("rerun --shard 2/3"), "{err}");
    // Bad --shard values and a shard without --out.
    for (shard, message) in [("3/3", "0 ≤ K < N"), ("1", "expected K/N"), ("0/0", "expected K/N"), ("a/2", "expected K/N"), ("2/1", "0 ≤ K < N")] {
        let o = granular(&[&RUN[..], &["--shard", shard, "--out", &p(&dir.join("x"))]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{shard}: {err}");
        assert!(err.contains(message), "{shard}: {err}");
    }
    let o = granular(&[&RUN[..], &["--shard", "0/2"]].concat());
    assert!(o.status.code() == Some(2) && String::from_utf8_lossy(&o.stderr).contains("needs --out"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!dir.join("x").exists());
}

/// A replica that stops (multiplicative driving with 2δ ≥ 3 runs away) fails its
/// scene in the merge with the message one process gives, exit 3.
#[test]
fn a_stopped_replica_is_reported_by_the_merge() {
    let dir = scratch("stopped");
    let scene = dir.join("runaway.toml");
    std::fs::write(
        &scene,
        "dimension = 2\nparticles = 400\nreplicas = 3\n[collision]\nrule = \"constant\"\nalpha = 0.9\n[forcing]\nkind = \"multiplicative\"\nstrength = 1.0\ndelta = 1.5\n[sampling]\nwarmup = 0.05\nsamples = 400\ninterval = 0.05\n",
    )
    .unwrap();
    let single = granular(&["run", scene.to_str().unwrap(), "--json"]);
    assert_eq!(single.status.code(), Some(3));
    let parts = dir.join("parts");
    for k in 0..3 {
        let shard = format!("{k}/3");
        let o = granular(&["run", scene.to_str().unwrap(), "--shard", &shard, "--out", parts.to_str().unwrap()]);
        assert!(o.status.success(), "a shard records a stop in its part: {}", String::from_utf8_lossy(&o.stderr));
    }
    let merged = granular(&["merge", parts.to_str().unwrap(), "--json"]);
    let err = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).trim().to_string();
    println!("single: {}\nmerged: {}", err(&single), err(&merged));
    // The same stop (the lowest replica that stopped, its numbers), the same status,
    // and the same partial report on the snapshots every replica reached.
    assert_eq!(merged.status.code(), Some(3));
    assert_eq!(err(&merged), err(&single));
    let (a, b): (serde_json::Value, serde_json::Value) = (serde_json::from_slice(&single.stdout).unwrap(), serde_json::from_slice(&merged.stdout).unwrap());
    assert_eq!(run_fields(&a), run_fields(&b));
    assert_eq!(a["diagnostics"]["warnings"], b["diagnostics"]["warnings"]);
    assert!(a["diagnostics"]["warnings"].to_string().contains("stopped early"), "{}", a["diagnostics"]);
}

/// Replaces the header's field `key` value (up to the next comma) by `with`, and
/// recomputes the checksum: a well-formed part of another build.
fn rewrite_header(bytes: &[u8], key: &str, with: &str) -> Vec<u8> {
    let magic = 14;
    let len = u64::from_le_bytes(bytes[magic..magic + 8].try_into().unwrap()) as usize;
    let header = String::from_utf8(bytes[magic + 8..magic + 8 + len].to_vec()).unwrap();
    let at = header.find(key).unwrap();
    let end = at + header[at..].find(',').unwrap();
    let header = format!("{}{with}{}", &header[..at], &header[end..]);
    let mut out = bytes[..magic].to_vec();
    out.extend_from_slice(&(header.len() as u64).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&bytes[magic + 8 + len..bytes.len() - 8]);
    let mut h = granular::engine::checkpoint::Fnv::new();
    h.bytes(&out);
    out.extend_from_slice(&h.0.to_le_bytes());
    out
}

/// A study run in rounds (`studies::lab`), as `granular report --shard` and
/// `granular merge` run it, gives what it gives in one process. The toy study has
/// two stages: three independent scenes, then one whose α depends on their
/// measured temperatures (as `report rrc` runs at the measured R*), and a piece of
/// local work; it "writes" the digests and the temperatures it read.
#[test]
fn a_study_in_rounds_gives_the_single_process_result() {
    use granular::shard::{self, Job, Part, Shard};
    use granular::studies::lab::{self, Halt, Lab};
    use granular::studies::{thermostat_scene, Budget};
    use std::cell::RefCell;

    let written = RefCell::new(String::new());
    let tiny = |alpha: f64, seed: u64| {
        let mut s = thermostat_scene(2, alpha, 200, 3, 10, seed);
        s.sampling.warmup = 5.0;
        s
    };
    let study = |lab: &mut Lab| -> Result<(), Halt> {
        let first: Vec<_> = [(0.5, 1), (0.7, 2), (0.9, 3)].iter().map(|&(a, s)| tiny(a, s)).collect();
        let reports = lab.runs(&first)?;
        let t: f64 = reports.iter().map(|r| r.observables["temperature"].mean).sum();
        // α of the second stage from the first stage's results: its scene exists
        // only once they are known.
        let alpha = 0.3 + 0.6 * (t.fract());
        let second = lab.run(&tiny(alpha, 4))?;
        let local = lab.local(|| 42)?;
        lab.ready_to_write()?;
        let mut w = written.borrow_mut();
        w.clear();
        for r in reports.iter().chain([&second]) {
            w.push_str(&format!("{} {:?} {:.17e}\n", r.digest, r.replica_digests, r.observables["temperature"].mean));
        }
        w.push_str(&format!("α = {alpha:.17e}, local {local}\n"));
        Ok(())
    };

    study(&mut Lab::here(&|_| {})).unwrap();
    let single = written.borrow().clone();
    for n in [1, 2, 5] {
        let mut rounds: Vec<granular::shard::Merged> = Vec::new();
        let mut parts_of_rounds = Vec::new();
        loop {
            let (_, wanted) = lab::replay_rounds(std::mem::take(&mut rounds), &study).unwrap();
            if wanted.is_empty() {
                break;
            }
            let round = parts_of_rounds.len();
            let parts: Vec<(String, Part)> = (0..n)
                .map(|k| {
                    let job = Job::Report { which: "toy".into(), budget: Budget::Quick, round };
                    let p = shard::run_shard(job, &wanted, Shard { index: k, count: n }, &|_| {}).unwrap();
                    (format!("shard {k}"), p)
                })
                .collect();
            assert!(Part::complete(&parts));
            // A round without one of its shards is incomplete (when that shard has units).
            if n > 1 && !parts[0].1.header.units.is_empty() {
                assert!(!Part::complete(&parts[1..]));
                assert!(shard::merge_read(parts[1..].to_vec()).is_err());
            }
            parts_of_rounds.push(parts);
            rounds = parts_of_rounds.iter().map(|p| shard::merge_read(p.clone()).unwrap()).collect();
        }
        assert_eq!(parts_of_rounds.len(), 2, "two stages, two rounds");
        let merged: Vec<_> = parts_of_rounds.iter().map(|p| shard::merge_read(p.clone()).unwrap()).collect();
        let (known, wanted) = lab::replay_rounds(merged, &study).unwrap();
        assert!(wanted.is_empty());
        study(&mut Lab::replay(&known, false)).unwrap();
        assert_eq!(*written.borrow(), single, "N = {n}");
        println!("N = {n}: two rounds, the single process's output:\n{single}");
        // The rounds replayed out of order do not pass for the job.
        let swapped: Vec<_> = parts_of_rounds.iter().rev().map(|p| shard::merge_read(p.clone()).unwrap()).collect();
        assert!(lab::replay_rounds(swapped, &study).is_err());
    }
}

/// `granular report rrc --shard K/N` in rounds (rrc runs at its measured R*, so it
/// takes two), then `granular merge`: the report and figures of one process (the
/// command line it names and its wall time aside). A round with a shard missing is
/// refused, as is a merge before the last round; a shard after the last round does
/// nothing.
#[test]
fn sharded_report_in_rounds_is_the_single_process_report() {
    let dir = scratch("report");
    let (single, parts, merged) = (dir.join("single"), dir.join("parts"), dir.join("merged"));
    ok(&granular(&["report", "rrc", "--out", single.to_str().unwrap()]));
    let shard = |k: usize| granular(&["report", "rrc", "--shard", &format!("{k}/2"), "--out", parts.to_str().unwrap(), "--threads", "1"]);
    ok(&shard(0));
    // Round 0 without shard 1: the merge names it.
    let early = granular(&["merge", parts.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(early.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&early.stderr).contains("--shard 1/2"), "{}", String::from_utf8_lossy(&early.stderr));
    ok(&shard(1));
    // Round 0 complete, round 1 not run: the merge says so.
    let between = granular(&["merge", parts.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(between.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&between.stderr).contains("round 1"), "{}", String::from_utf8_lossy(&between.stderr));
    assert!(!merged.join("rrc.md").exists(), "no partial report");
    ok(&shard(1));
    ok(&shard(0));
    assert!(ok(&shard(0)).contains("every scene has run (2 rounds)"));
    ok(&granular(&["merge", parts.to_str().unwrap(), "--out", merged.to_str().unwrap()]));
    let text = |d: &Path| -> String {
        std::fs::read_to_string(d.join("rrc.md")).unwrap().lines().filter(|l| !l.starts_with("Regenerate with") && !l.starts_with("Total wall time")).collect::<Vec<_>>().join("\n")
    };
    assert_eq!(text(&merged), text(&single));
    for figure in ["rrc-mu.svg", "rrc-pcx.svg", "rrc-pcx-linear.svg"] {
        assert_eq!(std::fs::read(merged.join(figure)).unwrap(), std::fs::read(single.join(figure)).unwrap(), "{figure}");
    }
    let rounds: Vec<String> = std::fs::read_dir(&parts).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).filter(|n| n.ends_with(".granular")).collect();
    assert_eq!(rounds.len(), 4, "two rounds of two parts: {rounds:?}");
}
