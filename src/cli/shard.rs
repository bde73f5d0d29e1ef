//! `--shard K/N`: the K-th of N deterministic slices of a sweep or an
//! adversarial campaign, for a cluster's job array (one task per slice, then
//! `rollsim merge`). Item `i` (a sweep's cell, a campaign's drive) belongs to
//! slice `i mod N + 1`: round robin, so neighbouring cells (which cost about
//! the same) spread over the slices.

use serde::{Deserialize, Serialize};

/// Most slices of one job.
pub const MAX_SHARDS: usize = 100_000;

/// The K-th (1-based) of N slices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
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

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// Parses `K/N` with 1 ≤ K ≤ N ≤ [`MAX_SHARDS`].
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: a shard is K/N with 1 ≤ K ≤ N ≤ {MAX_SHARDS}, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || k > n || n > MAX_SHARDS {
            return Err(bad());
        }
        Ok(Self { k, n })
    }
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
            let e = s.parse::<Shard>().unwrap_err();
            assert!(e.contains("K/N with 1 ≤ K ≤ N"), "{s}: {e}");
        }
    }
}
