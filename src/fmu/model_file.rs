//! Reading a model-data file an importer names (the `model` parameter, the resources' copy):
//! whatever the path turns out to be, the read ends, and within a stated size.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The largest model-data file read (bytes). The project's models are about 90 kB; a
/// Rajagopal-size model stays well under 1 MB, so this only stops what is no model data.
pub const MAX_MODEL_BYTES: u64 = 16 << 20;

/// The text of the model-data file at `path`, for a message about `what` (e.g. `model =
/// "x.json"`). Refuses anything but a regular file of at most [`MAX_MODEL_BYTES`]: a FIFO
/// would block the read (and the opening) until a writer comes, and a device such as
/// /dev/zero never ends.
pub fn read(path: &Path, what: &str) -> Result<String, String> {
    let fail = |e: &dyn std::fmt::Display| format!("{what}: {}: {e}", path.display());
    // Opened without blocking, and judged by the opened file's own type, so a path swapped
    // for a FIFO between a check and the open cannot hang the call either.
    let file = open_nonblocking(path).map_err(|e| fail(&e))?;
    let meta = file.metadata().map_err(|e| fail(&e))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a folder"
        } else {
            "not a regular file (a FIFO, socket or device)"
        };
        return Err(fail(&format!("{kind}: model data must be a regular file")));
    }
    if meta.len() > MAX_MODEL_BYTES {
        return Err(fail(&format!(
            "{} bytes, more than the {MAX_MODEL_BYTES} bytes model data may have",
            meta.len()
        )));
    }
    // Bounded all the same: the file may grow while it is read.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_MODEL_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(&e))?;
    if bytes.len() as u64 > MAX_MODEL_BYTES {
        return Err(fail(&format!(
            "more than the {MAX_MODEL_BYTES} bytes model data may have"
        )));
    }
    String::from_utf8(bytes).map_err(|e| fail(&format!("not UTF-8 text ({e})")))
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    File::open(path)
}
