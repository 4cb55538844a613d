//! Gladkikh & Bryant 2005: the spherical meniscus of a liquid-filled pore throat, and the
//! quantities the cluster model takes from it (volume, force, imbibition/drainage thresholds).
//!
//! **Source.** M. Gladkikh, S. Bryant, "Prediction of imbibition in unconsolidated granular
//! materials", J. Colloid Interface Sci. 288, 526 (2005): the meniscus of a throat between three
//! grains is a sphere meeting each grain at the contact angle θ. The seed (Melnikov, Wittel,
//! Herrmann 2016, "Basic Liquid Structures" with its V_men equation, and criteria i2, i4, d1, d2)
//! builds the filled throat ("trimer") on it. The explicit construction and every \[PROPOSED\] choice below follow
//! `shared/physics/liquid_model.md` §3.2, §4 and §6.
//!
//! **Construction.** Throat = face (P_0, P_1, P_2) with grain radii R_v; the meniscus faces the
//! cell whose fourth vertex is `toward`, n_c = unit face normal pointing there. Gas is inside the
//! meniscus sphere (centre O, radius R_men), liquid outside; meeting grain v at contact angle θ
//! (through the liquid) means
//!
//! ```text
//! |O − P_v|² = ρ_v²,   ρ_v² = R_v² + R_men² + 2 R_v R_men cos θ
//! Q  = in-plane point of equal power:  2(P_w − P_0)·Q = ρ_0² − ρ_w² + |P_w|² − |P_0|²  (w = 1, 2),
//!      n_c·Q = n_c·P_0                 (equal radii: Q = face circumcentre, for every R_men)
//! h_O² = ρ_0² − |Q − P_0|²,  O = Q + h_O n_c  (no meniscus if h_O² < 0)
//! H_men = h_O − R_men                  (height of the meniscus apex above the face plane)
//! C_v = P_v + R_v (O − P_v)/|O − P_v|, tan ω_v = R_men sin θ/(R_v + R_men cos θ),
//! sin ψ_v = n_c·(O − P_v)/|O − P_v|
//! ΔP = −c_men γ/R_men                  (c_men = 2 for a sphere; 1 = the seed as printed)
//! V_cyl = π R_cyl² H_men,  V_men = V_cyl + (0.5 + ε) Σ_{3 bridges} V_lb
//! F_v = |ΔP| A_eff,v ê(P_v → Q),  A_eff,v = area of the triangle (C_v, A_v1, A_v2)
//! ```
//!
//! The 3×3 system for Q is solved in the face plane: with Q = P_0 + s a + t b (a = P_1 − P_0,
//! b = P_2 − P_0) the third row holds identically and the first two become the 2×2 Gram system
//! [a·a a·b; a·b b·b](s, t) = r.h.s., solved by fixed-order Cramer (determinant |a × b|²).
//! ρ_0² − ρ_w² is formed as (R_0 − R_w)(R_0 + R_w + 2 R_men cos θ), so equal radii give exactly
//! the circumcentre, and H_men as (h_O² − R_men²)/(h_O + R_men) with the R_men² cancelled
//! analytically, so H_men → R cos θ (equal radii) is accurate at any R_men.
//!
//! **Inscribed throat radius r_t** (the default cylinder radius R_cyl): the circle in the face
//! plane externally tangent to the three grain circles (Apollonius). Its centre obeys the same
//! equal-power system with ρ_v = R_v + r (it is the θ = 0 meniscus at h_O = 0), so x = x₀ + r x₁
//! is linear in r and |x|² = (R_0 + r)² is a quadratic in r; the smallest positive root is r_t.
//! Equal radii: r_t = r_cc − R.
//!
//! **Thresholds.** Entry (h_O² = 0; d2), H_men = h (H_men = 0; d1 at h = κR) and i4 (the meniscus
//! sphere meets the fourth grain l at contact angle θ: |O − P_l|² ≤ ρ_l²) are the smallest R_men
//! in [0, 5 R_max] (R_max = the largest grain radius of the throat) where the criterion first
//! holds: a fixed 64-point scan (denser at small R_men) finds the first sign change, Brent
//! ([`crate::math::roots::brent_root`]) refines it to ~1e-15. For equal radii every criterion is
//! monotone in R_men; for unequal radii Q drifts with R_men and H_men peaks at R_men ≈ 10–75 R
//! (liquid_model.md §4), hence the bounded range: beyond it, `None`.
//!
//! **Meniscus force \[PROPOSED details\].** A_v1 is the point of grain v in the face plane at
//! angle δ_{v,w1} from the bridge axis P_v → P_w1, turned into the face angle at v (towards the
//! other neighbour w2; for a face with Q inside the angle at v this is "towards the throat
//! centre"); A_v2 likewise for bridge (v, w2). When δ_{v,w1} + δ_{v,w2} ≥ the face angle at v
//! the two bridges' contact lines meet in the face plane, the triangle degenerates, and
//! A_eff,v = 0 (the area tends to 0 continuously there). T = Q. The forces lie in the face plane.
//!
//! **Units.** Any consistent set; the simulator uses R = 1 (reference grain radius), γ = 1:
//! lengths in R, pressures in γ/R, volumes in R³, forces in γR. Angles in rad.
//!
//! **Validity.** θ in [0, 90°); any non-degenerate face (|sin| of its angles > 1e-10) with
//! `toward` off its plane; R_men > 0. Bad input is a typed [`MeniscusError`], never a panic.
//! Plain f64 in a fixed order, no FMA, trigonometry from [`crate::math`]: bit-deterministic.
use crate::math::roots::{brent_root, RootError};
use crate::math::{atan2, cos, sin};
use std::f64::consts::PI;

