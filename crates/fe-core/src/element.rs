//! Element matrices: Timoshenko shaft element (Nelson 1980), rigid disk, mass sleeve and
//! linear 5-DOF coupling.
//!
//! # Local conventions
//!
//! Element DOF order (10): node i `ux, uy, uz, rot_y, rot_z`, then node j likewise.
//! Bending in the x-y plane pairs `uy` with `rot_z = duy/dx`; bending in the x-z plane pairs
//! `uz` with `rot_y = -duz/dx`. Every planar 4x4 matrix below is written for `(v_i, theta_i,
//! v_j, theta_j)` with `theta = dv/dx`; the x-z plane is obtained by the sign change
//! `theta = -rot_y`, so that both planes share one set of formulas.

use crate::FeError;

/// Number of DOFs per node: `ux, uy, uz, rot_y, rot_z`.
pub const NDOF_NODE: usize = 5;

/// A nodal degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[repr(usize)]
pub enum Dof {
    /// Axial displacement (m).
    Ux = 0,
    /// Radial displacement along y (m).
    Uy = 1,
    /// Radial displacement along z (m).
    Uz = 2,
    /// Rotation about y (rad), `rot_y = -duz/dx`.
    RotY = 3,
    /// Rotation about z (rad), `rot_z = duy/dx`.
    RotZ = 4,
}

impl Dof {
    /// All DOFs in nodal order.
    pub const ALL: [Dof; NDOF_NODE] = [Dof::Ux, Dof::Uy, Dof::Uz, Dof::RotY, Dof::RotZ];

    /// Index of the DOF within a node (0..5).
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Short name: `"x"`, `"y"`, `"z"`, `"ry"`, `"rz"`.
    pub const fn name(self) -> &'static str {
        match self {
            Dof::Ux => "x",
            Dof::Uy => "y",
            Dof::Uz => "z",
            Dof::RotY => "ry",
            Dof::RotZ => "rz",
        }
    }
}

impl std::fmt::Display for Dof {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Dof {
    type Err = FeError;
    /// Parses `"x"`, `"y"`, `"z"`, `"ry"`, `"rz"` (also `"ux"`, `"uy"`, `"uz"`), case-insensitive.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "x" | "ux" => Ok(Dof::Ux),
            "y" | "uy" => Ok(Dof::Uy),
            "z" | "uz" => Ok(Dof::Uz),
            "ry" | "rot_y" => Ok(Dof::RotY),
            "rz" | "rot_z" => Ok(Dof::RotZ),
            _ => Err(FeError::UnknownDof(s.to_string())),
        }
    }
}

/// Isotropic linear elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Material {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio nu (-).
    pub poisson_ratio: f64,
    /// Density rho (kg/m^3).
    pub density: f64,
}

impl Material {
    /// Shear modulus G = E / (2 (1 + nu)) (Pa).
    #[inline]
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Checks E > 0, -1 < nu < 0.5, rho >= 0, all finite.
    pub fn validate(&self) -> Result<(), FeError> {
        positive("material.youngs_modulus", self.youngs_modulus)?;
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(FeError::invalid("material.poisson_ratio", nu, "must lie in (-1, 0.5)"));
        }
        non_negative("material.density", self.density)
    }
}

/// Shear coefficient kappa of the section (Timoshenko shear correction).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ShearCoefficient {
    /// Hutchinson (2001), hollow circle (see [`hutchinson_hollow_circle`]).
    #[default]
    Hutchinson,
    /// Cowper (1966), hollow circle (see [`cowper_hollow_circle`]).
    Cowper,
    /// A given value (-), 0 < kappa <= 1.
    Value(f64),
    /// No shear deformation (Euler-Bernoulli bending, phi = 0; rotary inertia is kept).
    None,
}

/// Cowper's shear coefficient of a hollow circular section,
/// G. R. Cowper, "The shear coefficient in Timoshenko's beam theory",
/// J. Appl. Mech. 33 (1966) 335-340, Table 1 (hollow circle), with `m = ID/OD`:
///
/// `kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu) (1 + m^2)^2 + (20 + 12 nu) m^2)`.
pub fn cowper_hollow_circle(nu: f64, m: f64) -> f64 {
    let s = (1.0 + m * m).powi(2);
    6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m * m)
}

/// Hutchinson's shear coefficient of a hollow circular section,
/// J. R. Hutchinson, "Shear coefficients for Timoshenko beam theory",
/// J. Appl. Mech. 68 (2001) 87-92, eq. (44), with `m = ID/OD` (outer radius a, inner b = m a):
///
/// `kappa = 6 (1 + m^2)^2 (1 + nu)^2 / (7 + 34 m^2 + 7 m^4 + nu (12 + 48 m^2 + 12 m^4)
///          + nu^2 (4 + 16 m^2 + 4 m^4))`.
///
/// For the solid circle (m = 0) this is `6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2)`.
pub fn hutchinson_hollow_circle(nu: f64, m: f64) -> f64 {
    let m2 = m * m;
    let m4 = m2 * m2;
    let num = 6.0 * (1.0 + m2).powi(2) * (1.0 + nu).powi(2);
    let den = 7.0 + 34.0 * m2 + 7.0 * m4 + nu * (12.0 + 48.0 * m2 + 12.0 * m4) + nu * nu * (4.0 + 16.0 * m2 + 4.0 * m4);
    num / den
}

