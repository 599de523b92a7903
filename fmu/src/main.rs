//! `package-fmu`: packages model libraries (which carry their modelDescription.xml in the link
//! section `.fmi_xml`, `__DATA,__fmi_xml` on Mach-O) and the model's Markdown documentation into
//! one reproducible FMU.
//!
//! ```text
//! cargo build --release -p oleostrut
//! cargo run --release -p oleostrut-fmu -- --library target/release/liboleostrut.so --documentation docs/oleostrut.md
//! ```

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use oleostrut_fmu::{package, Platform, Request};

const USAGE: &str = "\
usage: package-fmu --binary PLATFORM=PATH [--binary PLATFORM=PATH ...] --documentation FILE.md [--output PATH]
       package-fmu --library PATH --documentation FILE.md [--output PATH]

  --binary PLATFORM=PATH  a model library for one FMI 2.0 platform folder (linux64, win64,
                          darwin64, linux32, win32, darwin32), stored as
                          binaries/PLATFORM/<modelIdentifier>.{so,dll,dylib}; all binaries must
                          carry the same model description
  --library PATH          short for --binary <this host's platform>=PATH
  --documentation FILE    the Markdown rendered to documentation/index.html, followed by the
                          variable table of the embedded modelDescription.xml
  --output PATH           the FMU to write (default: <workspace>/target/fmu/<modelIdentifier>.fmu)

The model description, GUID and modelIdentifier are read from the libraries themselves.
";

/// `CARGO_TARGET_DIR` if set (relative to the workspace root), else `<workspace>/target`.
fn default_dir() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu/ lies inside the workspace");
    let target = match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    };
    target.join("fmu")
}

fn parse_binary(value: &str) -> Result<(Platform, PathBuf), String> {
    let (platform, path) = value
        .split_once('=')
        .ok_or_else(|| format!("--binary needs PLATFORM=PATH, not {value:?}"))?;
    let platform = Platform::parse(platform).ok_or_else(|| {
        let known: Vec<&str> = Platform::ALL.iter().map(|p| p.folder()).collect();
        format!(
            "unknown platform {platform:?} (FMI 2.0 folders: {})",
            known.join(", ")
        )
    })?;
    if path.is_empty() {
        return Err(format!("--binary {value}: no path"));
    }
    Ok((platform, PathBuf::from(path)))
}

fn run() -> Result<(), String> {
    let mut binaries = Vec::new();
    let mut documentation = None;
    let mut output = None;
    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("{name} needs a value\n\n{USAGE}"))
        };
        match arg.to_str() {
            Some("--binary") => {
                let v = value("--binary")?;
                let v = v
                    .to_str()
                    .ok_or_else(|| format!("--binary {v:?}: not UTF-8"))?;
                binaries.push(parse_binary(v)?);
            }
            Some("--library") => binaries.push((Platform::HOST, value("--library")?.into())),
            Some("--documentation") => {
                documentation = Some(PathBuf::from(value("--documentation")?))
            }
            Some("--output") => output = Some(PathBuf::from(value("--output")?)),
            Some("-h" | "--help") => {
                print!("{USAGE}");
                return Ok(());
            }
            _ => return Err(format!("unknown argument {arg:?}\n\n{USAGE}")),
        }
    }
    if binaries.is_empty() {
        return Err(format!("no binary given\n\n{USAGE}"));
    }
    let documentation =
        documentation.ok_or_else(|| format!("--documentation is required\n\n{USAGE}"))?;
    let done = package(
        &Request {
            binaries,
            documentation,
            output,
        },
        &default_dir(),
    )?;
    println!(
        "wrote {} ({} bytes, {}, GUID {})",
        done.output.display(),
        done.size,
        done.model_identifier,
        done.guid
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package-fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