type V3 = [f64; 3];

/// Why a meniscus quantity could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeniscusError {
    #[error("{what} must be finite, got {value}")]
    NonFinite { what: &'static str, value: f64 },
    #[error("grain radius must be finite and > 0, got {0}")]
    InvalidRadius(f64),
    #[error("meniscus radius must be finite and > 0, got {0}")]
    InvalidMeniscusRadius(f64),
    #[error("contact angle must be finite and in [0, 90) degrees, got {0} rad")]
    InvalidContactAngle(f64),
    /// The three grain centres are (nearly) collinear or coincide: no face plane.
    #[error("degenerate throat face (collinear or coincident grain centres)")]
    DegenerateFace,
    /// The side point lies in the face plane, so it picks no side.
    #[error("the cell's fourth vertex lies in the throat face plane")]
    SideInFacePlane,
    #[error("half filling angle must be finite and in [0, 90) degrees, got {0} rad")]
    InvalidFillingAngle(f64),
    /// A parameter outside its documented range (finite; > 0, or ≥ 0 for ε, volumes, suction).
    #[error("{what} out of range, got {value}")]
    InvalidParameter { what: &'static str, value: f64 },
    /// `r_men_of_pressure` needs suction (ΔP < 0).
    #[error("pressure difference must be finite and < 0 (suction), got {0}")]
    NotSuction(f64),
    #[error("vertex index must be 0, 1 or 2, got {0}")]
    InvalidVertex(usize),
    #[error("{what} must be a finite non-zero vector")]
    InvalidDirection { what: &'static str },
    /// No circle in the face plane is externally tangent to the three grain circles.
    #[error("no inscribed throat circle")]
    NoInscribedCircle,
    #[error("root search did not converge: {0}")]
    NoConvergence(&'static str),
}

impl From<RootError> for MeniscusError {
    fn from(e: RootError) -> Self {
        MeniscusError::NoConvergence(e.message())
    }
}

/// The cylinder radius rule (a scenario's `liquid.cylinder_radius`); the other settings of the
/// model (c_men, ε, κ) are [`crate::params::ClusterParams`].
pub use crate::params::CylinderRadius;

/// A throat face: three grain centres and radii, and the fourth vertex of the cell the meniscus
/// faces. Validated on construction; the face frame is precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Throat {
    p: [V3; 3],
    r: [f64; 3],
    toward: V3,
    /// P_1 − P_0, P_2 − P_0 and their Gram entries; det = |a × b|² > 0.
    a: V3,
    b: V3,
    aa: f64,
    ab: f64,
    bb: f64,
    det: f64,
    /// Unit face normal pointing towards `toward` (n_c).
    n: V3,
}

/// The meniscus of a throat at one R_men (all points in the caller's frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Meniscus {
    pub r_men: f64,
    pub theta: f64,
    /// Meniscus sphere centre O.
    pub centre: V3,
    /// In-plane power point Q (T of the force).
    pub q: V3,
    /// Unit face normal into the faced cell (n_c).
    pub normal: V3,
    /// h_O² ≥ 0 and h_O = √h_O² (O's height above the face plane).
    pub h_o2: f64,
    pub h_o: f64,
    /// H_men = h_O − R_men, the apex height above the face plane (< 0 below it).
    pub h_men: f64,
    /// |O − P_v| (= ρ_v to round-off).
    pub dist: [f64; 3],
    /// Unit vectors (O − P_v)/|O − P_v|.
    pub u_c: [V3; 3],
    /// Contact points C_v on the grain surfaces (centres of the contact circles).
    pub contact: [V3; 3],
    /// Angular radius ω_v of each contact circle, seen from P_v, and cos ω_v.
    pub omega: [f64; 3],
    pub cos_omega: [f64; 3],
    /// Elevation ψ_v of C_v above the face plane, seen from P_v.
    pub psi: [f64; 3],
}

/// Capillary forces of one meniscus on the three grains of its throat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeniscusForces {
    /// A_eff,v (length²).
    pub area: [f64; 3],
    /// F_v = |ΔP| A_eff,v ê(P_v → Q) (force units).
    pub force: [V3; 3],
}

// --- small fixed-order vector helpers -------------------------------------------------------

#[inline]
fn sub(x: V3, y: V3) -> V3 {
    [x[0] - y[0], x[1] - y[1], x[2] - y[2]]
}
#[inline]
fn add(x: V3, y: V3) -> V3 {
    [x[0] + y[0], x[1] + y[1], x[2] + y[2]]
}
#[inline]
fn scale(s: f64, x: V3) -> V3 {
    [s * x[0], s * x[1], s * x[2]]
}
#[inline]
fn dot(x: V3, y: V3) -> f64 {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}
#[inline]
fn cross(x: V3, y: V3) -> V3 {
    [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ]
}
#[inline]
fn norm(x: V3) -> f64 {
    dot(x, x).sqrt()
}
/// Angle between two vectors, accurate at every angle (atan2 of |x × y| and x·y).
#[inline]
fn angle(x: V3, y: V3) -> f64 {
    atan2(norm(cross(x, y)), dot(x, y))
}

