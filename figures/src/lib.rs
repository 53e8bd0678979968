//! The project's figures drawn in Rust (`identify`'s fits, `cosim linearize --bode`), by
//! `plotters`: panels stacked vertically, each with a title, axes with plotters' 1-2-5 ticks,
//! axis labels with their units, polylines or markers and a legend in a corner clear of the
//! data; written as an RGB PNG by the `png` crate.
//!
//! Text is DejaVu Sans (`fonts/DejaVuSans.ttf`, its licence beside it), embedded in the binary,
//! registered with plotters' `ab_glyph` font support (which sizes the text for the layout) and
//! rasterised by `ab_glyph`: labels print exactly as written (`t [ms]`, `Q [l/min]`, `x [µm]`,
//! `m³/(s·√Pa)`, `Δp`, `K₀`) on any machine, with no system font, fontconfig or native library.
//!
//! [`Typeset`] places the glyphs: plotters 0.3.7's `ab_glyph` glue draws each glyph flush
//! with its pen position, dropping the glyph's left side bearing, so narrow letters sit
//! unevenly ("m ain", "fi t"). The wrapper hands every shape to the bitmap backend and draws
//! text itself, each glyph at its own pixel bounds, with the same advance widths and box height
//! plotters lays out with.

pub mod icon;

use std::path::Path;
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind};

/// DejaVu Sans 2.37 (Debian's fonts-dejavu-core), the only font the plots use.
pub const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The family name under which [`FONT`] is registered: plotters' default, so every text
/// plotters draws by itself (tick labels included) uses it too.
const FAMILY: &str = "sans-serif";

/// An RGB colour.
pub type Rgb = [u8; 3];
pub const BLACK: Rgb = [0, 0, 0];
pub const GREY: Rgb = [200, 200, 200];
pub const BLUE: Rgb = [31, 119, 180];
pub const ORANGE: Rgb = [255, 127, 14];
pub const GREEN: Rgb = [44, 160, 44];
pub const RED: Rgb = [214, 39, 40];

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    Markers,
}

/// One data series of a panel.
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub color: Rgb,
    pub style: Style,
}

/// One panel: title, axis labels and series.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// An axis label: the quantity's symbol and its unit in brackets, both exactly as given
/// (`axis_label("t", "ms")` is `t [ms]`; no unit, no brackets). The same form as the CSV
/// headers.
pub fn axis_label(quantity: &str, unit: &str) -> String {
    if unit.is_empty() {
        quantity.to_string()
    } else {
        format!("{quantity} [{unit}]")
    }
}

/// Superscript form of an integer exponent (`-7` as `⁻⁷`).
fn superscript(e: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits = e
        .unsigned_abs()
        .to_string()
        .chars()
        .filter_map(|c| c.to_digit(10))
        .map(|d| DIGITS[d as usize])
        .collect::<String>();
    if e < 0 {
        format!("⁻{digits}")
    } else {
        digits
    }
}

/// A short label for a tick value on an axis whose ticks are `step` apart: plain decimals
/// between 10⁻³ and 10⁵, else `m·10ᵉ` (`2.5·10⁻⁷`); the minus sign is U+2212.
pub fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 || v.abs() < 1e-9 * step.abs() {
        return "0".into();
    }
    let a = v.abs();
    let s = if (1e-3..1e5).contains(&a) {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        let e = a.log10().floor() as i32;
        // The mantissa to the step's precision (at most 3 significant digits).
        let m = v / 10f64.powi(e);
        let digits = ((e as f64 - step.log10().floor()).max(0.0) as usize).min(2);
        let mut m = format!("{m:.digits$}");
        if m.contains('.') {
            m = m.trim_end_matches('0').trim_end_matches('.').to_string();
        }
        if m == "1" || m == "-1" {
            format!("{}10{}", if m == "-1" { "-" } else { "" }, superscript(e))
        } else {
            format!("{m}·10{}", superscript(e))
        }
    };
    s.replace('-', "−")
}

/// Range of finite values with 5 % margins (a unit range around a constant).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300_f64.max(1e-12 * lo.abs()) {
        return (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0));
    }
    let m = 0.05 * (hi - lo);
    (lo - m, hi + m)
}

/// Registers [`FONT`] with plotters, once per process.
fn font() -> std::result::Result<(), String> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the embedded DejaVu Sans font does not parse".to_string())
        })
        .clone()
}

