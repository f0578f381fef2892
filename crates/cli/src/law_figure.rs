//! Figure 8 of a run: U2 and roll over one second of the GPS-fixed hover, flown with the paper's
//! explicit attitude law and with the scenario's own law (the predictive default, or
//! `actuator_aware` when the scenario selects it; the default when it selects the paper's),
//! everything else equal.
//!
//! The paper's law limit-cycles against the motors' lag (`supertwist chatter-predict`); the
//! figure shows the cycle and its absence at full rate. Both flights are flown again up to the
//! end of the window, at full rate (the run's own rows in memory are decimated), so the figure
//! costs two partial flights (about 0.05 s each on the forest-fire mission).

use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use supertwist_control::AttitudeLaw;
use supertwist_sim::{run, LogRow, LogSink, RunOptions, Scenario, Simulation};

use crate::chart::{self, DrawResult, Figure};

/// Length of the window, s.
pub const WINDOW_S: f64 = 1.0;
/// Start of the window after the start of the hover's chattering window, s.
pub const WINDOW_OFFSET_S: f64 = 1.0;

/// Keeps (t, U2, roll) of the rows inside [t0, t1].
struct Window {
    t0: f64,
    t1: f64,
    rows: Vec<(f64, f64, f64)>,
}

impl LogSink for Window {
    fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
        if row.t >= self.t0 && row.t <= self.t1 {
            self.rows.push((row.t, row.u[1], row.euler[0]));
        }
        Ok(())
    }
}

/// Rows kept of a capture: 60 s at 1 kHz (1.4 MB), pre-sized.
const CAPTURE_ROWS: usize = 60_000;

/// The rows (t, U2, roll) of a run's first GPS-fixed segment, kept while the run flies, so that
/// figure 8 need not fly again the law the run itself flew (the default law, on perfect
/// sensors: the same flight). Pre-sized; nothing is allocated per row.
pub struct HoverCapture {
    rows: Vec<(f64, f64, f64)>,
    /// The first GPS-fixed segment has ended (or the capture is full).
    done: bool,
}

impl Default for HoverCapture {
    fn default() -> Self {
        Self::new()
    }
}

impl HoverCapture {
    /// An empty capture.
    pub fn new() -> Self {
        Self {
            rows: Vec::with_capacity(CAPTURE_ROWS),
            done: false,
        }
    }

    /// Takes one row of the run (every row, in order).
    #[inline]
    pub fn observe(&mut self, row: &LogRow) {
        if self.done {
            return;
        }
        if row.mode == supertwist_control::FlightMode::GpsFixed {
            if self.rows.len() == self.rows.capacity() {
                self.done = true;
            } else {
                self.rows.push((row.t, row.u[1], row.euler[0]));
            }
        } else if !self.rows.is_empty() {
            self.done = true;
        }
    }

    /// The rows with t in [t0, t1], as the flight's [`Window`] would keep them, if the capture
    /// covers the whole interval (it starts at or before t0 and goes on past t1).
    fn window(&self, t0: f64, t1: f64) -> Option<Vec<(f64, f64, f64)>> {
        let (first, last) = (self.rows.first()?, self.rows.last()?);
        (first.0 <= t0 && last.0 > t1).then(|| {
            self.rows
                .iter()
                .filter(|r| r.0 >= t0 && r.0 <= t1)
                .copied()
                .collect()
        })
    }
}

/// Flies `scenario` with `law` on perfect sensors until its first GPS-fixed segment has ended
/// (or the flight has, or `cancel` is set), keeping that segment: what figure 8 needs of the
/// flight, flown beside the run (`supertwist run` starts it with the run, before the run's
/// hover is known).
pub fn capture(scenario: &Scenario, law: AttitudeLaw, cancel: &AtomicBool) -> HoverCapture {
    let mut s = scenario.clone();
    s.controller.attitude_law = law;
    let mut c = HoverCapture::new();
    let Ok(mut sim) = Simulation::new(&s) else {
        return c;
    };
    // The capture reads the rows' mode, U and attitude: no sensor samples, no chattering.
    sim.lean();
    loop {
        c.observe(sim.row());
        if c.done || sim.is_finished() {
            break;
        }
        if sim.step_index().is_multiple_of(1024) && cancel.load(Ordering::Relaxed) {
            break;
        }
        sim.step();
    }
    c
}

