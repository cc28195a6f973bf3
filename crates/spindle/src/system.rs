//! The spindle FE system: a resolved [`Model`] meshed and assembled with fe-core,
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

use crate::error::{Context, Error, Result, bail, input, solve};
use bearing_jones::{Bearing, BearingOutput, BearingState, OperatingPoint};
use faer::Mat;
use fe_core::analysis::{self, ComplexModes, Damping, RealModes};
use fe_core::element::TaperedBeamElement;
use fe_core::{BeamElement, Coupling5, Disk, Dof, FeModel, LinearSystem};

use crate::catalogue::Catalogue;
use crate::mesh::{BeamMesh, mesh_beam};
use crate::model::{BearingModel, DEFAULT_SLEEVE_MASS, DEFAULT_SLEEVE_RADIAL_STIFFNESS, Model, Point, PreloadSpec};

/// Tilt stiffness of a preload sleeve's sliding fit (N m/rad): the radial fit
/// stiffness spread over a 45 mm sleeve gives k L^2 / 12 = 1.7e5 N m/rad for 1e9 N/m;
/// the value scales with the radial stiffness given.
const SLEEVE_TILT_PER_RADIAL: f64 = 0.045 * 0.045 / 12.0;

/// How a bearing's force is computed.
#[derive(Clone)]
pub enum BearingLaw {
    /// A linear spring (the model's `linear` stiffnesses).
    Linear(Box<Coupling5>),
    /// Jones' quasi-static model.
    Jones(Box<Bearing>),
}

/// One bearing placed in the FE system.
#[derive(Clone)]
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
#[derive(Clone)]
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
#[derive(Clone)]
pub struct SpindleSystem {
    /// The model.
    pub model: Model,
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
    /// Coupling id of every spring of the model, in model order.
    spring_couplings: Vec<usize>,
    /// The weight `M a_g` of the model's masses under its `gravity` (N, N m), zeros
    /// without gravity.
    gravity_load: Vec<f64>,
}

/// The consistent nodal weights `M a_g` of `gravity` (m/s^2, model axes): the mass
/// matrix applied to the rigid translation field `a_g` on every node's `ux, uy, uz`.
fn gravity_load(fe: &FeModel, gravity: Option<[f64; 3]>) -> Result<Vec<f64>> {
    let n = fe.n_dof();
    let Some(g) = gravity.filter(|g| g.iter().any(|v| *v != 0.0)) else { return Ok(vec![0.0; n]) };
    let mut a = vec![0.0; n];
    for node in 0..fe.n_nodes() {
        for (dof, gk) in [(Dof::Ux, g[0]), (Dof::Uy, g[1]), (Dof::Uz, g[2])] {
            if let Some(i) = fe.dof_index(node, dof) {
                a[i] = gk;
            }
        }
    }
    let mats = fe.assemble()?;
    Ok(fe_core::sparse::mul_vec(&mats.mass, &a))
}

/// Attachment points: the positions (m) of each beam that must be nodes, and the housing
/// point of every spring-preloaded set's sleeve (the mean of its outer-ring positions,
/// `None` on ground), in set order.
struct Attachments {
    per_beam: Vec<Vec<f64>>,
    spring_sleeves: Vec<Option<Point>>,
}

fn attachments(model: &Model, extra: &[Point]) -> Attachments {
    let mut per_beam: Vec<Vec<f64>> = vec![Vec::new(); model.spec.beams.len()];
    let mut add = |p: &Point| per_beam[p.beam].push(p.x);
    model.disks.iter().chain(&model.point_masses).for_each(|d| add(&d.at));
    for s in &model.sleeves {
        add(&s.from);
        add(&s.to);
    }
    for s in &model.springs {
        add(&s.a);
        s.b.iter().for_each(&mut add);
    }
    for b in &model.bearings {
        add(&b.shaft);
        b.housing.iter().for_each(&mut add);
    }
    let mut spring_sleeves = Vec::new();
    for set in model.sets.iter().filter(|s| matches!(s.preload, PreloadSpec::Spring { .. })) {
        let hs: Vec<Point> = set.members.iter().filter_map(|&m| model.bearings[m].housing).collect();
        let p = hs.first().map(|h| Point { beam: h.beam, x: hs.iter().map(|p| p.x).sum::<f64>() / hs.len() as f64 });
        p.iter().for_each(&mut add);
        spring_sleeves.push(p);
    }
    extra.iter().for_each(add);
    Attachments { per_beam, spring_sleeves }
}

