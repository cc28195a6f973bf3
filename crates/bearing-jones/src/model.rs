//! The bearing: precomputed constants, per-ball equilibrium, ring forces and tangent.

use crate::hertz::{HertzContact, reduced_modulus};
use crate::{BearingError, BearingType, Defect, OperatingPoint, Race, RaceControl};
use bearing_kinematics::KinematicGeometry;
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;

type V2 = Vector2<f64>;
type M2 = Matrix2<f64>;

pub(crate) mod lanes;
#[cfg(test)]
pub(crate) mod reference;

/// Number of consecutive cases [`Bearing::evaluate_batch`] evaluates in one block,
/// warm-starting each from the previous one: 8, small enough that a sweep of a few
/// dozen cases still spreads over the cores. The warm start pays between close
/// displacements (a cold evaluation costs about twice a warm one); between the
/// 300 rpm steps of the benchmark's speed sweep it saves nothing measurable.
pub const BATCH_BLOCK: usize = 8;

/// Default Coulomb coefficient limiting the raceway traction that balances the
/// gyroscopic moment (see [`Bearing::with_traction_limit`]).
pub const DEFAULT_TRACTION_LIMIT: f64 = 0.1;

/// Speed factor `n d_m` (rpm times mm) of the limiting speed, [`Bearing::limiting_speed`]:
/// 2.0e6 mm/min, the catalogue limiting speed of oil-lubricated spindle bearings of the
/// 70xx C series (e.g. 34 000 rpm for a 7010 C, d_m = 65 mm: n d_m = 2.2e6; steel
/// balls ~2.0e6, hybrids ~2.4e6 with oil-air).
pub const LIMITING_SPEED_FACTOR: f64 = 2.0e6;

/// Multiple of the limiting speed above which an evaluation is refused
/// ([`Bearing::max_speed`]): twice the limiting speed, `n d_m` = 4e6 mm/min, is beyond
/// any ball bearing in service (the fastest hybrid spindle bearings reach ~3.5e6), and
/// there the cage and lubricant, which the model does not describe, fail first.
pub const MAX_SPEED_MULTIPLE: f64 = 2.0;

/// Maximum Hertz contact pressure (Pa) above which a state is flagged: 4.2 GPa, the
/// ISO 76 reference of the static load rating of ball bearings (a permanent
/// deformation of the ball and raceway of 1e-4 of the ball diameter).
pub const STATIC_PRESSURE_LIMIT: f64 = 4.2e9;

/// Maximum Hertz contact pressure (Pa) above which a state is physically destroyed
/// ([`Bearing::check_contact_pressure`] refuses it): 6.2 GPa. The permanent deformation
/// grows as `Q^2`, i.e. as `p^6` (Palmgren), so 4.2 GPa x 10^(1/6) = 6.2 GPa leaves a dent
/// ten times the ISO 76 tolerable one (1e-3 D): the raceways are brinelled, and Hertz'
/// elastic theory no longer describes the contact.
pub const DESTRUCTIVE_PRESSURE: f64 = 6.2e9;

/// The most loaded contact of an evaluation, [`Bearing::max_contact_pressure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPressure {
    /// Maximum Hertz pressure `3 Q / (2 pi a b)` (Pa).
    pub pressure: f64,
    /// Ball index.
    pub ball: usize,
    /// The raceway of that contact.
    pub race: Race,
}

/// Extent of the raceways in contact angle and the smooth taper of the Hertz load
/// towards their edges (see [`Bearing::contact`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
struct Edge {
    /// Lowest contact angle with a raceway (rad): `-alpha_0`, or -90 deg if `alpha_0 = 0`.
    lo: f64,
    /// Highest (rad): 90 deg.
    hi: f64,
    /// Taper widths (rad) at the low and high ends.
    w_lo: f64,
    w_hi: f64,
    /// `(sin, cos)` of the ends of the untapered interior `[lo + w_lo, hi - w_hi]`,
    /// narrowed by [`Edge::MARGIN`] (see [`Edge::interior`]).
    in_lo: (f64, f64),
    in_hi: (f64, f64),
}

impl Edge {
    /// Width of the load taper at a raceway edge: 10 degrees.
    const WIDTH: f64 = 10.0 * PI / 180.0;

    /// Margin (rad) by which [`Edge::interior`] narrows the untapered interval: 1e-9
    /// rad, ten million times the rounding error of its sine test (~1e-16), so that
    /// every direction it accepts is one where the `atan2` test gives a taper of
    /// exactly 1 (and the result is the same as with the angle).
    const MARGIN: f64 = 1e-9;

    fn new(alpha0: f64) -> Edge {
        let (lo, w_lo) = if alpha0 > 0.0 { (-alpha0, Edge::WIDTH.min(alpha0)) } else { (-0.5 * PI, Edge::WIDTH) };
        let hi = 0.5 * PI;
        let w_hi = Edge::WIDTH;
        Edge {
            lo,
            hi,
            w_lo,
            w_hi,
            in_lo: (lo + w_lo + Edge::MARGIN).sin_cos(),
            in_hi: (hi - w_hi - Edge::MARGIN).sin_cos(),
        }
    }

    /// Whether the unit normal `n = (sin alpha, cos alpha)` lies strictly inside the
    /// untapered part of the raceway, `lo + w_lo < alpha < hi - w_hi` (narrowed by
    /// [`Edge::MARGIN`]), without computing `alpha`: `sin(alpha - a) > 0` and
    /// `sin(b - alpha) > 0` together mean `a < alpha < b` for an interval `b - a < pi`
    /// (160 degrees at most here).
    #[inline(always)]
    fn interior(&self, n: V2) -> bool {
        let (sa, ca) = self.in_lo;
        let (sb, cb) = self.in_hi;
        n.x * ca - n.y * sa > 0.0 && sb * n.y - cb * n.x > 0.0
    }

    /// `(s, ds/dalpha)` of the taper at a contact angle inside `(lo, hi)`.
    #[inline(always)]
    fn taper(&self, alpha: f64) -> (f64, f64) {
        // smoothstep S(x) = 3x^2 - 2x^3 on [0, 1], 1 beyond
        let step =
            |x: f64, w: f64| if x >= 1.0 { (1.0, 0.0) } else { (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / w) };
        let (a, da) = step((alpha - self.lo) / self.w_lo, self.w_lo);
        let (b, db) = step((self.hi - alpha) / self.w_hi, self.w_hi);
        (a * b, da * b - a * db)
    }
}

/// `atan2(y, x)` (rad, in `[-pi, pi]`) by the rational approximation of Cephes'
/// `atan` (Moshier) on `|t| <= 0.66` with its two argument reductions: relative error
/// below 2.3e-16 on the reduced argument, a few units in the last place in all (the
/// test `fast_atan2_agrees_with_std`), at a fraction of the cost of the library call.
/// Zeros, infinities and NaN go to the library function.
#[inline]
// Cephes' coefficients as published (the compiler rounds them to the nearest double)
#[allow(clippy::excessive_precision)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    const P: [f64; 5] = [
        -8.750608600031904122785e-1,
        -1.615753718733365076637e1,
        -7.500855792314704667340e1,
        -1.228866684490136173410e2,
        -6.485021904942025371773e1,
    ];
    const Q: [f64; 5] = [
        2.485846490142306297962e1,
        1.650270098316988542046e2,
        4.328810604912902668951e2,
        4.853903996359136964868e2,
        1.945506571482613964425e2,
    ];
    /// `pi/4` minus its double, the bits the reduction `pi/4 + atan((t-1)/(t+1))` adds.
    const MOREBITS: f64 = 3.061616997868383e-17;
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den, swap) = if ay > ax { (ax, ay, true) } else { (ay, ax, false) };
    if !(den > 0.0 && den.is_finite() && num.is_finite()) {
        return y.atan2(x);
    }
    // atan(t) for t = num / den in [0, 1]
    let t = num / den;
    let (u, base, extra) = if t > 0.66 { ((t - 1.0) / (t + 1.0), 0.25 * PI, MOREBITS) } else { (t, 0.0, 0.0) };
    let z = u * u;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    let mut a = base + (u + u * (z * p / q) + extra);
    if swap {
        a = 0.5 * PI - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    a.copysign(y)
}

/// An angle (rad) wrapped to `[0, 2 pi)` with a floor instead of a remainder (a
/// rounding of the angle's size different from `rem_euclid`, and several times faster).
#[inline(always)]
pub(crate) fn wrap_2pi(angle: f64) -> f64 {
    let tau = 2.0 * PI;
    let w = angle - tau * (angle / tau).floor();
    if w >= tau || w < 0.0 { 0.0 } else { w }
}

/// The inverse of a 2x2 matrix by its adjugate and one reciprocal of the determinant,
/// `None` if the determinant is zero. (One division instead of nalgebra's four: the
/// divisions are the per-ball solve's bottleneck.) [`lanes`] computes the same.
#[inline(always)]
fn inverse2(m: &M2) -> Option<M2> {
    let (m11, m12, m21, m22) = (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    let det = m11 * m22 - m21 * m12;
    if det == 0.0 {
        return None;
    }
    let r = 1.0 / det;
    Some(M2::new(m22 * r, -m12 * r, -m21 * r, m11 * r))
}

/// The point `rho (sin th, cos th)`.
#[inline(always)]
fn polar(th: f64, rho: f64) -> V2 {
    let (sn, cs) = th.sin_cos();
    V2::new(sn, cs) * rho
}

/// A Jones bearing ready for evaluation: the type's constants, precomputed.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Bearing {
    name: String,
    z: usize,
    d: f64,
    dm: f64,
    alpha0: f64,
    sign: f64,
    control: RaceControl,
    lambda_i: f64,
    lambda_o: f64,
    /// Hertz contact ball / inner race.
    pub(crate) hertz_inner: HertzContact,
    /// Hertz contact ball / outer race.
    pub(crate) hertz_outer: HertzContact,
    mass: f64,
    inertia: f64,
    /// (f_i - 1/2) D: inner groove centre to ball centre at zero load (m).
    gi: f64,
    /// (f_o - 1/2) D.
    go: f64,
    /// A0 = (f_i + f_o - 1) D.
    a0: f64,
    /// The inner groove centre at zero displacement, `A0 (sin alpha_0, cos alpha_0)` (m).
    a_nominal: [f64; 2],
    /// `(K_i^(-2/3), K_o^(-2/3))` (m N^(-2/3)): how two Hertz springs in series share
    /// an interference (cold start).
    compliance_weights: (f64, f64),
    /// Radius of the locus of inner groove curvature centres (m).
    r_groove_inner: f64,
    /// Raceway contact radii (m): outer (d_m + D cos a0)/2, inner (d_m - D cos a0)/2.
    r_race_outer: f64,
    r_race_inner: f64,
    traction_mu: f64,
    gyroscopic: bool,
    /// Extent of the raceways in contact angle (see [`Bearing::contact`]).
    edge: Edge,
    /// Force scale of the convergence test: the inner-contact load at a deflection
    /// of 1e-3 D (N).
    force_scale: f64,
}

