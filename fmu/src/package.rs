//! What goes into an FMU, and writing it.

use std::fs;
use std::path::{Path, PathBuf};

use model_description::xml::ModelDescription;

use crate::archive::{zip_bytes, Entry};
use crate::documentation;
use crate::library::{Library, Platform};

/// What to package.
#[derive(Debug, Clone)]
pub struct Request {
    /// One library per platform folder.
    pub binaries: Vec<(Platform, PathBuf)>,
    /// The Markdown rendered to `documentation/index.html`.
    pub documentation: PathBuf,
    /// The FMU to write; `None`: `<default_dir>/<modelIdentifier>.fmu`.
    pub output: Option<PathBuf>,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct Packaged {
    pub output: PathBuf,
    pub size: usize,
    pub model_identifier: String,
    pub guid: String,
}

/// The model description all binaries carry, parsed, with its modelIdentifier.
fn common_description(
    libraries: &[(Platform, Library)],
) -> Result<(ModelDescription, String), String> {
    let (_, first) = libraries
        .first()
        .ok_or("no binary given: pass --binary PLATFORM=PATH (or --library PATH)")?;
    for (_, other) in &libraries[1..] {
        if other.xml != first.xml {
            return Err(format!(
                "{} and {} carry different model descriptions (built from different model \
                 tables or versions); all binaries of one FMU must be built from the same source",
                first.path.display(),
                other.path.display()
            ));
        }
    }
    // FMI 3.0 libraries (fmi3_export::export_fmi3!) carry an FMI 3.0 description in the same
    // section; the page is rendered from its FMI 2.0 view (model_description::xml3).
    let parsed = if first.xml.contains("fmiVersion=\"3.0\"") {
        model_description::xml3::parse(&first.xml).map(|md| md.fmi2_view())
    } else {
        model_description::xml::parse(&first.xml)
    };
    let md = parsed.map_err(|e| {
        format!(
            "{}: the embedded modelDescription.xml does not parse: {e}",
            first.path.display()
        )
    })?;
    let identifier = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.clone())
        .filter(|id| !id.is_empty())
        .ok_or_else(|| {
            format!(
                "{}: the embedded modelDescription.xml has no CoSimulation modelIdentifier",
                first.path.display()
            )
        })?;
    if md.guid.trim().is_empty() {
        return Err(format!(
            "{}: the embedded modelDescription.xml has no GUID (instantiationToken)",
            first.path.display()
        ));
    }
    Ok((md, identifier))
}

/// The archive entries of the libraries (read and checked) and the documentation source.
pub fn fmu_entries(
    libraries: Vec<(Platform, Library)>,
    markdown: &str,
    markdown_name: &str,
) -> Result<(Vec<Entry>, ModelDescription, String), String> {
    let mut platforms: Vec<Platform> = libraries.iter().map(|(p, _)| *p).collect();
    platforms.sort();
    if let Some(pair) = platforms.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("two binaries given for {}", pair[0]));
    }
    let (md, identifier) = common_description(&libraries)?;
    for (platform, library) in &libraries {
        if platform.fmi_version() != md.fmi_version {
            return Err(format!(
                "binaries/{platform} is a folder of FMI {} archives, but {} carries an FMI {} \
                 model description (FMI 2.0: linux64, win64, darwin64; FMI 3.0: x86_64-linux, \
                 aarch64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin)",
                platform.fmi_version(),
                library.path.display(),
                md.fmi_version
            ));
        }
        library.check_platform(*platform)?;
    }
    let xml = libraries[0].1.xml.clone();
    let html = documentation::index_html(&md, markdown, markdown_name);
    let mut entries = vec![
        Entry::file("modelDescription.xml", xml),
        Entry::file("documentation/index.html", html),
    ];
    // FMI 3.0 standard, section 2.5.1.2: the licences of the FMU go to documentation/licenses/, entry point
    // license.{txt,html,spdx}; FMI 2.0 has no such folder.
    if md.fmi_version == "3.0" {
        if let Some(license) = md.license.as_deref() {
            let text = format!(
                "{} is licensed under {license} (SPDX license expression).\n",
                md.model_name
            );
            entries.push(Entry::file("documentation/licenses/license.txt", text));
        }
    }
    for (platform, library) in libraries {
        entries.push(Entry::executable(
            &platform.archive_path(&identifier),
            library.bytes,
        ));
    }
    Ok((entries, md, identifier))
}

/// How the page names its source: relative to the working directory, never an absolute path
/// (it would differ between checkouts and so break reproducibility).
fn display_name(path: &Path) -> String {
    let relative = match std::env::current_dir() {
        Ok(cwd) if path.is_absolute() => path.strip_prefix(&cwd).ok(),
        _ if path.is_relative() => Some(path),
        _ => None,
    };
    let name = match relative {
        Some(p) => p.to_string_lossy(),
        None => path.file_name().unwrap_or_default().to_string_lossy(),
    };
    name.replace('\\', "/")
}

/// Packages the request into one FMU; `default_dir` holds it when no output is given.
pub fn package(request: &Request, default_dir: &Path) -> Result<Packaged, String> {
    let libraries = request
        .binaries
        .iter()
        .map(|(platform, path)| Library::read(path).map(|l| (*platform, l)))
        .collect::<Result<Vec<_>, String>>()?;
    let markdown = fs::read_to_string(&request.documentation).map_err(|e| {
        format!(
            "cannot read the documentation {}: {e}",
            request.documentation.display()
        )
    })?;
    let name = display_name(&request.documentation);
    let (entries, md, identifier) = fmu_entries(libraries, &markdown, &name)?;
    let bytes = zip_bytes(&entries)?;

    let output = request
        .output
        .clone()
        .unwrap_or_else(|| default_dir.join(format!("{identifier}.fmu")));
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    // Write next to the target and rename, so that a failed run never leaves half an FMU.
    let tmp = output.with_extension("fmu.partial");
    fs::write(&tmp, &bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    fs::rename(&tmp, &output)
        .map_err(|e| format!("cannot move {} to {}: {e}", tmp.display(), output.display()))?;
    Ok(Packaged {
        output,
        size: bytes.len(),
        model_identifier: identifier,
        guid: md.guid,
    })
}
