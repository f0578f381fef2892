//! Aggregation: `campaign.csv` (write and read back), `campaign.json` (success rate,
//! percentiles, worst runs with their replay commands) and the merge of shards.
//!
//! Everything here is a function of the records alone, and numbers are written in Rust's
//! shortest round-trip form (`{:?}`), so a `campaign.csv` read back gives the same records bit
//! for bit: merging shards' files gives byte-identical outputs to an unsharded campaign.

use serde_json::{json, Map, Value};

use super::envelope::Envelope;
use super::exec::{RunRecord, Shard, METRICS, N_METRICS, OUTCOME_CLASSES};

/// Percentiles reported for each metric and sampled value (linear interpolation between the
/// closest ranks of the sorted finite values, NumPy's default; p0 is the minimum, p100 the
/// maximum).
pub const PERCENTILES: [u32; 7] = [0, 5, 25, 50, 75, 95, 100];

/// The statuses a run can end with, in the order `status_counts` lists them.
pub const STATUSES: [&str; 6] = [
    "completed",
    "crashed",
    "diverged",
    "flyaway",
    "io_error",
    "invalid",
];

/// How run seeds derive from the campaign seed, as written into `campaign.json`.
pub const SEED_DERIVATION: &str = "seed of run i = first u64 of ChaCha8Rng::seed_from_u64(S) on stream i (rand_chacha); the run's sampling categories use streams 101-105 and its sensors streams 1-4 of ChaCha8Rng::seed_from_u64(seed of run i)";

/// What identifies a campaign and the slice of it a result holds.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignInfo {
    /// The scenario's name.
    pub scenario: String,
    /// The scenario file as given on the command line (`None`: the built-in default).
    pub origin: Option<String>,
    /// Campaign seed S.
    pub seed: u64,
    /// Runs of the whole campaign.
    pub runs: u64,
    /// The slice these results hold.
    pub shard: Shard,
    /// Success threshold on `max_error_m`, m (`[campaign] success_max_error_m`).
    pub success_max_error_m: Option<f64>,
    /// Number of worst runs listed.
    pub worst_runs: usize,
}

