//! The numbers `sweep.csv` records for one variant's run: the final pose, the path length and
//! the control statistics (tracking error against the reference, time to goal, time the wheel
//! speeds spent saturated). Each is a plain function of a finished `Run`.

use wmr_model::kinematics::Run;

/// The values of `columns` (`scenario::sweep::METRIC_GROUPS`' columns) for `run`, `None`
/// where the run has nothing to measure (no reference to track, no goal, no wheel limit).
pub fn metrics(run: &Run, dt: f64, columns: &[&str]) -> Vec<Option<f64>> {
    let last = run.trajectory.pose.last().copied();
    // Both tracking columns come from one pass over the reference.
    let tracking = columns
        .iter()
        .any(|c| c.starts_with("tracking_error_"))
        .then(|| tracking_errors(run))
        .flatten();
    columns
        .iter()
        .map(|&column| match column {
            "final_x_m" => last.map(|p| p.x),
            "final_y_m" => last.map(|p| p.y),
            "final_psi_rad" => last.map(|p| p.psi),
            "path_length_m" => Some(run.trajectory.path_length()),
            "tracking_error_max_m" => tracking.map(|(max, _)| max),
            "tracking_error_rms_m" => tracking.map(|(_, rms)| rms),
            "time_to_goal_s" => time_to_goal(run, dt),
            "saturation_time_s" => saturation_time(run),
            _ => None,
        })
        .collect()
}

/// The largest and the RMS distance between the robot's position and the reference's, over
/// the rows that have a reference.
pub fn tracking_errors(run: &Run) -> Option<(f64, f64)> {
    let reference = run.reference.as_ref()?;
    let (mut max, mut sum_sq, mut n) = (0.0f64, 0.0, 0usize);
    for (p, r) in run.trajectory.pose.iter().zip(reference) {
        if r.x.is_finite() && r.y.is_finite() {
            let e = (p.x - r.x).hypot(p.y - r.y);
            max = max.max(e);
            sum_sq += e * e;
            n += 1;
        }
    }
    (n > 0).then(|| (max, (sum_sq / n as f64).sqrt()))
}

/// When the last goal-seeking segment reached its goal, from the run's start: a path
/// follower's own `time_to_goal_s`, or the end of a segment that finished early.
pub fn time_to_goal(run: &Run, dt: f64) -> Option<f64> {
    run.segments.iter().rev().find_map(|s| {
        let own = s.control.as_ref().and_then(|c| {
            c.values
                .iter()
                .find(|(k, _)| *k == "time_to_goal_s")
                .map(|(_, v)| s.start_time + v)
        });
        own.or_else(|| s.ended_early.then_some(s.start_time + s.steps as f64 * dt))
    })
}

/// The time the wheel speeds spent at their limit, over the segments that have one.
pub fn saturation_time(run: &Run) -> Option<f64> {
    let times: Vec<f64> = run
        .segments
        .iter()
        .filter_map(|s| s.control.as_ref())
        .flat_map(|c| c.values.iter())
        .filter(|(k, _)| *k == "saturated_time_s")
        .map(|(_, v)| *v)
        .collect();
    (!times.is_empty()).then(|| times.iter().sum())
}

/// A number as a `sweep.csv` cell: the shortest text that reads back as the same `f64`;
/// empty for none or a non-finite value.
pub fn number_cell(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => String::new(),
    }
}