/// A 10x10 element matrix, DOFs: node i (5), node j (5).
pub type Mat10 = [[f64; 10]; 10];
/// A 5x5 nodal matrix.
pub type Mat5 = [[f64; 5]; 5];
type Mat4 = [[f64; 4]; 4];

/// Element indices of the x-y plane `(uy_i, rz_i, uy_j, rz_j)`.
const XY: [usize; 4] = [1, 4, 6, 9];
/// Element indices of the x-z plane `(uz_i, ry_i, uz_j, ry_j)`.
const XZ: [usize; 4] = [2, 3, 7, 8];
/// Sign mapping `(uz, ry)` onto the planar `(v, theta = dv/dx)`: `theta = -ry`.
const SXZ: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

fn sym4(u: [[f64; 4]; 4]) -> Mat4 {
    // fills the lower triangle from the upper one
    let mut m = u;
    for r in 0..4 {
        for c in 0..r {
            m[r][c] = u[c][r];
        }
    }
    m
}

/// Adds a planar 4x4 matrix into both bending planes of a 10x10 matrix.
fn add_both_planes(out: &mut Mat10, p: &Mat4) {
    for a in 0..4 {
        for b in 0..4 {
            out[XY[a]][XY[b]] += p[a][b];
            out[XZ[a]][XZ[b]] += SXZ[a] * SXZ[b] * p[a][b];
        }
    }
}

/// Adds a 2x2 axial matrix on `(ux_i, ux_j)`.
fn add_axial(out: &mut Mat10, diag: f64, off: f64) {
    out[0][0] += diag;
    out[5][5] += diag;
    out[0][5] += off;
    out[5][0] += off;
}

/// Planar consistent translational mass of the Timoshenko element (Friswell et al. 2010,
/// eq. 5.50; Nelson 1980), for `(v_i, theta_i, v_j, theta_j)`.
fn planar_translational_mass(rho_a: f64, l: f64, phi: f64) -> Mat4 {
    let f = rho_a * l / (840.0 * (1.0 + phi).powi(2));
    let p2 = phi * phi;
    let m11 = 312.0 + 588.0 * phi + 280.0 * p2;
    let m12 = (44.0 + 77.0 * phi + 35.0 * p2) * l;
    let m13 = 108.0 + 252.0 * phi + 140.0 * p2;
    let m14 = -(26.0 + 63.0 * phi + 35.0 * p2) * l;
    let m22 = (8.0 + 14.0 * phi + 7.0 * p2) * l * l;
    let m24 = -(6.0 + 14.0 * phi + 7.0 * p2) * l * l;
    let u = [[m11, m12, m13, m14], [0.0, m22, -m14, m24], [0.0, 0.0, m11, -m12], [0.0, 0.0, 0.0, m22]];
    scale4(sym4(u), f)
}

/// Planar consistent rotary-inertia mass (Friswell et al. 2010, eq. 5.51; Nelson 1980),
/// `rho_i` = rho I (kg m per m of length).
fn planar_rotary_mass(rho_i: f64, l: f64, phi: f64) -> Mat4 {
    let f = rho_i / (30.0 * l * (1.0 + phi).powi(2));
    let a = (3.0 - 15.0 * phi) * l;
    let d = (4.0 + 5.0 * phi + 10.0 * phi * phi) * l * l;
    let e = (-1.0 - 5.0 * phi + 5.0 * phi * phi) * l * l;
    let u = [[36.0, a, -36.0, a], [0.0, d, -a, e], [0.0, 0.0, 36.0, -a], [0.0, 0.0, 0.0, d]];
    scale4(sym4(u), f)
}

/// Planar Timoshenko bending stiffness (Przemieniecki 1968; Friswell et al. 2010, eq. 5.49).
fn planar_bending_stiffness(ei: f64, l: f64, phi: f64) -> Mat4 {
    let f = ei / ((1.0 + phi) * l.powi(3));
    let u = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [0.0, (4.0 + phi) * l * l, -6.0 * l, (2.0 - phi) * l * l],
        [0.0, 0.0, 12.0, -6.0 * l],
        [0.0, 0.0, 0.0, (4.0 + phi) * l * l],
    ];
    scale4(sym4(u), f)
}

/// Planar geometric (axial-force) stiffness of the cubic Hermite element,
/// `P/(30 L) [36, 3L, -36, 3L; 4L^2, -3L, -L^2; 36, -3L; 4L^2]` (Przemieniecki 1968).
fn planar_geometric_stiffness(p: f64, l: f64) -> Mat4 {
    let f = p / (30.0 * l);
    let u = [
        [36.0, 3.0 * l, -36.0, 3.0 * l],
        [0.0, 4.0 * l * l, -3.0 * l, -l * l],
        [0.0, 0.0, 36.0, -3.0 * l],
        [0.0, 0.0, 0.0, 4.0 * l * l],
    ];
    scale4(sym4(u), f)
}