/// Per-ball warm-start storage, allocated once by [`Bearing::new_state`]: the last
/// solution of every ball (its centre, the inner-groove centre it was solved for and
/// the first-order sensitivity of the one to the other, from which the next solve is
/// predicted), and the ball pitch angles' sines and cosines. Structure of arrays, one
/// entry per ball.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BearingState {
    /// Ball centre `X` (m) of the last solution.
    x: Vec<[f64; 2]>,
    valid: Vec<bool>,
    /// Inner-groove centre `A` (m) of the last solution.
    a: Vec<[f64; 2]>,
    /// `dX/dA = (G_i + G_o)^-1 G_i` (-) at the last solution, row-major.
    sens: Vec<[f64; 4]>,
    /// `(sin, cos)` of the pitch angle `2 pi k / Z` of ball `k` (its azimuth minus the
    /// cage angle).
    pitch: Vec<(f64, f64)>,
    /// Newton iterations spent in the last `evaluate` (all balls).
    pub iterations: usize,
    /// The ball loads of the last evaluation's speed, with the bearing constants they
    /// were computed from (recomputed when either differs).
    #[cfg_attr(feature = "serde", serde(skip))]
    env: Option<([u64; 4], BallEnv)>,
}

impl BearingState {
    /// Forgets the warm start (the next evaluation starts cold).
    pub fn reset(&mut self) {
        self.valid.iter_mut().for_each(|v| *v = false);
    }
}

/// State of one ball after an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BallOutput {
    /// Azimuth of the ball centre (rad, wrapped to `[0, 2 pi)`).
    pub azimuth: f64,
    /// Normal load at the inner-race contact (N).
    pub q_inner: f64,
    /// Normal load at the outer-race contact (N).
    pub q_outer: f64,
    /// Direction `(axial, radial)` of the inner contact's normal (any length; the
    /// nominal one for a ball whose contacts are undefined): the contact angles are
    /// computed from it only when asked for ([`BallOutput::angle_inner`]), off the
    /// time-stepping path, which reads the loads alone.
    normal_inner: [f64; 2],
    /// The same for the outer contact.
    normal_outer: [f64; 2],
}

impl BallOutput {
    /// Inner-race contact angle (rad), from the radial plane towards the loaded axial
    /// direction.
    pub fn angle_inner(&self) -> f64 {
        atan2(self.normal_inner[0], self.normal_inner[1])
    }

    /// Outer-race contact angle (rad).
    pub fn angle_outer(&self) -> f64 {
        atan2(self.normal_outer[0], self.normal_outer[1])
    }
}

/// Result of an evaluation; preallocated by [`BearingOutput::new`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BearingOutput {
    /// `(Fx, Fy, Fz, My, Mz)` (N, N·m): the load the inner ring applies to the
    /// bearing (minus the bearing's reaction on the inner ring).
    pub force: [f64; 5],
    /// Tangent stiffness `d force / d delta` (N/m, N, N·m/rad); row = force
    /// component, column = displacement component. Not symmetric at speed (the
    /// gyroscopic tractions are not conservative).
    pub stiffness: [[f64; 5]; 5],
    /// Per-ball loads and contact angles.
    pub balls: Vec<BallOutput>,
}

impl BearingOutput {
    /// Storage for a bearing's output.
    pub fn new(bearing: &Bearing) -> BearingOutput {
        BearingOutput { force: [0.0; 5], stiffness: [[0.0; 5]; 5], balls: vec![BallOutput::default(); bearing.z] }
    }

    /// Mean operating contact angle (rad) of the loaded balls, `(alpha_i + alpha_o)/2`
    /// averaged over the balls that carry load; `None` if no ball is loaded.
    pub fn mean_contact_angle(&self) -> Option<f64> {
        let (mut s, mut n) = (0.0, 0usize);
        for b in &self.balls {
            if b.q_inner > 0.0 && b.q_outer > 0.0 {
                s += 0.5 * (b.angle_inner() + b.angle_outer());
                n += 1;
            }
        }
        (n > 0).then(|| s / n as f64)
    }
}

/// Ball loads, speeds and derived constants of one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
struct BallEnv {
    /// Centrifugal force (N).
    fc: f64,
    /// Outer-contact deflection under the centrifugal force alone, `(F_c / K_o)^(2/3)` (m).
    sink: f64,
    /// lambda_i M_g / D (N).
    ti: f64,
    /// lambda_o M_g / D (N).
    to: f64,
}

/// Progress of one ball through the lockstep iterations of [`Bearing::evaluate`].
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// At `x`, to be evaluated (or evaluated, to be stepped).
    Start,
    /// At the trial point `x` of a full Newton step from a residual of squared norm `rn2`.
    Trial,
    /// Converged.
    Done,
    /// Left to the full solve.
    Slow,
}

/// One ball in the lockstep iterations of [`Bearing::evaluate`].
struct Lane {
    phi: f64,
    ta: [f64; 5],
    tr: [f64; 5],
    a: V2,
    gaps: (f64, f64),
    starts: [Option<V2>; 2],
    x: V2,
    r: V2,
    rn2: f64,
    ci: ContactEval,
    co: ContactEval,
    /// `(G_i + G_o)^-1` of the solution, if the last Newton step left it.
    inv: Option<M2>,
    phase: Phase,
}

impl Lane {
    fn empty() -> Lane {
        let c = ContactEval::open(0.0, V2::zeros());
        Lane {
            phi: 0.0,
            ta: [0.0; 5],
            tr: [0.0; 5],
            a: V2::zeros(),
            gaps: (0.0, 0.0),
            starts: [None; 2],
            x: V2::zeros(),
            r: V2::zeros(),
            rn2: 0.0,
            ci: c,
            co: c,
            inv: None,
            phase: Phase::Done,
        }
    }
}

/// Outcome of [`Bearing::newton_step`].
// by value: it lives in registers or on the stack for one iteration, and boxing the
// solution would allocate in `evaluate`
#[allow(clippy::large_enum_variant)]
enum Step {
    /// Converged: the centre and its contacts, and `(G_i + G_o)^-1` when the contacts
    /// were carried along with their Jacobians kept (then it is that of the solution).
    Done((V2, ContactEval, ContactEval), Option<M2>),
    Moved(V2),
    Try(V2),
    Fail,
}

/// Value and derivative of one contact's force on the ball, `h(v) = Q n + c t`, as a
/// function of the vector `v` from one groove curvature centre to the other point
/// (ball centre or groove centre), see [`Bearing::contact`].
#[derive(Clone, Copy)]
struct ContactEval {
    h: V2,
    g: M2,
    q: f64,
    dist: f64,
    n: V2,
    /// `dQ/dv` (N/m).
    qv: V2,
}

impl ContactEval {
    /// An open contact (no load) at distance `dist` along `n`.
    #[inline(always)]
    fn open(dist: f64, n: V2) -> ContactEval {
        ContactEval { h: V2::zeros(), g: M2::zeros(), q: 0.0, dist, n, qv: V2::zeros() }
    }
}

impl Bearing {
    /// Builds the bearing model.
    ///
    /// `axial_sign` (+1 or -1): the inner ring's axial displacement relative to the
    /// outer ring that loads the contacts is along `axial_sign * x`. A back-to-back
    /// (O, DB) pair has opposite signs with the nose-side bearing at +1 when the
    /// inner rings are pushed towards each other by the preload (its pressure cone
    /// apex lies on the nose side); face-to-face (X, DF) is the reverse pattern
    /// (nose-side bearing -1, rear bearing +1); tandem (T, DT) uses equal signs.
    pub fn new(t: &BearingType, axial_sign: f64, control: RaceControl) -> Result<Bearing, BearingError> {
        t.validate()?;
        if axial_sign != 1.0 && axial_sign != -1.0 {
            return Err(BearingError::InvalidParameter {
                bearing: t.name.clone(),
                field: "axial_sign",
                value: axial_sign,
                requirement: "+1 or -1",
            });
        }
        let d = t.ball_diameter;
        let dm = t.pitch_diameter;
        let a0 = t.contact_angle;
        let gamma = d * a0.cos() / dm;
        let ep =
            reduced_modulus(t.ball.youngs_modulus, t.ball.poisson_ratio, t.race.youngs_modulus, t.race.poisson_ratio);
        // Curvatures (Harris): ball 2/D in both planes; inner race in the rolling
        // plane 2 gamma / (D (1 - gamma)), outer -2 gamma / (D (1 + gamma)); grooves
        // -1/(f D).
        let hertz_inner = HertzContact::new(0.5 * d * (1.0 - gamma), 1.0 / (2.0 / d - 1.0 / (t.f_inner * d)), ep);
        let hertz_outer = HertzContact::new(0.5 * d * (1.0 + gamma), 1.0 / (2.0 / d - 1.0 / (t.f_outer * d)), ep);
        let (lambda_i, lambda_o) = control.lambdas();
        let mass = t.ball.density * PI * d.powi(3) / 6.0;
        Ok(Bearing {
            name: t.name.clone(),
            z: t.n_balls,
            d,
            dm,
            alpha0: a0,
            sign: axial_sign,
            control,
            lambda_i,
            lambda_o,
            hertz_inner,
            hertz_outer,
            mass,
            inertia: 0.1 * mass * d * d,
            gi: (t.f_inner - 0.5) * d,
            go: (t.f_outer - 0.5) * d,
            a0: (t.f_inner + t.f_outer - 1.0) * d,
            a_nominal: {
                let (sa0, ca0) = a0.sin_cos();
                let a0d = (t.f_inner + t.f_outer - 1.0) * d;
                [a0d * sa0, a0d * ca0]
            },
            compliance_weights: (hertz_inner.stiffness.powf(-2.0 / 3.0), hertz_outer.stiffness.powf(-2.0 / 3.0)),
            r_groove_inner: 0.5 * dm + (t.f_inner - 0.5) * d * a0.cos(),
            r_race_outer: 0.5 * (dm + d * a0.cos()),
            r_race_inner: 0.5 * (dm - d * a0.cos()),
            traction_mu: DEFAULT_TRACTION_LIMIT,
            gyroscopic: true,
            edge: Edge::new(a0),
            force_scale: (hertz_inner.stiffness * (1e-3 * d).powf(1.5)).max(1.0),
        })
    }

