//! The packager against the real model libraries: `cargo build --release -p oleostrut -p
//! airframe` is run first (a no-op when they are fresh), and their `.fmi_xml` sections read.

use std::fs;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use object::{Object, ObjectSection, ObjectSymbol};
use oleostrut_fmu::documentation::escape;
use oleostrut_fmu::{package, Library, Platform, Request};

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixture.md");

fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// The target folder this test was built into (`<target>/<profile>/deps/<test>`).
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.ancestors().nth(3).unwrap().to_path_buf()
}

/// `<target>/release/lib<name>.so`, built (once per test process) by cargo.
fn release_library(name: &str) -> PathBuf {
    static BUILT: OnceLock<()> = OnceLock::new();
    BUILT.get_or_init(|| {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let status = Command::new(cargo)
            .args([
                "build",
                "--release",
                "--quiet",
                "-p",
                "oleostrut",
                "-p",
                "airframe",
            ])
            .env("CARGO_TARGET_DIR", target_dir())
            .current_dir(workspace())
            .status()
            .expect("run cargo build");
        assert!(
            status.success(),
            "cargo build --release -p oleostrut -p airframe failed"
        );
    });
    target_dir()
        .join("release")
        .join(format!("lib{name}.{}", Platform::HOST.suffix()))
}

struct TempDir(PathBuf);
impl TempDir {
    fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("package-fmu-{tag}-{}", std::process::id()));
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

fn request(binaries: Vec<(Platform, PathBuf)>, output: &Path) -> Request {
    Request {
        binaries,
        documentation: FIXTURE.into(),
        output: Some(output.to_owned()),
    }
}

fn entry(fmu: &[u8], name: &str) -> Vec<u8> {
    let mut archive = zip::ZipArchive::new(Cursor::new(fmu)).unwrap();
    let mut bytes = Vec::new();
    archive
        .by_name(name)
        .unwrap()
        .read_to_end(&mut bytes)
        .unwrap();
    bytes
}

#[test]
fn the_release_library_carries_its_model_description() {
    for (name, identifier) in [("oleostrut", "OleoStrut"), ("airframe", "Airframe")] {
        let path = release_library(name);
        let library = Library::read(&path).unwrap();
        let md = model_description::xml::parse(&library.xml).unwrap();
        assert_eq!(md.co_simulation.unwrap().model_identifier, identifier);
        assert!(
            md.guid.starts_with('{') && md.guid.ends_with('}'),
            "{}",
            md.guid
        );
        // fmi2Instantiate checks the same GUID: the binary holds it (in the section).
        assert!(library.xml.contains(&format!(" guid=\"{}\"", md.guid)));

        // The section is data, not an exported symbol.
        let file = object::File::parse(&*library.bytes).unwrap();
        let section = file.section_by_name(".fmi_xml").unwrap().index();
        for symbol in file.dynamic_symbols() {
            assert_ne!(
                symbol.section_index(),
                Some(section),
                "{name}: {} exports the embedded description",
                symbol.name().unwrap_or("?")
            );
        }
    }
}

#[test]
fn a_stripped_library_keeps_the_section() {
    let path = release_library("oleostrut");
    let dir = TempDir::new("strip");
    let stripped = dir.0.join("liboleostrut.so");
    fs::copy(&path, &stripped).unwrap();
    match Command::new("strip")
        .arg("--strip-all")
        .arg(&stripped)
        .status()
    {
        Ok(status) => assert!(status.success()),
        Err(e) => {
            eprintln!("strip not available ({e}): not tested");
            return;
        }
    }
    assert!(fs::metadata(&stripped).unwrap().len() < fs::metadata(&path).unwrap().len());
    let a = Library::read(&path).unwrap();
    let b = Library::read(&stripped).unwrap();
    assert_eq!(a.xml, b.xml);
}

#[test]
fn a_library_without_the_section_is_refused() {
    // This test's own executable is an ELF file without a model description.
    let me = std::env::current_exe().unwrap();
    let dir = TempDir::new("nosection");
    let output = dir.0.join("x.fmu");
    let err = package(
        &request(vec![(Platform::HOST, me.clone())], &output),
        &dir.0,
    )
    .unwrap_err();
    assert!(err.contains(&me.display().to_string()), "{err}");
    assert!(err.contains("has no .fmi_xml section"), "{err}");
    assert!(err.contains("export_fmi2!"), "{err}");
    assert!(!output.exists());

    let text = dir.0.join("not-a-library.so");
    fs::write(&text, "not an object file").unwrap();
    let err = package(&request(vec![(Platform::HOST, text)], &output), &dir.0).unwrap_err();
    assert!(err.contains("not an ELF, PE or Mach-O library"), "{err}");

    let missing = dir.0.join("missing.so");
    let err = package(&request(vec![(Platform::HOST, missing)], &output), &dir.0).unwrap_err();
    assert!(err.contains("cannot read the model library"), "{err}");
    assert!(!output.exists());
}

