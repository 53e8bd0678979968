//! A small raster plotter for the fit figures: panels with axes, "nice" ticks and numbered
//! tick labels, polylines and markers, titles and legends in the 5×7 font of [`crate::font`],
//! written as an RGB PNG by the `png` crate.

use std::path::Path;

use crate::error::{Error, Result};
use crate::font;

/// An RGB colour.
pub type Rgb = [u8; 3];
pub const BLACK: Rgb = [0, 0, 0];
pub const GREY: Rgb = [200, 200, 200];
pub const BLUE: Rgb = [31, 119, 180];
pub const ORANGE: Rgb = [255, 127, 14];
pub const GREEN: Rgb = [44, 160, 44];
pub const RED: Rgb = [214, 39, 40];

/// A white RGB image.
pub struct Canvas {
    pub width: usize,
    pub height: usize,
    pixels: Vec<u8>,
}

impl Canvas {
    pub fn new(width: usize, height: usize) -> Canvas {
        Canvas { width, height, pixels: vec![255; width * height * 3] }
    }

    /// The colour at `(x, y)` (None outside).
    pub fn pixel(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| {
            let k = 3 * (y * self.width + x);
            [self.pixels[k], self.pixels[k + 1], self.pixels[k + 2]]
        })
    }

    fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let k = 3 * (y as usize * self.width + x as usize);
            self.pixels[k..k + 3].copy_from_slice(&c);
        }
    }

    /// A straight line (Bresenham), `thick` pixels wide.
    pub fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: Rgb, thick: i64) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        loop {
            for ox in 0..thick {
                for oy in 0..thick {
                    self.set(x + ox, y + oy, c);
                }
            }
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// Text with its top-left corner at `(x, y)`, each font pixel `scale` pixels.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: Rgb, scale: i64) {
        for (n, ch) in s.chars().enumerate() {
            let g = font::glyph(ch);
            let gx = x + n as i64 * (font::WIDTH as i64 + 1) * scale;
            for (row, bits) in g.iter().enumerate() {
                for col in 0..font::WIDTH {
                    if bits & (1 << (font::WIDTH - 1 - col)) != 0 {
                        for a in 0..scale {
                            for b in 0..scale {
                                self.set(gx + col as i64 * scale + a, y + row as i64 * scale + b, c);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Width of `s` in pixels.
    pub fn text_width(s: &str, scale: i64) -> i64 {
        s.chars().count() as i64 * (font::WIDTH as i64 + 1) * scale
    }

    /// Writes the image as an 8-bit RGB PNG.
    pub fn save(&self, path: &Path) -> Result<()> {
        let io = |e: String| Error::Io { path: path.display().to_string(), reason: e };
        let file = std::fs::File::create(path).map_err(|e| io(e.to_string()))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width as u32, self.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| io(e.to_string()))?;
        w.write_image_data(&self.pixels).map_err(|e| io(e.to_string()))?;
        w.finish().map_err(|e| io(e.to_string()))
    }
}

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

/// About `n` "nice" tick values (1, 2, 5 × 10^k steps) covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= 0.7 * raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A short label for a tick value.
pub fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// Range of finite values with 5 % margins (a unit range around a constant).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-300_f64.max(1e-12 * lo.abs()) {
        return (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0));
    }
    let m = 0.05 * (hi - lo);
    (lo - m, hi + m)
}

/// Draws `panels` stacked vertically, each `panel_height` pixels, `width` wide; writes `path`.
pub fn draw(panels: &[Panel], width: usize, panel_height: usize, path: &Path) -> Result<Canvas> {
    let mut c = Canvas::new(width, panel_height * panels.len().max(1));
    for (k, p) in panels.iter().enumerate() {
        draw_panel(&mut c, p, (k * panel_height) as i64, panel_height as i64);
    }
    c.save(path)?;
    Ok(c)
}

fn draw_panel(c: &mut Canvas, p: &Panel, top: i64, height: i64) {
    let (left, right, up, down) = (90_i64, 20_i64, 30_i64, 45_i64);
    let (x0, x1) = (left, c.width as i64 - right);
    let (y0, y1) = (top + up, top + height - down);
    let (xlo, xhi) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
    let (ylo, yhi) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
    let px = |x: f64| x0 + ((x - xlo) / (xhi - xlo) * (x1 - x0) as f64).round() as i64;
    let py = |y: f64| y1 - ((y - ylo) / (yhi - ylo) * (y1 - y0) as f64).round() as i64;
    // Grid, ticks and labels.
    let xt = nice_ticks(xlo, xhi, 6);
    let yt = nice_ticks(ylo, yhi, 5);
    let step = |t: &[f64]| if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    for &t in &xt {
        let x = px(t);
        c.line((x, y0), (x, y1), GREY, 1);
        c.line((x, y1), (x, y1 + 4), BLACK, 1);
        let s = tick_label(t, step(&xt));
        c.text(x - Canvas::text_width(&s, 1) / 2, y1 + 8, &s, BLACK, 1);
    }
    for &t in &yt {
        let y = py(t);
        c.line((x0, y), (x1, y), GREY, 1);
        c.line((x0 - 4, y), (x0, y), BLACK, 1);
        let s = tick_label(t, step(&yt));
        c.text(x0 - 8 - Canvas::text_width(&s, 1), y - 3, &s, BLACK, 1);
    }
    for (a, b) in [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))] {
        c.line(a, b, BLACK, 1);
    }
    c.text(x0, top + 8, &p.title, BLACK, 2);
    c.text((x0 + x1) / 2 - Canvas::text_width(&p.x_label, 1) / 2, y1 + 24, &p.x_label, BLACK, 1);
    c.text(4, y0 - 14, &p.y_label, BLACK, 1);
    // Data, clipped to the frame.
    let clip = |(x, y): (i64, i64)| (x.clamp(x0, x1), y.clamp(y0, y1));
    for s in &p.series {
        let pts: Vec<(i64, i64)> = s.x.iter().zip(&s.y).filter(|(x, y)| x.is_finite() && y.is_finite()).map(|(x, y)| clip((px(*x), py(*y)))).collect();
        match s.style {
            Style::Line => {
                for w in pts.windows(2) {
                    c.line(w[0], w[1], s.color, 2);
                }
            }
            Style::Markers => {
                for &(x, y) in &pts {
                    c.line((x - 2, y - 2), (x + 2, y + 2), s.color, 1);
                    c.line((x - 2, y + 2), (x + 2, y - 2), s.color, 1);
                }
            }
        }
    }
    // Legend, top right inside the frame.
    for (n, s) in p.series.iter().enumerate() {
        let y = y0 + 8 + 14 * n as i64;
        let x = x1 - 12 - Canvas::text_width(&s.label, 1) - 26;
        match s.style {
            Style::Line => c.line((x, y + 3), (x + 18, y + 3), s.color, 2),
            Style::Markers => {
                c.line((x + 7, y + 1), (x + 11, y + 5), s.color, 1);
                c.line((x + 7, y + 5), (x + 11, y + 1), s.color, 1);
            }
        }
        c.text(x + 24, y, &s.label, BLACK, 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        let t = nice_ticks(0.0, 1.0, 5);
        assert_eq!(t.len(), 6);
        assert!(t.iter().enumerate().all(|(k, v)| (v - 0.2 * k as f64).abs() < 1e-12), "{t:?}");
        let t = nice_ticks(-3.3e-5, 7.1e-5, 5);
        assert!(t.len() >= 4 && t[0] >= -3.3e-5 && *t.last().unwrap() <= 7.1e-5);
        assert_eq!(tick_label(0.5, 0.1), "0.5");
        assert_eq!(tick_label(2e-6, 1e-6), "2e-6");
    }

    #[test]
    fn draws_text_and_lines_in_their_colours() {
        let mut c = Canvas::new(60, 20);
        c.text(1, 1, "E", RED, 1);
        // E's top row is 5 pixels wide.
        assert!((1..6).all(|x| c.pixel(x, 1) == Some(RED)));
        assert_eq!(c.pixel(2, 2), Some([255, 255, 255]));
        c.line((0, 15), (59, 15), BLUE, 1);
        assert!((0..60).all(|x| c.pixel(x, 15) == Some(BLUE)));
    }
}