fn scale4(mut m: Mat4, f: f64) -> Mat4 {
    for row in &mut m {
        for v in row {
            *v *= f;
        }
    }
    m
}

/// Gyroscopic matrix (per rad/s) of a rotating section whose planar rotary mass is `r`:
/// with `Ip' = 2 rho I` per unit length and rotation fields `rot_y`, `rot_z`, the kinetic
/// energy gives the generalised forces `Ip' Omega rot_z'` on `rot_y` and `-Ip' Omega rot_y'` on
/// `rot_z`, hence `G = 2 (P_xy^T R P_xz - P_xz^T R P_xy)` with `rot_z = theta_xy`,
/// `rot_y = -theta_xz`.
fn gyroscopic_from_rotary(r: &Mat4) -> Mat10 {
    let mut g = [[0.0; 10]; 10];
    for k in 0..4 {
        for l in 0..4 {
            // entry (xy_k, xz_l) of 2 P_xy^T R P_xz, where P_xz carries the sign theta = -rot_y
            let v = 2.0 * r[k][l] * SXZ[l];
            g[XY[k]][XZ[l]] += v;
            g[XZ[l]][XY[k]] -= v;
        }
    }
    g
}

/// Mass matrices of a (possibly hollow) circular section with Timoshenko parameter `phi`.
fn section_mass(length: f64, area: f64, inertia: f64, density: f64, phi: f64) -> Mat10 {
    let mut m = [[0.0; 10]; 10];
    let t = planar_translational_mass(density * area, length, phi);
    let r = planar_rotary_mass(density * inertia, length, phi);
    add_both_planes(&mut m, &t);
    add_both_planes(&mut m, &r);
    let ma = density * area * length;
    add_axial(&mut m, ma / 3.0, ma / 6.0);
    m
}

fn circle_area(od: f64, id: f64) -> f64 {
    std::f64::consts::PI / 4.0 * (od * od - id * id)
}

fn circle_inertia(od: f64, id: f64) -> f64 {
    std::f64::consts::PI / 64.0 * (od.powi(4) - id.powi(4))
}

/// A Timoshenko beam element of hollow circular section (Nelson 1980, with axial rod DOFs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BeamElement {
    /// Length L (m).
    pub length: f64,
    /// Outer diameter (m).
    pub outer_diameter: f64,
    /// Inner diameter (m), 0 for a solid section.
    pub inner_diameter: f64,
    /// Material.
    pub material: Material,
    /// Shear coefficient model.
    pub shear: ShearCoefficient,
}

impl BeamElement {
    /// Checks lengths, diameters and material; the error names the field and its value.
    pub fn validate(&self) -> Result<(), FeError> {
        positive("beam.length", self.length)?;
        positive("beam.outer_diameter", self.outer_diameter)?;
        non_negative("beam.inner_diameter", self.inner_diameter)?;
        if self.inner_diameter >= self.outer_diameter {
            return Err(FeError::invalid(
                "beam.inner_diameter",
                self.inner_diameter,
                "must be smaller than beam.outer_diameter",
            ));
        }
        self.material.validate()?;
        if let ShearCoefficient::Value(k) = self.shear
            && !(k.is_finite() && k > 0.0 && k <= 1.0)
        {
            return Err(FeError::invalid("beam.shear", k, "shear coefficient must lie in (0, 1]"));
        }
        Ok(())
    }

    /// Cross-section area A (m^2).
    pub fn area(&self) -> f64 {
        circle_area(self.outer_diameter, self.inner_diameter)
    }

    /// Second moment of area I about a diameter (m^4).
    pub fn inertia(&self) -> f64 {
        circle_inertia(self.outer_diameter, self.inner_diameter)
    }

    /// Shear coefficient kappa (-); 0 for [`ShearCoefficient::None`].
    pub fn shear_coefficient(&self) -> f64 {
        let m = self.inner_diameter / self.outer_diameter;
        let nu = self.material.poisson_ratio;
        match self.shear {
            ShearCoefficient::Hutchinson => hutchinson_hollow_circle(nu, m),
            ShearCoefficient::Cowper => cowper_hollow_circle(nu, m),
            ShearCoefficient::Value(k) => k,
            ShearCoefficient::None => 0.0,
        }
    }

    /// Shear parameter `phi = 12 E I / (kappa G A L^2)` (-); 0 for Euler-Bernoulli.
    pub fn shear_parameter(&self) -> f64 {
        let k = self.shear_coefficient();
        if k == 0.0 {
            return 0.0;
        }
        12.0 * self.material.youngs_modulus * self.inertia()
            / (k * self.material.shear_modulus() * self.area() * self.length * self.length)
    }

    /// Consistent mass (kg, kg m, kg m^2): Timoshenko translational + rotary inertia in both
    /// planes (Nelson 1980; Friswell et al. 2010 eqs 5.50-5.51) plus the axial rod mass
    /// `rho A L / 6 [2 1; 1 2]` on `ux`.
    pub fn mass(&self) -> Mat10 {
        section_mass(self.length, self.area(), self.inertia(), self.material.density, self.shear_parameter())
    }

