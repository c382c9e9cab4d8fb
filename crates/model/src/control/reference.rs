//! Desired trajectories eta_d(t) and their rates: built-in shapes (circle, line, figure eight,
//! a polyline at constant speed) and formulas in t, as in the lecture
//! (`x = "2 - 2*cos(0.1*t)"`). Formulas are parsed once by the `evalexpr` crate; derivatives
//! are given as formulas too or taken numerically by central differences.

use evalexpr::{
    ContextWithMutableFunctions, ContextWithMutableVariables, DefaultNumericTypes, EvalexprError,
    Function, HashMapContext, Node, Value,
};
use glam::{DVec2, DVec3};

use crate::kinematics::Pose;

/// A formula in `t`, parsed.
#[derive(Clone, Debug)]
pub struct Formula {
    pub source: String,
    tree: Node<DefaultNumericTypes>,
}

/// Why a reference is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    #[error("formula `{formula}` does not parse: {why}")]
    Parse { formula: String, why: String },
    #[error("formula `{formula}` cannot be evaluated at t = {t} s: {why}")]
    Eval {
        formula: String,
        t: f64,
        why: String,
    },
    #[error("formula `{formula}` gives {value} at t = {t} s")]
    NotFinite { formula: String, t: f64, value: f64 },
    #[error("{0}")]
    Shape(String),
}

fn math(name: &'static str, f: fn(f64) -> f64) -> (&'static str, Function<DefaultNumericTypes>) {
    (
        name,
        Function::new(move |v: &Value| Ok(Value::Float(f(v.as_number()?)))),
    )
}

/// The functions formulas may use (besides evalexpr's own `math::...`).
const FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "ln", "abs", "sinh",
    "cosh", "tanh",
];

/// The variables and functions formulas may use: t, pi, e and the usual functions.
fn context() -> HashMapContext {
    let mut c = HashMapContext::new();
    let _ = c.set_value("pi".into(), Value::Float(std::f64::consts::PI));
    let _ = c.set_value("e".into(), Value::Float(std::f64::consts::E));
    for (name, f) in [
        math("sin", f64::sin),
        math("cos", f64::cos),
        math("tan", f64::tan),
        math("asin", f64::asin),
        math("acos", f64::acos),
        math("atan", f64::atan),
        math("sqrt", f64::sqrt),
        math("exp", f64::exp),
        math("ln", f64::ln),
        math("abs", f64::abs),
        math("sinh", f64::sinh),
        math("cosh", f64::cosh),
        math("tanh", f64::tanh),
    ] {
        let _ = c.set_function(name.into(), f);
    }
    let _ = c.set_function(
        "atan2".into(),
        Function::new(|v: &Value| {
            let t = v.as_fixed_len_tuple(2)?;
            Ok(Value::Float(t[0].as_number()?.atan2(t[1].as_number()?)))
        }),
    );
    c
}

impl Formula {
    pub fn parse(source: &str) -> Result<Self, ReferenceError> {
        let tree = evalexpr::build_operator_tree::<DefaultNumericTypes>(source).map_err(|e| {
            ReferenceError::Parse {
                formula: source.to_string(),
                why: e.to_string(),
            }
        })?;
        // Only `t` may be free: an unknown name is a typo, caught now rather than mid-run.
        let known = context();
        for name in tree.iter_variable_identifiers() {
            if name != "t" && evalexpr::Context::get_value(&known, name).is_none() {
                return Err(ReferenceError::Parse {
                    formula: source.to_string(),
                    why: format!("unknown variable `{name}` (formulas use t, pi and e)"),
                });
            }
        }
        for name in tree.iter_function_identifiers() {
            if !FUNCTIONS.contains(&name) && !name.contains("::") {
                return Err(ReferenceError::Parse {
                    formula: source.to_string(),
                    why: format!(
                        "unknown function `{name}` (sin cos tan asin acos atan atan2 sqrt exp ln abs sinh cosh tanh)"
                    ),
                });
            }
        }
        Ok(Self {
            source: source.to_string(),
            tree,
        })
    }

    fn eval(&self, ctx: &mut HashMapContext, t: f64) -> Result<f64, ReferenceError> {
        let err = |e: EvalexprError| ReferenceError::Eval {
            formula: self.source.clone(),
            t,
            why: e.to_string(),
        };
        ctx.set_value("t".into(), Value::Float(t)).map_err(err)?;
        let v = self.tree.eval_number_with_context(ctx).map_err(err)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ReferenceError::NotFinite {
                formula: self.source.clone(),
                t,
                value: v,
            })
        }
    }
}

