//! W against independent solutions (issue 29): for wheels that only roll, of unequal radii, A
//! is the lecture's eq. 2 built here by hand and W its Moore-Penrose pseudo-inverse, computed
//! here from the normal equations (never the code under test's pinv); a differential drive of
//! unequal radii against the constrained least-squares solution (no-slip rows as hard
//! constraints, solved on their null space); a skid-steered robot, whose constraints cannot
//! all hold, against the weighted least-squares problem the model documents (every row in
//! rad/s of its wheel: A_i for rolling, C1_i / a_i for no-slip), solved here independently.

use wmr_app::kinematics::wheel::WheelType;
use wmr_app::kinematics::{Robot, Twist, Wheel, WheelModel};

type M = Vec<Vec<f64>>;

fn matmul(a: &M, b: &M) -> M {
    let (n, k, m) = (a.len(), b.len(), b[0].len());
    (0..n)
        .map(|i| {
            (0..m)
                .map(|j| (0..k).map(|l| a[i][l] * b[l][j]).sum())
                .collect()
        })
        .collect()
}

fn transpose(a: &M) -> M {
    (0..a[0].len())
        .map(|j| a.iter().map(|r| r[j]).collect())
        .collect()
}

/// The inverse of a 2 x 2 or 3 x 3 matrix by its adjugate.
fn inverse(a: &M) -> M {
    match a.len() {
        2 => {
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            vec![
                vec![a[1][1] / det, -a[0][1] / det],
                vec![-a[1][0] / det, a[0][0] / det],
            ]
        }
        3 => {
            let c = |i: usize, j: usize| {
                let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
                let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
                a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]
            };
            let det: f64 = (0..3).map(|j| a[0][j] * c(0, j)).sum();
            (0..3)
                .map(|i| (0..3).map(|j| c(j, i) / det).collect())
                .collect()
        }
        n => panic!("no inverse for {n} x {n} here"),
    }
}

/// pinv of a matrix of full column rank: (M^T M)^-1 M^T.
fn pinv_columns(m: &M) -> M {
    let mt = transpose(m);
    matmul(&inverse(&matmul(&mt, m)), &mt)
}

/// The lecture's eq. 2, factor by factor: [1/a, tan(phi)/a] [[c, s], [-s, c]] [[1, 0, -dy],
/// [0, 1, dx]].
fn eq2_row(a: f64, theta: f64, dx: f64, dy: f64, phi: f64) -> Vec<f64> {
    let first = vec![vec![1.0 / a, phi.tan() / a]];
    let rot = vec![
        vec![theta.cos(), theta.sin()],
        vec![-theta.sin(), theta.cos()],
    ];
    let lever = vec![vec![1.0, 0.0, -dy], vec![0.0, 1.0, dx]];
    matmul(&matmul(&first, &rot), &lever).remove(0)
}

fn assert_close(got: &M, want: &M, tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: rows");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.len(), w.len(), "{what}: columns of row {i}");
        for (j, (x, y)) in g.iter().zip(w).enumerate() {
            assert!(
                (x - y).abs() <= tol,
                "{what}[{i}][{j}] = {x}, independent {y} (difference {:e})\n got {got:?}\nwant {want:?}",
                (x - y).abs()
            );
        }
    }
}

/// The irregular four-wheel omni robot of issue 29: radii 0.05, 0.06, 0.05, 0.055, wheels at
/// irregular positions and mounting angles, two with rollers at 90 deg to the rim (phi = 0)
/// and two mecanum-like (phi = 30 and -40 deg).
fn irregular_omni() -> Vec<(f64, f64, f64, f64, f64)> {
    // (radius, mount deg, x, y, roller deg)
    vec![
        (0.05, 90.0, 0.21, 0.02, 0.0),
        (0.06, 185.0, -0.03, 0.18, 30.0),
        (0.05, 260.0, -0.19, -0.04, 0.0),
        (0.055, 10.0, 0.05, -0.23, -40.0),
    ]
}

