//! The output manifest, `.fusemap-outputs.json`: for each job that wrote into a directory, the
//! names (files and folders at its top level) of its last output set. A rerun of a job drops
//! what its previous run wrote and did not write again (a stale `calibration/` beside a new
//! configuration, say); outputs of other jobs and files the user put there are kept.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The manifest's file name inside an output directory.
pub const FILE: &str = ".fusemap-outputs.json";

/// Output names per job.
#[derive(Debug, Default, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Manifest(pub BTreeMap<String, BTreeSet<String>>);

impl Manifest {
    /// Reads the manifest of `dir`; an absent one is empty. A damaged one is also read as
    /// empty (its outputs are then kept as if they were the user's) and a warning says so.
    pub fn read(dir: &Path) -> Self {
        let path = dir.join(FILE);
        match std::fs::read(&path) {
            Ok(bytes) => serde_json::from_slice(&bytes).unwrap_or_else(|e| {
                tracing::warn!(
                    "{}: not a fusemap output manifest ({e}); earlier outputs are kept",
                    path.display()
                );
                Manifest::default()
            }),
            Err(_) => Manifest::default(),
        }
    }

    /// Whether `name` belongs to `job`'s previous output set.
    pub fn owned_by(&self, job: &str, name: &str) -> bool {
        self.0.get(job).is_some_and(|names| names.contains(name))
    }

    /// The manifest after `job` wrote `names`: the job owns exactly those names, other jobs
    /// lose any of them and keep only names that `exists` still finds.
    pub fn replaced(
        &self,
        job: &str,
        names: &BTreeSet<String>,
        exists: impl Fn(&str) -> bool,
    ) -> Self {
        let mut jobs = BTreeMap::new();
        for (other, owned) in &self.0 {
            if other == job {
                continue;
            }
            let kept: BTreeSet<String> = owned
                .iter()
                .filter(|n| !names.contains(*n) && exists(n))
                .cloned()
                .collect();
            if !kept.is_empty() {
                jobs.insert(other.clone(), kept);
            }
        }
        jobs.insert(job.to_owned(), names.clone());
        Manifest(jobs)
    }
}
