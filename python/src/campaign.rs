//! `supertwist.campaign` and `supertwist.merge`: the CLI's Monte-Carlo campaigns
//! (`supertwist_sim::campaign`), with the same `campaign.csv`, `campaign.json` and
//! `envelope.csv`, byte for byte.

use std::path::{Path, PathBuf};

use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use supertwist_sim::campaign as sim_campaign;
use supertwist_sim::campaign::{
    output_texts, part_from_texts, CampaignInfo, OutputTexts, Part, Quiet, Shard, MAX_RUNS, METRICS,
};

use crate::convert::load;
use crate::errors::CampaignError;
use crate::flight::write_atomic;

/// A campaign's results (or a shard's): `supertwist.Campaign`.
#[pyclass(name = "Campaign", module = "supertwist._core", frozen)]
pub struct PyCampaign {
    part: Part,
    scenario_toml: String,
    texts: OutputTexts,
    /// Wall time of the runs, s (0 for a merge or a campaign read back).
    wall_s: f64,
}

impl PyCampaign {
    fn new(part: Part, scenario_toml: String, wall_s: f64) -> Self {
        let (texts, _) = output_texts(&part);
        Self {
            part,
            scenario_toml,
            texts,
            wall_s,
        }
    }
}

#[pymethods]
impl PyCampaign {
    /// campaign.csv: one row per run (index, seed, status, fail_t_s, cause, the sampled
    /// values, the metrics), the CLI's bytes.
    #[getter]
    fn csv(&self) -> &str {
        &self.texts.csv
    }

    /// campaign.json as text, the CLI's bytes.
    #[getter]
    fn json(&self) -> &str {
        &self.texts.json
    }

    /// envelope.csv: min/max of x, y, z over the runs on the envelope grid, with the nominal
    /// run.
    #[getter]
    fn envelope_csv(&self) -> &str {
        &self.texts.envelope
    }

    /// scenario.toml: the base scenario, every field written out.
    #[getter]
    fn scenario_toml(&self) -> &str {
        &self.scenario_toml
    }

    /// The sampled columns' names, in campaign.csv's order.
    #[getter]
    fn sampled_columns(&self) -> Vec<String> {
        self.part.columns.clone()
    }

    /// Campaign seed S.
    #[getter]
    fn seed(&self) -> u64 {
        self.part.info.seed
    }

    /// Runs of the whole campaign.
    #[getter]
    fn runs(&self) -> u64 {
        self.part.info.runs
    }

    /// The slice held, (K, N).
    #[getter]
    fn shard(&self) -> (u64, u64) {
        (self.part.info.shard.index, self.part.info.shard.count)
    }

    /// Wall time of the runs, s (0 for a merge).
    #[getter]
    fn wall_s(&self) -> f64 {
        self.wall_s
    }

    /// The records as columns: a dict of lists (index, seed, status, fail_t_s, cause, each
    /// sampled column, each metric; None where undefined).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let r = &self.part.records;
        d.set_item("index", r.iter().map(|x| x.index).collect::<Vec<_>>())?;
        d.set_item("seed", r.iter().map(|x| x.seed).collect::<Vec<_>>())?;
        d.set_item(
            "status",
            r.iter().map(|x| x.status.as_str()).collect::<Vec<_>>(),
        )?;
        d.set_item("fail_t_s", r.iter().map(|x| x.fail_t_s).collect::<Vec<_>>())?;
        d.set_item(
            "cause",
            r.iter().map(|x| x.cause.as_str()).collect::<Vec<_>>(),
        )?;
        for (k, name) in self.part.columns.iter().enumerate() {
            d.set_item(name, r.iter().map(|x| x.sampled[k]).collect::<Vec<_>>())?;
        }
        for (k, (name, _)) in METRICS.iter().enumerate() {
            d.set_item(*name, r.iter().map(|x| x.metrics[k]).collect::<Vec<_>>())?;
        }
        Ok(d)
    }

    /// Writes campaign.csv, campaign.json, envelope.csv and scenario.toml into `dir` (created
    /// if missing; each file through a temporary file renamed into place): a directory that
    /// `supertwist campaign merge` accepts. The CLI also draws figures and a report.
    fn write(&self, dir: PathBuf) -> PyResult<()> {
        let err = |p: &Path, e: std::io::Error| {
            PyOSError::new_err(format!("cannot write {}: {e}", p.display()))
        };
        std::fs::create_dir_all(&dir).map_err(|e| err(&dir, e))?;
        for (name, text) in [
            ("campaign.csv", &self.texts.csv),
            ("campaign.json", &self.texts.json),
            ("envelope.csv", &self.texts.envelope),
            ("scenario.toml", &self.scenario_toml),
        ] {
            write_atomic(&dir, name, text.as_bytes()).map_err(|e| err(&dir.join(name), e))?;
        }
        Ok(())
    }

    /// Pickling (Ray, multiprocessing): rebuilt from its files' texts, exactly.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let f = py
            .import("supertwist._core")?
            .getattr("campaign_from_texts")?;
        let args = (
            self.scenario_toml.clone(),
            self.texts.json.clone(),
            self.texts.csv.clone(),
            self.texts.envelope.clone(),
        );
        PyTuple::new(py, [f, args.into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self) -> String {
        format!(
            "Campaign(scenario={:?}, seed={}, runs={}, shard={}, records={})",
            self.part.info.scenario,
            self.part.info.seed,
            self.part.info.runs,
            self.part.info.shard,
            self.part.records.len()
        )
    }
}