/// The hover window flown with both laws.
pub struct HoverLawsFigure {
    scenario: String,
    paper: Vec<(f64, f64, f64)>,
    /// The rows of the scenario's own law ([`compared_law`]).
    own: Vec<(f64, f64, f64)>,
    /// The law flown against the paper's.
    law: AttitudeLaw,
}

/// The law figure 8 flies against the paper's for `scenario`: its own, unless that is the
/// paper's (then the default).
pub fn compared_law(scenario: &Scenario) -> AttitudeLaw {
    match scenario.controller.attitude_law {
        AttitudeLaw::Paper => AttitudeLaw::DEFAULT,
        law => law,
    }
}

fn fly(scenario: &Scenario, law: AttitudeLaw, t0: f64, t1: f64) -> Vec<(f64, f64, f64)> {
    let mut s = scenario.clone();
    s.controller.attitude_law = law;
    s.sim.duration_s = t1.min(scenario.duration_s());
    let mut w = Window {
        t0,
        t1,
        rows: Vec::with_capacity(((t1 - t0) / scenario.sim.dt_s) as usize + 2),
    };
    let lean = RunOptions {
        lean: true,
        ..RunOptions::default()
    };
    run(&s, &mut w, lean);
    w.rows
}

impl HoverLawsFigure {
    /// Flies `scenario` with both laws over the window that starts [`WINDOW_OFFSET_S`] after
    /// `hover_start_s` (the run's `metrics.chattering.hover.t_start_s`).
    pub fn fly(scenario: &Scenario, hover_start_s: f64) -> Self {
        Self::fly_reusing(scenario, hover_start_s, None, None)
    }

    /// As [`Self::fly`], with each law's window taken from its capture (a flight of the same
    /// scenario with that law on perfect sensors: the paper's from [`capture`], the
    /// scenario's own from the run itself) where the capture covers the window; the others
    /// are flown.
    pub fn fly_reusing(
        scenario: &Scenario,
        hover_start_s: f64,
        paper: Option<&HoverCapture>,
        own: Option<&HoverCapture>,
    ) -> Self {
        let t0 = hover_start_s + WINDOW_OFFSET_S;
        let t1 = t0 + WINDOW_S;
        let window = |c: Option<&HoverCapture>| c.and_then(|c| c.window(t0, t1));
        let law = compared_law(scenario);
        let (paper, own_rows) = rayon::join(
            || window(paper).unwrap_or_else(|| fly(scenario, AttitudeLaw::Paper, t0, t1)),
            || window(own).unwrap_or_else(|| fly(scenario, law, t0, t1)),
        );
        Self {
            scenario: scenario.name.clone(),
            paper,
            own: own_rows,
            law,
        }
    }

    /// Title, as in the report.
    pub const TITLE: &'static str =
        "Figure 8. Hover, 1 s: U2 and roll, paper's law against the scenario's";
}

impl HoverLawsFigure {
    fn law_label(&self) -> &'static str {
        match self.law {
            AttitudeLaw::ActuatorAware => "actuator-aware (lead only)",
            AttitudeLaw::Predictive => "predictive (default)",
            AttitudeLaw::Paper => "paper's law",
        }
    }
}

