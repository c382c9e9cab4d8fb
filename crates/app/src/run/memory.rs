//! A run's animation frames drawn one at a time into memory with the CPU renderer, for a
//! caller that shows or inspects them (the Python package, a notebook) instead of writing
//! `frames/`. The pixels are those of the written frames on the CPU renderer; it writes
//! nothing and opens no GPU.

use crate::Error;
use crate::painter::Painter;
use wmr_draw::raster;
use wmr_draw::view::FramePlan;
use wmr_model::kinematics::Run;
use wmr_model::scenario::Scenario;

/// The frames of one simulated run, planned once, drawn on demand.
pub struct Frames<'a> {
    plan: FramePlan,
    run: &'a Run,
}

impl<'a> Frames<'a> {
    /// Plans the frames of `run` of `scenario` as a written run plans them; a scenario with
    /// `[noise]` has its samples stepped (on the CPU) for the frames' cloud and ellipse.
    pub fn new(scenario: &Scenario, run: &'a Run) -> Result<Self, Error> {
        let (sim, cfg) = (&scenario.simulation, &scenario.render);
        let rows = wmr_draw::view::frame_rows(run.trajectory.len(), cfg.stride);
        let cpu = Painter::cpu();
        let mc = super::monte_carlo::run_monte_carlo(scenario, run, Some(&rows), Some(&cpu))?;
        let plan = match &mc {
            Some(m) => FramePlan::with_monte_carlo(sim, run, cfg, &m.run),
            None => FramePlan::new(sim, run, cfg),
        };
        Ok(Self { plan, run })
    }

    /// How many frames the run draws.
    pub fn len(&self) -> usize {
        self.plan.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.plan.rows.is_empty()
    }

    /// Width and height of every frame, in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.plan.width, self.plan.height)
    }

    /// Frame `k` (0-based, below [`len`](Self::len)) as RGBA pixels.
    pub fn draw(&self, k: usize) -> Result<image::RgbaImage, Error> {
        if k >= self.len() {
            return Err(Error::Usage(format!(
                "frame {k}: the run draws {} frames",
                self.len()
            )));
        }
        Ok(raster::frames::render_frame_whole(
            &self.plan,
            &self.run.trajectory,
            k,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{RunOptions, run_scenario};
    use wmr_model::scenario::RendererChoice;

    /// A frame drawn in memory has the pixels of the frame the run writes.
    #[test]
    fn frames_in_memory_are_the_written_frames() {
        let mut s = crate::run::load(Some("lecture10-spiral")).unwrap();
        (s.render.width, s.render.height) = (96, 96);
        s.render.stride = (s.simulation.total_steps() / 4).max(1);
        let dir = std::env::temp_dir().join(format!("wmr-memory-frames-{}", std::process::id()));
        let opts = RunOptions {
            out: Some(dir.clone()),
            plots: false,
            renderer: Some(RendererChoice::Cpu),
            ..RunOptions::default()
        };
        let o = run_scenario(s, &opts).unwrap();
        let frames = Frames::new(&o.scenario, &o.run).unwrap();
        let n = frames.len();
        assert_eq!(Some(n), o.render.as_ref().map(|r| r.frames));
        assert_eq!(frames.size(), (96, 96));
        for k in [0, n / 2, n - 1] {
            let name = wmr_output::output::frames::frame_name(k, n);
            let written = image::open(dir.join("frames").join(name)).unwrap();
            assert!(frames.draw(k).unwrap() == written.to_rgba8(), "frame {k}");
        }
        assert!(matches!(frames.draw(n), Err(Error::Usage(_))));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
