//! Reproducible zip writing: entries sorted by name, forward slashes only, a fixed timestamp
//! (1980-01-01 00:00:00, the zip epoch), fixed Unix permissions and host system, fixed
//! deflate level. The same entries always give the same bytes.

use std::io::{Cursor, Write};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, System, ZipWriter};

/// One file of the archive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// Path inside the archive, `/`-separated, relative.
    pub name: String,
    pub data: Vec<u8>,
    /// Unix permission bits, e.g. `0o644`.
    pub mode: u32,
}

impl Entry {
    pub fn file(name: &str, data: impl Into<Vec<u8>>) -> Self {
        Entry {
            name: name.to_owned(),
            data: data.into(),
            mode: 0o644,
        }
    }

    pub fn executable(name: &str, data: impl Into<Vec<u8>>) -> Self {
        Entry {
            name: name.to_owned(),
            data: data.into(),
            mode: 0o755,
        }
    }
}

/// Checks that a name is a plain relative path with forward slashes.
fn check_name(name: &str) -> Result<(), String> {
    let bad = name.is_empty()
        || name.contains('\\')
        || name.starts_with('/')
        || name.ends_with('/')
        || name
            .split('/')
            .any(|c| c.is_empty() || c == "." || c == "..")
        || !name.is_ascii();
    if bad {
        Err(format!("illegal archive path {name:?}"))
    } else {
        Ok(())
    }
}

/// The zip archive of the entries, sorted by name.
pub fn zip_bytes(entries: &[Entry]) -> Result<Vec<u8>, String> {
    let mut sorted: Vec<&Entry> = entries.iter().collect();
    sorted.sort_by(|a, b| a.name.cmp(&b.name));
    for pair in sorted.windows(2) {
        if pair[0].name == pair[1].name {
            return Err(format!("duplicate archive path {}", pair[0].name));
        }
    }

    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    for e in sorted {
        check_name(&e.name)?;
        let options = SimpleFileOptions::DEFAULT
            .compression_method(CompressionMethod::Deflated)
            .compression_level(Some(9))
            .last_modified_time(DateTime::DEFAULT)
            .system(System::Unix)
            .unix_permissions(e.mode)
            .large_file(false);
        let err = |what: &str, x: &dyn std::fmt::Display| format!("{}: {what}: {x}", e.name);
        zip.start_file(e.name.as_str(), options)
            .map_err(|x| err("start", &x))?;
        zip.write_all(&e.data).map_err(|x| err("write", &x))?;
    }
    let cursor = zip
        .finish()
        .map_err(|e| format!("cannot finish the archive: {e}"))?;
    Ok(cursor.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorted_and_reproducible() {
        let entries = [
            Entry::file("z.txt", "last"),
            Entry::executable("a/b/lib.so", vec![0u8, 1, 2, 3]),
            Entry::file("m.xml", "<x/>"),
        ];
        let a = zip_bytes(&entries).unwrap();
        let mut reversed = entries.to_vec();
        reversed.reverse();
        assert_eq!(a, zip_bytes(&reversed).unwrap());

        let mut archive = zip::ZipArchive::new(Cursor::new(&a)).unwrap();
        let names: Vec<String> = archive
            .file_names()
            .map(|n| n.unwrap().into_owned())
            .collect();
        assert_eq!(names, ["a/b/lib.so", "m.xml", "z.txt"]);
        let file = archive.by_index(0).unwrap();
        assert_eq!(file.unix_mode().map(|m| m & 0o777), Some(0o755));
        let t = file.last_modified().unwrap();
        assert_eq!(
            (t.year(), t.month(), t.day(), t.hour(), t.minute()),
            (1980, 1, 1, 0, 0)
        );
    }

    #[test]
    fn bad_names_refused() {
        for name in ["a\\b", "/abs", "a/../b", "", "dir/", "a//b"] {
            assert!(zip_bytes(&[Entry::file(name, "x")]).is_err(), "{name}");
        }
        assert!(zip_bytes(&[Entry::file("a", "x"), Entry::file("a", "y")]).is_err());
    }
}
