//! What a sweep covers: the mode (exhaustive or sampled), the n range and the shard.

use crate::datapath::{N_MAX, N_MIN};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Exhaustive is the default when codes × exponents is at most this.
pub const EXHAUSTIVE_LIMIT: u64 = 1 << 30;
/// Default sample count of a sampled sweep (per config).
pub const DEFAULT_SAMPLES: u64 = 1 << 24;
/// The most samples per config a sampled sweep takes (2^40: hours on a cluster, far below
/// where the accumulators could overflow).
pub const MAX_SAMPLES: u64 = 1 << 40;
/// Default seed.
pub const DEFAULT_SEED: u64 = 1;

/// How the (x, n) space is covered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Mode {
    /// Every input code × every n in range.
    Exhaustive,
    /// Stratified sampling (about `samples` grid samples) plus the hard cases.
    Sampled {
        /// About this many grid samples (split equally over the n in range).
        samples: u64,
        /// Seed of the SplitMix64 streams (one per n).
        seed: u64,
    },
}

/// The variable that gives `--shard auto` the shard count where the engine does not (a
/// Kubernetes Indexed Job).
pub const COUNT_VAR: &str = "GLINT_SHARD_COUNT";

/// One shard of a sweep: `k` of `of` (0-based `k`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard's index, `0..of`.
    pub k: u32,
    /// How many shards the sweep is split into.
    pub of: u32,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 0, of: 1 };

    /// Parse `K/N` with 0 ≤ K < N.
    ///
    /// ```
    /// use glint::sweep::Shard;
    /// assert_eq!(Shard::parse("1/4").unwrap(), Shard { k: 1, of: 4 });
    /// assert!(Shard::parse("5/4").is_err());
    /// assert!(Shard::parse("x").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || {
            Error::Input(format!(
                "--shard '{s}' is not K/N with 0 <= K < N (e.g. 0/4 .. 3/4)"
            ))
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, of): (u32, u32) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if of == 0 || k >= of {
            return Err(bad());
        }
        Ok(Shard { k, of })
    }

    /// The shard of this task of a batch job (`--shard auto`), from its environment, read
    /// through `get` (a variable's value, `None` when unset; empty counts as unset):
    ///
    /// - a Slurm job array: `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_MIN`, `_MAX` and
    ///   `_STEP` (default 1): index (ID − MIN)/STEP of (MAX − MIN)/STEP + 1; without MIN and
    ///   MAX, index ID of `SLURM_ARRAY_TASK_COUNT`. When both forms, or `GLINT_SHARD_COUNT`,
    ///   are given, they must agree.
    /// - a Kubernetes Indexed Job: index `JOB_COMPLETION_INDEX` of `GLINT_SHARD_COUNT` (the
    ///   Job controller does not pass the number of indexes).
    ///
    /// Anything else (neither set, non-numeric values, index ≥ count, an ID off the array's
    /// step) is an [`Error::Input`] naming the variables.
    ///
    /// ```
    /// use glint::sweep::Shard;
    /// let env = |vars: &'static [(&'static str, &'static str)]| {
    ///     move |k: &str| vars.iter().find(|v| v.0 == k).map(|v| v.1.to_string())
    /// };
    /// let slurm = env(&[("SLURM_ARRAY_TASK_ID", "7"), ("SLURM_ARRAY_TASK_MIN", "1"),
    ///                   ("SLURM_ARRAY_TASK_MAX", "9"), ("SLURM_ARRAY_TASK_STEP", "2")]);
    /// assert_eq!(Shard::from_env(&slurm).unwrap(), Shard { k: 3, of: 5 });
    /// let k8s = env(&[("JOB_COMPLETION_INDEX", "2"), ("GLINT_SHARD_COUNT", "8")]);
    /// assert_eq!(Shard::from_env(&k8s).unwrap(), Shard { k: 2, of: 8 });
    /// assert!(Shard::from_env(&env(&[])).is_err());
    /// ```
    pub fn from_env(get: &dyn Fn(&str) -> Option<String>) -> Result<Shard> {
        let var = |k: &str| get(k).filter(|v| !v.trim().is_empty());
        let num = |k: &str| -> Result<Option<u64>> {
            var(k)
                .map(|v| {
                    v.trim().parse::<u64>().map_err(|_| {
                        Error::Input(format!(
                            "--shard auto: {k}={v:?} is not a non-negative integer"
                        ))
                    })
                })
                .transpose()
        };
        let count = num(COUNT_VAR)?;
        let (k, of, from) = if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let listed = num("SLURM_ARRAY_TASK_COUNT")?;
            let (k, of) = match (num("SLURM_ARRAY_TASK_MIN")?, num("SLURM_ARRAY_TASK_MAX")?) {
                (Some(min), Some(max)) => {
                    let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
                    if step == 0 || min > max || id < min || id > max || (id - min) % step != 0 {
                        return Err(Error::Input(format!(
                            "--shard auto: SLURM_ARRAY_TASK_ID={id} is not one of the array \
                             {min}-{max}:{step} (SLURM_ARRAY_TASK_MIN, _MAX, _STEP)"
                        )));
                    }
                    let of = (max - min) / step + 1;
                    if listed.is_some_and(|c| c != of) {
                        return Err(Error::Input(format!(
                            "--shard auto: SLURM_ARRAY_TASK_COUNT={} but the array \
                             {min}-{max}:{step} has {of} tasks (a sparse array cannot be sharded; \
                             use --array=0-N)",
                            listed.unwrap_or_default()
                        )));
                    }
                    ((id - min) / step, of)
                }
                _ => match listed {
                    Some(of) => (id, of),
                    None => {
                        return Err(Error::Input(
                            "--shard auto: SLURM_ARRAY_TASK_ID is set but neither \
                             SLURM_ARRAY_TASK_COUNT nor SLURM_ARRAY_TASK_MIN/_MAX"
                                .into(),
                        ))
                    }
                },
            };
            if count.is_some_and(|c| c != of) {
                return Err(Error::Input(format!(
                    "--shard auto: {COUNT_VAR} (or --shard-count) is {} but the Slurm array \
                     has {of} tasks",
                    count.unwrap_or_default()
                )));
            }
            (k, of, "SLURM_ARRAY_TASK_ID")
        } else if let Some(k) = num("JOB_COMPLETION_INDEX")? {
            let of = count.ok_or_else(|| {
                Error::Input(format!(
                    "--shard auto: JOB_COMPLETION_INDEX={k} is set but not the shard count: \
                     set {COUNT_VAR} (the Job's completions) or give --shard-count N"
                ))
            })?;
            (k, of, "JOB_COMPLETION_INDEX")
        } else {
            return Err(Error::Input(
                "--shard auto: neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor \
                 JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set; give --shard K/N"
                    .into(),
            ));
        };
        if of == 0 || k >= of || of > u32::MAX as u64 {
            return Err(Error::Input(format!(
                "--shard auto: shard index {k} (from {from}) is not below the shard count {of}"
            )));
        }
        Ok(Shard {
            k: k as u32,
            of: of as u32,
        })
    }

    /// The shard `--shard ARG` names: `K/N`, or `auto` ([`Shard::from_env`] on the process
    /// environment, with `count`, from `--shard-count`, taking the place of
    /// `GLINT_SHARD_COUNT`). A `count` with `K/N` must equal N.
    pub fn from_arg(arg: &str, count: Option<u32>) -> Result<Shard> {
        let shard = if arg.trim() == "auto" {
            Shard::from_env(&|k| match count {
                Some(c) if k == COUNT_VAR => Some(c.to_string()),
                _ => std::env::var(k).ok(),
            })?
        } else {
            Shard::parse(arg)?
        };
        match count {
            Some(c) if c != shard.of => Err(Error::Input(format!(
                "--shard-count {c} contradicts --shard {arg} (of {})",
                shard.of
            ))),
            _ => Ok(shard),
        }
    }

    /// The chunk indices of this shard out of `c`.
    pub fn range(&self, c: usize) -> std::ops::Range<usize> {
        let (k, of) = (self.k as usize, self.of as usize);
        k * c / of..(k + 1) * c / of
    }
}

