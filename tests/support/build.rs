fn main() {
    // The FMI logger is variadic; stable Rust cannot define variadic functions, so a few lines
    // of C format the message and hand it to Rust.
    println!("cargo:rerun-if-changed=src/logger.c");
    if std::env::var_os("CARGO_FEATURE_FMI").is_none() {
        return; // no harness, no logger
    }
    cc::Build::new()
        .file("src/logger.c")
        .compile("fmi2_test_logger");
}
