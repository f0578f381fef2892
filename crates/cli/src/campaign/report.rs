//! The campaign's `report.html`: one self-contained page (inline CSS and SVG, no script) with
//! the campaign's facts, the success rate and status counts, the percentiles of every metric,
//! the worst runs with the command that replays each, the figures, and the scenario as run.

use super::figures::CampaignFigure;
use crate::report::esc;
use serde_json::Value;
use std::fmt::Write;
use supertwist_sim::campaign::PERCENTILES;

/// What the page is made from.
#[derive(Clone, Copy, Debug)]
pub struct CampaignReportInput<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// `campaign.json`.
    pub summary: &'a Value,
    /// The figures' SVG texts.
    pub figures: &'a [(CampaignFigure, String)],
    /// The scenario as run (TOML).
    pub scenario_toml: &'a str,
    /// Wall-clock facts (not in `campaign.json`, which is deterministic): e.g. "1000 runs in
    /// 9.1 s on 2 threads". Empty for a merge.
    pub timing: &'a str,
}

const CSS: &str = "
body { font-family: 'DejaVu Sans', system-ui, sans-serif; margin: 2rem auto; max-width: 1240px;
       padding: 0 1rem; color: #222; line-height: 1.4; }
h1 { font-size: 1.6rem; } h2 { font-size: 1.25rem; border-bottom: 1px solid #ddd; margin-top: 2rem; }
table { border-collapse: collapse; margin: .4rem 0 1rem; font-size: .9rem; }
th, td { border: 1px solid #ddd; padding: .2rem .5rem; text-align: left; vertical-align: top; }
th { background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.ok { background: #d9f2dc; } .bad { background: #f8d7d7; }
figure { margin: 1rem 0 2rem; } figure svg { width: 100%; height: auto; border: 1px solid #eee; }
code, pre { background: #f7f7f7; } pre { padding: .8rem; overflow-x: auto; font-size: .8rem; }
";

fn num(v: &Value) -> String {
    if let Some(i) = v.as_u64() {
        return i.to_string();
    }
    match v.as_f64() {
        Some(x) if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
        None => match v {
            Value::Null => "—".into(),
            other => esc(&other.to_string()),
        },
    }
}

fn stats_table(h: &mut String, title: &str, map: Option<&Value>, describe: bool) {
    let Some(map) = map.and_then(Value::as_object) else {
        return;
    };
    if map.is_empty() {
        return;
    }
    let _ = write!(
        h,
        "<h2>{}</h2>\n<table>\n<tr><th>name</th><th>n</th><th>mean</th>",
        esc(title)
    );
    for p in PERCENTILES {
        let _ = write!(h, "<th>p{p}</th>");
    }
    if describe {
        h.push_str("<th>meaning</th>");
    }
    h.push_str("</tr>\n");
    for (name, s) in map {
        let _ = write!(
            h,
            "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td class=\"num\">{}</td>",
            esc(name),
            num(&s["n"]),
            num(&s["mean"])
        );
        for p in PERCENTILES {
            let _ = write!(h, "<td class=\"num\">{}</td>", num(&s[format!("p{p}")]));
        }
        if describe {
            let d = s["description"].as_str().unwrap_or("");
            let _ = write!(h, "<td>{}</td>", esc(d));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
}

/// Renders the page.
pub fn render(input: &CampaignReportInput) -> String {
    let s = input.summary;
    let c = &s["campaign"];
    let mut h =
        String::with_capacity(32 * 1024 + input.figures.iter().map(|f| f.1.len()).sum::<usize>());
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>supertwist campaign — {name}</title>\n<style>{CSS}</style>\n</head>\n<body>\n\
         <h1>supertwist campaign — {name}</h1>\n",
        name = esc(input.scenario)
    );
    let rate = s["success_rate"].as_f64().unwrap_or(0.0);
    let _ = writeln!(
        h,
        "<p>Success rate <b>{:.1} %</b> ({} of {} runs; success = {}).</p>",
        100.0 * rate,
        s["successes"],
        s["runs_in_results"],
        esc(c["success_criterion"].as_str().unwrap_or(""))
    );
    h.push_str("<table>\n");
    for (label, v) in [
        (
            "scenario file",
            c["origin"].as_str().unwrap_or("(built in)").to_string(),
        ),
        ("campaign seed S", c["seed"].to_string()),
        ("runs of the campaign", c["runs"].to_string()),
        ("shard", c["shard"].as_str().unwrap_or("").to_string()),
        ("run indices", c["range"].to_string()),
        (
            "seeds",
            c["seed_derivation"].as_str().unwrap_or("").to_string(),
        ),
    ] {
        let _ = writeln!(h, "<tr><th>{label}</th><td>{}</td></tr>", esc(&v));
    }
    if !input.timing.is_empty() {
        let _ = writeln!(h, "<tr><th>timing</th><td>{}</td></tr>", esc(input.timing));
    }
    h.push_str("</table>\n<h2>Status</h2>\n<table>\n");
    if let Some(counts) = s["status_counts"].as_object() {
        for (k, v) in counts {
            let cls = if k == "completed" {
                "ok"
            } else if v.as_u64().unwrap_or(0) > 0 {
                "bad"
            } else {
                ""
            };
            let _ = writeln!(
                h,
                "<tr class=\"{cls}\"><th>{}</th><td class=\"num\">{v}</td></tr>",
                esc(k)
            );
        }
    }
    h.push_str("</table>\n<h2>Outcome</h2>\n<table>\n");
    if let Some(counts) = s["outcome_counts"].as_object() {
        for (k, v) in counts {
            let cls = if k == "mission_complete_landed" {
                "ok"
            } else if v.as_u64().unwrap_or(0) > 0 {
                "bad"
            } else {
                ""
            };
            let label = match k.as_str() {
                "mission_complete_landed" => "completed, mission complete, landed (success)",
                "mission_complete_not_landed" => "completed, mission complete, not landed",
                "mission_incomplete" => "completed, mission not complete",
                "run_failed" => "run did not complete (see Status)",
                other => other,
            };
            let _ = writeln!(
                h,
                "<tr class=\"{cls}\"><th>{}</th><td class=\"num\">{v}</td></tr>",
                esc(label)
            );
        }
    }
    h.push_str("</table>\n");
    stats_table(&mut h, "Metrics over the runs", s.get("metrics"), true);
    h.push_str("<h2>Worst runs</h2>\n");
    match s["worst_runs"].as_array() {
        Some(w) if !w.is_empty() => {
            h.push_str(
                "<table>\n<tr><th>run</th><th>status</th><th>outcome</th><th>at [s]</th><th>cause</th>\
                 <th>max error [m]</th><th>replay</th></tr>\n",
            );
            for r in w {
                let cls = if r["success"].as_bool() == Some(true) {
                    ""
                } else {
                    "bad"
                };
                let _ = writeln!(
                    h,
                    "<tr class=\"{cls}\"><td class=\"num\">{}</td><td>{}</td><td>{}</td>\
                     <td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td><td><code>{}</code></td></tr>",
                    r["index"],
                    esc(r["status"].as_str().unwrap_or("")),
                    esc(r["outcome"].as_str().unwrap_or("")),
                    num(&r["fail_t_s"]),
                    esc(r["cause"].as_str().unwrap_or("")),
                    num(&r["max_error_m"]),
                    esc(r["command"].as_str().unwrap_or(""))
                );
            }
            h.push_str("</table>\n");
        }
        _ => h.push_str("<p>No run listed.</p>\n"),
    }
    h.push_str("<h2>Figures</h2>\n");
    for (which, svg) in input.figures {
        let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        let _ = writeln!(
            h,
            "<figure id=\"{stem}\">{body}<figcaption>{title} (<a href=\"{stem}.svg\">SVG</a>, \
             <a href=\"{stem}.png\">PNG</a>)</figcaption></figure>",
            stem = which.stem(),
            title = esc(which.title())
        );
    }
    stats_table(&mut h, "Sampled values", s.get("sampled"), false);
    let _ = write!(
        h,
        "<h2>Scenario as run</h2>\n<p>Files: <a href=\"campaign.csv\">campaign.csv</a>, \
         <a href=\"campaign.json\">campaign.json</a>, <a href=\"envelope.csv\">envelope.csv</a>, \
         <a href=\"scenario.toml\">scenario.toml</a>.</p>\n<pre>{}</pre>\n</body>\n</html>\n",
        esc(input.scenario_toml)
    );
    h
}
