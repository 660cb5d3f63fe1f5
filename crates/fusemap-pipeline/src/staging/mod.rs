//! All-or-nothing outputs. A job writes its whole output set into a staging folder beside its
//! output directory `DIR` (`.DIR.fusemap-staging-PID` in the same parent) and commits it in one
//! step:
//!
//! 1. entries of `DIR` the job does not own (the user's files, other jobs' outputs; see
//!    [`manifest`]) are hard-linked into the staging folder, with the updated manifest;
//! 2. the staging folder and `DIR` are swapped by one `renameat2(RENAME_EXCHANGE)`
//!    ([`exchange`]): before it `DIR` is wholly the old set, after it wholly the new one;
//! 3. the old tree, now at the staging path, is removed.
//!
//! A job holds an exclusive lock on `DIR` (`flock` on the directory) from start to commit, so
//! two runs cannot interleave their outputs; the second is refused with a message naming the
//! directory. Staging folders left behind by killed processes are removed by the next job on
//! the same directory (it holds the lock, so no live process can be staging there).
//!
//! Where the swap is not possible (not Linux, a file system that refuses it, `DIR` a mount
//! point, the parent not writable, or the working directory inside `DIR`), the job stages
//! inside `DIR` and moves its outputs one by one, and says so in a warning.

pub mod carry;
mod exchange;
pub mod manifest;

use crate::{PipelineError, Result};
use manifest::Manifest;
use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The staging folder of one run, holding the lock on its output directory.
pub struct Staging {
    out: PathBuf,
    dir: PathBuf,
    job: String,
    swap: bool,
    committed: bool,
    _lock: File,
}

fn os(path: &Path) -> impl FnOnce(std::io::Error) -> PipelineError + '_ {
    move |error| PipelineError::Os {
        path: path.into(),
        error,
    }
}

/// The mark in a staging folder's name (`.DIR.fusemap-staging-<pid>` beside `DIR`, or
/// `.fusemap-staging-<pid>` inside it where `DIR` cannot be swapped).
pub const STAGING: &str = ".fusemap-staging-";

