//! The generalized wheel model (lecture eq. 2) and the matrices built from it.
//!
//! Each wheel contributes one row of A, the map from body twist to that wheel's angular speed:
//!
//! omega_i = (1/a_i) [1, tan(phi_i)] R(theta_Bi)^T [[1, 0, -d_yi], [0, 1, d_xi]] zeta
//!
//! (the lecture writes the rotation [cos sin; -sin cos], which is R(theta)^T). W, the map from
//! wheel speeds back to body twist, is the pseudo-inverse of A. Every robot preset is a list of
//! wheels fed through this one model; no preset has a formula of its own.

use nalgebra::{DMatrix, DVector};

use super::Twist;

/// One wheel, in the body frame B. Angles in radians.
#[derive(Clone, Debug, PartialEq)]
pub struct Wheel {
    /// Human-readable name ("left", "front-left", "w3"), used in tables and CSV legends.
    pub name: String,
    /// Radius a_i in metres.
    pub radius: f64,
    /// Mounting angle theta_Bi from B's x axis to the wheel frame's x axis (its rolling direction).
    pub mount_angle: f64,
    /// Position (d_xi, d_yi) of the wheel centre in B, metres.
    pub x: f64,
    pub y: f64,
    /// Roller angle phi_i between the roller axis and the wheel frame's x axis: 0 for a fixed
    /// or a 90-degree omni wheel, +-45 degrees for mecanum wheels.
    pub roller_angle: f64,
}

impl Wheel {
    /// The wheel's row of A: omega_i = row . (u, v, r).
    pub fn row(&self) -> [f64; 3] {
        let (s, c) = self.mount_angle.sin_cos();
        let t = self.roller_angle.tan();
        // [1, tan phi] * [[c, s], [-s, c]]
        let p = c - t * s;
        let q = s + t * c;
        // ... * [[1, 0, -dy], [0, 1, dx]]
        [
            p / self.radius,
            q / self.radius,
            (-self.y * p + self.x * q) / self.radius,
        ]
    }
}

/// Why a wheel list cannot make a robot.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WheelModelError {
    #[error("a robot needs at least one wheel")]
    NoWheels,
    #[error("wheel {index} ({name}): {what}")]
    BadWheel {
        index: usize,
        name: String,
        what: String,
    },
    #[error(
        "the wheels' matrix A has rank 0: no wheel speed moves the robot (check the roller and mounting angles)"
    )]
    RankZero,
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

/// A, W and the rank of A for a set of wheels.
#[derive(Clone, Debug)]
pub struct WheelModel {
    pub wheels: Vec<Wheel>,
    /// n x 3: wheel angular speeds from body twist, omega = A zeta.
    pub a: DMatrix<f64>,
    /// 3 x n: body twist from wheel speeds, zeta = W omega; W = pinv(A).
    pub w: DMatrix<f64>,
    /// Rank of A: 3 means every body twist can be produced (omnidirectional).
    pub rank: usize,
}

