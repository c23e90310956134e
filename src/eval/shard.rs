//! `Shard`: the k-th of n slices of a sweep's run list, so one sweep can run as a Slurm
//! array job. Runs are dealt round-robin (run i goes to shard i mod n + 1) so that every
//! shard gets a mix of the cheap and the expensive worlds and the shards finish together.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use crate::error::ShardError;

/// One slice of a run list: `index` of `count`, 1-based. `1/1` is the whole sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, 1..=count.
    pub index: usize,
    /// How many slices the run list is cut into.
    pub count: usize,
}

impl Shard {
    /// The whole run list.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Slice `index` of `count`, if 1 <= index <= count.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        if index == 0 || count == 0 || index > count {
            return Err(ShardError(format!("{index}/{count}")));
        }
        Ok(Shard { index, count })
    }

    /// Whether the run at `position` (0-based, in the sweep's canonical order) is in this slice.
    ///
    /// ```
    /// use rover_sim::eval::Shard;
    /// let second: Shard = "2/3".parse().unwrap();
    /// let mine: Vec<usize> = (0..7).filter(|&i| second.contains(i)).collect();
    /// assert_eq!(mine, [1, 4]);
    /// ```
    pub fn contains(self, position: usize) -> bool {
        position % self.count == self.index - 1
    }

    /// Whether this is the whole run list.
    pub fn is_whole(self) -> bool {
        self.count == 1
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(text: &str) -> Result<Shard, ShardError> {
        let bad = || ShardError(text.to_string());
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(index, count).map_err(|_| bad())
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slices_of_a_run_list_cover_it_once() {
        for count in 1..=5 {
            let shards: Vec<Shard> = (1..=count).map(|index| Shard { index, count }).collect();
            for position in 0..17 {
                let owners = shards.iter().filter(|s| s.contains(position)).count();
                assert_eq!(owners, 1, "run {position} of {count} shards");
            }
        }
    }

    #[test]
    fn bad_shards_are_refused() {
        for text in ["0/2", "3/2", "1/0", "2", "a/b", "", "1/2/3", "-1/2"] {
            assert!(text.parse::<Shard>().is_err(), "{text}");
        }
        assert_eq!(" 2 / 4".parse::<Shard>(), Ok(Shard { index: 2, count: 4 }));
        assert_eq!(Shard::WHOLE.to_string(), "1/1");
    }
}