impl Staging {
    /// Creates `out` (if needed), takes its lock, removes stale staging folders and creates an
    /// empty staging folder for `job` (the command's name: its previous outputs in `out` are
    /// the ones a commit replaces).
    pub fn new(out: &Path, job: &str) -> Result<Self> {
        crate::outputs::create_dir(out)?;
        let out = out.canonicalize().map_err(os(out))?;
        let lock = lock(&out)?;
        let swap_parent = swap_parent(&out);
        let prefix = match &swap_parent {
            Some(_) => format!(".{}{STAGING}", file_name(&out)),
            None => STAGING.to_owned(),
        };
        let parent = swap_parent.clone().unwrap_or_else(|| out.clone());
        remove_stale(&parent, &prefix);
        remove_stale(&out, STAGING);
        let dir = parent.join(format!("{prefix}{}", std::process::id()));
        if swap_parent.is_none() {
            tracing::warn!(
                "{}: outputs will be moved in one file at a time (the directory cannot be \
                 swapped in one step here); a run killed while moving them leaves a mixture",
                out.display()
            );
        }
        crate::outputs::create_dir(&dir)?;
        Ok(Staging {
            out,
            dir,
            job: job.to_owned(),
            swap: swap_parent.is_some(),
            committed: false,
            _lock: lock,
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

    /// Replaces this job's previous output set in the output directory with everything staged,
    /// keeping what the job does not own, and returns the names written.
    pub fn commit(mut self) -> Result<Vec<String>> {
        let names = self.staged_names()?;
        let old = Manifest::read(&self.out);
        let manifest = old.replaced(&self.job, &names, |n| self.out.join(n).exists());
        let text = serde_json::to_vec_pretty(&manifest).expect("a manifest serialises");
        let manifest_path = self.dir.join(manifest::FILE);
        std::fs::write(&manifest_path, text).map_err(os(&manifest_path))?;
        if !(self.swap && self.swap_in(&names, &old)?) {
            self.move_in(&names, &old)?;
        }
        self.committed = true;
        Ok(names.into_iter().collect())
    }

    fn staged_names(&self) -> Result<BTreeSet<String>> {
        let mut names = BTreeSet::new();
        for entry in std::fs::read_dir(&self.dir).map_err(os(&self.dir))? {
            let name = entry.map_err(os(&self.dir))?.file_name();
            names.insert(name.to_string_lossy().into_owned());
        }
        Ok(names)
    }

    /// The entries of the output directory that the new set keeps: neither replaced by a new
    /// output nor part of this job's previous set, nor fusemap's own bookkeeping.
    fn kept(&self, names: &BTreeSet<String>, old: &Manifest) -> Result<Vec<String>> {
        let mut kept = Vec::new();
        for entry in std::fs::read_dir(&self.out).map_err(os(&self.out))? {
            let name = entry.map_err(os(&self.out))?.file_name();
            let name = name.to_string_lossy().into_owned();
            let ours = names.contains(&name) || old.owned_by(&self.job, &name);
            if !ours && name != manifest::FILE && !name.starts_with(STAGING) {
                kept.push(name);
            }
        }
        Ok(kept)
    }

    /// Carries the kept entries into the staging folder and swaps it with the output
    /// directory. Returns false (nothing changed in the output directory) where the file
    /// system refuses the swap.
    fn swap_in(&self, names: &BTreeSet<String>, old: &Manifest) -> Result<bool> {
        for name in self.kept(names, old)? {
            let to = self.dir.join(&name);
            carry::carry(&self.out.join(&name), &to).map_err(os(&to))?;
        }
        let permissions = std::fs::metadata(&self.out).map_err(os(&self.out))?;
        std::fs::set_permissions(&self.dir, permissions.permissions()).map_err(os(&self.dir))?;
        if let Err(e) = exchange::exchange(&self.dir, &self.out) {
            tracing::warn!(
                "{}: cannot swap in the new outputs in one step ({e}); moving them one by one",
                self.out.display()
            );
            return Ok(false);
        }
        // The staging path now holds the old tree: best effort, as a leftover is removed by the
        // next job on this directory.
        let _ = std::fs::remove_dir_all(&self.dir);
        Ok(true)
    }

    /// The fallback commit: moves the staged outputs in one by one and removes the job's
    /// previous outputs that the new set does not have.
    fn move_in(&self, names: &BTreeSet<String>, old: &Manifest) -> Result<()> {
        if let Some(previous) = old.0.get(&self.job) {
            for name in previous.difference(names) {
                remove(&self.out.join(name))?;
            }
        }
        for name in names.iter().map(String::as_str).chain([manifest::FILE]) {
            let (from, to) = (self.dir.join(name), self.out.join(name));
            if to.is_dir() {
                remove(&to)?;
            }
            std::fs::rename(&from, &to).map_err(os(&to))?;
        }
        let _ = std::fs::remove_dir_all(&self.dir);
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: a staging folder that cannot be removed is only clutter, and the
            // next job on this directory removes it.
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The exclusive lock on the output directory `out`.
fn lock(out: &Path) -> Result<File> {
    let file = File::open(out).map_err(os(out))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(PipelineError::Invalid(format!(
            "{}: another fusemap process is writing to this output directory (it holds the \
             directory's lock); wait for it to finish or choose another --out",
            out.display()
        ))),
        Err(std::fs::TryLockError::Error(error)) => Err(PipelineError::Os {
            path: out.into(),
            error,
        }),
    }
}

/// The parent folder in which `out` can be swapped with a sibling, or None where it cannot:
/// no parent, a parent on another file system (`out` a mount point), a parent that is not
/// writable, or the working directory inside `out` (a swap would leave it in the old tree).
fn swap_parent(out: &Path) -> Option<PathBuf> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    let parent = out.parent()?;
    if std::env::current_dir()
        .and_then(|d| d.canonicalize())
        .is_ok_and(|d| d.starts_with(out))
    {
        return None;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let (a, b) = (
            std::fs::metadata(out).ok()?,
            std::fs::metadata(parent).ok()?,
        );
        if a.dev() != b.dev() {
            return None;
        }
    }
    let probe = parent.join(format!(
        ".{}{STAGING}probe-{}",
        file_name(out),
        std::process::id()
    ));
    std::fs::create_dir(&probe).ok()?;
    let _ = std::fs::remove_dir(&probe);
    Some(parent.to_owned())
}

/// Removes the staging folders in `parent` whose names start with `prefix` followed by a
/// process id other than ours: their processes died (a live one would hold the lock we hold).
fn remove_stale(parent: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let own = std::process::id().to_string();
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = name.strip_prefix(prefix) else {
            continue;
        };
        if pid != own && !pid.starts_with("probe-") && pid.bytes().all(|b| b.is_ascii_digit()) {
            tracing::info!("removing {} left by process {pid}", entry.path().display());
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

fn remove(path: &Path) -> Result<()> {
    let done = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    match done {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(PipelineError::Os {
            path: path.into(),
            error: e,
        }),
        _ => Ok(()),
    }
}
