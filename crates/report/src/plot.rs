//! A small plotting module: line charts with confidence bands and grouped bar charts, drawn
//! by our own rasterizer into RGB and written as PNG (the renderer's writer). Text uses an
//! embedded 5×7 bitmap font (digits, capitals, common punctuation; lower case is drawn as
//! capitals).

use std::path::Path;

use interplay_render::{Frame, write_png};

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Series colours (colour-blind-safe Okabe–Ito order).
pub const COLORS: [Rgb; 8] = [
    [0, 114, 178],
    [230, 159, 0],
    [0, 158, 115],
    [204, 121, 167],
    [86, 180, 233],
    [213, 94, 0],
    [240, 228, 66],
    [0, 0, 0],
];

const WHITE: Rgb = [255, 255, 255];
const BLACK: Rgb = [20, 20, 20];
const GRID: Rgb = [225, 225, 225];

/// Glyph rows, 5 bits each (bit 4 is the left column).
#[rustfmt::skip] // one glyph per line
const FONT: &[(char, [u8; 7])] = &[
    ('0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110]),
    ('1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    ('2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111]),
    ('3', [0b11110, 0b00001, 0b00001, 0b01110, 0b00001, 0b00001, 0b11110]),
    ('4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010]),
    ('5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110]),
    ('6', [0b01110, 0b10000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110]),
    ('7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000]),
    ('8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110]),
    ('9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001, 0b01110]),
    ('A', [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    ('B', [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110]),
    ('C', [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110]),
    ('D', [0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11110]),
    ('E', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111]),
    ('F', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000]),
    ('G', [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111]),
    ('H', [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    ('I', [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    ('J', [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    ('K', [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001]),
    ('L', [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111]),
    ('M', [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001]),
    ('N', [0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001, 0b10001]),
    ('O', [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    ('P', [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000]),
    ('Q', [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101]),
    ('R', [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001]),
    ('S', [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110]),
    ('T', [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100]),
    ('U', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    ('V', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100]),
    ('W', [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010]),
    ('X', [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001]),
    ('Y', [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100]),
    ('Z', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111]),
    ('.', [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100]),
    (',', [0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000]),
    ('-', [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000]),
    ('_', [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b11111]),
    ('/', [0b00001, 0b00010, 0b00010, 0b00100, 0b01000, 0b01000, 0b10000]),
    (':', [0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000]),
    ('%', [0b11001, 0b11010, 0b00010, 0b00100, 0b01000, 0b01011, 0b10011]),
    ('(', [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010]),
    (')', [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000]),
    ('+', [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000]),
    ('=', [0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000]),
    ('[', [0b01110, 0b01000, 0b01000, 0b01000, 0b01000, 0b01000, 0b01110]),
    (']', [0b01110, 0b00010, 0b00010, 0b00010, 0b00010, 0b00010, 0b01110]),
    ('<', [0b00010, 0b00100, 0b01000, 0b10000, 0b01000, 0b00100, 0b00010]),
    ('>', [0b01000, 0b00100, 0b00010, 0b00001, 0b00010, 0b00100, 0b01000]),
    ('\'', [0b00100, 0b00100, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000]),
    ('#', [0b01010, 0b01010, 0b11111, 0b01010, 0b11111, 0b01010, 0b01010]),
    ('*', [0b00000, 0b00100, 0b10101, 0b01110, 0b10101, 0b00100, 0b00000]),
    ('~', [0b00000, 0b00000, 0b01000, 0b10101, 0b00010, 0b00000, 0b00000]),
];

/// Glyph cell: 5 px wide plus 1 px spacing, 7 px tall (times the scale).
pub const GLYPH_W: i64 = 6;
/// Glyph height.
pub const GLYPH_H: i64 = 7;

/// An RGB raster.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    /// Row-major RGB bytes.
    pub rgb: Vec<u8>,
}

impl Canvas {
    /// A canvas filled with white.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            rgb: WHITE.repeat(width * height),
        }
    }

    /// The colour at `(x, y)` (`None` outside).
    pub fn get(&self, x: i64, y: i64) -> Option<Rgb> {
        let i = self.index(x, y)?;
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }

    fn index(&self, x: i64, y: i64) -> Option<usize> {
        let (x, y) = (usize::try_from(x).ok()?, usize::try_from(y).ok()?);
        (x < self.width && y < self.height).then_some(3 * (y * self.width + x))
    }

    /// Blends `c` over pixel `(x, y)` with opacity `alpha` (clipped outside).
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, alpha: f64) {
        if let Some(i) = self.index(x, y) {
            for (k, v) in c.iter().enumerate() {
                let old = f64::from(self.rgb[i + k]);
                self.rgb[i + k] = (old + (f64::from(*v) - old) * alpha).round() as u8;
            }
        }
    }

    /// Sets pixel `(x, y)`.
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        self.blend(x, y, c, 1.0);
    }

    /// Fills the rectangle `[x0, x1) × [y0, y1)`.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0.min(y1)..y0.max(y1) {
            for x in x0.min(x1)..x0.max(x1) {
                self.set(x, y, c);
            }
        }
    }

    /// A line of `width` px between two points (sub-pixel ends, square brush).
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb, width: i64) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
        let r0 = -(width - 1) / 2;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let x = (a.0 + (b.0 - a.0) * t).round() as i64;
            let y = (a.1 + (b.1 - a.1) * t).round() as i64;
            for dy in r0..r0 + width {
                for dx in r0..r0 + width {
                    self.set(x + dx, y + dy, c);
                }
            }
        }
    }

    /// Draws `text` with its top-left corner at `(x, y)`; returns the width drawn.
    pub fn text(&mut self, x: i64, y: i64, text: &str, c: Rgb, scale: i64) -> i64 {
        for (i, ch) in text.chars().enumerate() {
            let Some(rows) = glyph(ch) else { continue };
            let gx = x + i as i64 * GLYPH_W * scale;
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (1 << (4 - col)) != 0 {
                        let (px, py) = (gx + col * scale, y + r as i64 * scale);
                        self.fill_rect(px, py, px + scale, py + scale, c);
                    }
                }
            }
        }
        text_width(text, scale)
    }

    /// Writes the canvas as a PNG (atomically).
    pub fn save_png(&self, path: &Path) -> Result<(), interplay_render::RenderError> {
        let frame = Frame {
            width: self.width as u32,
            height: self.height as u32,
            rgb: self.rgb.clone(),
        };
        write_png(path, &frame)
    }
}

