//! Which share of a sweep's variants this process runs: `--shard K/N` runs the variants i with
//! i mod N = K; without it, the array-job variables of the scheduler that started the process
//! (Slurm's `SLURM_ARRAY_TASK_ID`, Kubernetes Indexed Jobs' `JOB_COMPLETION_INDEX` with
//! `--shards N`) say it.

use std::fmt;

use crate::Error;

/// The most shards a sweep is split into.
pub const MAX_SHARDS: usize = 100_000;

/// Shard `index` of `count` (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 || count > MAX_SHARDS {
            return Err(ShardError::Count(count));
        }
        if index >= count {
            return Err(ShardError::NoSuchShard { index, count });
        }
        Ok(Self { index, count })
    }

    /// Whether variant `i` is this shard's.
    pub fn has(&self, i: usize) -> bool {
        i % self.count == self.index
    }

    /// How many of `variants` variants are this shard's.
    pub fn len(&self, variants: usize) -> usize {
        variants.saturating_sub(self.index).div_ceil(self.count)
    }
}

/// A shard that does not exist.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("the shard count must be 1 to {MAX_SHARDS} (got {0})")]
    Count(usize),
    #[error(
        "shard {index} of {count} does not exist: shards are numbered 0 to {}",
        .count - 1
    )]
    NoSuchShard { index: usize, count: usize },
}

/// Where a shard came from, for the terminal.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardSource {
    Flag,
    Slurm,
    Kubernetes,
}

impl ShardSource {
    /// The scheduler's variable that gave the shard (`None` for `--shard`).
    pub fn variable(&self) -> Option<&'static str> {
        match self {
            ShardSource::Flag => None,
            ShardSource::Slurm => Some("SLURM_ARRAY_TASK_ID"),
            ShardSource::Kubernetes => Some("JOB_COMPLETION_INDEX"),
        }
    }
}

