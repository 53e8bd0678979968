//! The block icons of the FMUs (`model.png` in FMI 2.0 archives, `terminalsAndIcons/icon.png`
//! in FMI 3.0 ones): each model's symbol drawn with plotters' shapes on a 256 × 256 canvas,
//! encoded as an 8-bit RGB PNG. Drawn from these sources alone (no clock, no system font), so
//! the same sources give the same bytes.

use plotters::prelude::*;

/// Which symbol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Icon {
    /// The servovalve over the cylinder, its piston and rod pushing a load.
    Servo,
    /// The joint-space law: reference and measurement into a summing junction, the law's
    /// block, the valve current out.
    Law,
    /// The 6-6 Stewart–Gough platform: base, moving plate, six legs.
    Platform,
    /// The law over the platform: the law's block above a small platform.
    PlatformLaw,
}

/// The icons' side, in pixels.
pub const SIZE: u32 = 256;

const INK: RGBColor = RGBColor(20, 50, 110);
const OIL: RGBColor = RGBColor(230, 160, 40);
const STEEL: RGBColor = RGBColor(190, 200, 215);
const SIGNAL: RGBColor = RGBColor(200, 40, 40);

type Area<'a> = DrawingArea<crate::Typeset<'a>, plotters::coord::Shift>;
type Drawn = std::result::Result<(), String>;

fn e(err: impl std::fmt::Display) -> String {
    err.to_string()
}

fn line(area: &Area, points: &[(i32, i32)], color: RGBColor, width: u32) -> Drawn {
    area.draw(&PathElement::new(
        points.to_vec(),
        color.stroke_width(width),
    ))
    .map_err(e)
}

fn boxed(area: &Area, a: (i32, i32), b: (i32, i32), fill: RGBColor) -> Drawn {
    area.draw(&Rectangle::new([a, b], fill.filled()))
        .map_err(e)?;
    area.draw(&Rectangle::new([a, b], INK.stroke_width(4)))
        .map_err(e)
}

fn arrow(area: &Area, from: (i32, i32), to: (i32, i32), color: RGBColor) -> Drawn {
    line(area, &[from, to], color, 4)?;
    let (dx, dy) = ((to.0 - from.0) as f64, (to.1 - from.1) as f64);
    let n = (dx * dx + dy * dy).sqrt().max(1.0);
    let (ux, uy) = (dx / n, dy / n);
    let head = |s: f64| {
        (
            to.0 - (12.0 * ux - s * 7.0 * uy) as i32,
            to.1 - (12.0 * uy + s * 7.0 * ux) as i32,
        )
    };
    area.draw(&Polygon::new(
        vec![to, head(1.0), head(-1.0)],
        color.filled(),
    ))
    .map_err(e)
}

fn text(area: &Area, s: &str, at: (i32, i32), px: f64, color: RGBColor) -> Drawn {
    let style = TextStyle::from((crate::FAMILY, px).into_font()).color(&color);
    area.draw(&Text::new(s.to_owned(), at, style)).map_err(e)
}

/// The servovalve (a spool in its body, the current entering) over the cylinder (two
/// chambers of oil, the piston, the rod, the load).
fn servo(area: &Area) -> Drawn {
    // Cylinder, chambers, piston and rod.
    boxed(area, (28, 140), (188, 206), OIL)?;
    boxed(area, (96, 144), (112, 202), STEEL)?;
    boxed(area, (112, 166), (228, 180), STEEL)?;
    boxed(area, (212, 128), (244, 218), STEEL)?;
    // The valve body with its spool, its ports down to the chambers.
    boxed(area, (52, 58), (164, 102), STEEL)?;
    for x in [70, 108, 146] {
        boxed(area, (x - 8, 66), (x + 8, 94), INK)?;
    }
    line(area, &[(70, 102), (70, 140)], OIL, 8)?;
    line(area, &[(146, 102), (146, 140)], OIL, 8)?;
    // The current in.
    arrow(area, (8, 36), (52, 66), SIGNAL)?;
    text(area, "i", (14, 44), 30.0, SIGNAL)
}

