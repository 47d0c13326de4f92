//! Write the golden traces (the conformance kit, `neurotrack::golden`) as JSON to stdout:
//!
//! `cargo run --release -p neurotrack --example golden > crates/neurotrack/tests/golden/traces.json`
//!
//! Run it only when a change is meant to move the numbers, and say so in the commit.

fn main() -> neurotrack::Result<()> {
    let file = neurotrack::golden::golden_file()?;
    let text = serde_json::to_string_pretty(&file).map_err(|e| neurotrack::Error::Json {
        what: "the golden traces".into(),
        source: e,
    })?;
    println!("{text}");
    Ok(())
}
