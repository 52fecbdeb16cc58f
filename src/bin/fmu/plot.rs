//! Multi-panel line charts with plotters' SVG backend, in the style of the
//! Fig. 3 plots (white background, 2 px lines, boxed legend), with lighter
//! grid lines and a colour-blind-safer palette for the denser figures.
//! Every figure is drawn on a canvas `SCALE` times its size (`write_svg`).

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use std::path::Path;

pub struct Series {
    /// None: no legend entry.
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub width: u32,
    pub opacity: f64,
    /// Small circles at every point (for sweeps on a grid).
    pub dots: bool,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label: Some(label.into()),
            points,
            color,
            width: 2,
            opacity: 1.0,
            dots: false,
        }
    }
    pub fn thin(mut self, width: u32, opacity: f64) -> Self {
        self.width = width;
        self.opacity = opacity;
        self
    }
    pub fn unlabelled(mut self) -> Self {
        self.label = None;
        self
    }
    pub fn with_dots(mut self) -> Self {
        self.dots = true;
        self
    }
}

pub struct Panel {
    pub caption: String,
    pub x_desc: String,
    pub y_desc: String,
    pub series: Vec<Series>,
    pub log_x: bool,
    pub log_y: bool,
    pub y_range: Option<(f64, f64)>,
    /// Points to mark with a cross (e.g. runs that were not steady).
    pub crosses: Vec<(f64, f64, RGBColor)>,
    pub legend: SeriesLabelPosition,
}

impl Panel {
    pub fn new(caption: impl Into<String>, x_desc: &str, y_desc: &str) -> Self {
        Self {
            caption: caption.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            series: Vec::new(),
            log_x: false,
            log_y: false,
            y_range: None,
            crosses: Vec::new(),
            legend: SeriesLabelPosition::UpperRight,
        }
    }
}

/// A colour per curve: blue, red, green, orange, purple, brown, then grey.
pub fn color(k: usize) -> RGBColor {
    const COLORS: [RGBColor; 6] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
    ];
    COLORS.get(k).copied().unwrap_or(RGBColor(127, 127, 127))
}

/// Stairs through (t, value) samples, for a signal that holds between points.
pub fn stairs(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * points.len());
    for (k, p) in points.iter().enumerate() {
        if k > 0 {
            out.push((p.0, points[k - 1].1));
        }
        out.push(*p);
    }
    out
}

/// plotters' SVG backend writes whole-pixel coordinates, which turns a
/// smooth curve into a staircase. So a figure of `size` is drawn on a canvas
/// `SCALE` times larger (every length in it goes through `px`) and its
/// `width` and `height` are set back to `size`: the viewBox keeps the drawn
/// coordinates, which the viewer then places to a quarter of a pixel.
pub const SCALE: u32 = 4;

/// A length of the figure (pixels at its shown size) on the drawn canvas.
pub const fn px(length: u32) -> u32 {
    length * SCALE
}

/// A font of `size` pixels at the figure's shown size.
pub fn font(size: u32) -> (&'static str, u32) {
    ("sans-serif", px(size))
}

pub type Canvas<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Draws a figure of `size` (shown pixels) with `draw` on the larger canvas
/// and writes it to `path` at its shown size.
pub fn write_svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Canvas) -> Result<(), String>,
) -> Result<(), String> {
    let canvas = (px(size.0), px(size.1));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, canvas).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    let drawn = format!("<svg width=\"{}\" height=\"{}\" ", canvas.0, canvas.1);
    let shown = format!("<svg width=\"{}\" height=\"{}\" ", size.0, size.1);
    let body = text.strip_prefix(&drawn).ok_or_else(|| {
        format!(
            "{}: the SVG backend wrote an unexpected header",
            path.display()
        )
    })?;
    std::fs::write(path, shown + body).map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes the panels in a grid of `rows` x `cols` into one SVG.
pub fn plot(
    path: &Path,
    title: &str,
    panels: &[Panel],
    (rows, cols): (usize, usize),
    size: (u32, u32),
) -> Result<(), String> {
    write_svg(path, size, |root| {
        let root = root.titled(title, font(22)).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((rows, cols));
        for (panel, area) in panels.iter().zip(&areas) {
            draw_panel(area, panel)?;
        }
        Ok(())
    })
}

