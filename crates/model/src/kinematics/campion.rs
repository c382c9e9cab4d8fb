//! Campion, Bastin and D'Andréa-Novel's classification of wheeled robots by their constraints
//! (the lecture's part 2). The no-slip rows C1 of the fixed and steerable wheels, at the
//! initial steering angles, give the degree of mobility (3 - rank C1: the dimensions of body
//! twist the wheels allow at once), the steerable wheels' rows C1s the degree of steerability
//! (rank C1s, and never more than the number of independent steering inputs: an Ackermann
//! linkage or a synchro drive turns its wheels with one), and their sum the degree of
//! maneuverability. Castors and Swedish wheels constrain nothing and count in neither.

use super::robot::{Robot, RobotKind, Steering};
use super::wheel::{WheelType, rank_of as rank};

/// The three degrees and the type pair (mobility, steerability).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mobility {
    pub mobility: usize,
    pub steerability: usize,
}

impl Mobility {
    pub fn maneuverability(self) -> usize {
        self.mobility + self.steerability
    }

    /// Campion's five types in words; other pairs cannot move as a robot should.
    pub fn description(self) -> &'static str {
        match (self.mobility, self.steerability) {
            (3, 0) => "omnidirectional",
            (2, 0) => "differential drive",
            (2, 1) => "one steerable wheel and no fixed wheel (omnisteer)",
            (1, 1) => "car-like",
            (1, 2) => "two or more independently steerable wheels",
            (0, _) => "immobile: its no-slip constraints allow no motion",
            _ => "not one of Campion's five types",
        }
    }
}

/// The robot's degrees at its initial steering angles.
pub fn classify(robot: &Robot) -> Mobility {
    let Some(model) = &robot.wheels else {
        // A unicycle has a differential drive's constraint; a body moves in every direction.
        return Mobility {
            mobility: if robot.kind == RobotKind::Unicycle {
                2
            } else {
                3
            },
            steerability: 0,
        };
    };
    let angles = model.mount_angles();
    let c1 = model.c1_rows_at(&angles);
    let c1s = model.no_slip_rows_of(WheelType::Steerable);
    let inputs = match robot.steering {
        Steering::Independent => c1s.nrows(),
        Steering::Synchro | Steering::Ackermann { .. } => usize::from(c1s.nrows() > 0),
    };
    Mobility {
        mobility: 3 - rank(&c1),
        steerability: rank(&c1s).min(inputs),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Wheel;

    fn pair(r: &Robot) -> (usize, usize) {
        let m = classify(r);
        assert_eq!(m.maneuverability(), m.mobility + m.steerability);
        (m.mobility, m.steerability)
    }

    #[test]
    fn the_lectures_robots_and_the_presets_have_their_textbook_types() {
        assert_eq!(pair(&Robot::differential(0.1, 0.2).unwrap()), (2, 0));
        assert_eq!(pair(&Robot::unicycle()), (2, 0));
        assert_eq!(pair(&Robot::omni(3, 0.05, 0.2, 0.0).unwrap()), (3, 0));
        assert_eq!(pair(&Robot::omni(4, 0.05, 0.2, 0.0).unwrap()), (3, 0));
        assert_eq!(pair(&Robot::mecanum(0.05, 0.2, 0.15).unwrap()), (3, 0));
        assert_eq!(pair(&Robot::body()), (3, 0));
        assert_eq!(pair(&Robot::bicycle(0.3, 1.2).unwrap()), (1, 1));
        assert_eq!(pair(&Robot::ackermann(0.3, 2.5, 0.8).unwrap()), (1, 1));
        assert_eq!(pair(&Robot::synchro(3, 0.05, 0.2).unwrap()), (1, 1));
        assert_eq!(pair(&Robot::swerve(0.05, 0.3, 0.25).unwrap()), (1, 2));
        assert_eq!(
            classify(&Robot::bicycle(0.3, 1.2).unwrap()).description(),
            "car-like"
        );
    }

    #[test]
    fn castors_constrain_nothing_and_one_steerable_wheel_is_omnisteer() {
        // A differential robot with a trailing castor is still (2, 0).
        let castor = Wheel::new("castor", 0.03, -0.2, 0.0, 0.0, 0.0)
            .with_kind(WheelType::Castor { offset: 0.04 })
            .undriven();
        let diff = Robot::custom(vec![
            Wheel::new("left", 0.1, 0.0, 0.2, 0.0, 0.0),
            Wheel::new("right", 0.1, 0.0, -0.2, 0.0, 0.0),
            castor.clone(),
        ])
        .unwrap();
        assert_eq!(pair(&diff), (2, 0));
        // One driven steerable wheel and two castors: type (2, 1).
        let omnisteer = Robot::custom(vec![
            Wheel::new("steer", 0.1, 0.3, 0.0, 0.0, 0.0).with_kind(WheelType::Steerable),
            castor.clone(),
            Wheel::new("c2", 0.03, -0.2, 0.2, 0.0, 0.0)
                .with_kind(WheelType::Castor { offset: 0.04 })
                .undriven(),
        ])
        .unwrap();
        assert_eq!(pair(&omnisteer), (2, 1));
        // Three fixed wheels whose axles do not meet in one point: no motion at all.
        let stuck = Robot::custom(vec![
            Wheel::new("a", 0.1, 0.0, 0.2, 0.0, 0.0),
            Wheel::new("b", 0.1, 0.3, 0.0, 0.0, 0.0),
            Wheel::new("c", 0.1, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0),
        ])
        .unwrap();
        assert_eq!(pair(&stuck).0, 0);
    }
}
