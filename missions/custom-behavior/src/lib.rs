//! # A behavior of your own: `line-up`
//!
//! Baton's behaviors are implementations of [`mission_kit::Behavior`]
//! (the paper's Section II: a nominal controller ûᵢ, a required graph 𝒢,
//! a local completion test sᵢ). A program adds its own without forking
//! Baton in three steps, all shown here:
//!
//! 1. implement the trait ([`LineUp`]);
//! 2. register a builder for it with the plan compiler under the name plan
//!    files use ([`compiler`]: `plan_file::Compiler::with_behavior`), which
//!    reads the stage's fields into a serde type ([`LineUpDoc`]);
//! 3. build the scenario with that compiler and run it through the engine
//!    (`engine::scenario::build_with`, `engine::run`; see `src/main.rs`).
//!
//! The framework does the rest: the barrier QP keeps the robots apart and
//! the required graph in range, the consensus sequencer switches stages.
//!
//! # The law
//! Robot number m of the team (id order) goes to gₘ = a + m·s·d, the
//! anchor a plus m spacings s along the unit direction d:
//! ûᵢ = sat_v(k (gₘ − xᵢ)), done within ε of gₘ. The required graph is the
//! path of the team in id order (each robot keeps its neighbours on the
//! line in range), so s must be below Δ.

use mission_kit::{AgentId, Behavior, BehaviorContext, Graph, Parameter, Vec2};
use plan_file::{BehaviorArgs, Compiler};
use serde::Deserialize;
use std::sync::Arc;

/// The robots of a team, in id order, evenly spaced on a line.
#[derive(Clone, Debug)]
pub struct LineUp {
    graph: Graph,
    members: Vec<AgentId>,
    anchor: Vec2,
    direction: Vec2,
    spacing: f64,
    max_speed: f64,
    epsilon: f64,
}

impl LineUp {
    /// `members` (in order) from `anchor` along `direction` (normalised),
    /// `spacing` m apart, at up to `max_speed`, done within `epsilon`.
    pub fn new(
        members: &[AgentId],
        anchor: Vec2,
        direction: Vec2,
        spacing: f64,
        max_speed: f64,
        epsilon: f64,
    ) -> Result<LineUp, String> {
        let norm = direction.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(format!(
                "`direction` must be a non-zero vector, got [{}, {}]",
                direction.x, direction.y
            ));
        }
        for (name, v) in [
            ("spacing", spacing),
            ("max_speed", max_speed),
            ("epsilon", epsilon),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("`{name}` must be a positive number, got {v}"));
            }
        }
        if !(anchor.x.is_finite() && anchor.y.is_finite()) {
            return Err("`anchor` must be a finite point".into());
        }
        Ok(LineUp {
            graph: Graph::line(members),
            members: members.to_vec(),
            anchor,
            direction: direction / norm,
            spacing,
            max_speed,
            epsilon,
        })
    }

    /// gₘ of robot `id`, if it is in the team.
    pub fn goal(&self, id: AgentId) -> Option<Vec2> {
        let m = self.members.iter().position(|&a| a == id)?;
        Some(self.anchor + (m as f64 * self.spacing) * self.direction)
    }
}

impl Behavior for LineUp {
    fn name(&self) -> &str {
        "line-up"
    }

    fn required_graph(&self) -> &Graph {
        &self.graph
    }

    fn nominal_control(&self, ctx: &BehaviorContext<'_>) -> Vec2 {
        let Some(goal) = self.goal(ctx.me) else {
            return Vec2::zeros();
        };
        let u = goal - ctx.position;
        let speed = u.norm();
        if speed > self.max_speed {
            u * (self.max_speed / speed)
        } else {
            u
        }
    }

    fn is_complete(&self, ctx: &BehaviorContext<'_>) -> bool {
        self.goal(ctx.me)
            .is_none_or(|g| (ctx.position - g).norm() <= self.epsilon)
    }

    fn parameters(&self) -> Vec<Parameter> {
        vec![
            Parameter {
                name: "spacing",
                value: self.spacing,
                unit: "m",
                meaning: "distance between neighbours on the line",
            },
            Parameter {
                name: "max_speed",
                value: self.max_speed,
                unit: "m/s",
                meaning: "top nominal speed",
            },
            Parameter {
                name: "epsilon",
                value: self.epsilon,
                unit: "m",
                meaning: "a robot within this of its spot is done",
            },
        ]
    }
}