/// The law: a summing junction of reference and measurement, the law's block, the current out.
fn law(area: &Area, y: i32, scale: f64) -> Drawn {
    // x scaled about the centre, lengths by `scale`.
    let s = |v: f64| (v * scale + (1.0 - scale) * 128.0) as i32;
    let (cx, cy, r) = (s(62.0), y, (20.0 * scale) as i32);
    area.draw(&Circle::new((cx, cy), r, WHITE.filled()))
        .map_err(e)?;
    area.draw(&Circle::new((cx, cy), r, INK.stroke_width(4)))
        .map_err(e)?;
    line(area, &[(cx - r / 2, cy), (cx + r / 2, cy)], INK, 3)?;
    line(area, &[(cx, cy - r / 2), (cx, cy + r / 2)], INK, 3)?;
    arrow(area, (s(4.0), cy), (cx - r, cy), SIGNAL)?;
    let d = |v: f64| (v * scale) as i32;
    arrow(area, (cx, cy + d(64.0)), (cx, cy + r), SIGNAL)?;
    boxed(
        area,
        (s(112.0), cy - d(38.0)),
        (s(196.0), cy + d(38.0)),
        STEEL,
    )?;
    text(area, "F", (s(136.0), cy - d(26.0)), 48.0 * scale, INK)?;
    arrow(area, (cx + r, cy), (s(112.0), cy), SIGNAL)?;
    arrow(area, (s(196.0), cy), (s(252.0), cy), SIGNAL)
}

/// The platform in perspective: the base and the plate (hexagons of their joints, seen from
/// above at a slant) and the six legs of the 6-6 arrangement, each base joint pair feeding the
/// two neighbouring plate joint pairs.
fn platform(area: &Area, top: i32, scale: f64) -> Drawn {
    use std::f64::consts::PI;
    let cx = 128.0;
    let (base_y, plate_y) = (
        f64::from(top) + 150.0 * scale,
        f64::from(top) + 40.0 * scale,
    );
    let (base_r, plate_r) = (104.0 * scale, 70.0 * scale);
    let point = |angle: f64, r: f64, y: f64| {
        (
            (cx + r * angle.cos()) as i32,
            (y + 0.32 * r * angle.sin()) as i32,
        )
    };
    // Pair j, side s (±1): base pairs at 120° spacing, plate pairs between them.
    let base = |j: usize, s: f64| {
        point(
            2.0 * PI / 3.0 * j as f64 + PI / 6.0 + s * 0.22,
            base_r,
            base_y,
        )
    };
    let plate = |j: usize, s: f64| {
        point(
            2.0 * PI / 3.0 * j as f64 + PI / 2.0 + s * 0.38,
            plate_r,
            plate_y,
        )
    };
    let hexagon = |corner: &dyn Fn(usize, f64) -> (i32, i32)| -> Vec<(i32, i32)> {
        (0..3)
            .flat_map(|j| [corner(j, -1.0), corner(j, 1.0)])
            .collect()
    };
    let floor = hexagon(&base);
    area.draw(&Polygon::new(floor.clone(), STEEL.filled()))
        .map_err(e)?;
    let mut edge = floor;
    edge.push(edge[0]);
    line(area, &edge, INK, 3)?;
    for j in 0..3 {
        for (b, p) in [
            (base(j, 1.0), plate(j, -1.0)),
            (base(j, -1.0), plate((j + 2) % 3, 1.0)),
        ] {
            line(area, &[b, p], OIL, 10)?;
            line(area, &[b, p], INK, 2)?;
        }
    }
    let lid = hexagon(&plate);
    area.draw(&Polygon::new(lid.clone(), STEEL.filled()))
        .map_err(e)?;
    let mut edge = lid;
    edge.push(edge[0]);
    line(area, &edge, INK, 4)
}

/// The icon `which` as PNG bytes.
pub fn icon(which: Icon) -> std::result::Result<Vec<u8>, String> {
    crate::font()?;
    let mut pixels = vec![255; 3 * (SIZE * SIZE) as usize];
    {
        let area = crate::Typeset::new(&mut pixels, (SIZE, SIZE))?.into_drawing_area();
        area.fill(&WHITE).map_err(e)?;
        match which {
            Icon::Servo => servo(&area)?,
            Icon::Law => law(&area, 120, 1.0)?,
            Icon::Platform => platform(&area, 30, 1.0)?,
            Icon::PlatformLaw => {
                law(&area, 56, 0.8)?;
                platform(&area, 118, 0.75)?;
            }
        }
        area.present().map_err(e)?;
    }
    crate::png_bytes(&pixels, SIZE, SIZE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icons_are_pngs_drawn_the_same_every_time_and_differ_by_model() {
        let all = [Icon::Servo, Icon::Law, Icon::Platform, Icon::PlatformLaw];
        let drawn: Vec<Vec<u8>> = all.iter().map(|i| icon(*i).unwrap()).collect();
        for (i, png) in all.iter().zip(&drawn) {
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{i:?}");
            assert_eq!(&icon(*i).unwrap(), png, "{i:?} drawn twice");
        }
        for a in 0..drawn.len() {
            for b in a + 1..drawn.len() {
                assert_ne!(drawn[a], drawn[b]);
            }
        }
    }
}
