//! `rollsim merge`: the slices of a sharded sweep or campaign joined into
//! exactly the files one unsharded run writes, byte for byte. Every slice
//! 1..N must be there once, of the same sweep or campaign (same
//! definition, same rollsim build).

use std::path::{Path, PathBuf};

use super::adversarial::{merge_campaigns, Campaign, CampaignError, CAMPAIGN_FILE};
use super::shard::{check_slices, ShardError, SHARD_FILE};
use super::sweep::{merge_sweeps, SweepError, SweepMerge};

/// Slices that cannot be joined.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// The slices are not 1..N of one N.
    #[error(transparent)]
    Shards(#[from] ShardError),
    /// The output folder is one of the slices.
    #[error("--out {}: is one of the slices it joins: write the merged result elsewhere", out.display())]
    OutIsASlice {
        /// The folder.
        out: PathBuf,
    },
    /// The output folder cannot be prepared.
    #[error("{}: {source}", path.display())]
    Io {
        /// The folder or file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The first slice holds neither a sweep nor a campaign.
    #[error("{}: holds neither sweep.json nor campaign.json", dir.display())]
    Neither {
        /// The folder.
        dir: PathBuf,
    },
    /// A sweep's slices that do not join.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A campaign's slices that do not join.
    #[error(transparent)]
    Campaign(#[from] CampaignError),
}

/// What was joined.
#[derive(Debug)]
pub enum Merged {
    /// A sweep (the caller draws its heatmaps).
    Sweep(SweepMerge),
    /// A campaign and its `campaign.json`.
    Campaign(Campaign, PathBuf),
}

/// Joins the slices in `dirs` into `out`. A merged folder holds one whole
/// result: a slice's `shard.json` and old heatmaps there are removed.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, MergeError> {
    check_slices(dirs)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| MergeError::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let canonical = out.canonicalize().map_err(io(out))?;
    if dirs
        .iter()
        .any(|d| d.canonicalize().is_ok_and(|d| d == canonical))
    {
        return Err(MergeError::OutIsASlice {
            out: out.to_path_buf(),
        });
    }
    for entry in std::fs::read_dir(out).map_err(io(out))?.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == SHARD_FILE || name.starts_with("heatmap_") {
            std::fs::remove_file(entry.path()).map_err(io(&entry.path()))?;
        }
    }
    if dirs[0].join("sweep.json").exists() {
        Ok(Merged::Sweep(merge_sweeps(dirs, out)?))
    } else if dirs[0].join(CAMPAIGN_FILE).exists() {
        let (c, path) = merge_campaigns(dirs, out)?;
        Ok(Merged::Campaign(c, path))
    } else {
        Err(MergeError::Neither {
            dir: dirs[0].clone(),
        })
    }
}
