//! `rollsim merge DIR... --out DIR`: joins the slices of a sharded sweep
//! (`rollsim sweep --shard K/N`) or adversarial campaign (`rollsim design
//! --adversarial N --shard K/N --out DIR`) into exactly the files one
//! unsharded run writes (`sweep.json`, `sweep.csv` and the heatmaps, or
//! `campaign.json`), byte for byte. Every slice 1..N must be there once,
//! of the same sweep or campaign (same definition, same rollsim build).

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use rollsim_core::experiments::adversarial::Campaign;

use super::shard::Shard;
use super::sweep::{read_rows, write_results, ShardFile, SweepSpec};

/// Arguments of `rollsim merge`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The slices' output folders (each with shard.json and sweep.json or campaign.json).
    #[arg(required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the joined result.
    #[arg(long)]
    pub out: PathBuf,
}

fn read_shard(dir: &Path) -> anyhow::Result<Shard> {
    let path = dir.join("shard.json");
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!(
            "cannot read {}: not the output of a --shard run",
            path.display()
        )
    })?;
    let f: ShardFile = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a shard.json", path.display()))?;
    Ok(f.shard)
}

/// Checks that the slices are 1..N of one N, each once.
fn check_shards(dirs: &[PathBuf]) -> anyhow::Result<()> {
    let mut by_k: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut n = None;
    for d in dirs {
        let s = read_shard(d)?;
        if *n.get_or_insert(s.n) != s.n {
            bail!(
                "{}: shard {s} is of {} slices, the others of {}",
                d.display(),
                s.n,
                n.unwrap_or(0)
            );
        }
        if let Some(other) = by_k.insert(s.k, d) {
            bail!(
                "shard {s} is given twice: {} and {}",
                other.display(),
                d.display()
            );
        }
    }
    let n = n.unwrap_or(0);
    let missing: Vec<String> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!("shard(s) {} missing", missing.join(", "));
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    check_shards(&args.dirs)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let out = args.out.canonicalize()?;
    for d in &args.dirs {
        if d.canonicalize().is_ok_and(|d| d == out) {
            bail!(
                "--out {}: is one of the slices it joins: write the merged result elsewhere",
                args.out.display()
            );
        }
    }
    // A merged folder holds one whole result: no slice's marker, no old heatmaps.
    for entry in std::fs::read_dir(&out)?.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == "shard.json" || name.starts_with("heatmap_") {
            std::fs::remove_file(entry.path())
                .with_context(|| format!("cannot remove the stale {}", entry.path().display()))?;
        }
    }
    if args.dirs[0].join("sweep.json").exists() {
        merge_sweep(&args)
    } else if args.dirs[0].join("campaign.json").exists() {
        merge_campaign(&args)
    } else {
        bail!(
            "{}: holds neither sweep.json nor campaign.json",
            args.dirs[0].display()
        )
    }
}

fn merge_sweep(args: &Args) -> anyhow::Result<()> {
    let spec = SweepSpec::read(&args.dirs[0])?;
    let mut rows = Vec::new();
    let mut seen = HashSet::new();
    for d in &args.dirs {
        if SweepSpec::read(d)? != spec {
            bail!(
                "{}: another sweep than {} (scenario, keys, controllers or rollsim build differ)",
                d.display(),
                args.dirs[0].display()
            );
        }
        for r in read_rows(&d.join("sweep.csv"), &spec)? {
            if !seen.insert((r.cell, r.controller.clone())) {
                bail!(
                    "{}: cell {} ({}) is in two slices",
                    d.display(),
                    r.cell,
                    r.controller
                );
            }
            rows.push(r);
        }
    }
    if rows.len() != spec.runs {
        bail!(
            "the slices hold {} of the sweep's {} runs: finish the slices first (a rerun of `rollsim sweep --shard K/N` continues one)",
            rows.len(),
            spec.runs
        );
    }
    let json = args.out.join("sweep.json");
    std::fs::write(&json, spec.to_text()?)
        .with_context(|| format!("cannot write {}", json.display()))?;
    let written = write_results(&args.out, &spec, &mut rows, true)?;
    println!(
        "merged {} slice(s): {} run(s); wrote {}, {} and {} heatmap file(s)",
        args.dirs.len(),
        rows.len(),
        json.display(),
        written[0].display(),
        written.len() - 1
    );
    Ok(())
}

fn read_campaign(dir: &Path) -> anyhow::Result<Campaign> {
    let path = dir.join("campaign.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let c: Campaign = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a campaign.json of this rollsim", path.display()))?;
    c.validate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(c)
}

fn merge_campaign(args: &Args) -> anyhow::Result<()> {
    let first = read_campaign(&args.dirs[0])?;
    let config = first.config.clone();
    let mut drives = Vec::new();
    let mut seen = HashSet::new();
    for d in &args.dirs {
        let c = read_campaign(d)?;
        if c.config != config {
            bail!(
                "{}: another campaign than {} (seed, drives, errors, dt, controllers or rollsim build differ)",
                d.display(),
                args.dirs[0].display()
            );
        }
        for drive in c.drives {
            if !seen.insert(drive.index) {
                bail!("{}: drive {} is in two slices", d.display(), drive.index);
            }
            drives.push(drive);
        }
    }
    if drives.len() != config.drives {
        bail!(
            "the slices hold {} of the campaign's {} drives",
            drives.len(),
            config.drives
        );
    }
    let campaign = Campaign::new(config, drives, true)?;
    let path = super::campaign::write_campaign(&args.out, &campaign)?;
    println!(
        "merged {} slice(s): {} drive(s) × {} controller(s); wrote {}",
        args.dirs.len(),
        campaign.drives.len(),
        campaign.config.controllers.len(),
        path.display()
    );
    Ok(())
}