/// What a sweep covers (everything except the configs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Spec {
    /// Smallest n.
    pub n_lo: u16,
    /// Largest n.
    pub n_hi: u16,
    /// `None`: exhaustive where codes × n ≤ `exhaustive_limit`, else sampled with the
    /// defaults; `Some` forces a mode for every config.
    pub mode: Option<Mode>,
    /// The automatic choice's limit (default [`EXHAUSTIVE_LIMIT`]).
    pub exhaustive_limit: u64,
}

impl Default for Spec {
    fn default() -> Spec {
        Spec {
            n_lo: N_MIN,
            n_hi: N_MAX,
            mode: None,
            exhaustive_limit: EXHAUSTIVE_LIMIT,
        }
    }
}

impl Spec {
    /// The mode used for a config with `f_in` input fraction bits.
    ///
    /// ```
    /// use glint::sweep::{Mode, Spec};
    /// let s = Spec::default();
    /// assert_eq!(s.mode_for(16), Mode::Exhaustive);
    /// assert!(matches!(s.mode_for(24), Mode::Sampled { .. }));
    /// ```
    pub fn mode_for(&self, f_in: u32) -> Mode {
        if let Some(m) = self.mode {
            return m;
        }
        let total = ((1u64 << f_in) + 1).saturating_mul((self.n_hi - self.n_lo + 1) as u64);
        if total <= self.exhaustive_limit {
            Mode::Exhaustive
        } else {
            Mode::Sampled {
                samples: DEFAULT_SAMPLES,
                seed: DEFAULT_SEED,
            }
        }
    }

