//! A campaign's result files as texts: `campaign.csv`, `campaign.json` and `envelope.csv` of a
//! result ([`output_texts`]), and a shard's output directory read back ([`read_part`],
//! [`merge_dirs`]). The `supertwist campaign` command and the Python package write and read
//! the same bytes through these.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::aggregate::{merge, records_from_csv, records_to_csv, summary, CampaignInfo, Part};
use super::envelope::Envelope;
use super::exec::{grid_of, Shard};
use crate::scenario::schema::Scenario;

/// The result files of a campaign (or a shard of one), as written.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputTexts {
    /// `campaign.csv`.
    pub csv: String,
    /// `campaign.json` (pretty-printed, with a final newline).
    pub json: String,
    /// `envelope.csv`.
    pub envelope: String,
}

/// The result files of `part`, and `campaign.json` as a value.
pub fn output_texts(part: &Part) -> (OutputTexts, Value) {
    let summary = summary(&part.info, &part.columns, &part.records);
    // A `Value` always serialises.
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    let texts = OutputTexts {
        csv: records_to_csv(&part.columns, &part.records),
        json: format!("{json}\n"),
        envelope: part.envelope.to_csv(),
    };
    (texts, summary)
}

/// A shard read back from the texts of its files: `scenario.toml` (its origin in errors is
/// `dir/scenario.toml`), `campaign.json`, `campaign.csv`, `envelope.csv`; `dir` names the files
/// in errors. Gives the part and the scenario.
pub fn part_from_texts(
    dir: &Path,
    scenario_toml: &str,
    campaign_json: &str,
    campaign_csv: &str,
    envelope_csv: &str,
) -> Result<(Part, Scenario), String> {
    let origin = dir.join("scenario.toml").display().to_string();
    let scenario = Scenario::from_toml_str(scenario_toml, &origin).map_err(|e| e.to_string())?;
    let json_path = dir.join("campaign.json");
    let json: Value = serde_json::from_str(campaign_json)
        .map_err(|e| format!("{}: not JSON: {e}", json_path.display()))?;
    let c = &json["campaign"];
    let field = |k: &str| -> Result<&Value, String> {
        c.get(k)
            .ok_or_else(|| format!("{}: campaign.{k} is missing", json_path.display()))
    };
    let shard = Shard::parse(field("shard")?.as_str().unwrap_or(""))
        .map_err(|e| format!("{}: {e}", json_path.display()))?;
    let info = CampaignInfo {
        scenario: field("scenario")?.as_str().unwrap_or("").to_string(),
        origin: field("origin")?.as_str().map(str::to_string),
        seed: field("seed")?
            .as_u64()
            .ok_or("campaign.seed is not an integer")?,
        runs: field("runs")?
            .as_u64()
            .ok_or("campaign.runs is not an integer")?,
        shard,
        success_max_error_m: scenario.campaign.success_max_error_m,
        worst_runs: scenario.campaign.worst_runs,
    };
    let csv_path = dir.join("campaign.csv");
    let (columns, records) =
        records_from_csv(campaign_csv).map_err(|e| format!("{}:{e}", csv_path.display()))?;
    let env_path = dir.join("envelope.csv");
    let envelope = Envelope::from_csv(envelope_csv, grid_of(&scenario))
        .map_err(|e| format!("{}: {e}", env_path.display()))?;
    Ok((
        Part {
            info,
            columns,
            records,
            envelope,
        },
        scenario,
    ))
}

/// One shard's output directory (written by `supertwist campaign`), read back: the part, the
/// text of its `scenario.toml` and the scenario.
pub fn read_part(dir: &Path) -> Result<(Part, String, Scenario), String> {
    let read = |name: &str| -> Result<String, String> {
        let p = dir.join(name);
        std::fs::read_to_string(&p).map_err(|e| {
            format!(
                "cannot read {} (is {} the output of `supertwist campaign`?): {e}",
                p.display(),
                dir.display()
            )
        })
    };
    let toml = read("scenario.toml")?;
    let json = read("campaign.json")?;
    let csv = read("campaign.csv")?;
    let envelope = read("envelope.csv")?;
    let (part, scenario) = part_from_texts(dir, &toml, &json, &csv, &envelope)?;
    Ok((part, toml, scenario))
}

/// The shards in `dirs` read back and merged ([`merge`]): the whole campaign's part, the text
/// of the shards' common `scenario.toml` and the scenario. The shards must have run the same
/// scenario (identical `scenario.toml`).
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<(Part, String, Scenario), String> {
    if dirs.is_empty() {
        return Err("nothing to merge: give the output directories of the shards".into());
    }
    let mut parts = Vec::new();
    let mut first: Option<(String, Scenario)> = None;
    for d in dirs {
        let (part, toml, scenario) = read_part(d)?;
        match &first {
            None => first = Some((toml, scenario)),
            Some((t, _)) if *t != toml => {
                return Err(format!(
                    "{} and {} ran different scenarios (their scenario.toml differ)",
                    dirs[0].display(),
                    d.display()
                ))
            }
            Some(_) => {}
        }
        parts.push(part);
    }
    let Some((toml, scenario)) = first else {
        return Err("nothing to merge".into());
    };
    let names: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    let whole = merge(parts, &names)?;
    Ok((whole, toml, scenario))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::{run_campaign, Quiet};

    #[test]
    fn a_part_read_back_from_its_texts_is_the_part() {
        let mut s = Scenario::forest_fire();
        s.sim.duration_s = 1.0;
        s.campaign.plant.mass = Some(crate::campaign::Dist::Uniform([-0.1, 0.1]));
        let r = run_campaign(&s, 3, 0..4, 1, &Quiet).unwrap();
        let part = Part {
            info: CampaignInfo {
                scenario: s.name.clone(),
                origin: Some("a b.toml".into()),
                seed: 3,
                runs: 4,
                shard: Shard::WHOLE,
                success_max_error_m: None,
                worst_runs: s.campaign.worst_runs,
            },
            columns: r.columns,
            records: r.records,
            envelope: r.envelope,
        };
        let (texts, summary) = output_texts(&part);
        assert_eq!(summary["runs_in_results"], 4);
        let toml = s.to_toml_string();
        let (back, scenario) = part_from_texts(
            Path::new("d"),
            &toml,
            &texts.json,
            &texts.csv,
            &texts.envelope,
        )
        .unwrap();
        assert_eq!(back, part);
        assert_eq!(scenario, s);
        assert_eq!(output_texts(&back).0, texts);
        let err =
            part_from_texts(Path::new("d"), &toml, "{}", &texts.csv, &texts.envelope).unwrap_err();
        assert_eq!(err, "d/campaign.json: campaign.shard is missing");
    }
}
