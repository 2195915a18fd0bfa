//! Line charts as hand-written SVG: panels stacked vertically, sharing one x axis, each with its own
//! y axis (ticks, label with unit), grid, zero line and legend; axes linear or logarithmic, series
//! drawn as lines or as markers. Small on purpose: enough for time histories of a run and for the
//! figures of benchmarks and sweeps (error against cost on log–log axes), no plotting dependency.

use super::WriteError;
use super::atomic::write_file;
use std::fmt::Write as _;
use std::path::Path;

/// One series: `(x, y)` points in order; non-finite values (and, on a log axis, values ≤ 0) break
/// the line and are not marked.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// A short text beside each marker, in the points' order (e.g. a run's resolution); empty: none.
    pub tags: Vec<String>,
    /// A fixed colour (e.g. `black`) instead of the panel's next one.
    pub colour: Option<&'static str>,
}

impl Series {
    /// A line through `points`.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { label: label.into(), points, style: Style::Line, tags: Vec::new(), colour: None }
    }

    /// A marker at each of `points`, with `tags[k]` beside point k (when given).
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>, tags: Vec<String>) -> Series {
        Series { label: label.into(), points, style: Style::Markers, tags, colour: None }
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A line through the points.
    Line,
    /// A dot at every point, no line (measurements, scatter plots).
    Markers,
}

/// How an axis maps data to the page.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Scale {
    #[default]
    Linear,
    /// Base-10 logarithmic, ticks at the decades; only positive values are shown.
    Log,
}

/// The scales of the shared x axis and of every panel's y axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Axes {
    pub x: Scale,
    pub y: Scale,
}

/// One stacked panel: a title, the y-axis label (with its unit, e.g. `η [m]`), and its lines.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const WIDTH: f64 = 960.0;
const PANEL_HEIGHT: f64 = 210.0;
/// Space at the top for the figure's title, when it has one.
const TITLE_HEIGHT: f64 = 30.0;
/// Space above each panel for its title (and its legend, when that fits beside the title).
const PANEL_GAP: f64 = 34.0;
/// Height of each legend row that does not fit on the title line [px].
const LEGEND_ROW: f64 = 16.0;
const MARGIN_LEFT: f64 = 90.0;
const MARGIN_RIGHT: f64 = 24.0;
/// Space below the last panel for the x tick labels and the x-axis label.
const MARGIN_BOTTOM: f64 = 52.0;
const FONT: &str = "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"";
/// Distinct, colour-blind-tolerant line colours (matplotlib's "tab10"), reused in order per panel.
const COLOURS: [&str; 10] =
    ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"];

/// Writes the panels on linear axes, without a title, as an SVG file at `path` (its directory is
/// created if missing).
pub fn plot(x_label: &str, panels: &[Panel], path: &Path) -> Result<(), WriteError> {
    plot_with("", x_label, panels, Axes::default(), path)
}

/// Writes the panels under `title` (none if empty) with the given axis scales as an SVG file at `path`.
pub fn plot_with(title: &str, x_label: &str, panels: &[Panel], axes: Axes, path: &Path) -> Result<(), WriteError> {
    write_file(path, render_with(title, x_label, panels, axes).as_bytes())
}

/// The SVG text of the panels on linear axes, without a title, stacked top to bottom, with
/// `x_label` under the last one.
pub fn render(x_label: &str, panels: &[Panel]) -> String {
    render_with("", x_label, panels, Axes::default())
}