    /// Sets the Coulomb coefficient `mu` (>= 0) that caps each raceway traction
    /// balancing the gyroscopic moment: `c = min(lambda M_g / D, mu Q)`. Jones'
    /// model assumes the traction is always available; the cap only acts on lightly
    /// loaded contacts (below `lambda M_g / (mu D)`) and makes the traction vanish
    /// with the normal load, so a ball that loses a contact stays in equilibrium.
    /// `f64::INFINITY` gives Jones' uncapped model for loaded contacts.
    pub fn with_traction_limit(mut self, mu: f64) -> Result<Bearing, BearingError> {
        if mu.is_nan() || mu < 0.0 {
            return Err(BearingError::InvalidParameter {
                bearing: self.name.clone(),
                field: "traction_limit",
                value: mu,
                requirement: ">= 0",
            });
        }
        self.traction_mu = mu;
        Ok(self)
    }

    /// Enables (default) or disables the gyroscopic moment (for comparisons).
    pub fn with_gyroscopic_moment(mut self, enabled: bool) -> Bearing {
        self.gyroscopic = enabled;
        self
    }

    /// Designation.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of balls.
    pub fn n_balls(&self) -> usize {
        self.z
    }
    /// `axial_sign` given at construction.
    pub fn axial_sign(&self) -> f64 {
        self.sign
    }
    /// Race control.
    pub fn race_control(&self) -> RaceControl {
        self.control
    }
    /// Hertz contacts `(inner, outer)`.
    pub fn hertz(&self) -> (&HertzContact, &HertzContact) {
        (&self.hertz_inner, &self.hertz_outer)
    }
    /// Load-deflection constants `(K_i, K_o)` (N/m^1.5).
    pub fn hertz_constants(&self) -> (f64, f64) {
        (self.hertz_inner.stiffness, self.hertz_outer.stiffness)
    }
    /// Ball mass (kg).
    pub fn ball_mass(&self) -> f64 {
        self.mass
    }
    /// Ball polar moment of inertia `m D^2 / 10` (kg m^2).
    pub fn ball_inertia(&self) -> f64 {
        self.inertia
    }
    /// Distance between the groove curvature centres at zero load,
    /// `A0 = (f_i + f_o - 1) D` (m).
    pub fn a0(&self) -> f64 {
        self.a0
    }
    /// Radius of the locus of inner-groove curvature centres,
    /// `d_m/2 + (f_i - 1/2) D cos(alpha_0)` (m): the lever arm of tilts.
    pub fn inner_groove_radius(&self) -> f64 {
        self.r_groove_inner
    }
    /// Raceway contact radius (m) of a race: outer `(d_m + D cos alpha_0)/2`, inner
    /// `(d_m - D cos alpha_0)/2`.
    pub fn race_radius(&self, race: Race) -> f64 {
        match race {
            Race::Outer => self.r_race_outer,
            Race::Inner => self.r_race_inner,
        }
    }
    /// Nominal contact angle (rad).
    pub fn contact_angle(&self) -> f64 {
        self.alpha0
    }

    /// Kinematic geometry at the nominal contact angle.
    pub fn kinematics(&self) -> KinematicGeometry {
        KinematicGeometry {
            n_balls: self.z,
            ball_diameter: self.d,
            pitch_diameter: self.dm,
            contact_angle: self.alpha0,
        }
    }

    /// Kinematic geometry at a given (e.g. operating) contact angle (rad).
    pub fn kinematics_at(&self, contact_angle: f64) -> KinematicGeometry {
        KinematicGeometry { contact_angle, ..self.kinematics() }
    }

    /// Warm-start storage for this bearing.
    pub fn new_state(&self) -> BearingState {
        BearingState {
            x: vec![[0.0; 2]; self.z],
            valid: vec![false; self.z],
            a: vec![[0.0; 2]; self.z],
            sens: vec![[0.0; 4]; self.z],
            pitch: (0..self.z).map(|k| self.pitch_angle(k).sin_cos()).collect(),
            iterations: 0,
            env: None,
        }
    }

    /// Pitch angle `2 pi k / Z` (rad) of ball `k`: its azimuth minus the cage angle.
    #[inline(always)]
    fn pitch_angle(&self, k: usize) -> f64 {
        2.0 * PI * k as f64 / self.z as f64
    }

    /// Centrifugal force `F_c = m d_m w_c^2 / 2` (N) and gyroscopic moment
    /// `M_g = J |w_b| |w_c| sin(beta)` (N·m) of a ball at a shaft speed (rad/s).
    ///
    /// Kinematics (bearing-kinematics, no slip, stationary outer ring) at the nominal
    /// contact angle: `w_c` the cage speed (paper eq. 7), `w_b` the ball spin relative
    /// to the cage, pitch angle `beta = alpha_0`. The change of contact angle under
    /// load alters `cos(alpha)` in `w_c` by a fraction of a percent.
    pub fn ball_loads(&self, shaft_speed: f64) -> (f64, f64) {
        let k = self.kinematics();
        let wc = k.cage_speed(shaft_speed, 0.0);
        let wb = k.ball_spin_speed(shaft_speed, 0.0);
        let fc = 0.5 * self.mass * self.dm * wc * wc;
        let mg = if self.gyroscopic { self.inertia * wb.abs() * wc.abs() * self.alpha0.sin() } else { 0.0 };
        (fc, mg)
    }

    fn env(&self, shaft_speed: f64) -> BallEnv {
        let (fc, mg) = self.ball_loads(shaft_speed);
        let sink = (fc / self.hertz_outer.stiffness).powf(2.0 / 3.0);
        BallEnv { fc, sink, ti: self.lambda_i * mg / self.d, to: self.lambda_o * mg / self.d }
    }

    /// One contact: `v` from the groove curvature centre to the ball centre (outer) or
    /// from the ball centre to the inner groove centre (inner); `gap` the unloaded
    /// distance (`(f - 1/2) D` plus any defect); `traction` `lambda M_g / D`.
    /// Returns `h = Q n + c t` (`n = v/|v|`, `t = (n_2, -n_1)`, `c` the traction) and
    /// `G = dh/dv = n q_v + (Q/|v|) P + (dc/dQ) t q_v + (c/|v|) J P`
    /// (`P = I - n n^T`, `J = [[0, 1], [-1, 0]]`, `q_v = dQ/dv`).
    ///
    /// *Raceway extent.* The model's grooves are full tori, but a raceway covers only
    /// contact angles `alpha = atan2(n_1, n_2)` within `(alpha_lo, 90 deg)`: an
    /// angular-contact ring has its raceway on the thrust side (the outer ring's
    /// counterbore is the low shoulder), `alpha_lo = -alpha_0` the mirror of the
    /// nominal angle (a deep-groove bearing, `alpha_0 = 0`, has both flanks:
    /// `alpha_lo = -90 deg`); beyond 90 degrees the torus lies off the ring. Rings
    /// pulled apart by more than the clearance `2 A0 sin(alpha_0)` therefore separate
    /// instead of pinching the balls between the reverse flanks of the tori. Towards
    /// either end the contact ellipse runs off the land: the Hertz load is tapered to
    /// zero by `s(alpha) Q` with a smoothstep `s` over [`Bearing`]'s edge widths (10
    /// degrees, at most `alpha_0` on the reverse side), so that the contact law stays
    /// continuously differentiable and the per-ball solve has a root to find; contacts
    /// at ordinary angles are untouched. `q_v = s kq n^T + Q s'(alpha) t^T / |v|`.
    #[inline(always)]
    fn contact(hz: &HertzContact, v: V2, gap: f64, traction: f64, mu: f64, edge: &Edge) -> ContactEval {
        let dist = v.norm();
        let inv_dist = 1.0 / dist;
        let n = if dist > 0.0 { v * inv_dist } else { V2::new(0.0, 1.0) };
        let delta = dist - gap;
        if delta <= 0.0 || dist <= 0.0 {
            return ContactEval::open(dist, n);
        }
        // The taper is exactly 1 inside the untapered part of the raceway, which is
        // tested on the normal itself; the angle is needed only near the edges.
        let (s, ds) = if edge.interior(n) {
            (1.0, 0.0)
        } else {
            let alpha = atan2(n.x, n.y);
            if alpha <= edge.lo || alpha >= edge.hi {
                return ContactEval::open(dist, n);
            }
            edge.taper(alpha)
        };
        let sd = delta.sqrt();
        let q0 = hz.stiffness * delta * sd;
        let q = s * q0;
        let t = V2::new(n.y, -n.x);
        // dQ/dv: along n from the deflection, along t from the taper
        let qv = n * (1.5 * hz.stiffness * sd * s) + t * (q0 * ds * inv_dist);
        let (c, dcdq) = if traction <= mu * q { (traction, 0.0) } else { (mu * q, mu) };
        // G = (n + dcdq t) qv^T + (Q/|v|) P + (c/|v|) J P with, for the unit n,
        // P = I - n n^T = [[n2^2, -n1 n2], [-n1 n2, n1^2]] and
        // J P = J - t n^T = [[-n1 n2, n1^2], [-n2^2, n1 n2]]
        let (qd, cd) = (q * inv_dist, c * inv_dist);
        let w = n + t * dcdq;
        let (xx, xy, yy) = (n.x * n.x, n.x * n.y, n.y * n.y);
        let g = M2::new(
            w.x * qv.x + qd * yy - cd * xy,
            w.x * qv.y - qd * xy + cd * xx,
            w.y * qv.x - qd * xy - cd * yy,
            w.y * qv.y + qd * xx + cd * xy,
        );
        ContactEval { h: n * q + t * c, g, q, dist, n, qv }
    }

