//! The validation report: each area contributes rows; a row is a named check with the
//! value obtained, the reference it is compared with, and a verdict.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

mod bearing;
mod diag;
mod fe;
mod newmark;
mod paper;
mod spindle;

/// Settings shared by every group.
pub struct Ctx {
    /// Workspace root.
    pub root: PathBuf,
    /// Where reports and figures go.
    pub out_dir: PathBuf,
    /// Shorter runs where a group has a long and a short variant.
    pub quick: bool,
    /// Run only this group.
    pub only: Option<String>,
    /// Extra report sections (markdown) contributed by the groups, with their group.
    pub sections: std::sync::Mutex<Vec<(String, String)>>,
}

impl Ctx {
    pub fn new(root: PathBuf) -> Self {
        let out_dir = root.join("target").join("validate");
        Ctx { root, out_dir, quick: false, only: None, sections: Default::default() }
    }
    /// Adds a markdown section to the report, under `group`.
    pub fn section(&self, group: &str, markdown: String) {
        self.sections.lock().expect("report sections").push((group.to_string(), markdown));
    }
    /// Path of a file under `data/`.
    #[allow(dead_code)]
    pub fn data(&self, rel: &str) -> PathBuf {
        self.root.join("data").join(rel)
    }
}

/// What a row is: a check against an independent reference (a closed form, another
/// code, the paper, measured data), a consistency check of the code against itself (the
/// same formula on both sides), or a value reported without a criterion.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Validation,
    Consistency,
    Info,
}

/// One line of the report.
pub struct Row {
    pub name: String,
    pub value: String,
    pub reference: String,
    pub pass: bool,
    pub kind: Kind,
}

impl Row {
    /// A row comparing `value` with `reference` at relative tolerance `rel_tol`.
    #[allow(dead_code)]
    pub fn rel(name: impl Into<String>, value: f64, reference: f64, rel_tol: f64) -> Row {
        let err = ((value - reference) / reference).abs();
        Row {
            name: name.into(),
            value: format!("{value:.6e}"),
            reference: format!("{reference:.6e} (rel err {err:.2e} <= {rel_tol:.1e})"),
            pass: value.is_finite() && err <= rel_tol,
            kind: Kind::Validation,
        }
    }
    /// Marks the row as a consistency check (the code against itself).
    #[allow(dead_code)]
    pub fn consistency(mut self) -> Row {
        self.kind = Kind::Consistency;
        self
    }
    /// A value reported without a criterion.
    #[allow(dead_code)]
    pub fn info(name: impl Into<String>, value: impl Into<String>, note: impl Into<String>) -> Row {
        Row { name: name.into(), value: value.into(), reference: note.into(), pass: true, kind: Kind::Info }
    }
    /// A row with free-form text and a verdict.
    #[allow(dead_code)]
    pub fn check(name: impl Into<String>, value: impl Into<String>, reference: impl Into<String>, pass: bool) -> Row {
        Row { name: name.into(), value: value.into(), reference: reference.into(), pass, kind: Kind::Validation }
    }
    /// A row for a group that could not run at all.
    pub fn error(name: impl Into<String>, err: impl std::fmt::Display) -> Row {
        Row {
            name: name.into(),
            value: format!("error: {err}"),
            reference: String::new(),
            pass: false,
            kind: Kind::Validation,
        }
    }
}

type GroupFn = fn(&Ctx) -> anyhow::Result<Vec<Row>>;

const GROUPS: &[(&str, GroupFn)] = &[
    ("fe", fe::rows),
    ("bearing", bearing::rows),
    ("newmark", newmark::rows),
    ("diag", diag::rows),
    ("spindle", spindle::rows),
    ("paper", paper::rows),
];

