//! The paper's Figures 1–7, drawn from a run's log rows, in SVG and PNG.
//!
//! | file stem | paper | content |
//! |---|---|---|
//! | `fig1_aerial_xy` | Fig. 1 | aerial view, x–y, coloured by mode, with the reference path |
//! | `fig2_lateral_xz` | Fig. 2 | lateral view, x–z, coloured by mode |
//! | `fig3_lateral_yz` | Fig. 3 | lateral view, y–z, coloured by mode |
//! | `fig4_pose` | Fig. 4 | φ, θ, ψ with their references (three panels) |
//! | `fig5_position` | Fig. 5 | x, y, z with their references (three panels) |
//! | `fig6_control_laws` | Fig. 6 | commanded U1..U4 (four panels) |
//! | `fig7_rotor_forces` | Fig. 7 | rotor forces F1..F4 with the force limit b ω_max² |
//!
//! Mode colours follow the paper: autonomous yellow, GPS fixed blue, altitude red; manual (not
//! flown in the paper) is green. On time plots the switch instants are dashed vertical lines and
//! the wind intervals are shaded; on the path views the positions at the switch instants are
//! ringed.
//!
//! Rows are decimated for drawing, where the figure cannot show more: time series to the
//! minimum and maximum of each pixel column of the plot (peaks such as a force spike survive,
//! see [`chart::decimate_minmax`]), paths by stride to at most [`MAX_POINTS`]. Font, size, axis
//! style and rendering are shared with the campaign figures ([`crate::chart`]).

use crate::chart::{self, padded_range, Chart, DrawResult, Figure};
use crate::output::OutDir;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use supertwist_control::FlightMode;
use supertwist_sim::LogRow;

pub use crate::chart::{register_font, SIZE};

/// Largest number of points drawn per path (the path views, Figures 1–3).
pub const MAX_POINTS: usize = 4000;

/// What a figure is drawn from.
#[derive(Clone, Copy, Debug)]
pub struct FigureInput<'a> {
    /// Scenario name, shown in the titles.
    pub scenario: &'a str,
    /// Log rows in time order (any decimation; the figures decimate further).
    pub rows: &'a [LogRow],
    /// Mode-switch instants, s.
    pub switches: &'a [f64],
    /// Wind intervals (start, end), s.
    pub wind_intervals: &'a [(f64, f64)],
    /// Rotor force limit b ω_max², N.
    pub force_limit_n: f64,
}

/// The seven figures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FigureKind {
    /// Figure 1: aerial view x–y.
    AerialXy,
    /// Figure 2: lateral view x–z.
    LateralXz,
    /// Figure 3: lateral view y–z.
    LateralYz,
    /// Figure 4: pose φ, θ, ψ.
    Pose,
    /// Figure 5: position x, y, z.
    Position,
    /// Figure 6: control laws U1..U4.
    ControlLaws,
    /// Figure 7: rotor forces F1..F4.
    RotorForces,
}

impl FigureKind {
    /// All figures, in the paper's order.
    pub const ALL: [FigureKind; 7] = [
        FigureKind::AerialXy,
        FigureKind::LateralXz,
        FigureKind::LateralYz,
        FigureKind::Pose,
        FigureKind::Position,
        FigureKind::ControlLaws,
        FigureKind::RotorForces,
    ];

    /// File stem (`<stem>.svg`, `<stem>.png`).
    pub fn stem(self) -> &'static str {
        match self {
            FigureKind::AerialXy => "fig1_aerial_xy",
            FigureKind::LateralXz => "fig2_lateral_xz",
            FigureKind::LateralYz => "fig3_lateral_yz",
            FigureKind::Pose => "fig4_pose",
            FigureKind::Position => "fig5_position",
            FigureKind::ControlLaws => "fig6_control_laws",
            FigureKind::RotorForces => "fig7_rotor_forces",
        }
    }

    /// Title, after the paper's captions.
    pub fn title(self) -> &'static str {
        match self {
            FigureKind::AerialXy => "Figure 1. Aerial view (x–y)",
            FigureKind::LateralXz => "Figure 2. Lateral view (x–z)",
            FigureKind::LateralYz => "Figure 3. Lateral view (y–z)",
            FigureKind::Pose => "Figure 4. Pose φ, θ, ψ",
            FigureKind::Position => "Figure 5. Position x, y, z",
            FigureKind::ControlLaws => "Figure 6. Control laws U1..U4",
            FigureKind::RotorForces => "Figure 7. Rotor forces F1..F4",
        }
    }
}

/// A figure drawn and written.
#[derive(Clone, Debug)]
pub struct RenderedFigure {
    /// Which figure.
    pub kind: FigureKind,
    /// Its SVG text (also written to `<stem>.svg`), for inlining in the report.
    pub svg: String,
}

/// Colour of a flight mode: autonomous yellow, GPS fixed blue, altitude red (the paper's),
/// manual green (a choice; the paper flies no manual segment).
pub fn mode_color(mode: FlightMode) -> RGBColor {
    match mode {
        FlightMode::Autonomous => RGBColor(232, 182, 0),
        FlightMode::GpsFixed => RGBColor(31, 96, 210),
        FlightMode::Altitude => RGBColor(214, 39, 40),
        FlightMode::Manual => RGBColor(44, 160, 44),
    }
}