/// The FE model under construction, with the meshes that locate points on it.
struct Builder<'a> {
    model: &'a Model,
    fe: FeModel,
    meshes: Vec<BeamMesh>,
    first_node: Vec<usize>,
}

impl Builder<'_> {
    /// Meshes every beam and adds its elements.
    fn beams<'a>(model: &'a Model, points: &[Vec<f64>]) -> Result<Builder<'a>> {
        let mut fe = FeModel::new();
        let (mut meshes, mut first_node) = (Vec::new(), Vec::new());
        for (bi, beam) in model.spec.beams.iter().enumerate() {
            let mesh = mesh_beam(beam, &points[bi]);
            let n0 = fe.add_nodes(mesh.x.len());
            for e in 0..mesh.n_elements() {
                let sec = &model.sections[bi][mesh.segment[e]];
                let length = mesh.x[e + 1] - mesh.x[e];
                let (material, shear) = (sec.material, model.shear);
                let added = if sec.tapered() {
                    // the element's end sections on the segment's linear taper
                    let ((od0, id0), (od1, id1)) = (sec.diameters_at(mesh.x[e]), sec.diameters_at(mesh.x[e + 1]));
                    let elem = TaperedBeamElement {
                        length,
                        outer_diameter: [od0, od1],
                        inner_diameter: [id0, id1],
                        material,
                        shear,
                    };
                    fe.add_tapered_beam(n0 + e, n0 + e + 1, elem, beam.rotating, 0.0)
                } else {
                    let elem = BeamElement { length, outer_diameter: sec.od, inner_diameter: sec.id, material, shear };
                    fe.add_beam(n0 + e, n0 + e + 1, elem, beam.rotating, 0.0)
                };
                added.context_with(|| format!("beam `{}`, element {e}", beam.name))?;
            }
            first_node.push(n0);
            meshes.push(mesh);
        }
        Ok(Builder { model, fe, meshes, first_node })
    }

    /// The node at an attachment point (every one is a node of its beam's mesh).
    fn node(&self, p: &Point) -> Result<usize> {
        let n = self.meshes[p.beam]
            .node_at(p.x)
            .ok_or_else(|| solve!("internal: no node at {}@{} of the mesh", self.model.beam_name(p.beam), p.x))?;
        Ok(self.first_node[p.beam] + n)
    }

    /// Mass sleeves: the tube's mass and inertia on every element they cover.
    fn sleeves(&mut self) -> Result<()> {
        for (i, s) in self.model.sleeves.iter().enumerate() {
            let b = s.from.beam;
            let (n0, n1) = (self.node(&s.from)?, self.node(&s.to)?);
            let rotating = self.model.rotating(b);
            for n in n0..n1 {
                let e = n - self.first_node[b];
                let len = self.meshes[b].x[e + 1] - self.meshes[b].x[e];
                self.fe
                    .add_sleeve(n, n + 1, len, s.od, s.id, s.density, rotating)
                    .context_with(|| format!("sleeves[{i}]"))?;
            }
        }
        Ok(())
    }

    /// Disks and point masses (a point mass is a disk with its own inertias).
    fn disks(&mut self) -> Result<()> {
        for (i, d) in self.model.disks.iter().enumerate() {
            let n = self.node(&d.at)?;
            self.fe.add_disk(n, d.disk, self.model.rotating(d.at.beam)).context_with(|| format!("disks[{i}]"))?;
        }
        for (i, d) in self.model.point_masses.iter().enumerate() {
            let n = self.node(&d.at)?;
            let rotating = self.model.rotating(d.at.beam);
            self.fe.add_disk(n, d.disk, rotating).context_with(|| format!("point_masses[{i}]"))?;
        }
        Ok(())
    }

    /// The springs' couplings, at their coefficients at rest (a speed table is applied at
    /// each speed by [`SpindleSystem::apply_speed`]); returns their coupling ids.
    fn springs(&mut self) -> Result<Vec<usize>> {
        let mut ids = Vec::with_capacity(self.model.springs.len());
        for (i, s) in self.model.springs.iter().enumerate() {
            let a = self.node(&s.a)?;
            let b = s.b.map(|p| self.node(&p)).transpose()?;
            ids.push(self.fe.add_coupling(a, b, s.law.at_rpm(0.0)).context_with(|| format!("springs[{i}]"))?);
        }
        Ok(ids)
    }

    /// Preload: the rigid offsets of every bearing, and for each spring-preloaded set a
    /// sleeve node that carries the set's outer rings.
    fn preload(&mut self, spring_sleeves: &[Option<Point>]) -> Result<Preload> {
        let nb = self.model.bearings.len();
        let mut p = Preload { sleeves: Vec::new(), outer: vec![None; nb], offsets: vec![0.0; nb] };
        let mut housings = spring_sleeves.iter();
        for set in &self.model.sets {
            match set.preload {
                PreloadSpec::Rigid { offset } => set.members.iter().for_each(|&m| p.offsets[m] = offset),
                PreloadSpec::Spring { force, spring_stiffness, sleeve_mass, sleeve_radial_stiffness } => {
                    let housing = match housings.next().copied().flatten() {
                        Some(h) => Some(self.node(&h)?),
                        None => None,
                    };
                    let node = self.fe.add_nodes(1);
                    let m = sleeve_mass.unwrap_or(DEFAULT_SLEEVE_MASS);
                    // a ring of about the outer-ring radius: r = 30 mm
                    let r2 = 0.03f64 * 0.03;
                    let ring = Disk { mass: m, diametral_inertia: 0.5 * m * r2, polar_inertia: m * r2 };
                    self.fe.add_disk(node, ring, false)?;
                    let kr = sleeve_radial_stiffness.unwrap_or(DEFAULT_SLEEVE_RADIAL_STIFFNESS);
                    let kt = kr * SLEEVE_TILT_PER_RADIAL;
                    self.fe
                        .add_coupling(node, housing, Coupling5::diagonal([spring_stiffness, kr, kr, kt, kt], [0.0; 5]))
                        .context_with(|| format!("bearing set `{}`: preload sleeve", set.name))?;
                    // the set's bearings share a loading direction (checked when the model
                    // was resolved); inner minus outer must move along it, so the spring
                    // pushes the outer rings along -dir
                    let dir = self.model.bearings[set.members[0]].direction;
                    set.members.iter().for_each(|&m| p.outer[m] = Some(Some(node)));
                    p.sleeves.push(PreloadSleeve { name: set.name.clone(), node, housing, force_x: -dir * force });
                }
            }
        }
        Ok(p)
    }

    /// The bearings: their force laws and their couplings in the FE model.
    fn bearings(
        &mut self,
        catalogue: &Catalogue,
        pre: &Preload,
    ) -> Result<(Vec<BearingSlot>, Vec<Option<BearingState>>)> {
        let mut slots = Vec::new();
        let mut states = Vec::new();
        for (i, b) in self.model.bearings.iter().enumerate() {
            let shaft_node = self.node(&b.shaft)?;
            let outer_node = match pre.outer[i] {
                Some(o) => o,
                None => b.housing.map(|p| self.node(&p)).transpose()?,
            };
            let entry = catalogue.get(&b.type_name).context_with(|| format!("bearings[{i}].type"))?;
            let (law, state) = match &b.model {
                BearingModel::Linear(l) => (BearingLaw::Linear(Box::new(l.at_rpm(0.0))), None),
                BearingModel::Jones => {
                    let t = entry.jones_type().context_with(|| format!("bearings[{i}]"))?;
                    let brg = Bearing::new(&t, b.direction, bearing_jones::RaceControl::Both)
                        .map_err(|e| input!("bearings[{i}] ({}): {e}", b.name))?;
                    let st = brg.new_state();
                    (BearingLaw::Jones(Box::new(brg)), Some(st))
                }
            };
            let init = match &law {
                BearingLaw::Linear(c) => **c,
                BearingLaw::Jones(_) => Coupling5::diagonal([0.0; 5], [0.0; 5]),
            };
            let coupling = self
                .fe
                .add_coupling(shaft_node, outer_node, init)
                .context_with(|| format!("bearings[{i}] ({})", b.name))?;
            slots.push(BearingSlot {
                name: b.name.clone(),
                type_name: b.type_name.clone(),
                shaft_node,
                outer_node,
                direction: b.direction,
                offset: pre.offsets[i],
                law,
                coupling,
                limiting_speed_rpm: entry.limiting_speed_rpm(),
            });
            states.push(state);
        }
        Ok((slots, states))
    }
}

