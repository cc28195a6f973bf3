//! Sparse assembly of the global matrices.

use std::sync::{Arc, OnceLock};

use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};

use crate::FeError;
use crate::element::{self, BeamElement, Coupling5, Disk, Dof, Mat5, Mat10, NDOF_NODE, TaperedBeamElement};

/// A beam element of uniform or linearly tapered section.
#[derive(Debug, Clone)]
enum Section {
    Uniform(BeamElement),
    Tapered(TaperedBeamElement),
}

impl Section {
    /// Mass, stiffness, gyroscopic (if rotating), geometric stiffness and centrifugal (if
    /// rotating) matrices.
    fn matrices(&self, rotating: bool, axial_force: f64) -> [Option<Mat10>; 5] {
        match self {
            Section::Uniform(e) => [
                Some(e.mass()),
                Some(e.stiffness()),
                rotating.then(|| e.gyroscopic()),
                Some(e.geometric_stiffness(axial_force)),
                rotating.then(|| e.centrifugal()),
            ],
            Section::Tapered(e) => [
                Some(e.mass()),
                Some(e.stiffness()),
                rotating.then(|| e.gyroscopic()),
                Some(e.geometric_stiffness(axial_force)),
                rotating.then(|| e.centrifugal()),
            ],
        }
    }
}

#[derive(Debug, Clone)]
struct Beam {
    nodes: [usize; 2],
    elem: Section,
    rotating: bool,
    axial_force: f64,
}

#[derive(Debug, Clone)]
struct Sleeve {
    nodes: [usize; 2],
    length: f64,
    od: f64,
    id: f64,
    density: f64,
    rotating: bool,
}

#[derive(Debug, Clone)]
struct DiskAt {
    node: usize,
    disk: Disk,
    rotating: bool,
}

#[derive(Debug, Clone)]
struct Coupling {
    a: usize,
    b: Option<usize>,
    c: Coupling5,
}

/// The topology-dependent part, built once and reused while only values change.
#[derive(Debug)]
struct Pattern {
    dof_map: Vec<Option<usize>>,
    n_dof: usize,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    n_entries: usize,
}

/// A finite element model: nodes with 5 DOFs, beams, sleeves, disks, couplings and fixed DOFs.
///
/// Global DOFs are numbered node by node (free DOFs only). All assembled matrices share one
/// sparsity pattern (the union of all element blocks), computed once per topology; changing
/// coupling values with [`FeModel::set_coupling`] keeps it.
#[derive(Debug, Clone, Default)]
pub struct FeModel {
    n_nodes: usize,
    beams: Vec<Beam>,
    sleeves: Vec<Sleeve>,
    disks: Vec<DiskAt>,
    couplings: Vec<Coupling>,
    fixed: Vec<[bool; NDOF_NODE]>,
    pattern: OnceLock<Arc<Pattern>>,
}

/// Global matrices of a model (free DOFs), all with the same sparsity pattern.
#[derive(Debug, Clone)]
pub struct SystemMatrices {
    /// Mass M (beams, sleeves, disks).
    pub mass: SparseColMat<usize, f64>,
    /// Stiffness: beams (bending, shear, axial) plus couplings' stiffness.
    pub stiffness: SparseColMat<usize, f64>,
    /// Viscous damping of the couplings.
    pub damping: SparseColMat<usize, f64>,
    /// Gyroscopic matrix G per rad/s of the rotating parts (skew-symmetric).
    pub gyroscopic: SparseColMat<usize, f64>,
    /// Geometric stiffness K_P of the beams' axial forces.
    pub geometric: SparseColMat<usize, f64>,
    /// Centrifugal (spin-softening) matrix M_C of the rotating beams.
    pub centrifugal: SparseColMat<usize, f64>,
}

/// `M x'' + C x' + K x = f` at one operating point.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    /// Mass M.
    pub m: SparseColMat<usize, f64>,
    /// Damping C (including `Omega G`).
    pub c: SparseColMat<usize, f64>,
    /// Stiffness K.
    pub k: SparseColMat<usize, f64>,
}

impl LinearSystem {
    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.m.nrows()
    }
}

