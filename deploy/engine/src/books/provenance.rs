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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn provenance_says_the_plan_its_hash_and_the_framework_as_run() {
        let s = crate::scenario::build("robotarium-5", 0).unwrap();
        let p = provenance(&s);
        assert_eq!(p.plan, "robotarium-5");
        assert_eq!(
            p.plan_hash,
            crate::scenario::plan_hash(crate::scenario::SCENARIOS[0].text)
        );
        let f = &p.framework;
        // robotarium-5.toml: Δ 0.6, Dₐ 0.17, u_max 0.2, γ 0.5, ρ 0.5,
        // collision γ 10, averaging.
        assert_eq!(
            (f.delta, f.safety_distance, f.u_max),
            (0.6, 0.17, Some(0.2))
        );
        assert_eq!((f.gamma, f.rho), (0.5, 0.5));
        assert_eq!(f.collision, "linear(10)");
        assert!(
            f.consensus.starts_with("averaging(sigma_bar = "),
            "{}",
            f.consensus
        );
        assert_eq!(f.transition, "fcbf");
        assert_eq!(f.robots, "single-integrator");
        let min_plus: crate::PlanSet = "framework.consensus=min-plus".parse().unwrap();
        let sab = crate::scenario::build_set("securing-a-building", 0, &[min_plus]).unwrap();
        assert_eq!(provenance(&sab).framework.consensus, "min-plus(n = 8)");
    }

    #[test]
    fn unicycles_and_glue_are_named() {
        let sets = [
            "mission.robots=unicycle",
            "framework.transition=rendezvous-glue",
        ]
        .map(|s| s.parse::<crate::PlanSet>().unwrap());
        let s = crate::scenario::build_set("robotarium-5", 0, &sets).unwrap();
        let f = provenance(&s).framework;
        assert_eq!(f.robots, "unicycle(d = 0.05)");
        assert_eq!(f.transition, "rendezvous-glue");
    }
}
