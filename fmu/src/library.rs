//! Reading the model description a model library carries.
//!
//! `fmi2_export::export_fmi2!` embeds the model's modelDescription.xml in a named link section:
//! `.fmi_xml` in ELF and PE libraries, `__DATA,__fmi_xml` in Mach-O. This reads it back with
//! the `object` crate; nothing of the model is linked, generated or searched for.

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use object::{Architecture, BinaryFormat, Object, ObjectSection};

/// The link section, as named by `fmi2_export::embedded` (not a dependency: the packager links
/// no FMI layer). ELF and PE (at most 8 bytes there).
pub const SECTION: &str = ".fmi_xml";
/// The Mach-O segment and section.
pub const MACHO_SEGMENT: &str = "__DATA";
pub const MACHO_SECTION: &str = "__fmi_xml";

/// A platform folder (`binaries/<platform>/`): the FMI 2.0 folders, and the FMI 3.0 platform
/// tuples `<arch>-<sys>` (FMI 3.0 standard, section 2.5.1.4), one architecture each (no universal binary).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Platform {
    Linux32,
    Linux64,
    Win32,
    Win64,
    Darwin32,
    Darwin64,
    X86_64Linux,
    Aarch64Linux,
    X86_64Windows,
    X86_64Darwin,
    Aarch64Darwin,
}

impl Platform {
    pub const ALL: [Platform; 11] = [
        Platform::Linux64,
        Platform::Win64,
        Platform::Darwin64,
        Platform::Linux32,
        Platform::Win32,
        Platform::Darwin32,
        Platform::X86_64Linux,
        Platform::Aarch64Linux,
        Platform::X86_64Windows,
        Platform::X86_64Darwin,
        Platform::Aarch64Darwin,
    ];

    /// The FMI version whose archives have this folder: "2.0" or "3.0".
    pub fn fmi_version(self) -> &'static str {
        match self.architecture() {
            Some(_) => "3.0",
            None => "2.0",
        }
    }

    /// The one architecture of an FMI 3.0 tuple (FMI 2.0 folders name only the word size).
    fn architecture(self) -> Option<Architecture> {
        match self {
            Platform::X86_64Linux | Platform::X86_64Windows | Platform::X86_64Darwin => {
                Some(Architecture::X86_64)
            }
            Platform::Aarch64Linux | Platform::Aarch64Darwin => Some(Architecture::Aarch64),
            _ => None,
        }
    }

    /// The platform of the host the packager was built for (what `--library` means).
    pub const HOST: Platform = if cfg!(target_os = "macos") {
        if cfg!(target_pointer_width = "64") {
            Platform::Darwin64
        } else {
            Platform::Darwin32
        }
    } else if cfg!(windows) {
        if cfg!(target_pointer_width = "64") {
            Platform::Win64
        } else {
            Platform::Win32
        }
    } else if cfg!(target_pointer_width = "64") {
        Platform::Linux64
    } else {
        Platform::Linux32
    };

    /// The folder name of the FMI 2.0 standard.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux32 => "linux32",
            Platform::Linux64 => "linux64",
            Platform::Win32 => "win32",
            Platform::Win64 => "win64",
            Platform::Darwin32 => "darwin32",
            Platform::Darwin64 => "darwin64",
            Platform::X86_64Linux => "x86_64-linux",
            Platform::Aarch64Linux => "aarch64-linux",
            Platform::X86_64Windows => "x86_64-windows",
            Platform::X86_64Darwin => "x86_64-darwin",
            Platform::Aarch64Darwin => "aarch64-darwin",
        }
    }

    pub fn parse(name: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.folder() == name)
    }

    /// Suffix of the shared library an importer loads on this platform.
    pub fn suffix(self) -> &'static str {
        match self.format() {
            BinaryFormat::Pe => "dll",
            BinaryFormat::MachO => "dylib",
            _ => "so",
        }
    }

    fn format(self) -> BinaryFormat {
        match self {
            Platform::Linux32 | Platform::Linux64 => BinaryFormat::Elf,
            Platform::X86_64Linux | Platform::Aarch64Linux => BinaryFormat::Elf,
            Platform::Win32 | Platform::Win64 | Platform::X86_64Windows => BinaryFormat::Pe,
            Platform::Darwin32 | Platform::Darwin64 => BinaryFormat::MachO,
            Platform::X86_64Darwin | Platform::Aarch64Darwin => BinaryFormat::MachO,
        }
    }

    fn is_64(self) -> bool {
        !matches!(
            self,
            Platform::Linux32 | Platform::Win32 | Platform::Darwin32
        )
    }

    /// Archive path of the binary of model `identifier`.
    pub fn archive_path(self, identifier: &str) -> String {
        format!("binaries/{}/{identifier}.{}", self.folder(), self.suffix())
    }
}

