//! `trajectory.csv`: one row per step, `t,x,y,psi,u,v,r,w1..wn`.

use std::io::{self, Write};

use crate::kinematics::Trajectory;

/// The header: state, applied twist, then one column per wheel (rad/s).
pub fn header(wheel_count: usize) -> String {
    let mut h = String::from("t,x,y,psi,u,v,r");
    for i in 1..=wheel_count {
        h.push_str(&format!(",w{i}"));
    }
    h
}

/// Writes the trajectory. Numbers are printed in Rust's shortest round-trip form, so reading
/// the CSV back gives the simulated values bit for bit.
pub fn write(out: &mut dyn Write, traj: &Trajectory) -> io::Result<()> {
    writeln!(out, "{}", header(traj.wheel_count))?;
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
        writeln!(out)?;
    }
    Ok(())
}
