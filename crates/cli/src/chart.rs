//! What the run figures ([`crate::figures`]) and the campaign figures
//! ([`crate::campaign::figures`]) share: the bundled font, the figure size, one look for titles,
//! axes and grids, rendering to SVG and PNG with atomic writes, axis ranges, and min/max
//! decimation of time series.
//!
//! The font is the bundled DejaVu Sans, registered as `sans-serif` on first use, so that drawing
//! does not depend on system fonts.

use std::error::Error;
use std::ops::Range;
use std::sync::Once;

use anyhow::{anyhow, Context, Result};
use plotters::chart::MeshStyle;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::output::OutDir;

/// The bundled font (DejaVu Sans, see `assets/fonts/DejaVuSans.LICENSE`).
static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();

/// Size of every figure, pixels (PNG) or SVG user units.
pub const SIZE: (u32, u32) = (1200, 800);

/// What drawing returns (plotters' errors are boxed, their type depends on the backend).
pub type DrawResult = std::result::Result<(), Box<dyn Error>>;

/// A 2-D chart with f64 axes, as every figure draws.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Registers the bundled font as `sans-serif` (once; later calls do nothing). Call before
/// drawing text with plotters.
pub fn register_font() {
    FONT_ONCE.call_once(|| {
        // The bytes are a valid TrueType font (bundled); a failure would only mean text falls
        // back to an error at draw time, reported there.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// File stem (`<stem>.svg`, `<stem>.png`).
    fn stem(&self) -> &'static str;
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Draws `fig` as SVG text.
pub fn render_svg(fig: &impl Figure) -> Result<String> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        fig.draw(&root)
            .map_err(|e| anyhow!("cannot draw {}: {e}", fig.stem()))?;
        root.present()
            .map_err(|e| anyhow!("cannot finish {}.svg: {e}", fig.stem()))?;
    }
    // Round joins: a polyline that turns back (min/max-decimated series) has no miter spikes.
    Ok(svg.replace(
        "<polyline fill=\"none\"",
        "<polyline fill=\"none\" stroke-linejoin=\"round\"",
    ))
}

/// Whether `DB` is plotters' SVG backend (figures draw long series differently for it).
pub fn is_svg<DB: DrawingBackend>() -> bool {
    std::any::type_name::<DB>().contains("SVGBackend")
}

/// Draws `fig` as a PNG file at `path` (the format is taken from the `.png` extension).
///
/// The pixels are drawn into memory and encoded with the `png` crate's fast deflate and the
/// Paeth filter on every row: the same image as plotters' default encoder (adaptive filter),
/// with 150 M instead of 268 M instructions for the default run's eight figures and files of
/// the same size (1.69 MB against 1.65 MB). Measured: the fast deflate with the Sub filter
/// wrote 3.7 MB; the default deflate costs ten times the instructions.
pub fn render_png(fig: &impl Figure, path: &std::path::Path) -> Result<()> {
    register_font();
    let (w, h) = SIZE;
    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, SIZE).into_drawing_area();
        fig.draw(&root)
            .map_err(|e| anyhow!("cannot draw {}: {e}", fig.stem()))?;
        root.present()
            .map_err(|e| anyhow!("cannot draw {}: {e}", fig.stem()))?;
    }
    let write = || -> std::result::Result<(), Box<dyn Error>> {
        let file = std::io::BufWriter::new(std::fs::File::create(path)?);
        let mut enc = png::Encoder::new(file, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        enc.set_filter(png::FilterType::Paeth);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&pixels)?;
        writer.finish()?;
        Ok(())
    };
    write().map_err(|e| anyhow!("cannot write {}: {e}", path.display()))
}

/// Draws `fig` in both formats, in parallel, and writes `<stem>.svg` and `<stem>.png`
/// atomically; returns the SVG text (for the report).
pub fn write_svg_and_png(fig: &(impl Figure + Sync), out: &OutDir) -> Result<String> {
    let (svg, png) = rayon::join(
        || -> Result<String> {
            let svg = render_svg(fig)?;
            out.write(&format!("{}.svg", fig.stem()), svg.as_bytes())?;
            Ok(svg)
        },
        || -> Result<()> {
            let mut png = out.create(&format!("{}.png", fig.stem()))?;
            drop(png.take_file());
            render_png(fig, png.temp_path())?;
            png.commit()
                .with_context(|| format!("cannot write {}.png", fig.stem()))
        },
    );
    png?;
    svg
}

/// Fills `root` white and writes `title` above it; returns the area below the title.
pub fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> std::result::Result<DrawingArea<DB, Shift>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    Ok(root.titled(title, ("sans-serif", 24).into_font())?)
}

/// Axis descriptions and label sizes of a chart's mesh.
#[derive(Clone, Copy, Debug)]
pub struct Axes<'a> {
    /// Description under the x axis, if any.
    pub x_desc: Option<&'a str>,
    /// Description beside the y axis.
    pub y_desc: &'a str,
    /// Tick label size, px.
    pub label_px: u32,
    /// Axis description size, px.
    pub desc_px: u32,
}

/// Draws the mesh of `chart` in the shared look (faint grid, sans-serif labels), after `tune`
/// has set anything particular to the chart (label counts, formatters).
pub fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    axes: Axes<'_>,
    tune: impl FnOnce(&mut MeshStyle<'_, '_, RangedCoordf64, RangedCoordf64, DB>),
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut mesh = chart.configure_mesh();
    mesh.bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .y_desc(axes.y_desc)
        .label_style(("sans-serif", axes.label_px))
        .axis_desc_style(("sans-serif", axes.desc_px));
    if let Some(x) = axes.x_desc {
        mesh.x_desc(x);
    }
    tune(&mut mesh);
    mesh.draw()?;
    Ok(())
}