impl Figure for HoverLawsFigure {
    fn stem(&self) -> &'static str {
        "fig8_hover_laws"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let area = chart::titled(root, &format!("{} — {}", Self::TITLE, self.scenario))?;
        let (plot, legend) = area.split_horizontally(area.dim_in_pixel().0 - 260);
        let panels = plot.split_evenly((2, 1));
        let paper_color = RGBColor(200, 40, 40);
        let own_color = RGBColor(30, 90, 200);
        type Pick = fn(&(f64, f64, f64)) -> f64;
        let picks: [(&str, Pick); 2] = [
            ("U2 (roll torque) [N·m]", |r| r.1),
            ("roll φ [deg]", |r| r.2.to_degrees()),
        ];
        for (k, (panel, (desc, pick))) in panels.iter().zip(picks).enumerate() {
            let all = self.paper.iter().chain(&self.own);
            let (x0, x1) = chart::padded_range(all.clone().map(|r| r.0), 0.0);
            let (y0, y1) = chart::padded_range(all.map(pick), 0.1);
            let mut c = ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(80)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            let axes = chart::Axes {
                x_desc: (k == 1).then_some("t [s]"),
                y_desc: desc,
                label_px: 14,
                desc_px: 16,
            };
            chart::draw_mesh(&mut c, axes, |_| {})?;
            c.draw_series(LineSeries::new(
                self.paper.iter().map(|r| (r.0, pick(r))),
                paper_color.stroke_width(2),
            ))?;
            c.draw_series(LineSeries::new(
                self.own.iter().map(|r| (r.0, pick(r))),
                own_color.stroke_width(2),
            ))?;
        }
        let font = ("sans-serif", 14).into_font();
        for (i, (label, color)) in [
            ("paper's law (eq. 17)", paper_color),
            (self.law_label(), own_color),
        ]
        .into_iter()
        .enumerate()
        {
            let y = 18 + 22 * i as i32;
            legend.draw(&PathElement::new([(6, y), (34, y)], color.stroke_width(2)))?;
            legend.draw(&Text::new(label, (42, y - 8), font.clone()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_law_swings_and_the_default_does_not() {
        let s = Scenario::forest_fire();
        let f = HoverLawsFigure::fly(&s, 33.125);
        assert!(f.paper.len() > 900 && f.own.len() > 900);
        let swing = |rows: &[(f64, f64, f64)]| {
            let (lo, hi) = rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                    (a.min(r.1), b.max(r.1))
                });
            hi - lo
        };
        // Peak to peak over the 1 s window: 0.114 N m for the paper's law; the predictive
        // default's hover HF RMS is 100× below it.
        assert!(
            swing(&f.paper) > 10.0 * swing(&f.own),
            "U2 swing: paper {} N m, predictive {} N m",
            swing(&f.paper),
            swing(&f.own)
        );
        let svg = chart::render_svg(&f).unwrap();
        assert!(svg.contains("predictive (default)"));
    }

    #[test]
    fn the_capture_of_the_run_gives_the_window_the_flight_gives() {
        // GIVEN the default mission flown once with a capture WHEN figure 8 takes its
        // default law's window from it THEN the rows are those of flying it again, bit for bit.
        struct Capture(HoverCapture);
        impl LogSink for Capture {
            fn record(&mut self, row: &LogRow) -> std::io::Result<()> {
                self.0.observe(row);
                Ok(())
            }
        }
        let s = Scenario::forest_fire();
        let mut c = Capture(HoverCapture::new());
        let r = run(&s, &mut c, RunOptions::default());
        let hover = r.metrics.chattering.hover.expect("a hover").t_start_s;
        let (t0, t1) = (hover + WINDOW_OFFSET_S, hover + WINDOW_OFFSET_S + WINDOW_S);
        let reused = c.0.window(t0, t1).expect("the capture covers the window");
        assert!(reused.len() > 900);
        assert_eq!(reused, fly(&s, AttitudeLaw::DEFAULT, t0, t1));
        // The paper's law flown beside the run gives its window too, bit for bit.
        let paper = capture(&s, AttitudeLaw::Paper, &AtomicBool::new(false));
        let from_capture = paper.window(t0, t1).expect("the paper's capture covers it");
        assert_eq!(from_capture, fly(&s, AttitudeLaw::Paper, t0, t1));
        // A cancelled capture keeps what it had (nothing here: the hover comes later).
        assert!(capture(&s, AttitudeLaw::Paper, &AtomicBool::new(true))
            .window(t0, t1)
            .is_none());
        // A window the segment does not cover is flown instead.
        assert!(c.0.window(t0, 1e9).is_none());
    }
}
