//! `report.html`: one self-contained page per run.
//!
//! It opens from disk with no server and needs no other file: the figures are inlined as SVG
//! (the PNG and SVG files beside it are linked for download), the CSS is inline and there is no
//! script. In order: the run's status and facts, the metrics table, the switches and events
//! tables (all from `summary.json`), every figure, and the scenario's TOML text, escaped.
//!
//! The tables are drawn generically from the summary's JSON: an object becomes a two-column
//! table (nested objects are nested tables), an array of objects becomes a table with one column
//! per key, so that fields added to the metrics later appear without changing this module.

use crate::figures::RenderedFigure;
use serde_json::Value;
use std::fmt::Write;

/// What the report is made from.
#[derive(Clone, Copy, Debug)]
pub struct ReportInput<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Where the scenario came from (file path or "built-in").
    pub origin: &'a str,
    /// The scenario's TOML text.
    pub scenario_toml: &'a str,
    /// The run's summary (the content of `summary.json`).
    pub summary: &'a Value,
    /// The figures, in order.
    pub figures: &'a [RenderedFigure],
    /// Figures beyond the paper's seven: (file stem, title, SVG text).
    pub extra_figures: &'a [(&'static str, &'static str, String)],
}

const CSS: &str = "
body { font-family: 'DejaVu Sans', system-ui, sans-serif; margin: 2rem auto; max-width: 1240px;
       padding: 0 1rem; color: #222; line-height: 1.4; }
h1 { font-size: 1.6rem; margin-bottom: .2rem; }
h2 { font-size: 1.25rem; border-bottom: 1px solid #ddd; padding-bottom: .2rem; margin-top: 2rem; }
h3 { font-size: 1.05rem; margin-bottom: .3rem; }
.status { display: inline-block; padding: .15rem .6rem; border-radius: .3rem; font-weight: bold; }
.ok { background: #d9f2dc; color: #145a1e; } .bad { background: #f8d7d7; color: #7a1010; }
table { border-collapse: collapse; margin: .4rem 0 1rem; font-size: .9rem; }
th, td { border: 1px solid #ddd; padding: .2rem .5rem; text-align: left; vertical-align: top; }
th { background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
td table { margin: 0; }
figure { margin: 1rem 0 2rem; } figure svg { width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: .9rem; color: #555; }
pre { background: #f7f7f7; padding: .8rem; overflow-x: auto; font-size: .8rem; }
nav a { margin-right: .8rem; }
";

/// Renders the page.
pub fn render(input: &ReportInput) -> String {
    let mut h =
        String::with_capacity(64 * 1024 + input.figures.iter().map(|f| f.svg.len()).sum::<usize>());
    let s = input.summary;
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>supertwist — {name}</title>\n<style>{CSS}</style>\n</head>\n<body>\n\
         <h1>supertwist — {name}</h1>\n",
        name = esc(input.scenario)
    );
    let status = s.get("status").and_then(Value::as_str).unwrap_or("unknown");
    let ok = status == "completed";
    let _ = write!(
        h,
        "<p>Scenario from {origin}. Status: <span class=\"status {cls}\">{status}</span>",
        origin = esc(input.origin),
        cls = if ok { "ok" } else { "bad" },
        status = esc(status)
    );
    if let Some(f) = s.get("failure") {
        let t = f.get("t_s").and_then(Value::as_f64);
        let cause = f.get("cause").and_then(Value::as_str).unwrap_or("");
        if let Some(t) = t {
            let _ = write!(h, " at t = {t:.3} s");
        }
        let _ = write!(h, ": {}", esc(cause));
    }
    h.push_str("</p>\n");
    if let Some(o) = s.get("outcome") {
        let flag = |k: &str| o.get(k).and_then(Value::as_bool).unwrap_or(false);
        let n = |k: &str| o.get(k).and_then(Value::as_u64).unwrap_or(0);
        let (reached, total) = (n("items_reached"), n("items_total"));
        let mission = if total == 0 {
            "no mission".to_string()
        } else if flag("mission_complete") {
            format!("mission complete ({total} of {total} items)")
        } else {
            format!("mission <b>not</b> complete ({reached} of {total} items reached)")
        };
        let landing = if flag("landed") {
            "landed and disarmed"
        } else if flag("ended_airborne") {
            "<b>still in the air</b> at the end"
        } else {
            "on the ground, no landing detected"
        };
        let good = (total == 0 || flag("mission_complete")) && !flag("ended_airborne");
        let _ = writeln!(
            h,
            "<p>Outcome: <span class=\"status {}\">{mission}; {landing}</span>.</p>",
            if good { "ok" } else { "bad" }
        );
    }
    if let Some(d) = s.get("plant_vs_nominal").and_then(Value::as_array) {
        if d.is_empty() {
            h.push_str("<p>The plant is the controller's nominal model.</p>\n");
        } else {
            h.push_str("<p>The plant differs from the controller's nominal model: ");
            let items: Vec<String> = d
                .iter()
                .filter_map(Value::as_str)
                .map(|t| esc(t).to_string())
                .collect();
            h.push_str(&items.join("; "));
            h.push_str(".</p>\n");
        }
    }
    h.push_str("<nav>");
    for (id, label) in [
        ("results", "Results"),
        ("metrics", "Tracking"),
        ("switches", "Switches"),
        ("chattering", "Chattering"),
        ("events", "Events"),
        ("figures", "Figures"),
        ("scenario", "Scenario"),
    ] {
        let _ = write!(h, "<a href=\"#{id}\">{label}</a>");
    }
    h.push_str("<a href=\"log.csv\">log.csv</a><a href=\"log.ulg\">log.ulg</a><a href=\"summary.json\">summary.json</a></nav>\n");

    // Run facts.
    h.push_str("<h2 id=\"run\">Run</h2>\n<table>\n");
    for (key, label) in [
        ("steps", "plant steps"),
        ("end_time_s", "end time [s]"),
        ("wall_s", "simulation wall time [s]"),
        ("steps_per_s", "steps per second"),
        ("log_rows", "log rows"),
        ("log_every", "log every N steps"),
        ("motor_force_limit_n", "rotor force limit b·ω_max² [N]"),
    ] {
        if let Some(v) = s.get(key) {
            let _ = writeln!(h, "<tr><th>{label}</th>{}</tr>", cell(v));
        }
    }
    h.push_str("</table>\n");

    h.push_str("<h2 id=\"results\">Results</h2>\n");
    h.push_str(&results_table(s.get("acceptance")));
    let metrics = s.get("metrics").unwrap_or(&Value::Null);
    if let Some(e) = s.get("estimate_errors") {
        h.push_str(&estimate_errors_table(e));
    }
    h.push_str("<h2 id=\"metrics\">Tracking by mode</h2>\n");
    h.push_str(&segments_table(metrics.get("segments")));
    h.push_str("<h2 id=\"switches\">Switches</h2>\n");
    h.push_str(&switches_table(s.get("switches"), metrics.get("switches")));
    h.push_str(&holds_and_wind(metrics));
    h.push_str("<h2 id=\"chattering\">Chattering</h2>\n");
    h.push_str(&chattering_table(metrics.get("chattering")));
    h.push_str("<h2 id=\"events\">Events</h2>\n");
    h.push_str(&list_or_none(s.get("events"), "No event."));
    h.push_str(
        "<details><summary>Every metric as written to summary.json</summary>\n<p>The same \
         numbers as above, with their summary.json names (SI units: m, s, N, N m, rad, Hz).</p>\n",
    );
    match s.get("metrics") {
        Some(m) => h.push_str(&table(m)),
        None => h.push_str("<p>No metrics.</p>\n"),
    }
    h.push_str("</details>\n");

    h.push_str("<h2 id=\"figures\">Figures</h2>\n");
    for f in input.figures {
        let stem = f.kind.stem();
        let _ = write!(
            h,
            "<figure id=\"{stem}\">\n<h3>{title}</h3>\n{svg}\n<figcaption>{title}. Files: \
             <a href=\"{stem}.svg\">{stem}.svg</a>, <a href=\"{stem}.png\">{stem}.png</a>.\
             </figcaption>\n</figure>\n",
            title = esc(f.kind.title()),
            svg = strip_xml_prolog(&f.svg),
        );
    }

    for (stem, title, svg) in input.extra_figures {
        let _ = write!(
            h,
            "<figure id=\"{stem}\">\n<h3>{title}</h3>\n{svg}\n<figcaption>{title}. Files: \
             <a href=\"{stem}.svg\">{stem}.svg</a>, <a href=\"{stem}.png\">{stem}.png</a>.\
             </figcaption>\n</figure>\n",
            title = esc(title),
            svg = strip_xml_prolog(svg),
        );
    }

    let _ = write!(
        h,
        "<h2 id=\"scenario\">Scenario</h2>\n<p>{origin}</p>\n<pre>{toml}</pre>\n",
        origin = esc(input.origin),
        toml = esc(input.scenario_toml)
    );
    let _ = write!(
        h,
        "<p><small>Written by supertwist {}.</small></p>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    h
}

fn num_cell(v: Option<&Value>) -> String {
    match v.and_then(Value::as_f64) {
        Some(x) => format!("<td class=\"num\">{}</td>", format_number(x)),
        None => "<td>—</td>".to_string(),
    }
}

fn text_of<'a>(v: &'a Value, key: &str) -> &'a str {
    v.get(key).and_then(Value::as_str).unwrap_or("")
}

/// The estimate's errors against the truth (`summary.json` `estimate_errors`, written when the
/// estimate can differ from the truth): RMS and largest of position, velocity and attitude.
fn estimate_errors_table(e: &Value) -> String {
    let mut h = String::from(
        "<h3>Estimate against truth</h3>\n<table>\n<tr><th>error</th><th>RMS</th><th>max</th>\
         <th>unit</th></tr>\n",
    );
    for (key, label, unit, scale) in [
        ("position_m", "position |p̂ − p|", "m", 1.0),
        ("velocity_mps", "velocity |v̂ − v|", "m/s", 1.0),
        (
            "attitude_rad",
            "attitude (rotation angle)",
            "°",
            180.0 / std::f64::consts::PI,
        ),
    ] {
        let get = |f: &str| e[key][f].as_f64().map_or(f64::NAN, |v| v * scale);
        let _ = writeln!(
            h,
            "<tr><th>{label}</th><td>{:.4}</td><td>{:.4}</td><td>{unit}</td></tr>",
            get("rms"),
            get("max")
        );
    }
    let n = e["samples"].as_u64().unwrap_or(0);
    let _ = writeln!(
        h,
        "</table>\n<p>Over the {n} rows kept for the figures (figure <a \
         href=\"#fig_estimate\">estimate against truth</a>).</p>"
    );
    h
}

/// The headline table: each acceptance quantity with its meaning, value, unit and bound.
fn results_table(acceptance: Option<&Value>) -> String {
    let Some(items) = acceptance.and_then(Value::as_array) else {
        return "<p>No acceptance quantities.</p>\n".to_string();
    };
    let mut h = String::from(
        "<table>\n<tr><th>quantity</th><th>value</th><th>unit</th><th>bound</th><th>met</th>\
         <th>meaning</th></tr>\n",
    );
    for c in items {
        let met = match c.get("met").and_then(Value::as_bool) {
            Some(true) => "<td class=\"ok\">yes</td>",
            Some(false) => "<td class=\"bad\">NO</td>",
            None => "<td>not flown</td>",
        };
        let _ = writeln!(
            h,
            "<tr><th>{}</th>{}<td>{}</td><td>{}</td>{met}<td>{}</td></tr>",
            esc(text_of(c, "quantity")),
            num_cell(c.get("value")),
            esc(text_of(c, "unit")),
            esc(text_of(c, "bound")),
            esc(text_of(c, "meaning")),
        );
    }
    h.push_str("</table>\n");
    h
}

/// What the position error measures in each mode.
fn measured_in(mode: &str) -> &'static str {
    match mode {
        "autonomous" => "3-D distance to the reference trajectory",
        "gps_fixed" => "3-D distance to the held point",
        "altitude" => "altitude error only (the horizontal reference follows the vehicle)",
        "manual" => "nothing: attitude from the sticks, no position reference",
        _ => "",
    }
}

fn segments_table(segments: Option<&Value>) -> String {
    let Some(items) = segments.and_then(Value::as_array).filter(|a| !a.is_empty()) else {
        return "<p>No mode segment.</p>\n".to_string();
    };
    let mut h = String::from(
        "<table>\n<tr><th>mode</th><th>from [s]</th><th>to [s]</th><th>RMS error [m]</th>\
         <th>max error [m]</th><th>the error measures</th></tr>\n",
    );
    for seg in items {
        let mode = text_of(seg, "mode");
        let tracked = mode != "manual";
        let _ = writeln!(
            h,
            "<tr><td>{}</td>{}{}{}{}<td>{}</td></tr>",
            esc(mode),
            num_cell(seg.get("t_start_s")),
            num_cell(seg.get("t_end_s")),
            if tracked {
                num_cell(seg.get("rmse_m"))
            } else {
                "<td>—</td>".into()
            },
            if tracked {
                num_cell(seg.get("max_error_m"))
            } else {
                "<td>—</td>".into()
            },
            measured_in(mode)
        );
    }
    h.push_str("</table>\n");
    h
}

/// The controller's switch records with the altitude change measured after each.
fn switches_table(records: Option<&Value>, measured: Option<&Value>) -> String {
    let Some(items) = records.and_then(Value::as_array).filter(|a| !a.is_empty()) else {
        return "<p>No mode switch.</p>\n".to_string();
    };
    let measured = measured.and_then(Value::as_array);
    let mut h = String::from(
        "<table>\n<tr><th>t [s]</th><th>from</th><th>to</th><th>reason</th>\
         <th>altitude change in 3 s [m]</th><th>jump U1 [N]</th><th>U2 [N m]</th>\
         <th>U3 [N m]</th><th>U4 [N m]</th></tr>\n",
    );
    for r in items {
        let t = r.get("t_s").and_then(Value::as_f64);
        let dz = measured.and_then(|m| {
            m.iter()
                .filter(|x| text_of(x, "to") == text_of(r, "to"))
                .find(|x| {
                    let tx = x.get("t_s").and_then(Value::as_f64);
                    matches!((t, tx), (Some(a), Some(b)) if (a - b).abs() < 0.0015)
                })
                .and_then(|x| x.get("altitude_deviation_m"))
        });
        let jump = r.get("u_jump").and_then(Value::as_array);
        let _ = write!(
            h,
            "<tr>{}<td>{}</td><td>{}</td><td>{}</td>{}",
            num_cell(r.get("t_s")),
            esc(text_of(r, "from")),
            esc(text_of(r, "to")),
            esc(text_of(r, "reason")),
            num_cell(dz)
        );
        for i in 0..4 {
            h.push_str(&num_cell(jump.and_then(|j| j.get(i))));
        }
        h.push_str("</tr>\n");
    }
    h.push_str(
        "</table>\n<p>Jumps: the largest step-to-step change of the commanded U_i in the 50 ms \
         from the switch; a bumpless switch shows no more than the ordinary variation.</p>\n",
    );
    h
}

fn holds_and_wind(metrics: &Value) -> String {
    let mut h = String::new();
    if let Some(holds) = metrics
        .get("gps_holds")
        .and_then(Value::as_array)
        .filter(|a| !a.is_empty())
    {
        h.push_str(
            "<h3>GPS-fixed holds</h3>\n<table>\n<tr><th>entry [s]</th><th>exit [s]</th>\
             <th>held point x, y, z [m]</th><th>largest deviation [m]</th></tr>\n",
        );
        for x in holds {
            let point = x
                .get("held_point_m")
                .and_then(Value::as_array)
                .map(|p| {
                    p.iter()
                        .filter_map(Value::as_f64)
                        .map(format_number)
                        .collect::<Vec<_>>()
                        .join(", ")
                })
                .unwrap_or_else(|| "— (shorter than 1.5 s)".into());
            let _ = writeln!(
                h,
                "<tr>{}{}<td>{point}</td>{}</tr>",
                num_cell(x.get("t_entry_s")),
                num_cell(x.get("t_exit_s")),
                num_cell(x.get("max_deviation_m"))
            );
        }
        h.push_str("</table>\n");
    }
    if let Some(wind) = metrics
        .get("wind")
        .and_then(Value::as_array)
        .filter(|a| !a.is_empty())
    {
        h.push_str(
            "<h3>Wind</h3>\n<table>\n<tr><th>from [s]</th><th>to [s]</th>\
             <th>largest deviation [m]</th><th>recovery time [s]</th></tr>\n",
        );
        for x in wind {
            let rec = match x.get("recovery_time_s").and_then(Value::as_f64) {
                Some(r) => format!("<td class=\"num\">{}</td>", format_number(r)),
                None => "<td class=\"bad\">never</td>".into(),
            };
            let _ = writeln!(
                h,
                "<tr>{}{}{}{rec}</tr>",
                num_cell(x.get("start_s")),
                num_cell(x.get("end_s")),
                num_cell(x.get("max_deviation_m"))
            );
        }
        h.push_str("</table>\n");
    }
    h
}

/// Hover and cruise chattering: the high-frequency RMS of U, rotor speeds and attitude, the
/// dominant frequency and the total variation of U2..U4.
fn chattering_table(ch: Option<&Value>) -> String {
    let rows: Vec<(&str, &Value)> = ["hover", "cruise"]
        .iter()
        .filter_map(|k| {
            ch.and_then(|c| c.get(*k))
                .filter(|v| !v.is_null())
                .map(|v| (*k, v))
        })
        .collect();
    if rows.is_empty() {
        return "<p>No hover or cruise window long enough to measure.</p>\n".to_string();
    }
    let mut h = String::from(
        "<table>\n<tr><th>window</th><th>mode</th><th>from–to [s]</th>\
         <th>dominant frequency [Hz]</th><th>U1 [N]</th><th>U2, U3, U4 [N m]</th>\
         <th>rotor speeds, largest [rad/s]</th><th>φ, θ, ψ [deg]</th>\
         <th>total variation of U2, U3, U4 [N m/s]</th></tr>\n",
    );
    let list = |v: &Value, key: &str, scale: f64, from: usize| -> String {
        v.get(key)
            .and_then(Value::as_array)
            .map(|a| {
                a.iter()
                    .skip(from)
                    .filter_map(Value::as_f64)
                    .map(|x| format_number(x * scale))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default()
    };
    for (name, w) in rows {
        let f = |k: &str| w.get(k).and_then(Value::as_f64);
        let u1 = w
            .get("u_hf_rms")
            .and_then(Value::as_array)
            .and_then(|a| a.first());
        let rotor = w
            .get("rotor_speed_hf_rms_rads")
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_f64).fold(0.0, f64::max));
        let _ = writeln!(
            h,
            "<tr><th>{name}</th><td>{}</td><td>{}–{}</td>{}{}<td>{}</td>{}<td>{}</td><td>{}</td></tr>",
            esc(text_of(w, "mode")),
            f("t_start_s").map(format_number).unwrap_or_default(),
            f("t_end_s").map(format_number).unwrap_or_default(),
            num_cell(w.get("dominant_frequency_hz")),
            num_cell(u1),
            list(w, "u_hf_rms", 1.0, 1),
            num_cell(rotor.map(Value::from).as_ref()),
            list(w, "euler_hf_rms_rad", 180.0 / std::f64::consts::PI, 0),
            list(w, "u_total_variation_per_s", 1.0, 0),
        );
    }
    h.push_str(
        "</table>\n<p>RMS of the part above about 2 Hz: the residual from a centred 0.25 s moving \
         average, over the first GPS-fixed hover and the longest autonomous cruise, from 1 s after entry.</p>\n",
    );
    h
}

fn list_or_none(v: Option<&Value>, none: &str) -> String {
    match v {
        Some(Value::Array(a)) if !a.is_empty() => table(&Value::Array(a.clone())),
        _ => format!("<p>{}</p>\n", esc(none)),
    }
}

/// An HTML table for a JSON value (see the module documentation).
fn table(v: &Value) -> String {
    let mut h = String::new();
    match v {
        Value::Object(map) => {
            h.push_str("<table>\n");
            for (k, v) in map {
                let _ = writeln!(h, "<tr><th>{}</th>{}</tr>", esc(k), cell(v));
            }
            h.push_str("</table>\n");
        }
        Value::Array(items) if items.iter().all(Value::is_object) && !items.is_empty() => {
            let mut keys: Vec<&str> = Vec::new();
            for item in items {
                if let Value::Object(m) = item {
                    for k in m.keys() {
                        if !keys.contains(&k.as_str()) {
                            keys.push(k);
                        }
                    }
                }
            }
            h.push_str("<table>\n<tr>");
            for k in &keys {
                let _ = write!(h, "<th>{}</th>", esc(k));
            }
            h.push_str("</tr>\n");
            for item in items {
                h.push_str("<tr>");
                for k in &keys {
                    match item.get(*k) {
                        Some(v) => h.push_str(&cell(v)),
                        None => h.push_str("<td></td>"),
                    }
                }
                h.push_str("</tr>\n");
            }
            h.push_str("</table>\n");
        }
        other => h.push_str(&format!("<p>{}</p>\n", scalar(other))),
    }
    h
}

fn cell(v: &Value) -> String {
    match v {
        Value::Object(_) => format!("<td>{}</td>", table(v)),
        Value::Array(a) if a.iter().any(|x| x.is_object() || x.is_array()) => {
            format!("<td>{}</td>", table(v))
        }
        Value::Number(_) => format!("<td class=\"num\">{}</td>", scalar(v)),
        _ => format!("<td>{}</td>", scalar(v)),
    }
}

fn scalar(v: &Value) -> String {
    match v {
        Value::Null => "—".to_string(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => format_number(x),
            _ => n.to_string(),
        },
        Value::String(s) => esc(s),
        Value::Array(a) => a.iter().map(scalar).collect::<Vec<_>>().join(", "),
        Value::Object(_) => table(v),
    }
}

/// Four significant digits, plain or scientific as fits.
fn format_number(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

fn strip_xml_prolog(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

/// Escapes text for HTML element content and attribute values.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::{render_svg, FigureInput, FigureKind};
    use serde_json::json;

    fn figures() -> Vec<RenderedFigure> {
        let rows = crate::figures::tests::synthetic_rows(400, 20.0);
        let input = FigureInput {
            scenario: "synthetic",
            rows: &rows,
            switches: &[8.0],
            wind_intervals: &[(12.0, 14.0)],
            force_limit_n: 7.29,
        };
        FigureKind::ALL
            .iter()
            .map(|&kind| RenderedFigure {
                kind,
                svg: render_svg(kind, &input).unwrap(),
            })
            .collect()
    }

    fn summary() -> Value {
        json!({
            "status": "crashed",
            "failure": {"t_s": 12.5, "cause": "z < 0 at 3 m/s"},
            "steps": 12500,
            "wall_s": 0.1,
            "motor_force_limit_n": 7.29,
            "metrics": {
                "rmse_m": [{"mode": "autonomous", "rmse_m": 0.031}],
                "sat_fraction": 0.0,
                "segments": [{"mode": "altitude", "t_start_s": 0.0, "t_end_s": 8.0, "rmse_m": 0.001, "max_error_m": 0.002}],
            },
            "acceptance": [
                {"quantity": "tracking RMSE (autonomous)", "meaning": "m", "unit": "m", "value": 0.12, "bound": "≤ 0.1", "met": false},
                {"quantity": "deviation in the wind", "meaning": "w", "unit": "m", "value": null, "bound": "≤ 0.5", "met": null},
            ],
            "switches": [{"t_s": 8.0, "from": "autonomous", "to": "gps_fixed", "u_jump": [0.1, 0.0, 0.0, 0.0]}],
            "events": [{"t_s": 1.0, "text": "waypoint <1> reached"}],
        })
    }

    #[test]
    fn the_page_inlines_every_figure_and_links_its_files() {
        let figs = figures();
        let s = summary();
        let page = render(&ReportInput {
            scenario: "synthetic",
            origin: "test.toml",
            scenario_toml: "[sim]\nduration_s = 20.0\n",
            summary: &s,
            figures: &figs,
            extra_figures: &[],
        });
        assert!(page.starts_with("<!DOCTYPE html>"));
        assert_eq!(page.matches("<svg").count(), 7);
        for kind in FigureKind::ALL {
            assert!(page.contains(&format!("href=\"{}.png\"", kind.stem())));
            assert!(page.contains(&format!("href=\"{}.svg\"", kind.stem())));
        }
        // No external resources: no script, stylesheet link or remote URL.
        assert!(!page.contains("<script"));
        assert!(!page.contains("<link"));
        assert!(!page.contains("href=\"http"));
        assert!(!page.contains("src="));
    }

    #[test]
    fn the_page_shows_status_tables_and_escaped_scenario() {
        let s = summary();
        let page = render(&ReportInput {
            scenario: "a<b",
            origin: "x.toml",
            scenario_toml: "name = \"<script>alert(1)</script>\"",
            summary: &s,
            figures: &[],
            extra_figures: &[],
        });
        assert!(page.contains("crashed"));
        assert!(page.contains("t = 12.500 s"));
        assert!(page.contains("z &lt; 0 at 3 m/s"));
        assert!(page.contains("a&lt;b"));
        assert!(!page.contains("<script>"));
        assert!(page.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
        assert!(page.contains("waypoint &lt;1&gt; reached"));
        assert!(page.contains("<th>jump U1 [N]</th>"));
        assert!(page.contains("gps_fixed"));
        assert!(page.contains("0.03100"));
        // The headline table: quantity, value, unit, bound, verdict, meaning.
        assert!(page.contains(
            "<tr><th>tracking RMSE (autonomous)</th><td class=\"num\">0.1200</td><td>m</td>\
             <td>≤ 0.1</td><td class=\"bad\">NO</td>"
        ));
        assert!(page.contains("<td>not flown</td>"));
        // Each mode segment says what its error measures.
        assert!(page.contains("altitude error only"));
    }

    #[test]
    fn numbers_are_printed_with_four_significant_digits() {
        assert_eq!(format_number(0.0312345), "0.03123");
        assert_eq!(format_number(12345.678), "12346");
        assert_eq!(format_number(1.5e-7), "1.500e-7");
        assert_eq!(format_number(-2.0), "-2.000");
    }
}
