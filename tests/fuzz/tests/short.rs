//! The short fuzzing run that goes with every test run: each target takes
//! 20,000 mutated inputs (the plan parser 4,000: it compiles whole plans)
//! and none may panic. The long run is `cargo run --release -p baton-fuzz`.

#[test]
fn no_decoder_panics_on_mutated_inputs() {
    let mut failures = Vec::new();
    for target in fuzz::targets::all() {
        let inputs = if target.name == "plan" { 4_000 } else { 20_000 };
        let o = fuzz::run(&target, inputs, 1, 2);
        // The mutations reach both sides of every decoder.
        assert!(o.accepted < o.inputs, "{}: every input accepted", o.name);
        if o.name != "keys" {
            assert!(o.accepted > 0, "{}: no input accepted", o.name);
        }
        if o.panic_count > 0 {
            failures.push(format!(
                "{}: {} panics, first on input {} ({} bytes: {:?})",
                o.name,
                o.panic_count,
                o.panics[0].0,
                o.panics[0].1.len(),
                String::from_utf8_lossy(&o.panics[0].1)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
