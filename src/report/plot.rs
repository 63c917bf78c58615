//! Figures (PNG, SVG) for the paper's plots, drawn from plain data.
//!
//! A [`Plot`] is a set of [`Series`] (lines, markers, error bars) with optional reference
//! lines ([`Plot::vlines`], [`Plot::hlines`]), shaded bands, power-law guides ([`PowerLaw`])
//! and one zoomed inset. [`write_plot`] draws one plot, [`write_panels`] a grid of them
//! (the paper's `g(r)` panels, one per `Gamma_s`). Each call writes `stem.png` and
//! `stem.svg`, each atomically: the figure is rendered in memory, written to a temporary file
//! in the target directory and renamed over the target, so a killed run leaves either the
//! old figure or the new one, never a truncated file.
//!
//! Data rules (nothing here panics on bad numbers):
//! * points with a NaN or infinite coordinate are skipped silently;
//! * on a logarithmic axis, points with a non-positive coordinate are skipped silently;
//! * an error bar whose value is not finite is not drawn; on a log axis a bar reaching below
//!   zero is cut at the bottom of the axis;
//! * an empty plot (or one whose points were all skipped) is drawn with axes on a default
//!   range; a single point gets a range around it;
//! * lines are clipped to the axis ranges and markers outside them are left out (ranges
//!   are fitted to the data unless [`Plot::x_range`] / [`Plot::y_range`] fix them);
//! * `x` and `y` (and `yerr`, when given) of a series must have the same length, otherwise
//!   the call fails with [`FigureError::Data`] naming the file and the series.
//!
//! Text. PNG text is rasterised from a TrueType font read at run time (none is shipped):
//! the file named by the environment variable `WETJAM_FONT` if set (and only that one),
//! otherwise the first loadable of common system fonts ([`FONT_CANDIDATES`], DejaVu Sans
//! first; on Debian the package `fonts-dejavu-core`). If no font can be loaded the PNG is still drawn, without
//! any text, and a one-line warning is printed to standard error once; [`font`] tells which
//! font is in use. SVG files never need a font: text is written as `<text>` elements (when
//! no font is loaded, label sizes for the layout are estimated).

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// Size in pixels of one plot (and of one panel of [`write_panels`]).
pub const PLOT_SIZE: (u32, u32) = (800, 600);
/// Height in pixels of the title strip above a grid of panels.
const PANELS_TITLE_HEIGHT: u32 = 50;

/// Fonts tried in order when `WETJAM_FONT` is not set.
pub const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/freefont/FreeSans.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "/Library/Fonts/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// Failure to write a figure. Every variant names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: drawing failed: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    #[error("{}: PNG encoding failed: {source}", path.display())]
    Encode {
        path: PathBuf,
        source: png::EncodingError,
    },
    #[error("{}: series {series:?}: {what}", path.display())]
    Data {
        path: PathBuf,
        series: String,
        what: String,
    },
    #[error("{}: no panels to draw", path.display())]
    NoPanels { path: PathBuf },
}

/// A colour, 8 bits per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub const RED: Rgb = Rgb(214, 39, 40);
    pub const BLUE: Rgb = Rgb(31, 119, 180);
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    pub const GREY: Rgb = Rgb(110, 110, 110);

    fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// Colours given in turn to series without [`Series::color`] (matplotlib's "tab10").
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    #[default]
    Line,
    Markers,
    LineMarkers,
    /// A dashed line.
    Dashed,
}

/// Marker shape (the paper tells `Gamma_s` apart by circles, squares and triangles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Marker {
    #[default]
    Circle,
    Square,
    Triangle,
}

/// One data series. Build with [`Series::line`] or [`Series::markers`] and the `with_*`
/// methods, or fill the fields directly.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Symmetric vertical error bars, one per point.
    pub yerr: Option<Vec<f64>>,
    pub style: SeriesStyle,
    pub marker: Marker,
    /// Open (hollow) markers, e.g. for inflection points; filled otherwise.
    pub open: bool,
    /// `None`: the next colour of [`PALETTE`].
    pub color: Option<Rgb>,
    /// Line width in pixels; `None`: 2.
    pub line_width: Option<f64>,
}

