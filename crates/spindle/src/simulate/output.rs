//! What a run produces: the summary, the signal table, and the output files (CSV, NPY,
//! JSON) written as one set that replaces the previous one atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result, bail, input};
use crate::measurement::{NoiseSpec, SlipSpec};

/// What a run produced, besides the files.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case label.
    pub case: String,
    /// Model file.
    pub model: String,
    /// Speed (rpm) and spin direction.
    pub speed_rpm: f64,
    /// +1 or -1.
    pub spin_direction: f64,
    /// Time step (s).
    pub dt: f64,
    /// Duration (s).
    pub duration: f64,
    /// Steps taken.
    pub steps: usize,
    /// Output samples.
    pub samples: usize,
    /// Sampling rate of the outputs (Hz).
    pub sample_rate_hz: f64,
    /// Newton iterations in all.
    pub newton_iterations: usize,
    /// Most Newton iterations in one step.
    pub max_newton_iterations: usize,
    /// Largest final condensed residual (m).
    pub max_residual: f64,
    /// Wall time of the time integration (s).
    pub run_time_s: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Free DOFs of the FE model.
    pub n_dof: usize,
    /// The Rayleigh coefficients used (alpha 1/s, beta s), and the two frequencies they
    /// were fitted at (Hz) when the model gives a modal ratio.
    pub rayleigh: (f64, f64),
    /// Fit frequencies (Hz), if any.
    pub rayleigh_fit_hz: Option<(f64, f64)>,
    /// Column names of the signal table.
    pub columns: Vec<String>,
    /// Characteristic frequencies (Hz) of each bearing with defects or stiffness history.
    pub bearing_frequencies_hz: Vec<(String, bearing_kinematics::FaultFrequencies)>,
    /// Static bearing loads (N, N m).
    pub static_bearing_forces: Vec<(String, [f64; 5])>,
    /// The reduced-order model the run was integrated on (boundary DOFs, fixed-interface
    /// modes and their cutoff), `None` for the full model (`--full`).
    pub reduced_basis: Option<super::ReducedBasis>,
    /// Measurement noise added to the recorded signals, if any.
    pub noise: Option<NoiseSpec>,
    /// Cage slip, if any.
    pub slip: Option<SlipSpec>,
    /// Warnings about the inputs (time step against the modes of interest and the
    /// defect passages, output sampling rate); also printed on stderr.
    pub warnings: Vec<String>,
}

/// A computed time response.
pub struct Response {
    /// Column names.
    pub columns: Vec<String>,
    /// Samples, row-major (`rows x columns`).
    pub data: Vec<f64>,
    /// Summary.
    pub summary: Summary,
}

impl Response {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len() / self.columns.len()
    }
    /// Column `name` as a vector.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.columns.iter().position(|n| n == name)?;
        let nc = self.columns.len();
        Some((0..self.rows()).map(|r| self.data[r * nc + c]).collect())
    }
}

/// The files of an output set, in the order they are written.
pub const OUTPUT_FILES: [&str; 3] = ["signals.csv", "signals.npy", "summary.json"];

/// What a [`write_outputs_with`] hook asks for at an interruption point.
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteHook {
    /// Go on.
    Continue,
    /// Fail here as a full disk would: the error path runs (temporary removed).
    Fail,
    /// Stop here as a killed process would: return at once, nothing cleaned up.
    Kill,
}

/// Writes the response into `dir` as one set of files: `signals.csv`, `signals.npy`
/// (float64, rows x columns, C order) and `summary.json`.
///
/// Protocol, with `NAME` the last component of `dir` and `PID` this process's id:
/// 1. recovery: if `dir` is missing but a sibling `.NAME.old-*` exists (a run stopped
///    between the two renames of step 4), it is renamed back to `dir`; then the
///    siblings `.NAME.tmp-*` and `.NAME.old-*` of processes that no longer run are
///    removed;
/// 2. `dir`, if it exists, must hold nothing but a previous set (the files above):
///    anything else is refused, since the directory is replaced as a whole;
/// 3. the new set is written into the sibling directory `.NAME.tmp-PID`, each file
///    flushed and synced;
/// 4. `dir` (if it exists) is renamed to `.NAME.old-PID`, `.NAME.tmp-PID` is renamed
///    to `dir`, and `.NAME.old-PID` is removed.
///
/// Guarantee: renames within one directory are atomic, so after an interruption at
/// any point (signal, SIGKILL, full disk, error) `dir` holds either the complete
/// previous set or the complete new set; the one exception is the instant between the
/// two renames of step 4, when `dir` is absent and the complete previous set sits in
/// `.NAME.old-PID`, which the next run puts back (step 1). On an error the temporary
/// directory is removed and `dir` is left as it was.
pub fn write_outputs(resp: &Response, dir: &Path) -> Result<Vec<PathBuf>> {
    write_outputs_with(resp, dir, &mut || WriteHook::Continue)
}

