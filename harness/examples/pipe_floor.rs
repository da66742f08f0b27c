//! The floor under the external planner protocol's round trip on this machine: a line of a
//! `state`'s size written to `cat` and read back, 20,000 times, with no JSON on either side
//! (`scripts/protocol_bench.py` prints it beside the protocol's own figures).
//!
//! `target/release/examples/pipe_floor [BYTES]` (default 1300, about a `state` without
//! `proximity`).

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Instant;

fn main() {
    let size: usize = std::env::args().nth(1).map_or(1300, |s| s.parse().expect("BYTES is a number"));
    let mut child =
        Command::new("cat").stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().expect("cat runs");
    let mut to_cat = child.stdin.take().expect("piped");
    let mut from_cat = BufReader::new(child.stdout.take().expect("piped"));
    let mut line = "x".repeat(size);
    line.push('\n');
    let mut back = String::new();
    let n = 20_000;
    let started = Instant::now();
    for _ in 0..n {
        to_cat.write_all(line.as_bytes()).expect("write");
        back.clear();
        from_cat.read_line(&mut back).expect("read");
    }
    let per = started.elapsed().as_secs_f64() / f64::from(n) * 1e6;
    drop(to_cat);
    child.wait().expect("cat exits");
    println!("{per:.1}");
}