impl Series {
    /// A solid line through the points.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            ..Default::default()
        }
    }

    /// Filled circle markers at the points.
    pub fn markers(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            style: SeriesStyle::Markers,
            ..Series::line(label, x, y)
        }
    }

    /// Builds a series from `(x, y)` pairs.
    pub fn from_pairs(label: impl Into<String>, points: &[(f64, f64)], style: SeriesStyle) -> Self {
        Series {
            style,
            ..Series::line(
                label,
                points.iter().map(|p| p.0).collect(),
                points.iter().map(|p| p.1).collect(),
            )
        }
    }

    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }
    pub fn with_marker(mut self, marker: Marker) -> Self {
        self.marker = marker;
        self
    }
    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = Some(color);
        self
    }
    pub fn with_line_width(mut self, width: f64) -> Self {
        self.line_width = Some(width);
        self
    }
    pub fn with_yerr(mut self, yerr: Vec<f64>) -> Self {
        self.yerr = Some(yerr);
        self
    }
    /// Hollow markers.
    pub fn open(mut self) -> Self {
        self.open = true;
        self
    }
}

/// A dashed reference line `y = anchor.1 * (x / anchor.0)^exponent` drawn for `x` in
/// `x_span`, e.g. `G ∝ P^(1/2)`. A straight line of slope `exponent` on log–log axes.
#[derive(Debug, Clone)]
pub struct PowerLaw {
    pub label: String,
    pub exponent: f64,
    /// A point the line passes through.
    pub anchor: (f64, f64),
    pub x_span: (f64, f64),
}

/// A vertical shaded band `from <= x <= to`, e.g. the regions of positive and negative
/// static force under `g(r)`.
#[derive(Debug, Clone)]
pub struct Band {
    pub from: f64,
    pub to: f64,
    pub color: Rgb,
    /// Legend text; empty for none.
    pub label: String,
}

/// Corner of the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corner {
    #[default]
    UpperLeft,
    UpperRight,
    LowerLeft,
    LowerRight,
}

/// A smaller plot drawn inside a corner of the main one (e.g. a zoom near `phi_c`).
#[derive(Debug, Clone)]
pub struct Inset {
    pub plot: Plot,
    pub corner: Corner,
    /// Width and height as fractions of the main plotting area, each clamped to `0.2..=0.7`.
    pub size: (f64, f64),
}

/// One plot: axes, series and decorations.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    /// Dashed vertical lines at `x` with a label at the top, e.g. `r = d`, `r = d - delta_0`.
    pub vlines: Vec<(f64, String)>,
    /// Dashed horizontal lines at `y` with a label at the right, e.g. `P = 0`.
    pub hlines: Vec<(f64, String)>,
    pub bands: Vec<Band>,
    pub guides: Vec<PowerLaw>,
    /// Fixed axis ranges; `None`: fitted to the data (and to the reference lines). With a fixed
    /// `x_range` the `y` range is fitted to the points inside it.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Where the legend goes; `None` draws no legend.
    pub legend: Option<Corner>,
    pub inset: Option<Box<Inset>>,
}

impl Plot {
    /// An empty plot with a legend in the upper right corner.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            legend: Some(Corner::UpperRight),
            ..Default::default()
        }
    }
}

/// The font used for PNG text, if one could be loaded (see the module documentation).
pub fn font() -> Option<&'static Path> {
    static FONT: OnceLock<Option<PathBuf>> = OnceLock::new();
    FONT.get_or_init(|| {
        // An explicit choice is not second-guessed: if it cannot be loaded, no text.
        let found = match std::env::var_os("WETJAM_FONT") {
            Some(p) => Some(PathBuf::from(p)).filter(|p| register(p)),
            None => FONT_CANDIDATES
                .iter()
                .map(PathBuf::from)
                .find(|p| register(p)),
        };
        if found.is_none() {
            eprintln!(
                "wetjam: no TrueType font loaded (WETJAM_FONT, or fonts-dejavu-core on Debian); \
                 PNG figures are drawn without text"
            );
        }
        found
    })
    .as_deref()
}

fn register(path: &Path) -> bool {
    let Ok(bytes) = std::fs::read(path) else {
        return false;
    };
    // The font table keeps `'static` references; a font is loaded at most once per process.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
}

/// Draws `plot` and writes `stem.png` and `stem.svg` (the suffix is appended to `stem`, so
/// `figs/g_r.phi0.64` works). Creates the directory if needed. Returns the two paths.
pub fn write_plot(plot: &Plot, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    write_panels_sized(std::slice::from_ref(plot), 1, stem, "", PLOT_SIZE)
}

/// Draws `panels` in a grid of `cols` columns (clamped to `1..=panels.len()`), each panel
/// [`PLOT_SIZE`], under the common `title` (none if empty), and writes `stem.png` and
/// `stem.svg`.
pub fn write_panels(
    panels: &[Plot],
    cols: usize,
    stem: &Path,
    title: &str,
) -> Result<Vec<PathBuf>, FigureError> {
    write_panels_sized(panels, cols, stem, title, PLOT_SIZE)
}