/// `_core.campaign_from_texts(scenario_toml, campaign_json, campaign_csv, envelope_csv)`: a
/// campaign rebuilt from the texts of its files (what `merge` reads from a directory).
#[pyfunction]
pub fn campaign_from_texts(
    scenario_toml: &str,
    campaign_json: &str,
    campaign_csv: &str,
    envelope_csv: &str,
) -> PyResult<PyCampaign> {
    let (part, _) = part_from_texts(
        Path::new("<campaign>"),
        scenario_toml,
        campaign_json,
        campaign_csv,
        envelope_csv,
    )
    .map_err(CampaignError::new_err)?;
    Ok(PyCampaign::new(part, scenario_toml.to_string(), 0.0))
}

/// `_core.campaign(scenario, runs=None, seed=None, jobs=None, shard=None)`: the campaign of
/// the scenario's [campaign] section, as `supertwist campaign` runs it, the GIL released.
#[pyfunction]
#[pyo3(signature = (scenario=None, runs=None, seed=None, jobs=None, shard=None))]
pub fn campaign(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    runs: Option<u64>,
    seed: Option<u64>,
    jobs: Option<usize>,
    shard: Option<(u64, u64)>,
) -> PyResult<PyCampaign> {
    let loaded = load(py, scenario)?;
    let s = &loaded.scenario;
    let c = &s.campaign;
    let runs = runs.unwrap_or(c.runs);
    if !(1..=MAX_RUNS).contains(&runs) {
        return Err(CampaignError::new_err(format!(
            "runs {runs}: expected 1 to {MAX_RUNS} runs"
        )));
    }
    let seed = seed.unwrap_or(c.seed);
    let jobs = match jobs {
        Some(0) => {
            return Err(CampaignError::new_err(
                "jobs 0: expected at least one thread",
            ))
        }
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let shard = match shard {
        None => Shard::WHOLE,
        Some((k, n)) => Shard::parse(&format!("{k}/{n}")).map_err(CampaignError::new_err)?,
    };
    let range = shard.range(runs);
    let start = std::time::Instant::now();
    let result = py
        .detach(|| sim_campaign::run_campaign(s, seed, range, jobs, &Quiet))
        .map_err(CampaignError::new_err)?;
    let wall_s = start.elapsed().as_secs_f64();
    let info = CampaignInfo {
        scenario: s.name.clone(),
        origin: loaded.from_file.then(|| loaded.origin.clone()),
        seed,
        runs,
        shard,
        success_max_error_m: c.success_max_error_m,
        worst_runs: c.worst_runs,
    };
    let part = Part {
        info,
        columns: result.columns,
        records: result.records,
        envelope: result.envelope,
    };
    Ok(PyCampaign::new(part, s.to_toml_string(), wall_s))
}

/// `_core.merge(parts)`: shards (Campaign objects or output directories of `supertwist
/// campaign --shard K/N` or `Campaign.write`) merged into the whole campaign, identical to
/// one unsharded run. Raises CampaignError when they are not the slices of one campaign.
#[pyfunction]
pub fn merge(py: Python<'_>, parts: Vec<Bound<'_, PyAny>>) -> PyResult<PyCampaign> {
    if parts.is_empty() {
        return Err(CampaignError::new_err(
            "nothing to merge: give the shards (Campaign objects or output directories)",
        ));
    }
    let mut read = Vec::with_capacity(parts.len());
    let mut names = Vec::with_capacity(parts.len());
    let mut first: Option<String> = None;
    for (i, p) in parts.iter().enumerate() {
        let (part, toml, name) = if let Ok(c) = p.cast::<PyCampaign>() {
            let c = c.get();
            (c.part.clone(), c.scenario_toml.clone(), format!("part {i}"))
        } else {
            let dir: PathBuf = p.extract()?;
            let (part, toml, _) = sim_campaign::read_part(&dir).map_err(CampaignError::new_err)?;
            (part, toml, dir.display().to_string())
        };
        match &first {
            None => first = Some(toml),
            Some(t) if *t != toml => {
                return Err(CampaignError::new_err(format!(
                    "{} and {name} ran different scenarios (their scenario.toml differ)",
                    names[0]
                )))
            }
            Some(_) => {}
        }
        read.push(part);
        names.push(name);
    }
    let toml = first.unwrap_or_default();
    let whole = py
        .detach(|| sim_campaign::merge(read, &names))
        .map_err(CampaignError::new_err)?;
    Ok(PyCampaign::new(whole, toml, 0.0))
}
