//! The generalized wheel model (lecture eq. 2) and the matrices built from it.
//!
//! Each wheel contributes one row of A, the map from body twist to that wheel's angular speed:
//!
//! omega_i = (1/a_i) [1, tan(phi_i)] R(theta_Bi)^T [[1, 0, -d_yi], [0, 1, d_xi]] zeta
//!
//! (the lecture writes the rotation [cos sin; -sin cos], which is R(theta)^T). W, the map from
//! wheel speeds back to body twist, is the pseudo-inverse of A for wheels that only roll (any
//! radii), and with the no-slip rows of fixed and steerable wheels the least-squares solution
//! stated at `w_at`. Every robot preset is a list of wheels fed through this one model; no
//! preset has a formula of its own.

use nalgebra::{DMatrix, DVector};

use super::Twist;

/// Campion et al.'s four wheel types, each a set of constraints on the body twist.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WheelType {
    /// Fixed standard wheel: rolls along its plane, never sideways (a rolling and a no-slip
    /// constraint).
    Fixed,
    /// Steerable standard wheel: a fixed wheel turned about a vertical axis through its centre;
    /// its constraints follow its current steering angle.
    Steerable,
    /// Castor (off-centred orientable wheel): the contact point trails the steering axis (the
    /// wheel's position) by `offset` metres. It constrains nothing: its steering angle and speed
    /// follow from the body's motion.
    Castor { offset: f64 },
    /// Swedish wheel (mecanum, omni): free rollers at the roller angle, so it only rolls.
    Swedish,
}

impl WheelType {
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Steerable => "steerable",
            Self::Castor { .. } => "castor",
            Self::Swedish => "swedish",
        }
    }

    /// The wheel turns about a vertical axis (its angle is part of the robot's state).
    pub fn is_steered(self) -> bool {
        matches!(self, Self::Steerable | Self::Castor { .. })
    }

    /// The wheel cannot slide sideways: it gives a no-slip row of C1.
    pub fn has_no_slip(self) -> bool {
        matches!(self, Self::Fixed | Self::Steerable)
    }
}

/// One wheel, in the body frame B. Angles in radians.
#[derive(Clone, Debug, PartialEq)]
pub struct Wheel {
    /// Human-readable name ("left", "front-left", "w3"), used in tables and CSV legends.
    pub name: String,
    /// Radius a_i in metres.
    pub radius: f64,
    /// Mounting angle theta_Bi from B's x axis to the wheel frame's x axis (its rolling
    /// direction); for a steerable wheel or a castor, its initial steering angle.
    pub mount_angle: f64,
    /// Position (d_xi, d_yi) of the wheel centre in B (a castor's steering axis), metres.
    pub x: f64,
    pub y: f64,
    /// Roller angle phi_i between the roller axis and the wheel frame's x axis: 0 for a fixed
    /// or a 90-degree omni wheel, +-45 degrees for mecanum wheels.
    pub roller_angle: f64,
    pub kind: WheelType,
    /// A motor turns it: its speed is an input. An undriven wheel rolls freely and its speed
    /// is an output.
    pub driven: bool,
}

impl Wheel {
    /// A driven wheel of the type the old files meant: Swedish with a non-zero roller angle,
    /// fixed otherwise.
    pub fn new(
        name: impl Into<String>,
        radius: f64,
        x: f64,
        y: f64,
        mount: f64,
        roller: f64,
    ) -> Self {
        Self {
            name: name.into(),
            radius,
            mount_angle: mount,
            x,
            y,
            roller_angle: roller,
            kind: if roller == 0.0 {
                WheelType::Fixed
            } else {
                WheelType::Swedish
            },
            driven: true,
        }
    }

    pub fn with_kind(mut self, kind: WheelType) -> Self {
        self.kind = kind;
        self
    }

    pub fn undriven(mut self) -> Self {
        self.driven = false;
        self
    }

    /// The wheel's row of A at its mounting angle: omega_i = row . (u, v, r).
    pub fn row(&self) -> [f64; 3] {
        self.row_at(self.mount_angle)
    }

