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

use super::format::{Light, Object, Scene, Vec3};
use crate::datapath::{coef_f64, Pipeline, Requant};
use crate::error::Result;
use crate::format::Round;
use crate::kernel::Kernel;
use crate::reference::{cos_n, cs16, lobe_cosine, Model};
use rayon::prelude::*;
use serde::Serialize;

/// Rows per parallel task.
const TILE_ROWS: usize = 4;
/// Offset along a ray to leave the surface it starts on.
const EPS: f64 = 1e-7;

/// How many times each stage ran, for one material or summed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct StageCounts {
    /// Mirror-vector dot products R·V (Phong models).
    #[serde(rename = "R")]
    pub r: u64,
    /// Halfway-vector dot products N·H (Blinn models).
    #[serde(rename = "H")]
    pub h: u64,
    /// N·L quantized into the datapath's N·L input (modified models).
    #[serde(rename = "NL")]
    pub nl_input: u64,
    /// `sub` stage.
    pub sub: u64,
    /// `mul` stage.
    pub mul: u64,
    /// `clamp` stage.
    pub clamp: u64,
    /// Samples whose clamp gave 0 (m ≥ 1), so the squarings were skipped.
    pub clamped: u64,
    /// First squaring.
    pub sq1: u64,
    /// Second squaring.
    pub sq2: u64,
    /// Third squaring.
    pub sq3: u64,
    /// Fourth squaring.
    pub sq4: u64,
    /// The N·L multiply stage.
    pub nl: u64,
    /// The coefficient multiply stage.
    pub coef: u64,
    /// Per-channel ks · light colour multiplies.
    pub ks: u64,
}

impl StageCounts {
    fn add(&mut self, o: &StageCounts) {
        self.r += o.r;
        self.h += o.h;
        self.nl_input += o.nl_input;
        self.sub += o.sub;
        self.mul += o.mul;
        self.clamp += o.clamp;
        self.clamped += o.clamped;
        self.sq1 += o.sq1;
        self.sq2 += o.sq2;
        self.sq3 += o.sq3;
        self.sq4 += o.sq4;
        self.nl += o.nl;
        self.coef += o.coef;
        self.ks += o.ks;
    }
}

/// Counts for one material.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct MaterialCounts {
    /// The material's name.
    pub name: String,
    /// Its model.
    pub model: String,
    /// The stages its pipeline has.
    pub pipeline: Vec<String>,
    /// Pixels whose primary ray hits it.
    pub pixels: u64,
    /// Pixel–light pairs that were lit and had a non-zero specular weight (evaluated).
    pub samples: u64,
    /// Per-stage evaluations.
    pub stages: StageCounts,
}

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
    /// Per material, in scene order.
    pub materials: Vec<MaterialCounts>,
}

/// The pipeline of one material and what the per-channel weighting needs.
struct Mat {
    model: Model,
    n: u16,
    ks: Vec3,
    kd: Option<Vec3>,
    kernel: Kernel,
    /// f64 coefficient when the pipeline has a coef stage, else 1.
    coef: f64,
    f_in: u32,
    one_mul: u128,
    f_nl: Option<u32>,
    has_coef: bool,
    f_out: u32,
    ks_rq: Requant,
    active: bool,
}

/// Round a real ≥ 0 to `frac` fraction bits, nearest, ties to even (as `quantize_unit` does).
#[inline]
fn code(v: f64, frac: u32) -> u128 {
    (v * (frac as f64).exp2()).round_ties_even() as u128
}

/// The per-channel weighting of one datapath output: `w = ks_c · E_c` (f64) is quantized to the
/// output's fraction bits `f_out` (round to nearest, ties to even), multiplied exactly with the
/// output raw value and the product rounded back to `f_out` bits (nearest, ties to even). The
/// result has `f_out` fraction bits.
///
/// ```
/// use glint::scene::weight_channel;
/// // 0.5 (raw 128 at frac 8) · 0.25 = 0.125 exactly
/// assert_eq!(weight_channel(128, 0.25, 8), 32);
/// ```
pub fn weight_channel(out: u128, w: f64, f_out: u32) -> u128 {
    Requant::new(2 * f_out, f_out, Round::HalfEven).apply(out * code(w, f_out))
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn norm(a: Vec3) -> Vec3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}

/// The nearest hit of a ray along unit `d` from `o` with t in (EPS, tmax): (t, object).
fn hit(objects: &[Object], o: Vec3, d: Vec3, tmax: f64) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (i, ob) in objects.iter().enumerate() {
        let t = match ob {
            Object::Sphere { center, radius, .. } => {
                let oc = sub(o, *center);
                let b = dot(oc, d);
                let c = dot(oc, oc) - radius * radius;
                let disc = b * b - c;
                if disc < 0.0 {
                    continue;
                }
                let s = disc.sqrt();
                let t0 = -b - s;
                if t0 > EPS {
                    t0
                } else {
                    -b + s
                }
            }
            Object::Plane { point, normal, .. } => {
                let den = dot(d, *normal);
                if den == 0.0 {
                    continue;
                }
                dot(sub(*point, o), *normal) / den
            }
        };
        if t > EPS && t < tmax && best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, i));
        }
    }
    best
}

