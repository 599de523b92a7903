//! What goes into an FMU (`OleoStrut.fmu`, `Airframe.fmu`), and writing it.

use std::fs;
use std::path::Path;

use model_description::xml::Generated;

use crate::archive::{zip_bytes, Entry};
use crate::documentation;
use crate::models::Model;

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

/// File name of the library cargo builds for a model's cdylib on this host.
pub fn cargo_library_name(model: &Model) -> String {
    match PLATFORM.1 {
        "dll" => format!("{}.dll", model.crate_name),
        suffix => format!("lib{}.{suffix}", model.crate_name),
    }
}

/// The model description and GUID of a model's variable table: the same deterministic
/// function of the same table as in the model's `build.rs`, so the same text and GUID that the
/// library embeds.
pub fn model_description(model: &Model) -> Result<Generated, String> {
    let generated = model_description::xml::generate(model.info, model.variables).map_err(|e| {
        format!(
            "{}: the FMI variable table is inconsistent: {e}",
            model.table
        )
    })?;
    // The text parses back, carries the GUID and names the binary.
    let md = model_description::xml::parse(&generated.xml)?;
    let identifier = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.as_str());
    if md.guid != generated.guid || identifier != Some(model.info.model_identifier) {
        return Err(format!(
            "the generated modelDescription.xml of {} does not carry its GUID and modelIdentifier",
            model.table
        ));
    }
    Ok(generated)
}

/// The archive entries: the model description, the binary, the documentation.
pub fn fmu_entries(model: &Model, md: &Generated, library: Vec<u8>) -> Vec<Entry> {
    let (platform, suffix) = PLATFORM;
    let binary = format!(
        "binaries/{platform}/{}.{suffix}",
        model.info.model_identifier
    );
    let html = documentation::index_html(model.info, model.variables, &md.guid, model.prose);
    vec![
        Entry::file("modelDescription.xml", md.xml.as_str()),
        Entry::executable(&binary, library),
        Entry::file("documentation/index.html", html),
    ]
}

/// True if the library contains the GUID, i.e. was built from the same variable table
/// (fmi2Instantiate compares the importer's GUID with it).
fn library_matches(library: &[u8], guid: &str) -> bool {
    let guid = guid.as_bytes();
    library.windows(guid.len()).any(|w| w == guid)
}

pub struct Options<'a> {
    pub model: &'a Model,
    pub library: &'a Path,
    pub output: &'a Path,
    pub check_guid: bool,
}

/// Packages the library into the FMU file; returns the archive size and the GUID.
pub fn package(opts: &Options) -> Result<(usize, String), String> {
    let model = opts.model;
    let md = model_description(model)?;
    let library = fs::read(opts.library).map_err(|e| {
        format!(
            "cannot read the FMU library {}: {e}; build it first with {}",
            opts.library.display(),
            model.build
        )
    })?;
    if opts.check_guid && !library_matches(&library, &md.guid) {
        return Err(format!(
            "{} does not contain the GUID {} of this model description: it was built from another \
             version of {}; rebuild it with {}",
            opts.library.display(),
            md.guid,
            model.table,
            model.build
        ));
    }
    let bytes = zip_bytes(&fmu_entries(model, &md, library))?;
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
    Ok((bytes.len(), md.guid))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{AIRFRAME, MODELS, OLEOSTRUT};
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

    fn guid(model: &Model) -> String {
        model_description(model).unwrap().guid
    }

    fn fake_library(dir: &Path, model: &Model) -> PathBuf {
        let path = dir.join(cargo_library_name(model));
        let mut bytes = b"\x7fELF fake library ".to_vec();
        bytes.extend_from_slice(guid(model).as_bytes());
        bytes.extend((0..4096u32).map(|i| (i * 7 % 251) as u8));
        fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn two_builds_are_byte_identical() {
        for model in MODELS {
            let dir = TempDir::new(&format!("repro-{}", model.key));
            let library = fake_library(&dir.0, model);
            let file = format!("{}.fmu", model.info.model_identifier);
            let first = dir.0.join("a").join(&file);
            let second = dir.0.join("b").join(&file);
            for output in [&first, &second] {
                package(&Options {
                    model,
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
            let binary = format!(
                "binaries/{}/{}.{}",
                PLATFORM.0, model.info.model_identifier, PLATFORM.1
            );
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
            let md = model_description::xml::parse(&xml).unwrap();
            assert_eq!(md.guid, guid(model));
            assert_eq!(
                md.co_simulation.unwrap().model_identifier,
                model.info.model_identifier
            );

            let mut lib = Vec::new();
            archive
                .by_name(&binary)
                .unwrap()
                .read_to_end(&mut lib)
                .unwrap();
            assert_eq!(lib, fs::read(&library).unwrap());
        }
    }

    #[test]
    fn the_models_are_distinct() {
        assert_ne!(guid(&OLEOSTRUT), guid(&AIRFRAME));
        assert_eq!(
            cargo_library_name(&AIRFRAME),
            format!("libairframe.{}", PLATFORM.1)
        );
    }

    #[test]
    fn missing_or_stale_library_is_reported() {
        let dir = TempDir::new("missing");
        let output = dir.0.join("x.fmu");
        let missing = dir.0.join("nope.so");
        let err = package(&Options {
            model: &OLEOSTRUT,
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
            model: &OLEOSTRUT,
            library: &stale,
            output: &output,
            check_guid: true,
        })
        .unwrap_err();
        assert!(err.contains("GUID"), "{err}");
        assert!(!output.exists());

        // The library of one model is refused as the binary of the other.
        let strut = fake_library(&dir.0, &OLEOSTRUT);
        let err = package(&Options {
            model: &AIRFRAME,
            library: &strut,
            output: &output,
            check_guid: true,
        })
        .unwrap_err();
        assert!(err.contains("tables/airframe/src/lib.rs"), "{err}");
        assert!(!output.exists());
    }
}
