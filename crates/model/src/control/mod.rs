//! Navigation: following a desired trajectory (inverse kinematics with feedback), trapezoidal
//! motion profiles, pure pursuit and go-to-pose, each a `kinematics` controller. Pure math over
//! poses and twists, built on `kinematics` (never the other way round); no files, no drawing,
//! no scenarios.

pub mod drive;
pub mod goto;
pub mod profile;
pub mod pure_pursuit;
pub mod reference;
pub mod tracking;
