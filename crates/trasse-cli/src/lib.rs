//! The library half of the `trasse` binary: the format registry, the per-drive
//! pipeline (import → georeferencing → recovery → export) that `trasse convert`,
//! `trasse batch` and the benchmarks share, and the batch runner. It only wires the
//! stage crates together through their public APIs.

pub mod batch;
pub mod pipeline;
pub mod registry;
