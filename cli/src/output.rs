//! All-or-nothing output: every file is written under a temporary name in its
//! final folder and renamed only when the whole command has succeeded, so a
//! failure (or a crash) never leaves a half-written file under a final name.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{CliResult, io_error};

/// Files being written, each `(temporary path, final path)`.
pub struct StagedOutput {
    files: Vec<(PathBuf, PathBuf)>,
    /// Folders this command created, outermost first (removed again on failure).
    created_dirs: Vec<PathBuf>,
    committed: bool,
}

impl StagedOutput {
    /// Nothing staged yet.
    pub fn new() -> Self {
        StagedOutput {
            files: Vec::new(),
            created_dirs: Vec::new(),
            committed: false,
        }
    }

    /// Creates `dir` and its missing parents, remembering which were new.
    pub fn create_dir(&mut self, dir: &Path) -> CliResult<()> {
        let mut missing = Vec::new();
        let mut d = dir;
        while !d.as_os_str().is_empty() && !d.exists() {
            missing.push(d.to_path_buf());
            match d.parent() {
                Some(p) => d = p,
                None => break,
            }
        }
        for m in missing.into_iter().rev() {
            fs::create_dir(&m).map_err(|e| io_error(&m, e))?;
            self.created_dirs.push(m);
        }
        if !dir.is_dir() {
            return Err(crate::error::CliError::runtime(format!(
                "{}: not a folder",
                dir.display()
            )));
        }
        Ok(())
    }

    /// Writes `bytes` to `path` (under its temporary name until [`commit`](Self::commit)).
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> CliResult<()> {
        self.write_with(path, |w| w.write_all(bytes))
    }

    /// Writes `path` (temporarily named) with `fill`, buffered.
    pub fn write_with(
        &mut self,
        path: &Path,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> CliResult<()> {
        if let Some(parent) = path.parent() {
            self.create_dir(parent)?;
        }
        let tmp = temporary_name(path);
        // Registered before writing, so a failed write is cleaned up too.
        self.files.push((tmp.clone(), path.to_path_buf()));
        let file = fs::File::create(&tmp).map_err(|e| io_error(&tmp, e))?;
        let mut w = BufWriter::new(file);
        fill(&mut w).map_err(|e| io_error(path, e))?;
        let file = w.into_inner().map_err(|e| io_error(path, e.into_error()))?;
        file.sync_all().map_err(|e| io_error(path, e))?;
        Ok(())
    }

    /// Renames every staged file to its final name. If one rename fails, the
    /// files already renamed are removed again (and the rest dropped), so
    /// the folder never holds part of this command's output.
    pub fn commit(mut self) -> CliResult<Vec<PathBuf>> {
        for (n, (tmp, path)) in self.files.iter().enumerate() {
            if let Err(e) = fs::rename(tmp, path) {
                for (_, done) in &self.files[..n] {
                    let _ = fs::remove_file(done);
                }
                return Err(io_error(path, e));
            }
        }
        self.committed = true;
        Ok(self.files.iter().map(|(_, p)| p.clone()).collect())
    }
}

impl Drop for StagedOutput {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        // Failure: remove the temporary files, then the folders we made
        // (innermost first; `remove_dir` leaves any folder that is not empty).
        for (tmp, _) in &self.files {
            let _ = fs::remove_file(tmp);
        }
        for d in self.created_dirs.iter().rev() {
            let _ = fs::remove_dir(d);
        }
    }
}

/// `dir/.name.meshseq-partial-<pid>`: hidden, and distinct per process.
fn temporary_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.meshseq-partial-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropped_output_leaves_nothing() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("a/b");
        {
            let mut out = StagedOutput::new();
            out.write(&dir.join("x.txt"), b"hello").unwrap();
            assert!(!dir.join("x.txt").exists());
        }
        assert!(!root.path().join("a").exists());
    }

    #[test]
    fn a_failed_rename_takes_back_the_others() {
        let root = tempfile::tempdir().unwrap();
        // A folder where the second file should go makes its rename fail.
        fs::create_dir_all(root.path().join("y.txt/inside")).unwrap();
        let mut out = StagedOutput::new();
        out.write(&root.path().join("x.txt"), b"1").unwrap();
        out.write(&root.path().join("y.txt"), b"2").unwrap();
        assert!(out.commit().is_err());
        let mut names: Vec<_> = fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, vec![std::ffi::OsString::from("y.txt")]);
    }

    #[test]
    fn committed_output_has_final_names_only() {
        let root = tempfile::tempdir().unwrap();
        let mut out = StagedOutput::new();
        out.write(&root.path().join("x.txt"), b"hello").unwrap();
        out.commit().unwrap();
        let names: Vec<_> = fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("x.txt")]);
        assert_eq!(fs::read(root.path().join("x.txt")).unwrap(), b"hello");
    }
}