    /// Whether `n` is in the sweep's range.
    pub(super) fn has_n(&self, n: u16) -> bool {
        (self.n_lo..=self.n_hi).contains(&n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Shard::from_env` over exactly these variables.
    fn from(vars: &[(&str, &str)]) -> Result<Shard> {
        let vars: Vec<(String, String)> = vars
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        Shard::from_env(&move |k| vars.iter().find(|v| v.0 == k).map(|v| v.1.clone()))
    }

    fn err(vars: &[(&str, &str)]) -> String {
        from(vars).expect_err("must be refused").to_string()
    }

    #[test]
    fn slurm_array_from_zero() {
        // What sbatch --array=0-7 gives task 5 (all five variables).
        let vars = [
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ];
        assert_eq!(from(&vars).unwrap(), Shard { k: 5, of: 8 });
        // Only ID and COUNT.
        assert_eq!(
            from(&vars[..2]).unwrap(),
            Shard { k: 5, of: 8 },
            "ID with COUNT"
        );
        // GLINT_SHARD_COUNT agreeing is fine, disagreeing is not.
        let mut more = vars.to_vec();
        more.push((COUNT_VAR, "8"));
        assert_eq!(from(&more).unwrap(), Shard { k: 5, of: 8 });
        more.pop();
        more.push((COUNT_VAR, "4"));
        assert!(err(&more).contains("GLINT_SHARD_COUNT"), "{}", err(&more));
    }

    #[test]
    fn slurm_array_with_offset_and_step() {
        // --array=10-30:5 has tasks 10, 15, 20, 25, 30.
        let at = |id: &'static str| {
            [
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", "10"),
                ("SLURM_ARRAY_TASK_MAX", "30"),
                ("SLURM_ARRAY_TASK_STEP", "5"),
                ("SLURM_ARRAY_TASK_COUNT", "5"),
            ]
        };
        for (id, k) in [("10", 0), ("15", 1), ("20", 2), ("25", 3), ("30", 4)] {
            assert_eq!(from(&at(id)).unwrap(), Shard { k, of: 5 }, "task {id}");
        }
        // Without STEP the step is 1: --array=3-6 is 4 tasks.
        let vars = [
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
            ("SLURM_ARRAY_TASK_MAX", "6"),
        ];
        assert_eq!(from(&vars).unwrap(), Shard { k: 3, of: 4 });
        // An ID between steps, or outside the range.
        assert!(err(&at("12")).contains("not one of the array 10-30:5"));
        assert!(err(&at("35")).contains("not one of the array"));
        assert!(err(&at("5")).contains("not one of the array"));
    }

    #[test]
    fn sparse_slurm_array_is_refused() {
        // --array=1,3,7: MIN 1, MAX 7 but 3 tasks.
        let e = err(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ]);
        assert!(e.contains("has 7 tasks"), "{e}");
    }

    #[test]
    fn kubernetes_indexed_job() {
        let vars = [("JOB_COMPLETION_INDEX", "7"), (COUNT_VAR, "8")];
        assert_eq!(from(&vars).unwrap(), Shard { k: 7, of: 8 });
        let e = err(&vars[..1]);
        assert!(
            e.contains("GLINT_SHARD_COUNT") && e.contains("--shard-count"),
            "{e}"
        );
        let e = err(&[("JOB_COMPLETION_INDEX", "8"), (COUNT_VAR, "8")]);
        assert!(e.contains("index 8") && e.contains("count 8"), "{e}");
        // Slurm wins when both are set (a Job inside an array task is not a thing).
        let both = [
            ("JOB_COMPLETION_INDEX", "1"),
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
        ];
        assert_eq!(from(&both).unwrap(), Shard { k: 2, of: 4 });
    }

    #[test]
    fn bad_environments_are_one_line_errors() {
        let cases: &[(&[(&str, &str)], &str)] = &[
            (&[], "neither SLURM_ARRAY_TASK_ID"),
            (
                &[("SLURM_ARRAY_TASK_ID", "")],
                "neither SLURM_ARRAY_TASK_ID",
            ),
            (
                &[("SLURM_ARRAY_TASK_ID", "3")],
                "neither SLURM_ARRAY_TASK_COUNT",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "x"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                "SLURM_ARRAY_TASK_ID=\"x\" is not a non-negative integer",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "-1"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                "SLURM_ARRAY_TASK_ID=\"-1\"",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "4"),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
                "index 4 (from SLURM_ARRAY_TASK_ID) is not below the shard count 4",
            ),
            (
                &[
                    ("SLURM_ARRAY_TASK_ID", "0"),
                    ("SLURM_ARRAY_TASK_COUNT", "0"),
                ],
                "shard count 0",
            ),
            (
                &[("JOB_COMPLETION_INDEX", "0"), (COUNT_VAR, "eight")],
                "GLINT_SHARD_COUNT=\"eight\"",
            ),
            (
                &[("JOB_COMPLETION_INDEX", "0"), (COUNT_VAR, "4294967296")],
                "shard count 4294967296",
            ),
        ];
        for (vars, want) in cases {
            let e = err(vars);
            assert!(e.contains(want), "{vars:?}: {e:?} lacks {want:?}");
            assert!(!e.contains('\n'), "{e:?}");
        }
    }

    #[test]
    fn shard_count_must_match_an_explicit_shard() {
        assert_eq!(
            Shard::from_arg("1/4", Some(4)).unwrap(),
            Shard { k: 1, of: 4 }
        );
        let e = Shard::from_arg("1/4", Some(8)).unwrap_err().to_string();
        assert!(e.contains("--shard-count 8 contradicts --shard 1/4"), "{e}");
    }
}
