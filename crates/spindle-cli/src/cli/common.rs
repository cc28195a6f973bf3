//! Helpers shared by the model subcommands.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use fe_core::Dof;

use spindle_dynamics::catalogue::Catalogue;
use spindle_dynamics::model::{Model, Point};

/// The model file and bearing catalogue of the model verbs.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// Model file (TOML).
    pub model: PathBuf,
    /// Extra bearing catalogue (TOML) on top of the built-in one.
    #[arg(long)]
    pub catalogue: Option<PathBuf>,
}

impl ModelArgs {
    /// Model arguments for `model` with the built-in catalogue.
    pub fn new(model: impl Into<PathBuf>) -> ModelArgs {
        ModelArgs { model: model.into(), catalogue: None }
    }

    /// Loads the model and the catalogue.
    pub fn load(&self) -> Result<(Model, Catalogue)> {
        load_model(&self.model, self.catalogue.as_deref())
    }
}

/// Loads a model file and the catalogue (the built-in one, extended by `catalogue`).
pub fn load_model(path: &Path, catalogue: Option<&Path>) -> Result<(Model, Catalogue)> {
    let model = Model::load(path)?;
    Ok((model, load_catalogue(catalogue)?))
}

/// The built-in catalogue, extended by the entries of `extra` if given.
pub fn load_catalogue(extra: Option<&Path>) -> Result<Catalogue> {
    let mut cat = Catalogue::builtin();
    if let Some(c) = extra {
        let text = std::fs::read_to_string(c).with_context(|| format!("reading catalogue {}", c.display()))?;
        cat.extend(Catalogue::parse(&text, &c.display().to_string())?);
    }
    Ok(cat)
}

/// A point and direction, `BEAM@X:DIR` with X in metres and DIR one of x, y, z, ry, rz.
pub fn parse_probe(spec: &Model, s: &str, flag: &str) -> Result<(Point, Dof)> {
    let (p, d) = s
        .rsplit_once(':')
        .ok_or_else(|| anyhow!("{flag} {s}: expected BEAM@X:DIR (X in m, DIR one of x, y, z, ry, rz)"))?;
    let point = spec.point(p, flag).map_err(|e| anyhow!(e))?;
    let dof: Dof =
        d.parse().map_err(|_| anyhow!("{flag} {s}: direction `{}` is not one of x, y, z, ry, rz", d.trim()))?;
    Ok((point, dof))
}

/// Checks a speed (rpm) given on the command line: finite and not negative (the sense
/// of rotation is the model's `spin_direction`, not the sign of the speed).
pub fn check_rpm(rpm: f64, flag: &str) -> Result<f64> {
    if rpm.is_finite() && rpm >= 0.0 {
        Ok(rpm)
    } else if rpm < 0.0 {
        Err(anyhow!(
            "{flag} {rpm}: a speed is a magnitude in rpm and cannot be negative; the sense of rotation is the model's `spin_direction`"
        ))
    } else {
        Err(anyhow!("{flag} {rpm}: the speed must be finite and >= 0 (rpm)"))
    }
}

/// The speed of a model analysis: `--speed` if given, else the model's `speed_rpm`,
/// checked; with the name of where it came from for later errors.
pub fn speed_of(flag: Option<f64>, spec: &Model) -> Result<(f64, &'static str)> {
    match flag {
        Some(s) => Ok((check_rpm(s, "--speed")?, "--speed")),
        None => Ok((check_rpm(spec.spec.speed_rpm, "speed_rpm (model file)")?, "speed_rpm (model file)")),
    }
}

/// Most frequency points of `spindle frf --points`: 1 000 000 (24 MB of results, some
/// 50 MB of CSV); a receptance needs far fewer (the default is 1500).
pub const MAX_FRF_POINTS: usize = 1_000_000;

/// Most speeds of `spindle campbell --speeds FROM:TO:COUNT`: 10 000 (each is a static
/// solve and an eigen-solution, 0.1 to 1 s for the reference spindle; a diagram needs
/// tens).
pub const MAX_CAMPBELL_SPEEDS: usize = 10_000;

/// Standard output for a subcommand's results, buffered. Writes return `io::Error`s
/// instead of panicking as `print!` does; the binary ends quietly (exit code 0) when the
/// error is a closed pipe (`spindle modal M | head -1`). Call `flush()` at the end so
/// that its error is seen too.
pub fn stdout() -> std::io::BufWriter<std::io::Stdout> {
    std::io::BufWriter::new(std::io::stdout())
}

