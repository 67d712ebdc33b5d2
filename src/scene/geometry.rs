//! f64 geometry of a render: vector arithmetic, ray–object hits, surface normals, the
//! camera's primary rays and the light arriving at a point.

use super::format::{Camera, Light, Object, Vec3};

/// Offset along a ray to leave the surface it starts on.
const EPS: f64 = 1e-7;

pub(super) fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(super) fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(super) fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(super) fn norm(a: Vec3) -> Vec3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}

/// The nearest hit of a ray along unit `d` from `o` with t in (EPS, tmax): (t, object).
pub(super) fn hit(objects: &[Object], o: Vec3, d: Vec3, tmax: f64) -> Option<(f64, usize)> {
    let mut best: Option<(f64, usize)> = None;
    for (i, ob) in objects.iter().enumerate() {
        let Some(t) = ray_t(ob, o, d) else {
            continue;
        };
        if t > EPS && t < tmax && best.is_none_or(|(bt, _)| t < bt) {
            best = Some((t, i));
        }
    }
    best
}

/// The ray parameter where the ray meets `ob` (the near side of a sphere unless the ray
/// starts inside or on it), or `None` when it misses.
fn ray_t(ob: &Object, o: Vec3, d: Vec3) -> Option<f64> {
    match ob {
        Object::Sphere { center, radius, .. } => {
            let oc = sub(o, *center);
            let b = dot(oc, d);
            let c = dot(oc, oc) - radius * radius;
            let disc = b * b - c;
            if disc < 0.0 {
                return None;
            }
            let s = disc.sqrt();
            let t0 = -b - s;
            Some(if t0 > EPS { t0 } else { -b + s })
        }
        Object::Plane { point, normal, .. } => {
            let den = dot(d, *normal);
            if den == 0.0 {
                return None;
            }
            Some(dot(sub(*point, o), *normal) / den)
        }
    }
}

/// The unit normal of `ob` at `p`.
pub(super) fn normal_at(ob: &Object, p: Vec3) -> Vec3 {
    match ob {
        Object::Sphere { center, .. } => norm(sub(p, *center)),
        Object::Plane { normal, .. } => norm(*normal),
    }
}

/// The pinhole camera's primary rays: one through the centre of each pixel, row 0 at the
/// top.
pub(super) struct Rays {
    /// The eye.
    pub position: Vec3,
    /// Image width in pixels.
    pub width: usize,
    /// Image height in pixels.
    pub height: usize,
    fwd: Vec3,
    right: Vec3,
    up: Vec3,
    /// tan(fov / 2).
    th: f64,
    aspect: f64,
}

impl Rays {
    pub(super) fn new(cam: &Camera) -> Rays {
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
        Rays {
            position: cam.position,
            width: w,
            height: h,
            fwd,
            right,
            up: cross(right, fwd),
            th: (cam.fov.to_radians() * 0.5).tan(),
            aspect: w as f64 / h as f64,
        }
    }

    /// The unit direction of the ray through pixel (x, y).
    pub(super) fn dir(&self, x: usize, y: usize) -> Vec3 {
        let (fwd, right, upv) = (self.fwd, self.right, self.up);
        let px = (2.0 * (x as f64 + 0.5) / self.width as f64 - 1.0) * self.th * self.aspect;
        let py = (1.0 - 2.0 * (y as f64 + 0.5) / self.height as f64) * self.th;
        norm([
            fwd[0] + px * right[0] + py * upv[0],
            fwd[1] + px * right[1] + py * upv[1],
            fwd[2] + px * right[2] + py * upv[2],
        ])
    }
}

/// The light arriving at `p`: the unit direction towards the light, the irradiance at
/// normal incidence (point lights fall off as 1/d²) and the distance to the light.
pub(super) fn light_at(light: &Light, p: Vec3) -> (Vec3, Vec3, f64) {
    match light {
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
    }
}
