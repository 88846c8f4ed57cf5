//! [`PlanOffer`] and [`PlanAsk`]: the plan a world runs, served to the
//! parts that join it (plan distribution, docs/deploy.md).
//!
//! The world part answers queries on `baton/S/plan` with a [`PlanOffer`]:
//! the plan file's text, every map it loads, the seed and the content hash.
//! A part that was given no plan compiles the offer; one that was given a
//! plan compares its own hash and seed with the offer's and refuses to run
//! when they differ. The query carries a [`PlanAsk`] (who asks, with which
//! plan), so the world can log a part it refused.

use super::codec::WireMessage;
use serde::{Deserialize, Serialize};

/// A map a plan loads: the name the plan gives it (`mission.map`) and the
/// map file's text.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanMap {
    pub name: String,
    pub text: String,
}

/// The world's plan, the reply on `baton/S/plan` (schema
/// `baton.PlanOffer/v1`).
///
/// ```text
/// {"version": 1, "scenario": "robotarium-5", "file": "missions/robotarium-5.toml",
///  "text": "...", "maps": [{"name": "maps/x.toml", "text": "..."}],
///  "seed": 0, "hash": "3f2a…"}
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanOffer {
    pub version: u16,
    /// The plan's name (`mission.name`).
    pub scenario: String,
    /// The plan file's name on the world's host (errors name it).
    pub file: String,
    /// The plan file's text.
    pub text: String,
    /// Every map the plan loads.
    pub maps: Vec<PlanMap>,
    /// The seed of the scenario's random start.
    pub seed: u64,
    /// SHA-256 of the text and maps (lower-case hex), as the world computed
    /// it; a receiver recomputes it before trusting the texts.
    pub hash: String,
}

/// Who asks for the plan, the query's payload (schema `baton.PlanAsk/v1`):
/// e.g. `agents 1, 2, 3` and, when it was given one, its own plan.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanAsk {
    pub version: u16,
    /// The asking part, for the world's log (`agents 4, 5`, `viz 0`).
    pub part: String,
    /// Its plan's name, hash and seed, when it was started with a plan.
    pub scenario: Option<String>,
    pub hash: Option<String>,
    pub seed: Option<u64>,
}

impl WireMessage for PlanOffer {
    const SCHEMA: &'static str = "baton.PlanOffer";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        None
    }
}

impl WireMessage for PlanAsk {
    const SCHEMA: &'static str = "baton.PlanAsk";
    const VERSION: u16 = 1;

    fn version(&self) -> u16 {
        self.version
    }

    fn non_finite_field(&self) -> Option<String> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offers_and_asks_round_trip() {
        let offer = PlanOffer {
            version: PlanOffer::VERSION,
            scenario: "demo".into(),
            file: "missions/demo.toml".into(),
            text: "[mission]\nname = \"demo\"\n".into(),
            maps: vec![PlanMap {
                name: "maps/m.toml".into(),
                text: "ünïcode ✓".into(),
            }],
            seed: u64::MAX,
            hash: "ab".repeat(32),
        };
        assert_eq!(PlanOffer::decode(&offer.encode()).as_ref(), Ok(&offer));
        let ask = PlanAsk {
            version: PlanAsk::VERSION,
            part: "agents 1, 2".into(),
            hash: Some("cd".repeat(32)),
            seed: Some(3),
            ..PlanAsk::default()
        };
        assert_eq!(PlanAsk::decode(&ask.encode()).as_ref(), Ok(&ask));
        assert!(PlanOffer::decode(&ask.encode()).is_err());
    }
}
