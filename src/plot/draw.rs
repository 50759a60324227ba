//! The backend-independent figure renderer: axes from [`super::ticks`], colours per
//! quantity, coinciding series, legend placement.

use std::sync::Once;

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::ticks::{axis_for, data_range, Axis};
use super::{font, Panel, Series, Style};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The font is valid and embedded, so registration cannot fail.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The palette (Tableau 10, without its grey).
const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];

/// Fixed colours of the quantities the figures share (palette index), so that e.g. the chip
/// temperature is red in every panel of every figure.
const KNOWN: &[(&str, usize)] = &[
    ("", 0),
    ("altitude", 0),
    ("speed", 0),
    ("mach", 4),
    ("drag_coefficient", 6),
    ("knudsen", 5),
    ("acceleration_load", 3),
    ("flight_path_angle", 2),
    ("heat_flux", 3),
    ("chip", 1),
    ("surface", 7),
    ("ambient gas", 2),
    ("voltage", 0),
    ("stored_energy", 4),
    ("AEM", 0),
];

const REFERENCE: RGBColor = RGBColor(0, 0, 0);

fn colour_of(quantity: &str) -> usize {
    if let Some((_, i)) = KNOWN.iter().find(|(q, _)| *q == quantity) {
        return *i;
    }
    // FNV-1a: stable across runs and platforms.
    let h = quantity.bytes().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x100000001b3)
    });
    (h % PALETTE.len() as u64) as usize
}

/// A series ready to draw: its colour and final style and label.
pub(super) struct Drawn {
    series: Series,
    colour: RGBColor,
}

pub(super) struct Prepared {
    panel: Panel,
    series: Vec<Drawn>,
    x: Axis,
    y: Axis,
}

/// The fraction of the points of `b` that lie on `a` (same x, y within `y_tol`, in axis
/// units).
fn overlap(a: &[(f64, f64)], b: &[(f64, f64)], y_tol: f64) -> f64 {
    if a.len() != b.len() || a.is_empty() {
        return 0.0;
    }
    let on = a
        .iter()
        .zip(b)
        .filter(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= y_tol)
        .count();
    on as f64 / a.len() as f64
}

/// Axes, colours (distinct within a panel) and coincidence of every panel.
pub(super) fn prepare(panels: &[Panel]) -> Vec<Prepared> {
    panels
        .iter()
        .map(|p| {
            let mut panel = p.clone();
            for s in &mut panel.series {
                s.points.retain(|&(x, y)| {
                    x.is_finite() && y.is_finite() && (!p.log_x || x > 0.0) && (!p.log_y || y > 0.0)
                });
            }
            // Markers are not cut in half at the edges: 3 % of room around them.
            let marked = panel.series.iter().any(|s| s.style.has_markers());
            let axis = |v: Vec<f64>, log: bool, integer: bool| {
                let (lo, hi) = data_range(v.iter().copied(), log);
                let ends = match (marked, log) {
                    (false, _) => [lo, hi],
                    (true, true) => [lo / (hi / lo).powf(0.03), hi * (hi / lo).powf(0.03)],
                    (true, false) => [lo - 0.03 * (hi - lo), hi + 0.03 * (hi - lo)],
                };
                axis_for(v.into_iter().chain(ends), log, integer)
            };
            let points = |f: fn(&(f64, f64)) -> f64| -> Vec<f64> {
                panel
                    .series
                    .iter()
                    .flat_map(|s| s.points.iter().map(f))
                    .collect()
            };
            let x = axis(points(|q| q.0), p.log_x, false);
            let y = axis(points(|q| q.1), p.log_y, p.integer_y);
            let y_tol = 3e-3 * (y.hi - y.lo);
            let in_axis = |s: &Series| -> Vec<(f64, f64)> {
                s.points.iter().map(|&(a, b)| (a, y.to_axis(b))).collect()
            };
            let mut used = Vec::new();
            let mut series: Vec<Drawn> = Vec::new();
            for s in &panel.series {
                let mut s = s.clone();
                // A line on an earlier line over half the plot or more: dashed over it,
                // and the legend says so.
                let on = series
                    .iter()
                    .filter(|d| matches!(d.series.style, Style::Line | Style::LineMarkers))
                    .map(|d| (overlap(&in_axis(&d.series), &in_axis(&s), y_tol), d))
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                let dashed = match s.style {
                    Style::Line => Some(Style::Dashed),
                    Style::LineMarkers => Some(Style::DashedMarkers),
                    _ => None,
                };
                if let (Some((f, first)), Some(dashed)) = (on.filter(|(f, _)| *f >= 0.5), dashed) {
                    s.style = dashed;
                    if !s.label.is_empty() && !first.series.label.is_empty() {
                        let other = &first.series.label;
                        s.label = if f == 1.0 {
                            format!("{} (same as {other})", s.label)
                        } else {
                            format!("{} (dashed over {other} where they meet)", s.label)
                        };
                    }
                }
                let colour = if s.style == Style::Reference {
                    REFERENCE
                } else {
                    let mut i = colour_of(&s.quantity);
                    while used.contains(&i) && used.len() < PALETTE.len() {
                        i = (i + 1) % PALETTE.len();
                    }
                    used.push(i);
                    PALETTE[i]
                };
                series.push(Drawn { series: s, colour });
            }
            Prepared {
                panel,
                series,
                x,
                y,
            }
        })
        .collect()
}

