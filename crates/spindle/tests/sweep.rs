//! Sweeps: expansion and up-front checks, parallel runs that do not depend on the
//! number of workers or the shard, resumption, and the Parquet manifest read back.

use std::path::{Path, PathBuf};

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::simulate::{
    CaseSpec, Checkpointing, Hook, ReducedStep, Response, Resume, RunOptions, Simulation, write_outputs,
};
use spindle_dynamics::sweep::{Cell, RunConfig, Shard, Status, Sweep, merge, read_parquet, run_sweep};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spindle-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A sweep file text on the paper's outer-race case, short records.
fn grid16() -> String {
    r#"
name = "grid of 16"
base = "cases/outer-1mm.toml"
combine = "grid"
set = { duration = 0.004, decimation = 2 }

[[axes]]
field = "speed_rpm"
values = [1000.0, 3000.0]

[[axes]]
field = "defects[0].length"
values = [0.5e-3, 1.0e-3]

[[axes]]
field = "defects[0].race"
values = ["outer", "inner"]

[[axes]]
field = "defects.count"
values = [1, 2]
"#
    .to_string()
}

fn parse(text: &str) -> Result<Sweep, spindle_dynamics::Error> {
    Sweep::parse(text, "test.toml", &data())
}

fn run(s: &Sweep, out: &Path, jobs: usize, shard: Shard) -> spindle_dynamics::sweep::SweepOutcome {
    let cfg = RunConfig { jobs, shard, full: false };
    run_sweep(s, out, &Catalogue::builtin(), &cfg, &|_| {}).unwrap()
}

#[test]
fn expansion_grid_zip_random_and_stable_ids() {
    let s = parse(&grid16()).unwrap();
    assert_eq!(s.cases.len(), 16);
    // first axis slowest
    assert_eq!(s.cases[0].params[0].as_float(), Some(1000.0));
    assert_eq!(s.cases[8].params[0].as_float(), Some(3000.0));
    // defects.count replicates defects[0] at 360/count
    let c = &s.cases[1].case;
    assert_eq!(c.defects.len(), 2);
    assert!((c.defects[1].position_deg - c.defects[0].position_deg - 180.0).abs() < 1e-12);
    // ids: distinct, and the same on a second expansion
    let ids: std::collections::HashSet<_> = s.cases.iter().map(|c| c.id.clone()).collect();
    assert_eq!(ids.len(), 16);
    let again = parse(&grid16()).unwrap();
    assert!(s.cases.iter().zip(&again.cases).all(|(a, b)| a.id == b.id));
    assert_eq!(s.hash, again.hash);

    let zip =
        grid16().replace("combine = \"grid\"", "combine = \"zip\"").replace("values = [1, 2]", "values = [1, 2, 3]");
    let e = parse(&zip).unwrap_err().to_string();
    assert!(e.contains("equal-length"), "{e}");

    let random = r#"
base = "cases/outer-1mm.toml"
combine = "random"
samples = 50
seed = 3
set = { duration = 0.004 }
[[axes]]
field = "speed_rpm"
range = [600.0, 3000.0]
[[axes]]
field = "defects[0].length"
range = [0.2e-3, 2e-3]
log = true
[[axes]]
field = "model.bearing_sets[1].preload.force"
range = [200.0, 800.0]
[[axes]]
field = "defects[0].race"
choices = ["outer", "inner"]
"#;
    let r = parse(random).unwrap();
    assert_eq!(r.cases.len(), 50);
    for c in &r.cases {
        let v = c.case.speed_rpm;
        assert!((600.0..=3000.0).contains(&v), "{v}");
        let l = c.case.defects[0].length;
        assert!((0.2e-3..=2e-3).contains(&l), "{l}");
        assert!(c.model_toml.contains("force = "));
    }
    // both races drawn, and the seed fixes the draw
    let races: std::collections::HashSet<_> = r.cases.iter().map(|c| format!("{:?}", c.case.defects[0].race)).collect();
    assert_eq!(races.len(), 2);
    assert_eq!(parse(random).unwrap().hash, r.hash);
    assert_ne!(parse(&random.replace("seed = 3", "seed = 4")).unwrap().hash, r.hash);
}