fn combine(
    template: &SparseColMat<usize, f64>,
    terms: &[(f64, &SparseColMat<usize, f64>)],
) -> SparseColMat<usize, f64> {
    let mut out = template.clone();
    let v = out.val_mut();
    v.fill(0.0);
    for (s, m) in terms {
        if *s != 0.0 {
            for (o, x) in v.iter_mut().zip(m.val()) {
                *o += s * x;
            }
        }
    }
    out
}

impl SystemMatrices {
    /// Number of DOFs.
    pub fn n_dof(&self) -> usize {
        self.mass.nrows()
    }

    /// The linear system at spin speed `omega` (rad/s):
    /// `K = stiffness + geometric - [omega^2 centrifugal]`, `C = damping + omega gyroscopic`,
    /// `M = mass`. The centrifugal term is included only when `centrifugal` is true (it
    /// belongs to a shaft-fixed rotating frame, see [`BeamElement::centrifugal`]).
    /// Structural damping is added by the caller. The three matrices share one pattern.
    pub fn at_speed(&self, omega: f64, centrifugal: bool) -> LinearSystem {
        let cf = if centrifugal { -omega * omega } else { 0.0 };
        LinearSystem {
            m: self.mass.clone(),
            c: combine(&self.damping, &[(1.0, &self.damping), (omega, &self.gyroscopic)]),
            k: combine(&self.stiffness, &[(1.0, &self.stiffness), (1.0, &self.geometric), (cf, &self.centrifugal)]),
        }
    }
}

/// One element block: global DOF indices (None if fixed) and its matrices.
struct Block<'a, const N: usize> {
    dofs: [Option<usize>; N],
    mats: [Option<&'a [[f64; N]; N]>; 6],
}

impl FeModel {
    /// An empty model.
    pub fn new() -> Self {
        Self::default()
    }

    fn invalidate(&mut self) {
        self.pattern = OnceLock::new();
    }

    fn check_node(&self, node: usize) -> Result<(), FeError> {
        if node < self.n_nodes { Ok(()) } else { Err(FeError::NodeOutOfRange { node, n_nodes: self.n_nodes }) }
    }

    fn check_pair(&self, what: &'static str, a: usize, b: usize) -> Result<(), FeError> {
        self.check_node(a)?;
        self.check_node(b)?;
        if a == b {
            return Err(FeError::SelfConnection { what, node: a });
        }
        Ok(())
    }

    /// Adds `count` nodes; returns the index of the first one.
    pub fn add_nodes(&mut self, count: usize) -> usize {
        let first = self.n_nodes;
        self.n_nodes += count;
        self.fixed.resize(self.n_nodes, [false; NDOF_NODE]);
        self.invalidate();
        first
    }

    /// Adds a beam element between two nodes; `rotating` beams contribute G and M_C;
    /// `axial_force` (N, tension > 0) gives the geometric stiffness. Returns the beam index.
    pub fn add_beam(
        &mut self,
        node_i: usize,
        node_j: usize,
        elem: BeamElement,
        rotating: bool,
        axial_force: f64,
    ) -> Result<usize, FeError> {
        self.check_pair("beam", node_i, node_j)?;
        elem.validate()?;
        if !axial_force.is_finite() {
            return Err(FeError::invalid("beam.axial_force", axial_force, "must be finite"));
        }
        self.beams.push(Beam { nodes: [node_i, node_j], elem: Section::Uniform(elem), rotating, axial_force });
        self.invalidate();
        Ok(self.beams.len() - 1)
    }

    /// Adds a linearly tapered beam element (see [`TaperedBeamElement`]) between two nodes,
    /// its diameters `outer_diameter[0]`, `inner_diameter[0]` at `node_i`; otherwise as
    /// [`FeModel::add_beam`]. Returns the beam index (beams of both kinds share one
    /// numbering).
    pub fn add_tapered_beam(
        &mut self,
        node_i: usize,
        node_j: usize,
        elem: TaperedBeamElement,
        rotating: bool,
        axial_force: f64,
    ) -> Result<usize, FeError> {
        self.check_pair("beam", node_i, node_j)?;
        elem.validate()?;
        if !axial_force.is_finite() {
            return Err(FeError::invalid("beam.axial_force", axial_force, "must be finite"));
        }
        self.beams.push(Beam { nodes: [node_i, node_j], elem: Section::Tapered(elem), rotating, axial_force });
        self.invalidate();
        Ok(self.beams.len() - 1)
    }