fn write_panels_sized(
    panels: &[Plot],
    cols: usize,
    stem: &Path,
    title: &str,
    panel: (u32, u32),
) -> Result<Vec<PathBuf>, FigureError> {
    let png_path = with_suffix(stem, "png");
    let svg_path = with_suffix(stem, "svg");
    if panels.is_empty() {
        return Err(FigureError::NoPanels { path: png_path });
    }
    for p in panels {
        check(p, &png_path)?;
    }
    let cols = cols.clamp(1, panels.len());
    let rows = panels.len().div_ceil(cols);
    let title_h = if title.is_empty() {
        0
    } else {
        PANELS_TITLE_HEIGHT
    };
    let size = (panel.0 * cols as u32, panel.1 * rows as u32 + title_h);
    let grid = Grid {
        panels,
        rows,
        cols,
        title,
        title_h,
    };

    let has_font = font().is_some();
    let mut rgb = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let backend = TextGuard {
            inner: BitMapBackend::with_buffer(&mut rgb, size),
            skip_text: !has_font,
        };
        grid.draw(backend).map_err(|message| FigureError::Draw {
            path: png_path.clone(),
            message,
        })?;
    }
    let png_bytes = encode_png(&rgb, size).map_err(|source| FigureError::Encode {
        path: png_path.clone(),
        source,
    })?;

    let mut svg = String::new();
    {
        let backend = TextGuard {
            inner: SVGBackend::with_string(&mut svg, size),
            skip_text: false,
        };
        grid.draw(backend).map_err(|message| FigureError::Draw {
            path: svg_path.clone(),
            message,
        })?;
    }

    write_atomic(&png_path, &png_bytes)?;
    write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png_path, svg_path])
}

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn check(plot: &Plot, path: &Path) -> Result<(), FigureError> {
    let all = plot
        .series
        .iter()
        .chain(plot.inset.iter().flat_map(|i| i.plot.series.iter()));
    for s in all {
        let bad = |what: String| FigureError::Data {
            path: path.to_path_buf(),
            series: s.label.clone(),
            what,
        };
        if s.x.len() != s.y.len() {
            return Err(bad(format!(
                "{} x values but {} y values",
                s.x.len(),
                s.y.len()
            )));
        }
        if let Some(e) = &s.yerr {
            if e.len() != s.y.len() {
                return Err(bad(format!(
                    "{} error bars for {} points",
                    e.len(),
                    s.y.len()
                )));
            }
        }
    }
    Ok(())
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    let io = |source| FigureError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(io)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Drawing

struct Grid<'a> {
    panels: &'a [Plot],
    rows: usize,
    cols: usize,
    title: &'a str,
    title_h: u32,
}

impl Grid<'_> {
    fn draw<DB: DrawingBackend>(&self, backend: DB) -> Result<(), String> {
        let root = backend.into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            let (top, body) = root.split_vertically(self.title_h);
            let (w, h) = top.dim_in_pixel();
            top.draw_text(
                self.title,
                &font_style(26.0).pos(Pos::new(HPos::Center, VPos::Center)),
                (w as i32 / 2, h as i32 / 2),
            )
            .map_err(|e| e.to_string())?;
            body
        };
        let cells = body.split_evenly((self.rows, self.cols));
        for (plot, cell) in self.panels.iter().zip(cells.iter()) {
            draw_plot(cell, plot, 1.0).map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn font_style(size: f64) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

/// Axis ranges in data units, with whether each axis is logarithmic.
fn draw_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot: &Plot,
    scale: f64,
) -> DrawResult<DB> {
    let (x0, x1) = x_range(plot);
    let (y0, y1) = y_range(plot, (x0, x1));
    match (plot.log_x, plot.log_y) {
        (false, false) => draw_chart(area, plot, scale, lin(x0, x1), lin(y0, y1)),
        (true, false) => draw_chart(area, plot, scale, log(x0, x1), lin(y0, y1)),
        (false, true) => draw_chart(area, plot, scale, lin(x0, x1), log(y0, y1)),
        (true, true) => draw_chart(area, plot, scale, log(x0, x1), log(y0, y1)),
    }
}

fn lin(a: f64, b: f64) -> RangedCoordf64 {
    (a..b).into()
}

fn log(a: f64, b: f64) -> LogCoord<f64> {
    (a..b).log_scale().into()
}

/// Finite points of a series usable on the given axes, with their error bar (if any).
fn points(s: &Series, log_x: bool, log_y: bool) -> Vec<(f64, f64, Option<f64>)> {
    let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    (0..s.x.len().min(s.y.len()))
        .filter(|&i| ok(s.x[i], log_x) && ok(s.y[i], log_y))
        .map(|i| {
            let e = s
                .yerr
                .as_ref()
                .and_then(|e| e.get(i).copied())
                .filter(|e| e.is_finite());
            (s.x[i], s.y[i], e.map(f64::abs))
        })
        .collect()
}