#[test]
fn invalid_axes_are_refused_up_front_with_the_field() {
    let cases = [
        ("field = \"speed_rpm\"\nvalues = [1000.0, -5.0]", "speed_rpm = -5"),
        ("field = \"defects[3].length\"\nvalues = [1e-3]", "index 3 is out of range"),
        ("field = \"defects[0].bearing\"\nvalues = [\"B9\"]", "\"B9\" is not a bearing"),
        ("field = \"speed_rpm\"\nrange = [1.0, 2.0]", "needs combine = \"random\""),
        ("field = \"spede_rpm\"\nvalues = [1000.0]", "spede_rpm"),
        ("field = \"model.bearing_sets[1].preload.force\"\nvalues = [-1.0]", "force"),
        ("field = \"defects[0].race\"\nvalues = [\"middle\"]", "middle"),
        ("field = \"speed_rpm\"\nvalues = []", "values is empty"),
        ("field = \"a..b\"\nvalues = [1]", "not a field name"),
    ];
    for (axis, needle) in cases {
        let text = format!("base = \"cases/outer-1mm.toml\"\nset = {{ duration = 0.004 }}\n[[axes]]\n{axis}\n");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains(needle), "{axis}: {e}");
        assert!(e.starts_with("test.toml"), "{e}");
    }
}

/// The 16-case grid: every case runs; two shards (one on two workers, one on one)
/// merged give the unsharded one-worker manifest to the bit, and the same signals; the
/// Parquet file reads back as written.
#[test]
fn grid_runs_identically_across_jobs_and_shards() {
    let s = parse(&grid16()).unwrap();
    let (a, sh, lone) = (tmp("jobs1"), tmp("shards"), tmp("lone"));
    let one = run(&s, &a, 1, Shard::default());
    assert_eq!(one.rows.len(), 16);
    // the second speed takes the first one's reduction; the runs on two workers below,
    // which may make both, must give the same manifest
    assert_eq!(one.reused_reductions, 1);
    assert_eq!(one.failed, 0, "{:?}", one.rows.iter().map(|r| &r.error).collect::<Vec<_>>());
    for r in &one.rows {
        let d = r.diagnosis.as_ref().expect("diagnosed");
        assert!(d.scores.iter().chain(&d.envelope).all(|v| v.is_finite()));
        let f = r.features.unwrap();
        assert!(f.rms > 0.0 && f.peak >= f.rms && f.kurtosis > 0.0, "{f:?}");
        for file in &r.files {
            assert!(a.join(file).is_file(), "{file}");
        }
    }
    let ta = read_parquet(&a.join("manifest.parquet")).unwrap();

    // shards into one directory, one on two workers, merged
    let s0 = run(&s, &sh, 2, Shard { index: 0, count: 2 });
    let s1 = run(&s, &sh, 1, Shard { index: 1, count: 2 });
    assert_eq!((s0.rows.len(), s1.rows.len()), (8, 8));
    assert!(s0.rows.iter().all(|r| r.index % 2 == 0) && s1.rows.iter().all(|r| r.index % 2 == 1));
    merge(std::slice::from_ref(&sh), &sh).unwrap();
    let tm = read_parquet(&sh.join("manifest.parquet")).unwrap();
    assert_eq!(tm.rows, ta.rows);
    assert_eq!(tm.columns, ta.columns);
    assert_eq!(std::fs::read(a.join("manifest.csv")).unwrap(), std::fs::read(sh.join("manifest.csv")).unwrap());
    for r in &one.rows {
        let f = &r.files[1];
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(sh.join(f)).unwrap(), "{f}");
    }
    // a missing shard is refused
    std::fs::create_dir_all(&lone).unwrap();
    std::fs::copy(sh.join("manifest-1-of-2.parquet"), lone.join("manifest-1-of-2.parquet")).unwrap();
    let e = merge(std::slice::from_ref(&lone), &lone).unwrap_err().to_string();
    assert!(e.contains("shards missing"), "{e}");

    // the Parquet columns: the swept values with units, typed; no NaN anywhere
    let col = |n: &str| ta.column(n).unwrap_or_else(|| panic!("column {n}: {:?}", ta.columns));
    // case 3: the first axis varies slowest
    assert_eq!(ta.rows[3][col("speed_rpm")], Cell::F64(1000.0));
    assert_eq!(ta.rows[3][col("defects_0_length_m")], Cell::F64(0.5e-3));
    assert_eq!(ta.rows[3][col("defects_0_race")], Cell::Str("inner".into()));
    assert_eq!(ta.rows[3][col("defects_count")], Cell::I64(2));
    assert_eq!(ta.rows[3][col("status")], Cell::Str("ok".into()));
    assert!(ta.rows.iter().flatten().all(|c| !matches!(c, Cell::F64(v) if !v.is_finite())));
    for d in [a, sh, lone] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// A 200-case random sample of short records (a labelled dataset in miniature): every
