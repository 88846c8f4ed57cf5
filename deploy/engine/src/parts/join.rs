//! A part joining a world (agent, viz): the plan it runs and its swarm's
//! keys, from what it was given and the world's offer ([`crate::plan`]).

use super::{PartError, STARTUP, Say, swarm_keys};
use crate::plan::{adopt, ask_of, check, fetch, short};
use crate::scenario::Scenario;
use plan_file::Compiler;
use wire::Keys;
use zenoh::Session;

/// What a joining part (agent, viz) was told of the plan.
#[derive(Clone, Debug, Default)]
pub struct Joining {
    /// The scenario it was started with; `None` to take the world's.
    pub scenario: Option<Scenario>,
    /// The swarm's name (default: the scenario's; without a scenario,
    /// whichever swarm's world answers).
    pub swarm: Option<String>,
    /// Without a scenario: the seed it expects the world to run, if any.
    pub seed: Option<u64>,
}

/// The scenario a joining part runs and its swarm's keys: the one it was
/// given, checked against the world's (the world must answer within
/// [`STARTUP`]), or the world's own, compiled here.
pub async fn join(
    session: &Session,
    joining: Joining,
    part: &str,
    say: Say<'_>,
) -> Result<(Scenario, Keys), PartError> {
    let Joining {
        scenario,
        swarm,
        seed,
    } = joining;
    let keys = match (&swarm, &scenario) {
        (Some(name), _) => {
            Some(Keys::new(name).map_err(|e| PartError::Setup(format!("--swarm {name:?}: {e}")))?)
        }
        (None, Some(s)) => Some(swarm_keys(s, None)?),
        (None, None) => None,
    };
    let ask = ask_of(part, scenario.as_ref());
    let (keys, offer) =
        (fetch(session, keys.as_ref(), &ask, STARTUP, say).await).map_err(PartError::Setup)?;
    let scenario = match scenario {
        Some(ours) => {
            check(part, &ours, &offer).map_err(PartError::Setup)?;
            ours
        }
        None => {
            if let Some(seed) = seed.filter(|&s| s != offer.seed) {
                return Err(PartError::Setup(format!(
                    "refused: {part} expects seed {seed}, the world of swarm {} runs plan {} with seed {}",
                    keys.swarm(),
                    offer.scenario,
                    offer.seed
                )));
            }
            let scenario = adopt(offer, &Compiler::new()).map_err(PartError::Setup)?;
            say(&format!(
                "plan {} (sha256 {}, seed {}) from the world of swarm {}",
                scenario.name,
                short(&scenario.plan_hash),
                scenario.seed,
                keys.swarm()
            ));
            scenario
        }
    };
    Ok((scenario, keys))
}
