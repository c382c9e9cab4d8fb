//! What a run is asked to do, typed, and every rule the request must obey: the one place the
//! flags of `wmr run` become options (the CLI maps its flags field by field, then calls
//! [`RunOptions::validate`]). It knows nothing of flags' syntax, of clap or of terminals; its
//! messages name the flags because they are what a user of the command typed.

use std::path::PathBuf;

use super::VectorFormats;
use crate::Error;
use wmr_draw::view::MAX_RUNS;
use wmr_model::kinematics::Integrator;
use wmr_model::scenario::RendererChoice;

/// What `wmr run` (and the library's run pipeline) is asked to do.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Scenario file paths or built-in names; empty runs the default scenario. More than one
    /// needs [`together`](Self::together).
    pub scenarios: Vec<String>,
    /// Integrators to run each scenario with: empty keeps the scenario's own; one overrides
    /// it; more than one makes one run per integrator, drawn together.
    pub integrators: Vec<Integrator>,
    /// Draw every run (each scenario, each integrator) in the same frames and plots.
    pub together: bool,
    /// Output folder; `None` means `out/<scenario name>` (`out/<name>-together` together).
    pub out: Option<PathBuf>,
    /// Draw the animation frames (off for `--no-render` and `--plots-only`).
    pub frames: bool,
    /// Draw the summary plots (off for `--no-render`).
    pub plots: bool,
    /// Also write `animation.gif` (needs the frames).
    pub gif: bool,
    /// Also write the summary plots as SVG and/or PDF (needs the plots).
    pub vector: VectorFormats,
    /// Also write `animation.mp4` (needs the frames).
    pub video: bool,
    /// Show a progress bar on stderr (only when it is a terminal).
    pub progress: bool,
    /// Overrides the scenario's `[render] renderer`.
    pub renderer: Option<RendererChoice>,
    /// Write only these frames (by index; all when `None`), as a golden set needs.
    pub only_frames: Option<Vec<usize>>,
    /// Compare what was drawn with the golden images in this folder (a single run only); a
    /// folder with a `golden.toml` manifest also says how the run is drawn.
    pub check: Option<PathBuf>,
}

impl Default for RunOptions {
    /// The default scenario with its own settings: frames and plots, nothing more.
    fn default() -> Self {
        Self {
            scenarios: Vec::new(),
            integrators: Vec::new(),
            together: false,
            out: None,
            frames: true,
            plots: true,
            gif: false,
            vector: VectorFormats::default(),
            video: false,
            progress: false,
            renderer: None,
            only_frames: None,
            check: None,
        }
    }
}

impl RunOptions {
    /// Whether the runs are drawn together: `together`, or a list of integrators.
    pub fn is_together(&self) -> bool {
        self.together || self.integrators.len() > 1
    }

    /// The scenario a single run loads (`None`: the default one).
    pub fn scenario(&self) -> Option<&str> {
        self.scenarios.first().map(String::as_str)
    }

    /// The integrator a single run overrides the scenario's with, if any.
    pub fn integrator(&self) -> Option<Integrator> {
        self.integrators.first().copied()
    }

    /// Every rule the options must obey, checked before anything is loaded or run (exit 2).
    pub fn validate(&self) -> Result<(), Error> {
        if self.scenarios.len() > 1 && !self.together {
            return Err(Error::Usage(format!(
                "{} scenarios given: add --together to draw them in one picture, or run them one by one",
                self.scenarios.len()
            )));
        }
        if self.gif && !self.frames {
            return Err(Error::Usage(
                "--gif is made of the frames, and no frames are drawn".into(),
            ));
        }
        if self.video && !self.frames {
            return Err(Error::Usage(
                "--video is made of the frames, and no frames are drawn".into(),
            ));
        }
        if self.video && !wmr_output::output::video::AVAILABLE {
            return Err(Error::Usage(
                "--video: this build of wmr has no video encoder (it was built without the `video` feature; a default build has it)".into(),
            ));
        }
        if (self.vector.svg || self.vector.pdf) && !self.plots {
            return Err(Error::Usage(
                "--svg and --pdf write the summary plots, and no plots are drawn".into(),
            ));
        }
        if self.is_together() {
            return self.validate_together();
        }
        if let Some(golden) = &self.check {
            if !golden.is_dir() {
                return Err(Error::Usage(format!(
                    "--check {}: no such folder of golden images",
                    golden.display()
                )));
            }
            if !self.frames && !self.plots {
                return Err(Error::Usage(
                    "--check compares what was drawn, and --no-render draws nothing".into(),
                ));
            }
        }
        Ok(())
    }

    /// The rules of runs drawn together: no golden check, at most [`MAX_RUNS`] runs.
    fn validate_together(&self) -> Result<(), Error> {
        if self.check.is_some() {
            return Err(Error::Usage(
                "--check compares the pictures of one run; runs drawn together (--together, or a list of integrators) cannot be checked".into(),
            ));
        }
        let scenarios = self.scenarios.len().max(1);
        let integrators = self.integrators.len().max(1);
        let count = scenarios * integrators;
        if count > MAX_RUNS {
            return Err(Error::Usage(format!(
                "{scenarios} scenario(s) x {integrators} integrator(s) make {count} runs; at most {MAX_RUNS} can be drawn together"
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(opts: &RunOptions) -> String {
        match opts.validate() {
            Err(Error::Usage(m)) => m,
            other => panic!("expected a usage error, got {other:?}"),
        }
    }

    #[test]
    fn the_rules_of_a_run_hold() {
        assert!(RunOptions::default().validate().is_ok());
        let two = RunOptions {
            scenarios: vec!["a".into(), "b".into()],
            ..RunOptions::default()
        };
        assert!(refused(&two).starts_with("2 scenarios given: add --together"));
        assert!(
            RunOptions {
                together: true,
                ..two.clone()
            }
            .validate()
            .is_ok()
        );
        let numbers_only = RunOptions {
            frames: false,
            plots: false,
            ..RunOptions::default()
        };
        for bad in [
            RunOptions {
                gif: true,
                ..numbers_only.clone()
            },
            RunOptions {
                video: true,
                ..numbers_only.clone()
            },
            RunOptions {
                vector: VectorFormats {
                    svg: true,
                    pdf: false,
                },
                ..numbers_only.clone()
            },
            RunOptions {
                check: Some(std::env::temp_dir()),
                ..numbers_only.clone()
            },
            RunOptions {
                check: Some(std::env::temp_dir().join("wmr-no-such-golden-folder")),
                ..RunOptions::default()
            },
            RunOptions {
                check: Some(std::env::temp_dir()),
                integrators: vec![Integrator::Euler, Integrator::Rk4],
                ..RunOptions::default()
            },
            RunOptions {
                scenarios: vec!["a".into(); 6],
                integrators: vec![Integrator::Euler, Integrator::Rk4, Integrator::Exact],
                together: true,
                ..RunOptions::default()
            },
        ] {
            refused(&bad);
        }
    }
}