/// Width of `text` in pixels at `scale`.
pub fn text_width(text: &str, scale: i64) -> i64 {
    (text.chars().count() as i64 * GLYPH_W - 1).max(0) * scale
}

fn glyph(ch: char) -> Option<&'static [u8; 7]> {
    let up = ch.to_ascii_uppercase();
    FONT.iter().find(|(c, _)| *c == up).map(|(_, g)| g)
}

/// Maps data coordinates to pixels inside a plot rectangle (y grows downwards on screen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes {
    /// Plot rectangle left, right, top, bottom (px).
    pub rect: (f64, f64, f64, f64),
    /// Data range on x.
    pub x: (f64, f64),
    /// Data range on y.
    pub y: (f64, f64),
}

impl Axes {
    /// The pixel of data point `(x, y)`.
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        let (l, r, t, b) = self.rect;
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        (l + fx * (r - l), b - fy * (b - t))
    }
}

/// About `target` round tick values (1, 2 or 5 × 10^k apart) covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, lo + 0.5)
    };
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).floor() as i64;
    let last = (hi / step).ceil() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label: `k`/`M` suffixes for large values, as many decimals as the step needs.
pub fn tick_label(v: f64, step: f64) -> String {
    let (v, step, suffix) = match v.abs().max(step.abs()) {
        m if m >= 1e6 => (v / 1e6, step / 1e6, "M"),
        m if m >= 1e4 => (v / 1e3, step / 1e3, "k"),
        _ => (v, step, ""),
    };
    let decimals = if step >= 1.0 || step <= 0.0 {
        0
    } else {
        (-step.log10()).ceil() as usize
    };
    let v = if v.abs() < step.abs() * 1e-9 { 0.0 } else { v };
    format!("{v:.decimals$}{suffix}")
}

