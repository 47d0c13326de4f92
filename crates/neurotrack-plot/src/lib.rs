//! A small multi-panel figure API over [`plotters`], rendering to SVG and PNG.
//!
//! The crate takes plain data (no dependency on the rest of neurotrack): a [`Figure`]
//! is a grid of [`Panel`]s, each holding [`Series`] of `(x, y)` samples plus optional
//! horizontal reference lines (e.g. a barrier bound). Text is rendered with an
//! embedded copy of DejaVu Sans, so no system fonts are needed: PNG text is drawn with
//! `ab_glyph` by this crate (plotters' own text path misplaces glyphs, see `text.rs`), and SVG
//! text names the family `DejaVu Sans`. Legends sit outside the plotting area by default.
//!
//! Long series are decimated for drawing with a min/max-per-bucket scheme
//! ([`decimate`]) so that chattering envelopes survive; non-finite samples break
//! the line instead of failing, and values `<= 0` are ignored on log-scale panels.
//!
//! ```
//! use neurotrack_plot::{colors, Figure, LineStyle, Panel, Series};
//!
//! let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
//! let e: Vec<f64> = t.iter().map(|t| (-t).exp()).collect();
//! let fig = Figure::new("Tracking error", 800, 400).panel(
//!     Panel::new("Norm of the error")
//!         .labels("t [s]", "|e|")
//!         .log_y()
//!         .series(Series::new("DNN + ISMC", t, e).color(colors::RED).style(LineStyle::Solid)),
//! );
//! let svg = neurotrack_plot::render_svg(&fig).unwrap();
//! assert!(svg.contains("DNN + ISMC"));
//! ```

#![warn(missing_docs)]

mod decimate;
mod font;
mod render;
mod text;

pub use decimate::{decimate, MIN_DECIMATION_POINTS};
pub use font::{ensure_font_registered, FONT_BYTES, FONT_FAMILY, FONT_LICENSE};
pub use render::{PanelLayout, PixelRect};

/// Default per-series point budget used when drawing (see [`decimate`]).
pub const DEFAULT_MAX_POINTS: usize = 3000;

/// Errors produced while rendering or writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure description is unusable (zero size, too many panels for the grid, ...).
    #[error("invalid figure: {0}")]
    InvalidFigure(String),
    /// The embedded font could not be registered with plotters.
    #[error("font registration failed: {0}")]
    Font(String),
    /// plotters reported a drawing error.
    #[error("rendering failed: {0}")]
    Render(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    /// Writing the output files failed.
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// An opaque 8-bit RGB color.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// Named colors, matching the wording of the paper's captions ("solid red line",
/// "dotted blue line", "black dotted line") plus a few distinct extras.
pub mod colors {
    use super::Rgb;

    /// Pure-ish red (paper: DNN / ISMC trajectories, desired trajectory).
    pub const RED: Rgb = Rgb(214, 39, 40);
    /// Blue (paper: real trajectories, control compensated with DNN + ISMC).
    pub const BLUE: Rgb = Rgb(31, 119, 180);
    /// Black (paper: controller (30)).
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// Green.
    pub const GREEN: Rgb = Rgb(44, 160, 44);
    /// Orange.
    pub const ORANGE: Rgb = Rgb(255, 127, 14);
    /// Purple.
    pub const PURPLE: Rgb = Rgb(148, 103, 189);
    /// Brown.
    pub const BROWN: Rgb = Rgb(140, 86, 75);
    /// Magenta / pink.
    pub const MAGENTA: Rgb = Rgb(227, 119, 194);
    /// Medium gray.
    pub const GRAY: Rgb = Rgb(127, 127, 127);
    /// Teal / cyan.
    pub const TEAL: Rgb = Rgb(23, 190, 207);
    /// A palette of distinct colors for automatic assignment.
    pub const PALETTE: [Rgb; 9] = [
        RED, BLUE, BLACK, GREEN, ORANGE, PURPLE, BROWN, MAGENTA, TEAL,
    ];
}

/// Stroke pattern of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LineStyle {
    /// Continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LegendPos {
    /// In rows between the panel's title and its plotting area (default): it never covers data.
    #[default]
    Outside,
    /// Upper right corner, inside the plotting area (may cover data).
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Lower left corner.
    LowerLeft,
    /// No legend.
    None,
}

/// One named curve: samples `(x[i], y[i])` for `i < min(x.len(), y.len())`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Line color.
    pub color: Rgb,
    /// Line pattern.
    pub style: LineStyle,
    /// Line width in pixels (0 is drawn as 1).
    pub width: u32,
}

impl Series {
    /// A solid black series of width 2.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            color: colors::BLACK,
            style: LineStyle::Solid,
            width: 2,
        }
    }

    /// Sets the color.
    pub fn color(mut self, color: Rgb) -> Self {
        self.color = color;
        self
    }

    /// Sets the line pattern.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }

    /// Shorthand for `.style(LineStyle::Dashed)`.
    pub fn dashed(self) -> Self {
        self.style(LineStyle::Dashed)
    }

    /// Shorthand for `.style(LineStyle::Dotted)`.
    pub fn dotted(self) -> Self {
        self.style(LineStyle::Dotted)
    }

    /// Sets the line width in pixels.
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }
}

