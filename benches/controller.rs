//! Loop timing of every control step.
fn main() {}