    /// Stiffness (N/m, N, N m): Timoshenko bending in both planes plus axial `EA/L`.
    pub fn stiffness(&self) -> Mat10 {
        let mut k = [[0.0; 10]; 10];
        let e = self.material.youngs_modulus;
        let kb = planar_bending_stiffness(e * self.inertia(), self.length, self.shear_parameter());
        add_both_planes(&mut k, &kb);
        let ka = e * self.area() / self.length;
        add_axial(&mut k, ka, -ka);
        k
    }

    /// Gyroscopic matrix G per unit spin speed (kg m^2 per rad/s units: N m s / rad per rad/s);
    /// the term is `+Omega G x'` on the left-hand side. Skew-symmetric. Built from the rotary
    /// mass with the polar inertia `2 rho I` per unit length (Nelson 1980).
    pub fn gyroscopic(&self) -> Mat10 {
        let r = planar_rotary_mass(self.material.density * self.inertia(), self.length, self.shear_parameter());
        gyroscopic_from_rotary(&r)
    }

    /// Geometric stiffness of a constant axial force `axial_force` (N, tension > 0), the
    /// standard cubic-Hermite form `P/(30L) [36 3L -36 3L; ...]` in both planes (the shear
    /// correction of K_P is neglected: it is of order phi relative to a term that is itself
    /// small). Stiffening in tension.
    pub fn geometric_stiffness(&self, axial_force: f64) -> Mat10 {
        let mut k = [[0.0; 10]; 10];
        add_both_planes(&mut k, &planar_geometric_stiffness(axial_force, self.length));
        k
    }

    /// Centrifugal (spin-softening) matrix `M_C` of the paper's eq. (5): the consistent
    /// translational mass of the lateral displacement fields `uy(x)`, `uz(x)` (no rotary, no
    /// axial part). The term is `-Omega^2 M_C x` in the stiffness: it is the centrifugal force
    /// `rho A Omega^2 r` that appears when the equations are written in a frame turning with
    /// the shaft; in the fixed frame of an axisymmetric rotor it is absent, which is why
    /// [`crate::SystemMatrices::at_speed`] applies it only on request.
    pub fn centrifugal(&self) -> Mat10 {
        let mut m = [[0.0; 10]; 10];
        let t = planar_translational_mass(self.material.density * self.area(), self.length, self.shear_parameter());
        add_both_planes(&mut m, &t);
        m
    }
}

/// Gauss-Legendre points on `[0, 1]` and their weights (5 points: exact for polynomials up
/// to degree 9). The tapered element's integrands are polynomials of degree at most 8 in
/// the element coordinate (cubic displacements times the quartic `I(x)` or quadratic
/// `A(x)` of a linearly tapered tube), except the shear term, whose coefficient
/// `kappa(x)` is a smooth rational function of `id(x)/od(x)`.
const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668_004, 0.118_463_442_528_094_54),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.5, 0.284_444_444_444_444_44),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

/// The planar Timoshenko shape functions of a constant-phi element at `xi = x / L`, for
/// `(v_i, theta_i, v_j, theta_j)`: displacement `v`, rotation `theta`, its derivative
/// `dtheta/dx` and the shear strain `gamma = dv/dx - theta` (constant along the element).
/// They are the interpolation of the closed-form matrices above (Friswell et al. 2010,
/// section 5.4.3): integrating `rho A v v^T`, `rho I theta theta^T` and
/// `E I theta' theta'^T + kappa G A gamma gamma^T` over a uniform element gives
/// [`planar_translational_mass`], [`planar_rotary_mass`] and [`planar_bending_stiffness`].
struct PlanarShape {
    v: [f64; 4],
    theta: [f64; 4],
    dtheta: [f64; 4],
    gamma: [f64; 4],
}

fn planar_shape(xi: f64, l: f64, phi: f64) -> PlanarShape {
    let d = 1.0 + phi;
    let (x2, x3) = (xi * xi, xi * xi * xi);
    PlanarShape {
        v: [
            (1.0 - 3.0 * x2 + 2.0 * x3 + phi * (1.0 - xi)) / d,
            l * (xi - 2.0 * x2 + x3 + 0.5 * phi * (xi - x2)) / d,
            (3.0 * x2 - 2.0 * x3 + phi * xi) / d,
            l * (-x2 + x3 - 0.5 * phi * (xi - x2)) / d,
        ],
        theta: [
            6.0 * (x2 - xi) / (l * d),
            (1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - xi)) / d,
            -6.0 * (x2 - xi) / (l * d),
            (-2.0 * xi + 3.0 * x2 + phi * xi) / d,
        ],
        dtheta: [
            6.0 * (2.0 * xi - 1.0) / (l * l * d),
            (-4.0 + 6.0 * xi - phi) / (l * d),
            -6.0 * (2.0 * xi - 1.0) / (l * l * d),
            (-2.0 + 6.0 * xi + phi) / (l * d),
        ],
        gamma: [-phi / (l * d), -0.5 * phi / d, phi / (l * d), -0.5 * phi / d],
    }
}