fn colour(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Every text of `panels` (titles, axis labels, legends), for the glyph check.
fn texts(panels: &[Panel]) -> impl Iterator<Item = &str> {
    panels.iter().flat_map(|p| {
        [p.title.as_str(), p.x_label.as_str(), p.y_label.as_str()]
            .into_iter()
            .chain(p.series.iter().map(|s| s.label.as_str()))
    })
}

/// Errors naming the first character of `text` that [`FONT`] has no glyph for (it would be
/// drawn as an empty box): the labels are written in the code, so a test run catches one.
pub fn check_glyphs<'a>(
    text: impl IntoIterator<Item = &'a str>,
) -> std::result::Result<(), String> {
    let font = FontRef::try_from_slice(FONT).map_err(|e| format!("the embedded font: {e}"))?;
    for s in text {
        if let Some(c) = s
            .chars()
            .find(|c| !c.is_control() && font.glyph_id(*c).0 == 0)
        {
            return Err(format!(
                "DejaVu Sans has no glyph for {c:?} (U+{:04X}) in the label `{s}`",
                c as u32
            ));
        }
    }
    Ok(())
}

/// The bitmap backend with text drawn glyph by glyph by `ab_glyph` (see the module docs).
pub struct Typeset<'a> {
    inner: BitMapBackend<'a>,
    font: FontRef<'static>,
}

type BitMapError = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

impl<'a> Typeset<'a> {
    /// Draws into `pixels` (RGB, `3·width·height` bytes) with [`FONT`].
    pub fn new(pixels: &'a mut [u8], size: (u32, u32)) -> std::result::Result<Typeset<'a>, String> {
        let font = FontRef::try_from_slice(FONT).map_err(|e| format!("the embedded font: {e}"))?;
        Ok(Typeset {
            inner: BitMapBackend::with_buffer(pixels, size),
            font,
        })
    }

    /// The pen positions of `text`'s glyphs at `size` pixels and the advance width, as
    /// plotters measures it (advances plus kerning).
    fn layout(&self, text: &str, size: f64) -> (Vec<ab_glyph::Glyph>, f32) {
        let scale = PxScale::from(size as f32);
        let font = self.font.as_scaled(scale);
        let (mut pen, mut prev, mut glyphs) = (0.0_f32, None, Vec::new());
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            glyphs.push(id.with_scale_and_position(scale, ab_glyph::point(pen, font.ascent())));
            pen += font.h_advance(id);
            prev = Some(id);
        }
        (glyphs, pen)
    }

    /// Width and height of the box plotters reserves for `text` (its `ab_glyph` measure: the
    /// advance width, and `size/1.24` as the height above the baseline).
    fn text_box(&self, text: &str, size: f64) -> (i32, i32) {
        (self.layout(text, size).1 as i32, (size / 1.24) as i32)
    }
}

impl DrawingBackend for Typeset<'_> {
    type ErrorType = BitMapError;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.draw_rect(a, b, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        c: BackendCoord,
        r: u32,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.draw_circle(c, r, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> std::result::Result<(u32, u32), DrawingErrorKind<BitMapError>> {
        let (w, h) = self.text_box(text, style.size());
        Ok((w.max(0) as u32, h.max(0) as u32))
    }

    /// `text` anchored at `pos` as plotters asks (left/centre/right, top/centre/bottom of the
    /// box, rotated by the style's transform); the baseline is the bottom of the box.
    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> std::result::Result<(), DrawingErrorKind<BitMapError>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size();
        let (width, height) = self.text_box(text, size);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        // The glyphs are laid out with the baseline at the font's ascent; shift it to the box's
        // bottom edge.
        let ascent = self.font.as_scaled(PxScale::from(size as f32)).ascent();
        let dy = dy + height - ascent.round() as i32;
        let transform = style.transform();
        let (w, h) = self.get_size();
        let (glyphs, _) = self.layout(text, size);
        let mut result = Ok(());
        for glyph in glyphs {
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue;
            };
            let bounds = outline.px_bounds();
            let (x0, y0) = (bounds.min.x as i32 + dx, bounds.min.y as i32 + dy);
            outline.draw(|x, y, coverage| {
                let (x, y) = transform.transform(x0 + x as i32, y0 + y as i32);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if result.is_ok()
                    && coverage > 0.0
                    && x >= 0
                    && y >= 0
                    && x < w as i32
                    && y < h as i32
                {
                    let c = BackendColor {
                        alpha: color.alpha * f64::from(coverage.min(1.0)),
                        rgb: color.rgb,
                    };
                    result = self.inner.draw_pixel((x, y), c);
                }
            });
        }
        result
    }
}

