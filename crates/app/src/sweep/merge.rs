//! `wmr sweep merge SHARD_DIR... --out DIR`: joins the folders a sweep's shards wrote into the
//! folder the unsharded sweep would have written (the same `sweep.csv` and `sweep.json` bytes,
//! the plots drawn again from the joined table, every variant's folder).
//!
//! Shards may come from other machines, so nothing in them is trusted: every `sweep.json` is
//! checked field by field, the shards must be of one sweep (the hash of its sweep file and
//! base scenario) split one way, each given once and none missing; each `sweep.csv` must hold
//! exactly its shard's variants, once each, in order, under their canonical names, and match
//! the SHA-256 its `sweep.json` recorded when the shard was written; a shard of a sweep that
//! renders must hold a folder for each of its variants and nothing else. Every refusal is exit
//! 2 naming the shard folder and what is wrong. The shard folders are only read.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::table::{self, SweepInfo, Table};
use super::{SweepReport, failed_rows, plots};
use crate::Error;
use crate::painter::Painter;
use wmr_base::shown;
use wmr_model::scenario::RendererChoice;
use wmr_model::scenario::sweep::{Sweep, SweepRender};
use wmr_output::output::create_dir;
use wmr_output::output::transaction::Transaction;

/// The most shard folders one merge reads.
pub const MAX_SHARD_DIRS: usize = super::shard::MAX_SHARDS;

/// How deep a shard's `variants/` tree may go (`variants/v0000/frames/frame_0000.png` is 3).
const MAX_TREE_DEPTH: usize = 8;

/// What `wmr sweep merge` is asked to join.
#[derive(Clone, Debug)]
pub struct MergeOptions {
    /// The shards' output folders, in any order.
    pub shards: Vec<PathBuf>,
    /// The merged sweep's folder.
    pub out: PathBuf,
    /// Which renderer draws the sweep plots.
    pub renderer: RendererChoice,
}

fn usage<T>(m: String) -> Result<T, Error> {
    Err(Error::Usage(m))
}

/// Reads and checks every shard, then writes the merged sweep into `out` as one transaction.
pub fn merge(opts: &MergeOptions) -> Result<SweepReport, Error> {
    crate::interrupt::install();
    let (dirs, out) = (opts.shards.as_slice(), opts.out.as_path());
    let start = Instant::now();
    if dirs.len() > MAX_SHARD_DIRS {
        return usage(format!(
            "{} shard folders: at most {MAX_SHARD_DIRS}",
            dirs.len()
        ));
    }
    refuse_out_among_shards(dirs, out)?;
    let infos: Vec<SweepInfo> = dirs
        .iter()
        .map(|d| SweepInfo::read(d))
        .collect::<Result<_, _>>()?;
    let count = check_shards(dirs, &infos)?;
    let first = &infos[0];
    let header = table::header(&first.keys, &first.metrics);
    let mut rows = Vec::new();
    let mut total_bytes = 0u64;
    for (dir, info) in dirs.iter().zip(&infos) {
        crate::interrupt::check()?;
        let t = read_shard_table(dir, info, &header, &mut total_bytes)?;
        rows.extend(t.rows);
    }
    rows.sort_by_key(|(i, _)| *i);
    let table = Table { header, rows };
    if first.render != SweepRender::None {
        for (dir, info) in dirs.iter().zip(&infos) {
            check_variant_folders(dir, info)?;
        }
    }
    let opened = Painter::open(opts.renderer)?;
    let tx = Transaction::folder(out)?;
    let staging = tx.path().to_path_buf();
    let rows_sha256 = table.write(&staging.join("sweep.csv"))?;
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
            crate::interrupt::check()?;
            link_tree(&dir.join("variants"), &variants, dir, 1)?;
        }
    }
    let info = SweepInfo {
        shard: None,
        rows: count,
        rows_sha256,
        failed: failed_rows(&table),
        plots,
        renderer: Some(opened.painter.kind().to_string()),
        ..first.clone()
    };
    info.write(&staging.join("sweep.json"))?;
    crate::interrupt::check()?;
    tx.commit()?;
    Ok(SweepReport {
        out_dir: out.to_path_buf(),
        info,
        seconds: start.elapsed().as_secs_f64(),
        renderer_fallback: opened.fallback,
    })
}

