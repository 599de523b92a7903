//! `package-fmu`: packages a model's cdylib, its modelDescription.xml (generated here from the
//! model's variable table) and the documentation into a reproducible FMU.
//!
//! ```text
//! cargo build --release -p oleostrut          # or: -p airframe
//! cargo run -p oleostrut-fmu --release -- [--model oleostrut|airframe|oleostrut-integer] [--library PATH] [--output PATH] [--no-guid-check]
//! ```
//! Defaults (relative to the workspace root): model `oleostrut`, `target/release/lib<crate>.so`
//! and `target/fmu/<modelIdentifier>.fmu` (OleoStrut.fmu, Airframe.fmu).

mod archive;
mod documentation;
mod models;
mod package;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "\
usage: package-fmu [--model oleostrut|airframe|oleostrut-integer] [--library PATH] [--output PATH] [--no-guid-check]

  --model NAME      which FMU to package (default: oleostrut)
  --library PATH    the built cdylib (default: <workspace>/target/release/lib<model>.so)
  --output PATH     the FMU to write (default: <workspace>/target/fmu/<modelIdentifier>.fmu)
  --no-guid-check   package even if the library was built from another variable table
";

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu/ lies inside the workspace")
        .to_path_buf()
}

/// `CARGO_TARGET_DIR` if set (relative to the workspace root), else `<workspace>/target`.
fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    }
}

fn run() -> Result<(), String> {
    let root = workspace_root();
    let target = target_dir(&root);
    let mut model = &models::OLEOSTRUT;
    let mut library = None;
    let mut output = None;
    let mut check_guid = true;

    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("{name} needs a value\n\n{USAGE}"))
        };
        match arg.to_str() {
            Some("--model") => {
                let key = value("--model")?;
                let key = key.to_string_lossy();
                model = models::by_key(&key).ok_or_else(|| {
                    let known: Vec<&str> = models::MODELS.iter().map(|m| m.key).collect();
                    format!(
                        "unknown model {key:?} (known: {})\n\n{USAGE}",
                        known.join(", ")
                    )
                })?;
            }
            Some("--library") => library = Some(PathBuf::from(value("--library")?)),
            Some("--output") => output = Some(PathBuf::from(value("--output")?)),
            Some("--no-guid-check") => check_guid = false,
            Some("-h" | "--help") => {
                print!("{USAGE}");
                return Ok(());
            }
            _ => return Err(format!("unknown argument {arg:?}\n\n{USAGE}")),
        }
    }
    let library = library.unwrap_or_else(|| {
        target
            .join("release")
            .join(package::cargo_library_name(model))
    });
    let output = output.unwrap_or_else(|| {
        target
            .join("fmu")
            .join(format!("{}.fmu", model.info.model_identifier))
    });

    let (size, guid) = package::package(&package::Options {
        model,
        library: &library,
        output: &output,
        check_guid,
    })?;
    println!(
        "wrote {} ({size} bytes, GUID {guid}) from {}",
        output.display(),
        library.display()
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