/// One curve point: `(x, mean, band)` with `band` = `(lower, upper)`.
pub type CurvePoint = (f64, f64, Option<(f64, f64)>);

/// A bar: `(value, ci half-width)`; `None` where a series has no value for a group.
pub type Bar = Option<(f64, Option<f64>)>;

/// One curve: mean points and an optional band (lower, upper) at the same x.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// `(x, mean, band)` sorted by x; `band` = `(lower, upper)`.
    pub points: Vec<CurvePoint>,
}

/// Frame of a chart: margins, title and axis labels, ticks and grid; returns the axes.
fn frame(
    c: &mut Canvas,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    x: (f64, f64),
    y: (f64, f64),
    x_ticks: bool,
) -> Axes {
    let right_margin = 20.0;
    let (w, h) = (c.width as f64, c.height as f64);
    let xt = nice_ticks(x.0, x.1, 6);
    let yt = nice_ticks(y.0, y.1, 5);
    let xr = (xt[0], *xt.last().unwrap_or(&x.1));
    let yr = (yt[0], *yt.last().unwrap_or(&y.1));
    let axes = Axes {
        rect: (70.0, w - right_margin, 34.0, h - 46.0),
        x: xr,
        y: yr,
    };
    let (l, r, t, b) = axes.rect;
    // Title rows 4..18, the y label's 22..29: they share the top-left corner.
    c.text(l as i64, 4, title, BLACK, 2);
    let ystep = yt.get(1).map_or(1.0, |v| v - yt[0]);
    for v in &yt {
        let (_, py) = axes.px(xr.0, *v);
        c.line((l, py), (r, py), GRID, 1);
        let s = tick_label(*v, ystep);
        c.text(
            l as i64 - 6 - text_width(&s, 1),
            py as i64 - 3,
            &s,
            BLACK,
            1,
        );
    }
    let xstep = xt.get(1).map_or(1.0, |v| v - xt[0]);
    for v in xt.iter().filter(|_| x_ticks) {
        let (px, _) = axes.px(*v, yr.0);
        c.line((px, b), (px, b + 4.0), BLACK, 1);
        let s = tick_label(*v, xstep);
        c.text(
            px as i64 - text_width(&s, 1) / 2,
            b as i64 + 8,
            &s,
            BLACK,
            1,
        );
    }
    c.line((l, t), (l, b), BLACK, 1);
    c.line((l, b), (r, b), BLACK, 1);
    let xw = text_width(xlabel, 1);
    c.text(
        ((l + r) / 2.0) as i64 - xw / 2,
        h as i64 - 16,
        xlabel,
        BLACK,
        1,
    );
    c.text(4, 22, ylabel, BLACK, 1);
    axes
}

/// Legend entries (colour swatch + text) stacked at the top right, inside the plot.
fn legend(c: &mut Canvas, axes: &Axes, labels: &[String]) {
    let (_, r, t, _) = axes.rect;
    let widest = labels.iter().map(|s| text_width(s, 1)).max().unwrap_or(0);
    let x0 = r as i64 - widest - 26;
    c.fill_rect(
        x0 - 4,
        t as i64 + 4,
        r as i64 - 4,
        t as i64 + 8 + 12 * labels.len() as i64,
        WHITE,
    );
    for (i, s) in labels.iter().enumerate() {
        let y = t as i64 + 8 + 12 * i as i64;
        let col = COLORS[i % COLORS.len()];
        c.fill_rect(x0, y + 1, x0 + 14, y + 6, col);
        c.text(x0 + 18, y, s, BLACK, 1);
    }
}

