//! `glint render`'s outputs in bounded memory: the scene is rendered twice, in bands of
//! rows, and nothing of the image is kept beyond a band.
//!
//! 1. The first pass keeps two numbers: the largest channel of diffuse + cs16 (the automatic
//!    exposure) and the largest channel |fixed − cs16| before the exposure (the error scale:
//!    rounding is monotonic, so the largest error times the exposure is the largest of the
//!    errors times the exposure).
//! 2. The second pass renders the same bands again (a pixel's values do not depend on the
//!    band), sums the statistics pixel by pixel in row-major order — the order
//!    [`outputs`](super::outputs) sums them in — and streams the PNGs row by row
//!    ([`PngRows`]) into the staged files of one [`FileSet`]. When the error map's scale is
//!    `auto`, both a linear and a log map are written, since the choice needs the whole
//!    image's dark share; the one not chosen is dropped before the commit.
//!
//! The outputs are byte for byte those of [`outputs_scaled`](super::outputs_scaled) and
//! [`Outputs::write`](super::Outputs::write) (`seconds` aside).
//!
//! Memory: a band holds at most [`BAND_PIXELS`] pixels (one row when the image is wider),
//! about 100 bytes of f64 images and 15 bytes of 8-bit rows per pixel, plus each tile's
//! gathered samples (48 bytes per lit pixel and light) — 30 MB at the default, whatever
//! the image's height.

use super::counts::total;
use super::errmap::{error_map_footer, raw_error, scale_t, DarkCount, ErrorScale};
use super::format::{Scene, Vec3};
use super::labels::{index_html, Regions};
use super::output::{auto_exposure, heat, peak, stats_json, tone, CompareSums, Stats};
use super::png::PngRows;
use super::render::{add_counts, Band, Renderer};
use crate::error::{Error, Result};
use crate::io::commit::{FileSet, StagedFile};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The most pixels a band holds (its rows: this / the width, at least 1).
pub const BAND_PIXELS: usize = 1 << 18;

/// The rows of the bands of an image `width` wide and `height` high: (first, end).
fn bands(width: usize, height: usize) -> impl Iterator<Item = (usize, usize)> {
    let rows = (BAND_PIXELS / width.max(1)).max(1);
    (0..height)
        .step_by(rows)
        .map(move |y0| (y0, (y0 + rows).min(height)))
}

/// What the first pass finds.
struct Pass1 {
    /// The largest channel of diffuse + cs16.
    peak: f64,
    /// The largest channel |fixed − cs16| (radiance units).
    error: f64,
}

fn pass1(rd: &Renderer, progress: &(dyn Fn(u64) + Sync)) -> Result<Pass1> {
    let mut p = Pass1 {
        peak: 0.0,
        error: 0.0,
    };
    for (y0, y1) in bands(rd.width(), rd.height()) {
        let b = rd.rows(y0, y1, progress)?;
        let i = &b.img;
        for ((d, s), f) in i.diffuse.iter().zip(&i.cs16).zip(&i.fixed) {
            p.peak = p.peak.max(peak(d, s));
            p.error = p.error.max(raw_error(f, s));
        }
    }
    Ok(p)
}

/// A PNG being streamed into a staged file.
struct Out {
    path: PathBuf,
    png: PngRows<StagedFile>,
}

impl Out {
    fn new(set: &mut FileSet, name: &str, w: usize, h: usize) -> Result<Out> {
        let f = set.create(name)?;
        let path = f.path().to_path_buf();
        let png = PngRows::new(f, w, h).map_err(|e| Error::io(&path, e))?;
        Ok(Out { path, png })
    }