/// case runs, and the labels in the manifest are the drawn parameters.
#[test]
fn random_sample_of_200() {
    let text = r#"
base = "cases/outer-1mm.toml"
combine = "random"
samples = 200
seed = 11
set = { duration = 0.002 }
[[axes]]
field = "defects[0].race"
choices = ["outer", "inner"]
[[axes]]
field = "defects[0].length"
range = [0.3e-3, 2e-3]
log = true
[[axes]]
field = "defects[0].position_deg"
range = [0.0, 360.0]
[[axes]]
field = "speed_rpm"
range = [800.0, 3000.0]
[[axes]]
field = "noise.snr_db"
range = [0.0, 20.0]
"#;
    let s = parse(text).unwrap();
    let out = tmp("random200");
    let o = run(&s, &out, 0, Shard::default());
    assert_eq!(o.rows.len(), 200);
    assert_eq!(o.failed, 0, "{:?}", o.rows.iter().filter_map(|r| r.error.as_ref()).next());
    let t = read_parquet(&out.join("manifest.parquet")).unwrap();
    assert_eq!(t.rows.len(), 200);
    let (ci, cl) = (t.column("speed_rpm").unwrap(), t.column("defects_0_length_m").unwrap());
    for (row, c) in t.rows.iter().zip(&s.cases) {
        assert_eq!(row[ci], Cell::F64(c.case.speed_rpm));
        assert_eq!(row[cl], Cell::F64(c.case.defects[0].length));
    }
    std::fs::remove_dir_all(out).unwrap();
}

/// Rerunning skips complete cases and redoes partial and missing ones, to the same
/// manifest; a failing case is recorded with its error and the sweep goes on.
#[test]
fn resume_and_failures() {
    let text = r#"
base = "cases/outer-1mm.toml"
combine = "zip"
set = { duration = 0.004 }
[[axes]]
field = "speed_rpm"
values = [1000.0, 1500.0, 2000.0, 2500.0]
[[axes]]
field = "defects[0].length"
values = [1e-3, 1e-3, 5e-2, 1e-3]
"#;
    let s = parse(text).unwrap();
    let out = tmp("resume");
    let first = run(&s, &out, 2, Shard::default());
    assert_eq!(first.failed, 1);
    let failed = &first.rows[2];
    assert_eq!(failed.status, Status::Failed);
    // found when the case is prepared (the ball spacing), not by the up-front checks
    assert!(failed.error.as_deref().is_some_and(|e| e.contains("defects[0].length")), "{failed:?}");
    let manifest = std::fs::read(out.join("manifest.csv")).unwrap();

    // a case whose outputs were lost, and one whose row is missing (killed before it)
    let (c0, c1) = (&s.cases[0].id, &s.cases[1].id);
    std::fs::remove_file(out.join("cases").join(c0).join("signals.npy")).unwrap();
    std::fs::remove_file(out.join("rows").join(format!("{c1}.json"))).unwrap();
    // and the leftovers of writes killed in a process that no longer runs (pid 2^31 - 2
    // exceeds Linux's pid limit): case 1's complete previous set between the two renames
    // (its directory missing), and a partial new set of case 3, complete itself
    let (cases, c3) = (out.join("cases"), &s.cases[3].id);
    std::fs::rename(cases.join(c1), cases.join(format!(".{c1}.old-2147483646"))).unwrap();
    let partial = cases.join(format!(".{c3}.tmp-2147483646"));
    std::fs::create_dir(&partial).unwrap();
    std::fs::write(partial.join("signals.csv"), "t\n").unwrap();
    let again = run(&s, &out, 1, Shard::default());
    assert_eq!(again.skipped, 1, "only case 3 was complete");
    assert_eq!(again.ran, 3);
    assert_eq!(std::fs::read(out.join("manifest.csv")).unwrap(), manifest);
    // recovered once when the sweep started: nothing is left beside the cases
    let left: Vec<String> = (std::fs::read_dir(&cases).unwrap().flatten())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    assert!(cases.join(c1).join("signals.csv").is_file());
    std::fs::remove_dir_all(out).unwrap();
}