/// The SVG text of the panels under `title` (the figure's, above every panel's; none if empty) on
/// the given axis scales.
pub fn render_with(title: &str, x_label: &str, panels: &[Panel], axes: Axes) -> String {
    // Everything below works in page-ready coordinates: log10 of the data on a log axis.
    let panels: Vec<Panel> = panels
        .iter()
        .map(|p| Panel {
            series: p
                .series
                .iter()
                .map(|s| Series {
                    points: s.points.iter().map(|&(x, y)| (axes.x.map(x), axes.y.map(y))).collect(),
                    ..s.clone()
                })
                .collect(),
            ..p.clone()
        })
        .collect();
    let panels = &panels[..];
    let plot_width = WIDTH - MARGIN_LEFT - MARGIN_RIGHT;
    let legends: Vec<Legend> = panels.iter().map(|p| Legend::new(p, plot_width)).collect();
    let title_height = if title.is_empty() { 0.0 } else { TITLE_HEIGHT };
    let height = title_height
        + panels.len() as f64 * (PANEL_HEIGHT + PANEL_GAP)
        + legends.iter().map(Legend::height).sum::<f64>()
        + MARGIN_BOTTOM;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{height}\" \
         viewBox=\"0 0 {WIDTH} {height}\" {FONT} font-size=\"12\">"
    );
    let _ = writeln!(svg, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let all_points = panels.iter().flat_map(|p| &p.series).flat_map(|s| &s.points);
    let (x_axis, x_ticks) = axes.x.axis(data_range(all_points.map(|&(x, _)| x)), false);
    if !title.is_empty() {
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"16\" font-weight=\"bold\">{}</text>",
            0.5 * WIDTH,
            TITLE_HEIGHT - 8.0,
            escape(title)
        );
    }
    let mut top = title_height;
    for (i, (panel, legend)) in panels.iter().zip(&legends).enumerate() {
        top += PANEL_GAP + legend.height();
        let y_points = panel.series.iter().flat_map(|s| &s.points).map(|&(_, y)| y);
        let (y_axis, y_ticks) = axes.y.axis(data_range(y_points), true);
        let frame = Frame { left: MARGIN_LEFT, top, width: plot_width, x: x_axis, y: y_axis };
        let last = i + 1 == panels.len();
        draw_panel(&mut svg, panel, legend, &frame, &x_ticks, &y_ticks, last);
        top += PANEL_HEIGHT;
    }
    if !panels.is_empty() {
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
            MARGIN_LEFT + 0.5 * (WIDTH - MARGIN_LEFT - MARGIN_RIGHT),
            height - 10.0,
            escape(x_label)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// The plot area of one panel on the page and the data ranges it shows.
struct Frame {
    left: f64,
    top: f64,
    width: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width
    }
    fn py(&self, y: f64) -> f64 {
        self.top + (self.y.1 - y) / (self.y.1 - self.y.0) * PANEL_HEIGHT
    }
}