/// Learning curves: each curve's mean as a line over its band, a legend with the labels.
pub fn line_chart(
    title: &str,
    xlabel: &str,
    ylabel: &str,
    curves: &[Curve],
    size: (usize, usize),
) -> Canvas {
    let mut c = Canvas::new(size.0, size.1);
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = xs;
    for (x, m, band) in curves.iter().flat_map(|cv| cv.points.iter()) {
        let (lo, hi) = band.unwrap_or((*m, *m));
        xs = (xs.0.min(*x), xs.1.max(*x));
        ys = (ys.0.min(lo.min(*m)), ys.1.max(hi.max(*m)));
    }
    if !xs.0.is_finite() || !ys.0.is_finite() {
        xs = (0.0, 1.0);
        ys = (0.0, 1.0);
    }
    let axes = frame(&mut c, title, xlabel, ylabel, xs, ys, true);
    for (i, cv) in curves.iter().enumerate() {
        let col = COLORS[i % COLORS.len()];
        fill_band(&mut c, &axes, &cv.points, col);
        for w in cv.points.windows(2) {
            c.line(axes.px(w[0].0, w[0].1), axes.px(w[1].0, w[1].1), col, 2);
        }
        if let [only] = cv.points.as_slice() {
            let (px, py) = axes.px(only.0, only.1);
            c.fill_rect(
                px as i64 - 2,
                py as i64 - 2,
                px as i64 + 3,
                py as i64 + 3,
                col,
            );
        }
    }
    let labels: Vec<String> = curves.iter().map(|c| c.label.clone()).collect();
    legend(&mut c, &axes, &labels);
    c
}

/// The band between consecutive points, filled column by column at 25 % opacity.
fn fill_band(c: &mut Canvas, axes: &Axes, pts: &[CurvePoint], col: Rgb) {
    for w in pts.windows(2) {
        let (Some(a), Some(b)) = (w[0].2, w[1].2) else {
            continue;
        };
        let (x0, _) = axes.px(w[0].0, 0.0);
        let (x1, _) = axes.px(w[1].0, 0.0);
        for px in x0.round() as i64..x1.round() as i64 {
            let t = (px as f64 - x0) / (x1 - x0).max(1e-9);
            let lo = a.0 + (b.0 - a.0) * t;
            let hi = a.1 + (b.1 - a.1) * t;
            let (_, y_lo) = axes.px(0.0, lo);
            let (_, y_hi) = axes.px(0.0, hi);
            for py in y_hi.round() as i64..=y_lo.round() as i64 {
                c.blend(px, py, col, 0.25);
            }
        }
    }
}

/// Grouped bars: one group per category, one bar per series, error whiskers for the CI.
#[derive(Debug, Clone, PartialEq)]
pub struct Bars {
    /// Group labels (x axis).
    pub groups: Vec<String>,
    /// `(legend label, one (value, ci half-width) per group)`.
    pub series: Vec<(String, Vec<Bar>)>,
}

