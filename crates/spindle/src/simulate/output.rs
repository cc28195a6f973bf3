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
    write_outputs_imp(resp, dir, hook, Syncing::Each, true)
}

/// [`write_outputs`] without step 3's syncs: the set is as complete and as atomic
/// against a killed process, and durable against a power loss only after
/// [`sync_outputs`]. For a caller that makes the set durable later, off its critical
/// path (a sweep records a case as complete only after that).
///
/// Step 1 (the recovery, which lists the parent directory) is the caller's: a sweep
/// recovers every case's leftovers at once when it starts ([`recover_all_outputs`]), so
/// that writing a case costs no listing of a directory that holds every case.
pub(crate) fn write_outputs_unsynced(resp: &Response, dir: &Path) -> Result<Vec<PathBuf>> {
    write_outputs_imp(resp, dir, &mut || WriteHook::Continue, Syncing::Deferred, false)
}

/// Makes a set written by [`write_outputs_unsynced`] durable: syncs each file, the
/// directory and its parent (the rename).
pub(crate) fn sync_outputs(dir: &Path) -> Result<()> {
    for f in OUTPUT_FILES {
        let path = dir.join(f);
        std::fs::File::open(&path).and_then(|f| f.sync_all()).map_err(|e| Error::io("syncing", &path, e))?;
    }
    sync_dir(dir)?;
    match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => sync_dir(p),
        _ => Ok(()),
    }
}

/// Syncs a directory's entries (where the platform can open a directory; elsewhere a
/// no-op).
pub(crate) fn sync_dir(dir: &Path) -> Result<()> {
    match std::fs::File::open(dir) {
        Ok(f) => f.sync_all().or_else(|e| {
            // some platforms and file systems refuse to sync a directory handle
            if e.kind() == std::io::ErrorKind::PermissionDenied || e.raw_os_error() == Some(22) {
                Ok(())
            } else {
                Err(Error::io("syncing", dir, e))
            }
        }),
        Err(_) => Ok(()),
    }
}

/// Whether [`write_set`] syncs each file before the renames.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Syncing {
    Each,
    Deferred,
}

