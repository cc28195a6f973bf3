//! Jones' quasi-static angular-contact ball bearing model with centrifugal force and
//! gyroscopic moment, preload and raceway defects: per-ball loads and contact angles,
//! ring forces and the analytic 5x5 tangent stiffness.
//!
//! **Architecture invariant:** this crate does no I/O; it depends only on
//! `bearing-kinematics` (the single definition of cage speed, ball spin and fault
//! frequencies) and on `nalgebra` for the 2x2 per-ball algebra (and, with the
//! `parallel` feature, on rayon).
//!
//! # The model
//!
//! *Hertz* ([`hertz`]): `Q = K delta^1.5` at each contact, `K` from the curvature sums
//! and the exact elliptic integrals.
//!
//! *Geometry* (Jones, Harris *Rolling Bearing Analysis*, high-speed ball bearings), in
//! the plane of ball `k` (axial component along `axial_sign * x`, radial outwards): the
//! outer-groove curvature centre is fixed; the inner-groove curvature centre sits at
//! `A = (A0 sin a0 + u_a, A0 cos a0 + u_r)` from it, `A0 = (f_i + f_o - 1) D`; the
//! unknown ball centre is `X = (X1, X2)`. Then
//!
//! ```text
//! Delta_o = |X|,      delta_o = Delta_o - (f_o - 1/2) D - Delta_so,  n_o = X / Delta_o
//! Delta_i = |A - X|,  delta_i = Delta_i - (f_i - 1/2) D - Delta_si,  n_i = (A - X) / Delta_i
//! ```
//!
//! (`n = (sin alpha, cos alpha)` gives the contact angles; `Delta_s*` the defect terms
//! of the paper's eqs 6, 8, 9).
//!
//! *Equilibrium* of the ball (forces on it; `t = (cos alpha, -sin alpha)` the contact
//! tangents in this plane):
//!
//! ```text
//! Q_i n_i - Q_o n_o + (M_g/D) (lambda_i t_i - lambda_o t_o) + F_c e_r = 0
//! ```
//!
//! i.e. `Q_i sin a_i - Q_o sin a_o + (M_g/D)(lambda_i cos a_i - lambda_o cos a_o) = 0`
//! and `Q_i cos a_i - Q_o cos a_o - (M_g/D)(lambda_i sin a_i - lambda_o sin a_o) + F_c
//! = 0`. This corrects the paper's eq. 3, whose second line reads `lambda_o cos` for
//! `lambda_o sin` and whose gyroscopic terms have inconsistent signs between the
//! two lines.
//!
//! *Gyroscopic sign convention.* `M_g` is the moment the raceway tractions must apply
//! to the ball, `dH/dt = w_c e_x x J w_b`. Rolling without slip on the stationary
//! outer race makes the ball spin vector `-|w_b| (cos beta, -sin beta)` for a positive
//! shaft speed (the ball turns against the shaft), so its radial component is
//! `+|w_b| sin beta` and `dH/dt = +J |w_b| |w_c| sin(beta)` about `e_a x e_r`, for
//! either spin direction and either `axial_sign` (the moment is even in the speed).
//! Tractions `c_i t_i` (inner) and `-c_o t_o` (outer), `c = lambda M_g / D`, give
//! exactly that moment about the ball centre. The inner-race traction thus pushes the
//! ball along `+t_i` (axially towards the loaded direction, radially inwards).
//! Several printed versions of the equations carry the opposite sign; the derivation
//! above is checked in the tests (`gyroscopic_moment_balance`). With
//! [`Bearing::with_gyroscopic_moment`] the term can be switched off for comparison.
//! The traction is capped by Coulomb friction `mu Q` ([`Bearing::with_traction_limit`],
//! default `mu = 0.1`), so it vanishes with the contact load.
//!
//! *Unknowns and solver*: two per ball (`X1`, `X2`); Newton with the analytic 2x2
//! Jacobian, backtracking line search, warm start from [`BearingState`], then cold
//! start; then a bracketed fallback; then speed continuation. A
//! ball that loses a contact carries zero load there; at speed the centrifugal force
//! keeps it on the outer race. A ball's residual is converged below `1e-13 F_ref`
//! (`F_ref` the inner-contact load at a deflection of `1e-3 D`), or below `1e-11` of its
//! own loads for a nearly unloaded ball.
//!
//! *Why a fallback, and which.* Instrumenting the per-ball Newton on the shipped model's
//! failure (`spindle modal data/spindles/reference.toml --speed 1`: B3, ball 0, at the
//! first static iterate, the rings of the spring-preloaded pair exactly at zero-load
//! contact) showed that the friction cap of the gyroscopic traction is not the cause:
//! the failure is the same with the gyroscopic moment off and with `mu = 0` or
//! infinite. The cause is the Hertz contact's onset: with no interference, a ball at
//! low speed is held only by its centrifugal force `F_c ~ speed^2` (hence a residual
//! growing as `speed^2`). Its equilibrium wedges it between the races: it slides along
//! the outer groove by `s` until the interference `~ s^2` with the inner race, a load
//! `Q ~ s^3` and a turn of the contact normals `~ s` balance the tangential part of
//! `F_c`, a restoring force `~ s^4` (so `Q ~ F_c^(3/4)`). At the start `dQ/d delta =
//! 1.5 K delta^0.5` vanishes on both contacts, the Jacobian is singular, and Newton's
//! steps creep by 1e-11 m towards a root 1e-7 m away. Smoothing the friction cap would
//! not touch this, and a line search on the same Newton directions creeps as well; a
//! bracketed search does not care about the degeneracy. The fallback therefore
//! brackets: in polar coordinates `X = rho (sin th, cos th)` about the outer groove
//! centre, the radial balance is monotone in `rho` (the outer load grows, the inner
//! falls) and is solved by safeguarded Newton in a bracket; the remaining tangential
//! residual `g(th)` falls through zero at the equilibrium (at zero speed it is minus
//! the derivative of the quasi-convex reduced elastic potential), and a bracket in `th`
//! from the line of groove centres, refined by Illinois regula falsi with bisection
//! steps, closes on it. The result is polished by Newton. The equations themselves are
//! unchanged (no smoothing), so results where Newton converged are unchanged to the
//! last bit, and the analytic tangent is that of the same equations.
//!
//! The fallback converges wherever the tangential residual changes sign over the
//! directions in which a radial balance exists; in a random sample of 96 000 states
//! within the admissible range (all catalogue-like types, both race controls, speeds
//! up to the maximum) 16 still failed, all combining displacements near `A0` with tilts
//! of several mrad (contact pressures of 5-11 GPa, beyond the destructive limit): they
//! return [`BearingError::NotConverged`].
//!
//! *Raceway extent.* The grooves are full tori in the geometry, but an angular-contact
//! ring has its raceway on the thrust side (the outer ring's counterbore is the low
//! shoulder): a contact whose angle is below `-alpha_0` (the mirror of the nominal
//! angle) or beyond 90 degrees (the half of the torus off the ring) is open, and its
//! Hertz load is tapered smoothly to zero over the last 10 degrees before either edge
//! (the ellipse running off the land; at most `alpha_0` wide on the reverse side), so
//! the contact law stays continuously differentiable. Rings pulled apart by more than
//! the clearance `2 A0 sin(alpha_0)` therefore separate (zero load) instead of pinching
//! each ball between the reverse flanks of the tori (the source of the -3.8 MN of a
//! B7010C pulled apart by 1 mm), and a ball at speed cannot hang on the inner torus's
//! far half. A deep-groove bearing (`alpha_0 = 0`) keeps both flanks. Ordinary states
//! (contact angles from `max(0, 10 deg - alpha_0)` to `80` degrees) are untouched.
//!
//! *Admissible inputs* ([`Bearing::check_displacement`], [`Bearing::check_speed`],
//! checked by [`Bearing::evaluate`]): translations up to `A0 = (f_i + f_o - 1) D` (the
//! distance of the groove curvature centres: 4 % of the ball for f = 0.52; beyond it
//! the groove geometry is left, overloaded or separated), tilts up to `A0 / R` (the
//! same axial travel at the groove radius), speeds up to [`MAX_SPEED_MULTIPLE`] times
//! the limiting speed `n d_m = `[`LIMITING_SPEED_FACTOR`]. Contact stress:
//! [`Bearing::check_contact_pressure`] flags a maximum Hertz pressure above
//! [`STATIC_PRESSURE_LIMIT`] (4.2 GPa, ISO 76) and refuses one above
//! [`DESTRUCTIVE_PRESSURE`] (6.2 GPa, ten times the ISO permanent deformation); a
//! B7010C reaches them at about 105 um and 185 um of axial displacement.
//!
//! *Ring forces and tangent*: see [`Bearing::evaluate`].
//!
//! # Arrangements
//!
//! The arrangement is a pattern of `axial_sign`s chosen by the caller (the spindle
//! model). With bearing 1 on the nose side (smaller x) of bearing 2 and the preload
//! pushing the inner rings towards each other: back-to-back (O, DB) = `(+1, -1)`;
//! face-to-face (X, DF) = `(-1, +1)`; tandem (T, DT) = equal signs, all carrying
//! thrust of the inner ring along `sign * x`. A rigid preload is an axial offset of
//! each bearing's displacement (`delta[0] = ux + sign * e`); a constant-force preload
//! is [`solve_axial_displacement`].
//!
//! # Example
//!
//! The paper's B7010C ([`testing::b7010c`]) pushed 10 um axially and 2 um radially
//! at 12 000 rpm: ring forces (N, N m) and the radial stiffness (N/m).
//!
//! ```
//! use bearing_jones::{Bearing, BearingOutput, OperatingPoint, RaceControl};
//!
//! let bearing = Bearing::new(&bearing_jones::testing::b7010c(), 1.0, RaceControl::Both)?;
//! let mut state = bearing.new_state(); // warm-start storage, reused from call to call
//! let mut out = BearingOutput::new(&bearing);
//! let op = OperatingPoint { shaft_speed: 12_000.0 * std::f64::consts::PI / 30.0, ..Default::default() };
//! let delta = [10e-6, 2e-6, 0.0, 0.0, 0.0]; // (ux, uy, uz) in m, (rot_y, rot_z) in rad
//! bearing.evaluate(&delta, &op, &[], &mut state, &mut out)?;
//! println!("force {:?}, K_yy = {:.3e} N/m", out.force, out.stiffness[1][1]);
//! assert!(out.force[0] > 0.0 && out.force[1] > 0.0 && out.stiffness[1][1] > 0.0);
//! # Ok::<(), bearing_jones::BearingError>(())
//! ```
//!
//! # Features
//!
//! - `serde`: `Serialize`/`Deserialize` for the plain-data types.
//! - `parallel`: [`Bearing::evaluate_batch`] runs its blocks of cases on rayon's
//!   thread pool (the results are the same as without it, bit for bit).
#![warn(missing_docs)]

mod error;
pub mod hertz;
mod model;
mod preload;
pub mod testing;
mod types;

pub use error::BearingError;
pub use model::{
    BATCH_BLOCK, BallOutput, Bearing, BearingOutput, BearingState, ContactPressure, DEFAULT_TRACTION_LIMIT,
    DESTRUCTIVE_PRESSURE, LIMITING_SPEED_FACTOR, MAX_SPEED_MULTIPLE, STATIC_PRESSURE_LIMIT,
};
pub use preload::{PureAxial, pure_axial, pure_axial_displacement, solve_axial_displacement};
pub use types::{BearingType, DEFAULT_DEFECT_DEPTH, Defect, Elastic, OperatingPoint, Race, RaceControl};

#[cfg(test)]
mod tests;
