//! Navigation: following a desired trajectory (inverse kinematics with feedback), trapezoidal
//! motion profiles and pure pursuit. Pure math over poses and twists, like `kinematics`; no
//! files, no drawing.

pub mod drive;
pub mod profile;
pub mod pure_pursuit;
pub mod reference;
pub mod tracking;
