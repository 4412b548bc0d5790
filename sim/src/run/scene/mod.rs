//! Scene files: TOML descriptions of a column experiment. Every parameter
//! of MODEL.md §1 is a setting with its default; unknown keys are rejected;
//! `--set key=value` overrides any entry. Units are the study's: lengths in
//! the unit in which the mean diameter is 0.6, g = 9.81.

mod record;
mod settings;
#[cfg(test)]
mod tests;
mod validate;

use std::path::Path;

use serde::{Deserialize, Serialize};

pub use record::*;
pub use settings::*;
pub use validate::MAX_ASPECT;

/// A scene: one column experiment.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free text naming the experiment.
    #[serde(default)]
    pub name: String,
    /// Seed of the random diameters and placement.
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub contact: ContactSettings,
    pub column: ColumnSettings,
    #[serde(default)]
    pub integration: Integration,
    #[serde(default)]
    pub preparation: PhaseSettings,
    #[serde(default)]
    pub collapse: PhaseSettings,
    #[serde(default)]
    pub rest: RestSettings,
    #[serde(default)]
    pub record: RecordSettings,
    #[serde(default)]
    pub output: OutputSettings,
    #[serde(default)]
    pub run: RunSettings,
}

fn default_seed() -> u64 {
    1
}

/// A scene that could not be read or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("scene {path} is not valid TOML: {message}")]
    Syntax { path: String, message: String },
    #[error("scene {path}: {key}: {message}")]
    Invalid { path: String, key: String, message: String },
    #[error("--set {text}: {message}")]
    Override { text: String, message: String },
}

impl Scene {
    /// Reads a scene file and applies `key=value` overrides.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Scene::parse(&text, &path.display().to_string(), overrides)
    }

    /// Parses scene text (`origin` names it in messages).
    pub fn parse(text: &str, origin: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| SceneError::Syntax {
            path: origin.to_string(),
            message: e.message().to_string(),
        })?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let scene: Scene = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let key = e.path().to_string();
            SceneError::Invalid {
                path: origin.to_string(),
                key: if key == "." { "(top level)".into() } else { key },
                message: e.into_inner().to_string(),
            }
        })?;
        scene.validate().map_err(|(key, message)| SceneError::Invalid {
            path: origin.to_string(),
            key,
            message,
        })?;
        Ok(scene)
    }

    /// The scene as TOML text (every setting, defaults included).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scene always serialises")
    }

    /// α_r as set, or α.
    pub fn rotational_drag(&self) -> f64 {
        self.material.rotational_drag.unwrap_or(self.material.drag)
    }

    /// (α, α_r) of a phase: the phase's own where set (its α_r following
    /// its α), the material's otherwise.
    pub fn phase_drag(&self, phase: &PhaseSettings) -> (f64, f64) {
        match (phase.drag, phase.rotational_drag) {
            (_, Some(rotational)) => (phase.drag.unwrap_or(self.material.drag), rotational),
            (Some(drag), None) => (drag, drag),
            (None, None) => (self.material.drag, self.rotational_drag()),
        }
    }

    /// Steps per contact period as set, or the law's default.
    pub fn steps_per_period(&self) -> f64 {
        self.integration
            .steps_per_period
            .unwrap_or(crate::model::timestep::default_steps_per_period(self.contact.law))
    }
}

/// Applies `a.b.c=value` to a TOML table. The value is read as TOML (a
/// number, boolean, quoted string, array) or, failing that, as a bare string.
fn apply_override(table: &mut toml::Table, text: &str) -> Result<(), SceneError> {
    let err = |message: String| SceneError::Override {
        text: text.to_string(),
        message,
    };
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| err("expected key=value, e.g. contact.friction=0.3".into()))?;
    let key = key.trim();
    let value = value.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(err(format!("`{key}` is not a key path such as contact.friction")));
    }
    let parsed: toml::Value = match format!("v = {value}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").expect("just parsed"),
        Err(_) => toml::Value::String(value.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = entry
            .as_table_mut()
            .ok_or_else(|| err(format!("`{part}` is a value, not a table")))?;
    }
    current.insert(parts[parts.len() - 1].to_string(), parsed);
    Ok(())
}
