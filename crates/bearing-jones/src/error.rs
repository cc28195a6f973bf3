//! Errors of the bearing model.

/// Errors of bearing construction and evaluation. Every variant names the offending
/// field (or ball) and its value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BearingError {
    /// A bearing parameter is not finite or out of its admissible range.
    #[error("bearing `{bearing}`: `{field}` = {value} is invalid: {requirement}")]
    InvalidParameter {
        /// Bearing name.
        bearing: String,
        /// Field name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the field must satisfy.
        requirement: &'static str,
    },
    /// A defect is ill-defined.
    #[error("defect #{index}: `{field}` = {value} is invalid: {requirement}")]
    InvalidDefect {
        /// Index of the defect in the slice passed in.
        index: usize,
        /// Field name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the field must satisfy.
        requirement: &'static str,
    },
    /// An input of `evaluate` (cage or shaft angle) is not finite.
    #[error("bearing input `{field}` = {value} is not a finite number")]
    NonFiniteInput {
        /// Field name, e.g. `delta[2]` or `shaft_speed`.
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// An input of `evaluate` lies outside the model's admissible range.
    #[error(
        "bearing `{bearing}`: `{field}` = {value:e} {unit} is outside the admissible range [{min:e}, {max:e}] {unit}: {reason}"
    )]
    OutOfRange {
        /// Bearing name.
        bearing: String,
        /// Field name, e.g. `delta[0] (ux)` or `shaft_speed`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// Lower end of the admissible range.
        min: f64,
        /// Upper end of the admissible range.
        max: f64,
        /// Unit of the value and the range.
        unit: &'static str,
        /// Why the range ends there.
        reason: &'static str,
    },
    /// The maximum Hertz contact pressure of a state destroys the bearing.
    #[error(
        "bearing `{bearing}`: ball {ball}, {race} race: maximum Hertz contact pressure {pressure:.3e} Pa exceeds {limit:.3e} Pa (a permanent deformation ten times the ISO 76 static-capacity one: the load is destructive)"
    )]
    ContactPressure {
        /// Bearing name.
        bearing: String,
        /// Ball index.
        ball: usize,
        /// `inner` or `outer`.
        race: &'static str,
        /// Maximum contact pressure (Pa).
        pressure: f64,
        /// The limit exceeded (Pa).
        limit: f64,
    },
    /// Caller-owned storage does not match the bearing's number of balls.
    #[error("{what} holds {found} balls, the bearing has {expected}")]
    SizeMismatch {
        /// Which storage (`state` or `output`).
        what: &'static str,
        /// Number of balls of the bearing.
        expected: usize,
        /// Number of balls of the storage.
        found: usize,
    },
    /// A ball's equilibrium could not be solved.
    #[error("ball {ball}: equilibrium not converged after {iterations} iterations (residual {residual:.3e} N)")]
    NotConverged {
        /// Ball index.
        ball: usize,
        /// Newton iterations spent (all strategies).
        iterations: usize,
        /// Norm of the last force residual (N).
        residual: f64,
    },
    /// The axial displacement carrying a requested axial force was not found.
    #[error("no axial displacement carries the axial force {axial_force} N: {reason}")]
    AxialForce {
        /// The requested force (N).
        axial_force: f64,
        /// Why.
        reason: &'static str,
    },
    /// Invalid kinematic geometry.
    #[error(transparent)]
    Geometry(#[from] bearing_kinematics::GeometryError),
}