fn check_finite3(what: &'static str, x: V3) -> Result<(), MeniscusError> {
    for c in x {
        if !c.is_finite() {
            return Err(MeniscusError::NonFinite { what, value: c });
        }
    }
    Ok(())
}

fn unit(what: &'static str, x: V3) -> Result<V3, MeniscusError> {
    check_finite3(what, x)?;
    let n = norm(x);
    if n > 0.0 && n.is_finite() {
        Ok(scale(1.0 / n, x))
    } else {
        Err(MeniscusError::InvalidDirection { what })
    }
}

fn check_theta(theta: f64) -> Result<(), MeniscusError> {
    if (0.0..0.5 * PI).contains(&theta) {
        Ok(())
    } else {
        Err(MeniscusError::InvalidContactAngle(theta))
    }
}

fn check_r_men(r_men: f64) -> Result<(), MeniscusError> {
    if r_men.is_finite() && r_men > 0.0 {
        Ok(())
    } else {
        Err(MeniscusError::InvalidMeniscusRadius(r_men))
    }
}

fn check_positive(what: &'static str, value: f64) -> Result<(), MeniscusError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MeniscusError::InvalidParameter { what, value })
    }
}

fn check_vertex(v: usize) -> Result<(), MeniscusError> {
    if v < 3 {
        Ok(())
    } else {
        Err(MeniscusError::InvalidVertex(v))
    }
}

/// |sin| of a face angle below this is a degenerate face (its circumradius would be ≳ 1e10 edges).
const MIN_SIN2: f64 = 1e-20;
/// `toward` closer to the face plane than this times the longest edge picks no side.
const MIN_SIDE_HEIGHT: f64 = 1e-12;
/// Threshold searches cover R_men in [0, SEARCH_R_MAX · R_max] (liquid_model.md §4 bracket).
pub const SEARCH_R_MAX: f64 = 5.0;
const SCAN_POINTS: u32 = 64;
const ROOT_XTOL: f64 = 1e-15;
const ROOT_MAXIT: u32 = 200;

impl Throat {
    /// Validates and builds a throat: finite points, radii > 0, a non-degenerate face, `toward`
    /// off the face plane.
    pub fn new(p: [V3; 3], r: [f64; 3], toward: V3) -> Result<Throat, MeniscusError> {
        for x in p {
            check_finite3("grain centre", x)?;
        }
        check_finite3("side point", toward)?;
        for x in r {
            if !(x.is_finite() && x > 0.0) {
                return Err(MeniscusError::InvalidRadius(x));
            }
        }
        let a = sub(p[1], p[0]);
        let b = sub(p[2], p[0]);
        let (aa, ab, bb) = (dot(a, a), dot(a, b), dot(b, b));
        let c = cross(a, b);
        let det = dot(c, c); // = aa·bb − ab², without its cancellation
        if !(aa > 0.0 && bb > 0.0 && det > MIN_SIN2 * aa * bb && det.is_finite()) {
            return Err(MeniscusError::DegenerateFace);
        }
        let mut n = scale(1.0 / det.sqrt(), c);
        let side = dot(n, sub(toward, p[0]));
        let edge = aa.max(bb).max(dot(sub(p[2], p[1]), sub(p[2], p[1]))).sqrt();
        let off_plane = side.abs() > MIN_SIDE_HEIGHT * edge; // false for NaN too
        if !off_plane {
            return Err(MeniscusError::SideInFacePlane);
        }
        if side < 0.0 {
            n = scale(-1.0, n);
        }
        Ok(Throat {
            p,
            r,
            toward,
            a,
            b,
            aa,
            ab,
            bb,
            det,
            n,
        })
    }

    pub fn p(&self) -> [V3; 3] {
        self.p
    }
    pub fn r(&self) -> [f64; 3] {
        self.r
    }
    pub fn toward(&self) -> V3 {
        self.toward
    }
    /// Unit face normal n_c, pointing towards the faced cell.
    pub fn normal(&self) -> V3 {
        self.n
    }

    /// The in-plane offset x = Q − P_0 with a·x = ra, b·x = rb (Cramer on the Gram system).
    fn in_plane(&self, ra: f64, rb: f64) -> V3 {
        let s = (ra * self.bb - rb * self.ab) / self.det;
        let t = (self.aa * rb - self.ab * ra) / self.det;
        add(scale(s, self.a), scale(t, self.b))
    }

    /// Face circumcentre.
    pub fn circumcentre(&self) -> V3 {
        add(self.p[0], self.in_plane(0.5 * self.aa, 0.5 * self.bb))
    }

    /// Face circumradius r_cc.
    pub fn circumradius(&self) -> f64 {
        norm(self.in_plane(0.5 * self.aa, 0.5 * self.bb))
    }

    /// Triangle area A_tri.
    pub fn area(&self) -> f64 {
        0.5 * self.det.sqrt()
    }

