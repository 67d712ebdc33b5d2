//! JSON Schemas (draft 2020-12) of the three JSON formats users write or read: the datapath
//! config ([`crate::datapath::Config`]), the vector-set manifest
//! ([`crate::vectors::Manifest`]) and the scene ([`crate::scene::SceneFile`]), generated
//! from the Rust types with `schemars` (the serde attributes and the value ranges the loaders
//! check included). The committed copies are `docs/schemas/NAME.schema.json`; the
//! `schemas` test checks they are current and that every example in the repository
//! validates. A schema accepts a superset of what loads: checks across fields (a squaring's
//! truncation against its formats, a manifest's hashes, a scene's material names) and
//! non-zero directions are the loaders' alone.

use crate::datapath::Config;
use crate::scene::SceneFile;
use crate::vectors::Manifest;
use schemars::JsonSchema;

fn pretty<T: JsonSchema>(title: &str) -> String {
    let mut schema = schemars::schema_for!(T);
    schema.insert("title".into(), title.into());
    let mut text = serde_json::to_string_pretty(&schema).expect("a schema serializes");
    text.push('\n');
    text
}

/// The schemas as pretty JSON (ending in a newline), by name: `config`, `manifest`, `scene`.
///
/// ```
/// let s = glint::schema::schemas();
/// assert_eq!(s.iter().map(|(n, _)| *n).collect::<Vec<_>>(), ["config", "manifest", "scene"]);
/// let config: serde_json::Value = serde_json::from_str(&s[0].1).unwrap();
/// assert_eq!(config["properties"]["input"]["$ref"], "#/$defs/InputSpec");
/// ```
pub fn schemas() -> Vec<(&'static str, String)> {
    vec![
        ("config", pretty::<Config>("glint datapath config")),
        ("manifest", pretty::<Manifest>("glint vector-set manifest")),
        ("scene", pretty::<SceneFile>("glint scene")),
    ]
}
