//! The binaries packaged in `target/fmu/OleoStrut.fmu` (scripts/build-fmu.sh), read with `object`:
//! each exports exactly the FMI 2.0 functions (docs/oleostrut.md §16.1), is stripped and still
//! carries its model description; win64 imports system DLLs only; darwin64 is universal
//! (x86_64 + arm64) with its minimum macOS versions. A test whose binary is not in the archive
//! (no FMU built, or a platform whose rustup target was not available) says so and passes
//! without checking: scripts/test.sh builds the FMU with all three first.

use std::collections::BTreeSet;
use std::io::Read;
use std::path::Path;

use object::read::macho::{LoadCommandVariant, MachHeader, MachOFile64};
use object::{Endianness, Object, ObjectSection};
use oleostrut_fmu::library::{embedded_xml, fat_slices};

include!("../../fmi2-export/src/symbols.rs");

/// A binary of the packaged FMU, or `None` (with the reason printed) when there is none.
fn packaged(platform: &str, file: &str) -> Option<Vec<u8>> {
    let fmu = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/OleoStrut.fmu");
    let Ok(bytes) = std::fs::read(&fmu) else {
        println!("SKIPPED: no {} (run scripts/build-fmu.sh)", fmu.display());
        return None;
    };
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).expect("the FMU is a zip");
    let name = format!("binaries/{platform}/{file}");
    let Ok(mut entry) = zip.by_name(&name) else {
        println!(
            "SKIPPED: {} has no {name} (its rustup target was not available to the build)",
            fmu.display()
        );
        return None;
    };
    let mut data = Vec::new();
    entry.read_to_end(&mut data).unwrap();
    println!("{name}: {} bytes", data.len());
    Some(data)
}

fn fmi2_set() -> BTreeSet<String> {
    FMI2_FUNCTIONS.iter().map(|s| s.to_string()).collect()
}

/// The exported names (Mach-O: without the leading underscore).
fn exports(bytes: &[u8]) -> BTreeSet<String> {
    let file = object::File::parse(bytes).expect("an object file");
    let macho = file.format() == object::BinaryFormat::MachO;
    file.exports()
        .expect("export table")
        .iter()
        .map(|e| {
            let name = String::from_utf8_lossy(e.name()).into_owned();
            if macho {
                name.strip_prefix('_').unwrap_or(&name).to_owned()
            } else {
                name
            }
        })
        .collect()
}

fn assert_exactly_fmi2(what: &str, bytes: &[u8]) {
    let got = exports(bytes);
    let want = fmi2_set();
    let extra: Vec<_> = got.difference(&want).take(10).collect();
    let missing: Vec<_> = want.difference(&got).collect();
    println!("{what}: {} exports (want the {} fmi2 functions); extra (first 10): {extra:?}; missing: {missing:?}", got.len(), want.len());
    assert!(
        extra.is_empty() && missing.is_empty(),
        "{what} does not export exactly the fmi2 functions"
    );
}

/// Stripped: no symbol table beyond the dynamic one, no debug sections; the model description
/// (link section) is still there.
fn assert_stripped_with_description(what: &str, bytes: &[u8]) {
    let file = object::File::parse(bytes).expect("an object file");
    let debug: Vec<String> = file
        .sections()
        .filter_map(|s| s.name().ok().map(str::to_owned))
        .filter(|n| n.starts_with(".debug") || n.starts_with("__debug") || n == ".symtab")
        .collect();
    println!("{what}: debug/symtab sections left: {debug:?}");
    assert!(debug.is_empty(), "{what} is not stripped: {debug:?}");
    let (xml, _, _) = embedded_xml(bytes).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        xml.contains("modelIdentifier=\"OleoStrut\""),
        "{what}: the embedded description is not OleoStrut's"
    );
}

/// The packaged binary of `platform` (None when it is not packaged), checked to export exactly the
/// FMI 2.0 functions and to be stripped with the description embedded.
fn checked_binary(platform: &str, file: &str) -> Option<Vec<u8>> {
    let bytes = packaged(platform, file)?;
    assert_exactly_fmi2(platform, &bytes);
    assert_stripped_with_description(platform, &bytes);
    Some(bytes)
}

#[test]
fn linux64_exports_only_fmi2_and_is_stripped() {
    checked_binary("linux64", "OleoStrut.so");
}