/// A desired trajectory.
// One per segment: the formulas' size does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
pub enum Shape {
    /// Counter-clockwise (omega > 0) or clockwise circle; heading along the tangent.
    Circle {
        center: DVec2,
        radius: f64,
        omega: f64,
        phase: f64,
    },
    /// From `start` with constant `velocity`; heading along it.
    Line { start: DVec2, velocity: DVec2 },
    /// A figure eight (lemniscate of Gerono) of half-width `size`: x = c + size sin(w t),
    /// y = c + size sin(w t) cos(w t).
    FigureEight {
        center: DVec2,
        size: f64,
        omega: f64,
    },
    /// Through `points` at constant `speed`, stopping at the last one.
    Polyline { points: Vec<DVec2>, speed: f64 },
    /// Formulas; without `psi` the heading follows the tangent of (x, y).
    Formula {
        x: Formula,
        y: Formula,
        psi: Option<Formula>,
        rates: Option<[Formula; 3]>,
    },
}

/// A shape with its evaluation state.
#[derive(Clone, Debug)]
pub struct Reference {
    pub shape: Shape,
    ctx: HashMapContext,
}

fn heading(v: DVec2) -> f64 {
    v.y.atan2(v.x)
}

impl Reference {
    pub fn new(shape: Shape) -> Result<Self, ReferenceError> {
        if let Shape::Polyline { points, speed } = &shape {
            if points.len() < 2 {
                return Err(ReferenceError::Shape(format!(
                    "a polyline reference needs at least two points, got {}",
                    points.len()
                )));
            }
            if !(speed.is_finite() && *speed > 0.0) {
                return Err(ReferenceError::Shape(format!(
                    "the polyline speed must be positive (got {speed})"
                )));
            }
        }
        Ok(Self {
            shape,
            ctx: context(),
        })
    }

    /// Desired position (x, y) and its rate at `t`.
    fn position(&mut self, t: f64) -> Result<(DVec2, DVec2), ReferenceError> {
        Ok(match &self.shape {
            Shape::Circle {
                center,
                radius,
                omega,
                phase,
            } => {
                let a = phase + omega * t;
                (
                    *center + *radius * DVec2::new(a.cos(), a.sin()),
                    *radius * omega * DVec2::new(-a.sin(), a.cos()),
                )
            }
            Shape::Line { start, velocity } => (*start + *velocity * t, *velocity),
            Shape::FigureEight {
                center,
                size,
                omega,
            } => {
                let a = omega * t;
                let p = *center + *size * DVec2::new(a.sin(), a.sin() * a.cos());
                let v = *size * omega * DVec2::new(a.cos(), (2.0 * a).cos());
                (p, v)
            }
            Shape::Polyline { points, speed } => {
                let mut s = speed * t.max(0.0);
                for w in points.windows(2) {
                    let seg = w[1] - w[0];
                    let len = seg.length();
                    if s <= len && len > 0.0 {
                        return Ok((w[0] + seg * (s / len), seg / len * *speed));
                    }
                    s -= len;
                }
                (*points.last().expect("two points checked"), DVec2::ZERO)
            }
            Shape::Formula { x, y, rates, .. } => {
                let (x, y) = (x.clone(), y.clone());
                let p = DVec2::new(x.eval(&mut self.ctx, t)?, y.eval(&mut self.ctx, t)?);
                let v = match rates.clone() {
                    Some([dx, dy, _]) => {
                        DVec2::new(dx.eval(&mut self.ctx, t)?, dy.eval(&mut self.ctx, t)?)
                    }
                    None => {
                        let h = 1e-5;
                        let a = DVec2::new(
                            x.eval(&mut self.ctx, t - h)?,
                            y.eval(&mut self.ctx, t - h)?,
                        );
                        let b = DVec2::new(
                            x.eval(&mut self.ctx, t + h)?,
                            y.eval(&mut self.ctx, t + h)?,
                        );
                        (b - a) / (2.0 * h)
                    }
                };
                (p, v)
            }
        })
    }