impl WheelModel {
    pub fn new(wheels: Vec<Wheel>) -> Result<Self, WheelModelError> {
        if wheels.is_empty() {
            return Err(WheelModelError::NoWheels);
        }
        for (i, wh) in wheels.iter().enumerate() {
            let bad = |what: &str| WheelModelError::BadWheel {
                index: i + 1,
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
        }
        let n = wheels.len();
        let mut a = DMatrix::from_fn(n, 3, |i, j| wheels[i].row()[j]);
        clean(&mut a);
        let svd = a.clone().svd(true, true);
        let sigma_max = svd.singular_values.max();
        let tol = (n.max(3) as f64) * sigma_max * f64::EPSILON;
        let rank = if sigma_max > 0.0 { svd.rank(tol) } else { 0 };
        if rank == 0 {
            return Err(WheelModelError::RankZero);
        }
        let mut w = pseudo_inverse(&a, svd, rank, tol).ok_or(WheelModelError::RankZero)?;
        clean(&mut w);
        Ok(Self { wheels, a, w, rank })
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
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    fn wheel(radius: f64, mount: f64, x: f64, y: f64, roller: f64) -> Wheel {
        Wheel {
            name: "w".into(),
            radius,
            mount_angle: mount,
            x,
            y,
            roller_angle: roller,
        }
    }

    fn assert_matrix(m: &DMatrix<f64>, expected: &[&[f64]], tol: f64) {
        assert_eq!(m.nrows(), expected.len());
        for (i, row) in expected.iter().enumerate() {
            assert_eq!(m.ncols(), row.len());
            for (j, &e) in row.iter().enumerate() {
                assert!(
                    (m[(i, j)] - e).abs() <= tol,
                    "entry ({i},{j}) = {} expected {e}\n{m}",
                    m[(i, j)]
                );
            }
        }
    }

    #[test]
    fn lecture_differential_drive_w() {
        // Lecture 10: wheel 1 left at d_y = +d, wheel 2 right at d_y = -d, no rollers, parallel frames.
        let (a, d) = (0.05, 0.1);
        let m = WheelModel::new(vec![
            wheel(a, 0.0, 0.0, d, 0.0),
            wheel(a, 0.0, 0.0, -d, 0.0),
        ])
        .unwrap();
        assert_matrix(
            &m.a,
            &[&[1.0 / a, 0.0, -d / a], &[1.0 / a, 0.0, d / a]],
            1e-12,
        );
        assert_matrix(
            &m.w,
            &[
                &[a / 2.0, a / 2.0],
                &[0.0, 0.0],
                &[-a / (2.0 * d), a / (2.0 * d)],
            ],
            1e-15,
        );
        // Digit for digit: the lateral row is exactly zero and the yaw row exactly antisymmetric,
        // so equal wheel speeds give r = 0 exactly.
        assert_eq!(m.w[(1, 0)], 0.0);
        assert_eq!(m.w[(1, 1)], 0.0);
        assert_eq!(m.w[(0, 0)], m.w[(0, 1)]);
        assert_eq!(m.w[(2, 0)], -m.w[(2, 1)]);
        assert_eq!(m.twist_from_wheels(&[0.37, 0.37]).r, 0.0);
        // The spiral's a = 0.2, d = 0.5 (where a plain SVD is a few ulps off and asymmetric).
        let m = WheelModel::new(vec![
            wheel(0.2, 0.0, 0.0, 0.5, 0.0),
            wheel(0.2, 0.0, 0.0, -0.5, 0.0),
        ])
        .unwrap();
        assert_eq!(m.w.as_slice(), &[0.1, 0.0, -0.2, 0.1, 0.0, 0.2]);
        assert_eq!(m.rank, 2);
        assert!(!m.omnidirectional());
    }

    #[test]
    fn mecanum_matches_textbook_closed_form() {
        // Wheel order front-left, front-right, rear-left, rear-right; rollers -45, +45, +45, -45
        // deg. Closed form (e.g. Taheri et al. 2015): omega = (1/a) [[1,-1,-(lx+ly)],
        // [1,1,lx+ly], [1,1,-(lx+ly)], [1,-1,lx+ly]] zeta and W = (a/4) [[1,1,1,1],
        // [-1,1,1,-1], [-1,1,-1,1]/(lx+ly)].
        let (a, lx, ly) = (0.05, 0.2, 0.15);
        let m = WheelModel::new(vec![
            wheel(a, 0.0, lx, ly, -FRAC_PI_4),
            wheel(a, 0.0, lx, -ly, FRAC_PI_4),
            wheel(a, 0.0, -lx, ly, FRAC_PI_4),
            wheel(a, 0.0, -lx, -ly, -FRAC_PI_4),
        ])
        .unwrap();
        let k = lx + ly;
        assert_matrix(
            &m.a,
            &[
                &[1.0 / a, -1.0 / a, -k / a],
                &[1.0 / a, 1.0 / a, k / a],
                &[1.0 / a, 1.0 / a, -k / a],
                &[1.0 / a, -1.0 / a, k / a],
            ],
            1e-12,
        );
        let q = a / 4.0;
        assert_matrix(
            &m.w,
            &[
                &[q, q, q, q],
                &[-q, q, q, -q],
                &[-q / k, q / k, -q / k, q / k],
            ],
            1e-14,
        );
        assert_eq!(m.rank, 3);
    }

    #[test]
    fn omni3_matches_closed_form() {
        // Wheels at alpha = 0, 120, 240 deg, distance L, rolling tangentially (theta = alpha +
        // 90 deg): row_i = (1/a) [-sin alpha, cos alpha, L]. Its inverse by hand:
        // W = a [[0, -1/sqrt3, 1/sqrt3], [2/3, -1/3, -1/3], [1/(3L), 1/(3L), 1/(3L)]].
        let (a, l) = (0.04, 0.15);
        let wheels = (0..3)
            .map(|i| {
                let al = (i as f64) * 2.0 * std::f64::consts::PI / 3.0;
                wheel(
                    a,
                    al + std::f64::consts::FRAC_PI_2,
                    l * al.cos(),
                    l * al.sin(),
                    0.0,
                )
            })
            .collect();
        let m = WheelModel::new(wheels).unwrap();
        let s3 = 3f64.sqrt();
        assert_matrix(
            &m.a,
            &[
                &[0.0, 1.0 / a, l / a],
                &[-s3 / 2.0 / a, -0.5 / a, l / a],
                &[s3 / 2.0 / a, -0.5 / a, l / a],
            ],
            1e-12,
        );
        assert_matrix(
            &m.w,
            &[
                &[0.0, -a / s3, a / s3],
                &[2.0 * a / 3.0, -a / 3.0, -a / 3.0],
                &[a / (3.0 * l), a / (3.0 * l), a / (3.0 * l)],
            ],
            1e-14,
        );
        assert!(m.omnidirectional());
    }

    #[test]
    fn custom_wheel_by_hand() {
        // One wheel: a = 0.1, theta = 30 deg, at (0.2, -0.1), phi = 45 deg.
        // [1, tan45] [[cos30, sin30], [-sin30, cos30]] = [c - s, s + c] with c = cos30, s = 0.5
        //   = [0.3660254, 1.3660254]; times [[1, 0, 0.1], [0, 1, 0.2]]
        //   = [0.3660254, 1.3660254, 0.0366025 + 0.2732051 = 0.3098076]; divided by a = 0.1.
        let w = wheel(0.1, 30f64.to_radians(), 0.2, -0.1, 45f64.to_radians());
        let row = w.row();
        let expect = [3.660254037844386, 13.660254037844386, 3.098076211353316];
        for k in 0..3 {
            assert!((row[k] - expect[k]).abs() < 1e-12, "{row:?}");
        }
        let m = WheelModel::new(vec![w]).unwrap();
        assert_eq!(m.rank, 1);
        // pinv of a single row is row^T / |row|^2.
        let n2: f64 = expect.iter().map(|x| x * x).sum();
        for (k, e) in expect.iter().enumerate() {
            assert!((m.w[(k, 0)] - e / n2).abs() < 1e-14);
        }
    }

    #[test]
    fn rank_zero_and_bad_wheels_are_refused() {
        // A wheel whose roller axis is along its own rolling direction would be tan(90 deg).
        let e = WheelModel::new(vec![wheel(0.1, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2)])
            .unwrap_err();
        assert!(matches!(e, WheelModelError::BadWheel { .. }), "{e}");
        assert!(matches!(
            WheelModel::new(vec![]).unwrap_err(),
            WheelModelError::NoWheels
        ));
        assert!(matches!(
            WheelModel::new(vec![wheel(0.0, 0.0, 0.0, 0.0, 0.0)]).unwrap_err(),
            WheelModelError::BadWheel { .. }
        ));
    }

    #[test]
    fn feasibility_of_twists() {
        let m = WheelModel::new(vec![
            wheel(0.1, 0.0, 0.0, 0.2, 0.0),
            wheel(0.1, 0.0, 0.0, -0.2, 0.0),
        ])
        .unwrap();
        let ok = m.infeasible_part(Twist::new(0.3, 0.0, 0.5));
        assert!(ok.to_vec().length() < 1e-12);
        let bad = m.infeasible_part(Twist::new(0.3, 0.2, 0.5));
        assert!((bad.v - 0.2).abs() < 1e-12);
    }
}