    /// Face angle α_v at vertex v (rad).
    pub fn face_angle(&self, v: usize) -> Result<f64, MeniscusError> {
        check_vertex(v)?;
        let (w1, w2) = ((v + 1) % 3, (v + 2) % 3);
        Ok(angle(
            sub(self.p[w1], self.p[v]),
            sub(self.p[w2], self.p[v]),
        ))
    }

    /// Throat void area A_t = A_tri − Σ α_v R_v²/2, clamped at 0 (liquid_model.md §2.3).
    pub fn void_area(&self) -> f64 {
        let mut s = 0.0;
        for v in 0..3 {
            let (w1, w2) = ((v + 1) % 3, (v + 2) % 3);
            let alpha = angle(sub(self.p[w1], self.p[v]), sub(self.p[w2], self.p[v]));
            s += 0.5 * alpha * self.r[v] * self.r[v];
        }
        (self.area() - s).max(0.0)
    }

    /// Inscribed throat radius r_t: the in-plane circle externally tangent to the three grain
    /// circles (Apollonius). 0 when the grain circles close the throat (their radical centre is
    /// inside a grain circle).
    pub fn inscribed_radius(&self) -> Result<f64, MeniscusError> {
        let [r0, r1, r2] = self.r;
        // a·x = (aa + R_0² − R_1²)/2 − r (R_1 − R_0), likewise b: x = x0 + r x1.
        let x0 = self.in_plane(
            0.5 * (self.aa + (r0 - r1) * (r0 + r1)),
            0.5 * (self.bb + (r0 - r2) * (r0 + r2)),
        );
        let x1 = self.in_plane(r0 - r1, r0 - r2);
        // |x0 + r x1|² = (R_0 + r)²  ⇔  qa r² + qb r + qc = 0.
        let qa = dot(x1, x1) - 1.0;
        let qb = 2.0 * (dot(x0, x1) - r0);
        let qc = dot(x0, x0) - r0 * r0;
        if qc <= 0.0 {
            return Ok(0.0);
        }
        let disc = qb * qb - 4.0 * qa * qc;
        if disc < 0.0 {
            return Err(MeniscusError::NoInscribedCircle);
        }
        // Stable pair of roots: qq/qa and qc/qq.
        let sq = disc.sqrt();
        let qq = -0.5 * (qb + if qb >= 0.0 { sq } else { -sq });
        let mut best = f64::INFINITY;
        for root in [qc / qq, qq / qa] {
            if root.is_finite() && root > 0.0 && root < best {
                best = root;
            }
        }
        if best.is_finite() {
            Ok(best)
        } else {
            Err(MeniscusError::NoInscribedCircle)
        }
    }

    /// Face–edge angle φ_v = asin(n_c·(P_l − P_v)/|P_l − P_v|) of vertex v towards `p_l`.
    pub fn face_edge_angle(&self, v: usize, p_l: V3) -> Result<f64, MeniscusError> {
        check_vertex(v)?;
        let w = sub(p_l, self.p[v]);
        let _ = unit("P_l − P_v", w)?;
        let h = dot(self.n, w);
        let inplane = norm(sub(w, scale(h, self.n)));
        Ok(atan2(h, inplane))
    }

    /// Offset x = Q − P_0 and ρ_0² at R_men ≥ 0 (cos θ given).
    fn power_offset(&self, r_men: f64, cos_t: f64) -> (V3, f64) {
        let [r0, r1, r2] = self.r;
        let k = 2.0 * r_men * cos_t;
        // ρ_0² − ρ_w² = (R_0 − R_w)(R_0 + R_w + 2 R_men cos θ): exactly 0 for equal radii.
        let d1 = (r0 - r1) * (r0 + r1 + k);
        let d2 = (r0 - r2) * (r0 + r2 + k);
        let x = self.in_plane(0.5 * (self.aa + d1), 0.5 * (self.bb + d2));
        let rho0_sq = r0 * r0 + r_men * r_men + r0 * k;
        (x, rho0_sq)
    }

    /// (h_O², H_men) at R_men ≥ 0, with h_O clamped at 0 where h_O² < 0 (then H_men = −R_men).
    fn heights(&self, r_men: f64, cos_t: f64) -> (f64, f64) {
        let (x, rho0_sq) = self.power_offset(r_men, cos_t);
        let xx = dot(x, x);
        let h2 = rho0_sq - xx;
        if h2 <= 0.0 {
            return (h2, -r_men);
        }
        let r0 = self.r[0];
        // h_O² − R_men² with R_men² cancelled analytically.
        let diff = r0 * r0 + 2.0 * r0 * r_men * cos_t - xx;
        (h2, diff / (h2.sqrt() + r_men))
    }

    /// Meniscus centre O at R_men ≥ 0, h_O clamped at 0.
    fn centre(&self, r_men: f64, cos_t: f64) -> V3 {
        let (x, rho0_sq) = self.power_offset(r_men, cos_t);
        let h = (rho0_sq - dot(x, x)).max(0.0).sqrt();
        add(add(self.p[0], x), scale(h, self.n))
    }

    fn r_max(&self) -> f64 {
        self.r[0].max(self.r[1]).max(self.r[2])
    }
}