    /// Adds a mass sleeve (tube of outer/inner diameter `od`, `id` (m), `density` (kg/m^3))
    /// over the element `node_i`-`node_j` of `length` (m): mass (and gyroscopic if
    /// `rotating`), no stiffness; see [`element::sleeve_mass`].
    pub fn add_sleeve(
        &mut self,
        node_i: usize,
        node_j: usize,
        length: f64,
        od: f64,
        id: f64,
        density: f64,
        rotating: bool,
    ) -> Result<(), FeError> {
        self.check_pair("sleeve", node_i, node_j)?;
        element::validate_sleeve(length, od, id, density)?;
        self.sleeves.push(Sleeve { nodes: [node_i, node_j], length, od, id, density, rotating });
        self.invalidate();
        Ok(())
    }

    /// Adds a rigid disk at a node (gyroscopic if `rotating`).
    pub fn add_disk(&mut self, node: usize, disk: Disk, rotating: bool) -> Result<(), FeError> {
        self.check_node(node)?;
        disk.validate()?;
        self.disks.push(DiskAt { node, disk, rotating });
        self.invalidate();
        Ok(())
    }

    /// Adds a linear coupling on `x_a - x_b` (`node_b = None`: to ground). Returns its id.
    pub fn add_coupling(&mut self, node_a: usize, node_b: Option<usize>, c: Coupling5) -> Result<usize, FeError> {
        match node_b {
            Some(b) => self.check_pair("coupling", node_a, b)?,
            None => self.check_node(node_a)?,
        }
        c.validate()?;
        self.couplings.push(Coupling { a: node_a, b: node_b, c });
        self.invalidate();
        Ok(self.couplings.len() - 1)
    }

    /// Replaces the values of coupling `id` (e.g. a bearing's tangent at a new state); the
    /// sparsity pattern is kept.
    pub fn set_coupling(&mut self, id: usize, c: Coupling5) -> Result<(), FeError> {
        let n = self.couplings.len();
        c.validate()?;
        let slot = self.couplings.get_mut(id).ok_or(FeError::UnknownCoupling { id, n })?;
        slot.c = c;
        Ok(())
    }

    /// The current values of coupling `id`.
    pub fn coupling(&self, id: usize) -> Option<&Coupling5> {
        self.couplings.get(id).map(|c| &c.c)
    }

    /// Eliminates a DOF (zero displacement boundary condition).
    pub fn fix(&mut self, node: usize, dof: Dof) -> Result<(), FeError> {
        self.check_node(node)?;
        self.fixed[node][dof.index()] = true;
        self.invalidate();
        Ok(())
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.n_nodes
    }

    /// Number of free DOFs (size of the assembled system).
    pub fn n_dof(&self) -> usize {
        self.pattern().n_dof
    }

    /// Index of a DOF in the assembled system, `None` if fixed or out of range.
    pub fn dof_index(&self, node: usize, dof: Dof) -> Option<usize> {
        if node >= self.n_nodes {
            return None;
        }
        self.pattern().dof_map[node * NDOF_NODE + dof.index()]
    }

