//! The generic FMU packager behind `package-fmu`: it reads the modelDescription.xml that each
//! model library carries in its link section ([`library`]), checks that every binary of the
//! archive carries the same one, renders `documentation/index.html` from the model's Markdown
//! specification ([`documentation`]) and writes a reproducible zip ([`archive`]).

pub mod archive;
pub mod documentation;
pub mod library;
pub mod package;

pub use library::{Library, Platform};
pub use package::{package, Packaged, Request};
