//! The scenario files of the repository's `scenarios/` folder, for the tests that fly them.

use std::path::Path;

use supertwist_sim::Scenario;

/// `scenarios/<name>` of this repository, parsed (panics with the parser's message if it does
/// not parse: the files are part of the tested tree).
pub fn load(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
