//! The one place where formats are registered: adding a format is one line here.

use trasse_core::registry::Registry;

/// Every importer and exporter of this build.
pub fn build() -> Registry {
    #[allow(unused_mut)]
    let mut registry = Registry::new();
    registry
}
