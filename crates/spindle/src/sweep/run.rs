//! Running the cases of a sweep: in parallel, resumable, shardable.
//!
//! Layout of the output directory `DIR`:
//! * `inputs/<id>/case.toml`, `inputs/<id>/model.toml`: the resolved case and model
//!   (`spindle simulate inputs/<id>/case.toml` reruns one case by hand);
//! * `cases/<id>/`: the same files as `spindle simulate` (written by
//!   [`crate::simulate::write_outputs`]: complete or absent);
//! * `rows/<id>.json`: the case's manifest row, written (atomically) last. A case is
//!   complete when its row says `ok` for the same engine and its output files exist; a
//!   rerun skips complete cases and redoes the others (partial or failed);
//! * `checkpoints/<id>.bin`: the state of a running case
//!   ([`crate::simulate::Simulation::save_checkpoint`]), saved every few seconds of wall
//!   time and removed once its row is written; a rerun resumes the case from it;
//! * `manifest.parquet`, `manifest.csv` (or `manifest-I-of-N.*` for shard `I/N`).
//!
//! Cases with the same [`SharedKey`] share one [`Prepared`] (made by the first of them
//! to run, released after the last): the same computation as each case prepared alone.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use super::manifest::{Diagnosed, Features, ManifestRow, Status};
use super::spec::{DiagnosisSpec, Sweep, SweepCase};
use crate::catalogue::Catalogue;
use crate::error::{Error, Result};
use crate::simulate::{
    CaseSpec, Checkpointing, DEFAULT_CHECKPOINT_EVERY_S, OUTPUT_FILES, Prepared, ReductionCache, Response, Resume,
    RunOptions, SharedKey, Simulation, write_outputs_unsynced,
};

/// Which cases this run takes: every `count`-th case from `index` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// `I/N` with `0 <= I < N`.
    fn from_str(s: &str) -> std::result::Result<Shard, String> {
        let bad = || format!("--shard {s}: give I/N with 0 <= I < N (e.g. 0/4)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// Whether case `i` belongs to this shard.
    pub fn takes(&self, i: usize) -> bool {
        i % self.count == self.index
    }
    /// The manifest's file stem: `manifest` unsharded, `manifest-I-of-N` otherwise.
    pub fn manifest_stem(&self) -> String {
        if self.count == 1 { "manifest".into() } else { format!("manifest-{}-of-{}", self.index, self.count) }
    }
}

/// Settings of a sweep run.
#[derive(Debug, Clone, Default)]
pub struct RunConfig {
    /// Worker threads (`0`: all cores).
    pub jobs: usize,
    /// The cases to take.
    pub shard: Shard,
    /// Integrate the full FE model instead of the reduced one (as `simulate --full`).
    pub full: bool,
}

/// What the progress callback receives after each case.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Cases finished (run, skipped or failed) of `total`.
    pub finished: usize,
    /// Cases that failed so far.
    pub failed: usize,
    /// Cases skipped because their outputs were complete.
    pub skipped: usize,
    /// Cases of this shard.
    pub total: usize,
}

/// The result of a sweep run.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// The shard's rows, in case order.
    pub rows: Vec<ManifestRow>,
    /// The manifest files written.
    pub manifest: Vec<PathBuf>,
    /// Cases run now, skipped (complete before) and failed.
    pub ran: usize,
    /// Skipped.
    pub skipped: usize,
    /// Failed.
    pub failed: usize,
    /// Cases resumed from a checkpoint (`checkpoints/<id>.bin`).
    pub resumed: usize,
    /// Warnings: checkpoints not used (stale, foreign or corrupt), each case once.
    pub warnings: Vec<String>,
    /// Shared preparations made ([`crate::simulate::shared`]): one per group of cases
    /// with the same model, speed and time grid that ran.
    pub shared_preparations: usize,
    /// Preparations that took their Craig-Bampton reduction from one made before at
    /// another speed ([`ReductionCache`]).
    pub reused_reductions: usize,
}

fn engine(cfg: &RunConfig) -> &'static str {
    if cfg.full { "full" } else { "reduced" }
}