fn usable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

fn fixed(r: Option<(f64, f64)>, log: bool) -> Option<(f64, f64)> {
    let (a, b) = r?;
    (usable(a, log) && usable(b, log) && a != b).then(|| (a.min(b), a.max(b)))
}

fn x_range(plot: &Plot) -> (f64, f64) {
    if let Some(r) = fixed(plot.x_range, plot.log_x) {
        return r;
    }
    let mut xs: Vec<f64> = plot
        .series
        .iter()
        .flat_map(|s| points(s, plot.log_x, plot.log_y))
        .map(|p| p.0)
        .collect();
    xs.extend(
        plot.vlines
            .iter()
            .map(|v| v.0)
            .filter(|&v| usable(v, plot.log_x)),
    );
    fit(xs.into_iter(), plot.log_x)
}

fn y_range(plot: &Plot, (x0, x1): (f64, f64)) -> (f64, f64) {
    if let Some(r) = fixed(plot.y_range, plot.log_y) {
        return r;
    }
    let inside = |x: f64| plot.x_range.is_none() || (x0..=x1).contains(&x);
    let mut ys = Vec::new();
    for s in &plot.series {
        for (x, y, e) in points(s, plot.log_x, plot.log_y) {
            if inside(x) {
                ys.push(y);
                if let Some(e) = e {
                    ys.push(y + e);
                    if !plot.log_y || y - e > 0.0 {
                        ys.push(y - e);
                    }
                }
            }
        }
    }
    ys.extend(
        plot.hlines
            .iter()
            .map(|h| h.0)
            .filter(|&v| usable(v, plot.log_y)),
    );
    fit(ys.into_iter(), plot.log_y)
}

/// A padded range covering `values`; on a log axis, widened to whole decades when it would
/// hold no power of ten, so that the axis always carries labelled ticks.
fn fit(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if log {
        if !(lo.is_finite() && hi.is_finite()) {
            return (1.0, 10.0);
        }
        let (a, b) = (lo.log10(), hi.log10());
        let pad = 0.05 * (b - a).max(1.0);
        let (mut a, mut b) = (a - pad, b + pad);
        if b.floor() < a.ceil() {
            // No power of ten inside: widen to the enclosing decades.
            (a, b) = (a.floor(), b.ceil());
        }
        // A hair wider, so that rounding never drops the end ticks.
        return (10f64.powf(a) * (1.0 - 1e-9), 10f64.powf(b) * (1.0 + 1e-9));
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    lo -= pad;
    hi += pad;
    (lo, hi)
}

/// Tick label on a log axis: powers of ten as `10⁻³` (but `1`, `10`, `100`), others
/// compactly.
fn log_tick(v: &f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() < 1e-6 {
        let e = e.round() as i32;
        if (0..=2).contains(&e) {
            return compact(10f64.powi(e));
        }
        return format!("10{}", superscript(e));
    }
    compact(*v)
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

fn compact(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e5).contains(&v.abs()) {
        return sci(v);
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "0" || s == "-0" {
        // Too small for six decimals.
        return format!("{v:.0e}");
    }
    s.to_string()
}

/// Tick label on a linear axis, with just enough decimals for the tick spacing.
fn lin_tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        return "0".into();
    }
    if span > 0.0 && !(1e-3..1e6).contains(&span) {
        return sci(v);
    }
    let step = span / 8.0;
    let digits = if step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 8.0) as usize + 1
    } else {
        2
    };
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// `-6e-4`, `2.5e-4`: three significant digits at most, trailing zeros dropped.
fn sci(v: f64) -> String {
    let s = format!("{v:.2e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let m = if m.contains('.') {
                m.trim_end_matches('0').trim_end_matches('.')
            } else {
                m
            };
            format!("{m}e{e}")
        }
        None => s,
    }
}

