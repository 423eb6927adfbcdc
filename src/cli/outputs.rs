//! The output paths of a command, checked before any model is built, so that a typo in a path
//! is an error within a second instead of after the build (or the whole run). The check leaves
//! the file system as it found it: an existing file is opened for writing without being
//! truncated, a missing one is created and removed again; nothing is left behind if the
//! command fails later.

use std::fs::OpenOptions;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// An output path that cannot be written.
#[derive(Debug, thiserror::Error)]
#[error("{flag} {}: {reason}", path.display())]
pub struct OutputPathError {
    /// The flag that gave the path (or what it is, for a default path).
    pub flag: String,
    /// The path.
    pub path: PathBuf,
    /// Why it cannot be written.
    pub reason: String,
}

/// Checks that the file `path`, given by `flag`, can be written: its folder exists, and the
/// file either exists and opens for writing or can be created.
pub fn check_file(flag: &str, path: &Path) -> Result<(), OutputPathError> {
    let error = |reason: String| OutputPathError {
        flag: flag.to_string(),
        path: path.to_path_buf(),
        reason,
    };
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if !folder.is_dir() {
        return Err(error(if folder.exists() {
            format!("{} is not a folder", folder.display())
        } else {
            format!("the folder {} does not exist", folder.display())
        }));
    }
    if path.is_dir() {
        return Err(error("is a folder, not a file".to_string()));
    }
    if path.exists() {
        // Opened without truncation: the content stays until the command writes it.
        return OpenOptions::new()
            .write(true)
            .open(path)
            .map(drop)
            .map_err(|e| error(format!("cannot be written: {e}")));
    }
    match OpenOptions::new().write(true).create_new(true).open(path) {
        Ok(file) => {
            drop(file);
            std::fs::remove_file(path)
                .map_err(|e| error(format!("was created but cannot be removed again: {e}")))
        }
        // Created meanwhile by someone else: it exists, so check it as such.
        Err(e) if e.kind() == ErrorKind::AlreadyExists => check_file(flag, path),
        Err(e) => Err(error(format!("cannot be created: {e}"))),
    }
}

/// Creates the folder `dir` (given by `flag`) if missing and checks that each of `files` in it
/// can be written.
pub fn check_folder<'a>(
    flag: &str,
    dir: &Path,
    files: impl IntoIterator<Item = &'a str>,
) -> Result<(), OutputPathError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutputPathError {
            flag: flag.to_string(),
            path: dir.to_path_buf(),
            reason: "is not a folder".to_string(),
        });
    }
    std::fs::create_dir_all(dir).map_err(|e| OutputPathError {
        flag: flag.to_string(),
        path: dir.to_path_buf(),
        reason: format!("cannot be created: {e}"),
    })?;
    for f in files {
        check_file(flag, &dir.join(f))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ctsim-outputs-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_missing_folder_is_named_with_the_flag() {
        let d = tmp("missing");
        let e = check_file("--save", &d.join("no/such/x.rrd")).unwrap_err();
        let m = e.to_string();
        assert!(
            m.starts_with("--save ") && m.contains("no/such/x.rrd"),
            "{m}"
        );
        assert!(m.contains("does not exist"), "{m}");
    }

    #[test]
    fn the_check_leaves_no_file_and_keeps_an_existing_one() {
        let d = tmp("leaves");
        let new = d.join("new.json");
        check_file("--summary-json", &new).unwrap();
        assert!(!new.exists());
        let old = d.join("old.json");
        std::fs::write(&old, "kept").unwrap();
        check_file("--summary-json", &old).unwrap();
        assert_eq!(std::fs::read_to_string(&old).unwrap(), "kept");
        assert!(check_file("--save", &d)
            .unwrap_err()
            .to_string()
            .contains("is a folder"));
    }

    #[test]
    fn a_file_as_the_folder_is_refused() {
        let d = tmp("file-folder");
        let f = d.join("f");
        std::fs::write(&f, "").unwrap();
        assert!(check_file("--save", &f.join("x.rrd")).is_err());
        assert!(check_folder("--out", &f, ["study.csv"]).is_err());
        let out = d.join("made");
        check_folder("--out", &out, ["study.csv", "study.json"]).unwrap();
        assert!(out.is_dir() && std::fs::read_dir(&out).unwrap().next().is_none());
    }
}