#[test]
fn win64_exports_only_fmi2_and_imports_only_system_dlls() {
    let Some(dll) = checked_binary("win64", "OleoStrut.dll") else {
        return;
    };
    let file = object::File::parse(&*dll).unwrap();
    let dlls: BTreeSet<String> = file
        .imports()
        .unwrap()
        .iter()
        .map(|i| String::from_utf8_lossy(i.library()).to_ascii_lowercase())
        .collect();
    // What Windows 10 and later ship (the Universal CRT through its api-ms-win-crt-* sets).
    let system = |d: &str| {
        d.starts_with("api-ms-win-")
            || [
                "kernel32.dll",
                "ntdll.dll",
                "ws2_32.dll",
                "userenv.dll",
                "bcryptprimitives.dll",
                "advapi32.dll",
                "ucrtbase.dll",
                "msvcrt.dll",
            ]
            .contains(&d)
    };
    let foreign: Vec<_> = dlls.iter().filter(|d| !system(d)).collect();
    println!("win64 imports {dlls:?}; not a system DLL: {foreign:?}");
    assert!(
        foreign.is_empty(),
        "win64 needs DLLs Windows does not ship: {foreign:?}"
    );
    assert!(!dlls
        .iter()
        .any(|d| d.contains("libgcc") || d.contains("winpthread")));
}

/// (architecture, minimum macOS as "major.minor") of each slice.
fn slice_info(slice: &[u8]) -> String {
    let file = MachOFile64::<Endianness>::parse(slice).expect("a 64-bit Mach-O slice");
    let endian = file.endian();
    let mut commands = file.macho_header().load_commands(endian, slice, 0).unwrap();
    let version = |v: u32| format!("{}.{}", v >> 16, (v >> 8) & 0xff);
    while let Some(command) = commands.next().unwrap() {
        match command.variant().unwrap() {
            LoadCommandVariant::BuildVersion(b) => return version(b.minos.get(endian)),
            LoadCommandVariant::VersionMin(v) => return version(v.version.get(endian)),
            _ => {}
        }
    }
    "none".to_owned()
}

#[test]
fn darwin64_is_universal_with_every_fmi2_function_in_both_slices() {
    let Some(dylib) = packaged("darwin64", "OleoStrut.dylib") else {
        return;
    };
    let slices = fat_slices(&dylib).expect("a universal Mach-O file");
    let archs: Vec<(String, String)> = slices
        .iter()
        .map(|(a, s)| (a.clone(), slice_info(s)))
        .collect();
    println!("darwin64 slices (arch, minimum macOS): {archs:?}");
    assert_eq!(
        archs,
        [
            ("x86_64".to_owned(), "10.12".to_owned()),
            ("arm64".to_owned(), "11.0".to_owned())
        ]
    );
    for (arch, slice) in &slices {
        let got = exports(slice);
        let missing: Vec<_> = fmi2_set()
            .into_iter()
            .filter(|f| !got.contains(f))
            .collect();
        println!(
            "darwin64 {arch}: {} exports; fmi2 functions missing: {missing:?}",
            got.len()
        );
        assert!(missing.is_empty());
        assert_stripped_with_description(&format!("darwin64 {arch}"), slice);
    }
}

/// The dylibs a slice links (LC_LOAD_DYLIB and its weak, re-export and upward forms).
fn linked_dylibs(slice: &[u8]) -> Vec<String> {
    let file = MachOFile64::<Endianness>::parse(slice).expect("a 64-bit Mach-O slice");
    let endian = file.endian();
    let mut commands = file.macho_header().load_commands(endian, slice, 0).unwrap();
    let mut dylibs = Vec::new();
    while let Some(command) = commands.next().unwrap() {
        if let LoadCommandVariant::Dylib(d) = command.variant().unwrap() {
            let name = command.string(endian, d.dylib.name).unwrap();
            dylibs.push(String::from_utf8_lossy(name).into_owned());
        }
    }
    dylibs
}

/// Each slice exports exactly the fmi2 functions, as linux64 and win64 do: the darwin64 link is
/// ld64.lld, which honours the export list (scripts/darwin-ld.sh; zig's Mach-O linker ignored it,
/// docs/oleostrut.md §19), and it binds to libSystem only (the stubs it links against).
#[test]
fn darwin64_exports_only_fmi2() {
    let Some(dylib) = packaged("darwin64", "OleoStrut.dylib") else {
        return;
    };
    for (arch, slice) in fat_slices(&dylib).unwrap() {
        assert_exactly_fmi2(&format!("darwin64 {arch}"), slice);
        let dylibs = linked_dylibs(slice);
        println!("darwin64 {arch} links {dylibs:?}");
        assert_eq!(dylibs, ["/usr/lib/libSystem.B.dylib"], "darwin64 {arch}");
    }
}