/// [`write_outputs`] with `hook` called at every interruption point (each CSV row, the
/// NPY header and data, each file's sync, each rename), for tests of the protocol.
#[doc(hidden)]
pub fn write_outputs_with(resp: &Response, dir: &Path, hook: &mut dyn FnMut() -> WriteHook) -> Result<Vec<PathBuf>> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty())
        .ok_or_else(|| {
            input!("--out {}: give the output directory by name (it is replaced as a whole)", dir.display())
        })?
        .to_string();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| Error::io("creating", &parent, e))?;
    recover_outputs(&parent, &name, dir)?;
    if dir.exists() {
        if !dir.is_dir() {
            bail!("--out {}: exists and is not a directory", dir.display());
        }
        let foreign: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| Error::io("reading", dir, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !OUTPUT_FILES.contains(&n.as_str()) && !n.ends_with(".partial"))
            .collect();
        if !foreign.is_empty() {
            bail!(
                "--out {}: holds other files ({}{}); simulate replaces the directory as a whole: give a new or a previous output directory",
                dir.display(),
                foreign.iter().take(3).cloned().collect::<Vec<_>>().join(", "),
                if foreign.len() > 3 { ", ..." } else { "" }
            );
        }
    }
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    let old = parent.join(format!(".{name}.old-{pid}"));
    let _ = std::fs::remove_dir_all(&tmp);
    let killed = || Error::Interrupted("test hook");
    let result = (|| -> Result<bool> {
        std::fs::create_dir(&tmp).map_err(|e| Error::io("creating", &tmp, e))?;
        if !write_set(resp, &tmp, hook)? {
            return Ok(false);
        }
        let had_old = dir.exists();
        if had_old {
            match hook() {
                WriteHook::Continue => {}
                WriteHook::Fail => bail!("renaming {} (test hook)", dir.display()),
                WriteHook::Kill => return Ok(false),
            }
            std::fs::rename(dir, &old).map_err(|e| Error::io("renaming", dir, e))?;
        }
        match hook() {
            WriteHook::Continue => {}
            WriteHook::Fail => {
                if had_old {
                    std::fs::rename(&old, dir).ok();
                }
                bail!("renaming {} (test hook)", tmp.display())
            }
            WriteHook::Kill => return Ok(false),
        }
        if let Err(e) = std::fs::rename(&tmp, dir) {
            if had_old {
                std::fs::rename(&old, dir).ok();
            }
            return Err(Error::io("renaming", &tmp, e));
        }
        if had_old {
            match hook() {
                WriteHook::Kill => return Ok(false),
                _ => {
                    let _ = std::fs::remove_dir_all(&old);
                }
            }
        }
        Ok(true)
    })();
    match result {
        Ok(true) => Ok(OUTPUT_FILES.iter().map(|f| dir.join(f)).collect()),
        Ok(false) => Err(killed()),
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            Err(e)
        }
    }
}