/// Runs the shard's cases of `sweep` into `out` and writes its manifest, with a
/// checkpoint of each running case every [`DEFAULT_CHECKPOINT_EVERY_S`] seconds.
///
/// Cases with the same id (a random sample may draw one twice) run once. Each case is
/// sequential and deterministic, so the rows do not depend on `jobs` or the shard.
pub fn run_sweep(
    sweep: &Sweep,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SweepOutcome> {
    run_sweep_checkpointed(sweep, out, catalogue, cfg, DEFAULT_CHECKPOINT_EVERY_S, progress)
}

/// [`run_sweep`] with a checkpoint of each running case every `checkpoint_every_s`
/// seconds of wall time (`0`: none) into `checkpoints/<id>.bin`; a case with a valid
/// checkpoint resumes from it, bit-identical to an uninterrupted run.
pub fn run_sweep_checkpointed(
    sweep: &Sweep,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
    checkpoint_every_s: f64,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SweepOutcome> {
    if !(checkpoint_every_s.is_finite() && checkpoint_every_s >= 0.0) {
        return Err(Error::Input(format!(
            "checkpoint interval = {checkpoint_every_s} s must be finite and >= 0 (0: no checkpoints)"
        )));
    }
    for d in ["inputs", "cases", "rows", "checkpoints"] {
        let p = out.join(d);
        std::fs::create_dir_all(&p).map_err(|e| Error::io("creating", &p, e))?;
    }
    // the leftovers of killed writes of earlier runs, all at once (a case's write then
    // lists no directory)
    crate::simulate::recover_all_outputs(&out.join("cases"))?;
    let mine: Vec<&SweepCase> = sweep.cases.iter().filter(|c| cfg.shard.takes(c.index)).collect();
    let mut first_of_id = std::collections::HashMap::new();
    let distinct: Vec<&SweepCase> =
        mine.iter().copied().filter(|c| first_of_id.insert(c.id.clone(), c.index).is_none()).collect();
    let (finished, failed, skipped) = (AtomicUsize::new(0), AtomicUsize::new(0), AtomicUsize::new(0));
    let total = distinct.len();
    let opts = run_options(cfg);
    let mut groups: HashMap<SharedKey, Arc<Group>> = HashMap::new();
    let case_groups: Vec<Arc<Group>> = (distinct.iter())
        .map(|c| {
            let g = groups.entry(SharedKey::of(&c.case, &c.model_toml, &opts)).or_default();
            g.cases.fetch_add(1, Ordering::Relaxed);
            g.clone()
        })
        .collect();
    // the finished cases' records are made durable (outputs synced, then the row
    // written) by one thread beside the workers: a worker goes on to its next case
    // while the disk catches up
    let (to_commit, commits) = std::sync::mpsc::channel::<ManifestRow>();
    let reductions = ReductionCache::default();
    let work = |to_commit: std::sync::mpsc::Sender<ManifestRow>| {
        (distinct.par_iter().zip(&case_groups))
            .with_max_len(1)
            .map_with(to_commit, |to_commit, (c, g)| {
                let ctx =
                    CaseContext { group: Some(g), checkpoint_every_s, reductions: Some(&reductions), recovered: true };
                let (row, was_skipped, notes) = run_case_shared(&sweep.diagnosis, c, out, catalogue, cfg, &ctx);
                g.finished();
                if !was_skipped {
                    // the receiver lives until every worker is done
                    let _ = to_commit.send(row.clone());
                }
                let f = failed.fetch_add(usize::from(row.status == Status::Failed), Ordering::Relaxed)
                    + usize::from(row.status == Status::Failed);
                let s = skipped.fetch_add(usize::from(was_skipped), Ordering::Relaxed) + usize::from(was_skipped);
                let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Progress { finished: n, failed: f, skipped: s, total });
                (row, notes)
            })
            .collect::<Vec<_>>()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cfg.jobs)
        .build()
        .map_err(|e| Error::Solve(format!("starting {} worker threads: {e}", cfg.jobs)))?;
    let (results, commit_errors) = std::thread::scope(|s| {
        let committer = s.spawn(move || {
            let mut errors: HashMap<String, String> = HashMap::new();
            for row in commits {
                if let Err(e) = commit(out, row) {
                    errors.insert(e.0, e.1);
                }
            }
            errors
        });
        // the workers' senders are dropped when they finish: the committer then stops
        let results = pool.install(move || work(to_commit));
        (results, committer.join().unwrap_or_default())
    });
    let (mut done, notes): (Vec<ManifestRow>, Vec<CaseNotes>) = results.into_iter().unzip();
    for r in &mut done {
        if let Some(e) = commit_errors.get(&r.id) {
            r.status = Status::Failed;
            r.error = Some(e.clone());
        }
    }
    let resumed = notes.iter().filter(|n| n.resumed).count();
    let warnings: Vec<String> = notes.into_iter().flat_map(|n| n.warnings).collect();
    let shared_preparations = groups.values().filter(|g| g.made.load(Ordering::Relaxed)).count();
    let by_id: std::collections::HashMap<&str, &ManifestRow> = done.iter().map(|r| (r.id.as_str(), r)).collect();
    let rows: Vec<ManifestRow> = mine
        .iter()
        .map(|c| {
            let mut r = by_id[c.id.as_str()].clone();
            r.index = c.index;
            r
        })
        .collect();
    let manifest = super::manifest::write_manifest(sweep, &rows, out, cfg.shard)?;
    let n_failed = rows.iter().filter(|r| r.status == Status::Failed).count();
    let n_skipped = skipped.load(Ordering::Relaxed);
    Ok(SweepOutcome {
        ran: total - n_skipped,
        skipped: n_skipped,
        failed: n_failed,
        rows,
        manifest,
        resumed,
        warnings,
        shared_preparations,
        reused_reductions: reductions.hits(),
    })
}

/// Runs one case unless it is complete (see the module documentation): its row, and
/// whether it was complete before. Never fails: an error is the row's status.
pub fn run_case(
    diagnosis: &DiagnosisSpec,
    c: &SweepCase,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
) -> (ManifestRow, bool) {
    // the leftovers of a killed write of this case first: a set left between the two
    // renames may be complete (an error here is met again, and reported, by the write)
    let cases = out.join("cases");
    let _ = crate::simulate::recover_outputs(&cases, &c.id, &cases.join(&c.id));
    match complete_row(out, c, cfg) {
        Some(r) => (r, true),
        None => (run_one(diagnosis, c, out, catalogue, cfg), false),
    }
}

/// How a case runs besides its configuration: the shared preparation of its group, the
/// checkpoint interval.
struct CaseContext<'a> {
    group: Option<&'a Group>,
    checkpoint_every_s: f64,
    /// The sweep's Craig-Bampton reductions, shared across its groups (speeds).
    reductions: Option<&'a ReductionCache>,
    /// Whether the leftovers of killed writes were recovered for every case before
    /// (by [`run_sweep`]); otherwise the case recovers its own before writing.
    recovered: bool,
}

