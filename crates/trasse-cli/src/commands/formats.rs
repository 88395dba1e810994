//! `trasse formats`: print the registry.

pub fn run() -> anyhow::Result<()> {
    print!("{}", crate::registry::build().listing());
    Ok(())
}
