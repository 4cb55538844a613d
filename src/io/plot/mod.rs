//! PNG figures for run folders: line charts (q–ε_A, ε_V–ε_A) and the Mohr–Coulomb envelope.
//!
//! Text is drawn with the bundled DejaVu Sans (`src/io/font/`, Bitstream Vera licence, from
//! Debian's `fonts-dejavu-core`), registered from bytes for plotters' `ab_glyph` renderer: no
//! system fonts, fontconfig or freetype are involved, so the figures are the same on every
//! machine. The drawing code takes plain data; reading run folders lives in
//! [`crate::analysis::run_dir`].

use anyhow::{anyhow, bail, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::OnceLock;

/// Figure size in pixels.
pub const WIDTH: u32 = 1200;
pub const HEIGHT: u32 = 800;

const FONT_BYTES: &[u8] = include_bytes!("../font/DejaVuSans.ttf");
/// The family name the bundled font is registered under.
const FAMILY: &str = "sans-serif";
const TITLE_PX: u32 = 32;
const AXIS_DESC_PX: u32 = 26;
const TICK_PX: u32 = 21;
const LEGEND_PX: u32 = 21;

/// Colour-blind-friendly qualitative palette (Okabe–Ito without yellow and black, then Tol's
/// wine and olive), cycled by index. Black is kept for the q_max levels.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(136, 34, 85),
    RGBColor(153, 153, 51),
];

/// The colour of series number `i`.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok =
        *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        bail!("the bundled font src/io/font/DejaVuSans.ttf could not be loaded")
    }
}

/// A PNG output path must end in `.png` (the encoder picks the format from the extension).
pub fn check_png_path(path: &Path) -> Result<()> {
    let ok = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if ok {
        Ok(())
    } else {
        bail!("{}: a plot file name must end in .png", path.display())
    }
}

/// Width of the legend panel at the right of every figure, in pixels.
const LEGEND_W: u32 = 330;

/// How a legend entry is marked.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Swatch {
    Line(RGBColor),
    Dashed(RGBColor),
    Band,
    LineDot(RGBColor),
}

