//! # supertwist._core
//!
//! The Rust side of the `supertwist` Python package (built by maturin as an abi3 extension
//! module, Python ≥ 3.9): scenarios, runs, the steppable simulation and campaigns of
//! `supertwist-sim`, with the GIL released while the simulator runs. The pure-Python layer
//! (`python/supertwist/`) turns the raw results into numpy arrays and dicts; the public API
//! is documented there and in `python/supertwist/_core.pyi`.
//!
//! Arrays cross the boundary without the `numpy` crate (so no second ABI to match and no extra
//! build): a log is one `bytes` of f64 columns read with `numpy.frombuffer`, and the live
//! state and estimate vectors are `bytearray`s that Rust overwrites in place and Python views
//! once with `numpy.frombuffer` (nothing is allocated per step).

use pyo3::prelude::*;

mod campaign;
mod convert;
mod errors;
mod flight;
mod simulation;

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("MissionError", py.get_type::<errors::MissionError>())?;
    m.add("CampaignError", py.get_type::<errors::CampaignError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "LOG_COLUMNS",
        supertwist_sim::LogRow::CSV_HEADER
            .split(',')
            .collect::<Vec<_>>(),
    )?;
    m.add("ESTIMATE_FIELDS", simulation::ESTIMATE_FIELDS.to_vec())?;
    m.add("STATE_FIELDS", simulation::STATE_FIELDS.to_vec())?;
    m.add(
        "FOREST_FIRE_TOML",
        supertwist_sim::scenario::FOREST_FIRE_TOML,
    )?;
    m.add_class::<convert::PyScenario>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<campaign::PyCampaign>()?;
    m.add_function(wrap_pyfunction!(convert::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(convert::scenario_from_resolved, m)?)?;
    m.add_function(wrap_pyfunction!(flight::run, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::merge, m)?)?;
    m.add_function(wrap_pyfunction!(campaign::campaign_from_texts, m)?)?;
    Ok(())
}