#[test]
fn binaries_with_different_descriptions_are_refused() {
    use Platform::{Linux64, Win64};
    let strut = release_library("oleostrut");
    let airframe = release_library("airframe");
    let dir = TempDir::new("mismatch");
    let output = dir.0.join("x.fmu");
    let refused = |binaries: &[(Platform, &PathBuf)]| {
        let binaries = binaries.iter().map(|(p, b)| (*p, (*b).clone())).collect();
        let err = package(&request(binaries, &output), &dir.0).unwrap_err();
        assert!(!output.exists());
        err
    };

    let err = refused(&[(Linux64, &strut), (Win64, &airframe)]);
    assert!(err.contains("carry different model descriptions"), "{err}");
    assert!(err.contains(&strut.display().to_string()), "{err}");
    assert!(err.contains(&airframe.display().to_string()), "{err}");

    // The same description, but a library of the wrong platform, or twice the same platform.
    let err = refused(&[(Linux64, &strut), (Win64, &strut)]);
    assert!(err.contains("not one for win64"), "{err}");
    let err = refused(&[(Linux64, &strut), (Linux64, &strut)]);
    assert!(err.contains("two binaries given for linux64"), "{err}");
}

#[test]
fn two_runs_of_the_command_are_byte_identical() {
    let library = release_library("oleostrut");
    let dir = TempDir::new("repro");
    let mut fmus = Vec::new();
    for run in ["a", "b"] {
        let output = dir.0.join(run).join("OleoStrut.fmu");
        let status = Command::new(env!("CARGO_BIN_EXE_package-fmu"))
            .arg("--library")
            .arg(&library)
            .args(["--documentation", FIXTURE, "--output"])
            .arg(&output)
            .output()
            .unwrap();
        assert!(status.status.success(), "{status:?}");
        fmus.push(fs::read(&output).unwrap());
    }
    assert_eq!(fmus[0], fmus[1], "two packagings differ");

    let fmu = &fmus[0];
    let archive = zip::ZipArchive::new(Cursor::new(fmu)).unwrap();
    let names: Vec<String> = archive
        .file_names()
        .map(|n| n.unwrap().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "binaries/linux64/OleoStrut.so",
            "documentation/index.html",
            "modelDescription.xml"
        ]
    );
    assert_eq!(
        entry(fmu, "binaries/linux64/OleoStrut.so"),
        fs::read(&library).unwrap()
    );
    let xml = String::from_utf8(entry(fmu, "modelDescription.xml")).unwrap();
    assert_eq!(xml, Library::read(&library).unwrap().xml);
}

#[test]
fn the_documentation_shows_the_markdown_and_every_variable() {
    for name in ["oleostrut", "airframe"] {
        let library = release_library(name);
        let dir = TempDir::new(&format!("doc-{name}"));
        let done = package(
            &request(vec![(Platform::HOST, library)], &dir.0.join("m.fmu")),
            &dir.0,
        )
        .unwrap();
        let fmu = fs::read(&done.output).unwrap();
        let html = String::from_utf8(entry(&fmu, "documentation/index.html")).unwrap();
        let xml = String::from_utf8(entry(&fmu, "modelDescription.xml")).unwrap();
        let md = model_description::xml::parse(&xml).unwrap();
        assert!(!md.model_variables.variables.is_empty());
        for v in &md.model_variables.variables {
            assert!(
                html.contains(&format!("<td>{}</td>", escape(&v.name))),
                "{name}: {}",
                v.name
            );
            if let Some(d) = &v.description {
                assert!(html.contains(&escape(d)), "{name}: {}", v.name);
            }
        }
        for u in md.unit_definitions.iter().flat_map(|u| &u.units) {
            assert!(
                html.contains(&format!("<code>{}</code>", escape(&u.name))),
                "{}",
                u.name
            );
        }
        assert!(html.contains(&md.guid));
        assert!(html.contains(&format!("<h1>{}</h1>", escape(&md.model_name))));

        // The Markdown: stable section ids, tables, citations, and the interface where asked.
        assert!(html.contains("<h2 id=\"s1\">1. Overview</h2>"));
        assert!(html.contains("<h3 id=\"s2.1\">2.1 Force</h3>"));
        assert!(html.contains("<a href=\"#s2.1\">§2.1</a>"));
        assert!(html.contains("other.md §2.1"));
        assert!(html.contains("<th>symbol</th>"));
        let interface = html.find("id=\"fmu-variables\"").unwrap();
        assert!(html.find("id=\"interface\"").unwrap() < interface);
        assert!(interface < html.find("id=\"s3\"").unwrap());
        // No absolute path of this checkout (the archive would depend on where it was built).
        assert!(html.contains("tests/fixture.md"));
        assert!(!html.contains(env!("CARGO_MANIFEST_DIR")));
        for needle in ["<script", "<link", "@import"] {
            assert!(!html.contains(needle), "{needle}");
        }
    }
}
