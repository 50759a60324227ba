//! Figures for papers: each figure is written twice, as PNG (plotters' bitmap backend, with an
//! embedded DejaVu Sans font, so no system font or Python is needed) and as SVG.
//!
//! A figure is [`Panel`]s stacked vertically. The writer ([`figure`]) takes care of what a
//! reader of a paper expects:
//! - tick labels formatted for their range ([`ticks`]): `10000`, `35.2`, `10⁻⁵`;
//! - axis areas sized to their widest tick label, so nothing is clipped;
//! - one colour per quantity in every panel ([`Series::quantity`]);
//! - a series that coincides with an earlier one in its panel is drawn dashed over it and its
//!   legend label says so;
//! - the legend in a corner free of data, or beside the plot when no corner is free;
//! - markers for sweep points, vertical marks for events ([`Panel::mark`]).
//!
//! The figures of the commands: [`mission::plot_mission`] (`aem mission`),
//! [`trajectory::plot_trajectory`] (`aem simulate`), [`campaign::plot_sweep`] (`aem sweep`),
//! [`campaign::plot_histogram`] (`aem montecarlo`).

use std::path::{Path, PathBuf};

pub mod campaign;
mod draw;
pub mod mission;
pub mod ticks;
pub mod trajectory;

pub use campaign::{plot_histogram, plot_sweep};
pub use mission::plot_mission;
pub use trajectory::plot_trajectory;

/// Font sizes [px] of the parts of a figure (the SVG files carry them as `font-size`, divided
/// by plotters' 1.24, which is how a test tells axis labels from tick labels).
pub mod font {
    pub const TITLE: u32 = 22;
    pub const AXIS: u32 = 17;
    pub const TICK: u32 = 15;
    pub const LEGEND: u32 = 14;
    pub const NOTE: u32 = 13;
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    /// A line in dashes (e.g. over a solid series it coincides with).
    Dashed,
    /// Filled circles at the points, no line.
    Markers,
    /// A line through circles (sweep results).
    LineMarkers,
    /// A dashed line through circles (a sweep curve on an earlier one).
    DashedMarkers,
    /// Open squares, no line (reference values, e.g. the paper's).
    Reference,
}

impl Style {
    /// Whether the points are drawn as markers.
    pub fn has_markers(self) -> bool {
        !matches!(self, Style::Line | Style::Dashed)
    }
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label; empty: the series has no legend entry.
    pub label: String,
    /// What the series shows, which picks its colour (the same in every panel); by default the
    /// label.
    pub quantity: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        let label = label.into();
        Series {
            quantity: label.clone(),
            label,
            points,
            style: Style::Line,
        }
    }
    /// Sets the quantity that picks the colour.
    pub fn quantity(mut self, q: &str) -> Series {
        self.quantity = q.to_string();
        self
    }
    pub fn style(mut self, style: Style) -> Series {
        self.style = style;
        self
    }
}

/// One panel of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub log_x: bool,
    pub log_y: bool,
    /// Whole-number ticks on y (counts).
    pub integer_y: bool,
    /// Vertical marks at x with a note (events: a brown-out, the band).
    pub marks: Vec<(f64, String)>,
}

impl Panel {
    pub fn new(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Panel {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            log_x: false,
            log_y: false,
            integer_y: false,
            marks: vec![],
        }
    }
    pub fn log_x(mut self) -> Panel {
        self.log_x = true;
        self
    }
    pub fn log_y(mut self) -> Panel {
        self.log_y = true;
        self
    }
    pub fn integer_y(mut self) -> Panel {
        self.integer_y = true;
        self
    }
    /// A vertical mark at `x` with a note.
    pub fn mark(mut self, x: f64, note: impl Into<String>) -> Panel {
        self.marks.push((x, note.into()));
        self
    }
}

/// A figure that could not be drawn or written: the file and why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {reason}", path.display())]
pub struct PlotError {
    pub path: PathBuf,
    pub reason: String,
}