fn normal_at(ob: &Object, p: Vec3) -> Vec3 {
    match ob {
        Object::Sphere { center, .. } => norm(sub(p, *center)),
        Object::Plane { normal, .. } => norm(*normal),
    }
}

/// One evaluated sample waiting for the kernel: where it goes and its channel weights.
struct Pending {
    pixel: usize,
    w: Vec3,
}

/// Render `scene`; `progress(rows)` is called as rows finish (from worker threads).
pub fn render(scene: &Scene, progress: &(dyn Fn(u64) + Sync)) -> Result<Render> {
    let f = &scene.file;
    let mats = f
        .materials
        .iter()
        .zip(&scene.configs)
        .map(|(m, c)| {
            let p = Pipeline::new(c)?;
            let has_coef = p.coef.is_some();
            let coef = if has_coef {
                coef_f64(p.config().coef, m.model, m.n as f64)
            } else {
                1.0
            };
            let f_out = p.out_format().frac;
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
                f_out,
                ks_rq: Requant::new(2 * f_out, f_out, Round::HalfEven),
                active: m.ks.iter().any(|&k| k > 0.0),
                kernel: Kernel::new(&p),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let pipelines: Vec<Vec<String>> = mats
        .iter()
        .map(|m| {
            m.kernel
                .pipeline()
                .stages()
                .iter()
                .map(|s| s.kind.name().to_string())
                .collect()
        })
        .collect();

    let cam = &f.camera;
    let (w, h) = (cam.width as usize, cam.height as usize);
    let fwd = norm(sub(cam.target, cam.position));
    let mut up = norm(cam.up.unwrap_or([0.0, 1.0, 0.0]));
    if cross(fwd, up).iter().all(|c| c.abs() < 1e-12) {
        up = if fwd[2].abs() < 0.9 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        };
    }
    let right = norm(cross(fwd, up));
    let upv = cross(right, fwd);
    let th = (cam.fov.to_radians() * 0.5).tan();
    let aspect = w as f64 / h as f64;

    struct Tile {
        diffuse: Vec<Vec3>,
        reference: Vec<Vec3>,
        cs16: Vec<Vec3>,
        fixed: Vec<Vec3>,
        counts: Vec<(u64, u64, StageCounts)>,
    }

    let tiles: Vec<Tile> = (0..h.div_ceil(TILE_ROWS))
        .into_par_iter()
        .map(|ti| {
            let y0 = ti * TILE_ROWS;
            let y1 = (y0 + TILE_ROWS).min(h);
            let np = (y1 - y0) * w;
            let mut t = Tile {
                diffuse: vec![[0.0; 3]; np],
                reference: vec![[0.0; 3]; np],
                cs16: vec![[0.0; 3]; np],
                fixed: vec![[0.0; 3]; np],
                counts: vec![(0, 0, StageCounts::default()); mats.len()],
            };
            // Per material: the kernel's input slices and where each result goes.
            let mut xs: Vec<Vec<u64>> = vec![Vec::new(); mats.len()];
            let mut nls: Vec<Vec<u64>> = vec![Vec::new(); mats.len()];
            let mut pend: Vec<Vec<Pending>> = (0..mats.len()).map(|_| Vec::new()).collect();
            for y in y0..y1 {
                for x in 0..w {
                    let pix = (y - y0) * w + x;
                    let px = (2.0 * (x as f64 + 0.5) / w as f64 - 1.0) * th * aspect;
                    let py = (1.0 - 2.0 * (y as f64 + 0.5) / h as f64) * th;
                    let d = norm([
                        fwd[0] + px * right[0] + py * upv[0],
                        fwd[1] + px * right[1] + py * upv[1],
                        fwd[2] + px * right[2] + py * upv[2],
                    ]);
                    let Some((tt, oi)) = hit(&f.objects, cam.position, d, f64::INFINITY) else {
                        continue;
                    };
                    let mi = scene.object_material[oi];
                    let m = &mats[mi];
                    t.counts[mi].0 += 1;
                    let p = [
                        cam.position[0] + tt * d[0],
                        cam.position[1] + tt * d[1],
                        cam.position[2] + tt * d[2],
                    ];
                    let v = scale(d, -1.0);
                    let mut nrm = normal_at(&f.objects[oi], p);
                    if dot(nrm, v) < 0.0 {
                        if matches!(f.objects[oi], Object::Plane { .. }) {
                            nrm = scale(nrm, -1.0);
                        } else {
                            continue;
                        }
                    }
                    for light in &f.lights {
                        let (l, e, dist) = match light {
                            Light::Directional {
                                direction,
                                intensity,
                            } => (scale(norm(*direction), -1.0), *intensity, f64::INFINITY),
                            Light::Point {
                                position,
                                intensity,
                            } => {
                                let dl = sub(*position, p);
                                let d2 = dot(dl, dl);
                                (norm(dl), scale(*intensity, 1.0 / d2), d2.sqrt())
                            }
                        };
                        let nl = dot(nrm, l);
                        if nl <= 0.0 {
                            continue;
                        }
                        if f.shadows && hit(&f.objects, p, l, dist).is_some() {
                            continue;
                        }
                        if let Some(kd) = m.kd {
                            for c in 0..3 {
                                t.diffuse[pix][c] += kd[c] * e[c] * nl / std::f64::consts::PI;
                            }
                        }
                        if !m.active {
                            continue;
                        }
                        let wv = [m.ks[0] * e[0], m.ks[1] * e[1], m.ks[2] * e[2]];
                        if wv.iter().all(|&c| c <= 0.0) {
                            continue;
                        }
                        let cnt = &mut t.counts[mi];
                        cnt.1 += 1;
                        let st = &mut cnt.2;
                        let lc = lobe_cosine(m.model, l, v, nrm);
                        if m.model.uses_half_vector() {
                            st.h += 1;
                        } else {
                            st.r += 1;
                        }
                        let nlf = if m.model.uses_nl() { nl.min(1.0) } else { 1.0 };
                        let sc = m.coef * nlf;
                        let (cr, cc) = (cos_n(lc, m.n as f64) * sc, cs16(lc, m.n as f64) * sc);
                        for (c, wc) in wv.iter().enumerate() {
                            t.reference[pix][c] += wc * cr;
                            t.cs16[pix][c] += wc * cc;
                        }
                        // The datapath: sub, mul and the clamp check first.
                        let xc = code(lc, m.f_in) as u64;
                        st.sub += 1;
                        st.mul += 1;
                        st.clamp += 1;
                        let dd = (1u128 << m.f_in) - xc as u128;
                        if m.kernel.pipeline().mul.apply(dd * m.n as u128) >= m.one_mul {
                            st.clamped += 1;
                            continue;
                        }
                        xs[mi].push(xc);
                        if let Some(fnl) = m.f_nl {
                            st.nl_input += 1;
                            nls[mi].push(code(nlf, fnl) as u64);
                        }
                        pend[mi].push(Pending { pixel: pix, w: wv });
                    }
                }
            }
            let mut lobe = Vec::new();
            let mut out = Vec::new();
            for (mi, m) in mats.iter().enumerate() {
                let k = xs[mi].len();
                if k == 0 {
                    continue;
                }
                let ns = vec![m.n; k];
                lobe.resize(k, 0);
                out.resize(k, 0);
                let nl = m.f_nl.map(|_| &nls[mi][..]);
                m.kernel
                    .eval(&xs[mi], &ns, nl, &mut lobe[..k], &mut out[..k]);
                let st = &mut t.counts[mi].2;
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
                for (pd, &o) in pend[mi].iter().zip(&out[..k]) {
                    for c in 0..3 {
                        if pd.w[c] > 0.0 {
                            st.ks += 1;
                            let y = m.ks_rq.apply(o as u128 * code(pd.w[c], m.f_out));
                            t.fixed[pd.pixel][c] += y as f64 * unit;
                        }
                    }
                }
            }
            progress((y1 - y0) as u64);
            t
        })
        .collect();

    let mut r = Render {
        width: w,
        height: h,
        diffuse: Vec::with_capacity(w * h),
        reference: Vec::with_capacity(w * h),
        cs16: Vec::with_capacity(w * h),
        fixed: Vec::with_capacity(w * h),
        materials: f
            .materials
            .iter()
            .zip(pipelines)
            .map(|(m, p)| MaterialCounts {
                name: m.name.clone(),
                model: m.model.name().to_string(),
                pipeline: p,
                ..Default::default()
            })
            .collect(),
    };
    for t in tiles {
        r.diffuse.extend(t.diffuse);
        r.reference.extend(t.reference);
        r.cs16.extend(t.cs16);
        r.fixed.extend(t.fixed);
        for (mc, (px, s, st)) in r.materials.iter_mut().zip(t.counts) {
            mc.pixels += px;
            mc.samples += s;
            mc.stages.add(&st);
        }
    }
    Ok(r)
}

impl Render {
    /// The stage counts summed over materials.
    pub fn total(&self) -> StageCounts {
        let mut s = StageCounts::default();
        for m in &self.materials {
            s.add(&m.stages);
        }
        s
    }
}
