//! The spindle FE system: a validated [`ModelSpec`] meshed and assembled with fe-core,
//! its bearings (linear stand-ins or Jones models), preload mechanisms, static
//! preloaded equilibrium and the linearised analyses (modes, Campbell, FRF).
//!
//! Bearings: the relative displacement of bearing `b` is
//! `delta_b = u(shaft node) - u(outer node) + offset_b e_x`, where the outer node is the
//! housing node, the preload sleeve's node, or ground, and `offset_b` is the rigid
//! preload (the rings' axial offset from zero-load contact, along the bearing's loading
//! direction). The bearing force `f_b(delta_b)` (the load the inner ring puts on the
//! bearing, see `bearing-jones`) enters the equations as `T^T f_B` on the left-hand side.
//!
//! Constant-force preload: the outer rings of a spring-preloaded set sit on a sleeve, a
//! node of its own with the sleeve's mass, tied to the housing radially and in tilt by a
//! stiff sliding fit and axially by the soft preload spring. The spring's force acts
//! as a pair of opposite external forces on sleeve and housing (the spring is already
//! compressed at assembly), pushing the outer rings against the balls.

use anyhow::{Context, Result, anyhow, bail};
use bearing_jones::{Bearing, BearingOutput, BearingState, OperatingPoint};
use faer::Mat;
use fe_core::analysis::{self, ComplexModes, Damping, RealModes};
use fe_core::{BeamElement, Coupling5, Disk, Dof, FeModel, LinearSystem, Material, ShearCoefficient};

use crate::catalogue::Catalogue;
use crate::mesh::{BeamMesh, mesh_beam};
use crate::model::{
    BearingModelKind, DEFAULT_SLEEVE_MASS, DEFAULT_SLEEVE_RADIAL_STIFFNESS, ModelSpec, Point, PreloadSpec, ShearName,
    ShearSpec,
};

/// Tilt stiffness of a preload sleeve's sliding fit (N m/rad): the radial fit
/// stiffness spread over a 45 mm sleeve gives k L^2 / 12 = 1.7e5 N m/rad for 1e9 N/m;
/// the value scales with the radial stiffness given.
const SLEEVE_TILT_PER_RADIAL: f64 = 0.045 * 0.045 / 12.0;

/// How a bearing's force is computed.
pub enum BearingLaw {
    /// A linear spring (the model's `linear` stiffnesses).
    Linear(Box<Coupling5>),
    /// Jones' quasi-static model.
    Jones(Box<Bearing>),
}

/// One bearing placed in the FE system.
pub struct BearingSlot {
    /// Name in the model.
    pub name: String,
    /// Catalogue designation.
    pub type_name: String,
    /// Node of the inner ring (on a rotating beam).
    pub shaft_node: usize,
    /// Node of the outer ring, `None` for ground.
    pub outer_node: Option<usize>,
    /// Loading direction: +1 if a shaft displacement towards +x loads the bearing.
    pub direction: f64,
    /// Rigid preload: axial ring offset from zero-load contact along `direction` (m).
    pub offset: f64,
    /// Force law.
    pub law: BearingLaw,
    /// Coupling id in the FE model (its stiffness is the bearing's tangent).
    pub coupling: usize,
    /// Limiting speed of the bearing type (rpm, from the catalogue).
    pub limiting_speed_rpm: f64,
}

/// The sleeve of a constant-force preload.
pub struct PreloadSleeve {
    /// Set name.
    pub name: String,
    /// The sleeve's node.
    pub node: usize,
    /// Housing node, `None` for ground.
    pub housing: Option<usize>,
    /// Axial force (N, signed along x) of the preload spring on the sleeve.
    pub force_x: f64,
}

/// The static preloaded equilibrium at one speed.
pub struct StaticState {
    /// Spin speed (rad/s, signed).
    pub omega: f64,
    /// Displacements of all free DOFs (m, rad).
    pub x: Vec<f64>,
    /// Per bearing: relative displacement `delta` including the rigid offset.
    pub deltas: Vec<[f64; 5]>,
    /// Per bearing: force (load on the bearing, N and N m).
    pub forces: Vec<[f64; 5]>,
    /// Per bearing: tangent stiffness (SI).
    pub stiffness: Vec<[[f64; 5]; 5]>,
    /// Newton iterations used.
    pub iterations: usize,
}