    /// The contact `c` moved by `dv` (its vector `v` to `v + dv`), to first order:
    /// `h + G dv`, `Q + q_v . dv`, the normal turned by `P dv / |v|`; the Jacobian is
    /// kept. Used for the last, sub-tolerance Newton correction, where the neglected
    /// second-order terms are below rounding.
    #[inline(always)]
    fn shifted(c: &ContactEval, dv: V2) -> ContactEval {
        if c.q == 0.0 {
            let dist = (c.n * c.dist + dv).norm();
            return ContactEval { dist, ..*c };
        }
        let along = c.n.dot(&dv);
        let n = c.n + (dv - c.n * along) / c.dist;
        ContactEval { h: c.h + c.g * dv, g: c.g, q: c.q + c.qv.dot(&dv), dist: c.dist + along, n, qv: c.qv }
    }

    /// Residual of ball equilibrium `R(X) = h_i(A - X) - h_o(X) + F_c e_r` and the two
    /// contacts.
    #[inline(always)]
    fn residual(&self, x: V2, a: V2, gaps: (f64, f64), env: &BallEnv, scale: f64) -> (V2, ContactEval, ContactEval) {
        let ci = Self::contact(&self.hertz_inner, a - x, gaps.0, env.ti * scale, self.traction_mu, &self.edge);
        let co = Self::contact(&self.hertz_outer, x, gaps.1, env.to * scale, self.traction_mu, &self.edge);
        let r = ci.h - co.h + V2::new(0.0, env.fc * scale);
        (r, ci, co)
    }

    /// A cold starting point: the ball on the line of groove centres, the total
    /// interference shared as between two Hertz springs in series, or (no
    /// interference) pushed onto the outer race by the centrifugal force.
    fn cold_start(&self, a: V2, gaps: (f64, f64), env: &BallEnv) -> V2 {
        let na = a.norm();
        let dir = if na > 0.0 { a / na } else { V2::new(0.0, 1.0) };
        let total = na - gaps.0 - gaps.1;
        let (wi, wo) = self.compliance_weights;
        let delta_o = if total > 0.0 {
            total * wo / (wi + wo) + env.sink
        } else if env.fc > 0.0 {
            env.sink
        } else {
            // free ball at rest: share the clearance, both contacts open
            total * wo / (wi + wo)
        };
        dir * (gaps.1 + delta_o)
    }

    /// Convergence level of a ball's force residual (N): `1e-13 F_ref`, or, for a ball
    /// whose loads `Q_i + Q_o + F_c` are below `1e-2 F_ref` (a ball nearly unloaded, at
    /// the onset of contact at low speed), `1e-11` of its loads, so that such a ball's
    /// equilibrium is as accurate relative to its own loads as a loaded ball's.
    #[inline(always)]
    fn force_tolerance(&self, qi: f64, qo: f64, fc: f64) -> f64 {
        (1e-13 * self.force_scale).min(1e-11 * (qi + qo + fc))
    }

    /// Damped Newton on one ball from `x`, forces scaled by `scale` (continuation).
    ///
    /// Each iteration first tries the full Cartesian Newton step
    /// `dX = (G_i + G_o)^-1 R`. If it does not reduce `|R|`, the step is redone in polar
    /// coordinates of the ball centre about the outer groove centre,
    /// `X = rho (sin th, cos th)`, with backtracking along that curve: a lightly loaded
    /// ball slides along the groove (small tangential stiffness `Q / rho`) while the
    /// Hertz contact is stiff in `rho`, and a straight step would leave the circle and
    /// be cut back at every iteration. Polar Jacobian `dR/d(rho, th) = -(G_i + G_o)
    /// [n, rho t]`. Convergence when `|R| <= 1e-13 F_ref` or a full step is below
    /// `1e-13 D`; in the latter case the contacts are carried to the corrected centre
    /// to first order ([`Bearing::shifted`]) instead of being evaluated again.
    /// Returns the centre and its two contacts.
    fn newton(
        &self,
        mut x: V2,
        a: V2,
        gaps: (f64, f64),
        env: &BallEnv,
        scale: f64,
        iters: &mut usize,
    ) -> Option<(V2, ContactEval, ContactEval)> {
        let (mut r, mut ci, mut co) = self.residual(x, a, gaps, env, scale);
        for _ in 0..60 {
            let rn2 = r.norm_squared();
            let g = ci.g + co.g;
            match self.newton_step(x, r, &ci, &co, a, gaps, env, scale, iters) {
                Step::Done(sol, _) => return Some(sol),
                Step::Fail => return None,
                Step::Moved(xn) => {
                    x = xn;
                    (r, ci, co) = self.residual(x, a, gaps, env, scale);
                    continue;
                }
                Step::Try(xt) => {
                    let (rt, cit, cot) = self.residual(xt, a, gaps, env, scale);
                    if Self::decreased(&rt, rn2) {
                        (x, r, ci, co) = (xt, rt, cit, cot);
                        continue;
                    }
                }
            }
            // Polar step with backtracking.
            let rn = rn2.sqrt();
            let rho = x.norm();
            let th = x.x.atan2(x.y);
            let (sn, cs) = th.sin_cos();
            let jac = g * M2::from_columns(&[V2::new(sn, cs), V2::new(cs, -sn) * rho]);
            let st = jac.try_inverse()? * r;
            let (drho, dth) = (st.x, st.y);
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                let (s2, c2) = (th + alpha * dth).sin_cos();
                let xt = V2::new(s2, c2) * (rho + alpha * drho);
                let (rt, cit, cot) = self.residual(xt, a, gaps, env, scale);
                if rt.norm() < rn * (1.0 - 1e-4 * alpha) {
                    (x, r, ci, co) = (xt, rt, cit, cot);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                return None;
            }
        }
        None
    }

    /// Whether the residual `rt` is below `(1 - 1e-4)` of the one of squared norm `rn2`
    /// (the acceptance of a full Newton step).
    #[inline(always)]
    fn decreased(rt: &V2, rn2: f64) -> bool {
        rt.norm_squared() < rn2 * (1.0 - 1e-4f64).powi(2)
    }

    /// One iteration of [`Bearing::newton`] up to its full Cartesian step, at `x` with
    /// residual `r` and contacts `ci`, `co`: converged (`Done`), a new point without
    /// contact (`Moved`: the ball put onto the outer race), the full step to try
    /// (`Try`), or no step (`Fail`: a singular Jacobian). Counts the iteration.
    #[inline(always)]
    fn newton_step(
        &self,
        x: V2,
        r: V2,
        ci: &ContactEval,
        co: &ContactEval,
        a: V2,
        gaps: (f64, f64),
        env: &BallEnv,
        scale: f64,
        iters: &mut usize,
    ) -> Step {
        *iters += 1;
        // the tests compare squared norms (no square roots)
        if r.norm_squared() <= self.force_tolerance(ci.q, co.q, env.fc * scale).powi(2) {
            return Step::Done((x, *ci, *co), None);
        }
        if ci.q == 0.0 && co.q == 0.0 {
            // No contact: only the centrifugal force acts; put the ball onto the
            // outer race along its current direction.
            if env.fc * scale == 0.0 {
                return Step::Done((x, *ci, *co), None); // a free ball at rest: any position is an equilibrium
            }
            let rho = x.norm();
            let dir = if rho > 0.0 { x / rho } else { V2::new(0.0, 1.0) };
            let sink =
                if scale == 1.0 { env.sink } else { (env.fc * scale / self.hertz_outer.stiffness).powf(2.0 / 3.0) };
            return Step::Moved(dir * (gaps.1 + sink));
        }
        let Some(inv) = inverse2(&(ci.g + co.g)) else { return Step::Fail };
        let dx = inv * r;
        if dx.norm_squared() <= (1e-13 * self.d).powi(2) {
            // carry the contacts along unless the step changes a load by more than
            // 1e-6 of itself (a contact at its onset), where they are evaluated anew
            let (si, so) = (Self::shifted(ci, -dx), Self::shifted(co, dx));
            let small = |a: &ContactEval, b: &ContactEval| (a.q - b.q).abs() <= 1e-6 * a.q;
            if small(ci, &si) && small(co, &so) {
                return Step::Done((x + dx, si, so), Some(inv));
            }
            let (_, ci, co) = self.residual(x + dx, a, gaps, env, scale);
            return Step::Done((x + dx, ci, co), None);
        }
        Step::Try(x + dx)
    }