    /// The row of A with the wheel turned to `angle` (its rolling direction in B).
    pub fn row_at(&self, angle: f64) -> [f64; 3] {
        let [p, q, r] = self.rolling_row_at(angle);
        [p / self.radius, q / self.radius, r / self.radius]
    }

    /// The rolling constraint in m/s at `angle`: a_i omega_i = row . zeta, A's row times a_i.
    pub fn rolling_row_at(&self, angle: f64) -> [f64; 3] {
        let (s, c) = angle.sin_cos();
        let t = self.roller_angle.tan();
        // [1, tan phi] * [[c, s], [-s, c]]
        let p = c - t * s;
        let q = s + t * c;
        // ... * [[1, 0, -dy], [0, 1, dx]]
        [p, q, -self.y * p + self.x * q]
    }

    /// The no-slip row at `angle`: the sideways speed of the wheel centre, n . v = row . zeta
    /// with n = (-sin, cos) across the wheel plane (m/s per unit twist). Fixed and steerable
    /// wheels hold it at zero.
    pub fn no_slip_row_at(&self, angle: f64) -> [f64; 3] {
        let (s, c) = angle.sin_cos();
        [-s, c, self.x * c + self.y * s]
    }

    /// A castor's steering rate at `angle` under `twist`: the contact point, `offset` behind the
    /// axis, does not slide sideways, so n . v_axis = offset (r + beta_dot).
    pub fn castor_rate(&self, angle: f64, twist: Twist) -> f64 {
        let WheelType::Castor { offset } = self.kind else {
            return 0.0;
        };
        let n = self.no_slip_row_at(angle);
        (n[0] * twist.u + n[1] * twist.v + n[2] * twist.r) / offset - twist.r
    }
}

/// Why a wheel list cannot make a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WheelModelError {
    #[error("a robot needs at least one wheel")]
    NoWheels,
    #[error("wheel[{index}] ({name}): {what}")]
    BadWheel {
        /// The wheel's place in the list, from 0 (as the key `robot.wheel[0]` numbers it).
        index: usize,
        name: String,
        what: String,
    },
    #[error(
        "the wheels' matrix A has rank 0: no wheel speed moves the robot (check the roller and mounting angles)"
    )]
    RankZero,
    #[error("no wheel is driven: at least one wheel needs a motor (driven = true)")]
    NoDrivenWheel,
}

/// Zeroes the floating-point noise that the closed forms do not have: entries below 1e-14 of
/// the matrix's largest (cos 90 deg is 6e-17, not 0).
fn clean(m: &mut DMatrix<f64>) {
    let max = m.amax();
    m.iter_mut().for_each(|x| {
        if x.abs() <= 1e-14 * max {
            *x = 0.0;
        }
    });
}

/// The Moore-Penrose pseudo-inverse of A. When A has full row or column rank it is taken from
/// the normal equations, A^T (A A^T)^-1 or (A^T A)^-1 A^T, whose small symmetric inverses keep
/// the symmetry of a symmetric robot exactly (equal wheel speeds on a differential drive give
/// r = 0, not 1e-17, so a straight line stays straight); a rank-deficient A goes through the SVD.
fn pseudo_inverse(
    a: &DMatrix<f64>,
    svd: nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    rank: usize,
    tol: f64,
) -> Option<DMatrix<f64>> {
    let at = a.transpose();
    if rank == a.nrows()
        && let Some(inv) = (a * &at).try_inverse()
    {
        return Some(&at * inv);
    }
    if rank == 3
        && let Some(inv) = (&at * a).try_inverse()
    {
        return Some(inv * &at);
    }
    svd.pseudo_inverse(tol).ok()
}

/// For each stacked constraint row, the wheel it belongs to and whether it is that (driven)
/// wheel's rolling (true) or its no-slip row (false).
type RowOwners = Vec<(usize, bool)>;

