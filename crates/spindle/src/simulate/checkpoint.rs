//! Checkpoints of a run: everything a run carries from one step to the next, saved to a
//! file so that a killed run resumes where it was and ends bit-identical to an
//! uninterrupted one.
//!
//! What is saved: the integrator's state (the full or reduced [`newmark::State`], or the
//! modal [`newmark::ModalState`]), the condensed Newton's history (its predictor
//! extrapolates from the last steps, [`newmark::NewtonHistory`]), the per-ball warm
//! starts of the Jones bearings ([`bearing_jones::BearingState`]), the output rows
//! recorded so far and the counters. What is not: whatever the preparation rebuilds
//! identically from the case (matrices, reduction, cage tracks with their slip, noise,
//! applied at the end).
//!
//! File (little-endian): the magic `SPNDLCKP`, the format version (u32,
//! [`CHECKPOINT_VERSION`]), the payload's length (u64) and FNV-1a 64 hash (u64), then
//! the payload, bincode (standard configuration) of the tag given by the caller (a
//! sweep's case id and engine), the fingerprint of the engine's coordinates (`0` for
//! the full model's physical DOFs, else `ModalIntegrator::fingerprint` or
//! `DenseIntegrator::fingerprint`), the counters, the rows and the states. A file with
//! another magic, version, tag, hash, coordinates or shape is not used
//! ([`Resume::Ignored`], with the reason): a reduced state saved by a build whose
//! reduction or eigen-solution orders the modes otherwise has the same shape but other
//! meanings. Written to a temporary sibling and renamed: a file present is complete.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bearing_jones::BearingState;
use newmark::{ModalState, NewtonHistory, State};
use serde::{Deserialize, Serialize};

use super::{Engine, Response, Simulation};
use crate::error::{Error, Result};

/// Version of the checkpoint format; a file of another version is ignored. Version 2
/// adds the fingerprint of the engine's coordinates (version-1 files carry none, and
/// their reduced or modal states may mean other coordinates than this program's).
pub const CHECKPOINT_VERSION: u32 = 2;

/// Default wall time between two checkpoints of a run (s): 30 s, a loss of at most
/// that much work when a run is killed, against a save that takes milliseconds for the
/// paper's cases (the rows recorded so far dominate the file).
pub const DEFAULT_CHECKPOINT_EVERY_S: f64 = 30.0;

const MAGIC: &[u8; 8] = b"SPNDLCKP";
const HEADER: usize = 8 + 4 + 8 + 8;

#[derive(Serialize)]
struct PayloadOut<'a> {
    tag: &'a str,
    coordinates: u64,
    done: u64,
    iters: u64,
    max_it: u64,
    max_res: f64,
    run_time: f64,
    data: &'a [f64],
    engine: EngineOut<'a>,
    history: &'a NewtonHistory,
    bearings: &'a [Option<BearingState>],
}

#[derive(Serialize)]
enum EngineOut<'a> {
    Full(&'a State),
    Reduced(&'a State),
    Modal(&'a ModalState),
}

/// The same layout as [`PayloadOut`], owned.
#[derive(Deserialize)]
struct PayloadIn {
    tag: String,
    coordinates: u64,
    done: u64,
    iters: u64,
    max_it: u64,
    max_res: f64,
    run_time: f64,
    data: Vec<f64>,
    engine: EngineIn,
    history: NewtonHistory,
    bearings: Vec<Option<BearingState>>,
}

#[derive(Deserialize)]
enum EngineIn {
    Full(State),
    Reduced(State),
    Modal(ModalState),
}

/// What [`Simulation::resume`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Resume {
    /// No checkpoint file: the run starts at step 0.
    Absent,
    /// Resumed after this many steps.
    Resumed(usize),
    /// A checkpoint was there but not used (stale, foreign or corrupt), with the reason;
    /// the run starts at step 0.
    Ignored(String),
}

/// What a [`Checkpointing::hook`] asks for after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hook {
    /// Go on.
    Continue,
    /// Save a checkpoint now (besides the timed ones).
    Save,
    /// Save a checkpoint and stop the run without outputs, as a kill would.
    SaveAndStop,
}