    /// Solves ball equilibrium, trying the warm start, then a cold start, then the
    /// bracketed polar search ([`Bearing::bracketed`]), then speed continuation from
    /// the zero-speed solution.
    ///
    /// `starts`: the predicted centre (the last solution moved by its first-order
    /// sensitivity to `A`) and the last solution itself; either may be absent.
    fn solve_ball(
        &self,
        starts: [Option<V2>; 2],
        a: V2,
        gaps: (f64, f64),
        env: &BallEnv,
        iters: &mut usize,
    ) -> Option<(V2, ContactEval, ContactEval)> {
        for (i, x0) in starts.iter().enumerate() {
            if let Some(x0) = *x0
                && (i == 0 || starts[0] != Some(x0))
                && let Some(sol) = self.newton(x0, a, gaps, env, 1.0, iters)
            {
                return Some(sol);
            }
        }
        let xc = self.cold_start(a, gaps, env);
        if let Some(sol) = self.newton(xc, a, gaps, env, 1.0, iters) {
            return Some(sol);
        }
        let fin = |x: V2| {
            let (_, ci, co) = self.residual(x, a, gaps, env, 1.0);
            (x, ci, co)
        };
        if let Some(x) = self.bracketed(a, gaps, env, iters) {
            return Some(fin(x));
        }
        let mut x = self.cold_start(a, gaps, &BallEnv { fc: 0.0, sink: 0.0, ..*env });
        for s in 0..=16 {
            x = self.newton(x, a, gaps, env, s as f64 / 16.0, iters)?.0;
        }
        Some(fin(x))
    }

    /// Radial force balance of a ball centred at `rho (sin th, cos th)` about the outer
    /// groove centre: `F = R . e_rho`, `dF/drho = -e_rho^T (G_i + G_o) e_rho`, and `R`.
    #[inline(always)]
    fn radial_balance(&self, rho: f64, th: f64, a: V2, gaps: (f64, f64), env: &BallEnv) -> (f64, f64, V2) {
        let (sn, cs) = th.sin_cos();
        let e = V2::new(sn, cs);
        let (r, ci, co) = self.residual(e * rho, a, gaps, env, 1.0);
        let g = ci.g + co.g;
        (r.dot(&e), -(e.dot(&(g * e))), r)
    }

    /// For a ball direction `th` about the outer groove centre, the radius `rho` at
    /// which the radial balance `F(rho) = 0` holds: a bracket expanded from `rho0`
    /// (`F > 0` below the root: the outer contact's load grows with `rho`, the inner
    /// one's falls), then Newton safeguarded by bisection, to adjacent floating-point
    /// numbers. Returns `(rho, R)` at the point of smallest `|F|`.
    fn radial_root(
        &self,
        th: f64,
        rho0: f64,
        a: V2,
        gaps: (f64, f64),
        env: &BallEnv,
        iters: &mut usize,
    ) -> Option<(f64, V2)> {
        let mut eval = |rho: f64| {
            *iters += 1;
            self.radial_balance(rho, th, a, gaps, env)
        };
        let (mut x, (mut f, mut df, mut r)) = (rho0, eval(rho0));
        let mut best = (rho0, f.abs(), r);
        if f == 0.0 {
            return Some((rho0, r));
        }
        let (mut lo, mut hi) = if f > 0.0 { (rho0, f64::INFINITY) } else { (f64::NEG_INFINITY, rho0) };
        let mut h = 1e-3 * (rho0 - gaps.1).abs() + 1e-12 * self.d;
        for _ in 0..200 {
            if lo.is_finite() && hi.is_finite() {
                break;
            }
            let next = if f > 0.0 { x + h } else { x - h };
            if next <= 0.0 || h > 10.0 * self.d {
                return None;
            }
            h *= 2.0;
            x = next;
            (f, df, r) = eval(x);
            if f.abs() < best.1 {
                best = (x, f.abs(), r);
            }
            if f == 0.0 {
                return Some((x, r));
            }
            if f > 0.0 { lo = x } else { hi = x }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return None;
        }
        for _ in 0..200 {
            if hi - lo <= 4.0 * f64::EPSILON * hi {
                break;
            }
            let newton = if df < 0.0 { x - f / df } else { f64::NAN };
            x = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            (f, df, r) = eval(x);
            if f.abs() < best.1 {
                best = (x, f.abs(), r);
            }
            if f == 0.0 {
                break;
            }
            if f > 0.0 { lo = x } else { hi = x }
        }
        Some((best.0, best.2))
    }

    /// Fallback of the per-ball solve: nested bracketed root searches in polar
    /// coordinates `X = rho (sin th, cos th)` about the outer groove centre. For each
    /// direction `th`, [`Bearing::radial_root`] solves the radial balance; the
    /// tangential residual `g(th) = R . t_th` then falls through zero at the
    /// equilibrium (at zero speed `g = -(1/rho) dPhi/dth` of the reduced elastic
    /// potential, which is quasi-convex in `th`), so a bracket in `th` expanded from
    /// the line of groove centres and refined by the Illinois variant of regula falsi
    /// converges. Directions without a radial root (far from the line of centres,
    /// where the inner race pushes the ball back) count as being on that side of the
    /// root. The result is polished by Newton when it can.
    ///
    /// This is the case Newton cannot start from: near zero interference (rings at
    /// zero-load contact, or a ball unloaded but for its centrifugal force) both
    /// Hertz contacts sit at their onset, where `dQ/d delta = 1.5 K delta^0.5`
    /// vanishes; the ball must slide along the groove until its wedging between the
    /// races balances the tangential part of `F_c`, a restoring force that grows as
    /// the fourth power of the slide. The Jacobian is singular at the start and
    /// Newton's steps creep.
    fn bracketed(&self, a: V2, gaps: (f64, f64), env: &BallEnv, iters: &mut usize) -> Option<V2> {
        let x = self.bracketed_only(a, gaps, env, iters)?;
        Some(self.newton(x, a, gaps, env, 1.0, iters).map_or(x, |sol| sol.0))
    }

    /// The bracketed search of [`Bearing::bracketed`] without the Newton polish.
    fn bracketed_only(&self, a: V2, gaps: (f64, f64), env: &BallEnv, iters: &mut usize) -> Option<V2> {
        // the outer contact exists for normals between the reverse-flank limit and 90 deg
        let th_max = 0.5 * PI - 1e-3;
        let th_min = self.edge.lo.max(-th_max);
        let rho_start = gaps.1 + env.sink;
        let mut rho_guess = rho_start;
        // g(th) with the radius of radial balance; None if that has no root.
        let g_at = |th: f64, rho_guess: &mut f64, iters: &mut usize| -> Option<(f64, f64, V2)> {
            let (rho, r) = self.radial_root(th, *rho_guess, a, gaps, env, iters)?;
            *rho_guess = rho;
            let (sn, cs) = th.sin_cos();
            Some((r.dot(&V2::new(cs, -sn)), rho, r))
        };
        let mut best: Option<(f64, f64, V2)> = None; // (th, rho, R)
        let consider = |th: f64, v: &Option<(f64, f64, V2)>, best: &mut Option<(f64, f64, V2)>| {
            if let Some((_, rho, r)) = v
                && best.is_none_or(|b| r.norm() < b.2.norm())
            {
                *best = Some((th, *rho, *r));
            }
        };
        // start on the line of groove centres (where a loaded ball is); if the radial
        // balance has no root there, at the nominal contact angle, then radially
        let mut start = None;
        for th in [a.x.atan2(a.y), self.alpha0, 0.0] {
            let th = th.clamp(th_min, th_max);
            let v = g_at(th, &mut rho_guess, iters);
            consider(th, &v, &mut best);
            if v.is_some() {
                start = Some((th, v));
                break;
            }
        }
        let (th_a, v0) = start?;
        let g0 = v0.map_or(0.0, |v| v.0);
        // pseudo-value of g where the radial balance has no root: the inner race pushes
        // the ball back towards the start
        let side = |th: f64| if th > th_a { -1.0 } else { 1.0 };
        // (th, g, real): the bracket ends
        let mut lo = (th_a, g0, v0.is_some());
        let mut hi = lo;
        if g0 != 0.0 {
            // walk away from the line of centres, doubling the step, until g changes
            // sign (towards larger th first if g > 0: g falls through the root)
            let up = g0 > 0.0;
            let mut found = false;
            for dir in [up, !up] {
                let mut h = 1e-4;
                let mut prev = lo;
                let mut rg = rho_start;
                loop {
                    let th = if dir { (prev.0 + h).min(th_max) } else { (prev.0 - h).max(th_min) };
                    if th == prev.0 {
                        break;
                    }
                    h *= 2.0;
                    let v = g_at(th, &mut rg, iters);
                    consider(th, &v, &mut best);
                    let cur = (th, v.map_or(side(th), |v| v.0), v.is_some());
                    if (cur.1 > 0.0) != (g0 > 0.0) || cur.1 == 0.0 {
                        (lo, hi) = if g0 > 0.0 { (prev, cur) } else { (cur, prev) };
                        found = true;
                        break;
                    }
                    prev = cur;
                }
                if found {
                    break;
                }
            }
            if !found {
                return None;
            }
            // Illinois (regula falsi) on the bracket, lo.1 > 0 > hi.1; a step that does
            // not halve the bracket is followed by a bisection, so the bracket closes
            // on adjacent floating-point numbers within ~2 x 64 steps at worst
            rho_guess = best.map_or(rho_start, |b| b.1);
            let mut last_side = 0i8;
            let mut width = (hi.0 - lo.0).abs();
            let mut bisect = false;
            for _ in 0..300 {
                if best.is_some_and(|b| {
                    let (_, ci, co) = self.residual(polar(b.0, b.1), a, gaps, env, 1.0);
                    b.2.norm() <= self.force_tolerance(ci.q, co.q, env.fc)
                }) {
                    break;
                }
                let (a0, a1) = (lo.0.min(hi.0), lo.0.max(hi.0));
                if a1 - a0 <= 4.0 * f64::EPSILON * a1.abs().max(1e-3) {
                    break;
                }
                let mid = 0.5 * (lo.0 + hi.0);
                let mut th = if lo.2 && hi.2 && !bisect { hi.0 - hi.1 * (hi.0 - lo.0) / (hi.1 - lo.1) } else { mid };
                if !(th > a0 && th < a1) {
                    th = mid;
                }
                let v = g_at(th, &mut rho_guess, iters);
                consider(th, &v, &mut best);
                let g = v.map_or(side(th), |v| v.0);
                if g == 0.0 {
                    break;
                }
                if g > 0.0 {
                    lo = (th, g, v.is_some());
                    if last_side == 1 {
                        hi.1 *= 0.5;
                    }
                    last_side = 1;
                } else {
                    hi = (th, g, v.is_some());
                    if last_side == -1 {
                        lo.1 *= 0.5;
                    }
                    last_side = -1;
                }
                let w = (hi.0 - lo.0).abs();
                bisect = w > 0.5 * width;
                width = w;
            }
        }
        let (th, rho, r) = best?;
        let x = polar(th, rho);
        // rounding-limited (the brackets closed on adjacent floating-point numbers):
        // accept the root if its residual is below 1e-10 of the ball's loads, or what
        // moving the ball centre by a few units in the last place changes
        let (_, ci, co) = self.residual(x, a, gaps, env, 1.0);
        let ulp = 8.0 * f64::EPSILON * rho * (ci.g + co.g).norm();
        (r.norm() <= self.force_tolerance(ci.q, co.q, env.fc).max(1e-10 * (ci.q + co.q + env.fc)).max(ulp)).then_some(x)
    }

