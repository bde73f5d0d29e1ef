//! Output folders: checked before the work starts, written so that a
//! failure destroys nothing. Every command that writes results (a run
//! folder, a sweep, a campaign) writes through [`write_files`].

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// An output folder that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The folder cannot be created or written into.
    #[error("{}: cannot write there: {source}", path.display())]
    NotWritable {
        /// The folder or file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

fn not_writable(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::NotWritable {
        path: path.to_path_buf(),
        source,
    }
}

/// Creates `dir` (and its parents) and checks a file can be written in it,
/// so a long job fails at once, not after hours of work.
pub fn check_writable(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(not_writable(dir))?;
    let probe = dir.join(format!(".rollsim-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(not_writable(dir))?;
    std::fs::remove_file(&probe).map_err(not_writable(dir))
}

/// Writes `files` (name, contents) into `dir`: each is written in full to a
/// temporary file in `dir` first, and only when all of them are written are
/// they renamed into place, in the order given (put the file that marks a
/// result complete, such as `summary.json`, last). A failure while writing
/// leaves the folder's previous files as they were.
pub fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(not_writable(dir))?;
    let temp = |name: &str| dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let mut written = Vec::new();
    let result = (|| {
        for (name, bytes) in files {
            let t = temp(name);
            written.push(t.clone());
            let mut f = std::fs::File::create(&t).map_err(not_writable(&t))?;
            f.write_all(bytes).map_err(not_writable(&t))?;
            f.sync_all().map_err(not_writable(&t))?;
        }
        Ok(())
    })();
    if let Err(e) = result {
        for t in &written {
            let _ = std::fs::remove_file(t);
        }
        return Err(e);
    }
    for (name, _) in files {
        let target = dir.join(name);
        std::fs::rename(temp(name), &target).map_err(not_writable(&target))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_previous_files() {
        let dir = std::env::temp_dir().join(format!("rollsim-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        write_files(
            &dir,
            &[("a.txt", b"old a".to_vec()), ("b.txt", b"old b".to_vec())],
        )
        .unwrap();
        // A name that cannot be a file (a folder is in its way) fails the second write.
        std::fs::create_dir_all(dir.join(format!(".c/x.tmp-{}", std::process::id()))).unwrap();
        let e = write_files(
            &dir,
            &[("a.txt", b"new a".to_vec()), ("c/x", b"new c".to_vec())],
        );
        assert!(e.is_err());
        assert_eq!(std::fs::read(dir.join("a.txt")).unwrap(), b"old a");
        assert_eq!(std::fs::read(dir.join("b.txt")).unwrap(), b"old b");
        write_files(&dir, &[("a.txt", b"new a".to_vec())]).unwrap();
        assert_eq!(std::fs::read(dir.join("a.txt")).unwrap(), b"new a");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(left.is_empty() || left.iter().all(|e| e.path().is_dir()));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_folder_is_found_before_the_work() {
        let file = std::env::temp_dir().join(format!("rollsim-output-file-{}", std::process::id()));
        std::fs::write(&file, b"x").unwrap();
        let e = check_writable(&file.join("sub")).unwrap_err().to_string();
        assert!(e.contains("cannot write there"), "{e}");
        std::fs::remove_file(&file).unwrap();
    }
}
