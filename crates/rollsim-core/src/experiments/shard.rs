//! `--shard K/N`: the K-th of N deterministic slices of a sweep or an
//! adversarial campaign, for a cluster's job array (one task per slice, then
//! `rollsim merge`). Item `i` (a sweep's cell, a campaign's drive) belongs to
//! slice `i mod N + 1`: round robin, so neighbouring cells (which cost about
//! the same) spread over the slices.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::output::{write_files, OutputError};

/// Most slices of one job.
pub const MAX_SHARDS: usize = 100_000;

/// The K-th (1-based) of N slices (1 ≤ K ≤ N ≤ [`MAX_SHARDS`], also when
/// read from a file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "ShardParts")]
pub struct Shard {
    /// Which slice, 1..=n.
    pub k: usize,
    /// How many slices.
    pub n: usize,
}

impl Shard {
    /// Whether item `i` (0-based) is in this slice.
    pub fn contains(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// A shard as written in a file, before its check.
#[derive(Deserialize)]
struct ShardParts {
    k: usize,
    n: usize,
}

impl TryFrom<ShardParts> for Shard {
    type Error = ShardSyntax;
    fn try_from(p: ShardParts) -> Result<Self, ShardSyntax> {
        if p.k == 0 || p.k > p.n || p.n > MAX_SHARDS {
            return Err(ShardSyntax {
                text: format!("{}/{}", p.k, p.n),
            });
        }
        Ok(Self { k: p.k, n: p.n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// A `K/N` that is not a shard.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("`{text}`: a shard is K/N with 1 ≤ K ≤ N ≤ {MAX_SHARDS}, e.g. 2/8")]
pub struct ShardSyntax {
    /// What was given.
    pub text: String,
}

impl std::str::FromStr for Shard {
    type Err = ShardSyntax;
    /// Parses `K/N` with 1 ≤ K ≤ N ≤ [`MAX_SHARDS`].
    fn from_str(s: &str) -> Result<Self, ShardSyntax> {
        let bad = || ShardSyntax {
            text: s.to_string(),
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Self::try_from(ShardParts { k, n }).map_err(|_| bad())
    }
}

/// `shard.json` of a sharded sweep or campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// Which slice this folder holds.
    pub shard: Shard,
}

/// The marker file of a slice's folder.
pub const SHARD_FILE: &str = "shard.json";

/// A set of slices that cannot be joined.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// A folder without a readable `shard.json`.
    #[error("cannot read {}: not the output of a --shard run", path.display())]
    NotASlice {
        /// The `shard.json` looked for.
        path: PathBuf,
    },
    /// A `shard.json` that does not parse.
    #[error("{}: not a shard.json", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
    },
    /// Slices of different N.
    #[error("{}: shard {shard} is of {} slices, the others of {others}", dir.display(), shard.n)]
    OtherN {
        /// The folder.
        dir: PathBuf,
        /// Its slice.
        shard: Shard,
        /// The N of the folders before it.
        others: usize,
    },
    /// One slice twice.
    #[error("shard {shard} is given twice: {} and {}", first.display(), second.display())]
    Twice {
        /// The slice.
        shard: Shard,
        /// Its first folder.
        first: PathBuf,
        /// Its second folder.
        second: PathBuf,
    },
    /// Slices missing.
    #[error("shard(s) {} missing", .missing.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "))]
    Missing {
        /// The slices not given.
        missing: Vec<Shard>,
    },
}

/// Reads `DIR/shard.json`; `None` when the folder has none.
pub fn read_shard(dir: &Path) -> Result<Option<Shard>, ShardError> {
    let path = dir.join(SHARD_FILE);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(None);
    };
    serde_json::from_str::<ShardFile>(&text)
        .map(|f| Some(f.shard))
        .map_err(|_| ShardError::Malformed { path })
}

/// Writes `DIR/shard.json` (all or nothing).
pub fn write_shard(dir: &Path, shard: Shard) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(&ShardFile { shard }).unwrap_or_default() + "\n";
    write_files(dir, &[(SHARD_FILE, text.into_bytes())])
}

/// Checks that `dirs` hold the slices 1..N of one N, each once.
pub fn check_slices(dirs: &[PathBuf]) -> Result<(), ShardError> {
    let mut by_k: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut n = None;
    for d in dirs {
        let s = read_shard(d)?.ok_or_else(|| ShardError::NotASlice {
            path: d.join(SHARD_FILE),
        })?;
        let others = *n.get_or_insert(s.n);
        if others != s.n {
            return Err(ShardError::OtherN {
                dir: d.clone(),
                shard: s,
                others,
            });
        }
        if let Some(first) = by_k.insert(s.k, d) {
            return Err(ShardError::Twice {
                shard: s,
                first: first.to_path_buf(),
                second: d.clone(),
            });
        }
    }
    let n = n.unwrap_or(0);
    let missing: Vec<Shard> = (1..=n)
        .filter(|k| !by_k.contains_key(k))
        .map(|k| Shard { k, n })
        .collect();
    if !missing.is_empty() {
        return Err(ShardError::Missing { missing });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_cover_every_item_once() {
        let shards: Vec<Shard> = (1..=3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for i in 0..20 {
            assert_eq!(
                shards.iter().filter(|s| s.contains(i)).count(),
                1,
                "item {i}"
            );
        }
        assert!(shards[0].contains(0) && shards[1].contains(1) && shards[0].contains(3));
    }

    #[test]
    fn bad_shards_say_what_is_allowed() {
        for s in ["0/2", "3/2", "1", "a/b", "1/100001"] {
            let e = s.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains("K/N with 1 ≤ K ≤ N"), "{s}: {e}");
        }
    }
}