impl Default for CaseContext<'_> {
    fn default() -> Self {
        CaseContext { group: None, checkpoint_every_s: DEFAULT_CHECKPOINT_EVERY_S, reductions: None, recovered: false }
    }
}

/// What a run of a case reports besides its row.
#[derive(Default)]
struct CaseNotes {
    resumed: bool,
    warnings: Vec<String>,
}

fn run_case_shared(
    diagnosis: &DiagnosisSpec,
    c: &SweepCase,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
    ctx: &CaseContext,
) -> (ManifestRow, bool, CaseNotes) {
    match complete_row(out, c, cfg) {
        Some(r) => (r, true, CaseNotes::default()),
        None => {
            let (row, notes) = run_one_shared(diagnosis, c, out, catalogue, cfg, ctx);
            (row, false, notes)
        }
    }
}

/// The run options of a sweep's cases.
fn run_options(cfg: &RunConfig) -> RunOptions {
    RunOptions { full: cfg.full, ..Default::default() }
}

/// The cases of a sweep with one [`SharedKey`]: the shared preparation, made by the
/// first of them to run and released when the last one is finished.
#[derive(Default)]
struct Group {
    prepared: Mutex<Slot>,
    /// Cases of the group not finished yet.
    cases: AtomicUsize,
    /// Whether the preparation was made.
    made: std::sync::atomic::AtomicBool,
}

#[derive(Default)]
enum Slot {
    /// Not prepared yet.
    #[default]
    Empty,
    Ready(Arc<Prepared>),
    /// The preparation failed (each case then prepares alone and reports its own error),
    /// or every case is finished.
    Unavailable,
}

impl Group {
    /// The shared preparation, made by `prepare` if it is the first call.
    fn get(&self, prepare: impl FnOnce() -> Option<Prepared>) -> Option<Arc<Prepared>> {
        // a worker that panicked holding the lock left the slot as it was: still valid
        let mut slot = self.prepared.lock().unwrap_or_else(|e| e.into_inner());
        if matches!(*slot, Slot::Empty) {
            *slot = prepare().map_or(Slot::Unavailable, |p| Slot::Ready(Arc::new(p)));
            self.made.store(matches!(*slot, Slot::Ready(_)), Ordering::Relaxed);
        }
        match &*slot {
            Slot::Ready(p) => Some(p.clone()),
            _ => None,
        }
    }

    /// One case of the group is finished; the last one releases the preparation.
    fn finished(&self) {
        if self.cases.fetch_sub(1, Ordering::AcqRel) == 1 {
            *self.prepared.lock().unwrap_or_else(|e| e.into_inner()) = Slot::Unavailable;
        }
    }
}

