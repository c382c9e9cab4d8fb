//! The wheel model against closed forms: the lecture's differential drive, mecanum, omni and
//! a wheel by hand, and the refusals.

use super::*;
use std::f64::consts::FRAC_PI_4;

fn wheel(radius: f64, mount: f64, x: f64, y: f64, roller: f64) -> Wheel {
    Wheel::new("w", radius, x, y, mount, roller)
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
            // A 90-degree omni wheel: rollers along its rim (phi = 0), free sideways.
            .with_kind(WheelType::Swedish)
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
    let e =
        WheelModel::new(vec![wheel(0.1, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2)]).unwrap_err();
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
