//! Finite elements of rotor-bearing-housing systems and their linear analyses.
//!
//! # What
//!
//! * [`element`]: the Timoshenko rotating shaft element of Nelson (1980) (translational and
//!   rotary consistent mass, bending with shear, axial rod, gyroscopic `G`, axial-force
//!   geometric stiffness `K_P`, centrifugal `M_C`), rigid disks, mass sleeves and linear
//!   5-DOF couplings (springs, dampers, linearised bearings).
//! * [`FeModel`]: nodes, elements, couplings and eliminated DOFs, assembled into sparse
//!   (faer CSC) [`SystemMatrices`] that all share one symbolic pattern.
//! * [`analysis`]: static solution, undamped modes, structural damping, complex modes at a
//!   speed (full state space or reduced modal basis), Campbell diagrams, receptance FRFs
//!   and harmonic responses to a complex load.
//! * [`reduction`]: Craig-Bampton reduction (static constraint modes of retained boundary
//!   DOFs plus fixed-interface normal modes) for fast time integration.
//! * [`sparse`]: linear combinations of sparse matrices and sparse matrix-vector products.
//! * [`testing`]: reference cases with closed forms (the pinned-pinned Timoshenko beam),
//!   shared by the tests, the validation report and the benchmarks.
//!
//! # Conventions
//!
//! * SI units everywhere (m, kg, s, N, Pa, rad; frequencies in Hz where named `_hz`).
//! * x is the shaft axis; each node has [`NDOF_NODE`] = 5 DOFs in the order
//!   `ux, uy, uz, rot_y, rot_z`, with `rot_z = duy/dx` and `rot_y = -duz/dx`.
//! * Spin is positive about +x (from +y towards +z). The equation of motion at spin speed
//!   `Omega` (rad/s) is
//!   `M x'' + (C + Omega G) x' + (K + K_P - Omega^2 M_C) x = f`.
//!   Forward whirl is an orbit turning in the spin sense.
//! * Global DOFs are numbered node by node, skipping eliminated (fixed) DOFs, so the beams of
//!   consecutive nodes give a banded matrix and couplings add a few off-band blocks.
//!
//! # Numerical methods
//!
//! * Undamped modes: dense Cholesky reduction and the symmetric QR algorithm (faer's
//!   divide-and-conquer solver is avoided: it returns wrong vectors for the exactly
//!   repeated eigenvalues of axisymmetric rotors); for a few modes of a large model a
//!   sparse shift-invert subspace iteration.
//! * Complex modes: first-order state space of the mass-normalised system, scaled so
//!   that its blocks have the size of a frequency, solved by faer's non-symmetric eigen
//!   solver, optionally after projection on an undamped modal basis.
//! * Receptance and harmonic response: sparse complex LU with one symbolic factorisation for all frequencies
//!   (about 1 ms per frequency at 700 DOFs), or modal superposition with a static
//!   residual when a dense damping matrix is present.
//! * Element accuracy: with shear (phi > 0) the element's shear strain is constant per
//!   element, so frequencies converge as h^2 (h^4 in the Euler-Bernoulli limit); static
//!   nodal displacements are exact.
//!
//! # Invariants
//!
//! * **fe-core knows nothing of bearings or model files**: a bearing enters only as a
//!   [`Coupling5`] (its tangent stiffness and damping) replaced with
//!   [`FeModel::set_coupling`].
//! * The symbolic sparsity pattern is built once per model topology; replacing couplings
//!   only refills values.
//! * Invalid input gives an [`FeError`] naming the field and the value; no output contains
//!   NaN.
#![warn(missing_docs)]

pub mod analysis;
mod assembly;
pub mod element;
pub mod reduction;
pub mod sparse;
pub mod testing;

pub use assembly::{FeModel, LinearSystem, SystemMatrices};
pub use element::{BeamElement, Coupling5, Disk, Dof, Mat5, Mat10, Material, NDOF_NODE, ShearCoefficient};
pub use faer::c64;

/// Errors of model building and analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeError {
    /// A parameter is out of its valid range.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidParameter {
        /// Name of the field.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A node index does not exist.
    #[error("node {node} out of range (model has {n_nodes} nodes)")]
    NodeOutOfRange {
        /// Requested node.
        node: usize,
        /// Number of nodes in the model.
        n_nodes: usize,
    },
    /// An element or coupling connects a node to itself.
    #[error("{what} connects node {node} to itself")]
    SelfConnection {
        /// Kind of item ("beam", "sleeve", "coupling").
        what: &'static str,
        /// Node index.
        node: usize,
    },
    /// A coupling id does not exist.
    #[error("coupling id {id} does not exist ({n} couplings)")]
    UnknownCoupling {
        /// Requested id.
        id: usize,
        /// Number of couplings.
        n: usize,
    },
    /// A DOF name could not be parsed.
    #[error("unknown DOF name {0:?} (expected x, y, z, ry or rz)")]
    UnknownDof(String),
    /// A global DOF index is out of range.
    #[error("{what}: DOF index {index} out of range (system has {n_dof} DOFs)")]
    DofOutOfRange {
        /// Which argument.
        what: &'static str,
        /// Offending index.
        index: usize,
        /// Size of the system.
        n_dof: usize,
    },
    /// Matrix or vector sizes do not agree.
    #[error("{what}: expected dimension {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// The model has no free DOF.
    #[error("the model has no free DOF")]
    Empty,
    /// The stiffness matrix is singular (e.g. an unconstrained rigid-body motion).
    #[error("singular {what} matrix (pivot {index}): {hint}")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Pivot index (global DOF of the factorisation) where it failed.
        index: usize,
        /// Likely cause.
        hint: &'static str,
    },
    /// A dense or sparse factorisation or eigen-solver failed.
    #[error("numerical failure in {0}")]
    Numerical(&'static str),
    /// An analysis would need more working memory than
    /// [`analysis::DENSE_MEMORY_LIMIT`]; refused before allocating.
    #[error(
        "{what} of {n_dof} DOFs needs about {needed_mb} MB of dense matrices, above the {limit_mb} MB limit: coarsen the mesh (max_element_length, elements) or ask for fewer modes"
    )]
    TooLarge {
        /// Which analysis.
        what: &'static str,
        /// Size of the problem (DOFs, or basis vectors for reduced problems).
        n_dof: usize,
        /// Estimated working memory (MB).
        needed_mb: u64,
        /// The limit (MB).
        limit_mb: u64,
    },
}

impl FeError {
    pub(crate) fn invalid(field: &'static str, value: f64, reason: &'static str) -> FeError {
        FeError::InvalidParameter { field, value, reason }
    }
}