fn num(x: f64) -> String {
    format!("{x:?}")
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// The header of `campaign.csv`: `index,seed,status,fail_t_s,cause`, the sampled columns, the
/// metrics of [`METRICS`].
pub fn csv_header(columns: &[String]) -> Vec<String> {
    let mut h: Vec<String> = ["index", "seed", "status", "fail_t_s", "cause"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(columns.iter().cloned());
    h.extend(METRICS.iter().map(|(n, _)| n.to_string()));
    h
}

/// `campaign.csv`: one row per record, in the order given (sorted by index in a result).
pub fn records_to_csv(columns: &[String], records: &[RunRecord]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::with_capacity(256 * (records.len() + 1)));
    // Writing to memory cannot fail.
    let _ = w.write_record(csv_header(columns));
    for r in records {
        let mut row: Vec<String> = vec![
            r.index.to_string(),
            r.seed.to_string(),
            r.status.clone(),
            opt(r.fail_t_s),
            r.cause.clone(),
        ];
        row.extend(r.sampled.iter().map(|&x| num(x)));
        row.extend(r.metrics.iter().map(|&m| opt(m)));
        let _ = w.write_record(&row);
    }
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// Reads `campaign.csv` back: the sampled column names and the records. Errors name the line.
pub fn records_from_csv(text: &str) -> Result<(Vec<String>, Vec<RunRecord>), String> {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| format!("line 1: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    let fixed = ["index", "seed", "status", "fail_t_s", "cause"];
    let metric_names: Vec<&str> = METRICS.iter().map(|(n, _)| *n).collect();
    if header.len() < fixed.len() + N_METRICS
        || header[..fixed.len()] != fixed
        || header[header.len() - N_METRICS..] != metric_names[..]
    {
        return Err("line 1: not a campaign.csv header of this supertwist version".into());
    }
    let columns: Vec<String> = header[fixed.len()..header.len() - N_METRICS].to_vec();
    let mut records = Vec::new();
    for (i, row) in rd.records().enumerate() {
        let line = i + 2;
        let row = row.map_err(|e| format!("line {line}: {e}"))?;
        if row.len() != header.len() {
            return Err(format!(
                "line {line}: {} cells, expected {}",
                row.len(),
                header.len()
            ));
        }
        let f = |c: &str| -> Result<Option<f64>, String> {
            if c.is_empty() {
                Ok(None)
            } else {
                c.parse::<f64>()
                    .map(Some)
                    .map_err(|_| format!("line {line}: `{c}` is not a number"))
            }
        };
        let int = |c: &str, what: &str| -> Result<u64, String> {
            c.parse::<u64>()
                .map_err(|_| format!("line {line}: {what} `{c}` is not an integer"))
        };
        let mut sampled = Vec::with_capacity(columns.len());
        for k in 0..columns.len() {
            sampled.push(
                f(&row[fixed.len() + k])?
                    .ok_or_else(|| format!("line {line}: empty sampled value {}", columns[k]))?,
            );
        }
        let mut metrics = [None; N_METRICS];
        for (k, m) in metrics.iter_mut().enumerate() {
            *m = f(&row[fixed.len() + columns.len() + k])?;
        }
        let status = row[2].to_string();
        if !STATUSES.contains(&status.as_str()) {
            return Err(format!("line {line}: unknown status `{status}`"));
        }
        records.push(RunRecord {
            index: int(&row[0], "index")?,
            seed: int(&row[1], "seed")?,
            status,
            fail_t_s: f(&row[3])?,
            cause: row[4].to_string(),
            sampled,
            metrics,
        });
    }
    Ok((columns, records))
}

/// Percentiles of `values` (finite ones), with n, the mean and the count of non-finite values.
fn stats(values: impl Iterator<Item = f64>) -> Value {
    let mut v: Vec<f64> = Vec::new();
    let mut non_finite = 0u64;
    for x in values {
        if x.is_finite() {
            v.push(x);
        } else {
            non_finite += 1;
        }
    }
    v.sort_by(f64::total_cmp);
    let mut m = Map::new();
    m.insert("n".into(), json!(v.len()));
    if non_finite > 0 {
        m.insert("non_finite".into(), json!(non_finite));
    }
    if !v.is_empty() {
        // Summed in sorted order: the same whatever order the runs came in.
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        m.insert("mean".into(), json!(mean));
        for p in PERCENTILES {
            m.insert(format!("p{p}"), json!(percentile(&v, p as f64)));
        }
    }
    Value::Object(m)
}

/// Percentile `p` (0..100) of sorted, non-empty `v`, linear between closest ranks.
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// The shell-quoted form of `s` (single quotes when it holds anything but `[A-Za-z0-9_./:=-]`).
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./:=-".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The command that replays run `index` as a full `supertwist run`.
pub fn replay_command(info: &CampaignInfo, index: u64) -> String {
    match &info.origin {
        Some(path) => format!(
            "supertwist run {} --variant {}:{index}",
            shell_quote(path),
            info.seed
        ),
        None => format!("supertwist run --variant {}:{index}", info.seed),
    }
}

/// The records ordered worst first: unsuccessful (a failed run or a failed mission) before
/// successful, then by largest position
/// error (undefined or NaN counts as the largest), then by index.
pub fn worst_first<'a>(records: &'a [RunRecord], info: &CampaignInfo) -> Vec<&'a RunRecord> {
    let mut v: Vec<&RunRecord> = records.iter().collect();
    let key = |r: &RunRecord| {
        let e = r
            .metric("max_error_m")
            .filter(|e| !e.is_nan())
            .unwrap_or(f64::INFINITY);
        (r.success(info.success_max_error_m), e)
    };
    v.sort_by(|a, b| {
        let (sa, ea) = key(a);
        let (sb, eb) = key(b);
        sa.cmp(&sb)
            .then(eb.total_cmp(&ea))
            .then(a.index.cmp(&b.index))
    });
    v
}

/// `campaign.json`.
pub fn summary(info: &CampaignInfo, columns: &[String], records: &[RunRecord]) -> Value {
    let range = info.shard.range(info.runs);
    let successes = records
        .iter()
        .filter(|r| r.success(info.success_max_error_m))
        .count();
    let n = records.len();
    let mut counts = Map::new();
    for s in STATUSES {
        counts.insert(
            s.into(),
            json!(records.iter().filter(|r| r.status == s).count()),
        );
    }
    let mut outcomes = Map::new();
    for c in OUTCOME_CLASSES {
        outcomes.insert(
            c.into(),
            json!(records.iter().filter(|r| r.outcome_class() == c).count()),
        );
    }
    let mut metrics = Map::new();
    for (k, (name, doc)) in METRICS.iter().enumerate() {
        let mut s = stats(records.iter().filter_map(|r| r.metrics[k]));
        s["description"] = json!(doc);
        metrics.insert(name.to_string(), s);
    }
    let mut sampled = Map::new();
    for (k, name) in columns.iter().enumerate() {
        sampled.insert(name.clone(), stats(records.iter().map(|r| r.sampled[k])));
    }
    let worst: Vec<Value> = worst_first(records, info)
        .into_iter()
        .take(info.worst_runs)
        .map(|r| {
            json!({
                "index": r.index,
                "seed": r.seed,
                "status": r.status,
                "success": r.success(info.success_max_error_m),
                "outcome": r.outcome_class(),
                "items_reached": r.metric("items_reached"),
                "landed": r.metric("landed"),
                "fail_t_s": r.fail_t_s,
                "cause": r.cause,
                "max_error_m": r.metric("max_error_m"),
                "command": replay_command(info, r.index),
            })
        })
        .collect();
    let criterion = match info.success_max_error_m {
        None => "status completed, mission complete and landed".to_string(),
        Some(m) => {
            format!("status completed, mission complete and landed, and max_error_m <= {m} m")
        }
    };
    json!({
        "supertwist_version": env!("CARGO_PKG_VERSION"),
        "campaign": {
            "scenario": info.scenario,
            "origin": info.origin,
            "seed": info.seed,
            "runs": info.runs,
            "shard": info.shard.to_string(),
            "range": [range.start, range.end],
            "seed_derivation": SEED_DERIVATION,
            "success_criterion": criterion,
            "replay": "supertwist run SCENARIO --variant S:INDEX reruns one run with every output",
        },
        "runs_in_results": n,
        "successes": successes,
        "success_rate": if n > 0 { successes as f64 / n as f64 } else { 0.0 },
        "status_counts": counts,
        "outcome_counts": outcomes,
        "metrics": metrics,
        "sampled": sampled,
        "worst_runs": worst,
    })
}

/// The parts of a campaign's results that merge.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Identity and slice.
    pub info: CampaignInfo,
    /// Sampled column names.
    pub columns: Vec<String>,
    /// Records, sorted by index.
    pub records: Vec<RunRecord>,
    /// The envelope.
    pub envelope: Envelope,
}