/// The assembled spindle.
pub struct SpindleSystem {
    /// The model.
    pub spec: ModelSpec,
    /// Mesh of each beam.
    pub meshes: Vec<BeamMesh>,
    /// First node of each beam.
    pub first_node: Vec<usize>,
    /// The FE model (bearing couplings hold the current tangent stiffness).
    pub fe: FeModel,
    /// Bearings.
    pub bearings: Vec<BearingSlot>,
    /// Constant-preload sleeves.
    pub sleeves: Vec<PreloadSleeve>,
    /// Per-bearing warm-start states of the Jones solves.
    states: Vec<Option<BearingState>>,
}

fn shear(spec: ShearSpec) -> ShearCoefficient {
    match spec {
        ShearSpec::Named(ShearName::Hutchinson) => ShearCoefficient::Hutchinson,
        ShearSpec::Named(ShearName::Cowper) => ShearCoefficient::Cowper,
        ShearSpec::Named(ShearName::None) => ShearCoefficient::None,
        ShearSpec::Value(k) => ShearCoefficient::Value(k),
    }
}

impl SpindleSystem {
    /// Meshes and assembles `spec`; `extra` are points that must be nodes (outputs).
    pub fn build(spec: &ModelSpec, catalogue: &Catalogue, extra: &[Point]) -> Result<SpindleSystem> {
        check_radial_support(spec)?;
        let nb = spec.beams.len();
        // --- attachment points per beam -------------------------------------------
        let mut points: Vec<Vec<f64>> = vec![Vec::new(); nb];
        let mut add = |p: &Point| points[p.beam].push(p.x);
        let pp = |s: &str, f: &str| spec.parse_point(s, f).map_err(|e| anyhow!(e));
        for (i, d) in spec.disks.iter().enumerate() {
            add(&pp(&d.at, &format!("disks[{i}].at"))?);
        }
        for s in &spec.sleeves {
            let b = spec.beam_index(&s.beam).expect("validated");
            add(&Point { beam: b, x: s.x0 });
            add(&Point { beam: b, x: s.x1 });
        }
        for (i, s) in spec.springs.iter().enumerate() {
            add(&pp(&s.a, &format!("springs[{i}].a"))?);
            if let Some(p) = spec.parse_end(&s.b, "").map_err(|e| anyhow!(e))? {
                add(&p);
            }
        }
        for b in &spec.bearings {
            add(&pp(&b.shaft, "")?);
            if let Some(p) = spec.parse_end(&b.housing, "").map_err(|e| anyhow!(e))? {
                add(&p);
            }
        }
        // spring-preload sleeves attach to the housing at the mean outer-ring position
        let mut sleeve_points: Vec<Option<Point>> = Vec::new();
        for set in &spec.bearing_sets {
            if let PreloadSpec::Spring { .. } = set.preload {
                let mut hx = Vec::new();
                let mut beam = None;
                for n in &set.bearings {
                    let b = spec.bearings.iter().find(|b| &b.name == n).expect("validated");
                    if let Some(p) = spec.parse_end(&b.housing, "").map_err(|e| anyhow!(e))? {
                        beam = Some(p.beam);
                        hx.push(p.x);
                    }
                }
                let p = beam.map(|beam| Point { beam, x: hx.iter().sum::<f64>() / hx.len() as f64 });
                if let Some(p) = &p {
                    add(p);
                }
                sleeve_points.push(p);
            }
        }
        for p in extra {
            add(p);
        }
        // --- nodes and beam elements --------------------------------------------------
        let mut fe = FeModel::new();
        let mut meshes = Vec::with_capacity(nb);
        let mut first_node = Vec::with_capacity(nb);
        let kappa = shear(spec.shear);
        for (bi, beam) in spec.beams.iter().enumerate() {
            let mesh = mesh_beam(spec, bi, &points[bi]);
            let n0 = fe.add_nodes(mesh.x.len());
            for e in 0..mesh.n_elements() {
                let seg = &beam.segments[mesh.segment[e]];
                let m = spec.material(&seg.material, "").map_err(|e| anyhow!(e))?;
                let elem = BeamElement {
                    length: mesh.x[e + 1] - mesh.x[e],
                    outer_diameter: seg.od,
                    inner_diameter: seg.id,
                    material: Material {
                        youngs_modulus: m.youngs_modulus,
                        poisson_ratio: m.poisson_ratio,
                        density: m.density,
                    },
                    shear: kappa,
                };
                fe.add_beam(n0 + e, n0 + e + 1, elem, beam.rotating, 0.0)
                    .with_context(|| format!("beam `{}`, element {e}", beam.name))?;
            }
            first_node.push(n0);
            meshes.push(mesh);
        }
        let node_of = |p: &Point| -> usize {
            first_node[p.beam] + meshes[p.beam].node_at(p.x).expect("every attachment point is a node")
        };
        // --- sleeves (mass only) ----------------------------------------------------------
        for (i, s) in spec.sleeves.iter().enumerate() {
            let b = spec.beam_index(&s.beam).expect("validated");
            let mesh = &meshes[b];
            let (i0, i1) = (mesh.node_at(s.x0).expect("node"), mesh.node_at(s.x1).expect("node"));
            let volume = std::f64::consts::FRAC_PI_4 * (s.od * s.od - s.id * s.id) * (s.x1 - s.x0);
            let density = match (&s.material, s.density, s.mass) {
                (Some(m), _, _) => spec.material(m, "").map_err(|e| anyhow!(e))?.density * s.fill.unwrap_or(1.0),
                (_, Some(d), _) => d * s.fill.unwrap_or(1.0),
                (_, _, Some(m)) => m / volume,
                _ => unreachable!("validated: exactly one mass source"),
            };
            for e in i0..i1 {
                let n = first_node[b] + e;
                fe.add_sleeve(n, n + 1, mesh.x[e + 1] - mesh.x[e], s.od, s.id, density, spec.beams[b].rotating)
                    .with_context(|| format!("sleeves[{i}]"))?;
            }
        }
        // --- disks ----------------------------------------------------------------------------
        for (i, d) in spec.disks.iter().enumerate() {
            let p = pp(&d.at, "")?;
            let disk = match (d.mass, d.od) {
                (Some(m), _) => Disk {
                    mass: m,
                    diametral_inertia: d.diametral_inertia.unwrap_or(0.0),
                    polar_inertia: d.polar_inertia.unwrap_or(0.0),
                },
                (None, Some(od)) => {
                    let mat = spec.material(d.material.as_deref().unwrap_or(""), "").map_err(|e| anyhow!(e))?;
                    Disk::tube(od, d.id.unwrap_or(0.0), d.thickness.unwrap_or(0.0), mat.density)
                }
                _ => unreachable!("validated"),
            };
            fe.add_disk(node_of(&p), disk, spec.beams[p.beam].rotating).with_context(|| format!("disks[{i}]"))?;
        }
        // --- springs ------------------------------------------------------------------------
        for (i, s) in spec.springs.iter().enumerate() {
            let a = node_of(&pp(&s.a, "")?);
            let b = spec.parse_end(&s.b, "").map_err(|e| anyhow!(e))?.map(|p| node_of(&p));
            fe.add_coupling(a, b, Coupling5::diagonal(s.stiffness, s.damping))
                .with_context(|| format!("springs[{i}]"))?;
        }
        // --- preload sleeves ------------------------------------------------------------------
        let directions = spec.bearing_directions();
        let mut sleeves = Vec::new();
        let mut outer_override: Vec<Option<Option<usize>>> = vec![None; spec.bearings.len()];
        let mut offsets = vec![0.0; spec.bearings.len()];
        let mut sp = sleeve_points.into_iter();
        for set in &spec.bearing_sets {
            let members: Vec<usize> = set
                .bearings
                .iter()
                .map(|n| spec.bearings.iter().position(|b| &b.name == n).expect("validated"))
                .collect();
            match set.preload {
                PreloadSpec::Rigid { offset } => {
                    for &m in &members {
                        offsets[m] = offset;
                    }
                }
                PreloadSpec::Spring { force, spring_stiffness, sleeve_mass, sleeve_radial_stiffness } => {
                    let housing = sp.next().expect("one point per spring set").map(|p| node_of(&p));
                    let node = fe.add_nodes(1);
                    let m = sleeve_mass.unwrap_or(DEFAULT_SLEEVE_MASS);
                    // a ring of about the outer-ring radius: r = 30 mm
                    let r2 = 0.03f64 * 0.03;
                    fe.add_disk(node, Disk { mass: m, diametral_inertia: 0.5 * m * r2, polar_inertia: m * r2 }, false)?;
                    let kr = sleeve_radial_stiffness.unwrap_or(DEFAULT_SLEEVE_RADIAL_STIFFNESS);
                    let kt = kr * SLEEVE_TILT_PER_RADIAL;
                    fe.add_coupling(node, housing, Coupling5::diagonal([spring_stiffness, kr, kr, kt, kt], [0.0; 5]))
                        .with_context(|| format!("bearing set `{}`: preload sleeve", set.name))?;
                    // the set's bearings share a loading direction (tandem) or not; the spring
                    // pushes the sleeve so as to load the first bearing's contacts
                    let dir = directions[members[0]];
                    if members.iter().any(|&m| directions[m] != dir) {
                        bail!(
                            "bearing set `{}`: a constant-force preload needs all its bearings loaded in one direction (a tandem set)",
                            set.name
                        );
                    }
                    for &m in &members {
                        outer_override[m] = Some(Some(node));
                    }
                    // inner minus outer must move along `dir`: the outer ring is pushed along -dir
                    sleeves.push(PreloadSleeve { name: set.name.clone(), node, housing, force_x: -dir * force });
                }
            }
        }
        // --- bearings -------------------------------------------------------------------------
        let mut bearings = Vec::new();
        let mut states = Vec::new();
        for (i, b) in spec.bearings.iter().enumerate() {
            let shaft_node = node_of(&pp(&b.shaft, "")?);
            let outer_node = match outer_override[i] {
                Some(o) => o,
                None => spec.parse_end(&b.housing, "").map_err(|e| anyhow!(e))?.map(|p| node_of(&p)),
            };
            let entry = catalogue.get(&b.bearing_type).with_context(|| format!("bearings[{i}].type"))?;
            let (law, state) = match b.model {
                BearingModelKind::Linear => {
                    let l = b.linear.expect("validated");
                    let c = Coupling5::diagonal(
                        [l.axial, l.radial, l.radial, l.tilt, l.tilt],
                        [l.axial_damping, l.radial_damping, l.radial_damping, 0.0, 0.0],
                    );
                    (BearingLaw::Linear(Box::new(c)), None)
                }
                BearingModelKind::Jones => {
                    let t = entry.jones_type().with_context(|| format!("bearings[{i}]"))?;
                    let brg = Bearing::new(&t, directions[i], bearing_jones::RaceControl::Both)
                        .map_err(|e| anyhow!("bearings[{i}] ({}): {e}", b.name))?;
                    let st = brg.new_state();
                    (BearingLaw::Jones(Box::new(brg)), Some(st))
                }
            };
            let init = match &law {
                BearingLaw::Linear(c) => **c,
                BearingLaw::Jones(_) => Coupling5::diagonal([0.0; 5], [0.0; 5]),
            };
            let coupling =
                fe.add_coupling(shaft_node, outer_node, init).with_context(|| format!("bearings[{i}] ({})", b.name))?;
            bearings.push(BearingSlot {
                name: b.name.clone(),
                type_name: b.bearing_type.clone(),
                shaft_node,
                outer_node,
                direction: directions[i],
                offset: offsets[i],
                law,
                coupling,
                limiting_speed_rpm: entry.limiting_speed_rpm(),
            });
            states.push(state);
        }
        Ok(SpindleSystem { spec: spec.clone(), meshes, first_node, fe, bearings, sleeves, states })
    }