/// The row of a complete case (`None` if it must run).
fn complete_row(out: &Path, c: &SweepCase, cfg: &RunConfig) -> Option<ManifestRow> {
    let text = std::fs::read_to_string(out.join("rows").join(format!("{}.json", c.id))).ok()?;
    let row: ManifestRow = serde_json::from_str(&text).ok()?;
    let files_ok = OUTPUT_FILES.iter().all(|f| out.join("cases").join(&c.id).join(f).is_file());
    (row.status == Status::Ok && row.engine == engine(cfg) && files_ok && row.id == c.id).then_some(row)
}

/// Runs one case and writes its inputs, outputs and row; never fails: an error is the
/// row's status.
pub fn run_one(
    diagnosis: &DiagnosisSpec,
    c: &SweepCase,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
) -> ManifestRow {
    let row = run_one_shared(diagnosis, c, out, catalogue, cfg, &CaseContext::default()).0;
    match commit(out, row.clone()) {
        Ok(()) => row,
        Err((_, e)) => ManifestRow { status: Status::Failed, error: Some(e), ..row },
    }
}

fn run_one_shared(
    diagnosis: &DiagnosisSpec,
    c: &SweepCase,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
    ctx: &CaseContext,
) -> (ManifestRow, CaseNotes) {
    let mut row = ManifestRow::new(c, engine(cfg));
    let mut notes = CaseNotes::default();
    let t0 = std::time::Instant::now();
    match simulate_case(diagnosis, c, out, catalogue, cfg, ctx, &mut notes) {
        Ok((resp, files, diag_result)) => {
            row.status = Status::Ok;
            row.files = files;
            row.steps = Some(resp.summary.steps as u64);
            match diag_result {
                Ok((f, d)) => {
                    row.features = Some(f);
                    row.diagnosis = Some(d);
                }
                Err(e) => row.diagnosis_error = Some(e.to_string()),
            }
        }
        Err(e) => {
            row.status = Status::Failed;
            row.error = Some(e.to_string());
        }
    }
    row.wall_s = t0.elapsed().as_secs_f64();
    (row, notes)
}

/// Makes a finished case durable, in this order: its outputs synced (they were written
/// without syncs), its row written and synced, its checkpoint removed (of no further
/// use). A case is complete once its row is on disk, so a sweep killed before that
/// redoes it. On an error: the case's id and the error, after the row was rewritten as
/// failed where possible.
fn commit(out: &Path, mut row: ManifestRow) -> std::result::Result<(), (String, String)> {
    let path = out.join("rows").join(format!("{}.json", row.id));
    let synced =
        if row.status == Status::Ok { crate::simulate::sync_outputs(&out.join("cases").join(&row.id)) } else { Ok(()) };
    let result =
        synced.and_then(|()| write_durable(&path, serde_json::to_string_pretty(&row).unwrap_or_default().as_bytes()));
    let ck = out.join("checkpoints").join(format!("{}.bin", row.id));
    match result {
        Ok(()) => {
            let _ = std::fs::remove_file(ck);
            Ok(())
        }
        Err(e) => {
            row.status = Status::Failed;
            row.error = Some(e.to_string());
            let _ = write_atomic(&path, serde_json::to_string_pretty(&row).unwrap_or_default().as_bytes());
            let _ = std::fs::remove_file(ck);
            Err((row.id, e.to_string()))
        }
    }
}

/// The checkpoint file of a case.
fn checkpoint_path(out: &Path, c: &SweepCase) -> PathBuf {
    out.join("checkpoints").join(format!("{}.bin", c.id))
}

type CaseResult = (Response, Vec<String>, Result<(Features, Diagnosed)>);

