//! The figures of `supertwist compare`: the paper's Figures 1, 4, 5 and 6 with every law's
//! flight overlaid (one colour per law; references thin and dashed in the law's colour), and for
//! campaigns the success rate per law and the distributions of the tracking RMSE and the
//! largest error (empirical CDFs). Drawn with the shared look of [`crate::chart`]; the run's own
//! figures ([`crate::figures`]) are not changed.

use super::{Flight, LawCampaign};
use crate::chart::{self, padded_range, Chart, DrawResult, Figure};
use crate::output::OutDir;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use supertwist_sim::LogRow;

/// What the comparison figures are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct CompareFigureInput<'a> {
    /// Scenario name, for the titles.
    pub scenario: &'a str,
    /// One flight per law, in the laws' order.
    pub flights: &'a [Flight],
    /// One campaign per law (empty without `--runs`).
    pub campaigns: &'a [LawCampaign],
    /// Switch instants of the first law's flight, s (the schedule is the same for every law).
    pub switches: &'a [f64],
    /// Wind intervals, s.
    pub wind_intervals: &'a [(f64, f64)],
}

/// Colour of the k-th law.
pub fn law_color(k: usize) -> RGBColor {
    const C: [RGBColor; 4] = [
        RGBColor(31, 119, 180),
        RGBColor(230, 110, 0),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
    ];
    C[k % C.len()]
}

/// Which comparison figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CompareFigure {
    /// Figure 1 overlaid: x–y paths.
    AerialXy,
    /// Figure 4 overlaid: φ, θ, ψ.
    Pose,
    /// Figure 5 overlaid: x, y, z.
    Position,
    /// Figure 6 overlaid: U1..U4.
    ControlLaws,
    /// Campaign success rates and error distributions.
    Campaign,
}

impl CompareFigure {
    /// File stem.
    pub fn stem(self) -> &'static str {
        match self {
            CompareFigure::AerialXy => "cmp_fig1_aerial_xy",
            CompareFigure::Pose => "cmp_fig4_pose",
            CompareFigure::Position => "cmp_fig5_position",
            CompareFigure::ControlLaws => "cmp_fig6_control_laws",
            CompareFigure::Campaign => "cmp_campaign",
        }
    }

    /// Title.
    pub fn title(self) -> &'static str {
        match self {
            CompareFigure::AerialXy => "Figure 1 per law: aerial view (x–y)",
            CompareFigure::Pose => "Figure 4 per law: pose φ, θ, ψ",
            CompareFigure::Position => "Figure 5 per law: position x, y, z",
            CompareFigure::ControlLaws => "Figure 6 per law: control laws U1..U4",
            CompareFigure::Campaign => "Campaign: success rate and error distributions per law",
        }
    }
}

struct Drawn<'a> {
    which: CompareFigure,
    input: &'a CompareFigureInput<'a>,
}

/// Time-series points of one column, decimated to min/max per pixel column.
fn series(rows: &[LogRow], f: impl Fn(&LogRow) -> f64) -> Vec<(f64, f64)> {
    chart::decimate_minmax(rows.len(), |i| (rows[i].t, f(&rows[i])), 1100)
}

fn t_range(input: &CompareFigureInput) -> std::ops::Range<f64> {
    let end = input
        .flights
        .iter()
        .filter_map(|f| f.rows.last().map(|r| r.t))
        .fold(1.0, f64::max);
    0.0..end
}

fn decorate<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    input: &CompareFigureInput,
    y: (f64, f64),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for &(a, b) in input.wind_intervals {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, y.0), (b, y.1)],
            RGBColor(120, 120, 120).mix(0.12).filled(),
        )))?;
    }
    for &t in input.switches {
        chart.draw_series(DashedLineSeries::new(
            [(t, y.0), (t, y.1)],
            6,
            4,
            BLACK.mix(0.35).stroke_width(1),
        ))?;
    }
    Ok(())
}

/// A column of the log rows.
type Column = fn(&LogRow) -> f64;
/// One time panel: its axis description, the value and, optionally, its reference.
type Panel<'a> = (&'a str, Column, Option<Column>);