/// Step 1 of the [`write_outputs`] protocol: puts back a previous set left in
/// `.NAME.old-*` when `dir` is missing, and removes the temporaries of processes that
/// no longer run.
pub fn recover_outputs(parent: &Path, name: &str, dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(parent) else { return Ok(()) };
    let (tmp_prefix, old_prefix) = (format!(".{name}.tmp-"), format!(".{name}.old-"));
    let me = std::process::id();
    let alive = |pid: &str| -> bool {
        match pid.parse::<u32>() {
            Ok(p) if p == me => false,
            // a process of that id still runs (Linux); elsewhere assume it does
            Ok(p) => !Path::new("/proc").is_dir() || Path::new("/proc").join(p.to_string()).exists(),
            Err(_) => true,
        }
    };
    let mut leftovers: Vec<(PathBuf, bool, String)> = Vec::new();
    for e in entries.filter_map(|e| e.ok()) {
        let f = e.file_name().to_string_lossy().into_owned();
        if let Some(pid) = f.strip_prefix(&tmp_prefix) {
            leftovers.push((e.path(), false, pid.to_string()));
        } else if let Some(pid) = f.strip_prefix(&old_prefix) {
            leftovers.push((e.path(), true, pid.to_string()));
        }
    }
    for (path, is_old, pid) in &leftovers {
        if *is_old && !dir.exists() && !alive(pid) {
            std::fs::rename(path, dir).map_err(|e| Error::io("restoring the previous outputs", path, e))?;
        }
    }
    for (path, _, pid) in &leftovers {
        if path.exists() && !alive(pid) {
            std::fs::remove_dir_all(path).map_err(|e| Error::io("removing the leftover", path, e))?;
        }
    }
    Ok(())
}

/// Writes the three files into `dir`; `Ok(false)` when the hook asked to stop as if
/// killed.
fn write_set(resp: &Response, dir: &Path, hook: &mut dyn FnMut() -> WriteHook) -> Result<bool> {
    macro_rules! point {
        ($what:expr) => {
            match hook() {
                WriteHook::Continue => {}
                WriteHook::Fail => bail!("writing {}: no space left on device (test hook)", $what),
                WriteHook::Kill => return Ok(false),
            }
        };
    }
    let nc = resp.columns.len();
    let rows = resp.rows();
    // signals.csv
    let path = dir.join(OUTPUT_FILES[0]);
    let ctx = |e: std::io::Error| Error::io("writing", &path, e);
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).map_err(ctx)?);
    writeln!(w, "{}", resp.columns.join(",")).map_err(ctx)?;
    for r in 0..rows {
        point!(path.display());
        let row = &resp.data[r * nc..(r + 1) * nc];
        for (c, v) in row.iter().enumerate() {
            if c > 0 {
                w.write_all(b",").map_err(ctx)?;
            }
            write!(w, "{v:e}").map_err(ctx)?;
        }
        w.write_all(b"\n").map_err(ctx)?;
    }
    point!(path.display());
    w.into_inner().map_err(|e| e.into_error()).map_err(ctx)?.sync_all().map_err(ctx)?;
    // signals.npy
    let path = dir.join(OUTPUT_FILES[1]);
    let ctx = |e: std::io::Error| Error::io("writing", &path, e);
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).map_err(ctx)?);
    point!(path.display());
    w.write_all(&npy_bytes(&[], rows, nc)).map_err(ctx)?;
    for chunk in resp.data[..rows * nc].chunks(1 << 16) {
        point!(path.display());
        for v in chunk {
            w.write_all(&v.to_le_bytes()).map_err(ctx)?;
        }
    }
    point!(path.display());
    w.into_inner().map_err(|e| e.into_error()).map_err(ctx)?.sync_all().map_err(ctx)?;
    // summary.json
    let path = dir.join(OUTPUT_FILES[2]);
    let ctx = |e: std::io::Error| Error::io("writing", &path, e);
    let json = serde_json::to_string_pretty(&resp.summary).map_err(|e| input!("summary.json: {e}"))?;
    point!(path.display());
    let mut f = std::fs::File::create(&path).map_err(ctx)?;
    f.write_all(json.as_bytes()).map_err(ctx)?;
    point!(path.display());
    f.sync_all().map_err(ctx)?;
    Ok(true)
}

/// NPY v1.0 bytes of a row-major float64 matrix.
pub fn npy_bytes(data: &[f64], rows: usize, cols: usize) -> Vec<u8> {
    let mut header = format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // magic (6) + version (2) + header length (2) + header, padded to a multiple of 64
    let total = 10 + header.len() + 1;
    let pad = (64 - total % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}