/// What the preload adds: the sleeves, the outer node of each bearing that sits on one
/// (`Some(node)`; `None` where the bearing's own housing point applies), and the rigid
/// offsets (m).
struct Preload {
    sleeves: Vec<PreloadSleeve>,
    outer: Vec<Option<Option<usize>>>,
    offsets: Vec<f64>,
}

impl SpindleSystem {
    /// Meshes and assembles `model`; `extra` are points that must be nodes (outputs,
    /// force inputs).
    ///
    /// Phases: attachment points, beams, mass sleeves, disks, springs, preload sleeves,
    /// bearings.
    pub fn build(model: &Model, catalogue: &Catalogue, extra: &[Point]) -> Result<SpindleSystem> {
        let att = attachments(model, extra);
        let mut b = Builder::beams(model, &att.per_beam)?;
        b.sleeves()?;
        b.disks()?;
        let spring_couplings = b.springs()?;
        let pre = b.preload(&att.spring_sleeves)?;
        let (bearings, states) = b.bearings(catalogue, &pre)?;
        let Builder { fe, meshes, first_node, .. } = b;
        let sleeves = pre.sleeves;
        let gravity_load = gravity_load(&fe, model.spec.gravity)?;
        Ok(SpindleSystem {
            model: model.clone(),
            meshes,
            first_node,
            fe,
            bearings,
            sleeves,
            states,
            spring_couplings,
            gravity_load,
        })
    }