    /// Ball `k`'s azimuth, its map `T_k` (rows `ta` axial, `tr` radial), the inner
    /// groove centre `A` relative to the outer one and the contact gaps; the azimuth's
    /// sine and cosine by angle addition from the cage angle's and the pitch angle's
    /// (as [`Bearing::evaluate`] does).
    #[cfg(test)]
    fn ball_frame(
        &self,
        k: usize,
        delta: &[f64; 5],
        op: &OperatingPoint,
        defects: &[Defect],
    ) -> (f64, [f64; 5], [f64; 5], V2, (f64, f64)) {
        let phi = op.cage_angle + self.pitch_angle(k);
        let (sp, cp) = Self::add_angles(op.cage_angle.sin_cos(), self.pitch_angle(k).sin_cos());
        let (ta, tr, a) = self.frame(sp, cp, delta);
        (phi, ta, tr, a, self.gaps(phi, op.shaft_angle, defects))
    }

    /// `(sin, cos)` of `x + y` from those of `x` and `y`.
    #[inline(always)]
    fn add_angles((sx, cx): (f64, f64), (sy, cy): (f64, f64)) -> (f64, f64) {
        (sx * cy + cx * sy, cx * cy - sx * sy)
    }

    /// The map `T_k` of a ball at azimuth `phi` (`sp`, `cp` its sine and cosine),
    /// rows `ta` (axial) and `tr` (radial), and the inner groove centre `A` (m)
    /// relative to the outer one at the displacement `delta`.
    #[inline(always)]
    fn frame(&self, sp: f64, cp: f64, delta: &[f64; 5]) -> ([f64; 5], [f64; 5], V2) {
        let s = self.sign;
        let (ta, tr) = self.rows(sp, cp);
        // T_k delta with the zeros of T_k skipped
        let ua = s * delta[0] + ta[3] * delta[3] + ta[4] * delta[4];
        let ur = cp * delta[1] + sp * delta[2];
        (ta, tr, V2::new(self.a_nominal[0] + ua, self.a_nominal[1] + ur))
    }

    /// The rows `ta` (axial) and `tr` (radial) of the map `T_k` of a ball at azimuth
    /// `phi` (`sp`, `cp` its sine and cosine).
    #[inline(always)]
    fn rows(&self, sp: f64, cp: f64) -> ([f64; 5], [f64; 5]) {
        let srg = self.sign * self.r_groove_inner;
        ([self.sign, 0.0, 0.0, srg * sp, -srg * cp], [0.0, cp, sp, 0.0, 0.0])
    }

    /// The contact gaps `((f_i - 1/2) D + Delta_si, (f_o - 1/2) D + Delta_so)` (m) of a
    /// ball at azimuth `phi` (rad).
    #[inline(always)]
    fn gaps(&self, phi: f64, shaft_angle: f64, defects: &[Defect]) -> (f64, f64) {
        let (dsi, dso) = if defects.is_empty() { (0.0, 0.0) } else { self.defect_offsets(phi, shaft_angle, defects) };
        (self.gi + dsi, self.go + dso)
    }

    /// Test support: per ball of the last evaluation in `state`, the equilibrium residual
    /// `|R|` over the solver's acceptance level (zero for a free ball at rest).
    #[cfg(test)]
    pub(crate) fn residual_ratio(
        &self,
        delta: &[f64; 5],
        op: &OperatingPoint,
        defects: &[Defect],
        state: &BearingState,
    ) -> f64 {
        let env = self.env(op.shaft_speed);
        let mut worst = 0.0f64;
        for k in 0..self.z {
            let (_, _, _, a, gaps) = self.ball_frame(k, delta, op, defects);
            let x = V2::new(state.x[k][0], state.x[k][1]);
            let (r, ci, co) = self.residual(x, a, gaps, &env, 1.0);
            // the solver's acceptance: a residual below 1e-9 of the loads, or a Newton
            // step below 1e-13 D (|R| <= |G| 1e-13 D), or a few ulp of the centre
            let level =
                1e-9 * (ci.q + co.q + env.fc) + (ci.g + co.g).norm() * (1e-13 * self.d + 8.0 * f64::EPSILON * x.norm());
            let ratio = if r.norm() == 0.0 { 0.0 } else { r.norm() / level };
            worst = worst.max(ratio);
        }
        worst
    }

    /// Test support: ball `k` solved by Newton from the cold start and by the bracketed
    /// fallback alone, and whether the Newton solution carries load (a free ball at
    /// rest is in equilibrium anywhere).
    #[cfg(test)]
    pub(crate) fn ball_by_both(
        &self,
        k: usize,
        delta: &[f64; 5],
        op: &OperatingPoint,
    ) -> (Option<[f64; 2]>, Option<[f64; 2]>, bool) {
        let env = self.env(op.shaft_speed);
        let (_, _, _, a, gaps) = self.ball_frame(k, delta, op, &[]);
        let mut it = 0;
        let n = self.newton(self.cold_start(a, gaps, &env), a, gaps, &env, 1.0, &mut it).map(|sol| sol.0);
        let b = self.bracketed_only(a, gaps, &env, &mut it);
        let loaded = n.is_some_and(|x| {
            let (_, ci, co) = self.residual(x, a, gaps, &env, 1.0);
            ci.q > 0.0 || co.q > 0.0
        });
        (n.map(|x| [x.x, x.y]), b.map(|x| [x.x, x.y]), loaded)
    }

    /// Extra deflections `(Delta_si, Delta_so)` (m) of a ball at azimuth `phi` from
    /// the defects (paper eqs 6, 8, 9): the largest over the defects of each race.
    pub(crate) fn defect_offsets(&self, phi: f64, shaft_angle: f64, defects: &[Defect]) -> (f64, f64) {
        let (mut si, mut so) = (0.0f64, 0.0f64);
        let r = 0.5 * self.d;
        for df in defects {
            let (rr, start) = match df.race {
                Race::Outer => (self.r_race_outer, df.position),
                Race::Inner => (self.r_race_inner, df.position + shaft_angle),
            };
            let span = df.length / rr;
            let psi = wrap_2pi(phi - start);
            if psi >= span {
                continue;
            }
            // Angle from the edge the ball rests on: A for the first half, B after.
            let e = if psi <= 0.5 * span { psi } else { span - psi };
            let s2 = rr * rr * e.sin().powi(2);
            match df.race {
                Race::Outer => {
                    // Ball inside the race circle touching the edge: law of cosines
                    // r^2 = R^2 + OO^2 - 2 R OO cos(e) -> OO = R cos e - sqrt(r^2 - R^2 sin^2 e).
                    let extra = if s2 < r * r { rr * e.cos() - (r * r - s2).sqrt() - (rr - r) } else { f64::INFINITY };
                    so = so.max(extra.clamp(0.0, df.depth));
                }
                Race::Inner => {
                    // Ball outside: OO = R cos e + sqrt(r^2 - R^2 sin^2 e), normally R + r.
                    let extra =
                        if s2 < r * r { (rr + r) - (rr * e.cos() + (r * r - s2).sqrt()) } else { f64::INFINITY };
                    si = si.max(extra.clamp(0.0, df.depth));
                }
            }
        }
        (si, so)
    }

    /// Checks a defect list (length, depth, position finite and admissible).
    pub fn validate_defects(&self, defects: &[Defect]) -> Result<(), BearingError> {
        for (index, df) in defects.iter().enumerate() {
            let bad = |field, value, requirement| Err(BearingError::InvalidDefect { index, field, value, requirement });
            if !df.position.is_finite() {
                return bad("position", df.position, "finite (rad)");
            }
            let circ = 2.0 * PI * self.race_radius(df.race);
            if !(df.length.is_finite() && df.length > 0.0 && df.length < circ) {
                return bad("length", df.length, "finite, > 0 and shorter than the raceway circumference (m)");
            }
            if !(df.depth.is_finite() && df.depth >= 0.0) {
                return bad("depth", df.depth, "finite and >= 0 (m)");
            }
        }
        Ok(())
    }