/// One legend entry: a swatch and one or more text lines (`label` split at '\n').
struct LegendEntry {
    swatch: Swatch,
    label: String,
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

const BAND_COLOR: RGBColor = RGBColor(120, 120, 120);
const BAND_ALPHA: f64 = 0.15;

/// `text` shortened with '…' until it fits `max_px` at the legend font.
fn fit_text(area: &Area<'_>, text: &str, max_px: u32) -> String {
    let font: TextStyle = (FAMILY, LEGEND_PX).into();
    let width = |t: &str| area.estimate_text_size(t, &font).map(|s| s.0).unwrap_or(0);
    if width(text) <= max_px {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let mut n = chars.len();
    while n > 1 {
        n -= 1;
        let t: String = chars[..n].iter().collect::<String>() + "…";
        if width(&t) <= max_px {
            return t;
        }
    }
    "…".to_string()
}

/// Draws the legend entries top-down into the panel `area`; what does not fit is summarised.
fn legend_panel(area: &Area<'_>, entries: &[LegendEntry]) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    let line_h = LEGEND_PX as i32 + 6;
    let x0 = 12;
    let sw = 34;
    let text_x = x0 + sw + 10;
    let max_text = (w as i32 - text_x - 8).max(20) as u32;
    let font = (FAMILY, LEGEND_PX).into_font();
    let mut y = 60;
    for (k, e) in entries.iter().enumerate() {
        let lines: Vec<&str> = e.label.split('\n').collect();
        let need = lines.len() as i32 * line_h;
        if y + need > h as i32 - 10 {
            let more = format!("… {} more", entries.len() - k);
            area.draw(&Text::new(more, (x0, y), font.clone()))
                .map_err(de)?;
            break;
        }
        let my = y + line_h / 2;
        match e.swatch {
            Swatch::Line(c) => {
                area.draw(&PathElement::new(
                    vec![(x0, my), (x0 + sw, my)],
                    c.stroke_width(3),
                ))
                .map_err(de)?;
            }
            Swatch::Dashed(c) => {
                for k in 0..3 {
                    let a = x0 + 13 * k;
                    area.draw(&PathElement::new(
                        vec![(a, my), (a + 8, my)],
                        c.stroke_width(2),
                    ))
                    .map_err(de)?;
                }
            }
            Swatch::Band => {
                area.draw(&Rectangle::new(
                    [(x0, my - 9), (x0 + sw, my + 9)],
                    BAND_COLOR.mix(BAND_ALPHA).filled(),
                ))
                .map_err(de)?;
            }
            Swatch::LineDot(c) => {
                area.draw(&PathElement::new(
                    vec![(x0, my), (x0 + sw, my)],
                    c.stroke_width(3),
                ))
                .map_err(de)?;
                area.draw(&Circle::new((x0 + sw / 2, my), 6, c.filled()))
                    .map_err(de)?;
            }
        }
        for (i, l) in lines.iter().enumerate() {
            let t = fit_text(area, l, max_text);
            area.draw(&Text::new(
                t,
                (text_x, y + i as i32 * line_h + 3),
                font.clone(),
            ))
            .map_err(de)?;
        }
        y += need + 12;
    }
    Ok(())
}

/// Draws a `WIDTH`×`HEIGHT` PNG at `path`: `title` on top, the chart drawn by `draw` on the
/// left, and the legend entries it returns in a panel on the right. On failure the partly drawn
/// file is removed, so a failed plot never leaves a plausible-looking image behind.
fn render<F>(path: &Path, title: &str, draw: F) -> Result<()>
where
    F: FnOnce(&Area<'_>) -> Result<Vec<LegendEntry>>,
{
    check_png_path(path)?;
    ensure_font()?;
    let result = {
        let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
        (|| {
            root.fill(&WHITE).map_err(de)?;
            let body = root
                .margin(14, 0, 0, 0)
                .titled(title, (FAMILY, TITLE_PX))
                .map_err(de)?;
            let (chart, panel) = body.split_horizontally(WIDTH - LEGEND_W);
            let entries = draw(&chart)?;
            legend_panel(&panel, &entries)?;
            root.present().map_err(de)
        })()
    };
    match result {
        Ok(()) => Ok(()),
        Err(e) => {
            // The backend's Drop writes what was drawn so far; take it away again.
            let _ = std::fs::remove_file(path);
            Err(anyhow!("{}: cannot draw the plot: {e:#}", path.display()))
        }
    }
}

/// A number for a label: at most 6 decimals, no float noise (0.035·100 → "3.5").
pub fn fmt_num(x: f64) -> String {
    let r = (x * 1e6).round() / 1e6;
    if r.is_finite() {
        format!("{}", r + 0.0)
    } else {
        format!("{x}")
    }
}

fn de<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("{e}")
}

/// A finite, non-empty axis range covering `values` (non-finite values are ignored), padded by
/// `pad` of its width on each side, optionally forced to include 0.
pub fn axis_range(
    values: impl IntoIterator<Item = f64>,
    pad: f64,
    include_zero: bool,
) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let width = hi - lo;
    let (a, b) = if !(width > 0.0 && width.is_finite()) {
        let half = if lo == 0.0 && hi == 0.0 {
            1.0
        } else {
            0.1 * lo.abs().max(hi.abs())
        };
        (lo - half, hi + half)
    } else {
        // Padding must not push a range that starts at 0 below it.
        let a = if include_zero && lo == 0.0 {
            0.0
        } else {
            lo - pad * width
        };
        (a, hi + pad * width)
    };
    sane_range(a, b)
}

/// (a, b) if both are finite and a < b, else (0, 1): plotters gets no degenerate range.
pub fn sane_range(a: f64, b: f64) -> (f64, f64) {
    if a.is_finite() && b.is_finite() && a < b {
        (a, b)
    } else {
        (0.0, 1.0)
    }
}

/// One line of a line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// A dashed black horizontal segment `(x0, x1, y)` (e.g. q_max over its averaging window),
    /// with one legend entry for all curves' levels.
    pub level: Option<(f64, f64, f64)>,
}

/// A line chart: several curves, optional shaded vertical bands (x0, x1) with one legend label.
/// Curve labels may hold '\n' for a second legend line.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    pub bands: Vec<(f64, f64)>,
    pub band_label: String,
    /// Legend text for the curves' levels (drawn dashed in black).
    pub level_label: String,
    /// Force both axes to include 0.
    pub include_zero: bool,
}

fn dashed(x0: f64, x1: f64, y: f64, n: usize) -> Vec<Vec<(f64, f64)>> {
    let n = n.max(1);
    let dx = (x1 - x0) / (2 * n - 1) as f64;
    (0..n)
        .map(|k| {
            let a = x0 + 2.0 * k as f64 * dx;
            vec![(a, y), (a + dx, y)]
        })
        .collect()
}

