//! All-or-nothing outputs: a job writes into a hidden staging folder inside its output
//! directory and moves the files into place only once everything has succeeded. A job that
//! fails (a corrupt input, a stage that cannot fit, a volume with non-finite samples) leaves
//! the directory as it was. Every job with an output directory stages through this.

use crate::{PipelineError, Result};
use std::path::{Path, PathBuf};

/// The staging folder of one run.
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    committed: bool,
}

fn os(path: &Path) -> impl FnOnce(std::io::Error) -> PipelineError + '_ {
    move |error| PipelineError::Os {
        path: path.into(),
        error,
    }
}

impl Staging {
    /// Creates `out` (if needed) and an empty staging folder inside it.
    pub fn new(out: &Path) -> Result<Self> {
        crate::outputs::create_dir(out)?;
        let dir = out.join(format!(".fusemap-staging-{}", std::process::id()));
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(os(&dir))?;
        }
        crate::outputs::create_dir(&dir)?;
        Ok(Staging {
            out: out.into(),
            dir,
            committed: false,
        })
    }

    /// The staging folder: the job writes its outputs here under their final names.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where the output `name` (a file or folder relative to the output directory) is staged.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Moves everything staged into the output directory, replacing outputs of an earlier
    /// run with the same names, and returns the names moved.
    pub fn commit(mut self) -> Result<Vec<String>> {
        let mut moved = Vec::new();
        let entries = std::fs::read_dir(&self.dir).map_err(os(&self.dir))?;
        for entry in entries {
            let entry = entry.map_err(os(&self.dir))?;
            let name = entry.file_name();
            let target = self.out.join(&name);
            if target.is_dir() {
                std::fs::remove_dir_all(&target).map_err(os(&target))?;
            }
            std::fs::rename(entry.path(), &target).map_err(os(&target))?;
            moved.push(name.to_string_lossy().into_owned());
        }
        std::fs::remove_dir(&self.dir).map_err(os(&self.dir))?;
        self.committed = true;
        moved.sort();
        Ok(moved)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: a staging folder that cannot be removed is only clutter.
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_moves_and_drop_discards() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir_all(out.join("plots")).unwrap();
        std::fs::write(out.join("plots/old.png"), b"old").unwrap();
        std::fs::write(out.join("keep.txt"), b"mine").unwrap();
        let s = Staging::new(&out).unwrap();
        std::fs::create_dir_all(s.path("plots")).unwrap();
        std::fs::write(s.path("plots/new.png"), b"new").unwrap();
        std::fs::write(s.path("map.ply"), b"ply").unwrap();
        assert_eq!(s.commit().unwrap(), ["map.ply", "plots"]);
        assert!(out.join("plots/new.png").is_file() && !out.join("plots/old.png").exists());
        assert_eq!(std::fs::read(out.join("keep.txt")).unwrap(), b"mine");

        let failed = Staging::new(&out).unwrap();
        std::fs::write(failed.path("map.glb"), b"half").unwrap();
        drop(failed);
        let names: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 3, "{names:?}");
        assert!(!out.join("map.glb").exists());
    }
}
