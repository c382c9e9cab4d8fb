//! `trajectory.csv`: one row per step, `t,x,y,psi,u,v,r,w1..wn`, then for robots whose wheels
//! turn the steering angles `beta1..betak` (rad), and for runs that track a reference
//! `x_d,y_d,psi_d,e_x,e_y,e_psi` (empty where a row has no reference).

use std::io::{self, Write};

use wmr_model::kinematics::{Pose, Trajectory, pose_error as error};

/// The header: state, applied twist, then one column per wheel (rad/s) and one per steered
/// wheel (rad).
pub fn header(wheel_count: usize, steer_count: usize) -> String {
    let mut h = String::from("t,x,y,psi,u,v,r");
    for i in 1..=wheel_count {
        h.push_str(&format!(",w{i}"));
    }
    for i in 1..=steer_count {
        h.push_str(&format!(",beta{i}"));
    }
    h
}

/// Writes the trajectory. Numbers are printed in Rust's shortest round-trip form, so reading
/// the CSV back gives the simulated values bit for bit.
pub fn write(out: &mut dyn Write, traj: &Trajectory, reference: Option<&[Pose]>) -> io::Result<()> {
    let mut head = header(traj.wheel_count, traj.steer_count);
    if reference.is_some() {
        head.push_str(",x_d,y_d,psi_d,e_x,e_y,e_psi");
    }
    writeln!(out, "{head}")?;
    for k in 0..traj.len() {
        let p = traj.pose[k];
        let z = traj.twist[k];
        write!(
            out,
            "{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            traj.t[k], p.x, p.y, p.psi, z.u, z.v, z.r
        )?;
        for w in traj.wheel_speeds_at(k) {
            write!(out, ",{w:?}")?;
        }
        for b in traj.steering_at(k) {
            write!(out, ",{b:?}")?;
        }
        if let Some(r) = reference {
            let d = r[k];
            if d.is_finite() {
                let e = error(d, p);
                write!(
                    out,
                    ",{:?},{:?},{:?},{:?},{:?},{:?}",
                    d.x, d.y, d.psi, e.x, e.y, e.z
                )?;
            } else {
                write!(out, ",,,,,,")?;
            }
        }
        writeln!(out)?;
    }
    Ok(())
}