/// The constraint rows of a set of wheels at given angles, all in wheel-speed units (rad/s
/// per unit twist), times one common radius `a_ref` (the largest of the wheels that give rows;
/// a castor gives none): the driven wheels' rows of A (omega_i = A_i zeta) and the no-slip
/// rows of fixed and steerable wheels divided by their radius (C1_i zeta / a_i = 0: the wheel
/// speed that would roll the sideways slip away). Row i is `(a_ref / a_i)` times the wheel's
/// constraint in m/s, so with equal radii the rows are the m/s constraints themselves, bit for
/// bit; the common factor changes no solution (W is scaled back by `a_ref`). Also, for each
/// row, the wheel it belongs to, and `a_ref`.
fn stacked_rows(wheels: &[Wheel], angles: &[f64]) -> (DMatrix<f64>, RowOwners, f64) {
    let a_ref = wheels
        .iter()
        .filter(|w| w.driven || w.kind.has_no_slip())
        .map(|w| w.radius)
        .fold(0.0, f64::max);
    let mut rows: Vec<[f64; 3]> = Vec::with_capacity(2 * wheels.len());
    let mut owner = Vec::with_capacity(2 * wheels.len());
    for (i, (w, &angle)) in wheels.iter().zip(angles).enumerate() {
        let scale = a_ref / w.radius;
        let scaled = |r: [f64; 3]| r.map(|v| v * scale);
        if w.driven {
            rows.push(scaled(w.rolling_row_at(angle)));
            owner.push((i, true));
        }
        if w.kind.has_no_slip() {
            rows.push(scaled(w.no_slip_row_at(angle)));
            owner.push((i, false));
        }
    }
    let m = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j]);
    (m, owner, a_ref)
}

/// The rank of `m` to the tolerance of its size and largest singular value.
pub(super) fn rank_of(m: &DMatrix<f64>) -> usize {
    let max = m.amax();
    // nalgebra's SVD does not return on non-finite entries; scaling keeps huge ones finite.
    if m.nrows() == 0 || !max.is_finite() || max == 0.0 {
        return 0;
    }
    let svd = (m / max).svd(false, false);
    let sigma_max = svd.singular_values.max();
    let tol = (m.nrows().max(3) as f64) * sigma_max * f64::EPSILON;
    if sigma_max > 0.0 { svd.rank(tol) } else { 0 }
}

/// W at `angles`: the body twist from the wheels' speeds (3 x n; undriven wheels' columns are
/// zero), by least squares over [`stacked_rows`], the stacked rows themselves and their
/// common radius.
///
/// The problem solved: zeta minimising sum over driven wheels of (A_i zeta - omega_i)^2 plus
/// sum over fixed and steerable wheels of (C1_i zeta / a_i)^2, the smallest such zeta when
/// several do: every constraint in the same unit, rad/s of the wheel it belongs to. Without
/// no-slip rows (mecanum, omni, any radii) that is W = pinv(A) of the driven wheels (of A
/// itself when every wheel is driven), the lecture's definition. The no-slip rows are weighted,
/// not hard constraints: a skid-steered robot (four fixed wheels) can only turn by sliding
/// sideways, and steering angles that miss a common centre of rotation leave no twist that
/// meets them all; hard constraints would stop such a robot, or make the twist jump as the
/// angles pass through a consistent set. Where the constraints can all hold (a differential
/// drive of any radii, a car at Ackermann angles) the weighted and the constrained problems
/// have the same exact solution.
fn w_at(wheels: &[Wheel], angles: &[f64]) -> Option<(DMatrix<f64>, DMatrix<f64>, RowOwners, f64)> {
    let (m, owner, a_ref) = stacked_rows(wheels, angles);
    // nalgebra's SVD does not return on non-finite entries.
    if m.nrows() == 0 || !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    let svd = m.clone().svd(true, true);
    let sigma_max = svd.singular_values.max();
    if sigma_max <= 0.0 {
        return None;
    }
    let tol = (m.nrows().max(3) as f64) * sigma_max * f64::EPSILON;
    let rank = svd.rank(tol);
    let pinv = pseudo_inverse(&m, svd, rank, tol)?;
    let mut w = DMatrix::zeros(3, wheels.len());
    for (row, &(i, rolling)) in owner.iter().enumerate() {
        if rolling {
            for k in 0..3 {
                w[(k, i)] = pinv[(k, row)] * a_ref;
            }
        }
    }
    clean(&mut w);
    Some((w, m, owner, a_ref))
}