fn draw_panel(
    svg: &mut String,
    panel: &Panel,
    legend: &Legend,
    f: &Frame,
    x_ticks: &Ticks,
    y_ticks: &Ticks,
    x_labels: bool,
) {
    let (right, bottom) = (f.left + f.width, f.top + PANEL_HEIGHT);
    let _ = writeln!(
        svg,
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\" font-weight=\"bold\">{}</text>",
        f.left,
        f.top - 10.0 - legend.height(),
        escape(&panel.title)
    );
    // Grid and ticks.
    for &x in &x_ticks.values {
        let px = f.px(x);
        let _ = writeln!(
            svg,
            "<line x1=\"{px:.1}\" y1=\"{:.1}\" x2=\"{px:.1}\" y2=\"{bottom:.1}\" stroke=\"#e4e4e4\"/>",
            f.top
        );
        let _ = writeln!(
            svg,
            "<line x1=\"{px:.1}\" y1=\"{bottom:.1}\" x2=\"{px:.1}\" y2=\"{:.1}\" stroke=\"black\"/>",
            bottom + 5.0
        );
        if x_labels {
            let _ = writeln!(
                svg,
                "<text x=\"{px:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
                bottom + 19.0,
                x_ticks.label(x)
            );
        }
    }
    for &y in &y_ticks.values {
        let py = f.py(y);
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{py:.1}\" x2=\"{right:.1}\" y2=\"{py:.1}\" stroke=\"#e4e4e4\"/>",
            f.left
        );
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{py:.1}\" x2=\"{:.1}\" y2=\"{py:.1}\" stroke=\"black\"/>",
            f.left - 5.0,
            f.left
        );
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            f.left - 8.0,
            py + 4.0,
            y_ticks.label(y)
        );
    }
    if !y_ticks.log && f.y.0 < 0.0 && f.y.1 > 0.0 {
        let py = f.py(0.0);
        let _ = writeln!(
            svg,
            "<line x1=\"{:.1}\" y1=\"{py:.1}\" x2=\"{right:.1}\" y2=\"{py:.1}\" stroke=\"#888\"/>",
            f.left
        );
    }
    let _ = writeln!(
        svg,
        "<text transform=\"translate({:.1},{:.1}) rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
        f.left - 70.0,
        f.top + 0.5 * PANEL_HEIGHT,
        escape(&panel.y_label)
    );
    // Lines, clipped to the plot area.
    let clip = format!("clip{}", f.top as usize);
    let _ = writeln!(
        svg,
        "<clipPath id=\"{clip}\"><rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{PANEL_HEIGHT:.1}\"/></clipPath>",
        f.left, f.top, f.width
    );
    let _ =
        writeln!(svg, "<g clip-path=\"url(#{clip})\" fill=\"none\" stroke-width=\"1.4\" stroke-linejoin=\"round\">");
    for (series, colour) in coloured(panel) {
        if series.style == Style::Markers {
            for (k, &(x, y)) in series.points.iter().enumerate().filter(|(_, (x, y))| x.is_finite() && y.is_finite()) {
                let (px, py) = (f.px(x), f.py(y));
                let _ = writeln!(
                    svg,
                    "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"3.5\" fill=\"{colour}\" stroke=\"none\"/>"
                );
                if let Some(tag) = series.tags.get(k).filter(|t| !t.is_empty()) {
                    let _ = writeln!(
                        svg,
                        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"9\" fill=\"#555\" stroke=\"none\">{}</text>",
                        px + 5.0,
                        py - 4.0,
                        escape(tag)
                    );
                }
            }
            continue;
        }
        for run in series.points.split(|&(x, y)| !(x.is_finite() && y.is_finite())) {
            if run.len() < 2 {
                continue;
            }
            let _ = write!(svg, "<polyline stroke=\"{colour}\" points=\"");
            for &(x, y) in run {
                let _ = write!(svg, "{:.1},{:.1} ", f.px(x), f.py(y));
            }
            svg.pop();
            svg.push_str("\"/>\n");
        }
    }
    svg.push_str("</g>\n");
    let _ = writeln!(
        svg,
        "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{PANEL_HEIGHT:.1}\" fill=\"none\" stroke=\"black\"/>",
        f.left, f.top, f.width
    );
    legend.draw(svg, right, f.top);
}

/// The panel's series with their colours: a series' own, else the next of [`COLOURS`] (the legend
/// and the plot take them from here, so that they agree).
fn coloured(panel: &Panel) -> impl Iterator<Item = (&Series, &'static str)> {
    panel.series.iter().zip(COLOURS.iter().cycle()).map(|(s, &next)| (s, s.colour.unwrap_or(next)))
}

/// Approximate advance of one character [px]: at font size 12, and of the 14 px bold panel title.
const CHAR: f64 = 6.8;
const TITLE_CHAR: f64 = 8.6;

/// A panel's legend: a line sample (or a marker) and the label of each series that has a label and
/// a point to show, in rows right-aligned to the plot area so that it never hides data. All on the
/// title line when they fit beside the title; else in as many rows as they need below it, the
/// panel moved down to make room (the accuracy chart has ten kinds of run).
struct Legend<'a> {
    /// The entries shown: series, colour and width [px].
    entries: Vec<(&'a Series, &'static str, f64)>,
    /// Entry indices per row, in order.
    rows: Vec<std::ops::Range<usize>>,
    on_title_line: bool,
}