/// The checkpoints of a run ([`Simulation::run_checkpointed`]).
pub struct Checkpointing<'a> {
    /// The checkpoint file.
    pub path: PathBuf,
    /// What identifies the run (checked on resumption).
    pub tag: String,
    /// Wall time between two checkpoints (s); infinite for none but the hook's.
    pub every_s: f64,
    /// Called after every step with the steps done (tests).
    pub hook: Option<Box<dyn FnMut(usize) -> Hook + 'a>>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

impl Engine {
    /// The fingerprint of the coordinates its state is in: `0` for the full model (the
    /// physical DOFs), the integrator's for the reduced and modal ones (their
    /// coordinates are the reduction's and the eigen-solution's: another program may
    /// build other ones of the same shape).
    fn coordinates(&self) -> u64 {
        match self {
            Engine::Full(..) => 0,
            Engine::Reduced(i, _) => i.fingerprint(),
            Engine::Modal(r) => r.integ.fingerprint(),
        }
    }
}

impl Simulation {
    /// Steps done so far.
    pub fn steps_done(&self) -> usize {
        self.done
    }

    /// Saves the run's state to `path` (atomically: a temporary sibling, then a rename)
    /// under `tag`.
    pub fn save_checkpoint(&self, path: &Path, tag: &str) -> Result<()> {
        let (engine, history) = match &self.engine {
            Engine::Full(i, s) => (EngineOut::Full(s), i.newton_history()),
            Engine::Reduced(i, s) => (EngineOut::Reduced(s), i.newton_history()),
            Engine::Modal(r) => (EngineOut::Modal(&r.state), r.integ.newton_history()),
        };
        let p = PayloadOut {
            tag,
            coordinates: self.engine.coordinates(),
            done: self.done as u64,
            iters: self.iters as u64,
            max_it: self.max_it as u64,
            max_res: self.max_res,
            run_time: self.run_time,
            data: &self.data,
            engine,
            history,
            bearings: self.nl.system().bearing_states(),
        };
        let payload = bincode::serde::encode_to_vec(&p, bincode::config::standard())
            .map_err(|e| Error::Solve(format!("encoding the checkpoint {}: {e}", path.display())))?;
        let mut bytes = Vec::with_capacity(HEADER + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        std::fs::write(&tmp, &bytes).map_err(|e| Error::io("writing", &tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            Error::io("renaming", path, e)
        })
    }

    /// Resumes a run not yet stepped from the checkpoint at `path` saved under `tag`; a
    /// missing file is [`Resume::Absent`], an unusable one [`Resume::Ignored`] (the run
    /// is then left at step 0, untouched).
    pub fn resume(&mut self, path: &Path, tag: &str) -> Result<Resume> {
        if self.done != 0 {
            return Err(Error::Input(format!("resuming from {}: the run has already taken steps", path.display())));
        }
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Resume::Absent),
            Err(e) => return Ok(Resume::Ignored(format!("cannot read it: {e}"))),
        };
        match self.restore(&bytes, tag) {
            Ok(()) => Ok(Resume::Resumed(self.done)),
            Err(reason) => Ok(Resume::Ignored(reason)),
        }
    }

    /// Restores from a checkpoint's bytes; on error the run is unchanged.
    fn restore(&mut self, bytes: &[u8], tag: &str) -> std::result::Result<(), String> {
        if bytes.len() < HEADER || &bytes[..8] != MAGIC {
            return Err("not a checkpoint file".into());
        }
        let word = |a: usize, b: usize| bytes[a..b].iter().rev().fold(0u64, |v, x| (v << 8) | u64::from(*x));
        let version = word(8, 12);
        if version != u64::from(CHECKPOINT_VERSION) {
            return Err(format!("format version {version}, this program writes {CHECKPOINT_VERSION}"));
        }
        let (len, hash) = (word(12, 20), word(20, 28));
        let payload = &bytes[HEADER..];
        if payload.len() as u64 != len || fnv1a(payload) != hash {
            return Err("truncated or corrupt (its length or hash does not match)".into());
        }
        let (p, _): (PayloadIn, usize) = bincode::serde::decode_from_slice(payload, bincode::config::standard())
            .map_err(|e| format!("cannot decode it: {e}"))?;
        if p.tag != tag {
            return Err(format!("it belongs to another run ({}, not {tag})", p.tag));
        }
        let ours = self.engine.coordinates();
        if p.coordinates != ours {
            return Err(format!(
                "its state is in other coordinates (fingerprint {:016x}, this run's {ours:016x}: another build's reduction or modal basis)",
                p.coordinates
            ));
        }
        let done = usize::try_from(p.done).map_err(|_| "step count out of range".to_string())?;
        let rows = done / self.dec;
        if done > self.nsteps || p.data.len() != rows * self.columns.len() {
            return Err(format!("{done} steps and {} values do not fit this run", p.data.len()));
        }
        // the bearings first: the only restore that cannot be undone is the engine's,
        // whose shape is checked before it is replaced
        let old_bearings = self.nl.system().bearing_states().to_vec();
        self.nl.system_mut().set_bearing_states(p.bearings).map_err(|e| e.to_string())?;
        let fail = |s: &mut Simulation, e: String| {
            let _ = s.nl.system_mut().set_bearing_states(old_bearings.clone());
            Err(e)
        };
        let r = match (&mut self.engine, p.engine) {
            (Engine::Full(i, s), EngineIn::Full(st)) if same_shape(s, &st) => {
                i.set_newton_history(p.history).map(|()| *s = st)
            }
            (Engine::Reduced(i, s), EngineIn::Reduced(st)) if same_shape(s, &st) => {
                i.set_newton_history(p.history).map(|()| *s = st)
            }
            (Engine::Modal(r), EngineIn::Modal(st)) if same_modal_shape(&r.state, &st) => {
                r.integ.set_newton_history(p.history).map(|()| {
                    r.state = st;
                    r.physical.take();
                })
            }
            _ => return fail(self, "its engine or state size differs from this run's".into()),
        };
        if let Err(e) = r {
            return fail(self, e.to_string());
        }
        self.done = done;
        self.iters = p.iters as usize;
        self.max_it = p.max_it as usize;
        self.max_res = p.max_res;
        self.run_time = p.run_time;
        self.data = p.data;
        Ok(())
    }

    /// Runs the remaining steps as [`Simulation::run`], saving a checkpoint every
    /// `ck.every_s` seconds of wall time (and when the hook asks). `Ok(None)` when the
    /// hook stopped the run. The checkpoint file is left in place (the caller removes it
    /// once the outputs are written).
    pub fn run_checkpointed(
        mut self,
        mut progress: Option<Box<dyn FnMut(f64)>>,
        mut ck: Checkpointing,
    ) -> Result<Option<Response>> {
        let chunk = (self.nsteps / 200).max(1);
        let t0 = Instant::now();
        let mut last = Instant::now();
        while self.done < self.nsteps {
            self.step()?;
            let hook = ck.hook.as_mut().map_or(Hook::Continue, |h| h(self.done));
            let timed = self.done.is_multiple_of(64) && last.elapsed().as_secs_f64() >= ck.every_s;
            if hook != Hook::Continue || timed {
                let run_time = self.run_time;
                self.run_time += t0.elapsed().as_secs_f64();
                self.save_checkpoint(&ck.path, &ck.tag)?;
                self.run_time = run_time;
                last = Instant::now();
                if hook == Hook::SaveAndStop {
                    return Ok(None);
                }
            }
            if self.done.is_multiple_of(chunk)
                && let Some(p) = progress.as_mut()
            {
                p(self.done as f64 / self.nsteps as f64);
            }
        }
        self.run_time += t0.elapsed().as_secs_f64();
        self.finish().map(Some)
    }
}

fn same_shape(a: &State, b: &State) -> bool {
    (a.x.len(), a.v.len(), a.a.len(), a.y.len(), a.f_nl.len(), a.jac.len(), a.f_ext.len())
        == (b.x.len(), b.v.len(), b.a.len(), b.y.len(), b.f_nl.len(), b.jac.len(), b.f_ext.len())
}

fn same_modal_shape(a: &ModalState, b: &ModalState) -> bool {
    (a.y.len(), a.f_nl.len(), a.jac.len(), a.f_ext.len(), a.modal().len())
        == (b.y.len(), b.f_nl.len(), b.jac.len(), b.f_ext.len(), b.modal().len())
}