/// A `line-up` entry of a plan file, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineUpDoc {
    pub anchor: [f64; 2],
    pub direction: [f64; 2],
    pub spacing: f64,
    /// Default: the plan's `framework.u_max`.
    pub max_speed: Option<f64>,
    #[serde(default = "default_epsilon")]
    pub epsilon: f64,
}

fn default_epsilon() -> f64 {
    0.02
}

/// The builder the plan compiler calls for a `line-up` entry.
pub fn build_line_up(args: &BehaviorArgs<'_>) -> Result<Arc<dyn Behavior>, String> {
    let doc: LineUpDoc = args.parse()?;
    let line = LineUp::new(
        args.members,
        Vec2::new(doc.anchor[0], doc.anchor[1]),
        Vec2::new(doc.direction[0], doc.direction[1]),
        doc.spacing,
        doc.max_speed.unwrap_or(args.framework.u_max),
        doc.epsilon,
    )?;
    Ok(Arc::new(line))
}

/// The plan compiler with the shipped behaviors and `line-up`.
pub fn compiler() -> Compiler {
    Compiler::new().with_behavior("line-up", build_line_up)
}

/// The example plan, `line-up.toml` beside this crate: in the checkout
/// cargo runs it from (`cargo run`, `cargo test` set `CARGO_MANIFEST_DIR`
/// when they run it), else where it was built.
pub fn plan_path() -> String {
    let dir = std::env::var("CARGO_MANIFEST_DIR")
        .unwrap_or_else(|_| env!("CARGO_MANIFEST_DIR").to_string());
    format!("{dir}/line-up.toml")
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::{RunOptions, Transport, scenario};

    #[test]
    fn a_plan_naming_line_up_runs_to_the_end_through_the_engine() {
        let s =
            scenario::build_with(&plan_path(), 0, &compiler()).unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = (0..s.plan.len())
            .map(|k| s.plan.behavior(k).map_or("?", |b| b.name()))
            .collect();
        assert_eq!(names, ["line up along x", "hold", "line up along y"]);
        for transport in [Transport::Local, Transport::Kinematic] {
            let options = RunOptions::for_scenario(&s).with_transport(transport);
            let r = engine::run(&s, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
            assert!(r.finished, "{transport:?}: {}", r.summary());
            assert_eq!(r.collision_ticks, 0, "{transport:?}");
            assert_eq!(r.connectivity_violations, 0, "{transport:?}");
            // Every robot ran all three stages.
            for t in &r.timelines {
                assert_eq!(t.behaviors.len(), 3, "{transport:?}: agent {}", t.id);
            }
            if transport == Transport::Local {
                let w = r.world.expect("the local transport has the world");
                assert_eq!((w.robot_robot, w.robot_wall), (0, 0));
            }
        }
    }

    #[test]
    fn without_the_registration_the_plan_is_refused_at_the_behavior() {
        let e = scenario::build(&plan_path(), 0).unwrap_err().to_string();
        assert!(e.contains("line-up.toml:"), "{e}");
        assert!(e.contains("unknown variant `line-up`"), "{e}");
    }

    #[test]
    fn bad_fields_are_refused_with_the_place() {
        let text = std::fs::read_to_string(plan_path()).unwrap();
        let bad = text.replacen("spacing = 0.35", "spacing = -1.0", 1);
        let e = compiler()
            .compile("bad.toml", &bad)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.toml:"), "{e}");
        assert!(e.contains("`spacing` must be a positive number"), "{e}");
        let typo = text.replacen("spacing = 0.35", "spacng = 0.35", 1);
        let e = compiler()
            .compile("typo.toml", &typo)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `spacng`"), "{e}");
    }

    #[test]
    fn goals_are_evenly_spaced_in_id_order() {
        let ids = [AgentId(3), AgentId(7)];
        let l = LineUp::new(
            &ids,
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 2.0),
            0.3,
            0.2,
            0.01,
        )
        .unwrap();
        assert_eq!(l.goal(AgentId(3)), Some(Vec2::new(1.0, 0.0)));
        assert!((l.goal(AgentId(7)).unwrap() - Vec2::new(1.0, 0.3)).norm() < 1e-12);
        assert_eq!(l.goal(AgentId(1)), None);
        assert!(LineUp::new(&ids, Vec2::zeros(), Vec2::zeros(), 0.3, 0.2, 0.01).is_err());
    }
}
