//! Writes the random field of a seed (`auv::fields`) as a scenario file on stdout, so a case
//! of the safety campaign can be rerun with `auv run`:
//!
//! ```sh
//! cargo run --release --example field_toml -- 11 > /tmp/field-11.toml
//! ```

fn main() -> std::process::ExitCode {
    let Some(seed) = std::env::args().nth(1).and_then(|s| s.parse::<u64>().ok()) else {
        eprintln!("usage: field_toml SEED (a whole number)");
        return std::process::ExitCode::from(2);
    };
    match auv::fields::scenario_toml(&auv::fields::random_field(seed)) {
        Ok(text) => {
            print!("{text}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: cannot write the field as TOML: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