/// Panels of one quantity per row: for each law, the value (solid) and, when `reference` is
/// given, its reference (dashed).
fn time_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &CompareFigureInput,
    panels: &[Panel],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let areas = area.split_evenly((panels.len(), 1));
    let t = t_range(input);
    for (p, (desc, value, reference)) in panels.iter().enumerate() {
        let all = input.flights.iter().flat_map(|f| {
            f.rows
                .iter()
                .flat_map(move |r| [Some(value(r)), reference.map(|g| g(r))])
                .flatten()
        });
        let y = padded_range(all, 0.08);
        let last = p + 1 == panels.len();
        let mut chart = chart::time_chart(&areas[p], t.clone(), y.0..y.1, desc, last)?;
        decorate(&mut chart, input, y)?;
        for (k, f) in input.flights.iter().enumerate() {
            let c = law_color(k);
            if let Some(g) = reference {
                chart.draw_series(DashedLineSeries::new(
                    series(&f.rows, g),
                    5,
                    3,
                    c.mix(0.7).stroke_width(1),
                ))?;
            }
            let s =
                chart.draw_series(LineSeries::new(series(&f.rows, value), c.stroke_width(2)))?;
            if p == 0 {
                s.label(f.law.name()).legend(move |(x, yy)| {
                    PathElement::new([(x, yy), (x + 18, yy)], c.stroke_width(3))
                });
            }
        }
        if p == 0 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font(("sans-serif", 15))
                .draw()?;
        }
    }
    Ok(())
}

impl Figure for Drawn<'_> {
    fn stem(&self) -> &'static str {
        self.which.stem()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let title = format!("{} — {}", self.which.title(), self.input.scenario);
        let area = chart::titled(root, &title)?;
        let input = self.input;
        match self.which {
            CompareFigure::AerialXy => aerial(&area, input),
            CompareFigure::Pose => time_panels(
                &area,
                input,
                &[
                    ("φ [rad]", |r| r.euler[0], Some(|r| r.euler_ref[0])),
                    ("θ [rad]", |r| r.euler[1], Some(|r| r.euler_ref[1])),
                    ("ψ [rad]", |r| r.euler[2], Some(|r| r.euler_ref[2])),
                ],
            ),
            CompareFigure::Position => time_panels(
                &area,
                input,
                &[
                    ("x [m]", |r| r.pos[0], Some(|r| r.pos_ref[0])),
                    ("y [m]", |r| r.pos[1], Some(|r| r.pos_ref[1])),
                    ("z [m]", |r| r.pos[2], Some(|r| r.pos_ref[2])),
                ],
            ),
            CompareFigure::ControlLaws => time_panels(
                &area,
                input,
                &[
                    ("U1 [N]", |r| r.u[0], None),
                    ("U2 [N m]", |r| r.u[1], None),
                    ("U3 [N m]", |r| r.u[2], None),
                    ("U4 [N m]", |r| r.u[3], None),
                ],
            ),
            CompareFigure::Campaign => campaign(&area, input),
        }
    }
}

fn aerial<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &CompareFigureInput,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let xs = input
        .flights
        .iter()
        .flat_map(|f| f.rows.iter().flat_map(|r| [r.pos[0], r.pos_ref[0]]));
    let ys = input
        .flights
        .iter()
        .flat_map(|f| f.rows.iter().flat_map(|r| [r.pos[1], r.pos_ref[1]]));
    let (x0, x1) = padded_range(xs, 0.06);
    let (y0, y1) = padded_range(ys, 0.06);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart::draw_mesh(
        &mut chart,
        chart::Axes {
            x_desc: Some("x (east) [m]"),
            y_desc: "y (north) [m]",
            label_px: 15,
            desc_px: 16,
        },
        |_| {},
    )?;
    let stride = |n: usize| (n / crate::figures::MAX_POINTS).max(1);
    if let Some(f) = input.flights.first() {
        let st = stride(f.rows.len());
        chart
            .draw_series(DashedLineSeries::new(
                f.rows
                    .iter()
                    .step_by(st)
                    .map(|r| (r.pos_ref[0], r.pos_ref[1])),
                6,
                4,
                BLACK.mix(0.5).stroke_width(1),
            ))?
            .label("reference")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK.mix(0.5)));
    }
    for (k, f) in input.flights.iter().enumerate() {
        let c = law_color(k);
        let st = stride(f.rows.len());
        chart
            .draw_series(LineSeries::new(
                f.rows.iter().step_by(st).map(|r| (r.pos[0], r.pos[1])),
                c.stroke_width(2),
            ))?
            .label(f.law.name())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font(("sans-serif", 16))
        .draw()?;
    Ok(())
}