fn draw_chart<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    plot: &Plot,
    scale: f64,
    xc: X,
    yc: Y,
) -> DrawResult<DB>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let px = |v: f64| (v * scale).round().max(1.0) as u32;
    let fsz = |v: f64| v * scale;
    let (xr, yr) = (xc.range(), yc.range());
    let (x_span, y_span) = (xr.end - xr.start, yr.end - yr.start);
    let (x_lo, y_lo, y_hi) = (xr.start, yr.start, yr.end);
    // Tick counts from the room available, so that labels do not collide.
    let (aw, ah) = area.dim_in_pixel();
    let (n_x, n_y) = (
        ((aw as f64 / scale) / 110.0).max(3.0) as usize,
        ((ah as f64 / scale) / 70.0).max(3.0) as usize,
    );

    let mut builder = ChartBuilder::on(area);
    builder
        .margin(px(12.0))
        .x_label_area_size(px(if plot.x_label.is_empty() { 34.0 } else { 56.0 }))
        .y_label_area_size(px(if plot.y_label.is_empty() { 60.0 } else { 84.0 }));
    if !plot.title.is_empty() {
        builder.caption(&plot.title, font_style(fsz(22.0)));
    }
    let mut chart = builder.build_cartesian_2d(xc, yc)?;

    {
        let xf = move |v: &f64| {
            if plot.log_x {
                log_tick(v)
            } else {
                lin_tick(*v, x_span)
            }
        };
        let yf = move |v: &f64| {
            if plot.log_y {
                log_tick(v)
            } else {
                lin_tick(*v, y_span)
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(plot.x_label.as_str())
            .y_desc(plot.y_label.as_str())
            .x_labels(n_x)
            .y_labels(n_y)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(font_style(fsz(15.0)))
            .axis_desc_style(font_style(fsz(18.0)))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215));
        mesh.draw()?;
    }

    let frame = Frame {
        x: (xr.start, xr.end),
        y: (y_lo, y_hi),
        log_x: plot.log_x,
        log_y: plot.log_y,
    };
    // Legend entries, in drawing order.
    let mut keys: Vec<(&str, Key)> = Vec::new();

    // Bands under everything else.
    for b in &plot.bands {
        if !(b.from.is_finite() && b.to.is_finite()) {
            continue;
        }
        let (a, z) = (b.from.min(b.to), b.from.max(b.to));
        let (a, z) = (a.clamp(x_lo, xr.end), z.clamp(x_lo, xr.end));
        let color = b.color.rgb().mix(0.18);
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, y_lo), (z, y_hi)],
            color.filled(),
        )))?;
        if !b.label.is_empty() {
            keys.push((b.label.as_str(), Key::Swatch(color)));
        }
    }

    let grey = Rgb::GREY.rgb();
    let dash = ShapeStyle::from(&grey).stroke_width(px(1.5));
    for (i, (x, label)) in plot.vlines.iter().enumerate() {
        if !frame.inside(*x, y_lo) {
            continue;
        }
        chart.draw_series(DashedLineSeries::new(
            [(*x, y_lo), (*x, y_hi)],
            px(7.0),
            px(5.0),
            dash,
        ))?;
        if !label.is_empty() {
            let at = chart.backend_coord(&(*x, y_hi));
            let pos = (
                at.0 + px(4.0) as i32,
                at.1 + px(4.0) as i32 + i as i32 * px(20.0) as i32,
            );
            area.draw_text(
                label,
                &font_style(fsz(15.0)).color(&grey),
                relative(area, pos),
            )?;
        }
    }
    for (y, label) in &plot.hlines {
        if !frame.inside(x_lo, *y) {
            continue;
        }
        let (x_lo, x_hi) = (xr.start, xr.end);
        chart.draw_series(DashedLineSeries::new(
            [(x_lo, *y), (x_hi, *y)],
            px(7.0),
            px(5.0),
            dash,
        ))?;
        if !label.is_empty() {
            let at = chart.backend_coord(&(x_hi, *y));
            let pos = (at.0 - px(4.0) as i32, at.1 - px(4.0) as i32);
            let st = font_style(fsz(15.0))
                .color(&grey)
                .pos(Pos::new(HPos::Right, VPos::Bottom));
            area.draw_text(label, &st, relative(area, pos))?;
        }
    }

    for g in &plot.guides {
        let pts = guide_points(g, plot.log_x, plot.log_y);
        if pts.len() < 2 {
            continue;
        }
        let style = ShapeStyle::from(&BLACK).stroke_width(px(1.5));
        for run in frame.clip(&pts) {
            chart.draw_series(DashedLineSeries::new(run, px(9.0), px(6.0), style))?;
        }
        if !g.label.is_empty() {
            keys.push((g.label.as_str(), Key::Glyph(Some((true, style)), None)));
        }
    }

    let mut next_color = 0;
    for s in &plot.series {
        let color = s.color.unwrap_or_else(|| {
            next_color += 1;
            PALETTE[(next_color - 1) % PALETTE.len()]
        });
        let c = color.rgb();
        let pts = points(s, plot.log_x, plot.log_y);
        let width = s
            .line_width
            .filter(|w| w.is_finite() && *w > 0.0)
            .unwrap_or(2.0);
        let line_style = ShapeStyle::from(&c).stroke_width(px(width));
        let (has_line, has_marks) = match s.style {
            SeriesStyle::Line | SeriesStyle::Dashed => (true, false),
            SeriesStyle::Markers => (false, true),
            SeriesStyle::LineMarkers => (true, true),
        };
        let dashed = s.style == SeriesStyle::Dashed;

        // Error bars first, so markers sit on top.
        let bars: Vec<_> = pts
            .iter()
            .filter_map(|&(x, y, e)| {
                let e = e?;
                let lo = if plot.log_y && y - e <= 0.0 {
                    y_lo
                } else {
                    y - e
                };
                Some(ErrorBar::new_vertical(
                    x,
                    lo,
                    y,
                    y + e,
                    ShapeStyle::from(&c).stroke_width(px(1.0)),
                    px(8.0),
                ))
            })
            .collect();
        chart.draw_series(bars)?;

        if has_line && pts.len() >= 2 {
            let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
            for run in frame.clip(&xy) {
                if dashed {
                    chart.draw_series(DashedLineSeries::new(run, px(8.0), px(5.0), line_style))?;
                } else {
                    chart.draw_series(LineSeries::new(run, line_style))?;
                }
            }
        }
        // A lone point of a line series is still shown, as a marker.
        let mark = (has_marks || pts.len() == 1).then_some(Mark {
            marker: s.marker,
            open: s.open,
            color: c,
            radius: px(5.0) as i32,
            width: px(2.0),
        });
        if mark.is_some() {
            let glyphs = pts
                .iter()
                .filter(|p| frame.inside(p.0, p.1))
                .map(|p| Glyph {
                    pos: (p.0, p.1),
                    line: None,
                    mark,
                });
            chart.draw_series(glyphs)?;
        }
        if !s.label.is_empty() {
            let line = has_line.then_some((dashed, line_style));
            keys.push((s.label.as_str(), Key::Glyph(line, mark)));
        }
    }

    if let (Some(corner), false) = (plot.legend, keys.is_empty()) {
        // Upper legends start below the labels of the vertical lines.
        let below = plot.vlines.iter().filter(|v| !v.1.is_empty()).count() as u32 * px(20.0);
        let pa = chart.plotting_area().strip_coord_spec();
        draw_legend(&pa, &keys, corner, below, scale)?;
    }

    if let Some(inset) = &plot.inset {
        let pa = chart.plotting_area().strip_coord_spec();
        let (w, h) = pa.dim_in_pixel();
        let fw = inset.size.0.clamp(0.2, 0.7);
        let fh = inset.size.1.clamp(0.2, 0.7);
        let (iw, ih) = ((w as f64 * fw) as u32, (h as f64 * fh) as u32);
        let m = px(8.0);
        let x = match inset.corner {
            Corner::UpperLeft | Corner::LowerLeft => m,
            _ => w.saturating_sub(iw + m),
        };
        let y = match inset.corner {
            Corner::UpperLeft | Corner::UpperRight => m,
            _ => h.saturating_sub(ih + m),
        };
        let sub = pa.shrink((x, y), (iw, ih));
        sub.fill(&WHITE)?;
        let (sw, sh) = sub.dim_in_pixel();
        sub.draw(&Rectangle::new(
            [(0, 0), (sw as i32 - 1, sh as i32 - 1)],
            ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(1),
        ))?;
        draw_plot(&sub, &inset.plot, scale * 0.75)?;
    }
    Ok(())
}