/// Combines shards of one campaign into the whole: the same records, envelope and so outputs
/// as one unsharded campaign. The parts must agree on scenario, seed, runs, columns and grid, and
/// together hold every run exactly once. `names` label the parts in errors (their directories).
pub fn merge(parts: Vec<Part>, names: &[String]) -> Result<Part, String> {
    let label = |i: usize| names.get(i).cloned().unwrap_or_else(|| format!("part {i}"));
    let mut it = parts.into_iter().enumerate();
    let Some((_, first)) = it.next() else {
        return Err("nothing to merge".into());
    };
    let mut out = Part {
        info: CampaignInfo {
            shard: Shard::WHOLE,
            ..first.info.clone()
        },
        columns: first.columns.clone(),
        records: first.records,
        envelope: first.envelope,
    };
    for (i, p) in it {
        let a = &out.info;
        let b = &p.info;
        let what = if a.scenario != b.scenario {
            Some(format!("scenario `{}` vs `{}`", a.scenario, b.scenario))
        } else if a.seed != b.seed {
            Some(format!("seed {} vs {}", a.seed, b.seed))
        } else if a.runs != b.runs {
            Some(format!("{} runs vs {}", a.runs, b.runs))
        } else if out.columns != p.columns {
            Some("different sampled columns".to_string())
        } else if out.envelope.grid != p.envelope.grid {
            Some("different envelope grids".to_string())
        } else {
            None
        };
        if let Some(w) = what {
            return Err(format!(
                "{} and {} are not slices of one campaign: {w}",
                label(0),
                label(i)
            ));
        }
        let same_nominal = out
            .envelope
            .nominal
            .iter()
            .zip(&p.envelope.nominal)
            .all(|(x, y)| (0..3).all(|k| x[k].to_bits() == y[k].to_bits()));
        if !same_nominal {
            return Err(format!(
                "{} and {} are not slices of one campaign: different nominal runs (another \
                 scenario or supertwist version?)",
                label(0),
                label(i)
            ));
        }
        out.records.extend(p.records);
        out.envelope.merge(&p.envelope);
    }
    out.records.sort_by_key(|r| r.index);
    for w in out.records.windows(2) {
        if w[0].index == w[1].index {
            return Err(format!(
                "run {} appears in more than one slice (overlapping shards)",
                w[0].index
            ));
        }
    }
    let runs = out.info.runs;
    if out.records.len() as u64 != runs || out.records.last().is_some_and(|r| r.index >= runs) {
        // Name the first missing index.
        let missing = (0..runs)
            .find(|&i| out.records.binary_search_by_key(&i, |r| r.index).is_err())
            .map_or(String::new(), |i| format!(" (run {i} is missing)"));
        return Err(format!(
            "the slices hold {} runs of a campaign of {runs}{missing}: merge every shard 1/N..N/N",
            out.records.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(index: u64, status: &str, err: Option<f64>) -> RunRecord {
        let mut metrics = [None; N_METRICS];
        metrics[0] = err;
        metrics[1] = Some(0.1 * index as f64);
        let at = |name: &str| METRICS.iter().position(|(n, _)| *n == name).unwrap();
        metrics[at("landed")] = Some(1.0);
        metrics[at("mission_complete")] = Some(1.0);
        RunRecord {
            index,
            seed: index * 7,
            status: status.into(),
            fail_t_s: (status != "completed").then_some(1.5),
            cause: if status == "completed" {
                String::new()
            } else {
                "touchdown at 3.0 m/s, \"hard\"".into()
            },
            sampled: vec![1.0 / (index as f64 + 3.0)],
            metrics,
        }
    }

    fn info() -> CampaignInfo {
        CampaignInfo {
            scenario: "s".into(),
            origin: Some("my dir/s.toml".into()),
            seed: 4,
            runs: 4,
            shard: Shard::WHOLE,
            success_max_error_m: None,
            worst_runs: 3,
        }
    }

    #[test]
    fn the_csv_reads_back_exactly() {
        let cols = vec!["vehicle.mass".to_string()];
        let recs = vec![
            rec(0, "completed", Some(0.123456789012345)),
            rec(1, "crashed", None),
            rec(2, "completed", Some(f64::NAN)),
        ];
        let text = records_to_csv(&cols, &recs);
        let (c, r) = records_from_csv(&text).unwrap();
        assert_eq!(c, cols);
        assert_eq!(records_to_csv(&c, &r), text);
        assert_eq!(r[0], recs[0]);
        assert_eq!(r[1].cause, recs[1].cause);
        assert!(records_from_csv("a,b\n1,2\n").is_err());
    }

    #[test]
    fn percentiles_interpolate_between_ranks() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&v, 100.0), 5.0);
        assert!((percentile(&v, 5.0) - 1.2).abs() < 1e-12);
    }

    #[test]
    fn a_completed_run_that_did_not_finish_its_mission_is_no_success_and_ranks_worst() {
        let at = |name: &str| METRICS.iter().position(|(n, _)| *n == name).unwrap();
        let mut airborne = rec(1, "completed", Some(0.1));
        airborne.metrics[at("mission_complete")] = Some(0.0);
        airborne.metrics[at("landed")] = Some(0.0);
        let mut not_landed = rec(2, "completed", Some(0.2));
        not_landed.metrics[at("landed")] = Some(0.0);
        let recs = vec![rec(0, "completed", Some(3.0)), airborne, not_landed];
        let s = summary(&info(), &["vehicle.mass".into()], &recs);
        assert_eq!(s["successes"], 1);
        assert!(s["success_rate"].as_f64().unwrap() < 1.0);
        assert_eq!(s["outcome_counts"]["mission_incomplete"], 1);
        assert_eq!(s["outcome_counts"]["mission_complete_not_landed"], 1);
        assert_eq!(s["outcome_counts"]["mission_complete_landed"], 1);
        let worst = s["worst_runs"].as_array().unwrap();
        assert_eq!(worst[0]["index"], 2);
        assert_eq!(worst[1]["index"], 1);
        assert_eq!(worst[1]["outcome"], "mission_incomplete");
    }

    #[test]
    fn failures_are_worst_and_commands_replay_them() {
        let recs = vec![
            rec(0, "completed", Some(0.5)),
            rec(1, "completed", Some(2.0)),
            rec(2, "flyaway", Some(25.0)),
            rec(3, "crashed", Some(1.0)),
        ];
        let s = summary(&info(), &["vehicle.mass".into()], &recs);
        let worst = s["worst_runs"].as_array().unwrap();
        let order: Vec<u64> = worst.iter().map(|w| w["index"].as_u64().unwrap()).collect();
        assert_eq!(order, vec![2, 3, 1]);
        assert_eq!(
            worst[0]["command"],
            "supertwist run 'my dir/s.toml' --variant 4:2"
        );
        assert_eq!(s["success_rate"], 0.5);
        assert_eq!(s["status_counts"]["crashed"], 1);
        assert_eq!(s["metrics"]["max_error_m"]["p100"], 25.0);
    }

    #[test]
    fn merge_needs_every_run_once_and_one_campaign() {
        let g = super::super::envelope::Grid::new(0.1, 0.1, 0.2);
        let part = |k: u64, recs: Vec<RunRecord>| Part {
            info: CampaignInfo {
                shard: Shard { index: k, count: 2 },
                ..info()
            },
            columns: vec!["vehicle.mass".into()],
            records: recs,
            envelope: Envelope::new(g),
        };
        let names = vec!["a".to_string(), "b".to_string()];
        let whole = merge(
            vec![
                part(
                    2,
                    vec![rec(2, "completed", None), rec(3, "completed", None)],
                ),
                part(
                    1,
                    vec![rec(0, "completed", None), rec(1, "completed", None)],
                ),
            ],
            &names,
        )
        .unwrap();
        assert_eq!(whole.info.shard, Shard::WHOLE);
        assert_eq!(
            whole.records.iter().map(|r| r.index).collect::<Vec<_>>(),
            vec![0, 1, 2, 3]
        );
        let err = merge(vec![part(1, vec![rec(0, "completed", None)])], &names).unwrap_err();
        assert!(err.contains("run 1 is missing"), "{err}");
        let err = merge(
            vec![
                part(
                    1,
                    vec![rec(0, "completed", None), rec(1, "completed", None)],
                ),
                part(
                    2,
                    vec![rec(1, "completed", None), rec(2, "completed", None)],
                ),
            ],
            &names,
        )
        .unwrap_err();
        assert!(err.contains("more than one"), "{err}");
        let mut other = part(2, vec![]);
        other.info.seed = 5;
        let err = merge(vec![part(1, vec![]), other], &names).unwrap_err();
        assert!(err.contains("seed 4 vs 5"), "{err}");
    }
}