/// A grouped bar chart of `bars`; `y_max` is the bound of the values (a success rate's 1):
/// interval whiskers are clipped to it, since a Student-t interval over a few seeds can reach
/// past what the value can be, and the axis leaves room above it for the legend.
pub fn bar_chart(
    title: &str,
    ylabel: &str,
    bars: &Bars,
    y_max: f64,
    size: (usize, usize),
) -> Canvas {
    let mut c = Canvas::new(size.0, size.1);
    // Headroom above the bound for the legend.
    let top = 1.2 * y_max;
    let n = bars.groups.len().max(1) as f64;
    // No x ticks: the groups are named under their bars.
    let axes = frame(&mut c, title, "", ylabel, (0.0, n), (0.0, top), false);
    let axes = Axes {
        x: (0.0, n),
        ..axes
    };
    let k = bars.series.len().max(1) as f64;
    for (g, name) in bars.groups.iter().enumerate() {
        let (gx0, _) = axes.px(g as f64 + 0.1, 0.0);
        let (gx1, base) = axes.px(g as f64 + 0.9, 0.0);
        let bw = (gx1 - gx0) / k;
        for (s, (_, values)) in bars.series.iter().enumerate() {
            let Some(Some((m, ci))) = values.get(g) else {
                continue;
            };
            let (_, py) = axes.px(0.0, *m);
            let x0 = gx0 + s as f64 * bw;
            let col = COLORS[s % COLORS.len()];
            c.fill_rect(
                x0.round() as i64 + 1,
                py.round() as i64,
                (x0 + bw).round() as i64 - 1,
                base.round() as i64,
                col,
            );
            if let Some(ci) = ci {
                let xm = x0 + bw / 2.0;
                let (_, lo) = axes.px(0.0, (m - ci).max(0.0));
                let (_, hi) = axes.px(0.0, (m + ci).min(y_max));
                c.line((xm, lo), (xm, hi), BLACK, 1);
                c.line((xm - 3.0, hi), (xm + 3.0, hi), BLACK, 1);
                c.line((xm - 3.0, lo), (xm + 3.0, lo), BLACK, 1);
            }
        }
        let (cx, _) = axes.px(g as f64 + 0.5, 0.0);
        for (i, line) in wrap_label(name, (gx1 - gx0) as i64).iter().enumerate() {
            c.text(
                cx as i64 - text_width(line, 1) / 2,
                base as i64 + 8 + 10 * i as i64,
                line,
                BLACK,
                1,
            );
        }
    }
    let labels: Vec<String> = bars.series.iter().map(|(l, _)| l.clone()).collect();
    legend(&mut c, &axes, &labels);
    c
}