/// A body twist that wheel speeds and steering angles allow, and what it leaves unmet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solved {
    pub twist: Twist,
    /// The residual of the constraints (m/s): how fast the wheels must slip for the inputs to
    /// hold together; zero when they are consistent.
    pub slip: f64,
}

/// A, W and their ranks for a set of wheels at their mounting (initial steering) angles.
#[derive(Clone, Debug)]
pub struct WheelModel {
    pub wheels: Vec<Wheel>,
    /// n x 3: wheel angular speeds from body twist, omega = A zeta (a driven wheel's input, an
    /// undriven wheel's output).
    pub a: DMatrix<f64>,
    /// 3 x n: body twist from wheel speeds, zeta = W omega: the least-squares solution of the
    /// driven wheels' rolling and the fixed and steerable wheels' no-slip constraints, all in
    /// rad/s of their wheel (the problem is stated at `w_at`). For wheels that only roll, of
    /// any radii, W = pinv(A) exactly as the lecture defines it. Undriven wheels' columns are
    /// zero.
    pub w: DMatrix<f64>,
    /// C1: the no-slip rows of the fixed and steerable wheels (sideways speed of each wheel
    /// centre, m/s per unit twist), in wheel order.
    pub c1: DMatrix<f64>,
    /// Rank of W: 3 means every body twist can be produced (omnidirectional).
    pub rank: usize,
}

impl WheelModel {
    pub fn new(wheels: Vec<Wheel>) -> Result<Self, WheelModelError> {
        if wheels.is_empty() {
            return Err(WheelModelError::NoWheels);
        }
        for (i, wh) in wheels.iter().enumerate() {
            let bad = |what: &str| WheelModelError::BadWheel {
                index: i,
                name: wh.name.clone(),
                what: what.to_string(),
            };
            if !(wh.radius.is_finite() && wh.radius > 0.0) {
                return Err(bad("radius must be a positive finite number of metres"));
            }
            if !(wh.x.is_finite() && wh.y.is_finite() && wh.mount_angle.is_finite()) {
                return Err(bad("position and mounting angle must be finite"));
            }
            if !(wh.roller_angle.is_finite() && wh.roller_angle.cos().abs() > 1e-9) {
                return Err(bad(
                    "roller angle must be finite and not +-90 degrees (tan(phi) would be infinite)",
                ));
            }
            if wh.roller_angle != 0.0 && wh.kind != WheelType::Swedish {
                return Err(bad("only a swedish wheel has rollers (roller_angle_deg)"));
            }
            if let WheelType::Castor { offset } = wh.kind
                && !(offset.is_finite() && offset > 0.0)
            {
                return Err(bad(
                    "a castor's offset must be a positive finite number of metres",
                ));
            }
        }
        if !wheels.iter().any(|w| w.driven) {
            return Err(WheelModelError::NoDrivenWheel);
        }
        let n = wheels.len();
        let mut a = DMatrix::from_fn(n, 3, |i, j| wheels[i].row()[j]);
        if let Some(i) = (0..n).find(|&i| wheels[i].row().iter().any(|v| !v.is_finite())) {
            return Err(WheelModelError::BadWheel {
                index: i,
                name: wheels[i].name.clone(),
                what: "its row of A is not finite: the radius is too small or the position too far for f64".into(),
            });
        }
        clean(&mut a);
        let angles: Vec<f64> = wheels.iter().map(|w| w.mount_angle).collect();
        let (w, _, _, _) = w_at(&wheels, &angles).ok_or(WheelModelError::RankZero)?;
        let rank = rank_of(&w);
        if rank == 0 {
            return Err(WheelModelError::RankZero);
        }
        let c1 = Self::c1_at(&wheels, &angles);
        Ok(Self {
            wheels,
            a,
            w,
            c1,
            rank,
        })
    }

