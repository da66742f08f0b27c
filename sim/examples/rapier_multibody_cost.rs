//! Minimal reproduction, rapier3d-f64 only, of where a 7-DOF multibody's step goes: the chain
//! of [`sim::exercise::bare_chain`] (seven revolute links, alternating axes, 0.1 m apart, 1 kg
//! each, no colliders, no limits, no motors, gravity on, 1 ms steps; rapier's public API only,
//! so the function can be pasted into a report as it is). For the report upstream
//! (docs/DESIGN.md, "Where a physics step goes"), and the floor of `scripts/physics_bench.py`:
//! what rapier's multibody costs with nothing of the simulator's around it.
//!
//! `cargo run --release -p sim --example rapier_multibody_cost` prints the time per step;
//! `valgrind --tool=callgrind target/release/examples/rapier_multibody_cost 3000` and
//! `callgrind_annotate --inclusive=yes` show `Multibody::update_mass_matrix` at about half of
//! the step's instructions.

fn main() {
    let steps: u64 = std::env::args().nth(1).map_or(20_000, |s| s.parse().expect("a step count"));
    let (mut world, _) = sim::exercise::bare_chain();
    let started = std::time::Instant::now();
    for _ in 0..steps {
        world.step();
    }
    let elapsed = started.elapsed().as_secs_f64();
    println!("{steps} steps of a 7-link rapier multibody: {:.2} us/step", elapsed / steps as f64 * 1e6);
}
