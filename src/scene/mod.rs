//! Scenes: a JSON scene format, and renders of its specular term three ways — f64 exact
//! cos^n (`reference.png`), f64 cs_16 (`cs16.png`) and the bit-accurate pipeline
//! (`fixed.png`) — with an error heat map and per-stage evaluation counts (`stats.json`).
//!
//! Only what a scene calls for is simulated: each material gets a pipeline with only the
//! stages its model needs, and per pixel and light only the vector (R or H), the N·L input and
//! the channels that matter are evaluated (see [`render`](render::render)).
//!
//! ```
//! use glint::scene::{render, Scene};
//! let s = Scene::from_json(r#"{
//!   "camera": {"position": [0, 0, 4], "target": [0, 0, 0], "fov": 40, "width": 16, "height": 16},
//!   "lights": [{"type": "directional", "direction": [0, 0, -1], "intensity": [1, 1, 1]}],
//!   "materials": [{"name": "m", "model": "phong", "n": 64, "ks": [1, 1, 1]}],
//!   "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]}"#,
//!   "inline", std::path::Path::new("."), None).unwrap();
//! let r = render(&s, &|_| {}).unwrap();
//! assert!(r.materials[0].pixels > 0);
//! assert_eq!(r.total().h, 0);
//! ```

mod counts;
mod errmap;
mod format;
mod geometry;
mod labels;
mod output;
mod png;
mod render;
mod stream;

pub use counts::{MaterialCounts, StageCounts};
pub use errmap::{dark_share, error_map, error_map_scaled, label, mostly_black, ErrorScale};
pub use format::{
    config_for, Camera, ConfigSpec, Light, Material, Object, Scene, SceneFile, Vec3, MAX_RESOLUTION,
};
pub use labels::{MaterialError, ObjectStats};
pub use output::{
    heat, outputs, outputs_scaled, srgb8, tone_map, ChannelError, Comparison, Outputs, Rgb8, Stats,
};
pub use render::{checked_weight_channel, render, weight_channel, ObjectRef, Render, NO_OBJECT};
pub use stream::{render_to, BAND_PIXELS};
