//! A team's entry in a stage, once its behavior's name is looked up: what
//! the plan builder needs from the compiler's registry ([`Entries`]), and
//! what a registered builder is given ([`BehaviorArgs`]).

use crate::FrameworkSpec;
use crate::behavior::graph_by_name;
use crate::doc::BehaviorDoc;
use mission_kit::{AgentId, Behavior, Graph};
use serde::de::DeserializeOwned;
use std::sync::Arc;

/// Builds a behavior from its stage entry; `Err` is a plain message that
/// the compiler places at the entry (`file:line:column: stage …, team …: …`).
pub type BehaviorBuilder =
    dyn Fn(&BehaviorArgs<'_>) -> Result<Arc<dyn Behavior>, String> + Send + Sync;

/// What a registered builder is given for one team of one stage.
pub struct BehaviorArgs<'a> {
    /// The behavior's name as written.
    pub name: &'a str,
    /// The entry's other fields, as written.
    pub params: &'a toml::Table,
    /// The team's members, in id order.
    pub members: &'a [AgentId],
    /// The plan's framework parameters (e.g. `u_max` as a default speed).
    pub framework: &'a FrameworkSpec,
}

impl BehaviorArgs<'_> {
    /// The parameters as a serde type of the builder's own (use
    /// `#[serde(deny_unknown_fields)]` to refuse typos).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, String> {
        toml::Value::Table(self.params.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())
    }

    /// The graph in field `key` over the team (`complete`, `cycle`, `line`,
    /// `star`, `none` or a list of `[a, b]` edges), `default` if absent.
    pub fn graph(&self, key: &str, default: &str) -> Result<Graph, String> {
        let doc = match self.params.get(key) {
            None => None,
            Some(v) => Some(
                v.clone()
                    .try_into()
                    .map_err(|e: toml::de::Error| format!("`{key}`: {}", e.message()))?,
            ),
        };
        graph_by_name(doc.as_ref(), self.members, default)
    }
}

/// A team's entry once its name is looked up: a shipped behavior's typed
/// fields, or a registered builder with the entry's table.
pub(crate) enum Resolved<'r> {
    Shipped(BehaviorDoc),
    Custom {
        name: String,
        builder: &'r BehaviorBuilder,
        params: toml::Table,
    },
}

/// Looks up teams' entries (the compiler, with its registry).
pub(crate) trait Entries {
    fn resolve(&self, entry: &toml::Table) -> Result<Resolved<'_>, String>;
}