/// Height of the plant's ground, m (the model's ground plane is z = 0).
pub const GROUND_Z_M: f64 = 0.0;

/// An altitude reference as drawn: never below the ground. During a landing the controller
/// keeps its reference up to 0.5 m below the vehicle (the land detector needs it below), so on
/// the ground it lies under the ground plane; the figures show the ground instead.
fn ground_clamped(z_ref: f64) -> f64 {
    z_ref.max(GROUND_Z_M)
}

/// Mode label for legends.
fn mode_label(mode: FlightMode) -> &'static str {
    match mode {
        FlightMode::Autonomous => "autonomous",
        FlightMode::GpsFixed => "GPS fixed",
        FlightMode::Altitude => "altitude",
        FlightMode::Manual => "manual",
    }
}

const PALETTE: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];
const REF_COLOR: RGBColor = RGBColor(20, 20, 20);
const SWITCH_COLOR: RGBColor = RGBColor(110, 110, 110);
const WIND_COLOR: RGBColor = RGBColor(120, 200, 230);
const LIMIT_COLOR: RGBColor = RGBColor(200, 0, 0);

/// One run figure: what [`chart`] renders and writes.
struct RunFigure<'i, 'a> {
    kind: FigureKind,
    input: &'i FigureInput<'a>,
}

impl Figure for RunFigure<'_, '_> {
    fn stem(&self) -> &'static str {
        self.kind.stem()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        draw(self.kind, root, self.input)
    }
}

/// Draws `kind` as SVG text.
pub fn render_svg(kind: FigureKind, input: &FigureInput) -> Result<String> {
    chart::render_svg(&RunFigure { kind, input })
}

/// Draws `kind` as a PNG file at `path` (the format is taken from the `.png` extension).
pub fn render_png(kind: FigureKind, input: &FigureInput, path: &std::path::Path) -> Result<()> {
    chart::render_png(&RunFigure { kind, input }, path)
}

/// Draws one figure in both formats and writes `<stem>.svg` and `<stem>.png` atomically.
pub fn write_figure(kind: FigureKind, input: &FigureInput, out: &OutDir) -> Result<RenderedFigure> {
    let svg = chart::write_svg_and_png(&RunFigure { kind, input }, out)?;
    Ok(RenderedFigure { kind, svg })
}

/// Draws and writes all seven figures (14 files), spread over the available cores (rayon).
/// Returns them in the paper's order.
pub fn write_all(input: &FigureInput, out: &OutDir) -> Result<Vec<RenderedFigure>> {
    use rayon::prelude::*;
    register_font();
    FigureKind::ALL
        .par_iter()
        .map(|&kind| write_figure(kind, input, out))
        .collect()
}

fn draw<DB: DrawingBackend>(
    kind: FigureKind,
    root: &DrawingArea<DB, Shift>,
    input: &FigureInput,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let title = format!("{} — {}", kind.title(), input.scenario);
    let area = chart::titled(root, &title)?;
    if input.rows.is_empty() {
        area.draw(&Text::new(
            "no log rows to draw",
            (40, 40),
            ("sans-serif", 20).into_font(),
        ))?;
        return Ok(());
    }
    match kind {
        FigureKind::AerialXy => path_view(
            &area,
            input,
            ("x (east) [m]", "y (north) [m]"),
            |r| (r.pos[0], r.pos[1]),
            |r| (r.pos_ref[0], r.pos_ref[1]),
            true,
            true,
        ),
        FigureKind::LateralXz => path_view(
            &area,
            input,
            ("x (east) [m]", "z (up) [m]"),
            |r| (r.pos[0], r.pos[2]),
            |r| (r.pos_ref[0], ground_clamped(r.pos_ref[2])),
            false,
            false,
        ),
        FigureKind::LateralYz => path_view(
            &area,
            input,
            ("y (north) [m]", "z (up) [m]"),
            |r| (r.pos[1], r.pos[2]),
            |r| (r.pos_ref[1], ground_clamped(r.pos_ref[2])),
            false,
            false,
        ),
        FigureKind::Pose => tracking_panels(
            &area,
            input,
            ["roll φ", "pitch θ", "yaw ψ"],
            "rad",
            |r| r.euler,
            |r| r.euler_ref,
        ),
        FigureKind::Position => tracking_panels(
            &area,
            input,
            ["x (east)", "y (north)", "z (up)"],
            "m",
            |r| r.pos,
            |r| [r.pos_ref[0], r.pos_ref[1], ground_clamped(r.pos_ref[2])],
        ),
        FigureKind::ControlLaws => {
            let names = ["U1 (thrust)", "U2 (roll)", "U3 (pitch)", "U4 (yaw)"];
            let units = ["N", "N·m", "N·m", "N·m"];
            let panels = area.split_evenly((4, 1));
            for (i, panel) in panels.iter().enumerate() {
                let series = [Series::solid(names[i], PALETTE[i], move |r: &LogRow| {
                    r.u[i]
                })];
                time_panel(
                    panel,
                    input,
                    &format!("{} [{}]", &names[i][..2], units[i]),
                    &series,
                    None,
                    false,
                    i == 3,
                    i == 0,
                )?;
            }
            Ok(())
        }
        FigureKind::RotorForces => {
            let series: Vec<Series> = (0..4)
                .map(|i| {
                    Series::solid(&format!("F{}", i + 1), PALETTE[i], move |r: &LogRow| r.f[i])
                })
                .collect();
            time_panel(
                &area,
                input,
                "rotor force [N]",
                &series,
                Some(input.force_limit_n),
                true,
                true,
                true,
            )
        }
    }
}