    /// Sets the speed-dependent linear springs and bearings (`speed_table`,
    /// `linear_table`) to their coefficients at spin speed `omega` (rad/s; the table is
    /// looked up at `|omega|` in rpm). Constant laws are left as built.
    pub fn apply_speed(&mut self, omega: f64) -> Result<()> {
        let rpm = omega.abs() * 30.0 / std::f64::consts::PI;
        for (s, &id) in self.model.springs.iter().zip(&self.spring_couplings) {
            if s.law.speed_dependent() {
                self.fe.set_coupling(id, s.law.at_rpm(rpm))?;
            }
        }
        for (b, slot) in self.model.bearings.iter().zip(self.bearings.iter_mut()) {
            if let (BearingModel::Linear(l), BearingLaw::Linear(c)) = (&b.model, &mut slot.law)
                && l.speed_dependent()
            {
                **c = l.at_rpm(rpm);
                self.fe.set_coupling(slot.coupling, **c)?;
            }
        }
        Ok(())
    }

    /// Largest relative asymmetry of the assembled stiffness, `max |K - K^T| / max |K|`
    /// (0 for a symmetric K): cross-coupled springs and bearings (`kyz != kzy`) make K
    /// non-symmetric (circulatory), and so, slightly, does the Jones tangent. The
    /// undamped natural modes are those of the symmetric part of K; the damped complex
    /// modes, the FRF and the time integration keep the whole K.
    pub fn stiffness_asymmetry(&self) -> Result<f64> {
        let k = self.fe.assemble()?.stiffness;
        let (cp, ri, v) = (k.symbolic().col_ptr(), k.symbolic().row_idx(), k.val());
        let at = |i: usize, j: usize| ri[cp[j]..cp[j + 1]].binary_search(&i).map_or(0.0, |q| v[cp[j] + q]);
        let (mut kmax, mut skew) = (0.0f64, 0.0f64);
        for j in 0..k.ncols() {
            for q in cp[j]..cp[j + 1] {
                kmax = kmax.max(v[q].abs());
                skew = skew.max((v[q] - at(j, ri[q])).abs());
            }
        }
        Ok(if kmax > 0.0 { skew / kmax } else { 0.0 })
    }

    /// Node at a point (which must have been a mesh point: attachment or `extra`).
    pub fn node(&self, p: &Point) -> Result<usize> {
        let n = self.meshes[p.beam].node_at(p.x).ok_or_else(|| {
            input!(
                "no node at {}@{} (points used as outputs must be passed when building)",
                self.model.beam_name(p.beam),
                p.x
            )
        })?;
        Ok(self.first_node[p.beam] + n)
    }

    /// Global DOF index of `dof` at point `p`.
    pub fn dof(&self, p: &Point, dof: Dof) -> Result<usize> {
        let n = self.node(p)?;
        self.fe.dof_index(n, dof).ok_or_else(|| input!("DOF {dof:?} at node {n} is fixed"))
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
        self.model.omega_from_rpm(rpm)
    }

    /// The static external load vector: the preload springs' forces and the weight
    /// under the model's `gravity`.
    pub fn static_load(&self) -> Vec<f64> {
        let mut f = self.preload_load();
        for (fi, g) in f.iter_mut().zip(&self.gravity_load) {
            *fi += g;
        }
        f
    }

    /// The weight of the model's masses under its `gravity` (N, N m; zeros without).
    pub fn gravity_load(&self) -> &[f64] {
        &self.gravity_load
    }