fn simulate_case(
    diagnosis: &DiagnosisSpec,
    c: &SweepCase,
    out: &Path,
    catalogue: &Catalogue,
    cfg: &RunConfig,
    ctx: &CaseContext,
    notes: &mut CaseNotes,
) -> Result<CaseResult> {
    let inputs = out.join("inputs").join(&c.id);
    std::fs::create_dir_all(&inputs).map_err(|e| Error::io("creating", &inputs, e))?;
    write_atomic(&inputs.join("model.toml"), c.model_toml.as_bytes())?;
    let case_path = inputs.join("case.toml");
    write_atomic(&case_path, c.case_toml.as_bytes())?;
    let case = CaseSpec::parse(&c.case_toml, &case_path.display().to_string())?;
    let opts = run_options(cfg);
    // the group's preparation if this case may use it (the same run, bit for bit), else
    // its own
    let shared = (ctx.group)
        .and_then(|g| g.get(|| Prepared::new_cached(&case, &case_path, catalogue, &opts, ctx.reductions).ok()))
        .filter(|p| p.admits(&case, &opts, &c.model_toml));
    let mut sim = match shared {
        Some(p) => Simulation::from_prepared(&p, &case, &case_path, &opts)?,
        None => Simulation::new(&case, &case_path, catalogue, &opts)?,
    };
    // the diagnosed bearing's type, from the model the run was built from
    let bname = diagnosis.bearing.as_deref().unwrap_or_default();
    let bearing_type = (sim.model().bearings.iter().find(|b| b.name == bname))
        .map(|b| b.type_name.clone())
        .ok_or_else(|| Error::Input(format!("[diagnosis] bearing = \"{bname}\" is not a bearing of the model")));
    let resp = if ctx.checkpoint_every_s > 0.0 {
        let path = checkpoint_path(out, c);
        // the id is a hash of the case and the model; the engine and the program's
        // version decide the rest of the run
        let tag = format!("case {} engine {} spindle-dynamics {}", c.id, engine(cfg), env!("CARGO_PKG_VERSION"));
        match sim.resume(&path, &tag)? {
            Resume::Resumed(_) => notes.resumed = true,
            Resume::Absent => {}
            Resume::Ignored(why) => notes.warnings.push(format!(
                "case {}: checkpoint {} not used ({why}); the case restarts",
                c.id,
                path.display()
            )),
        }
        let ck = Checkpointing { path, tag, every_s: ctx.checkpoint_every_s, hook: None };
        sim.run_checkpointed(None, ck)?.ok_or_else(|| Error::Solve("the run stopped before its end".into()))?
    } else {
        sim.run(None)?
    };
    let dir = out.join("cases").join(&c.id);
    if !ctx.recovered {
        crate::simulate::recover_outputs(&out.join("cases"), &c.id, &dir)?;
    }
    // synced by `commit`, before the row
    write_outputs_unsynced(&resp, &dir)?;
    let mut files: Vec<String> = OUTPUT_FILES.iter().map(|f| format!("cases/{}/{f}", c.id)).collect();
    files.push(format!("inputs/{}/case.toml", c.id));
    let d = bearing_type.and_then(|t| diagnose(diagnosis, c, &resp, &t, catalogue));
    Ok((resp, files, d))
}

/// The features and the envelope diagnosis of the sweep's signal.
fn diagnose(
    spec: &DiagnosisSpec,
    c: &SweepCase,
    resp: &Response,
    bearing_type: &str,
    catalogue: &Catalogue,
) -> Result<(Features, Diagnosed)> {
    let name = match &spec.signal {
        Some(s) => s.clone(),
        None => resp.columns.iter().find(|n| n.ends_with(":acc")).cloned().ok_or_else(|| {
            Error::Input("diagnosis: the case records no acceleration column; give [diagnosis] signal".into())
        })?,
    };
    let x = resp.column(&name).ok_or_else(|| {
        Error::Input(format!("[diagnosis] signal = \"{name}\" is not an output column ({})", resp.columns.join(", ")))
    })?;
    let bname = spec.bearing.as_deref().unwrap_or_default();
    let geom = catalogue.get(bearing_type)?.kinematics();
    let fs = resp.summary.sample_rate_hz;
    let fr = c.case.speed_rpm / 60.0;
    let features = Features::of(&x);
    let d = diag::identify(&x, fs, &geom, fr, &diag::IdentifyOptions::default())
        .map_err(|e| Error::Solve(format!("diagnosis of {name}: {e}")))?;
    Ok((features, Diagnosed::of(&d, &name, bname)))
}

/// Writes `bytes` to `path` through a temporary sibling and a rename.
pub(super) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_replacing(path, bytes, false)
}

/// [`write_atomic`] with the temporary synced before the rename and the directory
/// after: on disk once it returns.
fn write_durable(path: &Path, bytes: &[u8]) -> Result<()> {
    write_replacing(path, bytes, true)?;
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => crate::simulate::sync_dir(p),
        _ => Ok(()),
    }
}

/// The temporary sibling (named by process and thread), written and, with `sync`, synced,
/// then renamed over `path`; removed on an error.
fn write_replacing(path: &Path, bytes: &[u8], sync: bool) -> Result<()> {
    let tmp = path.with_extension(format!("tmp-{}-{:?}", std::process::id(), std::thread::current().id()));
    let tmp = PathBuf::from(tmp.to_string_lossy().replace(['(', ')'], ""));
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        use std::io::Write;
        f.write_all(bytes)?;
        if sync { f.sync_all() } else { Ok(()) }
    });
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io("writing", &tmp, e)
    })?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io("renaming", path, e)
    })
}