/// One time series of a panel.
struct Series<'f> {
    label: String,
    color: RGBColor,
    dashed: bool,
    value: Box<dyn Fn(&LogRow) -> f64 + 'f>,
}

impl<'f> Series<'f> {
    fn solid(label: &str, color: RGBColor, value: impl Fn(&LogRow) -> f64 + 'f) -> Self {
        Self {
            label: label.to_string(),
            color,
            dashed: false,
            value: Box::new(value),
        }
    }
    fn dashed(label: &str, color: RGBColor, value: impl Fn(&LogRow) -> f64 + 'f) -> Self {
        Self {
            label: label.to_string(),
            color,
            dashed: true,
            value: Box::new(value),
        }
    }
}

/// Three stacked time panels, each a value with its dashed reference (Figures 4 and 5).
fn tracking_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &FigureInput,
    names: [&str; 3],
    unit: &str,
    value: fn(&LogRow) -> [f64; 3],
    reference: fn(&LogRow) -> [f64; 3],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let panels = area.split_evenly((3, 1));
    for (i, panel) in panels.iter().enumerate() {
        let series = [
            Series::solid(names[i], PALETTE[0], move |r: &LogRow| value(r)[i]),
            Series::dashed(
                &format!("{} reference", names[i]),
                REF_COLOR,
                move |r: &LogRow| reference(r)[i],
            ),
        ];
        time_panel(
            panel,
            input,
            &format!("{} [{unit}]", names[i]),
            &series,
            None,
            false,
            i == 2,
            i == 0,
        )?;
    }
    Ok(())
}

/// A time panel: series against t, switch lines, wind shading, optional limit line, and the
/// legend in a column on the right.
#[allow(clippy::too_many_arguments)]
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &FigureInput,
    y_desc: &str,
    series: &[Series],
    limit: Option<f64>,
    include_zero: bool,
    x_desc: bool,
    label_switches: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let rows = input.rows;
    let (plot_area, legend_area) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_W);
    // One (min, max) pair per pixel column is all the plot can show.
    let columns = plot_area.dim_in_pixel().0 as usize;
    let data: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| chart::decimate_minmax(rows.len(), |i| (rows[i].t, (s.value)(&rows[i])), columns))
        .collect();
    let (t0, t1) = padded_range([rows[0].t, rows[rows.len() - 1].t].into_iter(), 0.0);
    let (y0, y1) = padded_range(
        data.iter()
            .flatten()
            .map(|p| p.1)
            .chain(limit.filter(|l| l.is_finite()))
            .chain(include_zero.then_some(0.0)),
        0.08,
    );
    let mut chart: Chart<DB> = chart::time_chart(&plot_area, t0..t1, y0..y1, y_desc, x_desc)?;

    let mut legend: Vec<LegendEntry> = Vec::new();
    for &(a, b) in input.wind_intervals {
        let (a, b) = (a.max(t0), b.min(t1));
        if a >= b {
            continue;
        }
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, y0), (b, y1)],
            WIND_COLOR.mix(0.25).filled(),
        )))?;
        if legend.is_empty() {
            legend.push(LegendEntry::new("wind", Mark::Band(WIND_COLOR)));
        }
    }
    let mut any_switch = false;
    for (k, &t) in input.switches.iter().enumerate() {
        if !(t0..=t1).contains(&t) {
            continue;
        }
        chart.draw_series(DashedLineSeries::new(
            [(t, y0), (t, y1)],
            6,
            4,
            SWITCH_COLOR.stroke_width(1),
        ))?;
        if label_switches {
            chart.draw_series(std::iter::once(
                EmptyElement::at((t, y1))
                    + Text::new(
                        format!("T{}", k + 1),
                        (3, 2),
                        ("sans-serif", 13).into_font(),
                    ),
            ))?;
        }
        any_switch = true;
    }
    if any_switch {
        legend.push(LegendEntry::new(
            "mode switch",
            Mark::Dashed(SWITCH_COLOR, 1),
        ));
    }
    if let Some(l) = limit.filter(|l| l.is_finite()) {
        chart.draw_series(DashedLineSeries::new(
            [(t0, l), (t1, l)],
            10,
            5,
            LIMIT_COLOR.stroke_width(2),
        ))?;
        legend.push(LegendEntry::new(
            &format!("limit b·ω_max² = {l:.2} N"),
            Mark::Dashed(LIMIT_COLOR, 2),
        ));
    }
    for (s, pts) in series.iter().zip(&data) {
        if s.dashed {
            chart.draw_series(DashedLineSeries::new(
                pts.iter().copied(),
                8,
                5,
                s.color.stroke_width(1),
            ))?;
            legend.push(LegendEntry::new(&s.label, Mark::Dashed(s.color, 1)));
        } else {
            // The min/max decimation turns back within each pixel column. Plotters' bitmap
            // backend joins a thick polyline with unbounded miters, which at those reversals
            // drew long spikes across the panel, so the bitmap gets one path per segment. The
            // SVG gets one polyline (a tenth of the bytes), with round joins
            // ([`chart::render_svg`] sets them).
            let style = s.color.stroke_width(2);
            if chart::is_svg::<DB>() {
                chart.draw_series(LineSeries::new(pts.iter().copied(), style))?;
            } else {
                chart.draw_series(
                    pts.windows(2)
                        .map(|w| PathElement::new(vec![w[0], w[1]], style)),
                )?;
            }
            legend.push(LegendEntry::new(&s.label, Mark::Line(s.color, 2)));
        }
    }
    draw_legend(&legend_area, &legend)
}