/// One chart of a figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title drawn above the chart (empty: none).
    pub title: String,
    /// X axis description.
    pub x_label: String,
    /// Y axis description.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Logarithmic Y axis; samples with `y <= 0` are skipped.
    pub y_log: bool,
    /// Horizontal reference lines `(y, legend label, color)`, drawn dashed.
    pub hlines: Vec<(f64, String, Rgb)>,
    /// Vertical markers `(x, legend label, color)`, drawn dashed (e.g. the time a run stopped).
    pub vlines: Vec<(f64, String, Rgb)>,
    /// Same scale on both axes (for X-Y trajectory plots); ignored when `y_log`.
    /// Explicit ranges are widened, never narrowed, to achieve it.
    pub equal_aspect: bool,
    /// Fixed X range (otherwise: data extent). Points outside are clipped.
    pub x_range: Option<(f64, f64)>,
    /// Fixed Y range (otherwise: data extent plus 5 % padding). Points outside are clipped.
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPos,
}

impl Panel {
    /// An empty panel with the given title.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    /// Sets both axis descriptions.
    pub fn labels(mut self, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self
    }

    /// Adds a series.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Uses a logarithmic Y axis.
    pub fn log_y(mut self) -> Self {
        self.y_log = true;
        self
    }

    /// Uses the same scale on both axes.
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Adds a horizontal reference line (e.g. a barrier bound).
    pub fn hline(mut self, y: f64, label: impl Into<String>, color: Rgb) -> Self {
        self.hlines.push((y, label.into(), color));
        self
    }

    /// Adds a vertical marker (e.g. "barrier crossed at t = 0.31 s").
    pub fn vline(mut self, x: f64, label: impl Into<String>, color: Rgb) -> Self {
        self.vlines.push((x, label.into(), color));
        self
    }

    /// Fixes the X range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the Y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Sets the legend placement.
    pub fn legend(mut self, pos: LegendPos) -> Self {
        self.legend = pos;
        self
    }
}

/// A grid of panels with an optional overall title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Overall title (empty: none).
    pub title: String,
    /// Panels, laid out row-major.
    pub panels: Vec<Panel>,
    /// Grid rows; 0 means "as many as needed".
    pub rows: usize,
    /// Grid columns; 0 means 1 (or, with `rows` set, as many as needed).
    pub cols: usize,
    /// Width in pixels (also the SVG user-unit width).
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Per-series point budget for drawing (see [`decimate`]).
    pub max_points: usize,
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            panels: Vec::new(),
            rows: 0,
            cols: 0,
            width: 1200,
            height: 800,
            max_points: DEFAULT_MAX_POINTS,
        }
    }
}

impl Figure {
    /// An empty figure of the given pixel size (grid chosen automatically: one column).
    pub fn new(title: impl Into<String>, width: u32, height: u32) -> Self {
        Self {
            title: title.into(),
            width,
            height,
            ..Self::default()
        }
    }

    /// Sets the grid shape.
    pub fn grid(mut self, rows: usize, cols: usize) -> Self {
        self.rows = rows;
        self.cols = cols;
        self
    }

    /// Adds a panel.
    pub fn panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Sets the per-series drawing budget.
    pub fn max_points(mut self, max_points: usize) -> Self {
        self.max_points = max_points;
        self
    }

    /// The `(rows, cols)` grid actually used, resolving zeros.
    pub fn grid_shape(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        match (self.rows, self.cols) {
            (0, 0) => (n, 1),
            (0, c) => (n.div_ceil(c), c),
            (r, 0) => (r, n.div_ceil(r)),
            (r, c) => (r, c),
        }
    }
}

/// Renders the figure as a standalone SVG document.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    render::svg(fig)
}

/// Renders the figure as PNG bytes (8-bit RGB, `fig.width` x `fig.height`).
pub fn render_png(fig: &Figure) -> Result<Vec<u8>, PlotError> {
    render::png(fig)
}

/// Renders the figure as PNG bytes and returns where each panel's plotting area and legend were
/// drawn (for tests of the layout on the rendered image).
pub fn render_png_with_layout(fig: &Figure) -> Result<(Vec<u8>, Vec<PanelLayout>), PlotError> {
    render::png_with_layout(fig)
}

/// Strips the XML declaration (`<?xml ...?>`), any `<!DOCTYPE ...>` and leading
/// whitespace/comments before the root element, so the SVG can be inlined in HTML.
pub fn svg_for_inline(svg: &str) -> String {
    let mut s = svg.trim_start();
    loop {
        let end = if s.starts_with("<?") {
            s.find("?>").map(|i| i + 2)
        } else if s.starts_with("<!--") {
            s.find("-->").map(|i| i + 3)
        } else if s.starts_with("<!") {
            s.find('>').map(|i| i + 1)
        } else {
            None
        };
        match end {
            Some(e) => s = s[e..].trim_start(),
            None => break,
        }
    }
    s.to_string()
}
