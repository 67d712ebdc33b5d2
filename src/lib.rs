#![warn(missing_docs)]
//! glint: a bit-accurate model of the division-free cs_16 specular datapath, swept over word
//! widths and rounding modes, checked against f64 references, and used to emit golden test
//! vectors for hardware testbenches.
//!
//! Data flows one way: [`format`] → [`reference`] → [`datapath`] → (kernel, sweep, report,
//! vectors, scene). See `ARCHITECTURE.md`.
//!
//! ```
//! use glint::datapath::{Config, Pipeline};
//! let p = Pipeline::new(&Config::preset("q16").unwrap()).unwrap();
//! let x = p.input_format().from_f64(0.99, glint::format::Round::HalfEven,
//!     glint::format::Overflow::Saturate).unwrap() as u64;
//! let t = p.eval(x, 128, None).unwrap();
//! let lobe = p.lobe_format().to_f64(t.lobe as i128);
//! assert!((lobe - glint::reference::cs16(0.99, 128.0)).abs() < 1.0 / 2048.0);
//! ```
pub mod bisect;
pub mod cluster;
pub mod datapath;
pub mod error;
pub mod exact;
pub mod format;
pub mod hw;
pub mod io;
pub mod kernel;
pub mod optimize;
pub mod paper;
pub mod progress;
pub mod reference;
pub mod report;
pub mod rng;
pub mod scene;
pub mod sweep;
pub mod vectors;

pub use error::{Error, Result};