    /// Nodes of rotating beams, sleeves and disks (sorted, unique), for whirl classification.
    pub fn rotating_nodes(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self
            .beams
            .iter()
            .filter(|b| b.rotating)
            .flat_map(|b| b.nodes)
            .chain(self.sleeves.iter().filter(|s| s.rotating).flat_map(|s| s.nodes))
            .chain(self.disks.iter().filter(|d| d.rotating).map(|d| d.node))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// `(uy, uz)` global indices of the rotating nodes whose both radial DOFs are free:
    /// the `whirl_pairs` argument of [`crate::analysis::complex_modes`].
    pub fn whirl_pairs(&self) -> Vec<(usize, usize)> {
        self.rotating_nodes()
            .into_iter()
            .filter_map(|n| Some((self.dof_index(n, Dof::Uy)?, self.dof_index(n, Dof::Uz)?)))
            .collect()
    }

    fn node_dofs<const N: usize>(map: &[Option<usize>], nodes: &[usize]) -> [Option<usize>; N] {
        let mut d = [None; N];
        for (k, &n) in nodes.iter().enumerate() {
            for j in 0..NDOF_NODE {
                d[k * NDOF_NODE + j] = map[n * NDOF_NODE + j];
            }
        }
        d
    }

    fn pattern(&self) -> &Pattern {
        self.pattern.get_or_init(|| Arc::new(self.build_pattern()))
    }

    fn build_pattern(&self) -> Pattern {
        let mut dof_map = vec![None; self.n_nodes * NDOF_NODE];
        let mut n_dof = 0;
        for (node, fx) in self.fixed.iter().enumerate() {
            for j in 0..NDOF_NODE {
                if !fx[j] {
                    dof_map[node * NDOF_NODE + j] = Some(n_dof);
                    n_dof += 1;
                }
            }
        }
        let mut idx: Vec<Pair<usize, usize>> = Vec::new();
        let mut push = |dofs: &[Option<usize>]| {
            for &r in dofs {
                for &c in dofs {
                    if let (Some(r), Some(c)) = (r, c) {
                        idx.push(Pair::new(r, c));
                    }
                }
            }
        };
        for b in &self.beams {
            push(&Self::node_dofs::<10>(&dof_map, &b.nodes));
        }
        for s in &self.sleeves {
            push(&Self::node_dofs::<10>(&dof_map, &s.nodes));
        }
        for d in &self.disks {
            push(&Self::node_dofs::<5>(&dof_map, &[d.node]));
        }
        for c in &self.couplings {
            match c.b {
                Some(b) => push(&Self::node_dofs::<10>(&dof_map, &[c.a, b])),
                None => push(&Self::node_dofs::<5>(&dof_map, &[c.a])),
            }
        }
        // every free DOF gets a diagonal entry so that the pattern is structurally regular
        for i in 0..n_dof {
            idx.push(Pair::new(i, i));
        }
        let n_entries = idx.len();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n_dof, n_dof, &idx)
            .expect("indices are in range by construction");
        Pattern { dof_map, n_dof, symbolic, argsort, n_entries }
    }

    fn scatter<const N: usize>(vals: &mut [Vec<f64>; 6], block: Block<'_, N>) {
        for r in 0..N {
            let Some(_) = block.dofs[r] else { continue };
            for c in 0..N {
                let Some(_) = block.dofs[c] else { continue };
                for (k, m) in block.mats.iter().enumerate() {
                    vals[k].push(m.map_or(0.0, |m| m[r][c]));
                }
            }
        }
    }

    /// [`FeModel::scatter`] of one matrix (`None`: zeros) into one value list.
    fn scatter_one<const N: usize>(vals: &mut Vec<f64>, dofs: &[Option<usize>; N], m: Option<&[[f64; N]; N]>) {
        for r in 0..N {
            let Some(_) = dofs[r] else { continue };
            for c in 0..N {
                let Some(_) = dofs[c] else { continue };
                vals.push(m.map_or(0.0, |m| m[r][c]));
            }
        }
    }

    /// The stiffness of [`FeModel::assemble`] alone (the same values in the same
    /// pattern, bit for bit), for loops that change only the couplings' stiffness (a
    /// static Newton iteration on the bearing tangents): a sixth of the assembly's
    /// value lists and sparse builds, and only the beams' stiffness matrices computed.
    pub fn assemble_stiffness(&self) -> Result<SparseColMat<usize, f64>, FeError> {
        let p = self.pattern();
        if p.n_dof == 0 {
            return Err(FeError::Empty);
        }
        let mut vals = Vec::with_capacity(p.n_entries);
        for b in &self.beams {
            let k = match &b.elem {
                Section::Uniform(e) => e.stiffness(),
                Section::Tapered(e) => e.stiffness(),
            };
            Self::scatter_one(&mut vals, &Self::node_dofs::<10>(&p.dof_map, &b.nodes), Some(&k));
        }
        for s in &self.sleeves {
            Self::scatter_one::<10>(&mut vals, &Self::node_dofs::<10>(&p.dof_map, &s.nodes), None);
        }
        for d in &self.disks {
            Self::scatter_one::<5>(&mut vals, &Self::node_dofs::<5>(&p.dof_map, &[d.node]), None);
        }
        for c in &self.couplings {
            match c.b {
                Some(b) => {
                    let k = relative10(&c.c.stiffness);
                    Self::scatter_one(&mut vals, &Self::node_dofs::<10>(&p.dof_map, &[c.a, b]), Some(&k));
                }
                None => Self::scatter_one(&mut vals, &Self::node_dofs::<5>(&p.dof_map, &[c.a]), Some(&c.c.stiffness)),
            }
        }
        vals.resize(p.n_entries, 0.0);
        SparseColMat::new_from_argsort(p.symbolic.clone(), &p.argsort, &vals)
            .map_err(|_| FeError::Numerical("sparse assembly"))
    }