/// The visible axis ranges. Plotters clamps coordinates outside the chart to its border;
/// lines are clipped here instead, and markers outside are left out.
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
    log_x: bool,
    log_y: bool,
}

impl Frame {
    fn inside(&self, x: f64, y: f64) -> bool {
        usable(x, self.log_x)
            && usable(y, self.log_y)
            && (self.x.0..=self.x.1).contains(&x)
            && (self.y.0..=self.y.1).contains(&y)
    }

    /// The parts of a polyline inside the frame (Liang–Barsky per segment, in axis space).
    fn clip(&self, pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let fwd = |v: f64, log: bool| if log { v.log10() } else { v };
        let back = |v: f64, log: bool| if log { 10f64.powf(v) } else { v };
        let (x0, x1) = (fwd(self.x.0, self.log_x), fwd(self.x.1, self.log_x));
        let (y0, y1) = (fwd(self.y.0, self.log_y), fwd(self.y.1, self.log_y));
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut open = false;
        for w in pts.windows(2) {
            let (ax, ay) = (fwd(w[0].0, self.log_x), fwd(w[0].1, self.log_y));
            let (bx, by) = (fwd(w[1].0, self.log_x), fwd(w[1].1, self.log_y));
            let (dx, dy) = (bx - ax, by - ay);
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            let mut visible = true;
            for (p, q) in [(-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)] {
                if p == 0.0 {
                    if q < 0.0 {
                        visible = false;
                    }
                } else {
                    let r = q / p;
                    if p < 0.0 {
                        t0 = t0.max(r);
                    } else {
                        t1 = t1.min(r);
                    }
                }
            }
            if !visible || t0 > t1 {
                open = false;
                continue;
            }
            let at = |t: f64| (back(ax + t * dx, self.log_x), back(ay + t * dy, self.log_y));
            if !(open && t0 == 0.0) {
                runs.push(vec![at(t0)]);
            }
            if let Some(run) = runs.last_mut() {
                run.push(if t1 == 1.0 { w[1] } else { at(t1) });
            }
            open = t1 == 1.0;
        }
        runs
    }
}

