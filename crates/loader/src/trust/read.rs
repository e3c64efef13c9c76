//! Reading a file with a size limit: the size is checked from the file's metadata before
//! anything is read or allocated (a 3 GB sparse file is refused at once), at most the
//! limit is read even if the file grows meanwhile, and only regular files are read (a
//! FIFO or a device would block or never end).

use std::io::Read;
use std::path::{Path, PathBuf};

/// Why a file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The operating system refused (missing file, permissions, …).
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is larger than the limit.
    #[error(
        "{what} {} is {size} bytes, over the limit of {limit} bytes (raise LoadOptions::limits.max_file_bytes to load it)",
        path.display()
    )]
    TooLarge {
        /// What the file is (`the file`, `mesh`, `buffer`, …).
        what: String,
        /// The file.
        path: PathBuf,
        /// Its size (at least this; the file may have grown).
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// The path names a folder, a FIFO, a device or a socket.
    #[error("{what} {} is not a regular file", path.display())]
    NotAFile {
        /// What the file is.
        what: String,
        /// The path.
        path: PathBuf,
    },
}

impl ReadError {
    /// The file concerned.
    pub fn path(&self) -> &Path {
        match self {
            ReadError::Io { path, .. }
            | ReadError::TooLarge { path, .. }
            | ReadError::NotAFile { path, .. } => path,
        }
    }
}

/// Reads a whole regular file of at most `limit` bytes. `what` names it in errors.
pub(crate) fn read_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io {
        path: path.to_owned(),
        source,
    };
    let too_large = |size| ReadError::TooLarge {
        what: what.to_owned(),
        path: path.to_owned(),
        size,
        limit,
    };
    // Checked before opening: opening a FIFO would block.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile {
            what: what.to_owned(),
            path: path.to_owned(),
        });
    }
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > limit {
        return Err(too_large(len));
    }
    let mut data = Vec::with_capacity(len as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut data)
        .map_err(io)?;
    if data.len() as u64 > limit {
        return Err(too_large(data.len() as u64));
    }
    Ok(data)
}