    /// C1 with the wheels at `angles` (one per wheel).
    fn c1_at(wheels: &[Wheel], angles: &[f64]) -> DMatrix<f64> {
        let rows: Vec<[f64; 3]> = wheels
            .iter()
            .zip(angles)
            .filter(|(w, _)| w.kind.has_no_slip())
            .map(|(w, &angle)| w.no_slip_row_at(angle))
            .collect();
        let mut m = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j]);
        if !rows.is_empty() {
            clean(&mut m);
        }
        m
    }

    /// The wheels' rolling directions at their mounting angles (the state of a robot that has
    /// not steered yet).
    pub fn mount_angles(&self) -> Vec<f64> {
        self.wheels.iter().map(|w| w.mount_angle).collect()
    }

    /// Any wheel turns about a vertical axis, so A, W and C1 change with its angle.
    pub fn is_steered(&self) -> bool {
        self.wheels.iter().any(|w| w.kind.is_steered())
    }

    /// The twist that `omega` (one speed per wheel; undriven wheels' entries are ignored) and
    /// the wheel angles `angles` allow, with the residual slip.
    pub fn solve_at(&self, angles: &[f64], omega: &[f64]) -> Solved {
        let Some((w, m, owner, a_ref)) = w_at(&self.wheels, angles) else {
            // Non-finite angles (a diverging input): the pose check reports it.
            return Solved {
                twist: Twist::new(f64::NAN, f64::NAN, f64::NAN),
                slip: f64::NAN,
            };
        };
        let z = &w * DVector::from_column_slice(omega);
        let twist = Twist::new(z[0], z[1], z[2]);
        // Row `row` is a constraint in m/s times a_ref / a_i: the residual back in m/s.
        let achieved = &m * &z;
        let slip = owner
            .iter()
            .enumerate()
            .map(|(row, &(i, rolling))| {
                let want = if rolling { a_ref * omega[i] } else { 0.0 };
                ((achieved[row] - want) * (self.wheels[i].radius / a_ref)).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        Solved { twist, slip }
    }

    /// omega = A(angles) zeta: every wheel's speed for `twist` with the wheels at `angles`.
    pub fn wheels_from_twist_at(&self, angles: &[f64], twist: Twist) -> Vec<f64> {
        self.wheels
            .iter()
            .zip(angles)
            .map(|(w, &angle)| {
                let r = w.row_at(angle);
                r[0] * twist.u + r[1] * twist.v + r[2] * twist.r
            })
            .collect()
    }

    /// The no-slip rows, at their mounting angles, of the wheels of type `kind` (C1f for
    /// fixed wheels, C1s for steerable ones).
    pub fn no_slip_rows_of(&self, kind: WheelType) -> DMatrix<f64> {
        let rows: Vec<[f64; 3]> = self
            .wheels
            .iter()
            .filter(|w| w.kind == kind)
            .map(|w| w.no_slip_row_at(w.mount_angle))
            .collect();
        DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j])
    }

    /// C1 at `angles`, for the mobility analysis.
    pub fn c1_rows_at(&self, angles: &[f64]) -> DMatrix<f64> {
        Self::c1_at(&self.wheels, angles)
    }

    pub fn len(&self) -> usize {
        self.wheels.len()
    }

    pub fn is_empty(&self) -> bool {
        self.wheels.is_empty()
    }

    pub fn omnidirectional(&self) -> bool {
        self.rank == 3
    }

    /// zeta = W omega.
    pub fn twist_from_wheels(&self, omega: &[f64]) -> Twist {
        let z = &self.w * DVector::from_column_slice(omega);
        Twist::new(z[0], z[1], z[2])
    }

    /// omega = A zeta.
    pub fn wheels_from_twist(&self, twist: Twist) -> Vec<f64> {
        let om = &self.a * DVector::from_column_slice(&[twist.u, twist.v, twist.r]);
        om.iter().copied().collect()
    }

    /// The part of `twist` these wheels cannot produce (zero for a feasible twist): the
    /// residual of projecting it onto the row space of A.
    pub fn infeasible_part(&self, twist: Twist) -> Twist {
        let back = self.twist_from_wheels(&self.wheels_from_twist(twist));
        Twist::new(twist.u - back.u, twist.v - back.v, twist.r - back.r)
    }

    /// Rows of a matrix as nested vectors, for JSON.
    pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    }
}

#[cfg(test)]
mod tests;