/// Converts an absolute backend coordinate to one relative to `area`.
fn relative<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): BackendCoord,
) -> BackendCoord {
    let (xr, yr) = area.get_pixel_range();
    (x - xr.start, y - yr.start)
}

/// A legend entry's key: a line and/or marker, or a colour swatch (for bands).
#[derive(Clone, Copy)]
enum Key {
    Glyph(Option<(bool, ShapeStyle)>, Option<Mark>),
    Swatch(RGBAColor),
}

/// Draws the legend box in a corner of the plotting area `pa`. Laid out with the area's
/// text metrics, so it works without a font.
fn draw_legend<DB: DrawingBackend>(
    pa: &DrawingArea<DB, Shift>,
    keys: &[(&str, Key)],
    corner: Corner,
    below: u32,
    scale: f64,
) -> DrawResult<DB> {
    let px = |v: f64| (v * scale).round().max(1.0) as i32;
    let style = font_style(15.0 * scale);
    let mut text_w = 0;
    for (label, _) in keys {
        text_w = text_w.max(pa.estimate_text_size(label, &style)?.0 as i32);
    }
    let (m, key_w, row) = (px(8.0), px(34.0), px(22.0));
    let (w, h) = (key_w + text_w + 3 * m, row * keys.len() as i32 + m);
    let (aw, ah) = pa.dim_in_pixel();
    let (aw, ah) = (aw as i32, ah as i32);
    let gap = px(10.0);
    let x0 = match corner {
        Corner::UpperLeft | Corner::LowerLeft => gap,
        _ => aw - w - gap,
    };
    let y0 = match corner {
        Corner::UpperLeft | Corner::UpperRight => gap + below as i32,
        _ => ah - h - gap,
    };
    pa.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.9).filled(),
    ))?;
    pa.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        RGBColor(180, 180, 180),
    ))?;
    let text_style = style.pos(Pos::new(HPos::Left, VPos::Center));
    for (i, (label, key)) in keys.iter().enumerate() {
        let yc = y0 + m / 2 + row * i as i32 + row / 2;
        let xc = x0 + m + key_w / 2;
        match *key {
            Key::Glyph(line, mark) => pa.draw(&Glyph {
                pos: (xc, yc),
                line,
                mark,
            })?,
            Key::Swatch(c) => pa.draw(&Rectangle::new(
                [(xc - px(12.0), yc - px(7.0)), (xc + px(12.0), yc + px(7.0))],
                c.filled(),
            ))?,
        }
        pa.draw_text(label, &text_style, (x0 + 2 * m + key_w, yc))?;
    }
    Ok(())
}

/// Marker drawing parameters.
#[derive(Clone, Copy)]
struct Mark {
    marker: Marker,
    open: bool,
    color: RGBColor,
    radius: i32,
    width: u32,
}

/// A marker and/or a short line segment (solid or dashed) centred at `pos`: the plotted
/// markers and the legend entries.
struct Glyph<C> {
    pos: C,
    line: Option<(bool, ShapeStyle)>,
    mark: Option<Mark>,
}

impl<'a, C> PointCollection<'a, C> for &'a Glyph<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.pos)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Glyph<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut points: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = points.next() else {
            return Ok(());
        };
        if let Some((dashed, style)) = self.line {
            if dashed {
                backend.draw_path([(x - 14, y), (x - 4, y)], &style)?;
                backend.draw_path([(x + 4, y), (x + 14, y)], &style)?;
            } else {
                backend.draw_path([(x - 14, y), (x + 14, y)], &style)?;
            }
        }
        if let Some(m) = self.mark {
            let fill = if m.open {
                WHITE.filled()
            } else {
                m.color.filled()
            };
            let edge = ShapeStyle::from(&m.color).stroke_width(m.width);
            let r = m.radius;
            match m.marker {
                Marker::Circle => {
                    backend.draw_circle((x, y), r as u32, &fill, true)?;
                    backend.draw_circle((x, y), r as u32, &edge, false)?;
                }
                Marker::Square => {
                    backend.draw_rect((x - r, y - r), (x + r, y + r), &fill, true)?;
                    let sq = [
                        (x - r, y - r),
                        (x + r, y - r),
                        (x + r, y + r),
                        (x - r, y + r),
                        (x - r, y - r),
                    ];
                    backend.draw_path(sq, &edge)?;
                }
                Marker::Triangle => {
                    let h = (r as f64 * 1.25) as i32;
                    let tri = [(x, y - h), (x + h, y + h * 3 / 4), (x - h, y + h * 3 / 4)];
                    backend.fill_polygon(tri, &fill)?;
                    backend.draw_path([tri[0], tri[1], tri[2], tri[0]], &edge)?;
                }
            }
        }
        Ok(())
    }
}