fn write_outputs_imp(
    resp: &Response,
    dir: &Path,
    hook: &mut dyn FnMut() -> WriteHook,
    sync: Syncing,
    recover: bool,
) -> Result<Vec<PathBuf>> {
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
    if recover {
        recover_outputs(&parent, &name, dir)?;
    }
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
        if !write_set(resp, &tmp, hook, sync)? {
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

/// Step 1 of the [`write_outputs`] protocol for every set in `parent` at once: lists it
/// once, and recovers each name that has leftovers (`.NAME.tmp-*`, `.NAME.old-*`).
pub(crate) fn recover_all_outputs(parent: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(parent) else { return Ok(()) };
    let mut names: Vec<String> = Vec::new();
    for e in entries.filter_map(|e| e.ok()) {
        let f = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = f.strip_prefix('.') else { continue };
        for tag in [".tmp-", ".old-"] {
            if let Some(p) = rest.rfind(tag) {
                names.push(rest[..p].to_string());
            }
        }
    }
    names.sort();
    names.dedup();
    for name in names.iter().filter(|n| !n.is_empty()) {
        recover_outputs(parent, name, &parent.join(name))?;
    }
    Ok(())
}

/// Writes the three files into `dir`; `Ok(false)` when the hook asked to stop as if
/// killed.
fn write_set(resp: &Response, dir: &Path, hook: &mut dyn FnMut() -> WriteHook, sync: Syncing) -> Result<bool> {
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
    // each value as its shortest text that reads back to the same double, in
    // scientific notation (the text of `{:e}`, several times faster)
    let mut text = zmij::Buffer::new();
    // a row's text, each value written in place (at most SCIENTIFIC_MAX bytes, then a
    // comma or the newline)
    let mut line = vec![0u8; nc * (SCIENTIFIC_MAX + 1)];
    for r in 0..rows {
        point!(path.display());
        let row = &resp.data[r * nc..(r + 1) * nc];
        let mut n = 0;
        for v in row {
            n += scientific(text.format(*v).as_bytes(), &mut line[n..n + SCIENTIFIC_MAX]);
            line[n] = b',';
            n += 1;
        }
        if n > 0 {
            line[n - 1] = b'\n';
        } else {
            line[0] = b'\n';
            n = 1;
        }
        w.write_all(&line[..n]).map_err(ctx)?;
    }
    point!(path.display());
    let f = w.into_inner().map_err(|e| e.into_error()).map_err(ctx)?;
    if sync == Syncing::Each {
        f.sync_all().map_err(ctx)?;
    }
    // signals.npy
    let path = dir.join(OUTPUT_FILES[1]);
    let ctx = |e: std::io::Error| Error::io("writing", &path, e);
    let mut w = std::io::BufWriter::new(std::fs::File::create(&path).map_err(ctx)?);
    point!(path.display());
    w.write_all(&npy_bytes(&[], rows, nc)).map_err(ctx)?;
    let mut bytes: Vec<u8> = Vec::with_capacity(8 << 16);
    for chunk in resp.data[..rows * nc].chunks(1 << 16) {
        point!(path.display());
        bytes.clear();
        for v in chunk {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&bytes).map_err(ctx)?;
    }
    point!(path.display());
    let f = w.into_inner().map_err(|e| e.into_error()).map_err(ctx)?;
    if sync == Syncing::Each {
        f.sync_all().map_err(ctx)?;
    }
    // summary.json
    let path = dir.join(OUTPUT_FILES[2]);
    let ctx = |e: std::io::Error| Error::io("writing", &path, e);
    let json = serde_json::to_string_pretty(&resp.summary).map_err(|e| input!("summary.json: {e}"))?;
    point!(path.display());
    let mut f = std::fs::File::create(&path).map_err(ctx)?;
    f.write_all(json.as_bytes()).map_err(ctx)?;
    point!(path.display());
    if sync == Syncing::Each {
        f.sync_all().map_err(ctx)?;
    }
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

/// Appends the shortest round-trip text of a double given by `zmij` (plain decimal for
/// moderate exponents, `d.ddde-N` beyond) in the scientific notation of Rust's `{:e}`:
/// `2e-5`, `3.1939565750834477e8`, `-1.5e0`, `0e0`. The digits are `zmij`'s: as few
/// as `{:e}`'s, reading back to the same double (where two texts of that length do,
/// the last digit may differ from `{:e}`'s); non-finite values are copied as given.
#[cfg(test)]
pub(crate) fn push_scientific(out: &mut Vec<u8>, text: &str) {
    let mut buf = [0u8; SCIENTIFIC_MAX];
    let n = scientific(text.as_bytes(), &mut buf);
    out.extend_from_slice(&buf[..n]);
}

/// The longest text [`scientific`] writes: a sign, 17 significant digits, the point,
/// `e-` and three exponent digits, with room to spare for the plain form's copy (at most
/// 21 digits, a point and a sign).
const SCIENTIFIC_MAX: usize = 32;

/// [`push_scientific`] of `zmij`'s text `b` into `out` (at least [`SCIENTIFIC_MAX`]
/// bytes): the length written. Each form takes one copy of the given text and a fix-up
/// in place.
fn scientific(b: &[u8], out: &mut [u8]) -> usize {
    let out = &mut out[..SCIENTIFIC_MAX];
    let neg = b.first() == Some(&b'-');
    let body = &b[usize::from(neg)..];
    let s = usize::from(neg);
    if body.len() + s > SCIENTIFIC_MAX - 1 || !body.first().is_some_and(u8::is_ascii_digit) {
        // non-finite values (and, defensively, any text too long for the buffer: none
        // is), copied as given
        let k = b.len().min(SCIENTIFIC_MAX);
        out[..k].copy_from_slice(&b[..k]);
        return k;
    }
    out[0] = b'-';
    // an exponent (`e`, a sign, at most three digits) is among the last five bytes: no
    // scan of the digits before it
    let tail = body.len().saturating_sub(5);
    if let Some(p) = body[tail..].iter().position(|&c| c == b'e').map(|q| q + tail) {
        // `zmij`'s exponent form is normalised (`d[.ddd]e[+-]N`, no trailing zeros): as
        // given, without the exponent's `+`
        out[s..s + body.len()].copy_from_slice(body);
        let mut n = s + body.len();
        if body.get(p + 1) == Some(&b'+') {
            out.copy_within(s + p + 2..n, s + p + 1);
            n -= 1;
        }
        return n;
    }
    // the plain form `iii[.fff]`
    let point = body.iter().position(|&c| c == b'.').unwrap_or(body.len());
    let exp: i32;
    let mut n;
    if body[..point].iter().any(|&c| c != b'0') {
        // no leading zeros before a nonzero integer part: `d.ddfff` from `ddd.fff` by
        // moving the integer part's tail one place right over the point
        exp = point as i32 - 1;
        out[s..s + body.len()].copy_from_slice(body);
        out.copy_within(s + 1..s + point, s + 2);
        out[s + 1] = b'.';
        n = s + body.len().max(point + 1);
    } else {
        // `0.000ddd`: the digits from the first nonzero one
        let frac = &body[(point + 1).min(body.len())..];
        let z = frac.iter().take_while(|&&c| c == b'0').count();
        if z == frac.len() {
            out[s..s + 3].copy_from_slice(b"0e0");
            return s + 3;
        }
        exp = -(z as i32) - 1;
        out[s] = frac[z];
        out[s + 1] = b'.';
        let rest = &frac[z + 1..];
        out[s + 2..s + 2 + rest.len()].copy_from_slice(rest);
        n = s + 2 + rest.len();
    }
    // trailing zeros (of the integer part), then a point with no digits after it
    while out[n - 1] == b'0' {
        n -= 1;
    }
    if out[n - 1] == b'.' {
        n -= 1;
    }
    out[n] = b'e';
    n += 1;
    if exp < 0 {
        out[n] = b'-';
        n += 1;
    }
    // |exp| <= 324
    let e = exp.unsigned_abs();
    if e >= 100 {
        out[n] = b'0' + (e / 100) as u8;
        n += 1;
    }
    if e >= 10 {
        out[n] = b'0' + (e / 10 % 10) as u8;
        n += 1;
    }
    out[n] = b'0' + (e % 10) as u8;
    n + 1
}

#[cfg(test)]
mod tests {
    use super::push_scientific;
    /// The text reads back to the very double, in `{:e}`'s notation, with as few
    /// significant digits as `{:e}`'s (the last digit may differ where two shortest
    /// texts read back to the same double: `{:e}` takes the closer one), for special values, powers of ten, subnormals, the
    /// extremes, and a million pseudo-random bit patterns (every exponent).
    #[test]
    fn scientific_text_is_shortest_round_trip_e_format() {
        let mut buf = zmij::Buffer::new();
        let mut out = Vec::new();
        let mut check = |v: f64| {
            out.clear();
            push_scientific(&mut out, buf.format(v));
            let ours = std::str::from_utf8(&out).unwrap();
            let theirs = format!("{v:e}");
            let back: f64 = ours.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{ours} does not read back to {theirs}");
            let sig = |t: &str| t.split('e').next().unwrap().bytes().filter(u8::is_ascii_digit).count();
            let exp = |t: &str| t.split('e').nth(1).unwrap().to_string();
            assert_eq!((sig(ours), exp(ours)), (sig(&theirs), exp(&theirs)), "{ours} against {theirs}");
        };
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2e-5,
            1e3,
            1e21,
            1e22,
            1e-7,
            123456.789,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1.0 / 3.0,
        ] {
            check(v);
        }
        for e in -320..=308 {
            check(10f64.powi(e));
            check(-1.5 * 10f64.powi(e));
        }
        let mut state: u64 = 0x243f_6a88_85a3_08d3;
        for _ in 0..1_000_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = f64::from_bits(state);
            if v.is_finite() {
                check(v);
            }
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            out.clear();
            push_scientific(&mut out, buf.format(v));
            assert_eq!(std::str::from_utf8(&out).unwrap(), format!("{v:e}"));
        }
    }
}