    /// Assembles the global matrices (values only if the topology is unchanged).
    pub fn assemble(&self) -> Result<SystemMatrices, FeError> {
        let p = self.pattern();
        if p.n_dof == 0 {
            return Err(FeError::Empty);
        }
        // order: mass, stiffness, damping, gyroscopic, geometric, centrifugal
        let mut vals: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(p.n_entries));
        for b in &self.beams {
            let [m, k, g, kp, mc] = b.elem.matrices(b.rotating, b.axial_force);
            Self::scatter(
                &mut vals,
                Block {
                    dofs: Self::node_dofs::<10>(&p.dof_map, &b.nodes),
                    mats: [m.as_ref(), k.as_ref(), None, g.as_ref(), kp.as_ref(), mc.as_ref()],
                },
            );
        }
        for s in &self.sleeves {
            let m = element::sleeve_mass(s.length, s.od, s.id, s.density);
            let g: Option<Mat10> = s.rotating.then(|| element::sleeve_gyroscopic(s.length, s.od, s.id, s.density));
            Self::scatter(
                &mut vals,
                Block {
                    dofs: Self::node_dofs::<10>(&p.dof_map, &s.nodes),
                    mats: [Some(&m), None, None, g.as_ref(), None, None],
                },
            );
        }
        for d in &self.disks {
            let m = d.disk.mass();
            let g = d.rotating.then(|| d.disk.gyroscopic());
            Self::scatter(
                &mut vals,
                Block {
                    dofs: Self::node_dofs::<5>(&p.dof_map, &[d.node]),
                    mats: [Some(&m), None, None, g.as_ref(), None, None],
                },
            );
        }
        for c in &self.couplings {
            match c.b {
                Some(b) => {
                    let k = relative10(&c.c.stiffness);
                    let d = relative10(&c.c.damping);
                    Self::scatter(
                        &mut vals,
                        Block {
                            dofs: Self::node_dofs::<10>(&p.dof_map, &[c.a, b]),
                            mats: [None, Some(&k), Some(&d), None, None, None],
                        },
                    );
                }
                None => Self::scatter(
                    &mut vals,
                    Block {
                        dofs: Self::node_dofs::<5>(&p.dof_map, &[c.a]),
                        mats: [None, Some(&c.c.stiffness), Some(&c.c.damping), None, None, None],
                    },
                ),
            }
        }
        for v in vals.iter_mut() {
            v.resize(p.n_entries, 0.0);
        }
        let build = |v: &[f64]| {
            SparseColMat::new_from_argsort(p.symbolic.clone(), &p.argsort, v)
                .map_err(|_| FeError::Numerical("sparse assembly"))
        };
        Ok(SystemMatrices {
            mass: build(&vals[0])?,
            stiffness: build(&vals[1])?,
            damping: build(&vals[2])?,
            gyroscopic: build(&vals[3])?,
            geometric: build(&vals[4])?,
            centrifugal: build(&vals[5])?,
        })
    }
}

/// `[[A, -A], [-A, A]]` for a coupling on `x_a - x_b`.
fn relative10(a: &Mat5) -> Mat10 {
    let mut m = [[0.0; 10]; 10];
    for r in 0..5 {
        for c in 0..5 {
            m[r][c] = a[r][c];
            m[r + 5][c + 5] = a[r][c];
            m[r][c + 5] = -a[r][c];
            m[r + 5][c] = -a[r][c];
        }
    }
    m
}