/// Width of a figure and height of one panel [px].
pub const WIDTH: u32 = 1000;
pub const PANEL_HEIGHT: u32 = 380;

/// Draws panels stacked vertically into `path` with the extension `.png` and the same figure
/// into `.svg`; returns both paths (PNG first).
pub fn figure(path: &Path, panels: &[Panel]) -> Result<Vec<PathBuf>, PlotError> {
    let png = path.with_extension("png");
    let svg = path.with_extension("svg");
    let size = (WIDTH, PANEL_HEIGHT * panels.len().max(1) as u32);
    let panels = draw::prepare(panels);
    let failed = |p: &Path, e: String| PlotError {
        path: p.to_path_buf(),
        reason: e,
    };
    draw::render(plotters::prelude::BitMapBackend::new(&png, size), &panels)
        .map_err(|e| failed(&png, e))?;
    draw::render(plotters::prelude::SVGBackend::new(&svg, size), &panels)
        .map_err(|e| failed(&svg, e))?;
    Ok(vec![png, svg])
}

/// Pairs two columns into points.
pub fn zip(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_png_and_an_svg_with_linear_and_log_panels() {
        let dir = std::env::temp_dir().join(format!("aem-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let pts: Vec<(f64, f64)> = (1..100).map(|i| (i as f64, (i as f64).powi(2))).collect();
        let written = figure(
            &dir.join("t.png"),
            &[
                Panel::new(
                    "squares",
                    "x [m]",
                    "y [m²]",
                    vec![Series::new("x²", pts.clone())],
                ),
                Panel::new("log", "x [m]", "y [m²]", vec![Series::new("x²", pts)])
                    .log_y()
                    .log_x(),
            ],
        )
        .unwrap();
        assert_eq!(written, [dir.join("t.png"), dir.join("t.svg")]);
        let bytes = std::fs::read(&written[0]).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(bytes.len() > 5_000);
        let svg = std::fs::read_to_string(&written[1]).unwrap();
        for label in ["10⁴", "10⁰", "10000", "x [m]", "y [m²]", "squares"] {
            assert!(
                svg.contains(&format!(">\n{label}\n</text>")),
                "{label} missing"
            );
        }
    }

    #[test]
    fn the_legend_goes_beside_the_plot_when_no_corner_is_free() {
        let dir = std::env::temp_dir().join(format!("aem-plot-legend-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A zigzag from bottom to top a hundred times: data in every corner.
        let pts: Vec<(f64, f64)> = (0..=200).map(|i| (i as f64, (i % 2) as f64)).collect();
        let flat: Vec<(f64, f64)> = (0..=200).map(|i| (i as f64, 0.5)).collect();
        let panel = |title: &str, series| Panel::new(title, "x [m]", "y [m]", series);
        let written = figure(
            &dir.join("legend.png"),
            &[
                panel(
                    "full",
                    vec![
                        Series::new("zigzag", pts),
                        Series::new("level", flat.clone()),
                    ],
                ),
                panel("free", vec![Series::new("level", flat)]),
            ],
        )
        .unwrap();
        let svg = std::fs::read_to_string(&written[1]).unwrap();
        let x_of = |label: &str| -> Vec<i32> {
            svg.match_indices(&format!(">\n{label}\n</text>"))
                .map(|(i, _)| {
                    let tag = &svg[svg[..i].rfind("<text").unwrap()..i];
                    let x = &tag[tag.find(" x=\"").unwrap() + 4..];
                    x[..x.find('"').unwrap()].parse().unwrap()
                })
                .collect()
        };
        // Beside the plot (the strip at the right) when the data fill it; inside, in the top
        // right corner, when that corner is free.
        let zigzag = x_of("zigzag");
        assert_eq!(zigzag.len(), 1);
        assert!(zigzag[0] > 850, "{zigzag:?}");
        let level = x_of("level");
        assert_eq!(level.len(), 2);
        assert!(
            level[0] > 850 && level[1] > 800 && level[1] < 950,
            "{level:?}"
        );
    }
}