/// The meniscus of `throat` at radius `r_men` > 0 and contact angle `theta`; `None` if it does
/// not exist (h_O² < 0: the sphere cannot meet all three grains at θ with O on the faced side).
pub fn meniscus(
    throat: &Throat,
    r_men: f64,
    theta: f64,
) -> Result<Option<Meniscus>, MeniscusError> {
    check_r_men(r_men)?;
    check_theta(theta)?;
    let (cos_t, sin_t) = (cos(theta), sin(theta));
    let (x, _) = throat.power_offset(r_men, cos_t);
    let (h_o2, h_men) = throat.heights(r_men, cos_t);
    if h_o2 < 0.0 {
        return Ok(None);
    }
    let h_o = h_o2.sqrt();
    let q = add(throat.p[0], x);
    let centre = add(q, scale(h_o, throat.n));
    let mut m = Meniscus {
        r_men,
        theta,
        centre,
        q,
        normal: throat.n,
        h_o2,
        h_o,
        h_men,
        dist: [0.0; 3],
        u_c: [[0.0; 3]; 3],
        contact: [[0.0; 3]; 3],
        omega: [0.0; 3],
        cos_omega: [0.0; 3],
        psi: [0.0; 3],
    };
    for v in 0..3 {
        let (pv, rv) = (throat.p[v], throat.r[v]);
        let d = sub(centre, pv);
        let dist = norm(d);
        let u = scale(1.0 / dist, d); // dist ≥ ρ_v − round-off > R_v > 0
        m.dist[v] = dist;
        m.u_c[v] = u;
        m.contact[v] = add(pv, scale(rv, u));
        // Triangle (P_v, contact-line point, O): sides R_v, R_men with the angle π − θ between
        // them, because |O − P_v| = ρ_v; atan2 keeps the small ω accurate (acos would not).
        let w = atan2(r_men * sin_t, rv + r_men * cos_t);
        m.omega[v] = w;
        m.cos_omega[v] = cos(w);
        m.psi[v] = atan2(h_o, norm(sub(q, pv)));
    }
    Ok(Some(m))
}

/// ΔP = −c_men γ/R_men.
pub fn pressure_of_r_men(r_men: f64, c_men: f64, gamma: f64) -> Result<f64, MeniscusError> {
    check_r_men(r_men)?;
    check_positive("c_men", c_men)?;
    check_positive("surface tension", gamma)?;
    Ok(-c_men * gamma / r_men)
}

/// R_men = c_men γ/|ΔP| for suction ΔP < 0.
pub fn r_men_of_pressure(delta_p: f64, c_men: f64, gamma: f64) -> Result<f64, MeniscusError> {
    if !(delta_p.is_finite() && delta_p < 0.0) {
        return Err(MeniscusError::NotSuction(delta_p));
    }
    check_positive("c_men", c_men)?;
    check_positive("surface tension", gamma)?;
    Ok(c_men * gamma / -delta_p)
}

/// The meniscus at the cluster pressure ΔP < 0: [`meniscus`] at R_men = c_men γ/|ΔP|.
pub fn meniscus_at_pressure(
    throat: &Throat,
    delta_p: f64,
    theta: f64,
    c_men: f64,
    gamma: f64,
) -> Result<Option<Meniscus>, MeniscusError> {
    meniscus(throat, r_men_of_pressure(delta_p, c_men, gamma)?, theta)
}

/// R_cyl for the chosen rule.
pub fn cylinder_radius(throat: &Throat, rule: CylinderRadius) -> Result<f64, MeniscusError> {
    match rule {
        CylinderRadius::InscribedThroat => throat.inscribed_radius(),
        CylinderRadius::VoidAreaEquivalent => Ok((throat.void_area() / PI).sqrt()),
    }
}

/// V_cyl = π R_cyl² H_men; negative where H_men < 0 (a meniscus bounding a filled pore, between
/// the face plane and the d2 limit), which keeps V(ΔP) continuous (liquid_model.md §3.2).
pub fn cylinder_volume(
    throat: &Throat,
    m: &Meniscus,
    rule: CylinderRadius,
) -> Result<f64, MeniscusError> {
    let rc = cylinder_radius(throat, rule)?;
    Ok(PI * rc * rc * m.h_men)
}

/// V_men = V_cyl + (0.5 + ε) Σ V_lb over the three bridges of the throat (the bridge volumes at
/// the cluster pressure; the throat plane bisects each bridge, ε the crevice excess).
pub fn meniscus_volume(
    v_cyl: f64,
    bridge_volumes: [f64; 3],
    epsilon: f64,
) -> Result<f64, MeniscusError> {
    if !v_cyl.is_finite() {
        return Err(MeniscusError::NonFinite {
            what: "cylinder volume",
            value: v_cyl,
        });
    }
    if !(epsilon.is_finite() && epsilon >= 0.0) {
        return Err(MeniscusError::InvalidParameter {
            what: "epsilon",
            value: epsilon,
        });
    }
    for v in bridge_volumes {
        if !(v.is_finite() && v >= 0.0) {
            return Err(MeniscusError::InvalidParameter {
                what: "bridge volume",
                value: v,
            });
        }
    }
    let sum = bridge_volumes[0] + bridge_volumes[1] + bridge_volumes[2];
    Ok(v_cyl + (0.5 + epsilon) * sum)
}

