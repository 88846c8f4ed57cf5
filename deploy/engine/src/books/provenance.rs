//! What produced a report: Baton's version, the plan and its hash, the
//! framework's parameters as the run used them (the report's
//! `provenance`, docs/report.md).

use crate::report::{FrameworkParameters, Provenance, REPORT_SCHEMA_VERSION};
use crate::scenario::Scenario;
use agent::ClassK;
use agent::brain::Transition;
use agent::consensus::ConsensusRule;

/// What produced a report of `scenario` (the report's `provenance`).
pub fn provenance(scenario: &Scenario) -> Provenance {
    let b = &scenario.config.barrier;
    let class_k = |k: &ClassK| match k {
        ClassK::Linear { gamma } => format!("linear({gamma})"),
        ClassK::Cubic { gamma } => format!("cubic({gamma})"),
    };
    Provenance {
        schema_version: REPORT_SCHEMA_VERSION,
        baton_version: env!("CARGO_PKG_VERSION").to_string(),
        plan: scenario.name.clone(),
        plan_hash: scenario.plan_hash.clone(),
        framework: FrameworkParameters {
            delta: b.delta,
            safety_distance: b.safety_distance,
            u_max: b.u_max,
            gamma: b.connectivity.gamma,
            rho: b.connectivity.rho,
            collision: class_k(&b.collision),
            consensus: match scenario.config.consensus {
                ConsensusRule::MinPlus { n } => format!("min-plus(n = {n})"),
                ConsensusRule::Averaging { sigma_bar, eta_bar } => {
                    format!("averaging(sigma_bar = {sigma_bar}, eta_bar = {eta_bar})")
                }
            },
            transition: match scenario.config.transition {
                Transition::Fcbf => "fcbf",
                Transition::RendezvousGlue => "rendezvous-glue",
            }
            .to_string(),
            robots: match scenario.config.unicycle {
                None => "single-integrator".to_string(),
                Some(m) => format!("unicycle(d = {})", m.projection_distance),
            },
        },
    }
}