/// Writes `text` to `path` atomically (temporary file + rename), or to stdout for `None`.
pub fn emit(text: &str, path: Option<&Path>) -> Result<()> {
    match path {
        None => {
            use std::io::Write;
            let mut o = stdout();
            o.write_all(text.as_bytes())?;
            o.flush()?;
            Ok(())
        }
        Some(p) => {
            let tmp = p.with_extension("partial");
            std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, p).with_context(|| format!("renaming to {}", p.display()))?;
            Ok(())
        }
    }
}

/// The signal of the diagnosis verbs: a file, its sampling rate and the variable.
#[derive(clap::Args, Debug, Clone)]
pub struct SignalArgs {
    /// Signal file: .f64 (raw little-endian), .csv, .npy, .wav or MATLAB v5 .mat.
    pub signal: PathBuf,
    /// Sampling rate (Hz), when the file and its sidecar do not give it.
    #[arg(long)]
    pub fs: Option<f64>,
    /// MAT variable or `struct.field` path; CSV column (index or name); NPY column
    /// (index, or a column name of `spindle simulate`'s summary.json next to it, e.g.
    /// `shaft@0.0:y:acc`); WAV channel.
    #[arg(long)]
    pub var: Option<String>,
}

/// What `spindle simulate` wrote next to a signals file: its column names and output
/// sampling rate (Hz), from `summary.json` in the same directory.
fn simulate_summary(signal: &Path) -> Option<(Vec<String>, f64)> {
    let text = std::fs::read_to_string(signal.parent()?.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let cols = v["columns"].as_array()?.iter().map(|c| c.as_str().map(String::from)).collect::<Option<Vec<_>>>()?;
    Some((cols, v["sample_rate_hz"].as_f64()?))
}

/// The sampling rate (Hz) of a time column: the reciprocal of its median step, if the
/// column is increasing.
fn rate_of_time_column(t: &[f64]) -> Option<f64> {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() || d.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return None;
    }
    d.sort_by(f64::total_cmp);
    Some(1.0 / d[d.len() / 2])
}

impl SignalArgs {
    /// Signal arguments for `signal` with the file's own sampling rate and variable.
    pub fn new(signal: impl Into<PathBuf>) -> SignalArgs {
        SignalArgs { signal: signal.into(), fs: None, var: None }
    }

    /// Reads the signal; its sampling rate is `--fs`, else the file's or the sidecar's.
    ///
    /// Outputs of `spindle simulate` are read as they are: a `--var` column name of a
    /// `signals.npy` is looked up in the `summary.json` beside it, and the sampling rate
    /// comes from that summary, or for a CSV from its `t` column.
    pub fn load(&self) -> Result<(diag::io::Signal, f64)> {
        let ext = self.signal.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let summary = simulate_summary(&self.signal);
        let mut var = self.var.clone();
        if ext == "npy"
            && let (Some(name), Some((cols, _))) = (&self.var, &summary)
            && name.parse::<usize>().is_err()
        {
            let i = cols.iter().position(|c| c == name).ok_or_else(|| {
                anyhow!("--var {name}: no such column in {} (columns: {})", self.signal.display(), cols.join(", "))
            })?;
            var = Some(i.to_string());
        }
        let sig = diag::io::read_signal(&self.signal, &diag::io::ReadOptions { var })?;
        let from_t = || -> Option<f64> {
            if ext != "csv" {
                return None;
            }
            let t = diag::io::read_csv(&self.signal, Some("t")).ok()?;
            rate_of_time_column(&t)
        };
        let fs = self.fs.or(sig.fs).or(summary.map(|s| s.1)).or_else(from_t).ok_or_else(|| {
            anyhow!(
                "{}: no sampling rate in the file, a sidecar, a summary.json or a `t` column; give --fs HZ",
                self.signal.display()
            )
        })?;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(anyhow!("--fs {fs}: must be finite and > 0 (Hz)"));
        }
        Ok((sig, fs))
    }
}

/// A rate for display: rounded to a micro-hertz, so that `1 / (dt decimation)` prints as
/// `50000`, not `49999.99999999999`.
pub fn rounded(hz: f64) -> f64 {
    (hz * 1e6).round() / 1e6
}