/// Width of the legend column on the right of every panel, pixels.
const LEGEND_W: u32 = 215;

/// The sample drawn in front of a legend label.
#[derive(Clone, Copy)]
enum Mark {
    /// A solid line of the colour and width.
    Line(RGBColor, u32),
    /// A dashed line.
    Dashed(RGBColor, u32),
    /// A shaded band (wind).
    Band(RGBColor),
    /// A ring (switch positions).
    Ring(RGBColor),
    /// A filled triangle (start).
    Triangle,
    /// A filled square (GPS-fixed holds in the aerial view).
    Square(RGBColor),
}

struct LegendEntry {
    label: String,
    mark: Mark,
}

impl LegendEntry {
    fn new(label: &str, mark: Mark) -> Self {
        Self {
            label: label.to_string(),
            mark,
        }
    }
}

/// Draws a legend column: one entry per line, sample then label.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let font = ("sans-serif", 14).into_font();
    for (k, e) in entries.iter().enumerate() {
        let y = 18 + 22 * k as i32;
        let (x0, x1) = (6, 34);
        match e.mark {
            Mark::Line(c, w) => {
                area.draw(&PathElement::new([(x0, y), (x1, y)], c.stroke_width(w)))?
            }
            Mark::Dashed(c, w) => {
                for (a, b) in [(x0, x0 + 7), (x0 + 11, x0 + 18), (x0 + 22, x1)] {
                    area.draw(&PathElement::new([(a, y), (b, y)], c.stroke_width(w)))?;
                }
            }
            Mark::Band(c) => area.draw(&Rectangle::new(
                [(x0, y - 7), (x1, y + 7)],
                c.mix(0.4).filled(),
            ))?,
            Mark::Ring(c) => area.draw(&Circle::new((20, y), 6, c.stroke_width(2)))?,
            Mark::Triangle => area.draw(&TriangleMarker::new((20, y), 7, BLACK.filled()))?,
            Mark::Square(c) => area.draw(&Rectangle::new(
                [(14, y - 6), (26, y + 6)],
                ShapeStyle::from(c).filled(),
            ))?,
        }
        area.draw(&Text::new(e.label.as_str(), (x1 + 8, y - 8), font.clone()))?;
    }
    Ok(())
}

