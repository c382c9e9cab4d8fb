//! `wmr golden SCENARIO... --out DIR`: its flags, turned into [`wmr_app::golden::GoldenOptions`],
//! and the line printed per set written. Knows nothing of how a set is drawn or checked. A flag
//! left out keeps an existing set's setting (its manifest's), else the default.

use std::path::PathBuf;

use super::values::RendererArg;
use wmr_app::golden::{self, GoldenOptions};
use wmr_app::{Error, Verdict};

/// `wmr golden SCENARIO... --out DIR`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Scenario files or built-in names.
    #[arg(required = true, num_args = 1..)]
    pub scenarios: Vec<String>,
    /// Folder of the golden sets: one subfolder per scenario, named after it.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Frames to keep: `first,middle,last`, `all`, or frame numbers (`0,50,100`; the words
    /// may be mixed in). Default: an existing set's frames, else first,middle,last.
    #[arg(long)]
    pub frames: Option<String>,
    /// Frame size, WxH (default: an existing set's, else the scenario's).
    #[arg(long, value_parser = size_arg)]
    pub size: Option<(u32, u32)>,
    /// Summary plot size, WxH (default: an existing set's, else the scenario's).
    #[arg(long, value_parser = size_arg)]
    pub plot_size: Option<(u32, u32)>,
    /// The renderer; `cpu` gives the same bytes on every machine, so the manifest asks for
    /// exact equality; `gpu` records the default tolerances. Default: an existing set's
    /// renderer and tolerances, else cpu.
    #[arg(long, value_enum)]
    pub renderer: Option<RendererArg>,
    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

impl Args {
    pub fn options(&self) -> GoldenOptions {
        GoldenOptions {
            scenarios: self.scenarios.clone(),
            out: self.out.clone(),
            frames: self.frames.clone(),
            size: self.size,
            plot_size: self.plot_size,
            renderer: self.renderer.map(Into::into),
            home: None,
        }
    }
}

/// Clap value parser: `WxH`, each side 16 to the scenario limit.
fn size_arg(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WIDTHxHEIGHT"))?;
    Ok((side(w)?, side(h)?))
}

/// One side of `WxH`: a whole number of pixels, 16 to the scenario limit.
fn side(s: &str) -> Result<u32, String> {
    let n: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    if (16..=wmr_app::scenario::MAX_SIDE).contains(&n) {
        Ok(n)
    } else {
        Err(format!(
            "{n} px is outside 16..={}",
            wmr_app::scenario::MAX_SIDE
        ))
    }
}

pub fn execute(args: &Args) -> Result<Verdict, Error> {
    golden::write(&args.options(), &mut |set| {
        if !args.quiet {
            wmr_app::say!(
                "wrote {} ({} images, {})",
                wmr_app::shown::path(&set.folder),
                set.images,
                set.renderer
            );
        }
    })?;
    Ok(Verdict::Pass)
}