    /// The preload springs' forces alone (N).
    pub fn preload_load(&self) -> Vec<f64> {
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
        match (&slot.law, self.states[b].as_mut()) {
            (BearingLaw::Linear(c), _) => {
                let mut d = *delta;
                d[0] -= slot.direction * slot.offset;
                for i in 0..5 {
                    out.force[i] = (0..5).map(|j| c.stiffness[i][j] * d[j]).sum();
                }
                out.stiffness = c.stiffness;
                Ok(())
            }
            (BearingLaw::Jones(brg), Some(st)) => brg
                .evaluate(delta, op, defects, st, out)
                .map_err(|e| Error::Bearing { name: slot.name.clone(), source: e }),
            // build() gives every Jones bearing its state
            (BearingLaw::Jones(_), None) => Err(solve!("bearing `{}`: no solver state", slot.name)),
        }
    }

    /// The per-bearing warm-start states of the Jones solves (`None` for a linear
    /// bearing), for checkpoints.
    pub fn bearing_states(&self) -> &[Option<BearingState>] {
        &self.states
    }

    /// Restores [`SpindleSystem::bearing_states`] taken from this system (one per
    /// bearing, a state for each Jones bearing; the evaluation checks its ball count).
    pub fn set_bearing_states(&mut self, states: Vec<Option<BearingState>>) -> Result<()> {
        let fits = states.len() == self.states.len()
            && (states.iter().zip(&self.states)).all(|(a, b)| a.is_some() == b.is_some());
        if !fits {
            return Err(solve!("bearing states: they do not fit the model's {} bearings", self.states.len()));
        }
        self.states = states;
        Ok(())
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
        self.apply_speed(omega)?;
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
                // a linear bearing keeps its damping; a Jones tangent has none
                let damping = match &self.bearings[b].law {
                    BearingLaw::Linear(c) => c.damping,
                    BearingLaw::Jones(_) => [[0.0; 5]; 5],
                };
                let c = Coupling5 { stiffness: o.stiffness, damping };
                self.fe.set_coupling(self.bearings[b].coupling, c)?;
                outs[b] = o;
            }
            // structural part: r -= K_struct x, with K_struct = K_assembled - sum T^T K_B T
            // (the stiffness alone: only the couplings' values change from one iteration
            // to the next)
            let k_asm = self.fe.assemble_stiffness()?;
            let kx = fe_core::sparse::mul_vec(&k_asm, &x);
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
                return Err(solve!(
                    "static preloaded equilibrium did not converge: residual {rnorm:.3e} N after 100 iterations (last {last_norm:.3e}); check the preloads (bearing_sets[].preload) and the speed"
                ));
            }
            last_norm = rnorm;
            let dx = analysis::static_solve(&k_asm, &r).map_err(|e| self.explain_static_failure(e, omega))?;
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
                        return format!("{}@{x}:{}", self.model.beam_name(b), names[d]);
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
    fn explain_static_failure(&self, e: fe_core::FeError, omega: f64) -> Error {
        let rpm = format!("{:.0}", (omega * 30.0 / std::f64::consts::PI).abs());
        let fe_core::FeError::Singular { what: "stiffness", index, .. } = e else {
            return solve!("static preloaded equilibrium at {rpm} rpm: {e}");
        };
        let radial_springs = self.model.springs.iter().any(|s| s.law.radial());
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
                Err(_) => return solve!("static preloaded equilibrium at {rpm} rpm: {e}"),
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
        solve!("static preloaded equilibrium at {rpm} rpm: singular stiffness matrix (pivot {index}): {cause}")
    }

    /// Sets every bearing coupling to its tangent at the static state at `omega`
    /// (a static solve for Jones bearings; nothing to do for linear ones).
    pub fn linearise(&mut self, omega: f64) -> Result<Option<StaticState>> {
        self.apply_speed(omega)?;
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
        self.model.damping.clone()
    }

    /// The linearised system at spin speed `omega` (rad/s): bearings at their tangent
    /// (after a static solve), C including `omega G`, and the dense structural damping
    /// built from the non-rotating system at that bearing state.
    pub fn linear_system(&mut self, omega: f64) -> Result<(LinearSystem, Mat<f64>)> {
        self.linearise(omega)?;
        let mats = self.fe.assemble()?;
        let sys = mats.at_speed(omega, self.model.spec.centrifugal_softening);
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
    /// In the full space by shift-invert Arnoldi, or where that does not apply (a
    /// singular `K`, a model beyond the dense limit) on a reduced modal basis from
    /// [`reduced_basis_size`] modes doubled until the eigenvalues are converged, with the
    /// structural damping projected on it (no `n x n` matrix built):
    /// [`crate::analysis::converged_complex_modes`]. A degenerate pair (equal
    /// frequencies) is given as its forward and backward circular combinations.
    pub fn complex_modes(&mut self, omega: f64, n_modes: usize) -> Result<ComplexModes> {
        let sys = self.linear_system_sparse(omega)?;
        let pairs = self.whirl_pairs();
        let tol = crate::analysis::MODAL_TOLERANCE;
        let mut cm = crate::analysis::converged_complex_modes(&sys, &self.damping_model(), n_modes, &pairs, tol)?.0;
        crate::analysis::modes::circular_pairs(&mut cm, &pairs);
        Ok(cm)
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
        Ok(mats.at_speed(omega, self.model.spec.centrifugal_softening))
    }
}

