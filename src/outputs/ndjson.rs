//! NDJSON output: stdout, or a file rotated when it reaches a size (`FILE` is renamed to
//! `FILE.1`, the previous `FILE.1` is replaced, and a new `FILE` is started).
//!
//! Lines are buffered and written at [`NdjsonSink::flush`] (once per publication step in the
//! daemon) or when the buffer is full. A write that fails (a full disk, a closed pipe) loses
//! the lines not yet begun, and says how many ([`LinesLost`]); the rest of a line it cut is
//! written first the next time, so the output stays whole lines. Each flush tries again: when
//! the disk has room again, lines flow again.

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::PathBuf;

/// Buffered bytes above which a line written is flushed at once.
const FLUSH_BYTES: usize = 64 * 1024;

/// A write failed: `lines` whole lines were lost.
#[derive(Debug)]
pub struct LinesLost {
    /// Lines dropped, none of whose bytes were written.
    pub lines: u64,
    /// Why the write failed.
    pub error: io::Error,
}

impl std::fmt::Display for LinesLost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} NDJSON lines lost: {}", self.lines, self.error)
    }
}

impl std::error::Error for LinesLost {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

/// Lines not yet written; after a failed write, it may start with the rest of a cut line.
#[derive(Debug, Default)]
struct Pending {
    bytes: Vec<u8>,
    /// The bytes start in the middle of a line (a write cut it).
    mid_line: bool,
}

impl Pending {
    /// Adds a line (a newline is added).
    fn push(&mut self, line: &str) {
        self.bytes.extend_from_slice(line.as_bytes());
        self.bytes.push(b'\n');
    }

    /// Writes everything to `out`; returns the bytes written. On an error the rest of the line
    /// it cut is kept and the lines after it are dropped, counted in the error.
    fn write_to(&mut self, out: &mut impl Write) -> Result<u64, LinesLost> {
        let mut done = 0;
        let error = loop {
            if done == self.bytes.len() {
                break None;
            }
            match out.write(&self.bytes[done..]) {
                Ok(0) => break Some(io::Error::from(io::ErrorKind::WriteZero)),
                Ok(n) => done += n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => break Some(e),
            }
        };
        let Some(error) = error.or_else(|| out.flush().err()) else {
            self.bytes.clear();
            self.mid_line = false;
            return Ok(done as u64);
        };
        let at_line_start = if done == 0 {
            !self.mid_line
        } else {
            self.bytes[done - 1] == b'\n'
        };
        let keep_to = if at_line_start {
            done
        } else {
            self.bytes[done..]
                .iter()
                .position(|b| *b == b'\n')
                .map_or(self.bytes.len(), |at| done + at + 1)
        };
        let lines = self.bytes[keep_to..]
            .iter()
            .filter(|b| **b == b'\n')
            .count() as u64;
        self.bytes.truncate(keep_to);
        self.bytes.drain(..done);
        self.mid_line = !self.bytes.is_empty();
        Err(LinesLost { lines, error })
    }
}

/// Where the lines go.
enum Target {
    /// Standard output.
    Stdout(io::Stdout),
    /// A file, rotated at `rotate_bytes`.
    File {
        /// Its path.
        path: PathBuf,
        /// The open file.
        file: File,
        /// Bytes written to the current file.
        written: u64,
        /// Rotation size, if any.
        rotate_bytes: Option<u64>,
    },
}

/// An NDJSON sink.
pub struct NdjsonSink {
    target: Target,
    pending: Pending,
}

impl NdjsonSink {
    /// A sink for `destination`: `"stdout"` (or `-`) or a file path (appended to).
    pub fn open(destination: &str, rotate_bytes: Option<u64>) -> io::Result<Self> {
        let target = if destination == "stdout" || destination == "-" {
            Target::Stdout(io::stdout())
        } else {
            let path = PathBuf::from(destination);
            let file = OpenOptions::new().create(true).append(true).open(&path)?;
            let written = file.metadata()?.len();
            Target::File {
                path,
                file,
                written,
                rotate_bytes,
            }
        };
        Ok(Self {
            target,
            pending: Pending::default(),
        })
    }