/// A path view (two position coordinates), coloured by mode, with the reference path and the
/// positions at the switch instants ringed.
fn path_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &FigureInput,
    (x_desc, y_desc): (&str, &str),
    pos: impl Fn(&LogRow) -> (f64, f64),
    reference: impl Fn(&LogRow) -> (f64, f64),
    equal_aspect: bool,
    label_holds: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let rows = input.rows;
    let stride = rows.len().div_ceil(MAX_POINTS).max(1);
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let reference_pts: Vec<(f64, f64)> = decimated_indices(rows.len(), stride)
        .map(|i| reference(&rows[i]))
        .filter(finite)
        .collect();
    // Mode segments, each ending at the first point of the next so that the path is unbroken.
    let mut segments: Vec<(FlightMode, Vec<(f64, f64)>)> = Vec::new();
    let mut start = 0;
    while start < rows.len() {
        let mode = rows[start].mode;
        let mut end = start;
        while end + 1 < rows.len() && rows[end + 1].mode == mode {
            end += 1;
        }
        let mut pts: Vec<(f64, f64)> = (start..=end)
            .step_by(stride)
            .chain(std::iter::once((end + 1).min(rows.len() - 1)))
            .map(|i| pos(&rows[i]))
            .filter(finite)
            .collect();
        pts.dedup();
        segments.push((mode, pts));
        start = end + 1;
    }
    // Positions at the switch instants, with the switch's number (T1, T2, ...).
    let switch_pts: Vec<(usize, (f64, f64))> = input
        .switches
        .iter()
        .enumerate()
        .filter_map(|(k, &t)| {
            let i = rows.partition_point(|r| r.t < t);
            rows.get(i).map(|r| (k + 1, pos(r)))
        })
        .filter(|(_, p)| finite(p))
        .collect();

    let all = || {
        segments
            .iter()
            .flat_map(|s| s.1.iter())
            .chain(reference_pts.iter())
    };
    let (mut x0, mut x1) = padded_range(all().map(|p| p.0), 0.06);
    let (mut y0, mut y1) = padded_range(all().map(|p| p.1), 0.08);
    let (plot_area, legend_area) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_W);
    if equal_aspect {
        // Approximate plot area in pixels (panel minus labels and margins).
        let (pw, ph) = plot_area.dim_in_pixel();
        let (w, h) = (pw as f64 - 105.0, ph as f64 - 65.0);
        let scale = ((x1 - x0) / w).max((y1 - y0) / h);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        (x0, x1) = (cx - scale * w / 2.0, cx + scale * w / 2.0);
        (y0, y1) = (cy - scale * h / 2.0, cy + scale * h / 2.0);
    }
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(10)
        .margin_right(16)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let axes = chart::Axes {
        x_desc: Some(x_desc),
        y_desc,
        label_px: 14,
        desc_px: 16,
    };
    chart::draw_mesh(&mut chart, axes, |_| {})?;

    let mut legend = vec![LegendEntry::new("reference", Mark::Dashed(REF_COLOR, 1))];
    chart.draw_series(DashedLineSeries::new(
        reference_pts.iter().copied(),
        8,
        5,
        REF_COLOR.stroke_width(1),
    ))?;
    // Autonomous (the longest) first, so that the shorter segments of other modes stay visible
    // where the paths overlap.
    let mut order: Vec<usize> = (0..segments.len()).collect();
    order.sort_by_key(|&k| segments[k].0 != FlightMode::Autonomous);
    for &k in &order {
        let (mode, pts) = &segments[k];
        chart.draw_series(LineSeries::new(
            pts.iter().copied(),
            mode_color(*mode).stroke_width(3),
        ))?;
    }
    for mode in FlightMode::ALL.iter().rev() {
        if segments.iter().any(|s| s.0 == *mode) {
            legend.push(LegendEntry::new(
                mode_label(*mode),
                Mark::Line(mode_color(*mode), 3),
            ));
        }
    }
    // Data units per pixel, and the track (for placing labels off it).
    let (pw, ph) = plot_area.dim_in_pixel();
    let px = (
        (x1 - x0) / (pw as f64 - 105.0).max(1.0),
        (y1 - y0) / (ph as f64 - 65.0).max(1.0),
    );
    let track_pts: Vec<(f64, f64)> = segments
        .iter()
        .flat_map(|s| s.1.iter().copied())
        .chain(reference_pts.iter().copied())
        .collect();
    let mut placed: Vec<[(f64, f64); 2]> = Vec::new();
    if label_holds {
        // Each GPS-fixed hold: a square at the mean position with its duration. In the aerial
        // view a hold is a point of the path, so without a mark it would not show.
        let holds = gps_holds(rows, &pos);
        if !holds.is_empty() {
            let color = mode_color(FlightMode::GpsFixed);
            for &(p, _) in &holds {
                chart.draw_series(std::iter::once(
                    EmptyElement::at(p)
                        + Rectangle::new([(-7, -7), (7, 7)], ShapeStyle::from(color).filled()),
                ))?;
                placed.push([
                    (p.0 - 7.0 * px.0, p.1 - 7.0 * px.1),
                    (p.0 + 7.0 * px.0, p.1 + 7.0 * px.1),
                ]);
            }
            for &(p, secs) in &holds {
                let text = format!("hold {secs:.1} s");
                let offset = clear_offset(p, &text, &track_pts, &placed, px);
                placed.push(label_box(p, offset, &text, px));
                chart.draw_series(std::iter::once(
                    EmptyElement::at(p)
                        + Text::new(text, offset, ("sans-serif", 13).into_font().color(&color)),
                ))?;
            }
            legend.push(LegendEntry::new("GPS-fixed hold", Mark::Square(color)));
        }
    }
    if !switch_pts.is_empty() {
        chart.draw_series(
            switch_pts
                .iter()
                .map(|&(_, p)| Circle::new(p, 6, SWITCH_COLOR.stroke_width(2))),
        )?;
        // Switches at (nearly) the same place share one label: "T3, T4".
        let near = |a: (f64, f64), b: (f64, f64)| {
            (a.0 - b.0).abs() < 0.015 * (x1 - x0) && (a.1 - b.1).abs() < 0.015 * (y1 - y0)
        };
        let mut labels: Vec<((f64, f64), String)> = Vec::new();
        for &(k, p) in &switch_pts {
            match labels.iter_mut().find(|(q, _)| near(*q, p)) {
                Some((_, text)) => text.push_str(&format!(", T{k}")),
                None => labels.push((p, format!("T{k}"))),
            }
        }
        for (p, text) in labels {
            let offset = clear_offset(p, &text, &track_pts, &placed, px);
            placed.push(label_box(p, offset, &text, px));
            chart.draw_series(std::iter::once(
                EmptyElement::at(p) + Text::new(text, offset, ("sans-serif", 13).into_font()),
            ))?;
        }
        legend.push(LegendEntry::new("mode switch", Mark::Ring(SWITCH_COLOR)));
    }
    if let Some(first) = segments.first().and_then(|s| s.1.first()) {
        chart.draw_series(std::iter::once(TriangleMarker::new(
            *first,
            8,
            BLACK.filled(),
        )))?;
        legend.push(LegendEntry::new("start", Mark::Triangle));
    }
    draw_legend(&legend_area, &legend)
}

/// The GPS-fixed segments of `rows`: the mean position of each (in the view's coordinates) and
/// its duration, s.
fn gps_holds(rows: &[LogRow], pos: &impl Fn(&LogRow) -> (f64, f64)) -> Vec<((f64, f64), f64)> {
    let mut holds = Vec::new();
    let mut k = 0;
    while k < rows.len() {
        if rows[k].mode != FlightMode::GpsFixed {
            k += 1;
            continue;
        }
        let start = k;
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        while k < rows.len() && rows[k].mode == FlightMode::GpsFixed {
            let p = pos(&rows[k]);
            if p.0.is_finite() && p.1.is_finite() {
                (sx, sy, n) = (sx + p.0, sy + p.1, n + 1.0);
            }
            k += 1;
        }
        let end_t = rows.get(k).unwrap_or(&rows[k - 1]).t;
        if n > 0.0 {
            holds.push(((sx / n, sy / n), end_t - rows[start].t));
        }
    }
    holds
}