impl<'a> Legend<'a> {
    const SAMPLE: f64 = 22.0;
    const GAP: f64 = 16.0;

    fn new(panel: &'a Panel, width: f64) -> Legend<'a> {
        // Series with a colour but nothing to show, or no label, have no entry (colours stay the series').
        let entries: Vec<(&Series, &str, f64)> = coloured(panel)
            .filter(|(s, _)| !s.label.is_empty() && s.points.iter().any(|(x, y)| x.is_finite() && y.is_finite()))
            .map(|(s, c)| (s, c, Self::SAMPLE + 5.0 + CHAR * s.label.chars().count() as f64))
            .collect();
        let span = |r: &std::ops::Range<usize>| Self::span(&entries[r.clone()]);
        let title = TITLE_CHAR * panel.title.chars().count() as f64 + Self::GAP;
        if span(&(0..entries.len())) <= width - title {
            return Legend { rows: std::iter::once(0..entries.len()).collect(), entries, on_title_line: true };
        }
        let mut rows: Vec<std::ops::Range<usize>> = Vec::new();
        for k in 0..entries.len() {
            match rows.last_mut() {
                Some(row) if span(&(row.start..k + 1)) <= width => row.end = k + 1,
                _ => rows.push(k..k + 1),
            }
        }
        Legend { entries, rows, on_title_line: false }
    }

    /// The width [px] of a row of `entries`.
    fn span(entries: &[(&Series, &str, f64)]) -> f64 {
        entries.iter().map(|e| e.2).sum::<f64>() + Self::GAP * entries.len().saturating_sub(1) as f64
    }

    /// The height [px] the legend adds between the panel's title line and its plot area.
    fn height(&self) -> f64 {
        if self.on_title_line { 0.0 } else { LEGEND_ROW * self.rows.len() as f64 }
    }

    /// Draws the rows right-aligned at `right`, above the plot area whose top is `top`.
    fn draw(&self, svg: &mut String, right: f64, top: f64) {
        for (k, row) in self.rows.iter().enumerate() {
            let mut x = right - Self::span(&self.entries[row.clone()]);
            let y = if self.on_title_line { top - 14.0 } else { top - self.height() + LEGEND_ROW * k as f64 + 1.0 };
            for &(series, colour, w) in &self.entries[row.clone()] {
                match series.style {
                    Style::Line => {
                        let _ = writeln!(
                            svg,
                            "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"{colour}\" stroke-width=\"2\"/>",
                            x + Self::SAMPLE
                        );
                    }
                    Style::Markers => {
                        let _ = writeln!(
                            svg,
                            "<circle cx=\"{:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"{colour}\"/>",
                            x + 0.5 * Self::SAMPLE
                        );
                    }
                }
                let _ = writeln!(
                    svg,
                    "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
                    x + Self::SAMPLE + 5.0,
                    y + 4.0,
                    escape(&series.label)
                );
                x += w + Self::GAP;
            }
        }
    }
}

/// A table of coloured cells, e.g. the outcome of runs over two parameters: `cells[row][column]`
/// is a category (an index into the categories given to [`render_grid`]) and a short text.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub title: String,
    /// What the columns and the rows stand for (e.g. `CFL`, `nx`).
    pub column_label: String,
    pub row_label: String,
    pub columns: Vec<String>,
    pub rows: Vec<String>,
    pub cells: Vec<Vec<(usize, String)>>,
}

/// Size of one grid cell [px].
const CELL: (f64, f64) = (120.0, 34.0);