/// Throat entry radius for equal radii R: R_entry = √(r_cc² − R² sin²θ) − R cos θ (0 if the
/// grains close the throat).
pub fn entry_radius_equal(r_cc: f64, r: f64, theta: f64) -> Result<f64, MeniscusError> {
    check_positive("circumradius", r_cc)?;
    if !(r.is_finite() && r > 0.0) {
        return Err(MeniscusError::InvalidRadius(r));
    }
    check_theta(theta)?;
    let (c, s) = (cos(theta), sin(theta));
    let arg = r_cc * r_cc - r * r * s * s;
    Ok((arg.max(0.0).sqrt() - r * c).max(0.0))
}

/// Smallest x in [lo, hi] where f first becomes ≥ 0, scanning a fixed grid and refining the
/// first sign change with Brent; f(x) ≥ 0 holds at the returned x. `Some(lo)` if f(lo) ≥ 0,
/// `None` if f < 0 on the whole grid.
fn first_rise<F>(mut f: F, lo: f64, hi: f64) -> Result<Option<f64>, MeniscusError>
where
    F: FnMut(f64) -> f64,
{
    let mut fr = |x: f64| Ok::<f64, MeniscusError>(f(x));
    let mut a = lo;
    let mut fa = fr(lo)?;
    if fa >= 0.0 {
        return Ok(Some(lo));
    }
    for k in 1..=SCAN_POINTS {
        let s = k as f64 / SCAN_POINTS as f64;
        // Quadratic spacing: small R_men, where the thresholds of touching grains lie, is dense.
        let b = if k == SCAN_POINTS {
            hi
        } else {
            lo + (hi - lo) * (s * s)
        };
        let fb = fr(b)?;
        if fb >= 0.0 {
            let mut x = brent_root(&mut fr, a, b, fa, fb, ROOT_XTOL, ROOT_MAXIT)?;
            // Brent's estimate may sit a few ulps on the f < 0 side; step up (doubling from one
            // ulp, never past b) so that the criterion holds at the returned radius.
            let mut dx = x.next_up() - x;
            while x < b && fr(x)? < 0.0 {
                x = (x + dx).min(b);
                dx += dx;
            }
            return Ok(Some(x));
        }
        a = b;
        fa = fb;
    }
    Ok(None)
}

/// Throat entry radius: the smallest R_men in [0, 5 R_max] with h_O² ≥ 0 (the d2 level: O in
/// the face plane); 0 if the grains close the throat; `None` if never reached.
pub fn entry_radius(throat: &Throat, theta: f64) -> Result<Option<f64>, MeniscusError> {
    check_theta(theta)?;
    let cos_t = cos(theta);
    let hi = SEARCH_R_MAX * throat.r_max();
    first_rise(|r| throat.heights(r, cos_t).0, 0.0, hi)
}

/// The smallest R_men ≥ R_entry (within 5 R_max) at which H_men reaches `h` (H_men = 0:
/// `h` = 0; d1: `h` = κR); `None` if H_men stays below `h`. Needs `h` > −R_entry.
pub fn radius_at_height(throat: &Throat, theta: f64, h: f64) -> Result<Option<f64>, MeniscusError> {
    if !h.is_finite() {
        return Err(MeniscusError::NonFinite {
            what: "meniscus height",
            value: h,
        });
    }
    let Some(lo) = entry_radius(throat, theta)? else {
        return Ok(None);
    };
    let cos_t = cos(theta);
    let hi = SEARCH_R_MAX * throat.r_max();
    first_rise(|r| throat.heights(r, cos_t).1 - h, lo, hi)
}

/// d1 threshold: the R_men at which H_men = κR (lengths in units of R).
pub fn d1_radius(throat: &Throat, theta: f64, kappa: f64) -> Result<Option<f64>, MeniscusError> {
    check_positive("kappa", kappa)?;
    radius_at_height(throat, theta, kappa)
}

/// d1: a trimer-type throat drains when H_men < κR (lengths in units of R).
pub fn d1_drains(m: &Meniscus, kappa: f64) -> bool {
    m.h_men < kappa
}

fn check_fourth(p_l: V3, r_l: f64) -> Result<(), MeniscusError> {
    check_finite3("fourth grain centre", p_l)?;
    if r_l.is_finite() && r_l > 0.0 {
        Ok(())
    } else {
        Err(MeniscusError::InvalidRadius(r_l))
    }
}

/// i4: the meniscus sphere meets the fourth grain (centre `p_l`, radius `r_l`) at contact angle
/// θ or closer: |O − P_l|² ≤ R_l² + R_men² + 2 R_l R_men cos θ.
pub fn i4_touches(m: &Meniscus, p_l: V3, r_l: f64) -> Result<bool, MeniscusError> {
    check_fourth(p_l, r_l)?;
    let d = sub(m.centre, p_l);
    let rho2 = r_l * r_l + m.r_men * m.r_men + 2.0 * r_l * m.r_men * cos(m.theta);
    Ok(dot(d, d) <= rho2)
}

