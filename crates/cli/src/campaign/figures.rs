//! The campaign's figures, in SVG and PNG:
//!
//! | file stem | content |
//! |---|---|
//! | `campaign_histograms` | histograms of six key metrics over the runs, successes and failures stacked |
//! | `campaign_envelope` | x, y, z against time: the min–max band over the runs and the nominal run |
//!
//! Both are drawn from the records and the envelope alone, so a merged campaign draws the same
//! figures as the unsharded one.

use crate::chart::{self, DrawResult, Figure};
use crate::output::OutDir;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use supertwist_sim::campaign::{Envelope, RunRecord, METRICS};

pub use crate::chart::SIZE;

/// The metrics shown as histograms, with their axis labels.
pub const HISTOGRAM_METRICS: [(&str, &str); 6] = [
    ("max_error_m", "largest position error [m]"),
    ("tracking_rmse_m", "autonomous tracking RMSE [m]"),
    (
        "switch_altitude_dev_m",
        "altitude deviation after a switch [m]",
    ),
    ("gps_hold_dev_m", "GPS-fixed hold deviation [m]"),
    ("wind_max_dev_m", "largest error in a wind window [m]"),
    ("rotor_force_peak_n", "peak rotor force [N]"),
];

/// Bins of each histogram.
pub const BINS: usize = 20;

/// Most points drawn per envelope series (the band and the nominal line are decimated by
/// buckets, keeping each bucket's extremes).
pub const MAX_POINTS: usize = 2000;

const OK_COLOR: RGBColor = RGBColor(31, 119, 180);
const FAIL_COLOR: RGBColor = RGBColor(214, 39, 40);
const BAND_COLOR: RGBColor = RGBColor(31, 119, 180);

/// What the figures are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct CampaignFigureInput<'a> {
    /// Scenario name, for the titles.
    pub scenario: &'a str,
    /// The runs.
    pub records: &'a [RunRecord],
    /// Success threshold on `max_error_m` (the campaign's criterion).
    pub success_max_error_m: Option<f64>,
    /// The trajectory envelope.
    pub envelope: &'a Envelope,
}

/// The two figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CampaignFigure {
    /// Histograms of the key metrics.
    Histograms,
    /// Envelope of the trajectories.
    Envelope,
}

impl CampaignFigure {
    /// Both, in report order.
    pub const ALL: [CampaignFigure; 2] = [CampaignFigure::Histograms, CampaignFigure::Envelope];

    /// File stem.
    pub fn stem(self) -> &'static str {
        match self {
            CampaignFigure::Histograms => "campaign_histograms",
            CampaignFigure::Envelope => "campaign_envelope",
        }
    }

    /// Title.
    pub fn title(self) -> &'static str {
        match self {
            CampaignFigure::Histograms => "Key metrics over the runs",
            CampaignFigure::Envelope => "Envelope of the trajectories",
        }
    }
}

/// One histogram: bin edges and the (success, failure) counts per bin.
#[derive(Clone, Debug, PartialEq)]
pub struct Histogram {
    /// Lower edge of the first bin.
    pub lo: f64,
    /// Upper edge of the last bin.
    pub hi: f64,
    /// Successful runs per bin.
    pub ok: Vec<u64>,
    /// Unsuccessful runs per bin.
    pub failed: Vec<u64>,
}

/// The histogram of metric `name` over the runs where it is finite, in [`BINS`] equal bins
/// over its range (a flat range is widened); `None` if no run has it.
pub fn histogram(records: &[RunRecord], name: &str, limit: Option<f64>) -> Option<Histogram> {
    let vals: Vec<(f64, bool)> = records
        .iter()
        .filter_map(|r| {
            r.metric(name)
                .filter(|v| v.is_finite())
                .map(|v| (v, r.success(limit)))
        })
        .collect();
    if vals.is_empty() {
        return None;
    }
    let lo = vals.iter().map(|v| v.0).fold(f64::INFINITY, f64::min);
    let hi = vals.iter().map(|v| v.0).fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if hi - lo > 1e-12 * (1.0 + hi.abs()) {
        (lo, hi)
    } else {
        let w = (0.05 * hi.abs()).max(0.05);
        (lo - w, hi + w)
    };
    let mut h = Histogram {
        lo,
        hi,
        ok: vec![0; BINS],
        failed: vec![0; BINS],
    };
    for (v, ok) in vals {
        let b = (((v - lo) / (hi - lo)) * BINS as f64).floor() as usize;
        let b = b.min(BINS - 1);
        if ok {
            h.ok[b] += 1;
        } else {
            h.failed[b] += 1;
        }
    }
    Some(h)
}