    /// Node at a point (which must have been a mesh point: attachment or `extra`).
    pub fn node(&self, p: &Point) -> Result<usize> {
        let n = self.meshes[p.beam].node_at(p.x).ok_or_else(|| {
            anyhow!(
                "no node at {}@{} (points used as outputs must be passed when building)",
                self.spec.beams[p.beam].name,
                p.x
            )
        })?;
        Ok(self.first_node[p.beam] + n)
    }

    /// Global DOF index of `dof` at point `p`.
    pub fn dof(&self, p: &Point, dof: Dof) -> Result<usize> {
        let n = self.node(p)?;
        self.fe.dof_index(n, dof).ok_or_else(|| anyhow!("DOF {dof:?} at node {n} is fixed"))
    }

    /// Number of free DOFs.
    pub fn n_dof(&self) -> usize {
        self.fe.n_dof()
    }

    /// Checks a speed (rpm) against every bearing's limiting speed (catalogue):
    /// beyond it the Jones model's centrifugal loads unload the inner contacts and the
    /// results have no meaning (or the stiffness becomes singular). `field` names the
    /// input in the error.
    pub fn check_speed(&self, rpm: f64, field: &str) -> Result<()> {
        if let Some(b) = self
            .bearings
            .iter()
            .filter(|b| rpm.abs() > bearing_jones::MAX_SPEED_MULTIPLE * b.limiting_speed_rpm)
            .min_by(|a, b| a.limiting_speed_rpm.total_cmp(&b.limiting_speed_rpm))
        {
            bail!(
                "{field} = {rpm} rpm is above {} times the limiting speed of bearing `{}` ({}: {:.0} rpm, catalogue `limiting_speed_rpm`), beyond the bearing model's range",
                bearing_jones::MAX_SPEED_MULTIPLE,
                b.name,
                b.type_name,
                b.limiting_speed_rpm
            );
        }
        Ok(())
    }

