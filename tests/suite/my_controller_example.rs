//! `examples/my_controller.rs` runs in `cargo test` (and so in CI): a custom controller is
//! simulated, falsified and fuzzed through the public traits.
#[path = "../../examples/my_controller.rs"]
mod my_controller;

#[test]
fn the_custom_controller_example_runs() {
    my_controller::main().expect("the example runs to the end");
}