/// The summary without its wall-time fields (`run_time_s`, `real_time_factor`), which
/// differ run to run; every other field must be equal to the bit (the JSON reader
/// round-trips doubles exactly).
fn summary_without_timing(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    assert!(o.remove("run_time_s").is_some() && o.remove("real_time_factor").is_some());
    v
}

/// Cases at the same speed share their preparation (two speeds: two preparations for
/// twelve cases), and every case of the sweep equals the same case prepared alone by
/// `Simulation::new` from its `inputs/<id>/case.toml`, byte for byte (signals.csv,
/// signals.npy; the summary but for its wall times), with per-case defects, unbalance
/// forces and phases, cage phase and noise.
#[test]
fn shared_preparation_is_bit_identical_to_cases_run_alone() {
    let text = r#"
base = "cases/outer-1mm.toml"
combine = "grid"
set = { duration = 0.003, cage_phase_deg = 7.0, "noise.snr_db" = 20.0, "noise.seed" = 5 }
[[axes]]
field = "speed_rpm"
values = [1000.0, 2500.0]
[[axes]]
field = "defects[0].length"
values = [0.5e-3, 2e-3]
[[axes]]
field = "unbalance[0].force"
values = [100.0, 300.0, 600.0]
"#;
    let s = parse(text).unwrap();
    assert_eq!(s.cases.len(), 12);
    let out = tmp("shared");
    // one worker: the second speed is prepared after the first (on two, both may be
    // prepared at once, each making its reduction)
    let o = run(&s, &out, 1, Shard::default());
    assert_eq!(o.failed, 0, "{:?}", o.rows.iter().filter_map(|r| r.error.as_ref()).next());
    assert_eq!(o.shared_preparations, 2, "one preparation per speed");
    // the structure does not depend on the speed: the second speed's preparation takes
    // the first one's reduction (and is still bit-identical to a case prepared alone)
    assert_eq!(o.reused_reductions, 1);
    let alone = out.join("alone");
    for c in &s.cases {
        let case_path = out.join("inputs").join(&c.id).join("case.toml");
        let case = CaseSpec::load(&case_path).unwrap();
        let resp = Simulation::new(&case, &case_path, &Catalogue::builtin(), &RunOptions::default())
            .unwrap()
            .run(None)
            .unwrap();
        let dir = alone.join(&c.id);
        write_outputs(&resp, &dir).unwrap();
        let shared = out.join("cases").join(&c.id);
        for f in ["signals.csv", "signals.npy"] {
            assert!(
                std::fs::read(dir.join(f)).unwrap() == std::fs::read(shared.join(f)).unwrap(),
                "case {}: {f}",
                c.index
            );
        }
        assert_eq!(
            summary_without_timing(&dir.join("summary.json")),
            summary_without_timing(&shared.join("summary.json")),
            "case {}",
            c.index
        );
    }
    std::fs::remove_dir_all(out).unwrap();
}

/// The outputs of a run as the files `spindle simulate` writes, for a byte comparison
/// (the summary without its wall times).
fn files_of(resp: &Response, dir: &Path) -> (Vec<u8>, Vec<u8>, serde_json::Value) {
    write_outputs(resp, dir).unwrap();
    (
        std::fs::read(dir.join("signals.csv")).unwrap(),
        std::fs::read(dir.join("signals.npy")).unwrap(),
        summary_without_timing(&dir.join("summary.json")),
    )
}