fn draw<DB: DrawingBackend>(
    which: CampaignFigure,
    root: &DrawingArea<DB, Shift>,
    input: &CampaignFigureInput,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let title = format!(
        "{} — {} ({} runs)",
        which.title(),
        input.scenario,
        input.records.len()
    );
    let area = chart::titled(root, &title)?;
    match which {
        CampaignFigure::Histograms => {
            let panels = area.split_evenly((2, 3));
            for (panel, (name, label)) in panels.iter().zip(HISTOGRAM_METRICS) {
                histogram_panel(panel, input, name, label)?;
            }
        }
        CampaignFigure::Envelope => {
            let panels = area.split_evenly((3, 1));
            for (k, panel) in panels.iter().enumerate() {
                envelope_panel(panel, input.envelope, k, k == 2)?;
            }
        }
    }
    Ok(())
}

fn no_data<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, what: &str) -> DrawResult
where
    DB::ErrorType: 'static,
{
    area.draw(&Text::new(
        what.to_string(),
        (20, 30),
        ("sans-serif", 15).into_font(),
    ))?;
    area.draw(&Text::new(
        "(no run has this metric)",
        (20, 52),
        ("sans-serif", 14).into_font(),
    ))?;
    Ok(())
}

fn histogram_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &CampaignFigureInput,
    name: &str,
    label: &str,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let Some(h) = histogram(input.records, name, input.success_max_error_m) else {
        return no_data(area, label);
    };
    let top = (0..BINS).map(|b| h.ok[b] + h.failed[b]).max().unwrap_or(1);
    let y1 = (top as f64 * 1.12).max(1.0);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(48)
        .build_cartesian_2d(h.lo..h.hi, 0.0..y1)?;
    let axes = chart::Axes {
        x_desc: Some(label),
        y_desc: "runs",
        label_px: 13,
        desc_px: 14,
    };
    chart::draw_mesh(&mut chart, axes, |mesh| {
        mesh.x_labels(5)
            .y_labels((top as usize + 1).min(6))
            .y_label_formatter(&whole);
    })?;
    let w = (h.hi - h.lo) / BINS as f64;
    for b in 0..BINS {
        let x0 = h.lo + b as f64 * w;
        let ok = h.ok[b] as f64;
        let bad = h.failed[b] as f64;
        if ok > 0.0 {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, 0.0), (x0 + w, ok)],
                OK_COLOR.mix(0.8).filled(),
            )))?;
        }
        if bad > 0.0 {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, ok), (x0 + w, ok + bad)],
                FAIL_COLOR.mix(0.85).filled(),
            )))?;
        }
    }
    let failed: u64 = h.failed.iter().sum();
    let ok: u64 = h.ok.iter().sum();
    area.draw(&Text::new(
        format!("{ok} ok, {failed} failed"),
        (area.dim_in_pixel().0 as i32 - 150, 14),
        ("sans-serif", 13).into_font(),
    ))?;
    Ok(())
}

/// A run count as an axis label.
fn whole(y: &f64) -> String {
    format!("{y:.0}")
}

/// Bucketed decimation of the envelope of axis `k`: (t, min, max, nominal) per bucket.
fn decimated(e: &Envelope, k: usize) -> Vec<(f64, f64, f64, f64)> {
    let n = e.grid.points;
    let per = n.div_ceil(MAX_POINTS).max(1);
    let mut out = Vec::with_capacity(n / per + 1);
    let mut i = 0;
    while i < n {
        let j = (i + per).min(n);
        let (mut lo, mut hi, mut nom) = (f64::INFINITY, f64::NEG_INFINITY, f64::NAN);
        for p in i..j {
            if e.count[p] > 0 {
                lo = lo.min(e.min[p][k]);
                hi = hi.max(e.max[p][k]);
            }
            if nom.is_nan() {
                nom = e.nominal[p][k];
            }
        }
        out.push((e.grid.t(i), lo, hi, nom));
        i = j;
    }
    out
}