/// Writes the line chart `c` as a PNG to `path`.
pub fn line_chart(path: &Path, c: &LineChart) -> Result<()> {
    let xs = c.curves.iter().flat_map(|k| k.points.iter().map(|p| p.0));
    let (x0, x1) = axis_range(xs, 0.02, c.include_zero);
    let ys = c.curves.iter().flat_map(|k| {
        k.points
            .iter()
            .map(|p| p.1)
            .chain(k.level.iter().map(|l| l.2))
    });
    let (y0, y1) = axis_range(ys, 0.06, c.include_zero);
    render(path, &c.title, |area| {
        let mut legend = Vec::new();
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .x_label_area_size(80)
            .y_label_area_size(100)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(de)?;
        chart
            .configure_mesh()
            .x_desc(&c.x_label)
            .y_desc(&c.y_label)
            .label_style((FAMILY, TICK_PX))
            .axis_desc_style((FAMILY, AXIS_DESC_PX))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(de)?;
        let band_style = BAND_COLOR.mix(BAND_ALPHA).filled();
        let mut drew_band = false;
        for &(b0, b1) in &c.bands {
            let (b0, b1) = (b0.max(x0), b1.min(x1));
            if b0 < b1 {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(b0, y0), (b1, y1)],
                        band_style,
                    )))
                    .map_err(de)?;
                drew_band = true;
            }
        }
        if drew_band {
            legend.push(LegendEntry {
                swatch: Swatch::Band,
                label: c.band_label.clone(),
            });
        }
        for (i, k) in c.curves.iter().enumerate() {
            let col = color(i);
            chart
                .draw_series(LineSeries::new(
                    k.points.iter().copied(),
                    col.stroke_width(2),
                ))
                .map_err(de)?;
            legend.push(LegendEntry {
                swatch: Swatch::Line(col),
                label: k.label.clone(),
            });
        }
        // Levels last, on top of every curve.
        let mut drew_level = false;
        for k in &c.curves {
            if let Some((l0, l1, ly)) = k.level {
                let segs = dashed(l0, l1, ly, 16);
                chart
                    .draw_series(
                        segs.into_iter()
                            .map(|s| PathElement::new(s, BLACK.stroke_width(2))),
                    )
                    .map_err(de)?;
                drew_level = true;
            }
        }
        if drew_level {
            legend.push(LegendEntry {
                swatch: Swatch::Dashed(BLACK),
                label: c.level_label.clone(),
            });
        }
        Ok(legend)
    })
}

/// One group of the envelope chart: points (σ₃, q_max, optional standard error) and the fitted
/// line q = a σ₃ + c.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeSeries {
    pub label: String,
    pub points: Vec<(f64, f64, Option<f64>)>,
    pub line: (f64, f64),
}

/// Writes the Mohr–Coulomb envelope chart (q_max against σ₃ with error bars, fitted lines from
/// σ₃ = 0) to `path`.
pub fn envelope_chart(path: &Path, title: &str, groups: &[EnvelopeSeries]) -> Result<()> {
    let sigmas = || groups.iter().flat_map(|g| g.points.iter().map(|p| p.0));
    let (lo, hi) = axis_range(sigmas(), 0.0, true);
    let (x0, x1) = sane_range(1.1 * lo, 1.1 * hi);
    let ys = groups.iter().flat_map(|g| {
        let (a, c) = g.line;
        g.points
            .iter()
            .flat_map(|&(_, q, e)| {
                let e = e.unwrap_or(0.0);
                [q - e, q + e]
            })
            .chain([a * x0 + c, a * x1 + c])
            .collect::<Vec<_>>()
    });
    let (y0, y1) = axis_range(ys, 0.06, true);
    render(path, title, |area| {
        let mut legend = Vec::new();
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .x_label_area_size(80)
            .y_label_area_size(100)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(de)?;
        chart
            .configure_mesh()
            .x_desc("confining stress σ₃ [u_p]")
            .y_desc("peak deviatoric stress q_max [u_p]")
            .label_style((FAMILY, TICK_PX))
            .axis_desc_style((FAMILY, AXIS_DESC_PX))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(de)?;
        for (i, g) in groups.iter().enumerate() {
            let col = color(i);
            let (a, c) = g.line;
            chart
                .draw_series(LineSeries::new(
                    [(x0, a * x0 + c), (x1, a * x1 + c)],
                    col.stroke_width(2),
                ))
                .map_err(de)?;
            chart
                .draw_series(
                    g.points
                        .iter()
                        .map(|&(s, q, _)| Circle::new((s, q), 5, col.filled())),
                )
                .map_err(de)?;
            chart
                .draw_series(g.points.iter().filter_map(|&(s, q, e)| {
                    e.filter(|e| *e > 0.0).map(|e| {
                        ErrorBar::new_vertical(s, q - e, q, q + e, col.stroke_width(2), 16)
                    })
                }))
                .map_err(de)?;
            legend.push(LegendEntry {
                swatch: Swatch::LineDot(col),
                label: g.label.clone(),
            });
        }
        Ok(legend)
    })
}