/// A run stopped by the hook right after saving a checkpoint at step 337 (of 1000),
/// dropped, and resumed on a freshly prepared run from the file, ends with the outputs
/// of the uninterrupted run, byte for byte: on the full model, the reduced model's step
/// map and its modal recurrence, with two defects, noise and cage slip (the
/// `outer-inner-measured` case). A checkpoint under another tag, or corrupted, is
/// ignored and leaves the run at step 0.
#[test]
fn checkpoint_resumes_bit_identically() {
    let case_path = data().join("cases/outer-inner-measured.toml");
    let case = CaseSpec::load(&case_path).unwrap();
    let dir = tmp("checkpoint");
    std::fs::create_dir_all(&dir).unwrap();
    let opts = |full, step| RunOptions { duration: Some(0.01), full, reduced_step: step, ..Default::default() };
    let new = |o: &RunOptions| Simulation::new(&case, &case_path, &Catalogue::builtin(), o).unwrap();
    for (name, full, step) in [
        ("full", true, ReducedStep::Auto),
        ("step-map", false, ReducedStep::StepMap),
        ("modal", false, ReducedStep::Modal),
    ] {
        let o = opts(full, step);
        let clean = new(&o).run(None).unwrap();
        let path = dir.join(format!("{name}.bin"));
        let ck = Checkpointing {
            path: path.clone(),
            tag: format!("test {name}"),
            every_s: f64::INFINITY,
            hook: Some(Box::new(|n| if n == 337 { Hook::SaveAndStop } else { Hook::Continue })),
        };
        assert!(new(&o).run_checkpointed(None, ck).unwrap().is_none(), "{name}: stopped by the hook");

        let mut resumed = new(&o);
        assert_eq!(resumed.resume(&path, &format!("test {name}")).unwrap(), Resume::Resumed(337), "{name}");
        assert_eq!(resumed.steps_done(), 337);
        let resumed = resumed.run(None).unwrap();
        assert_eq!(clean.summary.steps, resumed.summary.steps);
        assert_eq!(clean.summary.newton_iterations, resumed.summary.newton_iterations, "{name}");
        let (a, b) = (
            files_of(&clean, &dir.join(format!("{name}-clean"))),
            files_of(&resumed, &dir.join(format!("{name}-resumed"))),
        );
        assert!(a.0 == b.0, "{name}: signals.csv differs");
        assert!(a.1 == b.1, "{name}: signals.npy differs");
        assert_eq!(a.2, b.2, "{name}: summary.json differs");

        // foreign and corrupt checkpoints are ignored, the run untouched
        let mut other = new(&o);
        match other.resume(&path, "another case").unwrap() {
            Resume::Ignored(why) => assert!(why.contains("another run"), "{why}"),
            r => panic!("{name}: a foreign checkpoint was used: {r:?}"),
        }
        assert_eq!(other.steps_done(), 0);
        // the same shape in other coordinates (the reduced model at another speed: its
        // damping, hence its step map and modal basis, differ) is refused too
        if !full {
            let mut faster = case.clone();
            faster.speed_rpm += 500.0;
            let mut moved = Simulation::new(&faster, &case_path, &Catalogue::builtin(), &o).unwrap();
            match moved.resume(&path, &format!("test {name}")).unwrap() {
                Resume::Ignored(why) => assert!(why.contains("other coordinates"), "{name}: {why}"),
                r => panic!("{name}: a state in other coordinates was used: {r:?}"),
            }
            assert_eq!(moved.steps_done(), 0);
        }
        let mut bytes = std::fs::read(&path).unwrap();
        let k = bytes.len() / 2;
        bytes[k] ^= 0x40;
        std::fs::write(&path, &bytes).unwrap();
        match other.resume(&path, &format!("test {name}")).unwrap() {
            Resume::Ignored(why) => assert!(why.contains("corrupt"), "{why}"),
            r => panic!("{name}: a corrupt checkpoint was used: {r:?}"),
        }
        assert_eq!(other.steps_done(), 0);
        std::fs::write(&path, b"SPNDLCKP\x09").unwrap();
        assert!(matches!(other.resume(&path, "x").unwrap(), Resume::Ignored(_)));
        assert_eq!(other.resume(&dir.join("none.bin"), "x").unwrap(), Resume::Absent);
    }
    std::fs::remove_dir_all(dir).unwrap();
}