/// i4 threshold: the smallest R_men ≥ R_entry (within 5 R_max) at which [`i4_touches`] holds.
pub fn i4_radius(
    throat: &Throat,
    p_l: V3,
    r_l: f64,
    theta: f64,
) -> Result<Option<f64>, MeniscusError> {
    check_fourth(p_l, r_l)?;
    let Some(lo) = entry_radius(throat, theta)? else {
        return Ok(None);
    };
    let cos_t = cos(theta);
    let hi = SEARCH_R_MAX * throat.r_max().max(r_l);
    first_rise(
        |r| {
            let d = sub(throat.centre(r, cos_t), p_l);
            r_l * r_l + r * r + 2.0 * r_l * r * cos_t - dot(d, d)
        },
        lo,
        hi,
    )
}

/// i2, exact 3-D form: the meniscus contact circle on grain v reaches the contact line of the
/// bridge (v, l) with axis `u_vl` (P_v → P_l, any length) and half filling angle `delta_vl` on
/// grain v: angle(û_C,v, û_vl) ≤ δ_vl + ω_v.
pub fn i2_touches(m: &Meniscus, v: usize, u_vl: V3, delta_vl: f64) -> Result<bool, MeniscusError> {
    check_filling(delta_vl)?;
    Ok(i2_min_delta(m, v, u_vl)? <= delta_vl)
}

/// The least δ_vl at which [`i2_touches`] holds: angle(û_C,v, û_vl) − ω_v.
pub fn i2_min_delta(m: &Meniscus, v: usize, u_vl: V3) -> Result<f64, MeniscusError> {
    check_vertex(v)?;
    let u = unit("bridge axis", u_vl)?;
    Ok(angle(m.u_c[v], u) - m.omega[v])
}

/// i3, the seed's "the centres of two menisci O inside one pore body touch": the centres of
/// the menisci `m1`, `m2` of two faces of one cell (slot `v1` of `m1`'s throat and `v2` of
/// `m2`'s being a grain they share) have met. Each centre moves into the cell along its face
/// normal as R_men grows; they have met once each has reached the other's height above the
/// other's face, (O₁ − O₂)·n₂ ≤ 0 and (O₂ − O₁)·n₁ ≤ 0 (both become true together where the
/// centres coincide: in a regular cell at its circumcentre, i.e. with i4), or when seen from the
/// shared grain they are within the angle `tau` (rad): angle(û_C1,v, û_C2,v) ≤ τ.
///
/// \[Our choice.\] The brief's proposed test angle(û_C1,v, û_C2,v) ≤ ω₁ + ω₂ + τ (the contact
/// circles on the shared grain touch) fires at R_men = 0.2179 in the regular cell, 3 % before
/// the centres meet at 0.22545, contrary to the brief's own i3 ≡ i4 there and to the seed's
/// "centres touch"; this form keeps both.
pub fn i3_touches(
    m1: &Meniscus,
    v1: usize,
    m2: &Meniscus,
    v2: usize,
    tau: f64,
) -> Result<bool, MeniscusError> {
    check_vertex(v1)?;
    check_vertex(v2)?;
    let d = sub(m2.centre, m1.centre);
    let met = dot(d, m1.normal) <= 0.0 && dot(d, m2.normal) >= 0.0;
    Ok(met || angle(m1.u_c[v1], m2.u_c[v2]) <= tau)
}

/// i2 as the seed prints it, ψ_v + δ_vl > φ_v (φ_v = [`Throat::face_edge_angle`] towards
/// `p_l`); kept as the seed-literal option of [`i2_touches`], which it equals plus ω_v when C_v,
/// P_l and n_c are coplanar.
pub fn i2_seed_touches(
    throat: &Throat,
    m: &Meniscus,
    v: usize,
    p_l: V3,
    delta_vl: f64,
) -> Result<bool, MeniscusError> {
    check_filling(delta_vl)?;
    let phi = throat.face_edge_angle(v, p_l)?;
    Ok(m.psi[v] + delta_vl > phi)
}

fn check_filling(d: f64) -> Result<(), MeniscusError> {
    if (0.0..0.5 * PI).contains(&d) {
        Ok(())
    } else {
        Err(MeniscusError::InvalidFillingAngle(d))
    }
}