fn no_label(_: &f64) -> String {
    String::new()
}

/// Sorted finite values of `metric` over a campaign's runs.
fn sorted_metric(c: &LawCampaign, metric: &str) -> Vec<f64> {
    let mut v: Vec<f64> = c
        .records
        .iter()
        .filter_map(|r| r.metric(metric))
        .filter(|x| x.is_finite())
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

fn campaign<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &CompareFigureInput,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let cols = area.split_evenly((1, 3));
    // Success rate per law.
    let n = input.campaigns.len().max(1) as f64;
    let mut bars = ChartBuilder::on(&cols[0])
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n - 0.5, 0.0..1.05)?;
    chart::draw_mesh(
        &mut bars,
        chart::Axes {
            x_desc: Some("law"),
            y_desc: "success rate",
            label_px: 15,
            desc_px: 16,
        },
        |m| {
            m.disable_x_mesh().x_labels(1).x_label_formatter(&no_label);
        },
    )?;
    for (k, c) in input.campaigns.iter().enumerate() {
        let rate = c.summary["success_rate"].as_f64().unwrap_or(0.0);
        let x = k as f64;
        bars.draw_series(std::iter::once(Rectangle::new(
            [(x - 0.3, 0.0), (x + 0.3, rate)],
            law_color(k).filled(),
        )))?;
        bars.draw_series(std::iter::once(Text::new(
            format!("{} {:.1} %", c.law.name(), 100.0 * rate),
            (x - 0.28, (rate + 0.04).min(1.03)),
            ("sans-serif", 16).into_font(),
        )))?;
    }
    // Distributions.
    for (col, (metric, desc)) in [
        ("tracking_rmse_m", "autonomous tracking RMSE [m]"),
        ("max_error_m", "largest position error [m]"),
    ]
    .into_iter()
    .enumerate()
    {
        let all = input
            .campaigns
            .iter()
            .flat_map(|c| sorted_metric(c, metric));
        let (x0, x1) = padded_range(all, 0.05);
        let mut ch = ChartBuilder::on(&cols[col + 1])
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0.max(0.0)..x1, 0.0..1.02)?;
        chart::draw_mesh(
            &mut ch,
            chart::Axes {
                x_desc: Some(desc),
                y_desc: "fraction of runs ≤ x",
                label_px: 14,
                desc_px: 15,
            },
            |m| {
                m.x_labels(5);
            },
        )?;
        for (k, c) in input.campaigns.iter().enumerate() {
            let v = sorted_metric(c, metric);
            let len = v.len().max(1) as f64;
            let pts: Vec<(f64, f64)> = v
                .iter()
                .enumerate()
                .flat_map(|(i, &x)| [(x, i as f64 / len), (x, (i + 1) as f64 / len)])
                .collect();
            let color = law_color(k);
            ch.draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                .label(c.law.name())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], color.stroke_width(3))
                });
        }
        ch.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 15))
            .draw()?;
    }
    Ok(())
}

/// Draws and writes every comparison figure (the campaign one only with campaigns); returns
/// (title, SVG text) of each, for the report.
pub fn write_all(input: &CompareFigureInput, out: &OutDir) -> Result<Vec<(String, String)>> {
    let mut which = vec![
        CompareFigure::AerialXy,
        CompareFigure::Pose,
        CompareFigure::Position,
        CompareFigure::ControlLaws,
    ];
    if !input.campaigns.is_empty() {
        which.push(CompareFigure::Campaign);
    }
    let mut figs = Vec::new();
    for w in which {
        let svg = chart::write_svg_and_png(&Drawn { which: w, input }, out)?;
        figs.push((w.title().to_string(), svg));
    }
    Ok(figs)
}