pub fn run(ctx: &mut Ctx) -> ExitCode {
    if let Err(e) = std::fs::create_dir_all(&ctx.out_dir) {
        eprintln!("cannot create {}: {e}", ctx.out_dir.display());
        return ExitCode::FAILURE;
    }
    let mut all: Vec<(String, Row)> = Vec::new();
    for (group, f) in GROUPS {
        if ctx.only.as_deref().is_some_and(|o| o != *group) {
            continue;
        }
        let t0 = Instant::now();
        let rows = match f(ctx) {
            Ok(r) => r,
            Err(e) => vec![Row::error(format!("{group}: group failed"), format!("{e:#}"))],
        };
        eprintln!("[{group}] {} rows in {:.1} s", rows.len(), t0.elapsed().as_secs_f64());
        all.extend(rows.into_iter().map(|r| (group.to_string(), r)));
    }
    let mut failed = 0;
    let mut passed = 0;
    let mut consistency = 0;
    let mut info = 0;
    for (_, r) in &all {
        match (r.kind, r.pass) {
            (Kind::Info, _) => info += 1,
            (_, false) => failed += 1,
            (Kind::Consistency, true) => consistency += 1,
            (Kind::Validation, true) => passed += 1,
        }
    }
    let totals = format!(
        "{} rows: {passed} validation checks passed, {consistency} consistency checks passed, {failed} failed, {info} reported without a criterion",
        all.len()
    );
    let report = render_report(ctx, &all, &totals);
    // the console gets the table only
    let mut table = String::new();
    for (g, r) in &all {
        table.push_str(&row_line(g, r));
    }
    print!("{table}\n{totals}\n");
    let path = ctx.out_dir.join("report.md");
    if let Err(e) = std::fs::write(&path, &report) {
        eprintln!("cannot write {}: {e}", path.display());
        return ExitCode::FAILURE;
    }
    eprintln!("report written to {}", path.display());
    if failed > 0 || all.is_empty() { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

fn row_line(g: &str, r: &Row) -> String {
    let verdict = match (r.kind, r.pass) {
        (Kind::Info, _) => "info",
        (_, false) => "FAIL",
        (Kind::Consistency, true) => "pass (consistency)",
        (Kind::Validation, true) => "pass",
    };
    format!("| {g} | {} | {} | {} | {verdict} |\n", r.name, r.value, r.reference)
}

/// What each group checks, for the report.
const GROUP_TEXT: &[(&str, &str)] = &[
    (
        "fe",
        "Finite elements (fe-core): Nelson's Timoshenko element against closed-form beams (cantilever, pinned and free beams, axial force), its convergence orders, the symmetry and definiteness of the element matrices, gyroscopic whirl against a rigid-disk closed form.",
    ),
    (
        "bearing",
        "Jones' ball bearing (bearing-jones): Hertz contact against exact and chart values, the zero-speed closed form, the analytic tangent against central differences, mirror symmetry, stiffness against speed, the gyroscopic moment, fault frequencies, defects, and the paper's Fig. 10 stiffness level under the preload readings.",
    ),
    (
        "newmark",
        "Time integration (newmark): exact SDOF responses, second-order convergence (also HHT-alpha), energy with a skew gyroscopic matrix, nonlinear oscillators against RK4, the condensed Newton against a full one.",
    ),
    (
        "diag",
        "Diagnosis (diag): amplitude-correct spectra, the kurtogram and the fault identification on synthetic impulse trains with known answers, and on the measured MFPT records.",
    ),
    (
        "spindle",
        "The reference spindle (model files): its linear modes and FRF against an independent FE code, the paper's FRF peaks, the Jones spindle under three preload readings, whirl signs, model-file errors.",
    ),
    (
        "paper",
        "The paper's section 5 (Li, Cao, Chen 2015): the six defect cases on the reference spindle, each diagnosed from the nose acceleration on 0.2, 0.5 and 1.0 s of record, at two time steps and once made to look measured (accelerometer noise, cage slip); the front bearing's stiffness history. Rows that compare the simulation with the kinematics it was built from are consistency checks, not validation.",
    ),
];

/// The markdown report: per group a paragraph, its rows, its extra sections and links to
/// its figures (the PNG files in the output folder whose names start with the group).
fn render_report(ctx: &Ctx, all: &[(String, Row)], totals: &str) -> String {
    let mut out = String::from("# Validation report\n\n");
    out.push_str(&format!("{totals}.\n\n"));
    let mut figures: Vec<String> = std::fs::read_dir(&ctx.out_dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".png"))
                .collect()
        })
        .unwrap_or_default();
    figures.sort();
    let sections = ctx.sections.lock().expect("report sections");
    for (group, text) in GROUP_TEXT {
        let rows: Vec<&Row> = all.iter().filter(|(g, _)| g == group).map(|(_, r)| r).collect();
        if rows.is_empty() {
            continue;
        }
        out.push_str(&format!(
            "## {group}\n\n{text}\n\n| group | check | value | reference | verdict |\n|---|---|---|---|---|\n"
        ));
        for r in rows {
            out.push_str(&row_line(group, r));
        }
        out.push('\n');
        for (g, md) in sections.iter() {
            if g == group {
                out.push_str(md);
                out.push_str("\n\n");
            }
        }
        let figs: Vec<&String> = figures.iter().filter(|f| f.starts_with(&format!("{group}_"))).collect();
        if !figs.is_empty() {
            out.push_str("Figures:\n\n");
            for f in figs {
                out.push_str(&format!("- [{f}]({f})\n\n  ![{f}]({f})\n"));
            }
            out.push('\n');
        }
    }
    out
}
