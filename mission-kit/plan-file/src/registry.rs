//! Behaviors of your own in plan files, without forking Baton.
//!
//! The plan compiler knows the shipped behaviors (`behaviors` crate) by the
//! names of [`crate::doc::BehaviorDoc`]. A [`Compiler`] also knows the ones
//! a program registers: [`Compiler::with_behavior`] binds a name to a
//! builder, and a stage that names it hands the builder its team's table
//! as written (minus `behavior`), the team's members and the framework's
//! parameters ([`BehaviorArgs`]).
//!
//! ```
//! use mission_kit::{Behavior, BehaviorContext, Graph, Parameter, Vec2};
//! use plan_file::{BehaviorArgs, Compiler};
//! use std::sync::Arc;
//!
//! #[derive(Debug)]
//! struct Still(Graph);
//! impl Behavior for Still {
//!     fn name(&self) -> &str { "still" }
//!     fn required_graph(&self) -> &Graph { &self.0 }
//!     fn nominal_control(&self, _: &BehaviorContext<'_>) -> Vec2 { Vec2::zeros() }
//!     fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool { ctx.elapsed > 1.0 }
//!     fn parameters(&self) -> Vec<Parameter> { Vec::new() }
//! }
//!
//! let compiler = Compiler::new().with_behavior("still", |args: &BehaviorArgs<'_>| {
//!     Ok(Arc::new(Still(args.graph("graph", "none")?)) as Arc<dyn Behavior>)
//! });
//! let plan = compiler.compile("still.toml", r#"
//!     [mission]
//!     name = "still"
//!     agents = [1, 2]
//!     [start]
//!     positions = { 1 = [0.0, 0.0], 2 = [0.3, 0.0] }
//!     [[stage]]
//!     name = "wait"
//!     teams.all = { behavior = "still", graph = "complete" }
//! "#).unwrap();
//! assert_eq!(plan.plan.len(), 1);
//! ```

use crate::build::Source;
use crate::doc::{BehaviorDoc, PlanDoc};
use crate::entry::{BehaviorArgs, BehaviorBuilder, Entries, Resolved};
use crate::{MapLoader, MissionPlan};
use mission_kit::{Behavior, Map, SourceError};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// The plan compiler: plan files to [`MissionPlan`]s, with the shipped
/// behaviors and any registered here.
#[derive(Clone, Default)]
pub struct Compiler {
    custom: BTreeMap<String, Arc<BehaviorBuilder>>,
}

impl std::fmt::Debug for Compiler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Compiler")
            .field("custom", &self.custom.keys().collect::<Vec<_>>())
            .finish()
    }
}

impl Compiler {
    /// The shipped behaviors only.
    pub fn new() -> Self {
        Compiler::default()
    }

    /// Registers `name` (a shipped name is refused when a plan uses it:
    /// see [`Compiler::shadowed`]).
    pub fn with_behavior<F>(mut self, name: &str, builder: F) -> Self
    where
        F: Fn(&BehaviorArgs<'_>) -> Result<Arc<dyn Behavior>, String> + Send + Sync + 'static,
    {
        self.custom.insert(name.to_string(), Arc::new(builder));
        self
    }

    /// Registered names, sorted.
    pub fn registered(&self) -> Vec<&str> {
        self.custom.keys().map(String::as_str).collect()
    }

    /// Registered names that are also shipped ones (the shipped one wins:
    /// a plan file means the same in every program).
    pub fn shadowed(&self) -> Vec<&str> {
        self.registered()
            .into_iter()
            .filter(|n| BehaviorDoc::is_shipped(n))
            .collect()
    }

    /// Parses and checks a plan; `file` names it in errors, and a map it
    /// names is read from disk relative to `file`'s folder.
    pub fn compile(&self, file: &str, text: &str) -> Result<MissionPlan, SourceError> {
        let folder = Path::new(file)
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        self.compile_with_maps(file, text, &|name: &str| {
            Map::load(folder.join(name)).map_err(|e| e.to_string())
        })
    }

    /// As [`Compiler::compile`], with `load_map` finding the map a plan
    /// names (e.g. among maps compiled into a binary).
    pub fn compile_with_maps(
        &self,
        file: &str,
        text: &str,
        load_map: &MapLoader<'_>,
    ) -> Result<MissionPlan, SourceError> {
        let doc: PlanDoc =
            toml::from_str(text).map_err(|e| SourceError::from_toml(file, text, &e))?;
        crate::build::build(&Source { file, text }, doc, load_map, self)
    }

    /// Reads, parses and checks the plan file at `path`.
    pub fn load(&self, path: &Path) -> Result<MissionPlan, SourceError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SourceError {
            file: name.clone(),
            location: mission_kit::Location { line: 0, column: 0 },
            message: format!("cannot read the plan file: {e}"),
        })?;
        self.compile(&name, &text)
    }
}

impl Entries for Compiler {
    /// Looks up a team's entry: a shipped behavior (typed fields checked,
    /// unknown ones refused) or a registered one.
    fn resolve(&self, entry: &toml::Table) -> Result<Resolved<'_>, String> {
        let name = match entry.get("behavior") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(other) => return Err(format!("`behavior` must be a name, got {other}")),
            None => return Err("missing field `behavior`".into()),
        };
        if !BehaviorDoc::is_shipped(&name)
            && let Some(builder) = self.custom.get(&name)
        {
            let mut params = entry.clone();
            params.remove("behavior");
            return Ok(Resolved::Custom {
                name,
                builder: builder.as_ref(),
                params,
            });
        }
        toml::Value::Table(entry.clone())
            .try_into::<BehaviorDoc>()
            .map(Resolved::Shipped)
            .map_err(|e| {
                let mut msg = e.message().to_string();
                if !self.custom.is_empty() && msg.contains("unknown variant") {
                    msg.push_str(&format!(
                        "; or one this program registered: {}",
                        self.registered().join(", ")
                    ));
                }
                msg
            })
    }
}
