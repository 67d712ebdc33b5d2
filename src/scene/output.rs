//! Turning a [`Render`] into images and statistics, and writing them atomically.
//!
//! Tone mapping is the same for the three images: radiance (diffuse + specular) times the
//! exposure, clamped to [0, 1], sRGB-encoded to 8 bits. Errors and PSNR are measured in
//! *display units*: radiance times the exposure, so 1.0 is white.

use super::counts::{MaterialCounts, StageCounts};
use super::format::Vec3;
use super::render::Render;
use crate::error::Result;
use crate::io::commit::FileSet;
use serde::Serialize;
use std::path::Path;

/// An 8-bit RGB image.
#[derive(Debug, Clone, PartialEq)]
pub struct Rgb8 {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// Row-major RGB bytes.
    pub data: Vec<u8>,
}

impl Rgb8 {
    fn new(width: usize, height: usize) -> Rgb8 {
        Rgb8 {
            width,
            height,
            data: vec![0; width * height * 3],
        }
    }
    fn set(&mut self, x: usize, y: usize, c: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = (y * self.width + x) * 3;
            self.data[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Encode as PNG.
    pub fn to_png(&self) -> Vec<u8> {
        let mut buf = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut buf, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().expect("in-memory PNG header");
            w.write_image_data(&self.data).expect("in-memory PNG data");
        }
        buf
    }
}

/// sRGB encoding of a linear value in [0, 1] to 8 bits.
pub fn srgb8(v: f64) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// The tone-mapped image of `diffuse + spec`.
pub fn tone_map(
    width: usize,
    height: usize,
    diffuse: &[Vec3],
    spec: &[Vec3],
    exposure: f64,
) -> Rgb8 {
    let mut img = Rgb8::new(width, height);
    for (i, (d, s)) in diffuse.iter().zip(spec).enumerate() {
        for c in 0..3 {
            img.data[i * 3 + c] = srgb8((d[c] + s[c]) * exposure);
        }
    }
    img
}

/// The heat-map colour of t in [0, 1]: black → purple → red → yellow → white.
pub fn heat(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [0.35, 0.0, 0.55],
        [0.9, 0.1, 0.1],
        [1.0, 0.85, 0.0],
        [1.0, 1.0, 1.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let mut o = [0u8; 3];
    for c in 0..3 {
        o[c] = ((STOPS[i][c] * (1.0 - f) + STOPS[i + 1][c] * f) * 255.0).round() as u8;
    }
    o
}

/// 3×5 glyphs for the scale labels, one row per byte (3 low bits, MSB left).
fn glyph(ch: char) -> [u8; 5] {
    match ch {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        '+' => [0, 2, 7, 2, 0],
        'e' => [7, 4, 7, 4, 7],
        _ => [0; 5],
    }
}

fn draw_text(img: &mut Rgb8, x0: usize, y0: usize, text: &str, s: usize, c: [u8; 3]) {
    for (k, ch) in text.chars().enumerate() {
        let g = glyph(ch);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits >> (2 - col) & 1 == 1 {
                    for dy in 0..s {
                        for dx in 0..s {
                            img.set(x0 + (k * 4 + col) * s + dx, y0 + row * s + dy, c);
                        }
                    }
                }
            }
        }
    }
}

/// A scale label: `0` or three significant digits with an exponent, e.g. `1.25e-3`.
pub fn label(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.2e}")
    }
}

/// The error heat map: per pixel the largest channel |fixed − cs16| in display units, scaled
/// so that `max` is white, with a colour bar below labelled 0, max/2 and max.
pub fn error_map(r: &Render, exposure: f64, max: f64) -> Rgb8 {
    let (w, h) = (r.width, r.height);
    let s = if w >= 160 { 2 } else { 1 };
    let bar = 6 * s;
    let gap = 2 * s;
    let text = 5 * s;
    let extra = gap + bar + gap + text + gap;
    let mut img = Rgb8::new(w, h + extra);
    for (i, (a, b)) in r.fixed.iter().zip(&r.cs16).enumerate() {
        let e = (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f64::max) * exposure;
        let t = if max > 0.0 { e / max } else { 0.0 };
        img.set(i % w, i / w, heat(t));
    }
    let white = [255, 255, 255];
    for x in 0..w {
        let col = heat(x as f64 / (w.max(2) - 1) as f64);
        for y in 0..bar {
            img.set(x, h + gap + y, col);
        }
    }
    let ty = h + gap + bar + gap;
    let labels = [label(0.0), label(max / 2.0), label(max)];
    let widths: Vec<usize> = labels.iter().map(|l| l.len() * 4 * s).collect();
    draw_text(&mut img, 0, ty, &labels[0], s, white);
    draw_text(
        &mut img,
        (w / 2).saturating_sub(widths[1] / 2),
        ty,
        &labels[1],
        s,
        white,
    );
    draw_text(
        &mut img,
        w.saturating_sub(widths[2]),
        ty,
        &labels[2],
        s,
        white,
    );
    img
}