/// A time panel: a chart on `area` over `t` × `y`, labelled `y_desc` and, for the bottom panel of
/// a stack (`x_desc`), "t [s]"; its mesh already drawn.
pub fn time_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    t: Range<f64>,
    y: Range<f64>,
    y_desc: &str,
    x_desc: bool,
) -> std::result::Result<Chart<'a, DB>, Box<dyn Error>>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(16)
        .x_label_area_size(if x_desc { 40 } else { 22 })
        .y_label_area_size(70)
        .build_cartesian_2d(t, y)?;
    let axes = Axes {
        x_desc: x_desc.then_some("t [s]"),
        y_desc,
        label_px: 14,
        desc_px: 15,
    };
    draw_mesh(&mut chart, axes, |_| {})?;
    Ok(chart)
}

/// A (min, max) range of the finite values, padded by `pad` of its span; a degenerate or empty
/// range is widened so that the axis is drawable.
pub fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span < 1e-9 * (1.0 + hi.abs().max(lo.abs())) {
        let w = (0.05 * hi.abs().max(lo.abs())).max(0.05);
        return (lo - w, hi + w);
    }
    (lo - pad * span, hi + pad * span)
}

/// (t, value) points of a series of `len` samples (`sample(i)` gives sample `i`), at most
/// `2 · buckets`: every finite point when they fit, else the minimum and the maximum of each of
/// `buckets` equal runs of samples, in time order. Non-finite points are dropped. With one
/// bucket per pixel column, the drawing is the same as that of every point: the extremes of a
/// column, a spike included, survive.
pub fn decimate_minmax(
    len: usize,
    sample: impl Fn(usize) -> (f64, f64),
    buckets: usize,
) -> Vec<(f64, f64)> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let buckets = buckets.max(1);
    if len <= 2 * buckets {
        return (0..len).map(sample).filter(finite).collect();
    }
    let size = len.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    let mut start = 0;
    while start < len {
        let end = (start + size).min(len);
        let mut lo: Option<(usize, (f64, f64))> = None;
        let mut hi: Option<(usize, (f64, f64))> = None;
        for i in start..end {
            let p = sample(i);
            if !finite(&p) {
                continue;
            }
            if lo.is_none_or(|(_, l)| p.1 < l.1) {
                lo = Some((i, p));
            }
            if hi.is_none_or(|(_, h)| p.1 > h.1) {
                hi = Some((i, p));
            }
        }
        if let (Some(l), Some(h)) = (lo, hi) {
            let (a, b) = if l.0 <= h.0 { (l, h) } else { (h, l) };
            out.push(a.1);
            if b.0 != a.0 {
                out.push(b.1);
            }
        }
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_sample_spike_survives_decimation_to_pixel_columns() {
        // 80,000 samples of a slow sine with one sample of 50 in the middle, decimated to 900
        // columns.
        let n = 80_000;
        let spike = 41_234;
        let sample = |i: usize| {
            let t = i as f64 * 1e-3;
            (t, if i == spike { 50.0 } else { t.sin() })
        };
        let pts = decimate_minmax(n, sample, 900);
        assert!(pts.len() <= 1800, "{}", pts.len());
        assert!(pts.contains(&sample(spike)), "the spike is kept");
        // Every column's extremes are kept: the decimated range is the full range.
        let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let full_lo = (0..n).map(|i| sample(i).1).fold(f64::INFINITY, f64::min);
        assert_eq!(lo, full_lo);
        // In time order.
        assert!(pts.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn minmax_decimation_is_bounded_and_keeps_the_peaks() {
        let mut v: Vec<f64> = (0..80_001)
            .map(|i| 3.1 + 0.1 * (i as f64 * 1e-3).sin())
            .collect();
        v[12_345] = 9.5; // a one-sample spike
        v[54_321] = -1.0;
        let sample = |i: usize| (i as f64 * 1e-3, v[i]);
        let pts = decimate_minmax(v.len(), sample, 2000);
        assert!(pts.len() <= 4000, "{}", pts.len());
        assert!(pts.iter().any(|p| p.1 == 9.5));
        assert!(pts.iter().any(|p| p.1 == -1.0));
        assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
        // Short series are kept whole, without their non-finite points.
        assert_eq!(decimate_minmax(100, sample, 2000).len(), 100);
        let holed = |i: usize| (i as f64, if i == 2 { f64::NAN } else { 1.0 });
        assert_eq!(
            decimate_minmax(5, holed, 900),
            vec![(0.0, 1.0), (1.0, 1.0), (3.0, 1.0), (4.0, 1.0)]
        );
    }

    #[test]
    fn padded_range_handles_flat_and_empty_data() {
        assert_eq!(padded_range(std::iter::empty(), 0.1), (-1.0, 1.0));
        let (a, b) = padded_range([2.0, 2.0].into_iter(), 0.1);
        assert!(a < 2.0 && b > 2.0);
        let (a, b) = padded_range([0.0, 10.0, f64::NAN].into_iter(), 0.1);
        assert_eq!((a, b), (-1.0, 11.0));
    }
}