/// The box (data coordinates) of a 13 px label `text` drawn at pixel `offset` from `p`.
fn label_box(p: (f64, f64), offset: (i32, i32), text: &str, px: (f64, f64)) -> [(f64, f64); 2] {
    let w = 7.0 * text.chars().count() as f64;
    let (ox, oy) = (offset.0 as f64, offset.1 as f64);
    // Pixel y grows downward.
    [
        (p.0 + ox * px.0, p.1 - (oy + 14.0) * px.1),
        (p.0 + (ox + w) * px.0, p.1 - oy * px.1),
    ]
}

/// Of eight places around `p`, the one whose label box stays farthest from the track and from
/// the labels and marks already placed.
fn clear_offset(
    p: (f64, f64),
    text: &str,
    track: &[(f64, f64)],
    placed: &[[(f64, f64); 2]],
    px: (f64, f64),
) -> (i32, i32) {
    let w = 7 * text.chars().count() as i32;
    let candidates = [
        (10, -24),
        (10, 8),
        (-10 - w, -24),
        (-10 - w, 8),
        (12, -7),
        (-12 - w, -7),
        (-w / 2, -32),
        (-w / 2, 14),
    ];
    // Distance in pixels from a point to a box. The clearance is capped at CAP px, and the
    // distance is at least each of |dx|, |dy|: a point that far off in either direction cannot
    // lower the capped clearance, so its hypot is not taken (the same result, a fraction of
    // the work over a track of thousands of points).
    const CAP: f64 = 40.0;
    let dist = |b: &[(f64, f64); 2], q: (f64, f64)| {
        let dx = ((b[0].0 - q.0).max(q.0 - b[1].0)).max(0.0) / px.0;
        let dy = ((b[0].1 - q.1).max(q.1 - b[1].1)).max(0.0) / px.1;
        if dx >= CAP || dy >= CAP {
            CAP
        } else {
            dx.hypot(dy)
        }
    };
    let overlap = |a: &[(f64, f64); 2], b: &[(f64, f64); 2]| {
        a[0].0 < b[1].0 && b[0].0 < a[1].0 && a[0].1 < b[1].1 && b[0].1 < a[1].1
    };
    let score = |offset: (i32, i32)| {
        let b = label_box(p, offset, text, px);
        // The nearest track point; a distance is never NaN nor below 0, so the search stops
        // at the first point inside the box (the same minimum as over the whole track).
        let mut clearance = f64::INFINITY;
        for &q in track {
            clearance = clearance.min(dist(&b, q));
            if clearance == 0.0 {
                break;
            }
        }
        let clash = placed.iter().filter(|o| overlap(&b, o)).count() as f64;
        clearance.min(CAP) - 100.0 * clash
    };
    candidates
        .into_iter()
        .fold((candidates[0], f64::NEG_INFINITY), |best, c| {
            let s = score(c);
            if s > best.1 {
                (c, s)
            } else {
                best
            }
        })
        .0
}

/// Indices 0, stride, 2·stride, … and always the last one.
fn decimated_indices(len: usize, stride: usize) -> impl Iterator<Item = usize> {
    let last = len.checked_sub(1);
    (0..len)
        .step_by(stride.max(1))
        .chain(last.filter(|l| l % stride.max(1) != 0))
}

/// The estimate against the truth (`fig_estimate`, in the report when the estimate can differ
/// from the truth): x, y, z of the truth and of the controller's estimate, with the sensor
/// samples the estimate came from (the GPS fixes on x and y, at their measurement time; the
/// barometer on z). Lines are min/max-decimated per pixel column, one polyline each in SVG;
/// samples are thinned to at most [`MAX_SAMPLE_MARKS`] per panel.
pub struct EstimateFigure<'i, 'a> {
    /// The run's rows and switches.
    pub input: &'i FigureInput<'a>,
}

/// Largest number of sensor samples marked per panel of [`EstimateFigure`].
pub const MAX_SAMPLE_MARKS: usize = 400;

impl EstimateFigure<'_, '_> {
    /// File stem.
    pub const STEM: &'static str = "fig_estimate";
    /// Title.
    pub const TITLE: &'static str = "Estimate against truth, with the sensor samples";
}

impl Figure for EstimateFigure<'_, '_> {
    fn stem(&self) -> &'static str {
        Self::STEM
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let input = self.input;
        let title = format!("{} — {}", Self::TITLE, input.scenario);
        let area = chart::titled(root, &title)?;
        let rows = input.rows;
        if rows.is_empty() {
            return Ok(());
        }
        let panels = area.split_evenly((3, 1));
        let names = ["x (east) [m]", "y (north) [m]", "z (up) [m]"];
        for (k, panel) in panels.iter().enumerate() {
            // The samples: each new GPS fix (x, y) or barometer sample (z), by its own time.
            let mut samples: Vec<(f64, f64)> = Vec::new();
            let mut last_t = f64::NAN;
            for r in rows {
                let s = &r.sensors;
                let (t, v) = if k < 2 {
                    (s.gps_t, s.gps_pos[k])
                } else {
                    (s.baro_t, s.baro_z)
                };
                if t.is_finite() && v.is_finite() && t.to_bits() != last_t.to_bits() {
                    samples.push((t, v));
                    last_t = t;
                }
            }
            let stride = samples.len().div_ceil(MAX_SAMPLE_MARKS).max(1);
            let samples: Vec<(f64, f64)> = samples.into_iter().step_by(stride).collect();
            estimate_panel(
                panel,
                input,
                names[k],
                |r: &LogRow| r.pos[k],
                |r: &LogRow| r.est.pos[k],
                &samples,
                if k < 2 { "GPS fix" } else { "barometer" },
                k == 2,
            )?;
        }
        Ok(())
    }
}