fn guide_points(g: &PowerLaw, log_x: bool, log_y: bool) -> Vec<(f64, f64)> {
    let (ax, ay) = g.anchor;
    let (a, b) = g.x_span;
    if ![ax, ay, a, b, g.exponent].iter().all(|v| v.is_finite()) || ax == 0.0 {
        return Vec::new();
    }
    const N: usize = 64;
    let geometric = a > 0.0 && b > 0.0;
    (0..N)
        .map(|i| {
            let t = i as f64 / (N - 1) as f64;
            if geometric {
                a * (b / a).powf(t)
            } else {
                a + (b - a) * t
            }
        })
        .map(|x| (x, ay * (x / ax).powf(g.exponent)))
        .filter(|&(x, y)| usable(x, log_x) && usable(y, log_y))
        .collect()
}

// ---------------------------------------------------------------------------------------
// Backend wrapper: text without a font.

/// Forwards everything to `inner`. Text size estimates fall back to a fixed-width guess when
/// no font is loaded, and with `skip_text` a text that cannot be rasterised is left out
/// instead of failing the figure.
struct TextGuard<B> {
    inner: B,
    skip_text: bool,
}

impl<B: DrawingBackend> DrawingBackend for TextGuard<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        match self.inner.draw_text(text, style, pos) {
            Err(DrawingErrorKind::FontError(_)) if self.skip_text => Ok(()),
            r => r,
        }
    }
    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        match self.inner.estimate_text_size(text, style) {
            Err(DrawingErrorKind::FontError(_)) => {
                let size = style.size().max(1.0);
                Ok((
                    (0.6 * size * text.chars().count() as f64) as u32,
                    size as u32,
                ))
            }
            r => r,
        }
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        iwh: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, iwh, src)
    }
}

// ---------------------------------------------------------------------------------------
// Ready-made figures

/// Fig. 1 of the paper: static force `F_s` against overlap `Delta`, approach in red and
/// separation in blue, from `(Delta, F_s)` samples of each branch. Dashed lines mark
/// `Delta = delta_0` (where `F_s = 0`), `Delta = -d_c` (bridge rupture) and `F_s = 0`. The
/// bridge tail is only `d_c` wide, so an inset zooms on
/// `-1.25 d_c <= Delta <= 0.25 d_c`.
pub fn force_curve_plot(
    approach: &[(f64, f64)],
    separation: &[(f64, f64)],
    delta_0: f64,
    d_c: f64,
) -> Plot {
    let branches = vec![
        // The branches coincide for Delta >= 0: red is drawn wider, under blue.
        Series::from_pairs("approach", approach, SeriesStyle::Line)
            .with_color(Rgb::RED)
            .with_line_width(5.0),
        Series::from_pairs("separation", separation, SeriesStyle::Line).with_color(Rgb::BLUE),
    ];
    let mut plot = Plot::new(
        "Static force against overlap",
        "overlap Δ / d",
        "static force Fₛ / (kₙ d)",
    );
    plot.series = branches.clone();
    plot.vlines = vec![(delta_0, "Δ = δ₀".into()), (-d_c, "Δ = −d_c".into())];
    plot.hlines = vec![(0.0, String::new())];
    plot.legend = Some(Corner::UpperLeft);
    if d_c.is_finite() && d_c > 0.0 {
        let mut zoom = Plot::new("", "Δ / d", "Fₛ / (kₙ d)");
        zoom.series = branches;
        zoom.vlines = vec![(-d_c, "−d_c".into())];
        zoom.hlines = vec![(0.0, String::new())];
        zoom.x_range = Some((-1.25 * d_c, 0.25 * d_c));
        zoom.legend = None;
        plot.inset = Some(Box::new(Inset {
            plot: zoom,
            corner: Corner::LowerRight,
            size: (0.5, 0.45),
        }));
    }
    plot
}