/// Adds `w a a^T` to a planar 4x4 matrix.
fn add_outer4(m: &mut Mat4, a: &[f64; 4], w: f64) {
    for r in 0..4 {
        for c in 0..4 {
            m[r][c] += w * a[r] * a[c];
        }
    }
}

/// A Timoshenko beam element of hollow circular section whose outer and inner diameters
/// vary linearly from node i to node j (a conical segment).
///
/// Formulation: the constant-phi Timoshenko shape functions of the uniform element
/// (`v` cubic, `theta` quadratic, shear strain constant), with the element's shear
/// parameter `phi = 12 E I_m / (G (kappa A)_m L^2)` from the section's means over the
/// element (`I_m`, `(kappa A)_m`), and every matrix the exact energy integral of the
/// varying section over those shape functions by 5-point Gauss quadrature: mass
/// `int rho A v v^T + rho I theta theta^T`, stiffness
/// `int E I theta' theta'^T + kappa G A gamma gamma^T`, axial `int rho A N N^T` and
/// `int E A N' N'^T` with linear `N`, gyroscopic from `2 rho I`, centrifugal from
/// `rho A`. The quadrature is exact for everything but the shear term (see
/// [`GAUSS5`]); with equal end diameters the matrices are those of [`BeamElement`] to
/// round-off. The element is conforming, so a tapered beam's frequencies converge from
/// above as the mesh is refined, at the rates of the uniform element (h^4 in the
/// Euler-Bernoulli limit, h^2 with shear).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TaperedBeamElement {
    /// Length L (m).
    pub length: f64,
    /// Outer diameters at node i and node j (m).
    pub outer_diameter: [f64; 2],
    /// Inner diameters at node i and node j (m), 0 for a solid section.
    pub inner_diameter: [f64; 2],
    /// Material.
    pub material: Material,
    /// Shear coefficient model (evaluated on the local section).
    pub shear: ShearCoefficient,
}

impl TaperedBeamElement {
    /// The uniform element of the section at `xi = x / L` (`0` at node i, `1` at node j).
    pub fn section_at(&self, xi: f64) -> BeamElement {
        let lerp = |v: [f64; 2]| v[0] + (v[1] - v[0]) * xi;
        BeamElement {
            length: self.length,
            outer_diameter: lerp(self.outer_diameter),
            inner_diameter: lerp(self.inner_diameter),
            material: self.material,
            shear: self.shear,
        }
    }

    /// Checks the length, both end sections and the material; the error names the field
    /// and its value.
    pub fn validate(&self) -> Result<(), FeError> {
        for xi in [0.0, 1.0] {
            self.section_at(xi).validate()?;
        }
        Ok(())
    }

    /// `(E I, kappa G A, rho A, rho I)` at `xi`.
    fn props(&self, xi: f64) -> [f64; 4] {
        let s = self.section_at(xi);
        let (e, rho) = (self.material.youngs_modulus, self.material.density);
        [
            e * s.inertia(),
            s.shear_coefficient() * self.material.shear_modulus() * s.area(),
            rho * s.area(),
            rho * s.inertia(),
        ]
    }

    /// Shear parameter of the shape functions, `12 (E I)_m / ((kappa G A)_m L^2)` with the
    /// element means of both stiffnesses; 0 for Euler-Bernoulli.
    pub fn shear_parameter(&self) -> f64 {
        let (mut ei, mut kga) = (0.0, 0.0);
        for (xi, w) in GAUSS5 {
            let p = self.props(xi);
            ei += w * p[0];
            kga += w * p[1];
        }
        if kga == 0.0 { 0.0 } else { 12.0 * ei / (kga * self.length * self.length) }
    }

    /// Planar integrals over the element: `sum_q w_q f(props(xi_q), shape(xi_q))`, times
    /// `L`, into a 4x4 matrix.
    fn planar(&self, f: impl Fn(&[f64; 4], &PlanarShape, &mut Mat4, f64)) -> Mat4 {
        let (l, phi) = (self.length, self.shear_parameter());
        let mut m = [[0.0; 4]; 4];
        for (xi, w) in GAUSS5 {
            f(&self.props(xi), &planar_shape(xi, l, phi), &mut m, w * l);
        }
        m
    }

    /// Consistent mass (kg, kg m, kg m^2): translational and rotary inertia in both planes
    /// and the axial rod mass `int rho A N N^T`.
    pub fn mass(&self) -> Mat10 {
        let mut m = [[0.0; 10]; 10];
        let p = self.planar(|p, s, m, w| {
            add_outer4(m, &s.v, w * p[2]);
            add_outer4(m, &s.theta, w * p[3]);
        });
        add_both_planes(&mut m, &p);
        let (mut d, mut o) = (0.0, 0.0);
        for (xi, w) in GAUSS5 {
            let ra = w * self.length * self.props(xi)[2];
            d += ra * ((1.0 - xi) * (1.0 - xi) + xi * xi) / 2.0;
            o += ra * (1.0 - xi) * xi;
        }
        add_axial(&mut m, d, o);
        m
    }