/// The shard to run: `--shard`, else a Slurm array task, else a Kubernetes Indexed Job's pod
/// (which needs `--shards N`, the Job's completions); `None` runs every variant. `env` reads
/// a variable (the process environment in `wmr`, a map in tests).
pub fn resolve(
    flag: Option<Shard>,
    shards: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<(Shard, ShardSource)>, Error> {
    if let Some(s) = flag {
        if shards.is_some_and(|n| n != s.count) {
            return Err(Error::Usage(format!(
                "--shard {s} and --shards {} disagree on the shard count",
                shards.unwrap_or(0)
            )));
        }
        return Ok(Some((s, ShardSource::Flag)));
    }
    let var = |name: &str| -> Result<Option<usize>, Error> {
        match env(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<usize>()
                .map(Some)
                .map_err(|_| Error::Usage(format!("{name} is `{v}`, not a whole number"))),
        }
    };
    let usage = |m: String| Error::Usage(m);
    if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
        let count = match (var("SLURM_ARRAY_TASK_COUNT")?, shards) {
            (Some(c), _) => c,
            (None, Some(n)) => n,
            (None, None) => {
                return Err(usage(
                    "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give --shards N"
                        .into(),
                ));
            }
        };
        // `--array=1-8` numbers tasks from 1, `--array=0-14:2` in steps of 2.
        let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = var("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let offset = id.checked_sub(min).filter(|o| o % step == 0).ok_or_else(|| {
            usage(format!(
                "SLURM_ARRAY_TASK_ID {id} is not on the array's grid (SLURM_ARRAY_TASK_MIN {min}, SLURM_ARRAY_TASK_STEP {step})"
            ))
        })?;
        let shard = Shard::new(offset / step, count)
            .map_err(|e| usage(format!("from SLURM_ARRAY_TASK_ID {id}: {e}")))?;
        return Ok(Some((shard, ShardSource::Slurm)));
    }
    if let Some(index) = var("JOB_COMPLETION_INDEX")? {
        let Some(count) = shards else {
            return Err(usage(format!(
                "JOB_COMPLETION_INDEX is {index} (a Kubernetes Indexed Job): give --shards N, the Job's completions"
            )));
        };
        let shard = Shard::new(index, count)
            .map_err(|e| usage(format!("from JOB_COMPLETION_INDEX: {e}")))?;
        return Ok(Some((shard, ShardSource::Kubernetes)));
    }
    match shards {
        Some(n) => Err(usage(format!(
            "--shards {n} needs --shard K/{n}, or SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX set by the scheduler"
        ))),
        None => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn shards_partition_the_variants() {
        let shards: Vec<Shard> = (0..3).map(|k| Shard::new(k, 3).unwrap()).collect();
        for i in 0..10 {
            assert_eq!(shards.iter().filter(|s| s.has(i)).count(), 1);
        }
        let lens: Vec<usize> = shards.iter().map(|s| s.len(10)).collect();
        assert_eq!(lens, [4, 3, 3]);
        assert_eq!(Shard::new(4, 5).unwrap().len(3), 0);
    }

    #[test]
    fn a_shard_that_does_not_exist_says_why() {
        assert_eq!(
            Shard::new(4, 4).unwrap_err().to_string(),
            "shard 4 of 4 does not exist: shards are numbered 0 to 3"
        );
        assert_eq!(Shard::new(0, 0), Err(ShardError::Count(0)));
        assert!(Shard::new(0, MAX_SHARDS + 1).is_err());
    }

    #[test]
    fn schedulers_variables_give_the_shard() {
        let none = env(&[]);
        assert_eq!(resolve(None, None, &none).unwrap(), None);
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ]);
        assert_eq!(
            resolve(None, None, &slurm).unwrap(),
            Some((Shard::new(3, 4).unwrap(), ShardSource::Slurm))
        );
        let from_one = env(&[
            ("SLURM_ARRAY_TASK_ID", "8"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]);
        assert_eq!(
            resolve(None, None, &from_one).unwrap().unwrap().0,
            Shard::new(7, 8).unwrap()
        );
        let stepped = env(&[
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ]);
        assert_eq!(
            resolve(None, None, &stepped).unwrap().unwrap().0,
            Shard::new(3, 4).unwrap()
        );
        let k8s = env(&[("JOB_COMPLETION_INDEX", "1")]);
        assert_eq!(
            resolve(None, Some(3), &k8s).unwrap(),
            Some((Shard::new(1, 3).unwrap(), ShardSource::Kubernetes))
        );
        // The flag wins over the environment.
        let flag = Shard::new(0, 2).unwrap();
        assert_eq!(resolve(Some(flag), None, &slurm).unwrap().unwrap().0, flag);
    }

    #[test]
    fn inconsistent_settings_are_refused_with_the_variable_named() {
        let msg = |r: Result<Option<(Shard, ShardSource)>, Error>| r.unwrap_err().to_string();
        assert!(
            msg(resolve(None, None, env(&[("JOB_COMPLETION_INDEX", "1")]))).contains("--shards N")
        );
        assert!(
            msg(resolve(
                None,
                Some(2),
                env(&[("JOB_COMPLETION_INDEX", "2")])
            ))
            .contains("JOB_COMPLETION_INDEX")
        );
        assert!(
            msg(resolve(None, None, env(&[("SLURM_ARRAY_TASK_ID", "x")])))
                .contains("SLURM_ARRAY_TASK_ID is `x`")
        );
        assert!(
            msg(resolve(None, None, env(&[("SLURM_ARRAY_TASK_ID", "1")])))
                .contains("SLURM_ARRAY_TASK_COUNT")
        );
        assert!(msg(resolve(None, Some(4), env(&[]))).contains("--shards 4 needs"));
        let flag = Shard::new(0, 2).unwrap();
        assert!(msg(resolve(Some(flag), Some(3), env(&[]))).contains("disagree"));
    }
}
