//! Rendering: f64 geometry, the specular term three ways (f64 cos^n, f64 cs_16, the
//! bit-accurate pipeline through [`Kernel`]), and per-stage evaluation counts.
//!
//! Per pixel and light the work is, in order, and each step only when the one before says it
//! is needed: a hit (else nothing); N·L > 0, N·V > 0 and not shadowed (else the pixel is unlit
//! for that light and nothing is evaluated); a material with some channel whose ks · light
//! colour is > 0 (else nothing); then the one vector the model needs (R for the Phong models,
//! H for the Blinn models), the input code, and N·L's code only for the modified models. The
//! clamp is checked first (`sub`, `mul`, `clamp`): a sample with m ≥ 1 has output 0 and skips
//! the squarings and everything after them. The others are gathered per material into slices
//! and evaluated by [`Kernel::eval`]. Finally each channel with ks · light > 0 is weighted (see
//! [`weight_channel`]).

use super::counts::{MaterialCounts, StageCounts};
use super::format::{Material, Object, Scene, Vec3};
use super::geometry::{dot, hit, light_at, normal_at, scale, Rays};
use crate::datapath::{coef_f64, Config, Pipeline, Requant};
use crate::error::{Error, Result};
use crate::format::Round;
use crate::kernel::Kernel;
use crate::reference::{cos_n, cs16, lobe_cosine, Model};
use rayon::prelude::*;

/// Rows per parallel task.
const TILE_ROWS: usize = 4;

/// A rendered scene: linear RGB images (row-major, width × height) and the counts.
#[derive(Debug, Clone)]
pub struct Render {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// f64 diffuse radiance (identical in the three images).
    pub diffuse: Vec<Vec3>,
    /// Specular radiance with f64 exact cos^n.
    pub reference: Vec<Vec3>,
    /// Specular radiance with f64 cs_16.
    pub cs16: Vec<Vec3>,
    /// Specular radiance through the bit-accurate pipeline.
    pub fixed: Vec<Vec3>,
    /// Per pixel the object its primary ray hits ([`NO_OBJECT`]: none).
    pub objects: Vec<u32>,
    /// Per object, in scene order: its kind and material.
    pub object_refs: Vec<ObjectRef>,
    /// Per material, in scene order.
    pub materials: Vec<MaterialCounts>,
}

/// A pixel whose primary ray hits nothing.
pub const NO_OBJECT: u32 = u32::MAX;

/// An object as the outputs name it.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectRef {
    /// `sphere` or `plane`.
    pub kind: &'static str,
    /// Its material's name.
    pub material: String,
}

impl Render {
    /// The stage counts summed over materials.
    pub fn total(&self) -> StageCounts {
        super::counts::total(&self.materials)
    }
}

/// Round a real ≥ 0 to `frac` fraction bits, nearest, ties to even (as `quantize_unit` does).
#[inline]
fn code(v: f64, frac: u32) -> u128 {
    (v * (frac as f64).exp2()).round_ties_even() as u128
}

/// [`weight_channel`], or `None` when the weight's code or its product with `out` does not
/// fit 128 bits (a weight near 2^(128 − 2·f_out) or above: only a point light almost on a
/// surface with a huge intensity, at wide outputs).
///
/// ```
/// use glint::scene::checked_weight_channel;
/// assert_eq!(checked_weight_channel(128, 0.25, 8), Some(32));
/// assert_eq!(checked_weight_channel(1 << 60, 1e25, 48), None);
/// ```
pub fn checked_weight_channel(out: u128, w: f64, f_out: u32) -> Option<u128> {
    let c = (w * (f_out as f64).exp2()).round_ties_even();
    if c.is_nan() || c >= 2f64.powi(128) {
        return None;
    }
    let p = out.checked_mul(c as u128)?;
    Some(Requant::new(2 * f_out, f_out, Round::HalfEven).apply(p))
}