    /// Largest admissible translation `|ux|`, `|uy|`, `|uz|` (m) of the inner ring:
    /// `A0 = (f_i + f_o - 1) D`, the distance between the groove curvature centres at
    /// zero load (0.3 mm, 4 % of the ball, for a 7.5 mm ball and f = 0.52). Pushed by
    /// `A0` the groove centres approach by the order of `A0` itself, tens of times the
    /// deflection at the ISO 76 static limit, with contact pressures far beyond any
    /// bearing steel, and the contact angles turn by tens of degrees towards the
    /// shoulders; pulled by more than `2 A0 sin(alpha_0)` the rings have separated.
    /// Beyond `A0` the quasi-static contact geometry has no meaning.
    pub fn max_displacement(&self) -> f64 {
        self.a0
    }

    /// Largest admissible tilt `|rot_y|`, `|rot_z|` (rad): the tilt that moves the
    /// groove centres axially by [`Bearing::max_displacement`] at the groove radius,
    /// `A0 / R` (9 mrad, half a degree, for a B7010C). It keeps the model's
    /// small-angle tilt kinematics exact to `theta^2 / 6` < 1.5e-5 relative; catalogue
    /// misalignment limits of angular-contact bearings are ten times smaller (2 arc
    /// minutes).
    pub fn max_tilt(&self) -> f64 {
        self.a0 / self.r_groove_inner
    }

    /// Limiting speed (rad/s): `n d_m` = [`LIMITING_SPEED_FACTOR`] (rpm mm).
    pub fn limiting_speed(&self) -> f64 {
        LIMITING_SPEED_FACTOR / (self.dm * 1e3) * PI / 30.0
    }

    /// Largest admissible `|shaft_speed|` (rad/s): [`MAX_SPEED_MULTIPLE`] times the
    /// limiting speed.
    pub fn max_speed(&self) -> f64 {
        MAX_SPEED_MULTIPLE * self.limiting_speed()
    }

    /// Checks that a displacement `(ux, uy, uz, rot_y, rot_z)` is within
    /// [`Bearing::max_displacement`] and [`Bearing::max_tilt`]; the error names the
    /// component, its value and the admissible range.
    pub fn check_displacement(&self, delta: &[f64; 5]) -> Result<(), BearingError> {
        const NAMES: [&str; 5] =
            ["delta[0] (ux)", "delta[1] (uy)", "delta[2] (uz)", "delta[3] (rot_y)", "delta[4] (rot_z)"];
        for (i, &v) in delta.iter().enumerate() {
            let (limit, unit, reason) = if i < 3 {
                (
                    self.max_displacement(),
                    "m",
                    "a translation beyond A0 = (f_i + f_o - 1) D, the distance of the groove curvature centres, leaves the bearing's contact geometry (gross overload, or rings separated)",
                )
            } else {
                (
                    self.max_tilt(),
                    "rad",
                    "a tilt beyond A0 / R moves the groove centres by more than A0 (the small-angle tilt kinematics and the contact geometry no longer hold)",
                )
            };
            if !v.is_finite() || v.abs() > limit {
                return Err(BearingError::OutOfRange {
                    bearing: self.name.clone(),
                    field: NAMES[i],
                    value: v,
                    min: -limit,
                    max: limit,
                    unit,
                    reason,
                });
            }
        }
        Ok(())
    }

    /// Checks a shaft speed (rad/s): finite and `|shaft_speed|` <= [`Bearing::max_speed`].
    pub fn check_speed(&self, shaft_speed: f64) -> Result<(), BearingError> {
        let max = self.max_speed();
        if !shaft_speed.is_finite() || shaft_speed.abs() > max {
            return Err(BearingError::OutOfRange {
                bearing: self.name.clone(),
                field: "shaft_speed",
                value: shaft_speed,
                min: -max,
                max,
                unit: "rad/s",
                reason: "beyond twice the limiting speed (n d_m = 4e6 mm/min) no ball bearing runs",
            });
        }
        Ok(())
    }

    /// The largest Hertz contact pressure of an evaluation's output (zero if no ball
    /// is loaded).
    pub fn max_contact_pressure(&self, out: &BearingOutput) -> ContactPressure {
        let mut best = ContactPressure { pressure: 0.0, ball: 0, race: Race::Inner };
        for (k, b) in out.balls.iter().enumerate() {
            for (race, hz, q) in
                [(Race::Inner, &self.hertz_inner, b.q_inner), (Race::Outer, &self.hertz_outer, b.q_outer)]
            {
                let p = hz.max_pressure(q);
                if p > best.pressure {
                    best = ContactPressure { pressure: p, ball: k, race };
                }
            }
        }
        best
    }

    /// Checks the contact stress of an evaluation: an error above
    /// [`DESTRUCTIVE_PRESSURE`], `Ok(Some(_))` (a warning for the caller to report)
    /// above [`STATIC_PRESSURE_LIMIT`], `Ok(None)` below.
    pub fn check_contact_pressure(&self, out: &BearingOutput) -> Result<Option<ContactPressure>, BearingError> {
        let p = self.max_contact_pressure(out);
        if p.pressure.is_nan() || p.pressure > DESTRUCTIVE_PRESSURE {
            return Err(BearingError::ContactPressure {
                bearing: self.name.clone(),
                ball: p.ball,
                race: if p.race == Race::Inner { "inner" } else { "outer" },
                pressure: p.pressure,
                limit: DESTRUCTIVE_PRESSURE,
            });
        }
        Ok((p.pressure > STATIC_PRESSURE_LIMIT).then_some(p))
    }

    /// Evaluates the bearing: per-ball equilibrium (Jones), ring forces and the
    /// analytic 5x5 tangent stiffness. Allocation-free.
    ///
    /// `delta = (ux, uy, uz, rot_y, rot_z)` (m, rad): the inner ring relative to the
    /// outer ring. Ball `k` sits at `phi_k = cage_angle + 2 pi k / Z`; its inner-groove
    /// centre moves axially (along `axial_sign * x`) by
    /// `axial_sign [ux + R (rot_y sin phi - rot_z cos phi)]` and radially by
    /// `uy cos phi + uz sin phi` (`R` = [`Bearing::inner_groove_radius`]). With the
    /// per-ball map `T_k` (2x5) and the inner contact's force on the ball `f_k`
    /// (axial, radial), `force = sum T_k^T f_k` (virtual work) and
    /// `stiffness = sum T_k^T (df_k/dA) T_k`, `df/dA = G_i (G_i + G_o)^-1 G_o` by the
    /// implicit function theorem on the ball equilibrium.
    ///
    /// Refused: non-finite inputs, displacements beyond [`Bearing::check_displacement`]'s
    /// range, speeds beyond [`Bearing::max_speed`] (errors name the field and value).
    pub fn evaluate(
        &self,
        delta: &[f64; 5],
        op: &OperatingPoint,
        defects: &[Defect],
        state: &mut BearingState,
        out: &mut BearingOutput,
    ) -> Result<(), BearingError> {
        for (field, v) in [("cage_angle", op.cage_angle), ("shaft_angle", op.shaft_angle)] {
            if !v.is_finite() {
                return Err(BearingError::NonFiniteInput { field, value: v });
            }
        }
        self.check_displacement(delta)?;
        self.check_speed(op.shaft_speed)?;
        if state.x.len() != self.z {
            return Err(BearingError::SizeMismatch { what: "state", expected: self.z, found: state.x.len() });
        }
        if out.balls.len() != self.z {
            return Err(BearingError::SizeMismatch { what: "output", expected: self.z, found: out.balls.len() });
        }
        self.validate_defects(defects)?;
        let key = [op.shaft_speed, self.mass, self.dm, self.hertz_outer.stiffness].map(f64::to_bits);
        let env = match state.env {
            Some((k, env)) if k == key => env,
            _ => {
                let env = self.env(op.shaft_speed);
                state.env = Some((key, env));
                env
            }
        };
        let cage = op.cage_angle.sin_cos();
        let mut force = [0.0; 5];
        let mut kmat = [[0.0; 5]; 5];
        let mut iters = 0usize;
        // The balls are solved in groups of `LANES`. A group of warm-started balls first
        // takes the vectorised common path ([`Bearing::warm_chunk`]); the balls it
        // leaves (and every ball of a cold group) take the first two Newton iterations
        // in lockstep, so that their long-latency square roots and divisions overlap,
        // and a ball not converged after them goes through the full solve
        // ([`Bearing::solve_ball`]). The arithmetic is that of `newton` on every path,
        // so the result is the same as solving ball by ball.
        const LANES: usize = lanes::W;
        // the scalar lanes, made when a group first needs them
        let mut scalar: Option<[Lane; LANES]> = None;
        let mut gaps = [(self.gi, self.go); LANES];
        let mut fast = lanes::Outcome::ZERO;
        for k0 in (0..self.z).step_by(LANES) {
            let m = LANES.min(self.z - k0);
            fast.iters = [0; LANES];
            if lanes::enabled() && state.valid[k0..k0 + m].iter().all(|&v| v) {
                if !defects.is_empty() {
                    for (j, g) in gaps[..m].iter_mut().enumerate() {
                        *g = self.gaps(op.cage_angle + self.pitch_angle(k0 + j), op.shaft_angle, defects);
                    }
                }
                self.warm_chunk(k0, m, delta, (op.cage_angle, cage), &gaps, &env, state, &mut fast);
                iters += fast.iters.iter().sum::<usize>();
            }
            let on_fast = |j: usize| fast.iters[j] > 0;
            if (0..m).all(on_fast) {
                for j in 0..m {
                    self.store_fast(k0 + j, j, &fast, state, out, &mut force, &mut kmat);
                }
                continue;
            }
            let lanes = scalar.get_or_insert_with(|| std::array::from_fn(|_| Lane::empty()));
            for (j, l) in lanes[..m].iter_mut().enumerate() {
                let k = k0 + j;
                if on_fast(j) {
                    l.phase = Phase::Done;
                    continue;
                }
                l.phi = op.cage_angle + self.pitch_angle(k);
                let (sp, cp) = Self::add_angles(cage, state.pitch[k]);
                (l.ta, l.tr, l.a) = self.frame(sp, cp, delta);
                l.gaps = self.gaps(l.phi, op.shaft_angle, defects);
                // starts: the last solution moved by dX/dA (A - A_last), and the last one
                l.starts = if state.valid[k] {
                    let (x, al, sn) = (state.x[k], state.a[k], state.sens[k]);
                    let (da0, da1) = (l.a.x - al[0], l.a.y - al[1]);
                    let pred = V2::new(x[0] + sn[0] * da0 + sn[1] * da1, x[1] + sn[2] * da0 + sn[3] * da1);
                    [Some(pred), Some(V2::new(x[0], x[1]))]
                } else {
                    [None, None]
                };
                l.x = l.starts[0].unwrap_or_else(|| self.cold_start(l.a, l.gaps, &env));
                l.phase = Phase::Start;
                l.inv = None;
            }
            // two lockstep Newton iterations: evaluate, then step
            for _ in 0..2 {
                for l in lanes[..m].iter_mut().filter(|l| l.phase == Phase::Start || l.phase == Phase::Trial) {
                    let (r, ci, co) = self.residual(l.x, l.a, l.gaps, &env, 1.0);
                    if l.phase == Phase::Trial && !Self::decreased(&r, l.rn2) {
                        l.phase = Phase::Slow;
                        continue;
                    }
                    (l.r, l.ci, l.co) = (r, ci, co);
                    l.phase = Phase::Start;
                }
                for l in lanes[..m].iter_mut().filter(|l| l.phase == Phase::Start) {
                    l.rn2 = l.r.norm_squared();
                    l.phase = match self.newton_step(l.x, l.r, &l.ci, &l.co, l.a, l.gaps, &env, 1.0, &mut iters) {
                        Step::Done((x, ci, co), inv) => {
                            (l.x, l.ci, l.co, l.inv) = (x, ci, co, inv);
                            Phase::Done
                        }
                        Step::Try(xt) => {
                            l.x = xt;
                            Phase::Trial
                        }
                        Step::Moved(_) | Step::Fail => Phase::Slow,
                    };
                }
            }
            for (j, l) in lanes[..m].iter_mut().enumerate() {
                let k = k0 + j;
                if fast.iters[j] > 0 {
                    self.store_fast(k, j, &fast, state, out, &mut force, &mut kmat);
                    continue;
                }
                if l.phase != Phase::Done {
                    // a ball that needs more iterations goes on from its trial point,
                    // one that did not converge that way through the full solve
                    let more = if l.phase == Phase::Trial {
                        self.newton(l.x, l.a, l.gaps, &env, 1.0, &mut iters)
                    } else {
                        None
                    };
                    let Some((x, ci, co)) = more.or_else(|| self.solve_ball(l.starts, l.a, l.gaps, &env, &mut iters))
                    else {
                        state.valid[k] = false;
                        let x0 = l.starts[1].unwrap_or_else(|| self.cold_start(l.a, l.gaps, &env));
                        let (r, _, _) = self.residual(x0, l.a, l.gaps, &env, 1.0);
                        return Err(BearingError::NotConverged { ball: k, iterations: iters, residual: r.norm() });
                    };
                    (l.x, l.ci, l.co, l.inv) = (x, ci, co, None);
                }
                let (x, a, ci, co, ta, tr, phi) = (l.x, l.a, &l.ci, &l.co, &l.ta, &l.tr, l.phi);
                self.finish_ball(k, x, a, ci, co, l.inv, ta, tr, phi, state, out, &mut force, &mut kmat);
            }
        }
        state.iterations = iters;
        out.force = force;
        out.stiffness = kmat;
        Ok(())
    }