/// The SVG text of grids stacked top to bottom, with a legend of the `categories` (label, colour)
/// at the top.
pub fn render_grid(grids: &[Grid], categories: &[(&str, &str)]) -> String {
    let columns = grids.iter().map(|g| g.columns.len()).max().unwrap_or(0) as f64;
    let width = (MARGIN_LEFT + columns * CELL.0 + MARGIN_RIGHT).max(WIDTH);
    let legend = 40.0;
    let heights: Vec<f64> = grids.iter().map(|g| PANEL_GAP + 24.0 + g.rows.len() as f64 * CELL.1 + 26.0).collect();
    let height = legend + heights.iter().sum::<f64>() + 10.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
         viewBox=\"0 0 {width} {height}\" {FONT} font-size=\"12\">"
    );
    let _ = writeln!(svg, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    let mut x = MARGIN_LEFT;
    for (label, colour) in categories {
        let _ = writeln!(
            svg,
            "<rect x=\"{x:.1}\" y=\"14\" width=\"14\" height=\"14\" fill=\"{colour}\"/>\
             <text x=\"{:.1}\" y=\"26\">{}</text>",
            x + 18.0,
            escape(label)
        );
        x += 18.0 + 7.0 * label.chars().count() as f64 + 18.0;
    }
    let mut top = legend;
    for (grid, h) in grids.iter().zip(&heights) {
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\" font-weight=\"bold\">{}</text>",
            MARGIN_LEFT,
            top + PANEL_GAP - 10.0,
            escape(&grid.title)
        );
        let head = top + PANEL_GAP + 16.0;
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{head:.1}\" text-anchor=\"end\">{} \\ {}</text>",
            MARGIN_LEFT - 8.0,
            escape(&grid.row_label),
            escape(&grid.column_label)
        );
        for (j, c) in grid.columns.iter().enumerate() {
            let _ = writeln!(
                svg,
                "<text x=\"{:.1}\" y=\"{head:.1}\" text-anchor=\"middle\">{}</text>",
                MARGIN_LEFT + (j as f64 + 0.5) * CELL.0,
                escape(c)
            );
        }
        for (i, (r, row)) in grid.rows.iter().zip(&grid.cells).enumerate() {
            let y = head + 8.0 + i as f64 * CELL.1;
            let _ = writeln!(
                svg,
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                MARGIN_LEFT - 8.0,
                y + 0.5 * CELL.1 + 4.0,
                escape(r)
            );
            for (j, (category, text)) in row.iter().enumerate() {
                let colour = categories.get(*category).map_or("#ffffff", |c| c.1);
                let cx = MARGIN_LEFT + j as f64 * CELL.0;
                let _ = writeln!(
                    svg,
                    "<rect x=\"{cx:.1}\" y=\"{y:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{colour}\" \
                     stroke=\"white\" stroke-width=\"2\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" \
                     fill=\"white\" font-weight=\"bold\">{}</text>",
                    CELL.0,
                    CELL.1,
                    cx + 0.5 * CELL.0,
                    y + 0.5 * CELL.1 + 4.0,
                    escape(text)
                );
            }
        }
        top += h;
    }
    svg.push_str("</svg>\n");
    svg
}

/// Smallest and largest finite value; `None` when there is none.
fn data_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |r, v| match r {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

impl Scale {
    /// The page-ready coordinate of a data value: itself, or its log10 (NaN for values ≤ 0).
    fn map(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log if v > 0.0 => v.log10(),
            Scale::Log => f64::NAN,
        }
    }

    /// The axis range and ticks for mapped data in `range` (see [`axis`]); on a log axis the range
    /// is widened to whole decades, with a tick at each.
    fn axis(self, range: Option<(f64, f64)>, round_out: bool) -> ((f64, f64), Ticks) {
        match self {
            Scale::Linear => axis(range, round_out),
            Scale::Log => {
                let (lo, hi) = range.unwrap_or((0.0, 1.0));
                let (lo, mut hi) = (lo.floor(), hi.ceil());
                if hi <= lo {
                    hi = lo + 1.0;
                }
                let values = (lo as i64..=hi as i64).map(|k| k as f64).collect();
                ((lo, hi), Ticks { values, decimals: 0, scientific: false, log: true })
            }
        }
    }
}