/// The axes and grid of every chart: light grid lines, labels and ticks at
/// the figure's shown size.
pub fn configure_mesh<X, Y>(
    chart: &mut ChartContext<SVGBackend, Cartesian2d<X, Y>>,
    x_desc: &str,
    y_desc: &str,
    grid: (RGBColor, RGBColor),
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .bold_line_style(grid.0.stroke_width(px(1)))
        .light_line_style(grid.1.stroke_width(px(1)))
        .axis_style(BLACK.stroke_width(px(1)))
        .set_all_tick_mark_size(px(5))
        .label_style(font(12))
        .axis_desc_style(font(12))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(|e| e.to_string())
}

/// The boxed legend of every chart.
pub fn draw_legend<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(position)
        .margin(px(10))
        .legend_area_size(px(30))
        .label_font(font(12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK.stroke_width(px(1)))
        .draw()
        .map_err(|e| e.to_string())
}

/// A legend entry: a short line in the series' style.
pub fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + px(20) as i32, y)], style)
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in panel.series.iter().flat_map(|s| s.points.iter()) {
        if !x.is_finite() || !y.is_finite() || (panel.log_y && *y <= 0.0) {
            continue;
        }
        x_lo = x_lo.min(*x);
        x_hi = x_hi.max(*x);
        y_lo = y_lo.min(*y);
        y_hi = y_hi.max(*y);
    }
    if !x_lo.is_finite() {
        (x_lo, x_hi, y_lo, y_hi) = (0.0, 1.0, 0.0, 1.0);
    }
    if let Some(r) = panel.y_range {
        (y_lo, y_hi) = r;
    } else if panel.log_y {
        (y_lo, y_hi) = (y_lo / 1.2, y_hi * 1.2);
    } else {
        let m = 0.05 * (y_hi - y_lo).max(1e-12);
        (y_lo, y_hi) = (y_lo - m, y_hi + m);
    }
    ((x_lo, x_hi), (y_lo, y_hi))
}

/// Ticks of a log axis: labelled at 1, 2 and 5 per decade, light lines at
/// 1 to 9 (plotters' own log ticks repeat the decade's label).
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi {
        for m in 1..10 {
            let v = m as f64 * decade;
            if v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9) {
                light.push(v);
                if [1, 2, 5].contains(&m) {
                    bold.push(v);
                }
            }
        }
        decade *= 10.0;
    }
    (bold, light)
}

fn draw_panel(area: &Canvas, panel: &Panel) -> Result<(), String> {
    let ((x_lo, x_hi), (y_lo, y_hi)) = bounds(panel);
    let log = |lo: f64, hi: f64| {
        let (bold, light) = log_ticks(lo, hi);
        (lo..hi)
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light)
    };
    match (panel.log_x, panel.log_y) {
        (false, false) => draw_in(area, panel, x_lo..x_hi, y_lo..y_hi),
        (true, false) => draw_in(area, panel, log(x_lo, x_hi), y_lo..y_hi),
        (false, true) => draw_in(area, panel, x_lo..x_hi, log(y_lo, y_hi)),
        (true, true) => draw_in(area, panel, log(x_lo, x_hi), log(y_lo, y_hi)),
    }
}

fn draw_in<X, Y>(area: &Canvas, panel: &Panel, x: X, y: Y) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, font(17))
        .margin(px(10))
        .x_label_area_size(px(40))
        .y_label_area_size(px(60))
        .build_cartesian_2d(x, y)
        .map_err(|e| e.to_string())?;
    configure_mesh(
        &mut chart,
        &panel.x_desc,
        &panel.y_desc,
        (RGBColor(200, 200, 200), RGBColor(238, 238, 238)),
    )?;
    let finite = |s: &Series| -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite() && !(panel.log_y && *y <= 0.0))
            .collect()
    };
    for s in &panel.series {
        let color = s.color.mix(s.opacity);
        let style = color.stroke_width(px(s.width));
        let points = finite(s);
        let drawn = chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map_err(|e| e.to_string())?;
        if let Some(label) = &s.label {
            drawn.label(label.clone()).legend(legend_line(style));
        }
        if s.dots {
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|p| Circle::new(*p, px(2), color.filled())),
                )
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .draw_series(
            panel
                .crosses
                .iter()
                .filter(|(x, y, _)| x.is_finite() && y.is_finite())
                .map(|(x, y, c)| Cross::new((*x, *y), px(5), c.stroke_width(px(2)))),
        )
        .map_err(|e| e.to_string())?;
    if panel.series.iter().any(|s| s.label.is_some()) {
        draw_legend(&mut chart, panel.legend.clone())?;
    }
    Ok(())
}
