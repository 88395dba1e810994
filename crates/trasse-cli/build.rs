//! With a feature that links a system C library beside rusqlite's bundled SQLite (`gdal`,
//! and `proj` if one is added), hide the bundled SQLite's symbols from the binary's dynamic
//! symbol table, so that libgdal keeps using the system libsqlite3 it was built against
//! (dependencies.md: without this GDAL called the bundled SQLite and crashed or failed
//! creating GeoPackage layers).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let system_libs =
        ["CARGO_FEATURE_GDAL", "CARGO_FEATURE_PROJ"].iter().any(|f| std::env::var_os(f).is_some());
    if system_libs && std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg=-Wl,--exclude-libs,ALL");
    }
}