fn text_style(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

/// A linear coordinate in axis units (log10 of the value on a log axis) with our ticks.
struct Ticked {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ticked {
    fn of(a: &Axis) -> Ticked {
        Ticked {
            lo: a.lo,
            hi: a.hi,
            major: a.major.iter().map(|t| t.pos).collect(),
            minor: a.minor.clone(),
        }
    }
}

impl Ranged for Ticked {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let f = (v - self.lo) / (self.hi - self.lo);
        limit.0 + (f * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

type Fallible<T> = Result<T, String>;

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Renders prepared panels onto a backend and writes it out.
pub(super) fn render<DB: DrawingBackend>(backend: DB, panels: &[Prepared]) -> Fallible<()> {
    register_font();
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    // The widest y tick label of all panels sets every panel's y label area, so that the plots
    // stacked in a figure line up.
    let y_ticks_width = panels
        .iter()
        .flat_map(|p| p.y.major.iter())
        .map(|t| text_size(&root, &t.label, font::TICK).0)
        .max()
        .unwrap_or(0);
    for (p, area) in panels.iter().zip(areas.iter()) {
        draw_panel(area, p, y_ticks_width)?;
    }
    root.present().map_err(err)
}

/// The width and height of a text [px].
fn text_size<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, t: &str, size: u32) -> (i32, i32) {
    area.estimate_text_size(t, &text_style(size))
        .map(|(w, h)| (w as i32, h as i32))
        .unwrap_or((t.chars().count() as i32 * size as i32 * 6 / 10, size as i32))
}

/// A rectangle in pixels: (left, top, right, bottom).
type Rect = (i32, i32, i32, i32);

/// Points of the panel's series in pixels of a plot rectangle (sampled along segments, so a
/// line crossing a box is seen even between its points).
fn occupied(p: &Prepared, plot: Rect) -> Vec<(i32, i32)> {
    let (l, t, r, b) = plot;
    let to_px = |(x, y): (f64, f64)| {
        (
            l as f64 + (p.x.to_axis(x) - p.x.lo) / (p.x.hi - p.x.lo) * (r - l) as f64,
            b as f64 - (p.y.to_axis(y) - p.y.lo) / (p.y.hi - p.y.lo) * (b - t) as f64,
        )
    };
    let mut out = Vec::new();
    for d in &p.series {
        let px: Vec<(f64, f64)> = d.series.points.iter().map(|&q| to_px(q)).collect();
        for w in px.windows(2) {
            let (a, c) = (w[0], w[1]);
            let n = ((c.0 - a.0).abs().max((c.1 - a.1).abs()) / 3.0)
                .ceil()
                .max(1.0) as usize;
            for k in 0..n {
                let f = k as f64 / n as f64;
                out.push((
                    (a.0 + (c.0 - a.0) * f) as i32,
                    (a.1 + (c.1 - a.1) * f) as i32,
                ));
            }
        }
        if let Some(&last) = px.last() {
            out.push((last.0 as i32, last.1 as i32));
        }
    }
    out
}

/// The legend's top-left corner inside `plot`, in a corner where no data lies, if there is one.
fn free_corner(p: &Prepared, plot: Rect, size: (i32, i32)) -> Option<(i32, i32)> {
    let (l, t, r, b) = plot;
    let (w, h) = size;
    let inset = 8;
    let corners = [
        (r - inset - w, t + inset),
        (l + inset, t + inset),
        (r - inset - w, b - inset - h),
        (l + inset, b - inset - h),
    ];
    let pts = occupied(p, plot);
    let pad = 6;
    corners.into_iter().find(|&(x, y)| {
        x >= l
            && y >= t
            && !pts.iter().any(|&(px, py)| {
                px >= x - pad && px <= x + w + pad && py >= y - pad && py <= y + h + pad
            })
    })
}

/// Thins a curve to what the pixels show: a point is kept when it moves at least half a
/// pixel from the last one kept (peaks survive; a 250,000-row trajectory becomes a few
/// thousand points).
fn thin(points: &[(f64, f64)], px_per_x: f64, px_per_y: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len().min(4096));
    for (i, &q) in points.iter().enumerate() {
        match out.last() {
            Some(&last)
                if i + 1 < points.len()
                    && ((q.0 - last.0) * px_per_x).abs() < 0.5
                    && ((q.1 - last.1) * px_per_y).abs() < 0.5 => {}
            _ => out.push(q),
        }
    }
    out
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Prepared,
    y_ticks_width: i32,
) -> Fallible<()> {
    let (width, height) = area.dim_in_pixel();
    let (width, height) = (width as i32, height as i32);
    let margin = 10;
    let (_, axis_h) = text_size(area, "Ag", font::AXIS);
    let (_, tick_h) = text_size(area, "0", font::TICK);
    let y_area = y_ticks_width + axis_h + 24;
    let x_area = tick_h + axis_h + 22;
    // The last x tick label is centred on the right edge: leave room for its half.
    let last_x =
        p.x.major
            .last()
            .map_or(0, |t| text_size(area, &t.label, font::TICK).0);
    let margin_right = (last_x / 2 + 6).max(margin + 6);
    let caption_h = text_size(area, &p.panel.title, font::TITLE).1 + 12;
    // The legend.
    let entries: Vec<&Drawn> = p
        .series
        .iter()
        .filter(|d| !d.series.label.is_empty())
        .collect();
    let line_h = text_size(area, "Ag", font::LEGEND).1 + 6;
    let legend_size = (
        entries
            .iter()
            .map(|d| text_size(area, &d.series.label, font::LEGEND).0)
            .max()
            .unwrap_or(0)
            + 56,
        entries.len() as i32 * line_h + 10,
    );
    let estimate = |right_strip: i32| -> Rect {
        (
            margin + y_area,
            margin + caption_h,
            width - right_strip - margin_right,
            height - margin - x_area,
        )
    };
    let inside = entries.is_empty() || free_corner(p, estimate(0), legend_size).is_some();
    let strip = if inside { 0 } else { legend_size.0 + 16 };
    let (chart_area, legend_area) = area.split_horizontally(width - strip);

    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&p.panel.title, text_style(font::TITLE))
        .margin(margin)
        .margin_right(if inside { margin_right } else { 8 })
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(Ticked::of(&p.x), Ticked::of(&p.y))
        .map_err(err)?;
    let label_of = |axis: &Axis, v: f64| -> String {
        axis.major
            .iter()
            .min_by(|a, b| (a.pos - v).abs().total_cmp(&(b.pos - v).abs()))
            .map(|t| t.label.clone())
            .unwrap_or_default()
    };
    let fx = |v: &f64| label_of(&p.x, *v);
    let fy = |v: &f64| label_of(&p.y, *v);
    chart
        .configure_mesh()
        .x_desc(&p.panel.x_label)
        .y_desc(&p.panel.y_label)
        .label_style(text_style(font::TICK))
        .axis_desc_style(text_style(font::AXIS))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.05))
        .draw()
        .map_err(err)?;

    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let plot: Rect = (xr.start, yr.start, xr.end, yr.end);
    let px_per_x = (xr.end - xr.start) as f64 / (p.x.hi - p.x.lo);
    let px_per_y = (yr.end - yr.start) as f64 / (p.y.hi - p.y.lo);
    for d in &p.series {
        let pts: Vec<(f64, f64)> = d
            .series
            .points
            .iter()
            .map(|&(x, y)| (p.x.to_axis(x), p.y.to_axis(y)))
            .collect();
        let c = d.colour;
        match d.series.style {
            Style::Line | Style::LineMarkers => {
                let line = thin(&pts, px_per_x, px_per_y);
                chart
                    .draw_series(LineSeries::new(line, c.stroke_width(2)))
                    .map_err(err)?;
            }
            Style::Dashed | Style::DashedMarkers => {
                let line = thin(&pts, px_per_x, px_per_y);
                chart
                    .draw_series(DashedLineSeries::new(line, 9, 6, c.stroke_width(2)))
                    .map_err(err)?;
            }
            Style::Markers | Style::Reference => {}
        }
        match d.series.style {
            Style::Markers | Style::LineMarkers | Style::DashedMarkers => {
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, 4, c.filled())))
                    .map_err(err)?;
            }
            Style::Reference => {
                chart
                    .draw_series(pts.iter().map(|&q| {
                        EmptyElement::at(q) + Rectangle::new([(-5, -5), (5, 5)], c.stroke_width(2))
                    }))
                    .map_err(err)?;
            }
            _ => {}
        }
    }
    for (x, note) in &p.panel.marks {
        let xa = p.x.to_axis(*x);
        chart
            .draw_series(DashedLineSeries::new(
                [(xa, p.y.lo), (xa, p.y.hi)],
                6,
                4,
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(err)?;
        let px = chart.backend_coord(&(xa, p.y.hi));
        let (w, _) = text_size(area, note, font::NOTE);
        // The note to the right of the mark, or to its left near the right edge.
        let x_note = if px.0 + 6 + w < plot.2 {
            px.0 + 6
        } else {
            px.0 - 6 - w
        };
        let (ax, ay) = chart_area.get_base_pixel();
        chart_area
            .draw_text(note, &text_style(font::NOTE), (x_note - ax, px.1 + 6 - ay))
            .map_err(err)?;
    }

    if entries.is_empty() {
        return Ok(());
    }
    let (base, at) = if inside {
        match free_corner(p, plot, legend_size) {
            Some(c) => (chart_area.clone(), c),
            // The estimate of the layout said a corner is free but the drawn one has none
            // (rare): the top right corner.
            None => (chart_area.clone(), (plot.2 - 8 - legend_size.0, plot.1 + 8)),
        }
    } else {
        let at = (legend_area.get_base_pixel().0 + 4, plot.1);
        (legend_area.clone(), at)
    };
    let (bx, by) = base.get_base_pixel();
    let (x0, y0) = (at.0 - bx, at.1 - by);
    base.draw(&Rectangle::new(
        [(x0, y0), (x0 + legend_size.0, y0 + legend_size.1)],
        WHITE.filled(),
    ))
    .map_err(err)?;
    base.draw(&Rectangle::new(
        [(x0, y0), (x0 + legend_size.0, y0 + legend_size.1)],
        BLACK.mix(0.5).stroke_width(1),
    ))
    .map_err(err)?;
    for (i, d) in entries.iter().enumerate() {
        let y = y0 + 5 + i as i32 * line_h + line_h / 2;
        let (a, b) = ((x0 + 8, y), (x0 + 40, y));
        let c = d.colour;
        match d.series.style {
            Style::Line | Style::LineMarkers => base
                .draw(&PathElement::new(vec![a, b], c.stroke_width(2)))
                .map_err(err)?,
            Style::Dashed | Style::DashedMarkers => base
                .draw(&DashedPathElement::new(vec![a, b], 7, 4, c.stroke_width(2)))
                .map_err(err)?,
            _ => {}
        }
        match d.series.style {
            Style::Markers | Style::LineMarkers | Style::DashedMarkers => base
                .draw(&Circle::new((x0 + 24, y), 4, c.filled()))
                .map_err(err)?,
            Style::Reference => base
                .draw(&Rectangle::new(
                    [(x0 + 19, y - 5), (x0 + 29, y + 5)],
                    c.stroke_width(2),
                ))
                .map_err(err)?,
            _ => {}
        }
        let style = text_style(font::LEGEND).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ));
        base.draw_text(&d.series.label, &style, (x0 + 48, y))
            .map_err(err)?;
    }
    Ok(())
}
