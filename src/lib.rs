//! glint: a bit-accurate model of the division-free cs_16 specular datapath.
pub mod format;
pub mod paper;
pub mod reference;
