//! `wmr sweep merge SHARD_DIR... --out DIR`: joins the folders a sweep's shards wrote into the
//! folder the unsharded sweep would have written (the same `sweep.csv` and `sweep.json` bytes,
//! the plots drawn again from the joined table, every variant's folder). Refuses shards of
//! another sweep or another wmr, a shard given twice and a missing shard, naming them.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::table::{SweepInfo, Table};
use super::{SweepOutcome, Verdict, failed_rows, plots};
use crate::Error;
use crate::cmd::painter::Painter;
use crate::output::create_dir;
use crate::output::transaction::Transaction;
use crate::scenario::RendererChoice;
use crate::scenario::sweep::SweepRender;

/// The most shard folders one merge reads.
pub const MAX_SHARD_DIRS: usize = super::shard::MAX_SHARDS;

#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shards' output folders, in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// The merged sweep's folder.
    #[arg(long, short)]
    pub out: PathBuf,
    /// Which renderer draws the sweep plots.
    #[arg(long, value_enum)]
    pub renderer: Option<RendererChoice>,
    /// Print nothing on success.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn execute(args: &MergeArgs) -> Result<Verdict, Error> {
    crate::cmd::interrupt::install();
    let outcome = merge(
        &args.shards,
        &args.out,
        args.renderer.unwrap_or(RendererChoice::Auto),
    )?;
    super::finish(&outcome, args.quiet)
}

/// Reads and checks every shard, then writes the merged sweep into `out` as one transaction.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    renderer: RendererChoice,
) -> Result<SweepOutcome, Error> {
    let start = Instant::now();
    if dirs.len() > MAX_SHARD_DIRS {
        return Err(Error::Usage(format!(
            "{} shard folders: at most {MAX_SHARD_DIRS}",
            dirs.len()
        )));
    }
    let infos: Vec<SweepInfo> = dirs
        .iter()
        .map(|d| SweepInfo::read(d))
        .collect::<Result<_, _>>()?;
    let count = check_shards(dirs, &infos)?;
    let mut rows = Vec::new();
    let mut header: Option<(Vec<String>, &Path)> = None;
    for (dir, info) in dirs.iter().zip(&infos) {
        let table = Table::read(&dir.join("sweep.csv"))?;
        let shard = info.shard.expect("checked: every folder is a shard");
        match &header {
            Some((h, first)) if *h != table.header => {
                return Err(Error::Usage(format!(
                    "{}: sweep.csv's columns differ from {}'s",
                    dir.display(),
                    first.display()
                )));
            }
            Some(_) => {}
            None => header = Some((table.header.clone(), dir)),
        }
        let expected = shard.len(info.variants);
        if table.rows.len() != expected
            || table
                .rows
                .iter()
                .any(|(i, _)| !shard.has(*i) || *i >= info.variants)
        {
            return Err(Error::Usage(format!(
                "{}: sweep.csv does not hold shard {shard}'s {expected} variants (an unfinished or edited shard?)",
                dir.display()
            )));
        }
        rows.extend(table.rows);
    }
    rows.sort_by_key(|(i, _)| *i);
    let table = Table {
        header: header.map(|(h, _)| h).unwrap_or_default(),
        rows,
    };
    let first = &infos[0];
    let opened = Painter::open(renderer)?;
    let tx = Transaction::folder(out)?;
    let staging = tx.path().to_path_buf();
    table.write(&staging.join("sweep.csv"))?;
    let plots = plots::draw(
        &opened.painter,
        &table,
        &first.keys,
        &first.metrics,
        &staging,
    )?;
    if first.render != SweepRender::None {
        let variants = staging.join("variants");
        create_dir(&variants)?;
        for dir in dirs {
            crate::cmd::interrupt::check()?;
            link_tree(&dir.join("variants"), &variants)?;
        }
    }
    let info = SweepInfo {
        shard: None,
        rows: count,
        failed: failed_rows(&table),
        plots,
        renderer: Some(opened.painter.kind().to_string()),
        ..first.clone()
    };
    info.write(&staging.join("sweep.json"))?;
    crate::cmd::interrupt::check()?;
    tx.commit()?;
    Ok(SweepOutcome {
        out_dir: out.to_path_buf(),
        info,
        seconds: start.elapsed().as_secs_f64(),
        renderer_fallback: opened.fallback,
    })
}

/// Every folder a shard of one sweep, run by one wmr, each shard once and none missing;
/// returns the number of variants.
fn check_shards(dirs: &[PathBuf], infos: &[SweepInfo]) -> Result<usize, Error> {
    let usage = |m: String| Err(Error::Usage(m));
    let first = &infos[0];
    let first_dir = dirs[0].display();
    for (dir, info) in dirs.iter().zip(infos) {
        let Some(shard) = info.shard else {
            return usage(format!(
                "{}: a whole sweep, not a shard: nothing to merge",
                dir.display()
            ));
        };
        if info.sweep_sha256 != first.sweep_sha256 {
            return usage(format!(
                "{} is a shard of another sweep than {first_dir} ({} has sweep_sha256 {}, {first_dir} {}): merge the shards of one sweep file and base scenario",
                dir.display(),
                dir.display(),
                &info.sweep_sha256[..info.sweep_sha256.len().min(12)],
                &first.sweep_sha256[..first.sweep_sha256.len().min(12)]
            ));
        }
        if info.wmr_version != first.wmr_version {
            return usage(format!(
                "{} was run by wmr {} and {first_dir} by wmr {}: run every shard with one version",
                dir.display(),
                info.wmr_version,
                first.wmr_version
            ));
        }
        if shard.count != first.shard.map_or(0, |s| s.count) || info.variants != first.variants {
            return usage(format!(
                "{} is shard {shard} but {first_dir} is shard {}: the shards were split differently",
                dir.display(),
                first.shard.map_or_else(String::new, |s| s.to_string())
            ));
        }
    }
    let n = first.shard.map_or(1, |s| s.count);
    let mut seen: Vec<Option<&Path>> = vec![None; n];
    for (dir, info) in dirs.iter().zip(infos) {
        let k = info.shard.map_or(0, |s| s.index);
        if let Some(other) = seen[k] {
            return usage(format!(
                "shard {k}/{n} is given twice: {} and {}",
                other.display(),
                dir.display()
            ));
        }
        seen[k] = Some(dir);
    }
    let missing: Vec<String> = (0..n)
        .filter(|&k| seen[k].is_none())
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return usage(format!(
            "shard{} {} of this sweep {} missing (given: {})",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            if missing.len() > 1 { "are" } else { "is" },
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(first.variants)
}

/// Puts every file under `from` at the same place under `to`: a hard link where the file
/// system allows one, else a copy.
fn link_tree(from: &Path, to: &Path) -> Result<(), Error> {
    let read = |d: &Path| std::fs::read_dir(d).map_err(|e| crate::output::WriteError::new(d, e));
    for entry in read(from)? {
        let entry = entry.map_err(|e| crate::output::WriteError::new(from, e))?;
        let src = entry.path();
        let dst = to.join(entry.file_name());
        let kind = entry
            .file_type()
            .map_err(|e| crate::output::WriteError::new(&src, e))?;
        if kind.is_dir() {
            create_dir(&dst)?;
            link_tree(&src, &dst)?;
        } else if kind.is_file() && std::fs::hard_link(&src, &dst).is_err() {
            std::fs::copy(&src, &dst).map_err(|e| crate::output::WriteError::new(&dst, e))?;
        }
    }
    Ok(())
}
