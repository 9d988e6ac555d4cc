//! `wtdr` command-line interface.
fn main() {
    println!("wtdr");
}