    /// Adds one line (a newline is added); writes the buffer if it is full, or if the line
    /// would take the file past its rotation size (rotating it first).
    pub fn write_line(&mut self, line: &str) -> Result<(), LinesLost> {
        let mut result = Ok(());
        if let Target::File {
            written,
            rotate_bytes: Some(limit),
            ..
        } = &self.target
        {
            let before = *written + self.pending.bytes.len() as u64;
            if before > 0 && before + line.len() as u64 + 1 > *limit {
                result = self
                    .flush()
                    .and_then(|()| self.rotate().map_err(|error| LinesLost { lines: 0, error }));
            }
        }
        // After a failure the line waits for the next flush (which tries the rotation again).
        self.pending.push(line);
        if result.is_ok() && self.pending.bytes.len() >= FLUSH_BYTES {
            result = self.flush();
        }
        result
    }

    /// Writes the buffered lines.
    pub fn flush(&mut self) -> Result<(), LinesLost> {
        match &mut self.target {
            Target::Stdout(out) => self.pending.write_to(&mut out.lock()).map(drop),
            Target::File { file, written, .. } => {
                let result = self.pending.write_to(file);
                if let Ok(bytes) = result {
                    *written += bytes;
                }
                result.map(drop)
            }
        }
    }

    /// Renames the file to `FILE.1` and starts a new one.
    fn rotate(&mut self) -> io::Result<()> {
        if let Target::File {
            path,
            file,
            written,
            ..
        } = &mut self.target
        {
            let mut rotated = path.clone().into_os_string();
            rotated.push(".1");
            std::fs::rename(&*path, rotated)?;
            *file = File::create(&*path)?;
            *written = 0;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotates_at_the_configured_size() {
        let dir = std::env::temp_dir().join(format!("v2xgw-ndjson-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("out.ndjson");
        let _ = std::fs::remove_file(&path);
        let mut sink = NdjsonSink::open(path.to_str().expect("utf-8"), Some(10)).expect("open");
        sink.write_line("aaaa").expect("write"); // 5 bytes
        sink.write_line("bbbb").expect("write"); // 10 bytes: still fits
        sink.write_line("cccc").expect("write"); // would be 15: rotate first
        sink.flush().expect("flush");
        let rotated = dir.join("out.ndjson.1");
        assert_eq!(
            std::fs::read_to_string(&rotated).expect("rotated"),
            "aaaa\nbbbb\n"
        );
        assert_eq!(std::fs::read_to_string(&path).expect("current"), "cccc\n");
        std::fs::remove_dir_all(&dir).expect("clean up");
    }

    /// A disk that takes `room` more bytes, then fails with "no space" until given more.
    struct Disk {
        written: Vec<u8>,
        room: usize,
    }

    impl Write for Disk {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            if self.room == 0 {
                return Err(io::Error::from(io::ErrorKind::StorageFull));
            }
            let n = buf.len().min(self.room);
            self.written.extend_from_slice(&buf[..n]);
            self.room -= n;
            Ok(n)
        }

        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_full_disk_loses_whole_lines_counted_and_the_output_stays_whole_lines() {
        let mut disk = Disk {
            written: Vec::new(),
            room: 7,
        };
        let mut pending = Pending::default();
        for line in ["aaaa", "bbbb", "cccc"] {
            pending.push(line);
        }
        // 7 bytes fit: "aaaa\nbb"; the rest of "bbbb" is kept, "cccc" is lost.
        let lost = pending.write_to(&mut disk).unwrap_err();
        assert_eq!(lost.lines, 1);
        assert_eq!(lost.error.kind(), io::ErrorKind::StorageFull);
        // Still full: the cut line's rest is kept again, the new line lost.
        pending.push("dddd");
        assert_eq!(pending.write_to(&mut disk).unwrap_err().lines, 1);
        // Room again: the cut line is finished first, then the new lines flow.
        disk.room = 100;
        pending.push("eeee");
        assert_eq!(pending.write_to(&mut disk).unwrap(), 8);
        assert_eq!(
            String::from_utf8(disk.written).unwrap(),
            "aaaa\nbbbb\neeee\n"
        );
    }

    #[test]
    fn a_failure_at_a_line_boundary_keeps_nothing() {
        let mut disk = Disk {
            written: Vec::new(),
            room: 5,
        };
        let mut pending = Pending::default();
        pending.push("aaaa");
        pending.push("bbbb");
        assert_eq!(pending.write_to(&mut disk).unwrap_err().lines, 1);
        disk.room = 100;
        pending.push("cccc");
        pending.write_to(&mut disk).unwrap();
        assert_eq!(String::from_utf8(disk.written).unwrap(), "aaaa\ncccc\n");
    }
}