fn envelope_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    e: &Envelope,
    k: usize,
    x_desc: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let axis = ["x [m]", "y [m]", "z [m]"][k];
    let pts = decimated(e, k);
    let band: Vec<&(f64, f64, f64, f64)> = pts
        .iter()
        .filter(|p| p.1.is_finite() && p.2.is_finite())
        .collect();
    let t1 = e.grid.t(e.grid.points.saturating_sub(1)).max(e.grid.dt_s);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &pts {
        for v in [p.1, p.2, p.3] {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if lo > hi {
        return no_data(area, axis);
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    let mut chart = chart::time_chart(area, 0.0..t1, (lo - pad)..(hi + pad), axis, x_desc)?;
    if band.len() >= 2 {
        let mut poly: Vec<(f64, f64)> = band.iter().map(|p| (p.0, p.2)).collect();
        poly.extend(band.iter().rev().map(|p| (p.0, p.1)));
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly,
                BAND_COLOR.mix(0.25).filled(),
            )))?
            .label("min–max over the runs")
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 5), (x + 18, y + 5)], BAND_COLOR.mix(0.25).filled())
            });
    }
    let nominal: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.3.is_finite())
        .map(|p| (p.0, p.3))
        .collect();
    chart
        .draw_series(LineSeries::new(nominal, BLACK.stroke_width(2)))?
        .label("nominal (unperturbed) run")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// One campaign figure: what [`chart`] renders and writes.
struct CampaignFig<'i, 'a> {
    which: CampaignFigure,
    input: &'i CampaignFigureInput<'a>,
}

impl Figure for CampaignFig<'_, '_> {
    fn stem(&self) -> &'static str {
        self.which.stem()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        draw(self.which, root, self.input)
    }
}

/// Draws `which` as SVG text.
pub fn render_svg(which: CampaignFigure, input: &CampaignFigureInput) -> Result<String> {
    chart::render_svg(&CampaignFig { which, input })
}

/// Draws and writes `<stem>.svg` and `<stem>.png` of both figures atomically; returns the SVG
/// texts in order, for the report.
pub fn write_all(
    input: &CampaignFigureInput,
    out: &OutDir,
) -> Result<Vec<(CampaignFigure, String)>> {
    CampaignFigure::ALL
        .into_iter()
        .map(|which| {
            Ok((
                which,
                chart::write_svg_and_png(&CampaignFig { which, input }, out)?,
            ))
        })
        .collect()
}

/// The description of metric `name` (from the sim crate's list).
pub fn metric_description(name: &str) -> &'static str {
    METRICS
        .iter()
        .find(|(n, _)| *n == name)
        .map_or("", |(_, d)| *d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use supertwist_sim::campaign::{METRICS, N_METRICS};

    fn rec(i: u64, status: &str, err: f64) -> RunRecord {
        let mut metrics = [None; N_METRICS];
        metrics[0] = Some(err);
        // A completed run that also completed its mission and landed: a success.
        let at = |name: &str| METRICS.iter().position(|m| m.0 == name).unwrap();
        metrics[at("mission_complete")] = Some(1.0);
        metrics[at("landed")] = Some(1.0);
        RunRecord {
            index: i,
            seed: i,
            status: status.into(),
            fail_t_s: None,
            cause: String::new(),
            sampled: vec![],
            metrics,
        }
    }

    #[test]
    fn histogram_counts_every_finite_value_once_split_by_success() {
        let recs: Vec<RunRecord> = (0..50)
            .map(|i| {
                rec(
                    i,
                    if i % 10 == 0 { "crashed" } else { "completed" },
                    i as f64,
                )
            })
            .chain(std::iter::once(rec(99, "diverged", f64::NAN)))
            .collect();
        let h = histogram(&recs, "max_error_m", None).unwrap();
        assert_eq!(h.ok.iter().sum::<u64>(), 45);
        assert_eq!(h.failed.iter().sum::<u64>(), 5);
        assert_eq!((h.lo, h.hi), (0.0, 49.0));
        // The maximum falls in the last bin.
        assert!(h.ok[BINS - 1] + h.failed[BINS - 1] >= 1);
        assert!(histogram(&recs, "gps_hold_dev_m", None).is_none());
        // A flat metric still gets a range.
        let flat = vec![rec(0, "completed", 2.0), rec(1, "completed", 2.0)];
        let h = histogram(&flat, "max_error_m", None).unwrap();
        assert!(h.lo < 2.0 && h.hi > 2.0);
    }
}