    /// Stiffness (N/m, N, N m): Timoshenko bending with shear in both planes and the
    /// axial rod `int E A / L^2`.
    pub fn stiffness(&self) -> Mat10 {
        let mut k = [[0.0; 10]; 10];
        let p = self.planar(|p, s, m, w| {
            add_outer4(m, &s.dtheta, w * p[0]);
            if p[1] > 0.0 {
                add_outer4(m, &s.gamma, w * p[1]);
            }
        });
        add_both_planes(&mut k, &p);
        let e = self.material.youngs_modulus;
        let ea: f64 = GAUSS5.iter().map(|&(xi, w)| w * e * self.section_at(xi).area()).sum();
        let ka = ea / self.length;
        add_axial(&mut k, ka, -ka);
        k
    }

    /// Gyroscopic matrix per unit spin speed (skew-symmetric), from the rotary mass of the
    /// polar inertia `2 rho I(x)` per unit length, as [`BeamElement::gyroscopic`].
    pub fn gyroscopic(&self) -> Mat10 {
        gyroscopic_from_rotary(&self.planar(|p, s, m, w| add_outer4(m, &s.theta, w * p[3])))
    }

    /// Centrifugal matrix `M_C`: the consistent translational mass of the lateral fields,
    /// as [`BeamElement::centrifugal`].
    pub fn centrifugal(&self) -> Mat10 {
        let mut m = [[0.0; 10]; 10];
        add_both_planes(&mut m, &self.planar(|p, s, m, w| add_outer4(m, &s.v, w * p[2])));
        m
    }

    /// Geometric stiffness of a constant axial force (N, tension > 0): independent of the
    /// section, as [`BeamElement::geometric_stiffness`].
    pub fn geometric_stiffness(&self, axial_force: f64) -> Mat10 {
        let mut k = [[0.0; 10]; 10];
        add_both_planes(&mut k, &planar_geometric_stiffness(axial_force, self.length));
        k
    }
}

/// Consistent mass (Euler-Bernoulli shape functions, phi = 0) of a tube of section
/// `(od, id)` (m) and `density` (kg/m^3) carried over an element of `length` (m), including
/// its axial rod mass: a mass sleeve adds inertia but no stiffness.
pub fn sleeve_mass(length: f64, od: f64, id: f64, density: f64) -> Mat10 {
    section_mass(length, circle_area(od, id), circle_inertia(od, id), density, 0.0)
}

/// Gyroscopic matrix (per rad/s) of a rotating mass sleeve, see [`sleeve_mass`].
pub fn sleeve_gyroscopic(length: f64, od: f64, id: f64, density: f64) -> Mat10 {
    gyroscopic_from_rotary(&planar_rotary_mass(density * circle_inertia(od, id), length, 0.0))
}

/// Checks a sleeve's data.
pub fn validate_sleeve(length: f64, od: f64, id: f64, density: f64) -> Result<(), FeError> {
    positive("sleeve.length", length)?;
    positive("sleeve.outer_diameter", od)?;
    non_negative("sleeve.inner_diameter", id)?;
    if id >= od {
        return Err(FeError::invalid("sleeve.inner_diameter", id, "must be smaller than sleeve.outer_diameter"));
    }
    non_negative("sleeve.density", density)
}

/// A rigid disk at a node.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Disk {
    /// Mass m (kg).
    pub mass: f64,
    /// Diametral moment of inertia Id (kg m^2).
    pub diametral_inertia: f64,
    /// Polar moment of inertia Ip (kg m^2).
    pub polar_inertia: f64,
}

impl Disk {
    /// A tube-shaped disk of outer/inner diameter `od`, `id` (m), axial `thickness` (m) and
    /// `density` (kg/m^3): `m = rho pi/4 (od^2 - id^2) t`, `Ip = m (od^2 + id^2)/8`,
    /// `Id = Ip/2 + m t^2/12`.
    pub fn tube(od: f64, id: f64, thickness: f64, density: f64) -> Disk {
        let m = density * circle_area(od, id) * thickness;
        let ip = m * (od * od + id * id) / 8.0;
        Disk { mass: m, diametral_inertia: ip / 2.0 + m * thickness * thickness / 12.0, polar_inertia: ip }
    }

    /// Checks that all values are finite and non-negative.
    pub fn validate(&self) -> Result<(), FeError> {
        non_negative("disk.mass", self.mass)?;
        non_negative("disk.diametral_inertia", self.diametral_inertia)?;
        non_negative("disk.polar_inertia", self.polar_inertia)
    }

    /// Nodal mass `diag(m, m, m, Id, Id)`.
    pub fn mass(&self) -> Mat5 {
        let mut m = [[0.0; 5]; 5];
        m[0][0] = self.mass;
        m[1][1] = self.mass;
        m[2][2] = self.mass;
        m[3][3] = self.diametral_inertia;
        m[4][4] = self.diametral_inertia;
        m
    }

    /// Nodal gyroscopic matrix per rad/s: `G[rot_y][rot_z] = Ip`, `G[rot_z][rot_y] = -Ip`, from
    /// `Id rot_y'' + Omega Ip rot_z' = M_y`, `Id rot_z'' - Omega Ip rot_y' = M_z`.
    pub fn gyroscopic(&self) -> Mat5 {
        let mut g = [[0.0; 5]; 5];
        g[3][4] = self.polar_inertia;
        g[4][3] = -self.polar_inertia;
        g
    }
}