/// Error of one image against another in one channel (display units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ChannelError {
    /// Largest |a − b| over pixels (unclamped).
    pub max: f64,
    /// Mean |a − b| over pixels (unclamped).
    pub mean: f64,
    /// PSNR in dB of the tone-mapped (clamped, linear) values with peak 1; `null` when equal.
    pub psnr: Option<f64>,
}

/// R, G and B errors of one comparison.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Comparison {
    /// Red.
    #[serde(rename = "R")]
    pub r: ChannelError,
    /// Green.
    #[serde(rename = "G")]
    pub g: ChannelError,
    /// Blue.
    #[serde(rename = "B")]
    pub b: ChannelError,
}

fn compare(r: &Render, a: &[Vec3], b: &[Vec3], exposure: f64) -> Comparison {
    let ch = |c: usize| {
        let (mut max, mut sum, mut se) = (0.0f64, 0.0, 0.0);
        for ((x, y), d) in a.iter().zip(b).zip(&r.diffuse) {
            let e = (x[c] - y[c]).abs() * exposure;
            max = max.max(e);
            sum += e;
            let tx = ((d[c] + x[c]) * exposure).clamp(0.0, 1.0);
            let ty = ((d[c] + y[c]) * exposure).clamp(0.0, 1.0);
            se += (tx - ty) * (tx - ty);
        }
        let n = a.len().max(1) as f64;
        let mse = se / n;
        ChannelError {
            max,
            mean: sum / n,
            psnr: (mse > 0.0).then(|| -10.0 * mse.log10()),
        }
    };
    Comparison {
        r: ch(0),
        g: ch(1),
        b: ch(2),
    }
}

/// Everything `stats.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Stats {
    /// The scene file.
    pub scene: String,
    /// Image size.
    pub width: usize,
    /// Image size.
    pub height: usize,
    /// The exposure used (display units = radiance · exposure).
    pub exposure: f64,
    /// The largest |fixed − cs16| over pixels and channels, display units: error.png's scale.
    pub error_scale: f64,
    /// fixed against f64 cs_16.
    pub fixed_vs_cs16: Comparison,
    /// fixed against f64 exact cos^n.
    pub fixed_vs_reference: Comparison,
    /// f64 cs_16 against f64 exact cos^n (the approximation alone).
    pub cs16_vs_reference: Comparison,
    /// Per material.
    pub materials: Vec<MaterialCounts>,
    /// Summed over materials.
    pub total: StageCounts,
    /// Render time in seconds (informational).
    pub seconds: f64,
}

/// The four images and the statistics of a render.
#[derive(Debug, Clone)]
pub struct Outputs {
    /// reference.png
    pub reference: Rgb8,
    /// cs16.png
    pub cs16: Rgb8,
    /// fixed.png
    pub fixed: Rgb8,
    /// error.png
    pub error: Rgb8,
    /// stats.json
    pub stats: Stats,
}

/// Tone-map a render and compute its statistics. `exposure`: the scene's, or `None` for
/// 1 / the largest channel value of the cs16 image (diffuse + specular).
pub fn outputs(r: &Render, exposure: Option<f64>, scene: &str, seconds: f64) -> Outputs {
    let exposure = exposure.unwrap_or_else(|| {
        let m = r
            .diffuse
            .iter()
            .zip(&r.cs16)
            .flat_map(|(d, s)| (0..3).map(move |c| d[c] + s[c]))
            .fold(0.0, f64::max);
        if m > 0.0 {
            1.0 / m
        } else {
            1.0
        }
    });
    let fx = compare(r, &r.fixed, &r.cs16, exposure);
    let scale = [fx.r.max, fx.g.max, fx.b.max]
        .into_iter()
        .fold(0.0, f64::max);
    Outputs {
        reference: tone_map(r.width, r.height, &r.diffuse, &r.reference, exposure),
        cs16: tone_map(r.width, r.height, &r.diffuse, &r.cs16, exposure),
        fixed: tone_map(r.width, r.height, &r.diffuse, &r.fixed, exposure),
        error: error_map(r, exposure, scale),
        stats: Stats {
            scene: scene.to_string(),
            width: r.width,
            height: r.height,
            exposure,
            error_scale: scale,
            fixed_vs_cs16: fx,
            fixed_vs_reference: compare(r, &r.fixed, &r.reference, exposure),
            cs16_vs_reference: compare(r, &r.cs16, &r.reference, exposure),
            materials: r.materials.clone(),
            total: r.total(),
            seconds,
        },
    }
}

impl Outputs {
    /// Write reference.png, cs16.png, fixed.png, error.png and stats.json into `dir` (created
    /// if missing), committed as one [`FileSet`] (all five or none).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let mut set = FileSet::begin(dir)?;
        for (name, img) in [
            ("reference.png", &self.reference),
            ("cs16.png", &self.cs16),
            ("fixed.png", &self.fixed),
            ("error.png", &self.error),
        ] {
            set.add(name, &img.to_png())?;
        }
        let mut js = serde_json::to_string_pretty(&self.stats).expect("serializable");
        js.push('\n');
        set.add("stats.json", js.as_bytes())?;
        set.commit()
    }
}