#[test]
fn irregular_omni_w_is_pinv_of_eq2() {
    let spec = irregular_omni();
    let wheels: Vec<Wheel> = spec
        .iter()
        .enumerate()
        .map(|(i, &(a, th, x, y, phi))| {
            Wheel::new(format!("w{i}"), a, x, y, th.to_radians(), phi.to_radians())
                .with_kind(WheelType::Swedish)
        })
        .collect();
    let model = WheelModel::new(wheels).unwrap();
    let a: M = spec
        .iter()
        .map(|&(r, th, x, y, phi)| eq2_row(r, th.to_radians(), x, y, phi.to_radians()))
        .collect();
    assert_close(&WheelModel::rows(&model.a), &a, 1e-12, "A");
    let w = pinv_columns(&a);
    assert_close(&WheelModel::rows(&model.w), &w, 1e-12, "W");
    // The old radius weighting was 5.7e-3 off here; make sure the robot really is irregular
    // enough to tell: W with every row scaled to m/s (a_i A_i) differs from pinv(A).
    let scaled: M = a
        .iter()
        .zip(&spec)
        .map(|(row, s)| row.iter().map(|v| v * s.0).collect())
        .collect();
    let old: M = pinv_columns(&scaled)
        .iter()
        .map(|row| row.iter().zip(&spec).map(|(v, s)| v * s.0).collect())
        .collect();
    let gap = old
        .iter()
        .flatten()
        .zip(w.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-4, "the radius-weighted W is only {gap:e} away");
    // And W A = I (full column rank): every body twist comes back.
    let wa = matmul(&WheelModel::rows(&model.w), &a);
    let id: M = (0..3)
        .map(|i| (0..3).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    assert_close(&wa, &id, 1e-12, "W A");
}

#[test]
fn unequal_radius_differential_drive_is_the_constrained_solution() {
    // Left wheel (radius a1) at y = +d, right (a2) at y = -d; both fixed and driven, so each
    // has a no-slip row C1_i = [0, 1, 0]. As hard constraints C1 zeta = 0 they leave the
    // null space N = [e_u, e_r]; the constrained least-squares twist is N (A N)^-1 omega.
    let (a1, a2, d) = (0.05, 0.065, 0.17);
    let model = WheelModel::new(vec![
        Wheel::new("left", a1, 0.0, d, 0.0, 0.0),
        Wheel::new("right", a2, 0.0, -d, 0.0, 0.0),
    ])
    .unwrap();
    let a: M = vec![
        eq2_row(a1, 0.0, 0.0, d, 0.0),
        eq2_row(a2, 0.0, 0.0, -d, 0.0),
    ];
    assert_close(&WheelModel::rows(&model.a), &a, 1e-12, "A");
    let n: M = vec![vec![1.0, 0.0], vec![0.0, 0.0], vec![0.0, 1.0]];
    let constrained = matmul(&n, &inverse(&matmul(&a, &n)));
    assert_close(&WheelModel::rows(&model.w), &constrained, 1e-12, "W");
    // The closed form: u = (a1 w1 + a2 w2) / 2, r = (a2 w2 - a1 w1) / (2 d).
    let closed: M = vec![
        vec![a1 / 2.0, a2 / 2.0],
        vec![0.0, 0.0],
        vec![-a1 / (2.0 * d), a2 / (2.0 * d)],
    ];
    assert_close(
        &WheelModel::rows(&model.w),
        &closed,
        1e-15,
        "W (closed form)",
    );
    // Consistent constraints: no slip, and the same W as pinv(A) (rank 2, A^T (A A^T)^-1).
    let at = transpose(&a);
    let pinv = matmul(&at, &inverse(&matmul(&a, &at)));
    assert_close(&WheelModel::rows(&model.w), &pinv, 1e-12, "W = pinv(A)");
    let solved = model.solve_at(&model.mount_angles(), &[3.0, 5.0]);
    assert!(solved.slip < 1e-15, "slip {}", solved.slip);
    let t = solved.twist;
    assert!((t.u - (a1 * 3.0 + a2 * 5.0) / 2.0).abs() < 1e-15, "{t:?}");
    // The preset with equal radii is unchanged: the lecture's W, digit for digit.
    let lecture = Robot::differential(0.05, 0.1).unwrap();
    let w = &lecture.wheels.as_ref().unwrap().w;
    assert_eq!(w[(0, 0)], w[(0, 1)]);
    assert_eq!(w[(2, 0)], -w[(2, 1)]);
    assert_eq!(
        lecture.wheels.unwrap().twist_from_wheels(&[0.4, 0.4]).r,
        0.0
    );
}

#[test]
fn skid_steer_solves_the_documented_weighted_problem() {
    // Four fixed driven wheels at (+-l, +-d), radii all different. Turning needs sideways
    // slip, so the constraints cannot all hold: the model minimises the sum of (A_i zeta -
    // omega_i)^2 over rolling rows and (C1_i zeta / a_i)^2 over no-slip rows.
    let (l, d) = (0.2, 0.15);
    let spec = [(0.05, l, d), (0.06, l, -d), (0.045, -l, d), (0.055, -l, -d)];
    let wheels: Vec<Wheel> = spec
        .iter()
        .enumerate()
        .map(|(i, &(a, x, y))| Wheel::new(format!("w{i}"), a, x, y, 0.0, 0.0))
        .collect();
    let model = WheelModel::new(wheels).unwrap();
    // The stacked rows, in rad/s of each wheel; the no-slip row of a wheel at angle 0 is the
    // sideways speed of its centre, [0, 1, x].
    let mut rows: M = spec
        .iter()
        .map(|&(a, x, y)| eq2_row(a, 0.0, x, y, 0.0))
        .collect();
    rows.extend(spec.iter().map(|&(a, x, _)| vec![0.0, 1.0 / a, x / a]));
    let full = pinv_columns(&rows);
    // W: the columns of the rolling rows (the no-slip rows' targets are 0).
    let w: M = full.iter().map(|r| r[..4].to_vec()).collect();
    assert_close(&WheelModel::rows(&model.w), &w, 1e-12, "W");
    // A turn in place: the residual the model reports is the m/s slip of that solution.
    let omega = [-4.0, 4.0, -4.0, 4.0];
    let solved = model.solve_at(&model.mount_angles(), &omega);
    let z: Vec<f64> = (0..3)
        .map(|k| (0..4).map(|i| w[k][i] * omega[i]).sum())
        .collect();
    let (t, want) = (solved.twist, Twist::new(z[0], z[1], z[2]));
    assert!(
        (t.u - want.u).abs() < 1e-12
            && (t.v - want.v).abs() < 1e-12
            && (t.r - want.r).abs() < 1e-12,
        "{t:?} vs {want:?}"
    );
    assert!(t.r.abs() > 0.1, "a skid-steered robot turns: {t:?}");
    let slip: f64 = spec
        .iter()
        .zip(&rows)
        .enumerate()
        .map(|(i, (&(a, x, _), row))| {
            let roll: f64 = (0..3).map(|k| row[k] * z[k]).sum::<f64>() - omega[i];
            let side = z[1] + x * z[2];
            (a * roll).powi(2) + side.powi(2)
        })
        .sum::<f64>()
        .sqrt();
    assert!(
        (solved.slip - slip).abs() < 1e-12 && slip > 1e-3,
        "slip {} vs {slip}",
        solved.slip
    );
}