/// A linear 5-DOF connection acting on the relative displacement `x_a - x_b` (or `x_a`
/// against ground): force on a `= -K (x_a - x_b) - C (x_a' - x_b')`, opposite on b.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Coupling5 {
    /// Stiffness (N/m, N/rad, N m/m, N m/rad), DOF order `ux, uy, uz, rot_y, rot_z`.
    pub stiffness: Mat5,
    /// Viscous damping (same units times s).
    pub damping: Mat5,
}

impl Coupling5 {
    /// A coupling with diagonal stiffness `k` and damping `c`.
    pub fn diagonal(k: [f64; 5], c: [f64; 5]) -> Coupling5 {
        let mut s = Coupling5 { stiffness: [[0.0; 5]; 5], damping: [[0.0; 5]; 5] };
        for i in 0..5 {
            s.stiffness[i][i] = k[i];
            s.damping[i][i] = c[i];
        }
        s
    }

    /// Checks that every entry is finite.
    pub fn validate(&self) -> Result<(), FeError> {
        for (name, m) in [("coupling.stiffness", &self.stiffness), ("coupling.damping", &self.damping)] {
            for row in m {
                for &v in row {
                    if !v.is_finite() {
                        return Err(FeError::invalid(name, v, "must be finite"));
                    }
                }
            }
        }
        Ok(())
    }
}

pub(crate) fn positive(field: &'static str, v: f64) -> Result<(), FeError> {
    if v.is_finite() && v > 0.0 { Ok(()) } else { Err(FeError::invalid(field, v, "must be finite and > 0")) }
}