    /// The desired pose eta_d(t) and its rate eta_d_dot(t).
    pub fn eval(&mut self, t: f64) -> Result<(Pose, DVec3), ReferenceError> {
        let (p, v) = self.position(t)?;
        if let Shape::Formula {
            psi: Some(psi),
            rates,
            ..
        } = &self.shape
        {
            let psi = psi.clone();
            let value = psi.eval(&mut self.ctx, t)?;
            let rate = match rates.clone() {
                Some([_, _, dpsi]) => dpsi.eval(&mut self.ctx, t)?,
                None => {
                    let h = 1e-5;
                    (psi.eval(&mut self.ctx, t + h)? - psi.eval(&mut self.ctx, t - h)?) / (2.0 * h)
                }
            };
            return Ok((Pose::new(p.x, p.y, value), DVec3::new(v.x, v.y, rate)));
        }
        // Heading along the tangent; its rate from the tangent's turning (numerically).
        let h = 1e-5;
        let (_, v0) = self.position(t - h)?;
        let (_, v1) = self.position(t + h)?;
        let psi = if v.length() > 1e-12 {
            heading(v)
        } else {
            heading(v1 + v0)
        };
        let mut dpsi = (heading(v1) - heading(v0) + std::f64::consts::PI)
            .rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        dpsi /= 2.0 * h;
        if v0.length() < 1e-12 || v1.length() < 1e-12 {
            dpsi = 0.0;
        }
        Ok((Pose::new(p.x, p.y, psi), DVec3::new(v.x, v.y, dpsi)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lecture() -> Reference {
        Reference::new(Shape::Formula {
            x: Formula::parse("2 - 2*cos(0.1*t)").unwrap(),
            y: Formula::parse("2*sin(0.1*t)").unwrap(),
            psi: Some(Formula::parse("0.1*t").unwrap()),
            rates: None,
        })
        .unwrap()
    }

    #[test]
    fn lecture_formulas_and_their_numeric_rates() {
        let mut r = lecture();
        let (p, v) = r.eval(7.0).unwrap();
        assert!(
            (p.x - (2.0 - 2.0 * 0.7f64.cos())).abs() < 1e-14
                && (p.y - 2.0 * 0.7f64.sin()).abs() < 1e-14
        );
        assert!((p.psi - 0.7).abs() < 1e-14);
        // Lecture: eta_d_dot = [0.2 sin(0.1 t); 0.2 cos(0.1 t); 0.1].
        assert!(
            (v.x - 0.2 * 0.7f64.sin()).abs() < 1e-8
                && (v.y - 0.2 * 0.7f64.cos()).abs() < 1e-8
                && (v.z - 0.1).abs() < 1e-8
        );
    }

    #[test]
    fn shapes_have_tangent_headings() {
        let mut c = Reference::new(Shape::Circle {
            center: DVec2::ZERO,
            radius: 2.0,
            omega: 0.5,
            phase: 0.0,
        })
        .unwrap();
        let (p, v) = c.eval(0.0).unwrap();
        assert!((p.x - 2.0).abs() < 1e-12 && p.y.abs() < 1e-12);
        assert!((p.psi - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((v.z - 0.5).abs() < 1e-6 && (v.y - 1.0).abs() < 1e-12);
        let mut l = Reference::new(Shape::Polyline {
            points: vec![DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0)],
            speed: 0.5,
        })
        .unwrap();
        let (p, _) = l.eval(3.0).unwrap();
        assert!(
            (p.x - 1.0).abs() < 1e-12
                && (p.y - 0.5).abs() < 1e-12
                && (p.psi - std::f64::consts::FRAC_PI_2).abs() < 1e-12
        );
        let (p, v) = l.eval(100.0).unwrap();
        assert!((p.y - 1.0).abs() < 1e-12 && v.truncate().length() == 0.0);
    }

    #[test]
    fn bad_formulas_are_caught_early() {
        assert!(matches!(
            Formula::parse("2 - (cos(t)"),
            Err(ReferenceError::Parse { .. })
        ));
        let e = Formula::parse("2*sin(0.1*tt)").unwrap_err();
        assert!(e.to_string().contains("unknown variable `tt`"), "{e}");
        let e = Formula::parse("sine(t)").unwrap_err();
        assert!(e.to_string().contains("unknown function `sine`"), "{e}");
        let mut r = Reference::new(Shape::Formula {
            x: Formula::parse("ln(t - 5)").unwrap(),
            y: Formula::parse("0").unwrap(),
            psi: None,
            rates: None,
        })
        .unwrap();
        assert!(matches!(r.eval(1.0), Err(ReferenceError::NotFinite { .. })));
        assert!(
            Reference::new(Shape::Polyline {
                points: vec![DVec2::ZERO],
                speed: 1.0
            })
            .is_err()
        );
    }
}
