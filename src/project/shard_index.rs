//! Which shard of a job this process runs: `--index I --count N` (or `--shard I/N`), else
//! Kubernetes Indexed Jobs' JOB_COMPLETION_INDEX, else Slurm arrays' SLURM_ARRAY_TASK_ID; all
//! 0-based. The one resolver of batch rendering and of plan / run-shard / merge.

use serde::Serialize;

use crate::{Error, Result};

/// This process's share of a job: the items `k` with `k % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ShardIndex {
    /// 0-based shard index, below `count`.
    pub index: u32,
    /// Number of shards, at least 1.
    pub count: u32,
    /// Where the index came from.
    pub source: ShardSource,
}

/// Where a shard index came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShardSource {
    /// `--index` / `--count` (or `--shard I/N`).
    Flags,
    /// JOB_COMPLETION_INDEX (Kubernetes Indexed Job).
    Kubernetes,
    /// SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN when set).
    Slurm,
    /// Nothing given: the whole job (0 of 1).
    Single,
}

impl ShardIndex {
    /// The whole job in one process.
    pub const SINGLE: Self = Self { index: 0, count: 1, source: ShardSource::Single };

    /// Whether item `k` (0-based, in the job's fixed order) belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count as usize == self.index as usize
    }
}

/// Parse `I/N` (the `--shard` form).
pub fn parse_shard(text: &str) -> Result<(u32, u32)> {
    let bad = || Error::InvalidInput(format!("shard '{text}': expected I/N with 0 <= I < N (0-based)"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    Ok((i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?))
}

fn env_u32(env: &dyn Fn(&str) -> Option<String>, name: &str) -> Result<Option<u32>> {
    match env(name) {
        None => Ok(None),
        Some(v) if v.trim().is_empty() => Ok(None),
        Some(v) => v
            .trim()
            .parse()
            .map(Some)
            .map_err(|_| Error::InvalidInput(format!("{name}='{v}' is not a non-negative integer"))),
    }
}

/// Resolve the shard from flags, else the environment (`env` looks a variable up; pass
/// `|k| std::env::var(k).ok()`). The count comes from `--count`, else SLURM_ARRAY_TASK_COUNT for
/// Slurm; an index without a count, a zero count or an index not below the count is an error.
pub fn resolve_shard(
    index: Option<u32>,
    count: Option<u32>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<ShardIndex> {
    let (index, source, count) = if let Some(i) = index {
        (i, ShardSource::Flags, count)
    } else if let Some(i) = env_u32(env, "JOB_COMPLETION_INDEX")? {
        (i, ShardSource::Kubernetes, count)
    } else if let Some(task) = env_u32(env, "SLURM_ARRAY_TASK_ID")? {
        let min = env_u32(env, "SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let i = task.checked_sub(min).ok_or_else(|| {
            Error::InvalidInput(format!("SLURM_ARRAY_TASK_ID {task} is below SLURM_ARRAY_TASK_MIN {min}"))
        })?;
        (i, ShardSource::Slurm, count.or(env_u32(env, "SLURM_ARRAY_TASK_COUNT")?))
    } else {
        return match count {
            None | Some(1) => Ok(ShardIndex::SINGLE),
            Some(n) => Err(Error::InvalidInput(format!(
                "--count {n} without a shard index (--index, JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID)"
            ))),
        };
    };
    let what = match source {
        ShardSource::Flags => "--index",
        ShardSource::Kubernetes => "JOB_COMPLETION_INDEX",
        _ => "SLURM_ARRAY_TASK_ID",
    };
    let count = count.ok_or_else(|| Error::InvalidInput(format!("{what} {index} needs a shard count (--count N)")))?;
    if count == 0 || index >= count {
        return Err(Error::InvalidInput(format!(
            "shard {index} of {count}: the index must be below the count (0-based)"
        )));
    }
    Ok(ShardIndex { index, count, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| (*v).to_string())
    }

    #[test]
    fn flags_win_over_the_environment() {
        let e = env(&[("JOB_COMPLETION_INDEX", "3"), ("SLURM_ARRAY_TASK_ID", "5")]);
        let s = resolve_shard(Some(1), Some(4), &e).unwrap();
        assert_eq!((s.index, s.count, s.source), (1, 4, ShardSource::Flags));
        let s = resolve_shard(None, Some(4), &e).unwrap();
        assert_eq!((s.index, s.source), (3, ShardSource::Kubernetes));
    }

    #[test]
    fn slurm_is_rebased_on_its_first_task_and_counts_itself() {
        let e = env(&[("SLURM_ARRAY_TASK_ID", "12"), ("SLURM_ARRAY_TASK_MIN", "10"), ("SLURM_ARRAY_TASK_COUNT", "4")]);
        let s = resolve_shard(None, None, &e).unwrap();
        assert_eq!((s.index, s.count, s.source), (2, 4, ShardSource::Slurm));
    }

    #[test]
    fn nothing_given_is_the_whole_job_and_bad_values_are_errors() {
        assert_eq!(resolve_shard(None, None, &env(&[])).unwrap(), ShardIndex::SINGLE);
        assert!(resolve_shard(Some(4), Some(4), &env(&[])).is_err());
        assert!(resolve_shard(Some(0), None, &env(&[])).is_err());
        assert!(resolve_shard(None, Some(3), &env(&[])).is_err());
        assert!(resolve_shard(None, Some(2), &env(&[("JOB_COMPLETION_INDEX", "x")])).is_err());
        assert_eq!(parse_shard("2/5").unwrap(), (2, 5));
        assert!(parse_shard("2").is_err());
    }

    #[test]
    fn shards_partition_the_items() {
        let shards: Vec<ShardIndex> = (0..3).map(|i| resolve_shard(Some(i), Some(3), &env(&[])).unwrap()).collect();
        for k in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.owns(k)).count(), 1, "item {k}");
        }
    }
}