/// Draws `panels` stacked vertically, each `panel_height` pixels, `width` wide, into an RGB
/// buffer (`3·width·height` bytes, rows top to bottom).
pub fn render(
    panels: &[Panel],
    width: u32,
    panel_height: u32,
) -> std::result::Result<Vec<u8>, String> {
    font()?;
    check_glyphs(texts(panels))?;
    let height = panel_height * panels.len().max(1) as u32;
    let mut pixels = vec![255; 3 * width as usize * height as usize];
    {
        let root = Typeset::new(&mut pixels, (width, height))?.into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        for (area, panel) in root
            .split_evenly((panels.len().max(1), 1))
            .iter()
            .zip(panels)
        {
            draw_panel(area, panel).map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(pixels)
}

/// Draws `panels` (see [`render`]) and writes them to `path` as an 8-bit RGB PNG; the error
/// says what failed (the caller names the file).
pub fn draw(
    panels: &[Panel],
    width: u32,
    panel_height: u32,
    path: &Path,
) -> std::result::Result<(), String> {
    let pixels = render(panels, width, panel_height)?;
    let height = panel_height * panels.len().max(1) as u32;
    let bytes = png_bytes(&pixels, width, height)?;
    std::fs::write(path, bytes).map_err(|e| e.to_string())
}

/// An RGB buffer (`3·width·height` bytes) as an 8-bit RGB PNG.
pub(crate) fn png_bytes(
    pixels: &[u8],
    width: u32,
    height: u32,
) -> std::result::Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(pixels).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// Text sizes (pixels) and the panel layout around the plotting area.
const TITLE_PX: u32 = 17;
const LABEL_PX: u32 = 13;
const AXIS_PX: u32 = 15;
const MARGIN: (u32, u32, u32, u32) = (8, 18, 4, 4); // left, right, top, bottom
const X_LABEL_AREA: u32 = 42;
const Y_LABEL_AREA: u32 = 78;

/// The four corners a legend may take, in order of preference.
const CORNERS: [SeriesLabelPosition; 4] = [
    SeriesLabelPosition::UpperRight,
    SeriesLabelPosition::UpperLeft,
    SeriesLabelPosition::LowerRight,
    SeriesLabelPosition::LowerLeft,
];

/// Where the legend goes and how much head room the y axis gets for it: a corner whose box
/// (`frac`: its width and height as fractions of the plotting area) covers no data, else the
/// upper corner that needs the least extra range on top (a fraction of the y span) to clear
/// the data under it.
fn legend_place(points: &[(f64, f64)], frac: (f64, f64)) -> (SeriesLabelPosition, f64) {
    let (bw, bh) = (frac.0.min(1.0), frac.1.min(0.9));
    let in_band = |(x, _): &(f64, f64), right: bool| if right { *x >= 1.0 - bw } else { *x <= bw };
    for (k, corner) in CORNERS.iter().enumerate() {
        let (right, upper) = (k % 2 == 0, k < 2);
        let clear = !points
            .iter()
            .any(|pt| in_band(pt, right) && if upper { pt.1 >= 1.0 - bh } else { pt.1 <= bh });
        if clear {
            return (corner.clone(), 0.0);
        }
    }
    // Head room: the highest point under the box must end below it, y/(1 + e) <= 1 - bh.
    let need = |right: bool| {
        let top = points
            .iter()
            .filter(|pt| in_band(pt, right))
            .fold(0.0_f64, |a, pt| a.max(pt.1));
        (top / (1.0 - bh) - 1.0).max(0.0)
    };
    let (r, l) = (need(true), need(false));
    if r <= l {
        (SeriesLabelPosition::UpperRight, r)
    } else {
        (SeriesLabelPosition::UpperLeft, l)
    }
}

/// The advance width of `text` at `size` pixels in [`FONT`].
fn text_width(text: &str, size: f64) -> f64 {
    FontRef::try_from_slice(FONT).map_or(0.0, |font| {
        let font = font.as_scaled(PxScale::from(size as f32));
        text.chars()
            .map(|c| f64::from(font.h_advance(font.glyph_id(c))))
            .sum()
    })
}

type PlotResult<T> = std::result::Result<T, DrawingAreaErrorKind<BitMapError>>;

fn draw_panel(
    area: &DrawingArea<Typeset<'_>, plotters::coord::Shift>,
    p: &Panel,
) -> PlotResult<()> {
    let (xlo, xhi) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
    let (ylo, mut yhi) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
    // The legend's box as plotters sizes it (lines of 1.25 × the text box, a 30 px sample,
    // 10 px margins, 5 px from the frame) against the plotting area.
    let labels: Vec<&str> = p
        .series
        .iter()
        .map(|s| s.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    let (w, h) = area.dim_in_pixel();
    let plot_w = f64::from(w.saturating_sub(MARGIN.0 + MARGIN.1 + Y_LABEL_AREA)).max(1.0);
    let plot_h =
        f64::from(h.saturating_sub(MARGIN.2 + MARGIN.3 + X_LABEL_AREA + TITLE_PX + 10)).max(1.0);
    let text_h = (f64::from(LABEL_PX) / 1.24).floor();
    let box_w = labels
        .iter()
        .map(|l| text_width(l, f64::from(LABEL_PX)))
        .fold(0.0, f64::max)
        + 30.0
        + 20.0
        + 8.0;
    let box_h = labels.len() as f64 * 1.25 * text_h + 20.0 + 8.0;
    let points: Vec<(f64, f64)> = p
        .series
        .iter()
        .flat_map(|s| s.x.iter().zip(&s.y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| ((x - xlo) / (xhi - xlo), (y - ylo) / (yhi - ylo)))
        .collect();
    let (corner, head_room) = legend_place(&points, (box_w / plot_w, box_h / plot_h));
    yhi += head_room * (yhi - ylo);
    // The tick values plotters will draw (its own 1-2-5 choice for at most N labels), so the
    // labels get the decimals their step needs.
    let (nx, ny) = (8, 6);
    let ticks = |lo: f64, hi: f64, n: usize| RangedCoordf64::from(lo..hi).key_points(n);
    let step = |t: &[f64]| if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    let (xs, ys) = (step(&ticks(xlo, xhi, nx)), step(&ticks(ylo, yhi, ny)));
    let x_fmt = move |v: &f64| tick_label(*v, xs);
    let y_fmt = move |v: &f64| tick_label(*v, ys);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, TITLE_PX).into_font())
        .margin_left(MARGIN.0)
        .margin_right(MARGIN.1)
        .margin_top(MARGIN.2)
        .margin_bottom(MARGIN.3)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(xlo..xhi, ylo..yhi)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .x_labels(nx)
        .y_labels(ny)
        .max_light_lines(0)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FAMILY, LABEL_PX).into_font())
        .axis_desc_style((FAMILY, AXIS_PX).into_font())
        .bold_line_style(colour(GREY))
        .axis_style(colour(BLACK))
        .draw()?;
    let clip = |v: f64, lo: f64, hi: f64| v.clamp(lo, hi);
    let mut any_label = false;
    for s in &p.series {
        let c = colour(s.color);
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (clip(*x, xlo, xhi), clip(*y, ylo, yhi)))
                .collect();
        let drawn = match s.style {
            Style::Line => chart.draw_series(LineSeries::new(pts, c.stroke_width(2)))?,
            Style::Markers => chart.draw_series(
                pts.into_iter()
                    .map(|pt| Cross::new(pt, 3, c.stroke_width(1))),
            )?,
        };
        if !s.label.is_empty() {
            any_label = true;
            match s.style {
                Style::Line => drawn.label(&s.label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                }),
                Style::Markers => drawn
                    .label(&s.label)
                    .legend(move |(x, y)| Cross::new((x + 10, y), 4, c.stroke_width(1))),
            };
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .position(corner)
            .background_style(WHITE.mix(0.85))
            .border_style(colour(GREY))
            .label_font((FAMILY, LABEL_PX).into_font())
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short_and_typeset() {
        assert_eq!(tick_label(0.5, 0.1), "0.5");
        assert_eq!(tick_label(-0.5, 0.1), "−0.5");
        assert_eq!(tick_label(150.0, 50.0), "150");
        assert_eq!(tick_label(2e-6, 1e-6), "2·10⁻⁶");
        assert_eq!(tick_label(2.5e-7, 5e-8), "2.5·10⁻⁷");
        assert_eq!(tick_label(1e-7, 5e-8), "10⁻⁷");
        assert_eq!(tick_label(3e5, 1e5), "3·10⁵");
        assert_eq!(tick_label(1e-20, 0.1), "0");
    }

    #[test]
    fn axis_labels_keep_case_and_symbols() {
        assert_eq!(axis_label("t", "ms"), "t [ms]");
        assert_eq!(axis_label("Q", "L/min"), "Q [L/min]");
        assert_eq!(axis_label("x_p", "µm"), "x_p [µm]");
        assert_eq!(axis_label("Q/s(Δp)", "m³/(s·√Pa)"), "Q/s(Δp) [m³/(s·√Pa)]");
        assert_eq!(axis_label("count", ""), "count");
    }

    /// One panel with `text` as title and both axis labels, `line` drawn in blue.
    fn panel(text: &str) -> Panel {
        Panel {
            title: text.into(),
            x_label: text.into(),
            y_label: text.into(),
            series: vec![Series {
                label: text.into(),
                x: vec![0.0, 1.0],
                y: vec![0.0, 1.0],
                color: BLUE,
                style: Style::Line,
            }],
        }
    }

    #[test]
    fn renders_the_requested_size_with_lines_and_text() {
        let px = render(&[panel("t [ms]"), panel("Q [l/min]")], 400, 200).unwrap();
        assert_eq!(px.len(), 3 * 400 * 400);
        let count = |c: Rgb| px.chunks(3).filter(|p| *p == c).count();
        assert!(
            count(BLUE) > 300,
            "the series line and its legend: {}",
            count(BLUE)
        );
        // Text is anti-aliased: count dark pixels.
        let dark = px.chunks(3).filter(|p| p.iter().all(|v| *v < 100)).count();
        assert!(dark > 1000, "axes, ticks and labels: {dark}");
    }

    #[test]
    fn text_prints_as_written_not_upper_cased() {
        // The old bitmap font drew `ms` as `MS`; a real font draws them differently.
        let a = render(&[panel("t [ms]")], 300, 150).unwrap();
        let b = render(&[panel("t [MS]")], 300, 150).unwrap();
        assert_ne!(a, b);
        let c = render(&[panel("x [µm]")], 300, 150).unwrap();
        let d = render(&[panel("x [um]")], 300, 150).unwrap();
        assert_ne!(c, d, "µ is drawn as itself");
    }

    #[test]
    fn the_legend_takes_a_free_corner_or_makes_head_room() {
        // Data along the diagonal from lower left to upper right: the upper left is free.
        let diagonal: Vec<(f64, f64)> = (0..=100)
            .map(|k| (k as f64 / 100.0, k as f64 / 100.0))
            .collect();
        assert_eq!(
            legend_place(&diagonal, (0.3, 0.2)),
            (SeriesLabelPosition::UpperLeft, 0.0)
        );
        // A band across the whole width between 0.1 and 0.9: no corner is free; the y range
        // grows so that 0.9 ends below the box, 0.9/(1 + e) = 1 - 0.2.
        let band: Vec<(f64, f64)> = (0..=100)
            .map(|k| (k as f64 / 100.0, if k % 2 == 0 { 0.1 } else { 0.9 }))
            .collect();
        let (corner, e) = legend_place(&band, (0.3, 0.2));
        assert_eq!(corner, SeriesLabelPosition::UpperRight);
        assert!((e - (0.9 / 0.8 - 1.0)).abs() < 1e-12, "{e}");
    }

    #[test]
    fn the_font_has_every_character_the_labels_use() {
        // Letters of both cases, digits, the punctuation of units and formulas, and the
        // symbols the figures and tick labels use.
        let text =
            "abcdefghijklmnopqrstuvwxyz ABCDEFGHIJKLMNOPQRSTUVWXYZ 0123456789 .,:;-+−=()[]|/%_ \
                    µ ² ³ · √ Δ σ φ′ ⁰¹²³⁴⁵⁶⁷⁸⁹⁻ ₀₁₂ ×";
        check_glyphs([text]).unwrap();
        let e = check_glyphs(["ok", "Kanji 漢"]).unwrap_err();
        assert!(e.contains("U+6F22") && e.contains("`Kanji 漢`"), "{e}");
        let mut p = panel("t [ms]");
        p.series[0].label = "\u{10FFFD}".into();
        assert!(render(&[p], 200, 100).unwrap_err().contains("U+10FFFD"));
    }
}