/// A group name broken at its underscores into lines of at most `width` pixels (a word
/// longer than that keeps its own line), so that long category names under neighbouring bars
/// do not run into each other.
fn wrap_label(name: &str, width: i64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in name.split('_') {
        match lines.last_mut() {
            Some(line) if text_width(&format!("{line}_{word}"), 1) <= width => {
                line.push('_');
                line.push_str(word);
            }
            _ => lines.push(word.to_owned()),
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_group_names_wrap_at_underscores() {
        let w = text_width("holding", 1);
        assert_eq!(
            wrap_label("dance_holding_hands", w),
            ["dance", "holding", "hands"]
        );
        assert_eq!(
            wrap_label("dance_holding_hands", text_width("dance_holding", 1)),
            ["dance_holding", "hands"]
        );
        assert_eq!(wrap_label("hug", 1), ["hug"]);
    }

    #[test]
    fn data_points_land_on_computed_pixels() {
        let a = Axes {
            rect: (70.0, 470.0, 34.0, 254.0),
            x: (0.0, 1000.0),
            y: (-10.0, 10.0),
        };
        // x: 70 + 250/1000 · 400 = 170; y: 254 − (5+10)/20 · 220 = 89.
        assert_eq!(a.px(250.0, 5.0), (170.0, 89.0));
        assert_eq!(a.px(0.0, -10.0), (70.0, 254.0));
        assert_eq!(a.px(1000.0, 10.0), (470.0, 34.0));
    }

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(
            nice_ticks(3.0, 97.0, 5),
            vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0]
        );
        assert_eq!(
            nice_ticks(-7.0, 12.0, 4),
            vec![-10.0, -5.0, 0.0, 5.0, 10.0, 15.0]
        );
        assert_eq!(tick_label(0.6000000000000001, 0.2), "0.6");
        assert_eq!(tick_label(2_500_000.0, 500_000.0), "2.5M");
        assert_eq!(tick_label(40_000.0, 20_000.0), "40k");
        assert_eq!(tick_label(-5.0, 5.0), "-5");
    }

    #[test]
    fn a_curve_point_is_drawn_where_the_axes_put_it() {
        let curve = Curve {
            label: "A".into(),
            points: vec![
                (0.0, 0.0, Some((-1.0, 1.0))),
                (100.0, 10.0, Some((9.0, 11.0))),
            ],
        };
        let c = line_chart(
            "T",
            "steps",
            "return",
            std::slice::from_ref(&curve),
            (400, 300),
        );
        // The frame's axes: x ticks 0..100 (step 20); y spans −1..11, about 5 ticks → step 5,
        // so −5..15. The line's midpoint is at data (50, 5).
        let axes = Axes {
            rect: (70.0, 380.0, 34.0, 254.0),
            x: (0.0, 100.0),
            y: (-5.0, 15.0),
        };
        let (px, py) = axes.px(50.0, 5.0);
        assert_eq!(c.get(px.round() as i64, py.round() as i64), Some(COLORS[0]));
        // Inside the band but off the line: a 25 % tint of the colour over white.
        let (bx, by) = axes.px(50.0, 5.8);
        let tint = c.get(bx.round() as i64, by.round() as i64).expect("pixel");
        assert_eq!(tint, [191, 220, 236]);
        // Outside the band: white.
        let (ox, oy) = axes.px(50.0, 9.0);
        assert_eq!(c.get(ox.round() as i64, oy.round() as i64), Some(WHITE));
    }

    #[test]
    fn bars_reach_their_value() {
        let bars = Bars {
            groups: vec!["hug".into()],
            series: vec![("x".into(), vec![Some((0.5, None))])],
        };
        let c = bar_chart("S", "success", &bars, 1.0, (300, 260));
        // The axis runs to 1.2 (room for the legend), ticked 0..1.5 step 0.5, over rect top
        // 34, bottom 214: 0.5 → y = 214 − 0.5/1.5·180 = 154.
        let axes = Axes {
            rect: (70.0, 280.0, 34.0, 214.0),
            x: (0.0, 1.0),
            y: (0.0, 1.5),
        };
        let (x, y) = axes.px(0.5, 0.5);
        assert_eq!(c.get(x as i64, y as i64 + 2), Some(COLORS[0]));
        assert_eq!(c.get(x as i64, y as i64 - 2), Some(WHITE));
    }

    #[test]
    fn interval_whiskers_stop_at_the_bound() {
        // 0.5 ± 0.9: the whisker runs from 0 to 1.0, not to 1.4.
        let bars = Bars {
            groups: vec!["hug".into()],
            series: vec![("x".into(), vec![Some((0.5, Some(0.9)))])],
        };
        let c = bar_chart("S", "success", &bars, 1.0, (300, 260));
        let axes = Axes {
            rect: (70.0, 280.0, 34.0, 214.0),
            x: (0.0, 1.0),
            y: (0.0, 1.5),
        };
        let at = |v: f64| {
            let (x, y) = axes.px(0.5, v);
            c.get(x.round() as i64, y.round() as i64)
        };
        assert_eq!(at(0.8), Some(BLACK), "the whisker above the bar");
        assert_eq!(at(1.25), Some(WHITE), "nothing past the bound");
    }

    #[test]
    fn title_and_y_label_do_not_overlap() {
        let curve = Curve {
            label: "a".into(),
            points: vec![(0.0, 1.0, None), (1.0, 2.0, None)],
        };
        let c = line_chart("TITLE", "x", "EPISODIC RETURN", &[curve], (400, 300));
        let dark = |rows: std::ops::RangeInclusive<i64>| {
            rows.flat_map(|y| (0..200).map(move |x| (x, y)))
                .filter(|&(x, y)| c.get(x, y) == Some(BLACK))
                .count()
        };
        assert!(dark(4..=17) > 0, "the title is drawn");
        assert!(dark(22..=28) > 0, "the y label is drawn");
        assert_eq!(dark(19..=21), 0, "a clear row band between them");
    }

    #[test]
    fn text_sets_glyph_pixels() {
        let mut c = Canvas::new(20, 10);
        assert_eq!(c.text(0, 0, "1", BLACK, 1), 5);
        // '1' row 0 is ..#..: pixel (2, 0) set, (0, 0) not.
        assert_eq!(c.get(2, 0), Some(BLACK));
        assert_eq!(c.get(0, 0), Some(WHITE));
        assert_eq!(text_width("ab", 2), 22);
    }
}