    /// Spin speed (rad/s, signed by the model's spin direction) for a speed in rpm.
    pub fn omega_from_rpm(&self, rpm: f64) -> f64 {
        self.spec.spin_direction * rpm * std::f64::consts::PI / 30.0
    }

    /// The static external load vector: the preload springs' forces.
    pub fn static_load(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.n_dof()];
        for s in &self.sleeves {
            if let Some(i) = self.fe.dof_index(s.node, Dof::Ux) {
                f[i] += s.force_x;
            }
            if let Some(h) = s.housing
                && let Some(i) = self.fe.dof_index(h, Dof::Ux)
            {
                f[i] -= s.force_x;
            }
        }
        f
    }

    /// Relative displacement of bearing `b` (inner minus outer, plus the rigid offset).
    pub fn bearing_delta(&self, b: usize, x: &[f64]) -> [f64; 5] {
        let s = &self.bearings[b];
        let mut d = [0.0; 5];
        for (k, dof) in Dof::ALL.iter().enumerate() {
            let ui = self.fe.dof_index(s.shaft_node, *dof).map_or(0.0, |i| x[i]);
            let uo = s.outer_node.and_then(|o| self.fe.dof_index(o, *dof)).map_or(0.0, |i| x[i]);
            d[k] = ui - uo;
        }
        d[0] += s.direction * s.offset;
        d
    }

    /// Adds `scale * T_b^T v` to `out` (the generalised forces of a bearing load `v`).
    fn scatter_bearing(&self, b: usize, v: &[f64; 5], scale: f64, out: &mut [f64]) {
        let s = &self.bearings[b];
        for (k, dof) in Dof::ALL.iter().enumerate() {
            if let Some(i) = self.fe.dof_index(s.shaft_node, *dof) {
                out[i] += scale * v[k];
            }
            if let Some(i) = s.outer_node.and_then(|o| self.fe.dof_index(o, *dof)) {
                out[i] -= scale * v[k];
            }
        }
    }

    /// Force and tangent of bearing `b` at `delta` and speed `omega` (rad/s), at the
    /// operating point `op` (ball and shaft angles). Linear bearings ignore the rigid
    /// offset (a linear stand-in carries no preload).
    pub fn bearing_eval(
        &mut self,
        b: usize,
        delta: &[f64; 5],
        op: &OperatingPoint,
        defects: &[bearing_jones::Defect],
        out: &mut BearingOutput,
    ) -> Result<()> {
        let slot = &self.bearings[b];
        match &slot.law {
            BearingLaw::Linear(c) => {
                let mut d = *delta;
                d[0] -= slot.direction * slot.offset;
                for i in 0..5 {
                    out.force[i] = (0..5).map(|j| c.stiffness[i][j] * d[j]).sum();
                }
                out.stiffness = c.stiffness;
                Ok(())
            }
            BearingLaw::Jones(brg) => {
                let st = self.states[b].as_mut().expect("Jones bearings have a state");
                brg.evaluate(delta, op, defects, st, out).map_err(|e| anyhow!("bearing `{}`: {e}", slot.name))
            }
        }
    }

    /// A fresh output buffer for bearing `b`.
    pub fn bearing_output(&self, b: usize) -> BearingOutput {
        match &self.bearings[b].law {
            BearingLaw::Jones(brg) => BearingOutput::new(brg),
            BearingLaw::Linear(_) => BearingOutput { force: [0.0; 5], stiffness: [[0.0; 5]; 5], balls: Vec::new() },
        }
    }

    /// Whether every bearing is linear (no static solve needed).
    pub fn all_linear(&self) -> bool {
        self.bearings.iter().all(|b| matches!(b.law, BearingLaw::Linear(_)))
    }

    /// Solves the static preloaded equilibrium `K x + T^T f_B(T x) = F_preload` at spin
    /// speed `omega` (rad/s) by Newton's method with the bearings' tangent stiffness
    /// (damped so that no bearing's relative displacement changes by more than 20 um in
    /// one iteration, which keeps the Hertzian contacts from being overshot from the
    /// unloaded start). Leaves every bearing coupling at its tangent at the solution.
    pub fn solve_static(&mut self, omega: f64) -> Result<StaticState> {
        // Jones bearings carry load only where something loads them: without any preload
        // (and the model has no other static load) they sit at zero-load contact with no
        // stiffness, and the "equilibrium" is a shaft held by nothing
        if !self.all_linear()
            && self.bearings.iter().all(|b| b.offset == 0.0)
            && self.sleeves.iter().all(|s| s.force_x == 0.0)
            && self.static_load().iter().all(|f| *f == 0.0)
        {
            bail!(
                "no bearing is preloaded (bearings in no bearing_sets entry, or zero preload): unloaded Jones bearings \
                 have no stiffness; give bearing_sets[].preload"
            );
        }
        let n = self.n_dof();
        let f_ext = self.static_load();
        let op = OperatingPoint { shaft_speed: omega, cage_angle: 0.0, shaft_angle: 0.0 };
        let nb = self.bearings.len();
        let mut outs: Vec<BearingOutput> = (0..nb).map(|b| self.bearing_output(b)).collect();
        let mut x = vec![0.0; n];
        let max_step = 20e-6;
        let mut iterations = 0;
        // structural stiffness without the bearings: bearings contribute through f_B
        let mut last_norm = f64::INFINITY;
        for it in 0..100 {
            iterations = it;
            // bearing forces and tangents at x
            let mut r = f_ext.clone();
            for b in 0..nb {
                let d = self.bearing_delta(b, &x);
                let mut o = std::mem::replace(
                    &mut outs[b],
                    BearingOutput { force: [0.0; 5], stiffness: [[0.0; 5]; 5], balls: Vec::new() },
                );
                self.bearing_eval(b, &d, &op, &[], &mut o)?;
                self.scatter_bearing(b, &o.force, -1.0, &mut r);
                let c = Coupling5 { stiffness: o.stiffness, damping: [[0.0; 5]; 5] };
                self.fe.set_coupling(self.bearings[b].coupling, c)?;
                outs[b] = o;
            }
            // structural part: r -= K_struct x, with K_struct = K_assembled - sum T^T K_B T
            let mats = self.fe.assemble()?;
            let kx = spmv(&mats.stiffness, &x);
            let mut kbx = vec![0.0; n];
            for b in 0..nb {
                let d = self.bearing_delta(b, &x);
                let mut dd = d;
                dd[0] -= self.bearings[b].direction * self.bearings[b].offset;
                let s = &outs[b].stiffness;
                let v: [f64; 5] = std::array::from_fn(|i| (0..5).map(|j| s[i][j] * dd[j]).sum());
                self.scatter_bearing(b, &v, 1.0, &mut kbx);
            }
            for i in 0..n {
                r[i] -= kx[i] - kbx[i];
            }
            let scale = f_ext
                .iter()
                .map(|v| v.abs())
                .fold(0.0, f64::max)
                .max(outs.iter().flat_map(|o| o.force[..3].iter().map(|v| v.abs())).fold(1.0, f64::max));
            let rnorm = r.iter().map(|v| v.abs()).fold(0.0, f64::max);
            // converged: residual force below 1e-9 of the largest load (round-off of the
            // assembled stiffness times displacement is ~1e-12 relative)
            if rnorm <= 1e-9 * scale {
                break;
            }
            if it == 99 {
                bail!(
                    "static preloaded equilibrium did not converge: residual {rnorm:.3e} N after 100 iterations (last {last_norm:.3e}); check the preloads (bearing_sets[].preload) and the speed"
                );
            }
            last_norm = rnorm;
            let dx = analysis::static_solve(&mats.stiffness, &r).map_err(|e| self.explain_static_failure(e, omega))?;
            // limit the largest change of any bearing's relative displacement
            let mut worst: f64 = 0.0;
            for b in 0..nb {
                let mut d1 = self.bearing_delta(b, &dx);
                d1[0] -= self.bearings[b].direction * self.bearings[b].offset;
                worst = worst.max(d1[..3].iter().map(|v| v.abs()).fold(0.0, f64::max));
            }
            let lambda = if worst > max_step { max_step / worst } else { 1.0 };
            for i in 0..n {
                x[i] += lambda * dx[i];
            }
        }
        let deltas: Vec<[f64; 5]> = (0..nb).map(|b| self.bearing_delta(b, &x)).collect();
        Ok(StaticState {
            omega,
            x,
            deltas,
            forces: outs.iter().map(|o| o.force).collect(),
            stiffness: outs.iter().map(|o| o.stiffness).collect(),
            iterations,
        })
    }

    /// Names the DOF of global index `i`: `beam@x:dir` (or the preload sleeve of a set).
    pub fn describe_dof(&self, i: usize) -> String {
        let names = ["x", "y", "z", "ry", "rz"];
        for (b, mesh) in self.meshes.iter().enumerate() {
            for (k, x) in mesh.x.iter().enumerate() {
                for (d, dof) in Dof::ALL.iter().enumerate() {
                    if self.fe.dof_index(self.first_node[b] + k, *dof) == Some(i) {
                        return format!("{}@{x}:{}", self.spec.beams[b].name, names[d]);
                    }
                }
            }
        }
        for sl in &self.sleeves {
            for (d, dof) in Dof::ALL.iter().enumerate() {
                if self.fe.dof_index(sl.node, *dof) == Some(i) {
                    return format!("preload sleeve of set `{}`:{}", sl.name, names[d]);
                }
            }
        }
        format!("DOF {i}")
    }

    /// The error of a failed static solve, with what in the model causes it.
    fn explain_static_failure(&self, e: fe_core::FeError, omega: f64) -> anyhow::Error {
        let rpm = format!("{:.0}", (omega * 30.0 / std::f64::consts::PI).abs());
        let fe_core::FeError::Singular { what: "stiffness", index, .. } = e else {
            return anyhow!("static preloaded equilibrium at {rpm} rpm: {e}");
        };
        let radial_springs = self.spec.springs.iter().any(|s| s.stiffness[1] > 0.0 || s.stiffness[2] > 0.0);
        let cause = if self.bearings.is_empty() && !radial_springs {
            "the model has no radial support: no bearing and no spring with radial stiffness (springs[].stiffness[1..2]) holds the shaft".to_string()
        } else if !self.all_linear()
            && self.bearings.iter().all(|b| b.offset == 0.0)
            && self.sleeves.iter().all(|s| s.force_x == 0.0)
        {
            "no bearing is preloaded (bearings in no bearing_sets entry, or zero preload): unloaded Jones bearings have no stiffness; give bearing_sets[].preload".to_string()
        } else {
            // a DOF with no stiffness at all, if there is one
            let k = match self.fe.assemble() {
                Ok(m) => m.stiffness,
                Err(_) => return anyhow!("static preloaded equilibrium at {rpm} rpm: {e}"),
            };
            let n = k.nrows();
            let diag: Vec<f64> = (0..n)
                .map(|j| {
                    let (cp, ri) = (k.symbolic().col_ptr(), k.symbolic().row_idx());
                    (cp[j]..cp[j + 1]).find(|&q| ri[q] == j).map_or(0.0, |q| k.val()[q])
                })
                .collect();
            let dmax = diag.iter().map(|v| v.abs()).fold(0.0, f64::max);
            match diag.iter().position(|v| v.is_nan() || v.abs() <= 1e-12 * dmax) {
                Some(j) => format!("{} has no stiffness (nothing holds it)", self.describe_dof(j)),
                None => format!(
                    "near {}: check the supports, the material data and the speed (bearings unloaded by centrifugal force)",
                    self.describe_dof(index.min(n.saturating_sub(1)))
                ),
            }
        };
        anyhow!("static preloaded equilibrium at {rpm} rpm: singular stiffness matrix (pivot {index}): {cause}")
    }

    /// Sets every bearing coupling to its tangent at the static state at `omega`
    /// (a static solve for Jones bearings; nothing to do for linear ones).
    pub fn linearise(&mut self, omega: f64) -> Result<Option<StaticState>> {
        if self.all_linear() {
            for b in &self.bearings {
                if let BearingLaw::Linear(c) = &b.law {
                    self.fe.set_coupling(b.coupling, **c)?;
                }
            }
            Ok(None)
        } else {
            self.solve_static(omega).map(Some)
        }
    }

    /// The structural damping model of the file.
    pub fn damping_model(&self) -> Damping {
        match self.spec.damping {
            Some(d) => match (d.modal_ratio, d.rayleigh_alpha, d.rayleigh_beta) {
                (Some(z), _, _) => Damping::Modal { ratio: z },
                (None, a, b) if a.is_some() || b.is_some() => {
                    Damping::Rayleigh { alpha: a.unwrap_or(0.0), beta: b.unwrap_or(0.0) }
                }
                _ => Damping::None,
            },
            None => Damping::None,
        }
    }

    /// The linearised system at spin speed `omega` (rad/s): bearings at their tangent
    /// (after a static solve), C including `omega G`, and the dense structural damping
    /// built from the non-rotating system at that bearing state.
    pub fn linear_system(&mut self, omega: f64) -> Result<(LinearSystem, Mat<f64>)> {
        self.linearise(omega)?;
        let mats = self.fe.assemble()?;
        let sys = mats.at_speed(omega, self.spec.centrifugal_softening);
        let c_struct = analysis::structural_damping(&sys.m, &sys.k, &self.damping_model())?;
        Ok((sys, c_struct))
    }

    /// `(uy, uz)` DOF pairs of rotating nodes, for whirl classification.
    pub fn whirl_pairs(&self) -> Vec<(usize, usize)> {
        self.fe
            .rotating_nodes()
            .into_iter()
            .filter_map(|n| Some((self.fe.dof_index(n, Dof::Uy)?, self.fe.dof_index(n, Dof::Uz)?)))
            .collect()
    }

    /// Undamped natural modes of the non-rotating linearised system at `omega`'s
    /// bearing state.
    pub fn natural_modes(&mut self, omega: f64, n_modes: usize) -> Result<RealModes> {
        self.linearise(omega)?;
        let mats = self.fe.assemble()?;
        let sys = mats.at_speed(0.0, false);
        Ok(analysis::natural_modes(&sys.m, &sys.k, n_modes)?)
    }

    /// Damped gyroscopic complex modes at `omega`.
    ///
    /// On the reduced modal basis of [`reduced_basis_size`] modes, with the structural
    /// damping projected on it ([`analysis::complex_modes_damped`]): no `n x n` matrix is
    /// built, so fine meshes beyond the dense limit run too.
    pub fn complex_modes(&mut self, omega: f64, n_modes: usize) -> Result<ComplexModes> {
        let sys = self.linear_system_sparse(omega)?;
        let pairs = self.whirl_pairs();
        let nb = reduced_basis_size(n_modes, self.n_dof());
        Ok(analysis::complex_modes_damped(&sys, &self.damping_model(), n_modes, &pairs, nb)?)
    }

    /// Receptance `out / in` (m/N or rad/(N m) ...) at frequencies `freqs_hz`, speed
    /// `omega` (modal superposition with the structural damping projected on the basis,
    /// [`analysis::receptance_damped`]).
    pub fn receptance(&mut self, omega: f64, input: usize, output: usize, freqs_hz: &[f64]) -> Result<Vec<faer::c64>> {
        let sys = self.linear_system_sparse(omega)?;
        Ok(analysis::receptance_damped(&sys, &self.damping_model(), input, output, freqs_hz)?)
    }

    /// The linearised sparse system at `omega` (bearings at their tangent, C with
    /// `omega G`), without the structural damping.
    fn linear_system_sparse(&mut self, omega: f64) -> Result<LinearSystem> {
        self.linearise(omega)?;
        let mats = self.fe.assemble()?;
        Ok(mats.at_speed(omega, self.spec.centrifugal_softening))
    }
}

