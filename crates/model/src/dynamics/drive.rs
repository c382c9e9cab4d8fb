//! Driving a robot through the grey-box model: PWM in, (v, w) from the model, the pose moved
//! as a unicycle. The model's state carries over between consecutive PWM segments. A
//! [`Controller`] like the ones in `control`; it knows nothing of files or drawing.

use std::sync::{Arc, Mutex};

use super::model::Params;
use crate::kinematics::input::{
    ControlError, ControlReport, ControlStep, Controller, InputKind, SegmentInput,
};
use crate::kinematics::{Pose, Robot, Twist};

/// (v, w) shared by the PWM segments of one run.
pub type SharedState = Arc<Mutex<(f64, f64)>>;

/// Why a PWM segment could not step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PwmError {
    /// Another thread panicked while holding the shared model state.
    #[error("model state poisoned")]
    StatePoisoned,
    /// The model's speeds left the finite numbers.
    #[error("the grey-box model diverged (v = {v}, w = {w}); check p2 and p5 are negative")]
    Diverged { v: f64, w: f64 },
}

#[derive(Clone, Debug)]
pub struct PwmDrive {
    pub params: Params,
    pub pwm: [f64; 2],
    /// Where the first PWM segment of a run starts the model.
    pub initial: (f64, f64),
    /// This is the run's first PWM segment: it resets the shared state at its start.
    pub first: bool,
    pub state: SharedState,
    peak: (f64, f64),
}

impl PwmDrive {
    pub fn new(
        params: Params,
        pwm: [f64; 2],
        initial: (f64, f64),
        first: bool,
        state: SharedState,
    ) -> Self {
        Self {
            params,
            pwm,
            initial,
            first,
            state,
            peak: (0.0, 0.0),
        }
    }
}

impl Controller for PwmDrive {
    fn step(
        &mut self,
        t: f64,
        dt: f64,
        _pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        let mut st = self.state.lock().map_err(|_| PwmError::StatePoisoned)?;
        if self.first && t == 0.0 {
            *st = self.initial;
        }
        let (v, w) = *st;
        let [ul, ur] = self.pwm;
        // One RK4 step of the model over the simulation step, inputs held.
        *st = self.params.rk4_step((v, w), ul, ur, dt);
        if !(st.0.is_finite() && st.1.is_finite()) {
            return Err(PwmError::Diverged { v: st.0, w: st.1 }.into());
        }
        self.peak = (self.peak.0.max(v.abs()), self.peak.1.max(w.abs()));
        Ok(ControlStep {
            command: SegmentInput::twist_command(robot, Twist::new(v, 0.0, w)),
            reference: None,
            marker: None,
            done: false,
        })
    }

    /// The model's speeds where the run ended, without stepping the model further.
    fn final_row(
        &mut self,
        _t: f64,
        _dt: f64,
        _pose: Pose,
        robot: &Robot,
    ) -> Result<ControlStep, ControlError> {
        let (v, w) = *self.state.lock().map_err(|_| PwmError::StatePoisoned)?;
        self.peak = (self.peak.0.max(v.abs()), self.peak.1.max(w.abs()));
        Ok(ControlStep {
            command: SegmentInput::twist_command(robot, Twist::new(v, 0.0, w)),
            ..ControlStep::default()
        })
    }

    fn kind(&self) -> InputKind {
        InputKind::Pwm
    }

    fn report(&self) -> ControlReport {
        let (v, w) = self
            .state
            .lock()
            .map(|s| *s)
            .unwrap_or((f64::NAN, f64::NAN));
        ControlReport {
            values: vec![
                ("end_v_m_s", v),
                ("end_w_rad_s", w),
                ("peak_v_m_s", self.peak.0),
                ("peak_w_rad_s", self.peak.1),
            ],
            flags: Vec::new(),
            notes: vec![format!(
                "PWM left {} %, right {} % through the grey-box model",
                self.pwm[0], self.pwm[1]
            )],
        }
    }

    fn boxed_clone(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divergence_is_a_typed_error_with_the_old_message() {
        let e = PwmError::Diverged {
            v: f64::INFINITY,
            w: 0.0,
        };
        assert_eq!(
            e.to_string(),
            "the grey-box model diverged (v = inf, w = 0); check p2 and p5 are negative"
        );
        assert_eq!(PwmError::StatePoisoned.to_string(), "model state poisoned");
        let boxed: ControlError = e.clone().into();
        assert_eq!(boxed.downcast_ref::<PwmError>(), Some(&e));
    }
}