/// The per-channel weighting of one datapath output: `w = ks_c · E_c` (f64) is quantized to the
/// output's fraction bits `f_out` (round to nearest, ties to even), multiplied exactly with the
/// output raw value and the product rounded back to `f_out` bits (nearest, ties to even). The
/// result has `f_out` fraction bits. Panics when the product does not fit 128 bits (see
/// [`checked_weight_channel`], which the renderer uses).
///
/// ```
/// use glint::scene::weight_channel;
/// // 0.5 (raw 128 at frac 8) · 0.25 = 0.125 exactly
/// assert_eq!(weight_channel(128, 0.25, 8), 32);
/// ```
pub fn weight_channel(out: u128, w: f64, f_out: u32) -> u128 {
    checked_weight_channel(out, w, f_out).expect("weight_channel: product over 128 bits")
}

/// The pipeline of one material and what shading with it needs.
struct Mat {
    model: Model,
    n: u16,
    ks: Vec3,
    kd: Option<Vec3>,
    kernel: Kernel,
    /// f64 coefficient when the pipeline has a coef stage, else 1.
    coef: f64,
    f_in: u32,
    /// 1.0 in the `mul` stage's format: m ≥ this is clamped to 0.
    one_mul: u128,
    f_nl: Option<u32>,
    has_coef: bool,
    f_out: u32,
    /// Some channel of ks is > 0.
    active: bool,
}

impl Mat {
    fn new(m: &Material, c: &Config) -> Result<Mat> {
        let p = Pipeline::new(c)?;
        let has_coef = p.coef.is_some();
        let coef = if has_coef {
            coef_f64(p.config().coef, m.model, m.n as f64)
        } else {
            1.0
        };
        Ok(Mat {
            model: m.model,
            n: m.n,
            ks: m.ks,
            kd: m.kd,
            coef,
            f_in: p.f_in,
            one_mul: 1u128 << p.f_mul,
            f_nl: p.nl.map(|s| s.input_frac),
            has_coef,
            f_out: p.out_format().frac,
            active: m.ks.iter().any(|&k| k > 0.0),
            kernel: Kernel::new(&p),
        })
    }

    /// Whether input code `xc` is clamped (`sub`, `mul`: m ≥ 1), so that its output is 0.
    fn clamped(&self, xc: u64) -> bool {
        let d = (1u128 << self.f_in) - xc as u128;
        self.kernel.pipeline().mul.apply(d * self.n as u128) >= self.one_mul
    }

    /// The names of its pipeline's stages.
    fn stage_names(&self) -> Vec<String> {
        let p = self.kernel.pipeline();
        p.stages()
            .iter()
            .map(|s| s.kind.name().to_string())
            .collect()
    }
}

/// The four images of a tile or band, one value per pixel.
pub(super) struct Images {
    pub(super) diffuse: Vec<Vec3>,
    pub(super) reference: Vec<Vec3>,
    pub(super) cs16: Vec<Vec3>,
    pub(super) fixed: Vec<Vec3>,
    /// The object hit ([`NO_OBJECT`]: none).
    pub(super) objects: Vec<u32>,
}

/// What one tile counted for one material.
#[derive(Debug, Clone, Default)]
pub(super) struct Tally {
    pixels: u64,
    samples: u64,
    stages: StageCounts,
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.pixels += o.pixels;
        self.samples += o.samples;
        self.stages.add(&o.stages);
    }
}

/// One sample waiting for the kernel: where it goes and its channel weights.
struct Pending {
    pixel: usize,
    w: Vec3,
}

/// One material's samples of a tile, gathered for the kernel: its input slices and where
/// each result goes.
#[derive(Default)]
struct Gather {
    x: Vec<u64>,
    nl: Vec<u64>,
    pending: Vec<Pending>,
}

/// A rendered tile: its images and per material what it counted.
struct Tile {
    img: Images,
    tally: Vec<Tally>,
}

/// A surface point seen by the camera: where it is, towards the eye, its normal (facing
/// the eye).
struct Surface {
    p: Vec3,
    v: Vec3,
    nrm: Vec3,
}

