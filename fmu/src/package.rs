//! What goes into `OleoStrut.fmu`, and writing it.

use std::fs;
use std::path::Path;

use oleostrut::strut::variables::{MODEL_INFO, VARIABLES};

use crate::archive::{zip_bytes, Entry};
use crate::documentation;

/// FMI 2.0 platform folder and shared-library suffix of the host the packager was built for.
pub const PLATFORM: (&str, &str) = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    ("linux64", "so")
} else if cfg!(target_os = "linux") {
    ("linux32", "so")
} else if cfg!(target_os = "macos") {
    ("darwin64", "dylib")
} else if cfg!(all(windows, target_pointer_width = "64")) {
    ("win64", "dll")
} else {
    ("win32", "dll")
};

/// File name of the library cargo builds for the `oleostrut` cdylib on this host.
pub fn cargo_library_name() -> String {
    match PLATFORM.1 {
        "dll" => "oleostrut.dll".to_owned(),
        suffix => format!("liboleostrut.{suffix}"),
    }
}

/// The archive entries: the model description, the binary, the documentation.
pub fn fmu_entries(library: Vec<u8>) -> Vec<Entry> {
    let (platform, suffix) = PLATFORM;
    let binary = format!(
        "binaries/{platform}/{}.{suffix}",
        MODEL_INFO.model_identifier
    );
    let html = documentation::index_html(&MODEL_INFO, VARIABLES, oleostrut::GUID);
    vec![
        Entry::file("modelDescription.xml", oleostrut::MODEL_DESCRIPTION_XML),
        Entry::executable(&binary, library),
        Entry::file("documentation/index.html", html),
    ]
}

/// True if the library contains this build's GUID, i.e. was built from the same variable table
/// (fmi2Instantiate compares the importer's GUID with it).
fn library_matches(library: &[u8]) -> bool {
    let guid = oleostrut::GUID.as_bytes();
    library.windows(guid.len()).any(|w| w == guid)
}

pub struct Options<'a> {
    pub library: &'a Path,
    pub output: &'a Path,
    pub check_guid: bool,
}

/// The embedded model description parses, carries the embedded GUID and names the binary.
fn check_model_description() -> Result<(), String> {
    let md = model_description::xml::parse(oleostrut::MODEL_DESCRIPTION_XML)?;
    let identifier = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.as_str());
    if md.guid != oleostrut::GUID || identifier != Some(MODEL_INFO.model_identifier) {
        return Err(
            "the embedded modelDescription.xml does not match oleostrut::GUID and \
                    the variable table; rebuild the workspace"
                .to_owned(),
        );
    }
    Ok(())
}

/// Packages the library into the FMU file; returns the archive size.
pub fn package(opts: &Options) -> Result<usize, String> {
    check_model_description()?;
    let library = fs::read(opts.library).map_err(|e| {
        format!(
            "cannot read the FMU library {}: {e}; build it first with cargo build --release -p oleostrut",
            opts.library.display()
        )
    })?;
    if opts.check_guid && !library_matches(&library) {
        return Err(format!(
            "{} does not contain the GUID {} of this model description: it was built from another \
             version of src/strut/variables.rs; rebuild it with cargo build --release -p oleostrut",
            opts.library.display(),
            oleostrut::GUID
        ));
    }
    let bytes = zip_bytes(&fmu_entries(library))?;
    if let Some(dir) = opts.output.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    // Write next to the target and rename, so that a failed run never leaves half an FMU.
    let tmp = opts.output.with_extension("fmu.partial");
    fs::write(&tmp, &bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    fs::rename(&tmp, opts.output).map_err(|e| {
        format!(
            "cannot move {} to {}: {e}",
            tmp.display(),
            opts.output.display()
        )
    })?;
    Ok(bytes.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Cursor, Read};
    use std::path::PathBuf;

    struct TempDir(PathBuf);
    impl TempDir {
        fn new(tag: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("oleostrut-fmu-{tag}-{}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn fake_library(dir: &Path) -> PathBuf {
        let path = dir.join(cargo_library_name());
        let mut bytes = b"\x7fELF fake library ".to_vec();
        bytes.extend_from_slice(oleostrut::GUID.as_bytes());
        bytes.extend((0..4096u32).map(|i| (i * 7 % 251) as u8));
        fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn two_builds_are_byte_identical() {
        let dir = TempDir::new("repro");
        let library = fake_library(&dir.0);
        let first = dir.0.join("a/OleoStrut.fmu");
        let second = dir.0.join("b/OleoStrut.fmu");
        for output in [&first, &second] {
            package(&Options {
                library: &library,
                output,
                check_guid: true,
            })
            .unwrap();
        }
        let (a, b) = (fs::read(&first).unwrap(), fs::read(&second).unwrap());
        assert_eq!(a, b, "two packagings differ");

        let mut archive = zip::ZipArchive::new(Cursor::new(&a)).unwrap();
        let names: Vec<String> = archive
            .file_names()
            .map(|n| n.unwrap().into_owned())
            .collect();
        let binary = format!("binaries/{}/OleoStrut.{}", PLATFORM.0, PLATFORM.1);
        let mut expected = vec![
            binary.clone(),
            "documentation/index.html".into(),
            "modelDescription.xml".into(),
        ];
        expected.sort();
        assert_eq!(names, expected);
        assert!(names.iter().all(|n| !n.contains('\\')));

        let mut xml = String::new();
        archive
            .by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut xml)
            .unwrap();
        assert_eq!(xml, oleostrut::MODEL_DESCRIPTION_XML);
        let md = model_description::xml::parse(&xml).unwrap();
        assert_eq!(md.guid, oleostrut::GUID);
        assert_eq!(md.co_simulation.unwrap().model_identifier, "OleoStrut");

        let mut lib = Vec::new();
        archive
            .by_name(&binary)
            .unwrap()
            .read_to_end(&mut lib)
            .unwrap();
        assert_eq!(lib, fs::read(&library).unwrap());
    }

    #[test]
    fn missing_or_stale_library_is_reported() {
        let dir = TempDir::new("missing");
        let output = dir.0.join("x.fmu");
        let missing = dir.0.join("nope.so");
        let err = package(&Options {
            library: &missing,
            output: &output,
            check_guid: true,
        })
        .unwrap_err();
        assert!(
            err.contains("build it first with cargo build --release -p oleostrut"),
            "{err}"
        );

        let stale = dir.0.join("stale.so");
        fs::write(&stale, b"no guid here").unwrap();
        let err = package(&Options {
            library: &stale,
            output: &output,
            check_guid: true,
        })
        .unwrap_err();
        assert!(err.contains("GUID"), "{err}");
        assert!(!output.exists());
    }
}
