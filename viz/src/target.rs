//! [`Target`]: where a recording goes (docs/design.md §8: spawn a viewer, connect
//! to one, or save an `.rrd`), and [`open`], which makes the Rerun
//! recording stream with Baton's blueprint.

use crate::blueprint::blueprint;
use crate::scene::Scene;
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::path::PathBuf;

/// The recordings' application id: one blueprint serves every Baton run.
pub const APPLICATION_ID: &str = "baton";

/// Where the recording goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// Write an `.rrd` file (open it later with `rerun FILE.rrd`).
    Save(PathBuf),
    /// Start a Rerun viewer (`rerun` must be on the PATH: `pip install
    /// rerun-sdk==0.36.3`) and stream to it.
    Spawn,
    /// Stream to a running viewer, e.g. `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Target::Save(path) => write!(f, "file {}", path.display()),
            Target::Spawn => f.write_str("a spawned viewer"),
            Target::Connect(url) => write!(f, "the viewer at {url}"),
        }
    }
}

/// Why a recording could not be opened; names the target.
#[derive(Debug, thiserror::Error)]
#[error("cannot record to {target}: {reason}")]
pub struct TargetError {
    pub target: String,
    pub reason: String,
}

/// Opens a recording stream to `target`, named after the scene, with
/// Baton's blueprint made active.
pub fn open(target: &Target, scene: &Scene) -> Result<RecordingStream, TargetError> {
    let builder = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_name(scene.name.clone())
        .with_blueprint(blueprint());
    let result = match target {
        Target::Save(path) => {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
                && !dir.is_dir()
            {
                return Err(TargetError {
                    target: target.to_string(),
                    reason: format!("the folder {} does not exist", dir.display()),
                });
            }
            builder.save(path)
        }
        Target::Spawn => builder.spawn(),
        Target::Connect(url) => builder.connect_grpc_opts(url.clone()),
    };
    result.map_err(|e| TargetError {
        target: target.to_string(),
        reason: match target {
            Target::Spawn => format!("{e} (is `rerun` on the PATH? pip install rerun-sdk==0.36.3)"),
            _ => e.to_string(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_folder_is_named() {
        let scene = Scene::bare("t", &[], 1.0);
        let target = Target::Save("/nonexistent-baton-dir/r.rrd".into());
        let err = open(&target, &scene).unwrap_err().to_string();
        assert!(
            err.contains("/nonexistent-baton-dir") && err.contains("does not exist"),
            "{err}"
        );
    }
}