/// Every beam must be held radially: connected to ground through a chain of bearings
/// (Jones, or linear with radial stiffness) and springs with radial stiffness. A beam
/// that is not would be a free rigid body: singular statics, 0 Hz modes.
fn check_radial_support(spec: &ModelSpec) -> Result<()> {
    let nb = spec.beams.len();
    // edges between beams; index nb is ground
    let mut edges: Vec<(usize, usize)> = Vec::new();
    let beam_of = |s: &str| -> Option<usize> { spec.parse_end(s, "").ok().map(|p| p.map_or(nb, |p| p.beam)) };
    for sp in &spec.springs {
        if (sp.stiffness[1] > 0.0 || sp.stiffness[2] > 0.0)
            && let (Some(a), Some(b)) = (beam_of(&sp.a), beam_of(&sp.b))
        {
            edges.push((a, b));
        }
    }
    for b in &spec.bearings {
        let radial = match b.model {
            BearingModelKind::Jones => true,
            BearingModelKind::Linear => b.linear.is_some_and(|l| l.radial > 0.0),
        };
        if radial && let (Some(a), Some(h)) = (beam_of(&b.shaft), beam_of(&b.housing)) {
            edges.push((a, h));
        }
    }
    let mut held = vec![false; nb + 1];
    held[nb] = true;
    loop {
        let mut changed = false;
        for &(a, b) in &edges {
            if held[a] != held[b] {
                held[a] = true;
                held[b] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    if let Some(i) = (0..nb).find(|&i| !held[i]) {
        bail!(
            "beams[{i}] (`{}`) has no radial support: no chain of bearings or springs with radial stiffness (stiffness[1], stiffness[2]) connects it to ground",
            spec.beams[i].name
        );
    }
    Ok(())
}

/// Size of the modal basis for reduced complex-mode analyses: 4x the number of modes
/// asked for, at least 40, at most the number of DOFs (the reduced-vs-full test of
/// fe-core shows the lowest modes converged to < 1e-4 with such a basis).
pub fn reduced_basis_size(n_modes: usize, n_dof: usize) -> usize {
    (4 * n_modes).max(40).min(n_dof)
}

/// Sparse matrix-vector product `A x`.
pub fn spmv(a: &faer::sparse::SparseColMat<usize, f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.nrows()];
    let cp = a.col_ptr();
    let ri = a.row_idx();
    let v = a.val();
    for j in 0..a.ncols() {
        let xj = x[j];
        for k in cp[j]..cp[j + 1] {
            y[ri[k]] += v[k] * xj;
        }
    }
    y
}