/// The light arriving at a surface point: towards the light, its colour, and N·L (> 0).
#[derive(Clone, Copy)]
struct Incoming {
    l: Vec3,
    e: Vec3,
    nl: f64,
}

/// A scene ready to render: its materials' pipelines and the camera's rays. Rows can be
/// rendered in any bands and any order; a pixel's values do not depend on the band.
pub(super) struct Renderer<'a> {
    scene: &'a Scene,
    mats: Vec<Mat>,
    rays: Rays,
}

impl<'a> Renderer<'a> {
    pub(super) fn new(scene: &'a Scene) -> Result<Renderer<'a>> {
        let f = &scene.file;
        let mats = f
            .materials
            .iter()
            .zip(&scene.configs)
            .map(|(m, c)| Mat::new(m, c))
            .collect::<Result<Vec<_>>>()?;
        Ok(Renderer {
            scene,
            mats,
            rays: Rays::new(&f.camera),
        })
    }

    /// Image width.
    pub(super) fn width(&self) -> usize {
        self.rays.width
    }

    /// Image height.
    pub(super) fn height(&self) -> usize {
        self.rays.height
    }

    /// Rows `y0..y1` (row-major), rendered in parallel tiles of [`TILE_ROWS`] rows;
    /// `progress(rows)` is called as tiles finish (from worker threads).
    pub(super) fn rows(
        &self,
        y0: usize,
        y1: usize,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Band> {
        let tiles: Vec<Tile> = (y0..y1)
            .step_by(TILE_ROWS)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|t0| {
                let t1 = (t0 + TILE_ROWS).min(y1);
                let t = render_tile(self.scene, &self.mats, &self.rays, t0, t1);
                progress((t1 - t0) as u64);
                t
            })
            .collect::<Result<_>>()?;
        let np = (y1 - y0) * self.rays.width;
        let mut b = Band {
            img: Images {
                diffuse: Vec::with_capacity(np),
                reference: Vec::with_capacity(np),
                cs16: Vec::with_capacity(np),
                fixed: Vec::with_capacity(np),
                objects: Vec::with_capacity(np),
            },
            tally: vec![Tally::default(); self.mats.len()],
        };
        for t in tiles {
            b.img.diffuse.extend(t.img.diffuse);
            b.img.reference.extend(t.img.reference);
            b.img.cs16.extend(t.img.cs16);
            b.img.fixed.extend(t.img.fixed);
            b.img.objects.extend(t.img.objects);
            for (a, t) in b.tally.iter_mut().zip(&t.tally) {
                a.add(t);
            }
        }
        Ok(b)
    }

    /// Per object, in scene order, its kind and material.
    pub(super) fn object_refs(&self) -> Vec<ObjectRef> {
        let f = &self.scene.file;
        f.objects
            .iter()
            .zip(&self.scene.object_material)
            .map(|(o, &m)| ObjectRef {
                kind: match o {
                    Object::Sphere { .. } => "sphere",
                    Object::Plane { .. } => "plane",
                },
                material: f.materials[m].name.clone(),
            })
            .collect()
    }

    /// Per material, in scene order, its name, model and stages, with nothing counted yet.
    pub(super) fn counts(&self) -> Vec<MaterialCounts> {
        self.scene
            .file
            .materials
            .iter()
            .zip(&self.mats)
            .map(|(m, mat)| MaterialCounts {
                name: m.name.clone(),
                model: m.model.name().to_string(),
                pipeline: mat.stage_names(),
                ..Default::default()
            })
            .collect()
    }
}

/// Add what a band counted to the per-material counts.
pub(super) fn add_counts(counts: &mut [MaterialCounts], tally: &[Tally]) {
    for (mc, t) in counts.iter_mut().zip(tally) {
        mc.pixels += t.pixels;
        mc.samples += t.samples;
        mc.stages.add(&t.stages);
    }
}

/// Rendered rows: their four images (row-major) and per material what they counted.
pub(super) struct Band {
    pub(super) img: Images,
    pub(super) tally: Vec<Tally>,
}

/// Render `scene` into whole images (row-major, width × height f64 RGB each: about 100
/// bytes per pixel; `glint render` streams instead, see [`render_to`](super::render_to));
/// `progress(rows)` is called as rows finish (from worker threads).
pub fn render(scene: &Scene, progress: &(dyn Fn(u64) + Sync)) -> Result<Render> {
    let rd = Renderer::new(scene)?;
    let b = rd.rows(0, rd.height(), progress)?;
    let mut materials = rd.counts();
    add_counts(&mut materials, &b.tally);
    Ok(Render {
        width: rd.width(),
        height: rd.height(),
        diffuse: b.img.diffuse,
        reference: b.img.reference,
        cs16: b.img.cs16,
        fixed: b.img.fixed,
        objects: b.img.objects,
        object_refs: rd.object_refs(),
        materials,
    })
}

/// Rows `y0..y1`: every pixel shaded in f64 and its datapath samples gathered per material,
/// then each material's samples through its kernel.
fn render_tile(scene: &Scene, mats: &[Mat], rays: &Rays, y0: usize, y1: usize) -> Result<Tile> {
    let w = rays.width;
    let np = (y1 - y0) * w;
    let mut t = Tile {
        img: Images {
            diffuse: vec![[0.0; 3]; np],
            reference: vec![[0.0; 3]; np],
            cs16: vec![[0.0; 3]; np],
            fixed: vec![[0.0; 3]; np],
            objects: vec![NO_OBJECT; np],
        },
        tally: vec![Tally::default(); mats.len()],
    };
    let mut gathers: Vec<Gather> = (0..mats.len()).map(|_| Gather::default()).collect();
    for y in y0..y1 {
        for x in 0..w {
            let pix = (y - y0) * w + x;
            shade_pixel(scene, mats, rays, (x, y), pix, &mut t, &mut gathers);
        }
    }
    for (((m, g), tally), mf) in mats
        .iter()
        .zip(&gathers)
        .zip(&mut t.tally)
        .zip(&scene.file.materials)
    {
        evaluate(m, g, &mut t.img.fixed, &mut tally.stages).map_err(|(pix, w)| {
            let (x, y) = (pix % rays.width, y0 + pix / rays.width);
            Error::Input(format!(
                "scene: material '{}' at pixel ({x}, {y}): the channel weight {w:e} (ks × irradiance) \
                 times the output does not fit the fixed-point image's 128-bit product at {} \
                 fraction bits; lower the light's intensity or move it away from the surface",
                mf.name, m.f_out
            ))
        })?;
    }
    Ok(t)
}

/// One pixel: its primary ray's hit (else nothing), the surface facing the eye (a plane is
/// seen from either side, a sphere's back never), then every light.
fn shade_pixel(
    scene: &Scene,
    mats: &[Mat],
    rays: &Rays,
    (x, y): (usize, usize),
    pix: usize,
    t: &mut Tile,
    gathers: &mut [Gather],
) {
    let f = &scene.file;
    let d = rays.dir(x, y);
    let Some((tt, oi)) = hit(&f.objects, rays.position, d, f64::INFINITY) else {
        return;
    };
    let mi = scene.object_material[oi];
    t.tally[mi].pixels += 1;
    t.img.objects[pix] = oi as u32;
    let o = rays.position;
    let p = [o[0] + tt * d[0], o[1] + tt * d[1], o[2] + tt * d[2]];
    let v = scale(d, -1.0);
    let mut nrm = normal_at(&f.objects[oi], p);
    if dot(nrm, v) < 0.0 {
        if !matches!(f.objects[oi], Object::Plane { .. }) {
            return;
        }
        nrm = scale(nrm, -1.0);
    }
    let s = Surface { p, v, nrm };
    for light in &f.lights {
        let (l, e, dist) = light_at(light, s.p);
        let nl = dot(s.nrm, l);
        // a NaN N·L (none reaches here from a checked scene) lights nothing
        if nl.is_nan() || nl <= 0.0 || (f.shadows && hit(&f.objects, s.p, l, dist).is_some()) {
            continue;
        }
        let (tally, g) = (&mut t.tally[mi], &mut gathers[mi]);
        shade_light(
            &mats[mi],
            &s,
            &Incoming { l, e, nl },
            pix,
            &mut t.img,
            tally,
            g,
        );
    }
}

/// One light reaching a surface point (N·L > 0, not shadowed): the f64 diffuse term, and,
/// when some channel of ks · light colour is > 0, the specular term.
fn shade_light(
    m: &Mat,
    s: &Surface,
    inc: &Incoming,
    pix: usize,
    img: &mut Images,
    tally: &mut Tally,
    g: &mut Gather,
) {
    let Incoming { l, e, nl } = *inc;
    if let Some(kd) = m.kd {
        for c in 0..3 {
            img.diffuse[pix][c] += kd[c] * e[c] * nl / std::f64::consts::PI;
        }
    }
    if !m.active {
        return;
    }
    let wv = [m.ks[0] * e[0], m.ks[1] * e[1], m.ks[2] * e[2]];
    if wv.iter().all(|&c| c <= 0.0) {
        return;
    }
    tally.samples += 1;
    let st = &mut tally.stages;
    let lc = lobe_cosine(m.model, l, s.v, s.nrm);
    if m.model.uses_half_vector() {
        st.h += 1;
    } else {
        st.r += 1;
    }
    let nlf = if m.model.uses_nl() { nl.min(1.0) } else { 1.0 };
    let sc = m.coef * nlf;
    let (cr, cc) = (cos_n(lc, m.n as f64) * sc, cs16(lc, m.n as f64) * sc);
    for (c, wc) in wv.iter().enumerate() {
        img.reference[pix][c] += wc * cr;
        img.cs16[pix][c] += wc * cc;
    }
    gather(m, lc, nlf, Pending { pixel: pix, w: wv }, st, g);
}

/// The datapath part of one sample: the input code, `sub`, `mul` and the clamp check (a
/// clamped sample has output 0 and stops here), then the sample and N·L's code (modified
/// models) are queued for the kernel.
fn gather(m: &Mat, lc: f64, nlf: f64, pd: Pending, st: &mut StageCounts, g: &mut Gather) {
    let xc = code(lc, m.f_in) as u64;
    st.sub += 1;
    st.mul += 1;
    st.clamp += 1;
    if m.clamped(xc) {
        st.clamped += 1;
        return;
    }
    g.x.push(xc);
    if let Some(fnl) = m.f_nl {
        st.nl_input += 1;
        g.nl.push(code(nlf, fnl) as u64);
    }
    g.pending.push(pd);
}

/// One material's gathered samples through its kernel, each channel with a weight > 0
/// weighted by [`checked_weight_channel`] into the fixed image; `Err((pixel, weight))` at the
/// first product that does not fit.
fn evaluate(
    m: &Mat,
    g: &Gather,
    fixed: &mut [Vec3],
    st: &mut StageCounts,
) -> std::result::Result<(), (usize, f64)> {
    let k = g.x.len();
    if k == 0 {
        return Ok(());
    }
    let ns = vec![m.n; k];
    let (mut lobe, mut out) = (vec![0; k], vec![0; k]);
    let nl = m.f_nl.map(|_| &g.nl[..]);
    m.kernel.eval(&g.x, &ns, nl, &mut lobe, &mut out);
    st.sq1 += k as u64;
    st.sq2 += k as u64;
    st.sq3 += k as u64;
    st.sq4 += k as u64;
    if m.f_nl.is_some() {
        st.nl += k as u64;
    }
    if m.has_coef {
        st.coef += k as u64;
    }
    let unit = (-(m.f_out as f64)).exp2();
    for (pd, &o) in g.pending.iter().zip(&out) {
        for (px, &w) in fixed[pd.pixel].iter_mut().zip(&pd.w) {
            if w > 0.0 {
                st.ks += 1;
                let v = checked_weight_channel(o as u128, w, m.f_out).ok_or((pd.pixel, w))?;
                *px += v as f64 * unit;
            }
        }
    }
    Ok(())
}
