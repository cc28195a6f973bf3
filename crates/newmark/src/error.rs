//! The error type of the crate.

/// Errors of the integrator. Every variant names the offending quantity and its value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NewmarkError {
    /// A matrix could not be factorised (singular, or not positive definite where that
    /// is required).
    #[error("matrix {matrix} could not be factorised: {reason}")]
    NotFactorisable {
        /// Which matrix (`"K_hat"`, `"M"`).
        matrix: &'static str,
        /// What went wrong.
        reason: String,
    },
    /// A vector or matrix has the wrong size.
    #[error("{what} has dimension {got}, expected {expected}")]
    Dimension {
        /// Which input.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A scalar parameter is out of its admissible range.
    #[error("parameter {name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The admissible range.
        reason: &'static str,
    },
    /// A selection entry is out of range or not finite.
    #[error("selection row {row}: entry (column {col}, value {value}) is invalid for n = {n}")]
    InvalidSelection {
        /// Row of the selection map.
        row: usize,
        /// Column (global DOF) index given.
        col: usize,
        /// Coefficient given.
        value: f64,
        /// Number of global DOFs.
        n: usize,
    },
    /// The condensed Newton iteration did not converge within the iteration cap.
    #[error("Newton iteration did not converge at t = {time} s: residual {residual:e} after {iteration} iterations")]
    NonConvergence {
        /// Time of the step being solved (s), t_{n+1}.
        time: f64,
        /// Iterations performed.
        iteration: usize,
        /// Euclidean norm of the condensed residual at the last iterate (units of y).
        residual: f64,
    },
    /// The condensed Newton matrix `I + s S J` is singular.
    #[error("condensed Newton matrix singular at t = {time} s (iteration {iteration}, pivot {pivot})")]
    SingularJacobian {
        /// Time of the step being solved (s).
        time: f64,
        /// Newton iteration.
        iteration: usize,
        /// Index of the vanishing pivot.
        pivot: usize,
    },
    /// A NaN or infinity appeared (in an input, in the nonlinear force or its Jacobian,
    /// or in the solution); the state is left at the last accepted step.
    #[error("non-finite value in {quantity} at t = {time} s")]
    NonFinite {
        /// Time of the step (s).
        time: f64,
        /// Which quantity (`"f_nl"`, `"jacobian"`, `"force"`, `"x"`, ...).
        quantity: &'static str,
    },
    /// A transformation is too ill-conditioned for the precision required (the modal
    /// form of [`crate::ModalIntegrator`]); the caller may use the dense step map instead.
    #[error("{what} is ill-conditioned: {value:e} above the limit {limit:e}")]
    IllConditioned {
        /// What was measured.
        what: &'static str,
        /// The measured value (a condition number or a relative difference).
        value: f64,
        /// The largest value accepted.
        limit: f64,
    },
    /// The nonlinearity reported an error.
    #[error("nonlinearity failed at t = {time} s: {source}")]
    Nonlinearity {
        /// Time of the step (s).
        time: f64,
        /// The error returned by [`crate::Nonlinearity::eval`].
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}