/// Meniscus forces on the throat's grains at suction |ΔP| = `suction` ≥ 0 (pass c_men γ/R_men
/// for the meniscus's own pressure). `delta_at[v][w]` is the half filling angle on grain v of
/// the bridge (v, w) (the diagonal is not read).
pub fn meniscus_forces(
    throat: &Throat,
    m: &Meniscus,
    delta_at: &[[f64; 3]; 3],
    suction: f64,
) -> Result<MeniscusForces, MeniscusError> {
    if !(suction.is_finite() && suction >= 0.0) {
        return Err(MeniscusError::InvalidParameter {
            what: "suction",
            value: suction,
        });
    }
    for (v, row) in delta_at.iter().enumerate() {
        for (w, &d) in row.iter().enumerate() {
            if v != w {
                check_filling(d)?;
            }
        }
    }
    let mut out = MeniscusForces {
        area: [0.0; 3],
        force: [[0.0; 3]; 3],
    };
    for (v, row) in delta_at.iter().enumerate() {
        let (w1, w2) = ((v + 1) % 3, (v + 2) % 3);
        let (pv, rv) = (throat.p[v], throat.r[v]);
        let e1 = unit("edge", sub(throat.p[w1], pv))?;
        let e2 = unit("edge", sub(throat.p[w2], pv))?;
        let (d1, d2) = (row[w1], row[w2]);
        if d1 + d2 < angle(e1, e2) {
            // In-plane unit normals to each edge, pointing into the face angle at v.
            let f1 = unit("edge normal", sub(e2, scale(dot(e2, e1), e1)))?;
            let f2 = unit("edge normal", sub(e1, scale(dot(e1, e2), e2)))?;
            let a1 = add(pv, scale(rv, add(scale(cos(d1), e1), scale(sin(d1), f1))));
            let a2 = add(pv, scale(rv, add(scale(cos(d2), e2), scale(sin(d2), f2))));
            let c = m.contact[v];
            out.area[v] = 0.5 * norm(cross(sub(a1, c), sub(a2, c)));
        }
        let dir = unit("P_v → Q", sub(m.q, pv))?;
        out.force[v] = scale(suction * out.area[v], dir);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn regular() -> Throat {
        let s3 = 3f64.sqrt();
        Throat::new(
            [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, s3, 0.0]],
            [1.0; 3],
            [1.0, s3 / 3.0, (8.0f64 / 3.0).sqrt()],
        )
        .unwrap()
    }

    #[test]
    fn gladkikh_bad_input_is_a_typed_error() {
        let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.7, 0.0]];
        let up = [1.0, 0.5, 1.0];
        assert!(matches!(
            Throat::new([[f64::NAN, 0.0, 0.0], p[1], p[2]], [1.0; 3], up),
            Err(MeniscusError::NonFinite { .. })
        ));
        assert_eq!(
            Throat::new(p, [1.0, 0.0, 1.0], up),
            Err(MeniscusError::InvalidRadius(0.0))
        );
        assert_eq!(
            Throat::new([p[0], p[1], [4.0, 0.0, 0.0]], [1.0; 3], up),
            Err(MeniscusError::DegenerateFace)
        );
        assert_eq!(
            Throat::new([p[0], p[0], p[2]], [1.0; 3], up),
            Err(MeniscusError::DegenerateFace)
        );
        assert_eq!(
            Throat::new(p, [1.0; 3], [0.5, 0.5, 0.0]),
            Err(MeniscusError::SideInFacePlane)
        );
        let t = regular();
        assert_eq!(
            meniscus(&t, 0.0, 0.1),
            Err(MeniscusError::InvalidMeniscusRadius(0.0))
        );
        assert_eq!(
            meniscus(&t, -1.0, 0.1),
            Err(MeniscusError::InvalidMeniscusRadius(-1.0))
        );
        assert!(matches!(
            meniscus(&t, 0.2, f64::NAN),
            Err(MeniscusError::InvalidContactAngle(_))
        ));
        assert!(matches!(
            meniscus(&t, 0.2, 0.5 * PI),
            Err(MeniscusError::InvalidContactAngle(_))
        ));
        assert_eq!(
            r_men_of_pressure(0.0, 2.0, 1.0),
            Err(MeniscusError::NotSuction(0.0))
        );
        assert!(pressure_of_r_men(0.2, 0.0, 1.0).is_err());
        let m = meniscus(&t, 0.2, 0.1).unwrap().unwrap();
        assert_eq!(
            i2_touches(&m, 3, [0.0, 0.0, 1.0], 0.3),
            Err(MeniscusError::InvalidVertex(3))
        );
        assert!(matches!(
            i2_touches(&m, 0, [0.0; 3], 0.3),
            Err(MeniscusError::InvalidDirection { .. })
        ));
        assert!(i4_touches(&m, [0.0; 3], -1.0).is_err());
        let mut d = [[0.3; 3]; 3];
        d[1][2] = -0.1;
        assert_eq!(
            meniscus_forces(&t, &m, &d, 1.0),
            Err(MeniscusError::InvalidFillingAngle(-0.1))
        );
        assert!(meniscus_forces(&t, &m, &[[0.3; 3]; 3], f64::INFINITY).is_err());
        assert!(meniscus_volume(0.1, [0.1, f64::NAN, 0.1], 0.07).is_err());
        assert!(meniscus_volume(0.1, [0.1, -0.1, 0.1], 0.07).is_err());
    }

    #[test]
    fn gladkikh_below_entry_there_is_no_meniscus() {
        let t = regular();
        // Entry 0.15521 (liquid_model.md §4): just below, h_O² < 0.
        assert_eq!(meniscus(&t, 0.155, 5f64.to_radians()).unwrap(), None);
        assert!(meniscus(&t, 0.1553, 5f64.to_radians()).unwrap().is_some());
    }

    #[test]
    fn gladkikh_scan_finds_the_first_rise_only() {
        // Two roots, 0.3 and 0.7: the first one is reported.
        let f = |x: f64| -(x - 0.3) * (x - 0.7) * (x - 2.0);
        let x = first_rise(|x| -f(x), 0.0, 1.0).unwrap().unwrap();
        assert!((x - 0.3).abs() < 1e-14, "{x}");
        assert_eq!(first_rise(|_| -1.0, 0.0, 1.0).unwrap(), None);
        assert_eq!(first_rise(|_| 1.0, 0.25, 1.0).unwrap(), Some(0.25));
    }
}
