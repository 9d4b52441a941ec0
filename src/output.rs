//! Writing result files atomically: each file goes to a temporary file in its own
//! directory first, and is renamed into place only once everything is written, so
//! an interrupted or failed run never leaves a partial or corrupted file.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes one file atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    write_all_atomic(&[(path.to_path_buf(), contents.to_vec())])
}

/// Writes several files as a set: all temporaries first, then all renames; on a
/// failure while writing, no file is created and the temporaries are removed.
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> std::io::Result<()> {
    let temporary = |path: &Path| {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        dir.join(format!(".{name}.tmp{}", std::process::id()))
    };
    let mut written = Vec::new();
    let result = (|| {
        for (path, bytes) in files {
            let t = temporary(path);
            written.push(t.clone());
            let mut f = std::fs::File::create(&t)?;
            f.write_all(bytes)?;
            f.sync_all()?;
        }
        for (path, _) in files {
            std::fs::rename(temporary(path), path)?;
        }
        Ok(())
    })();
    if result.is_err() {
        for t in written {
            let _ = std::fs::remove_file(t);
        }
    }
    result
}