/// Tick positions with one label format for all of them.
struct Ticks {
    values: Vec<f64>,
    /// Digits after the point, or after the mantissa's point in scientific notation.
    decimals: usize,
    scientific: bool,
    /// The values are decades (log10 of the data): labelled 10^v.
    log: bool,
}

impl Ticks {
    fn label(&self, v: f64) -> String {
        if self.log {
            let k = v.round() as i32;
            return if (-2..=3).contains(&k) { format!("{}", 10f64.powi(k)) } else { format!("1e{k}") };
        }
        let v = if v == 0.0 { 0.0 } else { v }; // no "-0"
        if self.scientific { format!("{v:.*e}", self.decimals) } else { format!("{v:.*}", self.decimals) }
    }
}

/// The axis range and ticks for data in `range`: steps of 1, 2 or 5 × 10^k, five to eight ticks.
/// With `round_out` (y axes) the range is widened to whole ticks; otherwise (x) it is the data's.
fn axis(range: Option<(f64, f64)>, round_out: bool) -> ((f64, f64), Ticks) {
    let (mut lo, mut hi) = range.unwrap_or((0.0, 1.0));
    if hi - lo <= f64::EPSILON * lo.abs().max(hi.abs()) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo, hi) = (lo - pad, hi + pad);
    }
    let rough = (hi - lo) / 6.0;
    let magnitude = 10f64.powf(rough.log10().floor());
    let step = magnitude * [1.0, 2.0, 5.0, 10.0].into_iter().find(|&m| m * magnitude >= rough).unwrap_or(10.0);
    if round_out {
        (lo, hi) = ((lo / step).floor() * step, (hi / step).ceil() * step);
    }
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let values: Vec<f64> = (first..=last).map(|k| k as f64 * step).collect();
    let biggest = lo.abs().max(hi.abs());
    let scientific = !(1e-3..1e5).contains(&biggest);
    let digits_below = |unit: f64| (-(step / unit).log10().floor()).max(0.0) as usize;
    let decimals = if scientific { digits_below(10f64.powf(biggest.log10().floor())) } else { digits_below(1.0) };
    ((lo, hi), Ticks { values, decimals, scientific, log: false })
}