impl fmt::Display for Platform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.folder())
    }
}

/// A model library read from disk.
#[derive(Debug, Clone)]
pub struct Library {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    /// The embedded modelDescription.xml, exactly as the model's build wrote it.
    pub xml: String,
    format: BinaryFormat,
    is_64: bool,
    /// `None` for a universal Mach-O file (several).
    architecture: Option<Architecture>,
}

fn format_name(format: BinaryFormat) -> &'static str {
    match format {
        BinaryFormat::Elf => "ELF",
        BinaryFormat::Pe => "PE",
        BinaryFormat::MachO => "Mach-O",
        _ => "other",
    }
}

impl Library {
    /// Reads a library and the model description in its link section.
    pub fn read(path: &Path) -> Result<Library, String> {
        let bytes = fs::read(path)
            .map_err(|e| format!("cannot read the model library {}: {e}", path.display()))?;
        let (xml, format, is_64) =
            embedded_xml(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        let architecture = object::File::parse(&*bytes).ok().map(|f| f.architecture());
        Ok(Library {
            path: path.to_owned(),
            bytes,
            xml,
            format,
            is_64,
            architecture,
        })
    }

    /// Refuses a library that an importer on `platform` could not load.
    pub fn check_platform(&self, platform: Platform) -> Result<(), String> {
        if let Some(wanted) = platform
            .architecture()
            .filter(|&a| self.architecture != Some(a))
        {
            return Err(format!(
                "{} is a {} library, not one for {platform} ({wanted:?}; FMI 3.0 has one \
                 folder per architecture, so no universal binary)",
                self.path.display(),
                self.architecture
                    .map_or("universal".to_owned(), |a| format!("{a:?}")),
            ));
        }
        if self.format == platform.format() && self.is_64 == platform.is_64() {
            return Ok(());
        }
        Err(format!(
            "{} is a {}-bit {} library, not one for {platform} ({}-bit {})",
            self.path.display(),
            if self.is_64 { 64 } else { 32 },
            format_name(self.format),
            if platform.is_64() { 64 } else { 32 },
            format_name(platform.format()),
        ))
    }
}

/// The model description embedded in an object file, with the file's format and word size.
///
/// A universal (fat) Mach-O library is read slice by slice: every slice must be 64-bit and carry
/// the same model description.
pub fn embedded_xml(bytes: &[u8]) -> Result<(String, BinaryFormat, bool), String> {
    if let Ok(slices) = fat_slices(bytes) {
        let mut found: Option<String> = None;
        for (arch, slice) in &slices {
            let (xml, format, is_64) =
                embedded_xml(slice).map_err(|e| format!("its {arch} slice {e}"))?;
            if format != BinaryFormat::MachO || !is_64 {
                return Err(format!("its {arch} slice is not a 64-bit Mach-O library"));
            }
            match &found {
                Some(x) if *x != xml => {
                    return Err(format!(
                        "its {arch} slice carries another model description than the first slice"
                    ))
                }
                _ => found = Some(xml),
            }
        }
        let xml = found.ok_or("is a universal Mach-O file without slices")?;
        return Ok((xml, BinaryFormat::MachO, true));
    }
    let file = object::File::parse(bytes)
        .map_err(|e| format!("not an ELF, PE or Mach-O library ({e})"))?;
    let format = file.format();
    let section = if format == BinaryFormat::MachO {
        file.sections()
            .find(|s| s.name() == Ok(MACHO_SECTION) && s.segment_name() == Ok(Some(MACHO_SEGMENT)))
    } else {
        file.section_by_name(SECTION)
    };
    let where_ = if format == BinaryFormat::MachO {
        format!("{MACHO_SEGMENT},{MACHO_SECTION}")
    } else {
        SECTION.to_owned()
    };
    let section = section.ok_or_else(|| {
        format!(
            "has no {where_} section, so it carries no model description: build it from a \
             crate that invokes fmi2_export::export_fmi2! (a library stripped of that section, \
             or built by an older version, cannot be packaged)"
        )
    })?;
    let data = section
        .data()
        .map_err(|e| format!("cannot read its {where_} section: {e}"))?;
    // PE pads sections to the file alignment with zeros; the XML itself contains none.
    let end = data.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
    let xml = std::str::from_utf8(&data[..end])
        .map_err(|e| format!("its {where_} section is not UTF-8 text: {e}"))?;
    if !xml.trim_start().starts_with("<?xml") {
        return Err(format!(
            "its {where_} section does not hold an XML document"
        ));
    }
    Ok((xml.to_owned(), format, file.is_64()))
}

/// The slices of a universal (fat) Mach-O file, each with its architecture's name; an error for
/// any other file.
pub fn fat_slices(bytes: &[u8]) -> Result<Vec<(String, &[u8])>, String> {
    use object::read::macho::{FatArch, MachOFatFile, MachOFatFile32, MachOFatFile64};
    fn name(cpu: u32) -> String {
        match cpu {
            object::macho::CPU_TYPE_X86_64 => "x86_64".to_owned(),
            object::macho::CPU_TYPE_ARM64 => "arm64".to_owned(),
            other => format!("cputype {other:#x}"),
        }
    }
    fn slices<'a, Fat: FatArch>(
        fat: MachOFatFile<'a, Fat>,
        bytes: &'a [u8],
    ) -> Result<Vec<(String, &'a [u8])>, String> {
        fat.arches()
            .iter()
            .map(|a| Ok((name(a.cputype()), a.data(bytes).map_err(|e| e.to_string())?)))
            .collect()
    }
    match object::FileKind::parse(bytes).map_err(|e| e.to_string())? {
        object::FileKind::MachOFat32 => slices(
            MachOFatFile32::parse(bytes).map_err(|e| e.to_string())?,
            bytes,
        ),
        object::FileKind::MachOFat64 => slices(
            MachOFatFile64::parse(bytes).map_err(|e| e.to_string())?,
            bytes,
        ),
        _ => Err("not a universal Mach-O file".to_owned()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn platforms() {
        for p in Platform::ALL {
            assert_eq!(Platform::parse(p.folder()), Some(p));
        }
        assert_eq!(Platform::parse("linux"), None);
        assert_eq!(Platform::Linux64.archive_path("M"), "binaries/linux64/M.so");
        assert_eq!(Platform::Win64.archive_path("M"), "binaries/win64/M.dll");
        assert_eq!(
            Platform::Darwin64.archive_path("M"),
            "binaries/darwin64/M.dylib"
        );
        assert_eq!(
            Platform::Aarch64Linux.archive_path("M"),
            "binaries/aarch64-linux/M.so"
        );
        assert_eq!(
            Platform::X86_64Windows.archive_path("M"),
            "binaries/x86_64-windows/M.dll"
        );
        assert_eq!(Platform::Aarch64Darwin.fmi_version(), "3.0");
        assert_eq!(Platform::Win64.fmi_version(), "2.0");
    }

    #[test]
    fn not_an_object() {
        let err = embedded_xml(b"no object file here").unwrap_err();
        assert!(err.contains("not an ELF, PE or Mach-O library"), "{err}");
    }
}