    /// Stores ball `k`'s solution (centre `x` for the groove centre `a`, contacts `ci`,
    /// `co`; `inv` their `(G_i + G_o)^-1` if the solve left it) as the next warm start
    /// and its output, and adds its share to the ring force and the tangent.
    #[inline(always)]
    fn finish_ball(
        &self,
        k: usize,
        x: V2,
        a: V2,
        ci: &ContactEval,
        co: &ContactEval,
        inv: Option<M2>,
        ta: &[f64; 5],
        tr: &[f64; 5],
        phi: f64,
        state: &mut BearingState,
        out: &mut BearingOutput,
        force: &mut [f64; 5],
        kmat: &mut [[f64; 5]; 5],
    ) {
        // the inverse the last Newton step computed for these Jacobians, if it did
        let inv = inv.or_else(|| inverse2(&(ci.g + co.g)));
        let dfda = match inv {
            Some(inv) if ci.q > 0.0 && co.q > 0.0 => ci.g * inv * co.g,
            _ => M2::zeros(),
        };
        let sens = inv.map_or(M2::zeros(), |inv| inv * ci.g);
        let sens = [sens[(0, 0)], sens[(0, 1)], sens[(1, 0)], sens[(1, 1)]];
        self.store_ball(k, x, a, ci, co, dfda, sens, ta, tr, wrap_2pi(phi), state, out, force, kmat);
    }

    /// [`Bearing::store_ball`] of ball `k`, lane `j` of a group's fast path.
    #[inline(always)]
    fn store_fast(
        &self,
        k: usize,
        j: usize,
        f: &lanes::Outcome,
        state: &mut BearingState,
        out: &mut BearingOutput,
        force: &mut [f64; 5],
        kmat: &mut [[f64; 5]; 5],
    ) {
        let (ci, co) = f.contacts(j);
        let (ta, tr) = self.rows(f.sp[j], f.cp[j]);
        let dfda = M2::new(f.dfda[0][j], f.dfda[1][j], f.dfda[2][j], f.dfda[3][j]);
        let sens = [f.sens[0][j], f.sens[1][j], f.sens[2][j], f.sens[3][j]];
        let (x, a) = (V2::new(f.x.0[j], f.x.1[j]), V2::new(f.a.0[j], f.a.1[j]));
        self.store_ball(k, x, a, &ci, &co, dfda, sens, &ta, &tr, f.azimuth[j], state, out, force, kmat);
    }

    /// Stores ball `k`'s solution and its `dF/dA` and `dX/dA` (row-major) as the next
    /// warm start and its output (`azimuth` wrapped to `[0, 2 pi)`), and adds its share
    /// to the ring force and the tangent (the second half of [`Bearing::finish_ball`]).
    #[inline(always)]
    fn store_ball(
        &self,
        k: usize,
        x: V2,
        a: V2,
        ci: &ContactEval,
        co: &ContactEval,
        dfda: M2,
        sens: [f64; 4],
        ta: &[f64; 5],
        tr: &[f64; 5],
        azimuth: f64,
        state: &mut BearingState,
        out: &mut BearingOutput,
        force: &mut [f64; 5],
        kmat: &mut [[f64; 5]; 5],
    ) {
        let f = ci.h;
        state.x[k] = [x.x, x.y];
        state.a[k] = [a.x, a.y];
        state.sens[k] = sens;
        state.valid[k] = true;
        // force += T^T f and K += T^T D T, T = [ta; tr]: ta is zero at 1, 2 and tr
        // at 0, 3, 4, so every product is one term
        const AX: [usize; 3] = [0, 3, 4];
        const RA: [usize; 2] = [1, 2];
        for i in AX {
            force[i] += ta[i] * f.x;
        }
        for i in RA {
            force[i] += tr[i] * f.y;
        }
        if dfda != M2::zeros() {
            for (rows, t, col) in [(&AX[..], ta, 0), (&RA[..], tr, 1)] {
                for &i in rows {
                    let ra = t[i] * dfda[(col, 0)];
                    let rr = t[i] * dfda[(col, 1)];
                    for j in AX {
                        kmat[i][j] += ra * ta[j];
                    }
                    for j in RA {
                        kmat[i][j] += rr * tr[j];
                    }
                }
            }
        }
        // the normals, not their angles (see `BallOutput::normal_inner`); a contact
        // without a defined normal reports the nominal angle
        let normal_outer = if co.q > 0.0 || co.dist > 0.0 { [co.n.x, co.n.y] } else { self.a_nominal };
        let normal_inner = if ci.dist > 0.0 { [ci.n.x, ci.n.y] } else { self.a_nominal };
        out.balls[k] = BallOutput { azimuth, q_inner: ci.q, q_outer: co.q, normal_inner, normal_outer };
    }

    /// Evaluates many independent cases (e.g. a stiffness-vs-speed or -preload
    /// sweep), in order. The cases are taken in blocks of [`BATCH_BLOCK`]
    /// consecutive ones; each block is evaluated from a fresh state, every case
    /// warm-started from the previous one of its block (neighbouring cases of a sweep
    /// are close). With the `parallel` feature the blocks run on rayon's thread pool;
    /// the blocking does not depend on it or on the number of threads, so the results
    /// are the same, bit for bit, with and without it. Parallelism pays over
    /// operating points, not over the balls of one evaluation (a few microseconds).
    /// The first error (in case order) is returned.
    pub fn evaluate_batch(
        &self,
        cases: &[([f64; 5], OperatingPoint)],
        defects: &[Defect],
    ) -> Result<Vec<BearingOutput>, BearingError> {
        let block = |chunk: &[([f64; 5], OperatingPoint)]| -> Result<Vec<BearingOutput>, BearingError> {
            let mut state = self.new_state();
            chunk
                .iter()
                .map(|(delta, op)| {
                    let mut out = BearingOutput::new(self);
                    self.evaluate(delta, op, defects, &mut state, &mut out).map(|_| out)
                })
                .collect()
        };
        #[cfg(feature = "parallel")]
        let blocks: Vec<_> = {
            use rayon::prelude::*;
            cases.par_chunks(BATCH_BLOCK).map(block).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let blocks: Vec<_> = cases.chunks(BATCH_BLOCK).map(block).collect();
        let mut all = Vec::with_capacity(cases.len());
        for b in blocks {
            all.extend(b?);
        }
        Ok(all)
    }
}
