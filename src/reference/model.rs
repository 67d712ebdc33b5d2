use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The six lobe models of the paper.
///
/// ```
/// use glint::reference::Model;
/// let m: Model = "blinn-phong-ndf".parse().unwrap();
/// assert_eq!(m, Model::BlinnPhongNdf);
/// assert!(!m.uses_nl());
/// assert!("phong-modified".parse::<Model>().unwrap().uses_nl());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Model {
    /// cos^n of the angle between V and the mirror vector R.
    Phong,
    /// Phong with the N·L factor (its normalization includes cos θ).
    PhongModified,
    /// cos^n of the half angle (N·H), normalized over the outgoing hemisphere.
    BlinnPhong,
    /// Blinn-Phong with the N·L factor.
    BlinnPhongModified,
    /// cos^n α (N·H) normalized as a distribution of normals.
    BlinnPhongNdf,
    /// cos^n α normalized as a heightfield (projected-area) distribution.
    BlinnPhongHeightfield,
}

impl Model {
    /// All six, in the paper's order.
    pub const ALL: [Model; 6] = [
        Model::Phong,
        Model::PhongModified,
        Model::BlinnPhong,
        Model::BlinnPhongModified,
        Model::BlinnPhongNdf,
        Model::BlinnPhongHeightfield,
    ];

    /// The config name (`phong`, `blinn-phong-ndf`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Model::Phong => "phong",
            Model::PhongModified => "phong-modified",
            Model::BlinnPhong => "blinn-phong",
            Model::BlinnPhongModified => "blinn-phong-modified",
            Model::BlinnPhongNdf => "blinn-phong-ndf",
            Model::BlinnPhongHeightfield => "blinn-phong-heightfield",
        }
    }

    /// Whether the rendered term carries the N·L factor (the "modified" models), i.e. whether
    /// the datapath has its `nl` multiply.
    pub fn uses_nl(self) -> bool {
        matches!(self, Model::PhongModified | Model::BlinnPhongModified)
    }

    /// Whether the lobe's cosine is N·H (Blinn models) rather than R·V (Phong models).
    pub fn uses_half_vector(self) -> bool {
        !matches!(self, Model::Phong | Model::PhongModified)
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Model::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Model::ALL.iter().map(|m| m.name()).collect();
                format!("unknown model '{s}' (allowed: {})", names.join(", "))
            })
    }
}
