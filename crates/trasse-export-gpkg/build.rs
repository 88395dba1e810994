//! With feature `gdal`, hide the bundled SQLite's symbols from the dynamic symbol table of
//! this crate's tests and examples (`-Wl,--exclude-libs,ALL`). Without it libgdal binds to
//! rusqlite's bundled SQLite (built with foreign keys on) instead of the system libsqlite3
//! it was built against: measured here, GDAL's GPKG driver then failed creating a layer
//! ("FOREIGN KEY constraint failed" on gpkg_geometry_columns), and dependencies.md saw a
//! segfault with libspatialite. Binaries of other crates need the same line (trasse-cli's
//! build.rs has it).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let gdal = std::env::var_os("CARGO_FEATURE_GDAL").is_some();
    if gdal && std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg=-Wl,--exclude-libs,ALL");
    }
}