pub(crate) fn non_negative(field: &'static str, v: f64) -> Result<(), FeError> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(FeError::invalid(field, v, "must be finite and >= 0")) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, Side};

    const STEEL: Material = Material { youngs_modulus: 2.1e11, poisson_ratio: 0.3, density: 7850.0 };

    fn elems() -> Vec<BeamElement> {
        let mut v = Vec::new();
        for (l, od, id) in [(0.1, 0.05, 0.0), (0.02, 0.08, 0.06), (0.5, 0.03, 0.01)] {
            for shear in [ShearCoefficient::Hutchinson, ShearCoefficient::Cowper, ShearCoefficient::None] {
                v.push(BeamElement { length: l, outer_diameter: od, inner_diameter: id, material: STEEL, shear });
            }
        }
        v
    }

    fn dense(m: &Mat10) -> Mat<f64> {
        Mat::from_fn(10, 10, |i, j| m[i][j])
    }

    fn max_abs(m: &Mat10) -> f64 {
        m.iter().flatten().fold(0.0, |a, v| a.max(v.abs()))
    }

    #[test]
    fn matrices_are_symmetric_and_g_is_skew() {
        for e in elems() {
            for (name, m) in [
                ("M", e.mass()),
                ("K", e.stiffness()),
                ("K_P", e.geometric_stiffness(1234.0)),
                ("M_C", e.centrifugal()),
            ] {
                let s = max_abs(&m);
                for i in 0..10 {
                    for j in 0..10 {
                        // formulas mirror the upper triangle: equality up to one rounding
                        assert!((m[i][j] - m[j][i]).abs() <= 1e-15 * s, "{name} not symmetric at ({i},{j})");
                    }
                }
            }
            let g = e.gyroscopic();
            for i in 0..10 {
                for j in 0..10 {
                    assert_eq!(g[i][j], -g[j][i], "G not skew at ({i},{j})");
                }
            }
        }
    }

    #[test]
    fn mass_is_positive_definite_and_k_has_exactly_the_rigid_body_null_space() {
        for e in elems() {
            assert!(dense(&e.mass()).llt(Side::Lower).is_ok(), "M not positive definite: {e:?}");
            let k = e.stiffness();
            let ev = dense(&k).self_adjoint_eigenvalues(Side::Lower).unwrap();
            let kmax = ev[9];
            // rigid-body eigenvalues are round-off (~1e-16 kmax); the smallest elastic one is
            // ~ (EI/L) / (EA/L) ~ 1e-5 kmax for these sections, so 1e-11 separates them
            let zero = ev.iter().filter(|v| v.abs() < 1e-11 * kmax).count();
            assert!(ev.iter().all(|v| *v > -1e-11 * kmax), "K not semi-definite: {ev:?}");
            // 5 rigid motions of a beam without torsion: translations x, y, z and rotations
            // about y and z
            assert_eq!(zero, 5, "null space dimension of K for {e:?}: {ev:?}");
            let l = e.length;
            let rigid: [[f64; 10]; 5] = [
                [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
                // rotation about z by 1 rad: uy = x, rot_z = 1
                [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, l, 0.0, 0.0, 1.0],
                // rotation about y by 1 rad: uz = -x, rot_y = 1
                [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -l, 1.0, 0.0],
            ];
            for r in &rigid {
                for i in 0..10 {
                    let f: f64 = (0..10).map(|j| k[i][j] * r[j]).sum();
                    assert!(f.abs() < 1e-9 * kmax, "rigid motion {r:?} loads DOF {i}: {f}");
                }
            }
            // kinetic energy of rigid motions is exact for the consistent mass (rigid
            // motions lie in the interpolation space for every phi)
            let m = e.mass();
            let quad = |a: &[f64; 10], b: &[f64; 10], m: &Mat10| -> f64 {
                (0..10).map(|i| (0..10).map(|j| a[i] * m[i][j] * b[j]).sum::<f64>()).sum()
            };
            let (ra, ri) = (STEEL.density * e.area(), STEEL.density * e.inertia());
            let mass = ra * l;
            for t in 0..3 {
                assert!((quad(&rigid[t], &rigid[t], &m) / mass - 1.0).abs() < 1e-12);
            }
            let rot = ra * l.powi(3) / 3.0 + ri * l;
            assert!((quad(&rigid[3], &rigid[3], &m) / rot - 1.0).abs() < 1e-12);
            assert!((quad(&rigid[4], &rigid[4], &m) / rot - 1.0).abs() < 1e-12);
            // G between the two rigid rotations is the polar inertia 2 rho I L, with the
            // sign of a disk: G[rot_y][rot_z] = +Ip
            let g = e.gyroscopic();
            let ip = 2.0 * ri * l;
            assert!((quad(&rigid[4], &rigid[3], &g) / ip - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn geometric_stiffness_is_positive_semidefinite_in_tension() {
        let e = elems()[0];
        let ev = dense(&e.geometric_stiffness(1000.0)).self_adjoint_eigenvalues(Side::Lower).unwrap();
        assert!(ev[0] > -1e-12 * ev[9]);
    }

    #[test]
    fn shear_coefficients_match_known_limits() {
        let nu = 0.3;
        // solid circle: Hutchinson 6(1+nu)^2/(7+12nu+4nu^2), Cowper 6(1+nu)/(7+6nu)
        let h0 = 6.0 * (1.0 + nu) * (1.0 + nu) / (7.0 + 12.0 * nu + 4.0 * nu * nu);
        assert!((hutchinson_hollow_circle(nu, 0.0) - h0).abs() < 1e-15);
        assert!((cowper_hollow_circle(nu, 0.0) - 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)).abs() < 1e-15);
        // thin-walled tube (m -> 1): Cowper 2(1+nu)/(4+3nu), Hutchinson (1+nu)/(2+nu)
        assert!((cowper_hollow_circle(nu, 1.0) - 2.0 * (1.0 + nu) / (4.0 + 3.0 * nu)).abs() < 1e-15);
        assert!((hutchinson_hollow_circle(nu, 1.0) - (1.0 + nu) / (2.0 + nu)).abs() < 1e-15);
    }

    #[test]
    fn disk_tube_inertia() {
        let d = Disk::tube(0.2, 0.05, 0.03, 7800.0);
        let m = 7800.0 * std::f64::consts::PI / 4.0 * (0.04 - 0.0025) * 0.03;
        assert!((d.mass / m - 1.0).abs() < 1e-14);
        assert!((d.polar_inertia / (m * (0.04 + 0.0025) / 8.0) - 1.0).abs() < 1e-14);
        assert!((d.diametral_inertia / (d.polar_inertia / 2.0 + m * 0.0009 / 12.0) - 1.0).abs() < 1e-14);
        let g = d.gyroscopic();
        assert_eq!(g[3][4], d.polar_inertia);
        assert_eq!(g[4][3], -d.polar_inertia);
    }

    #[test]
    fn invalid_elements_name_field_and_value() {
        let good = elems()[0];
        let cases: Vec<(BeamElement, &str)> = vec![
            (BeamElement { length: 0.0, ..good }, "beam.length"),
            (BeamElement { length: f64::NAN, ..good }, "beam.length"),
            (BeamElement { outer_diameter: -0.01, ..good }, "beam.outer_diameter"),
            (BeamElement { inner_diameter: 0.06, ..good }, "beam.inner_diameter"),
            (
                BeamElement { material: Material { youngs_modulus: f64::INFINITY, ..STEEL }, ..good },
                "material.youngs_modulus",
            ),
            (BeamElement { material: Material { poisson_ratio: 0.5, ..STEEL }, ..good }, "material.poisson_ratio"),
            (BeamElement { shear: ShearCoefficient::Value(1.5), ..good }, "beam.shear"),
        ];
        for (e, field) in cases {
            let err = e.validate().unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(field), "{msg} should name {field}");
            let FeError::InvalidParameter { field: f, .. } = err else { panic!("wrong variant {err:?}") };
            assert_eq!(f, field);
        }
        let msg =
            BeamElement { inner_diameter: 0.07, outer_diameter: 0.05, ..good }.validate().unwrap_err().to_string();
        assert!(msg.contains("0.07"), "{msg} should give the value");
        assert_eq!("ry".parse::<Dof>().unwrap(), Dof::RotY);
        assert!("q".parse::<Dof>().unwrap_err().to_string().contains("\"q\""));
    }
}
