//! `package-fmu`: packages the OleoStrut cdylib, its generated modelDescription.xml and the
//! documentation into a reproducible `OleoStrut.fmu`.
//!
//! ```text
//! cargo build --release -p oleostrut
//! cargo run -p oleostrut-fmu --release -- [--library PATH] [--output PATH] [--no-guid-check]
//! ```
//! Defaults (relative to the workspace root): `target/release/liboleostrut.so` and
//! `target/fmu/OleoStrut.fmu`.

mod archive;
mod documentation;
mod package;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "\
usage: package-fmu [--library PATH] [--output PATH] [--no-guid-check]

  --library PATH    the built cdylib (default: <workspace>/target/release/liboleostrut.so)
  --output PATH     the FMU to write (default: <workspace>/target/fmu/OleoStrut.fmu)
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
    let mut library = target.join("release").join(package::cargo_library_name());
    let mut output = target.join("fmu").join("OleoStrut.fmu");
    let mut check_guid = true;

    let mut args = std::env::args_os().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .map(PathBuf::from)
                .ok_or_else(|| format!("{name} needs a value\n\n{USAGE}"))
        };
        match arg.to_str() {
            Some("--library") => library = value("--library")?,
            Some("--output") => output = value("--output")?,
            Some("--no-guid-check") => check_guid = false,
            Some("-h" | "--help") => {
                print!("{USAGE}");
                return Ok(());
            }
            _ => return Err(format!("unknown argument {arg:?}\n\n{USAGE}")),
        }
    }

    let size = package::package(&package::Options {
        library: &library,
        output: &output,
        check_guid,
    })?;
    println!(
        "wrote {} ({size} bytes, GUID {}) from {}",
        output.display(),
        oleostrut::GUID,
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