/// One panel of [`EstimateFigure`]: truth and estimate lines, sample marks, switch lines.
#[allow(clippy::too_many_arguments)]
fn estimate_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    input: &FigureInput,
    y_desc: &str,
    truth: impl Fn(&LogRow) -> f64,
    estimate: impl Fn(&LogRow) -> f64,
    samples: &[(f64, f64)],
    sample_label: &str,
    x_desc: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let rows = input.rows;
    let (plot_area, legend_area) = area.split_horizontally(area.dim_in_pixel().0 - LEGEND_W);
    let columns = plot_area.dim_in_pixel().0 as usize;
    let lines = [
        chart::decimate_minmax(rows.len(), |i| (rows[i].t, truth(&rows[i])), columns),
        chart::decimate_minmax(rows.len(), |i| (rows[i].t, estimate(&rows[i])), columns),
    ];
    let (t0, t1) = padded_range([rows[0].t, rows[rows.len() - 1].t].into_iter(), 0.0);
    let (y0, y1) = padded_range(
        lines
            .iter()
            .flatten()
            .map(|p| p.1)
            .chain(samples.iter().map(|p| p.1)),
        0.08,
    );
    let mut chart: Chart<DB> = chart::time_chart(&plot_area, t0..t1, y0..y1, y_desc, x_desc)?;
    for &t in input.switches.iter().filter(|t| (t0..=t1).contains(*t)) {
        chart.draw_series(DashedLineSeries::new(
            [(t, y0), (t, y1)],
            6,
            4,
            SWITCH_COLOR.stroke_width(1),
        ))?;
    }
    let sample_color = PALETTE[2];
    chart.draw_series(
        samples
            .iter()
            .filter(|p| (t0..=t1).contains(&p.0))
            .map(|&p| {
                EmptyElement::at(p)
                    + Rectangle::new([(-2, -2), (2, 2)], ShapeStyle::from(sample_color).filled())
            }),
    )?;
    let colors = [REF_COLOR, PALETTE[1]];
    for (pts, color) in lines.iter().zip(colors) {
        let style = color.stroke_width(2);
        if chart::is_svg::<DB>() {
            chart.draw_series(LineSeries::new(pts.iter().copied(), style))?;
        } else {
            chart.draw_series(
                pts.windows(2)
                    .map(|w| PathElement::new(vec![w[0], w[1]], style)),
            )?;
        }
    }
    let mut legend = vec![
        LegendEntry::new("truth", Mark::Line(REF_COLOR, 2)),
        LegendEntry::new("estimate", Mark::Line(PALETTE[1], 2)),
        LegendEntry::new(sample_label, Mark::Square(sample_color)),
    ];
    if !input.switches.is_empty() {
        legend.push(LegendEntry::new(
            "mode switch",
            Mark::Dashed(SWITCH_COLOR, 1),
        ));
    }
    draw_legend(&legend_area, &legend)
}