/// Starting size of the modal basis for reduced complex-mode analyses: 4x the number of
/// modes asked for, at least 40, at most the number of DOFs (the lowest modes converge
/// to about 1e-4 with such a basis; [`crate::analysis::converged_complex_modes`] doubles
/// it until they are converged).
pub fn reduced_basis_size(n_modes: usize, n_dof: usize) -> usize {
    (4 * n_modes).max(40).min(n_dof)
}

/// A mode shape (or any DOF vector) along one beam: the five displacements at every
/// node, in the units of the vector (m and rad for a displacement).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BeamShape {
    /// Beam name.
    pub beam: String,
    /// Node positions (m).
    pub x: Vec<f64>,
    /// Axial displacement.
    pub ux: Vec<f64>,
    /// Radial displacement along y.
    pub uy: Vec<f64>,
    /// Radial displacement along z.
    pub uz: Vec<f64>,
    /// Rotation about y.
    pub ry: Vec<f64>,
    /// Rotation about z.
    pub rz: Vec<f64>,
}

/// What a mode mostly moves, from the share of its translations (mass-weighted by node,
/// lumped: the squares of the nodal translations): `axial` when the axial translations
/// carry more than half, else `lateral`; `tilt` when the rotations dominate so much
/// that the translations are below 1e-3 of the largest rotation times a metre (a mode of
/// a rigid disk rocking on its springs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// Mostly radial translation (bending).
    Lateral,
    /// Mostly axial translation.
    Axial,
    /// Mostly rotation (rocking) with little translation.
    Tilt,
}

impl SpindleSystem {
    /// The vector `v` (one value per free DOF; fixed DOFs read 0) along every beam.
    pub fn shape_along_beams(&self, v: &[f64]) -> Vec<BeamShape> {
        let at = |n: usize, d: Dof| self.fe.dof_index(n, d).and_then(|i| v.get(i).copied()).unwrap_or(0.0);
        (self.meshes.iter().enumerate())
            .map(|(b, mesh)| {
                let nodes: Vec<usize> = (0..mesh.x.len()).map(|k| self.first_node[b] + k).collect();
                let col = |d: Dof| nodes.iter().map(|&n| at(n, d)).collect::<Vec<f64>>();
                BeamShape {
                    beam: self.model.beam_name(b).to_string(),
                    x: mesh.x.clone(),
                    ux: col(Dof::Ux),
                    uy: col(Dof::Uy),
                    uz: col(Dof::Uz),
                    ry: col(Dof::RotY),
                    rz: col(Dof::RotZ),
                }
            })
            .collect()
    }

    /// The kind of a mode shape `v` (see [`ModeKind`]).
    pub fn mode_kind(&self, v: &[f64]) -> ModeKind {
        let (mut axial, mut radial, mut rot) = (0.0, 0.0, 0.0f64);
        for n in 0..self.fe.n_nodes() {
            let g = |d: Dof| self.fe.dof_index(n, d).and_then(|i| v.get(i).copied()).unwrap_or(0.0);
            axial += g(Dof::Ux).powi(2);
            radial += g(Dof::Uy).powi(2) + g(Dof::Uz).powi(2);
            rot = rot.max(g(Dof::RotY).abs()).max(g(Dof::RotZ).abs());
        }
        let trans = (axial + radial).sqrt();
        if trans < 1e-3 * rot {
            ModeKind::Tilt
        } else if axial > 0.5 * (axial + radial) {
            ModeKind::Axial
        } else {
            ModeKind::Lateral
        }
    }
}
