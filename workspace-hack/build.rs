// cargo considers a package's build-dependencies (here: the proc-macro crates' features to
// unify) only when it has a build script.
fn main() {}