    /// Append rows (row-major RGB bytes, a whole number of rows).
    fn rows(&mut self, data: &[u8], width: usize) -> Result<()> {
        for row in data.chunks(width * 3) {
            self.png.row(row).map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(())
    }

    fn finish(self) -> Result<()> {
        let f = self.png.finish().map_err(|e| Error::io(&self.path, e))?;
        f.finish()
    }
}

/// The 8-bit rows of one band for every output, in the order of `outs`: reference, cs16,
/// fixed, then the error maps (linear before log when both).
fn band_rows(b: &Band, exposure: f64, scale: f64, logs: &[bool]) -> Vec<Vec<u8>> {
    let i = &b.img;
    let tone_img = |spec: &[Vec3]| -> Vec<u8> {
        i.diffuse
            .par_iter()
            .zip(spec)
            .flat_map_iter(|(d, s)| tone(d, s, exposure))
            .collect()
    };
    let mut v = vec![
        tone_img(&i.reference),
        tone_img(&i.cs16),
        tone_img(&i.fixed),
    ];
    for &log in logs {
        v.push(
            i.fixed
                .par_iter()
                .zip(&i.cs16)
                .flat_map_iter(|(f, s)| heat(scale_t(raw_error(f, s) * exposure, scale, log)))
                .collect(),
        );
    }
    v
}

/// Render `scene` and write reference.png, cs16.png, fixed.png, error.png, stats.json and
/// index.html into `dir`, committed as one [`FileSet`], in bounded memory (see the [module
/// docs](self)). The arguments are those of [`outputs_scaled`](super::outputs_scaled);
/// `progress(rows)` counts the rows of both passes (2 × height in all). Returns the
/// statistics written.
pub fn render_to(
    scene: &Scene,
    dir: &Path,
    name: &str,
    error_scale: ErrorScale,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Stats> {
    let start = Instant::now();
    let rd = Renderer::new(scene)?;
    let (w, h) = (rd.width(), rd.height());
    let p1 = pass1(&rd, progress)?;
    let exposure = scene.file.exposure.unwrap_or(auto_exposure(p1.peak));
    let scale = p1.error * exposure;
    let logs: &[bool] = match error_scale {
        ErrorScale::Auto => &[false, true],
        ErrorScale::Linear => &[false],
        ErrorScale::Log => &[true],
    };
    let foot = error_map_footer(w, scale, false).height;
    let mut set = FileSet::begin(dir)?;
    let mut outs = vec![
        Out::new(&mut set, "reference.png", w, h)?,
        Out::new(&mut set, "cs16.png", w, h)?,
        Out::new(&mut set, "fixed.png", w, h)?,
    ];
    for &log in logs {
        // with both candidates, the log one is staged under another name until the choice
        let name = if log && logs.len() == 2 {
            "error.log.png"
        } else {
            "error.png"
        };
        outs.push(Out::new(&mut set, name, w, h + foot)?);
    }
    // fixed against cs16, fixed against reference, cs16 against reference
    let mut sums: [CompareSums; 3] = Default::default();
    let (mut dark, mut counts) = (DarkCount::default(), rd.counts());
    let mut regions = Regions::new(&rd.object_refs(), &counts);
    for (y0, y1) in bands(w, h) {
        let b = rd.rows(y0, y1, progress)?;
        add_counts(&mut counts, &b.tally);
        let i = &b.img;
        for (k, d) in i.diffuse.iter().enumerate() {
            let (f, c, r) = (&i.fixed[k], &i.cs16[k], &i.reference[k]);
            sums[0].push(d, f, c, exposure);
            sums[1].push(d, f, r, exposure);
            sums[2].push(d, c, r, exposure);
            let e = raw_error(f, c) * exposure;
            dark.push(e, scale);
            regions.push(k % w, y0 + k / w, i.objects[k], e);
        }
        let rows = band_rows(&b, exposure, scale, logs);
        outs.par_iter_mut()
            .zip(&rows)
            .map(|(o, r)| o.rows(r, w))
            .collect::<Result<()>>()?;
    }
    let dark_share = dark.share(scale);
    let map = error_scale.choose(dark_share);
    for (o, &log) in outs[3..].iter_mut().zip(logs) {
        o.rows(&error_map_footer(w, scale, log).data, w)?;
    }
    outs.into_par_iter()
        .map(Out::finish)
        .collect::<Result<()>>()?;
    if error_scale == ErrorScale::Auto {
        if map == ErrorScale::Log {
            set.unstage("error.png", None)?;
            set.unstage("error.log.png", Some("error.png"))?;
        } else {
            set.unstage("error.log.png", None)?;
        }
    }
    let [fx, fr, cr] = sums.map(|s| s.finish());
    let (objects, material_errors) = regions.finish();
    let stats = Stats {
        scene: name.to_string(),
        width: w,
        height: h,
        exposure,
        error_scale: scale,
        error_map: map,
        error_dark_share: dark_share,
        fixed_vs_cs16: fx,
        fixed_vs_reference: fr,
        cs16_vs_reference: cr,
        total: total(&counts),
        materials: counts,
        objects,
        material_errors,
        seconds: start.elapsed().as_secs_f64(),
    };
    set.add("stats.json", stats_json(&stats).as_bytes())?;
    set.add("index.html", index_html(&stats).as_bytes())?;
    set.commit()?;
    Ok(stats)
}