/// RMS and largest errors of the estimate against the truth over `rows` (the figures' rows):
/// position |p̂ − p| (m), velocity |v̂ − v| (m/s), attitude the angle of the rotation between
/// the estimated and the true attitude (rad). None without rows.
pub fn estimate_errors(rows: &[LogRow]) -> Option<serde_json::Value> {
    if rows.is_empty() {
        return None;
    }
    let d = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let mut acc = [(0.0_f64, 0.0_f64); 3];
    for r in rows {
        let rot = |e: [f64; 3]| supertwist_model::kinematics::rotation(&e.into());
        let (ra, rb) = (rot(r.euler), rot(r.est.euler));
        // trace(Raᵀ Rb) = 1 + 2 cos θ.
        let tr: f64 = (0..3)
            .map(|i| (0..3).map(|j| ra[(j, i)] * rb[(j, i)]).sum::<f64>())
            .sum();
        let att = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
        for (a, e) in acc
            .iter_mut()
            .zip([d(r.est.pos, r.pos), d(r.est.vel, r.vel), att])
        {
            a.0 += e * e;
            a.1 = a.1.max(e);
        }
    }
    let n = rows.len() as f64;
    let entry = |(sq, max): (f64, f64)| serde_json::json!({ "rms": (sq / n).sqrt(), "max": max });
    Some(serde_json::json!({
        "samples": rows.len(),
        "position_m": entry(acc[0]),
        "velocity_mps": entry(acc[1]),
        "attitude_rad": entry(acc[2]),
    }))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A synthetic flight: take-off, a circle in autonomous mode, GPS fixed, altitude, back.
    pub(crate) fn synthetic_rows(n: usize, duration_s: f64) -> Vec<LogRow> {
        (0..n)
            .map(|k| {
                let t = duration_s * k as f64 / (n - 1) as f64;
                let mode = if t < 0.4 * duration_s {
                    FlightMode::Autonomous
                } else if t < 0.5 * duration_s {
                    FlightMode::GpsFixed
                } else if t < 0.6 * duration_s {
                    FlightMode::Altitude
                } else if t < 0.65 * duration_s {
                    FlightMode::Manual
                } else {
                    FlightMode::Autonomous
                };
                let (s, c) = (0.2 * t).sin_cos();
                let z = (t).min(5.0);
                let mut r = LogRow::ZERO;
                r.t = t;
                r.mode = mode;
                r.pos = [10.0 * s, 10.0 * (1.0 - c), z];
                r.vel = [2.0 * c, 2.0 * s, 0.0];
                r.euler = [0.05 * s, 0.04 * c, 0.1 * t.min(3.0)];
                r.pos_ref = [10.0 * s + 0.01, 10.0 * (1.0 - c), z + 0.02];
                r.euler_ref = [0.05 * s + 0.002, 0.04 * c, 0.1 * t.min(3.0)];
                r.u = [12.4 + 0.3 * s, 0.01 * c, -0.01 * s, 0.001 * s];
                r.f = [3.1 + 0.1 * s, 3.1 - 0.1 * s, 3.1 + 0.05 * c, 3.1 - 0.05 * c];
                r.w = [574.0; 4];
                r.sigma = [0.01 * s, 0.01 * c, 0.001, 0.0, 0.0, 0.0];
                r
            })
            .collect()
    }

    fn input(rows: &[LogRow]) -> FigureInput<'_> {
        FigureInput {
            scenario: "synthetic",
            rows,
            switches: &[32.0, 40.0, 48.0, 52.0],
            wind_intervals: &[(71.0, 75.0)],
            force_limit_n: 7.29,
        }
    }

    #[test]
    fn every_figure_draws_as_svg_with_its_title_and_axis_units() {
        let rows = synthetic_rows(3000, 80.0);
        for kind in FigureKind::ALL {
            let svg = render_svg(kind, &input(&rows)).unwrap();
            assert!(svg.starts_with("<svg"), "{}", &svg[..50]);
            assert!(svg.trim_end().ends_with("</svg>"));
            assert!(svg.contains("synthetic"), "{kind:?} has no title");
            let unit = match kind {
                FigureKind::AerialXy | FigureKind::LateralXz | FigureKind::LateralYz => "[m]",
                FigureKind::Pose => "[rad]",
                FigureKind::Position => "[m]",
                FigureKind::ControlLaws => "[N·m]",
                FigureKind::RotorForces => "[N]",
            };
            assert!(svg.contains(unit), "{kind:?} lacks unit {unit}");
        }
    }

    #[test]
    fn path_views_have_a_legend_entry_per_mode_flown() {
        let rows = synthetic_rows(3000, 80.0);
        let svg = render_svg(FigureKind::AerialXy, &input(&rows)).unwrap();
        for label in ["autonomous", "GPS fixed", "altitude", "manual", "reference"] {
            assert!(svg.contains(label), "legend lacks {label}");
        }
        // Only autonomous flown: no other mode in the legend.
        let auto: Vec<LogRow> = rows
            .iter()
            .map(|r| LogRow {
                mode: FlightMode::Autonomous,
                ..*r
            })
            .collect();
        let svg = render_svg(FigureKind::AerialXy, &input(&auto)).unwrap();
        assert!(!svg.contains("GPS fixed"));
    }

    #[test]
    fn time_plots_mark_switches_wind_and_the_force_limit() {
        let rows = synthetic_rows(3000, 80.0);
        let svg = render_svg(FigureKind::RotorForces, &input(&rows)).unwrap();
        assert!(svg.contains("mode switch"));
        assert!(svg.contains("wind"));
        assert!(svg.contains("limit b·ω_max² = 7.29 N"));
        // No wind, no switches: no such legend entries.
        let quiet = FigureInput {
            switches: &[],
            wind_intervals: &[],
            ..input(&rows)
        };
        let svg = render_svg(FigureKind::Pose, &quiet).unwrap();
        assert!(!svg.contains("mode switch"));
        assert!(!svg.contains(">wind<"));
    }

    #[test]
    fn png_files_are_written_with_the_png_signature() {
        let rows = synthetic_rows(500, 10.0);
        let dir = std::env::temp_dir().join(format!("supertwist-fig-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let out = OutDir::prepare(&dir, false).unwrap();
        let figs = write_all(&input(&rows), &out).unwrap();
        assert_eq!(figs.len(), 7);
        for (f, kind) in figs.iter().zip(FigureKind::ALL) {
            assert_eq!(f.kind, kind);
            let png = std::fs::read(dir.join(format!("{}.png", kind.stem()))).unwrap();
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
            let svg = std::fs::read_to_string(dir.join(format!("{}.svg", kind.stem()))).unwrap();
            assert_eq!(svg, f.svg);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_and_non_finite_logs_still_draw() {
        for kind in FigureKind::ALL {
            render_svg(kind, &input(&[])).unwrap();
        }
        let mut rows = synthetic_rows(100, 5.0);
        for r in &mut rows[50..] {
            r.pos = [f64::NAN; 3];
            r.f = [f64::INFINITY; 4];
        }
        for kind in FigureKind::ALL {
            render_svg(kind, &input(&rows)).unwrap();
        }
    }
}