/// Escapes text for SVG element content.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::assert_well_formed_xml;

    fn sine(label: &str, amplitude: f64) -> Series {
        Series::line(label, (0..=100).map(|k| (k as f64 * 0.1, amplitude * (k as f64 * 0.1).sin())).collect())
    }

    #[test]
    fn ticks_are_round_numbers_covering_the_data() {
        let ((lo, hi), t) = axis(Some((-0.37, 0.81)), true);
        assert_eq!((lo, hi), (-0.4, 1.0));
        assert_eq!(t.values.len(), 8);
        assert_eq!(t.label(t.values[0]), "-0.4");
        assert_eq!(t.label(t.values[2]), "0.0");
        let ((lo, hi), t) = axis(Some((0.0, 40.96)), false);
        assert_eq!((lo, hi), (0.0, 40.96));
        assert_eq!(t.values.iter().map(|&v| t.label(v)).collect::<Vec<_>>(), ["0", "10", "20", "30", "40"]);
        let (_, t) = axis(Some((-3.2e5, 1.1e5)), true);
        assert_eq!(t.label(-3.0e5), "-3e5");
        // A constant series still gets a non-empty axis.
        let ((lo, hi), t) = axis(Some((0.0, 0.0)), true);
        assert!(lo < 0.0 && hi > 0.0 && !t.values.is_empty());
    }

    #[test]
    fn svg_is_well_formed_with_one_line_per_series_and_a_legend() {
        let panels = vec![
            Panel {
                title: "Elevation".into(),
                y_label: "η [m]".into(),
                series: vec![sine("left", 0.2), sine("right", -0.2)],
            },
            Panel { title: "Forces & <moments>".into(), y_label: "F [N]".into(), series: vec![sine("net", 3.0e4)] },
        ];
        let svg = render("time [s]", &panels);
        assert_well_formed_xml(&svg);
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert_eq!(svg.matches("<polyline").count(), 3);
        assert_eq!(svg.matches("<clipPath").count(), 2);
        for text in [">left</text>", ">right</text>", ">net</text>", ">η [m]</text>", ">time [s]</text>"] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert!(svg.contains("Forces &amp; &lt;moments&gt;"));
        // Every polyline has all 101 points, inside the plot area.
        for line in svg.lines().filter(|l| l.starts_with("<polyline")) {
            let points = line.split("points=\"").nth(1).unwrap().trim_end_matches("\"/>");
            let xy: Vec<(f64, f64)> = points
                .split(' ')
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            assert_eq!(xy.len(), 101);
            assert!(xy.iter().all(|&(x, _)| (MARGIN_LEFT..=WIDTH - MARGIN_RIGHT).contains(&x)));
        }
    }

    /// A legend too long for the title line wraps into rows inside the plot's width, between the
    /// title and the plot area, and the panel moves down to make room; a short one stays beside the title.
    #[test]
    fn a_long_legend_wraps_between_the_title_and_the_plot() {
        let many: Vec<Series> = (0..12).map(|k| sine(&format!("delta-midpoint-h1.5 cfl=1 #{k}"), 1.0)).collect();
        let panels = vec![
            Panel { title: "short".into(), y_label: "y".into(), series: vec![sine("a", 1.0)] },
            Panel { title: "long".into(), y_label: "y".into(), series: many },
        ];
        let svg = render("t", &panels);
        assert_well_formed_xml(&svg);
        let number = |line: &str, key: &str| -> f64 {
            line.split(key).nth(1).unwrap().split('"').next().unwrap().parse().unwrap()
        };
        let text_line = |text: &str| svg.lines().find(|l| l.ends_with(&format!(">{text}</text>"))).unwrap();
        let frame_tops: Vec<f64> = svg
            .lines()
            .filter(|l| l.starts_with("<rect") && l.contains("fill=\"none\""))
            .map(|l| number(l, " y=\""))
            .collect();
        assert_eq!(frame_tops.len(), 2);
        // The short legend sits on its title's line.
        assert_eq!(number(text_line("a"), " y=\""), number(text_line("short"), " y=\""));
        // The long one: several rows, every label inside the plot's width, below the title, above the plot.
        let title_y = number(text_line("long"), " y=\"");
        let mut rows: Vec<f64> = Vec::new();
        for k in 0..12 {
            let label = format!("delta-midpoint-h1.5 cfl=1 #{k}");
            let line = text_line(&label);
            let (x, y) = (number(line, " x=\""), number(line, " y=\""));
            let sample = x - Legend::SAMPLE - 5.0;
            assert!(sample >= MARGIN_LEFT && x + CHAR * label.chars().count() as f64 <= WIDTH - MARGIN_RIGHT, "{line}");
            assert!(y > title_y + 10.0 && y < frame_tops[1], "{line}");
            if !rows.contains(&y) {
                rows.push(y);
            }
        }
        assert!(rows.len() >= 3, "{rows:?}");
        let height = number(svg.lines().next().unwrap(), " height=\"");
        assert_eq!(height, 2.0 * (PANEL_HEIGHT + PANEL_GAP) + LEGEND_ROW * rows.len() as f64 + MARGIN_BOTTOM);
        assert_eq!(frame_tops[1] - frame_tops[0], PANEL_HEIGHT + PANEL_GAP + LEGEND_ROW * rows.len() as f64);
    }

    /// A figure's title sits above every panel, escaped, and moves the panels down by its height.
    #[test]
    fn a_title_heads_the_figure() {
        let panels = [Panel { title: "panel".into(), y_label: "y".into(), series: vec![sine("a", 1.0)] }];
        let plain = render("t", &panels);
        let titled = render_with("KOBE × 1 · fill H = 2 m · <delta>", "t", &panels, Axes::default());
        assert_well_formed_xml(&titled);
        let line = titled.lines().find(|l| l.contains(">KOBE × 1 · fill H = 2 m · &lt;delta&gt;</text>")).unwrap();
        let y = |line: &str, key: &str| -> f64 {
            line.split(key).nth(1).unwrap().split('"').next().unwrap().parse().unwrap()
        };
        let frame = |svg: &str| {
            y(svg.lines().find(|l| l.starts_with("<rect") && l.contains("fill=\"none\"")).unwrap(), " y=\"")
        };
        assert!(y(line, " y=\"") < TITLE_HEIGHT);
        assert_eq!(frame(&titled) - frame(&plain), TITLE_HEIGHT);
        assert_eq!(
            y(titled.lines().next().unwrap(), " height=\"") - y(plain.lines().next().unwrap(), " height=\""),
            TITLE_HEIGHT
        );
    }

    #[test]
    fn non_finite_values_break_the_line() {
        let mut s = sine("gap", 1.0);
        s.points[50].1 = f64::NAN;
        let svg = render("t", &[Panel { title: "p".into(), y_label: "y".into(), series: vec![s] }]);
        assert_well_formed_xml(&svg);
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(!svg.contains("NaN"));
    }

    #[test]
    fn grid_has_a_coloured_cell_each_and_a_legend() {
        let grid = Grid {
            title: "map".into(),
            column_label: "CFL".into(),
            row_label: "nx".into(),
            columns: vec!["0.2".into(), "2".into()],
            rows: vec!["20".into()],
            cells: vec![vec![(0, "0.9".into()), (1, "t=0.1 s".into())]],
        };
        let svg = render_grid(&[grid], &[("stable", "#00ff00"), ("blow-up", "#ff0000")]);
        assert_well_formed_xml(&svg);
        assert_eq!(svg.matches("fill=\"#ff0000\"").count(), 2, "legend swatch and one cell");
        assert_eq!(svg.matches("fill=\"#00ff00\"").count(), 2);
        for text in [">stable</text>", ">t=0.1 s</text>", ">nx \\ CFL</text>", ">map</text>"] {
            assert!(svg.contains(text), "missing {text}");
        }
    }

    #[test]
    fn log_log_markers_sit_at_their_decades() {
        let points = vec![(0.1, 1e-3), (1.0, 1e-2), (10.0, 0.0), (100.0, 1e-1)];
        let tags = ["a", "b", "zero", "c"].map(String::from).to_vec();
        let s = Series::markers("runs", points, tags);
        let panel = Panel { title: "p".into(), y_label: "error".into(), series: vec![s] };
        let svg = render_with("", "cost [s]", &[panel], Axes { x: Scale::Log, y: Scale::Log });
        assert_well_formed_xml(&svg);
        // Three markers (the zero is not on a log axis) plus the legend's; no line.
        assert_eq!(svg.matches("<circle").count(), 4);
        assert_eq!(svg.matches("<polyline").count(), 0);
        // Each shown marker carries its own tag; the zero's is not drawn.
        for tag in [">a</text>", ">b</text>", ">c</text>"] {
            assert_eq!(svg.matches(tag).count(), 1, "tag {tag}");
        }
        assert!(!svg.contains(">zero</text>"));
        for label in [">0.1</text>", ">1</text>", ">100</text>", ">1e-3</text>", ">0.01</text>"] {
            assert!(svg.contains(label), "missing tick {label}");
        }
        // Equal ratios are equal distances: the markers of 0.1, 1 and 100 s are evenly spread per decade.
        let cx: Vec<f64> = svg
            .lines()
            .filter(|l| l.starts_with("<circle") && l.contains("r=\"3.5\" fill") && l.contains("stroke=\"none\""))
            .map(|l| l.split("cx=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(cx.len(), 3);
        assert!(((cx[2] - cx[1]) - 2.0 * (cx[1] - cx[0])).abs() < 0.2, "{cx:?}");
    }
}
