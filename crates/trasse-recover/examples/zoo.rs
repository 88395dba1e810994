//! The scenario-zoo runner as an example (the same program as `cargo bench --bench zoo`):
//! `taskset -c 0 cargo run --release -p trasse-recover --example zoo -- --markdown`.

#[path = "../benches/zoo.rs"]
mod runner;

fn main() {
    runner::main()
}