/// The merged folder must not be a shard's, nor hold one, nor lie inside one: the transaction
/// would replace it.
fn refuse_out_among_shards(dirs: &[PathBuf], out: &Path) -> Result<(), Error> {
    // `out` need not exist; its parent then tells where it will be.
    let resolved_out = std::fs::canonicalize(out).ok().or_else(|| {
        let parent = out.parent().filter(|p| !p.as_os_str().is_empty())?;
        Some(std::fs::canonicalize(parent).ok()?.join(out.file_name()?))
    });
    let Some(o) = resolved_out else {
        return Ok(());
    };
    for dir in dirs {
        if let Ok(d) = std::fs::canonicalize(dir)
            && (d.starts_with(&o) || o.starts_with(&d))
        {
            return usage(format!(
                "--out {} is shard folder {} or holds it or lies in it: the merge would replace the shard it reads; give another --out",
                shown::path(out),
                shown::path(dir)
            ));
        }
    }
    Ok(())
}

/// Every folder a shard of one sweep, run by one wmr, each shard once and none missing;
/// returns the number of variants.
fn check_shards(dirs: &[PathBuf], infos: &[SweepInfo]) -> Result<usize, Error> {
    let first = &infos[0];
    let first_dir = shown::path(&dirs[0]);
    for (dir, info) in dirs.iter().zip(infos) {
        let this = shown::path(dir);
        let Some(shard) = info.shard else {
            return usage(format!(
                "{this}: a whole sweep, not a shard: nothing to merge"
            ));
        };
        if info.sweep_sha256 != first.sweep_sha256 {
            return usage(format!(
                "{this} is a shard of another sweep than {first_dir} ({this} has sweep_sha256 {}, {first_dir} {}): merge the shards of one sweep file and base scenario",
                &info.sweep_sha256[..12],
                &first.sweep_sha256[..12]
            ));
        }
        if info.wmr_version != first.wmr_version {
            return usage(format!(
                "{this} was run by wmr {} and {first_dir} by wmr {}: run every shard with one version",
                shown::text(&info.wmr_version),
                shown::text(&first.wmr_version)
            ));
        }
        let first_shard = first.shard.expect("the first folder was checked first");
        if shard.count != first_shard.count || info.variants != first.variants {
            return usage(format!(
                "{this} is shard {shard} but {first_dir} is shard {first_shard}: the shards were split differently"
            ));
        }
        // One sweep file gives one of each; a difference means an edited sweep.json.
        let same = info.sweep == first.sweep
            && info.scenario == first.scenario
            && info.combine == first.combine
            && info.render == first.render
            && info.keys == first.keys
            && info.metrics == first.metrics;
        if !same {
            return usage(format!(
                "{this}/sweep.json has the sweep hash of {first_dir} but not the same sweep, scenario, keys, metrics, combine or render: an edited sweep.json"
            ));
        }
    }
    let n = first.shard.map_or(1, |s| s.count);
    let mut seen: HashMap<usize, &Path> = HashMap::new();
    for (dir, info) in dirs.iter().zip(infos) {
        let k = info.shard.map_or(0, |s| s.index);
        if let Some(other) = seen.insert(k, dir) {
            return usage(format!(
                "shard {k}/{n} is given twice: {} and {}",
                shown::path(other),
                shown::path(dir)
            ));
        }
    }
    if seen.len() < n {
        let missing: Vec<String> = (0..n)
            .filter(|k| !seen.contains_key(k))
            .take(20)
            .map(|k| format!("{k}/{n}"))
            .collect();
        let more = n - seen.len() - missing.len();
        let plural = n - seen.len() > 1;
        return usage(format!(
            "shard{} {}{} of this sweep {} missing (given: {})",
            if plural { "s" } else { "" },
            missing.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            },
            if plural { "are" } else { "is" },
            dirs.iter()
                .take(20)
                .map(|d| shown::path(d))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(first.variants)
}

/// A shard's `sweep.csv`, read within bounds (`total` counts the bytes of every shard read so
/// far), holding exactly its shard's variants in order and matching its recorded SHA-256.
fn read_shard_table(
    dir: &Path,
    info: &SweepInfo,
    header: &[String],
    total: &mut u64,
) -> Result<Table, Error> {
    let path = dir.join("sweep.csv");
    let label = shown::path(&path);
    let left = table::MAX_TABLE_BYTES.saturating_sub(*total);
    let bytes = wmr_base::infile::read_bytes(&path, left).map_err(|e| {
        Error::Usage(format!(
            "{label}: {e} (the shards' tables together may hold at most {} bytes)",
            table::MAX_TABLE_BYTES
        ))
    })?;
    *total += bytes.len() as u64;
    let t = Table::parse(&bytes, &label, header)?;
    let shard = info.shard.expect("checked: every folder is a shard");
    let expected: Vec<usize> = (shard.index..info.variants).step_by(shard.count).collect();
    if let Some(why) = coverage(&t, &expected, shard) {
        return usage(format!(
            "{label} does not hold shard {shard}'s {} variants, each once: {why} (an unfinished or edited shard?)",
            expected.len()
        ));
    }
    let sha = table::sha256_hex(&bytes);
    if sha != info.rows_sha256 {
        return usage(format!(
            "{label} does not match the SHA-256 of the rows its sweep.json recorded when the shard was written ({} there, {} here): the table was edited",
            &info.rows_sha256[..12],
            &sha[..12]
        ));
    }
    let failed = failed_rows(&t);
    if failed != info.failed {
        return usage(format!(
            "{label} has {failed} failed rows but its sweep.json says {}",
            info.failed
        ));
    }
    Ok(t)
}

/// What is wrong with a shard's rows against the variants it should hold, if anything.
fn coverage(t: &Table, expected: &[usize], shard: super::shard::Shard) -> Option<String> {
    let name = Sweep::variant_name;
    let mut line_of: HashMap<usize, usize> = HashMap::new();
    for (j, (i, _)) in t.rows.iter().enumerate() {
        if !shard.has(*i) || expected.binary_search(i).is_err() {
            return Some(format!(
                "row {} is {}, not a variant of this shard",
                j + 2,
                name(*i)
            ));
        }
        if let Some(first) = line_of.insert(*i, j + 2) {
            return Some(format!(
                "{} is there twice (rows {first} and {})",
                name(*i),
                j + 2
            ));
        }
    }
    if let Some(missing) = expected.iter().find(|i| !line_of.contains_key(i)) {
        return Some(format!(
            "{} is missing ({} of {} rows)",
            name(*missing),
            t.rows.len(),
            expected.len()
        ));
    }
    if let Some((j, (i, _))) = t
        .rows
        .iter()
        .enumerate()
        .find(|(j, (i, _))| *i != expected[*j])
    {
        return Some(format!("row {} is {}, out of order", j + 2, name(*i)));
    }
    None
}

/// A shard of a sweep that renders holds `variants/` with exactly one folder per variant of
/// its share (real folders, not links), and nothing else.
fn check_variant_folders(dir: &Path, info: &SweepInfo) -> Result<(), Error> {
    let variants = dir.join("variants");
    let label = shown::path(&variants);
    let render = match info.render {
        SweepRender::Frames => "frames",
        _ => "plots",
    };
    match std::fs::symlink_metadata(&variants) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return usage(format!("{label} is not a folder")),
        Err(_) => {
            return usage(format!(
                "{}: no variants/ folder, though the sweep renders `{render}`: an unfinished or edited shard",
                shown::path(dir)
            ));
        }
    }
    let shard = info.shard.expect("checked: every folder is a shard");
    let mut found = 0usize;
    let entries = std::fs::read_dir(&variants)
        .map_err(|e| Error::Usage(format!("{label}: cannot read: {e}")))?;
    for entry in entries {
        let entry = entry.map_err(|e| Error::Usage(format!("{label}: cannot read: {e}")))?;
        let name = entry.file_name();
        let index = name
            .to_str()
            .and_then(table::variant_index)
            .filter(|&i| i < info.variants && shard.has(i));
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if index.is_none() || !is_dir {
            return usage(format!(
                "{label} holds `{}`, which is not a folder of one of shard {shard}'s variants",
                shown::text(&name.to_string_lossy())
            ));
        }
        found += 1;
    }
    if found != info.rows {
        return usage(format!(
            "{label} holds {found} variant folders, but shard {shard} has {} variants",
            info.rows
        ));
    }
    Ok(())
}

/// Puts every file under `from` at the same place under `to`: a hard link where the file
/// system allows one, else a copy. `shard` names the folder in messages; `depth` counts the
/// folders walked into. Symbolic links and other non-regular entries are left out.
fn link_tree(from: &Path, to: &Path, shard: &Path, depth: usize) -> Result<(), Error> {
    if depth > MAX_TREE_DEPTH {
        return usage(format!(
            "{}: folders nested over {MAX_TREE_DEPTH} deep in {}/variants",
            shown::path(from),
            shown::path(shard)
        ));
    }
    let unreadable =
        |p: &Path, e: std::io::Error| Error::Usage(format!("{}: cannot read: {e}", shown::path(p)));
    for entry in std::fs::read_dir(from).map_err(|e| unreadable(from, e))? {
        let entry = entry.map_err(|e| unreadable(from, e))?;
        let src = entry.path();
        let dst = to.join(entry.file_name());
        let kind = entry.file_type().map_err(|e| unreadable(&src, e))?;
        if kind.is_dir() {
            create_dir(&dst)?;
            link_tree(&src, &dst, shard, depth + 1)?;
        } else if kind.is_file() && std::fs::hard_link(&src, &dst).is_err() {
            std::fs::copy(&src, &dst).map_err(|e| wmr_output::output::WriteError::new(&dst, e))?;
        }
    }
    Ok(())
}
