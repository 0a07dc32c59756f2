//! `station`: the host CLI (to be written: issue 5).
fn main() {}
