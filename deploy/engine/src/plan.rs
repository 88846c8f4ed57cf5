//! Plan distribution and the consistency check (docs/deploy.md).
//!
//! The world serves its scenario's plan on `baton/S/plan` ([`serve`]; the
//! world part and `baton run`'s Zenoh transport both do):
//! the plan file's text, every map it loads, the seed and the content hash
//! ([`PlanSource::hash`]). An agent or viz part started without a plan
//! fetches it ([`fetch`]) and compiles it ([`adopt`]; the parts' `join`
//! does both), so an agent host
//! needs only the binary and the world's (or router's) address. A part
//! started with a plan compares it with the world's ([`check`]) and refuses
//! to run when the hash or the seed differs; the world logs the parts it
//! saw with another plan (they say theirs in the query, a [`PlanAsk`]).

use crate::scenario::{PlanSource, Scenario, from_source};
use plan_file::Compiler;
use std::time::Duration;
use wire::{Keys, PlanAsk, PlanOffer, WireMessage};
use zenoh::query::Queryable;
use zenoh::{Session, Wait};

/// How long one query waits for the world's answer.
const QUERY_TIMEOUT: Duration = Duration::from_secs(2);

/// The offer of `scenario`.
pub fn offer_of(scenario: &Scenario) -> PlanOffer {
    PlanOffer {
        version: PlanOffer::VERSION,
        scenario: scenario.name.clone(),
        file: scenario.source.file.clone(),
        text: scenario.source.text.clone(),
        maps: scenario.source.maps.clone(),
        seed: scenario.seed,
        hash: scenario.plan_hash.clone(),
    }
}

/// The question a part asks: who it is and, when it was started with a
/// plan, that plan's name, hash and seed.
pub fn ask_of(part: &str, scenario: Option<&Scenario>) -> PlanAsk {
    PlanAsk {
        version: PlanAsk::VERSION,
        part: part.to_string(),
        scenario: scenario.map(|s| s.name.clone()),
        hash: scenario.map(|s| s.plan_hash.clone()),
        seed: scenario.map(|s| s.seed),
    }
}

/// Declares the world's plan queryable. A query whose [`PlanAsk`] names
/// another plan or seed is answered all the same (the asker refuses
/// itself, naming both sides) and logged here.
pub async fn serve(
    session: &Session,
    keys: &Keys,
    scenario: &Scenario,
) -> Result<Queryable<()>, String> {
    let offer = offer_of(scenario);
    let payload = offer.encode();
    let key = keys.plan();
    let encoding = net::encoding_of::<PlanOffer>();
    session
        .declare_queryable(keys.plan())
        .callback(move |query| {
            if let Some(ask) = query.payload().map(|p| PlanAsk::decode(&p.to_bytes())) {
                match ask {
                    Ok(ask) => log_mismatch(&offer, &ask),
                    Err(e) => {
                        tracing::warn!(target: "baton::world", "a plan query with a bad ask: {e}")
                    }
                }
            }
            // A failed reply is the asker's link going away, which the
            // asker reports.
            if let Err(e) = (query.reply(key.as_str(), payload.clone()))
                .encoding(encoding.clone())
                .wait()
            {
                tracing::debug!(target: "baton::world", "a plan reply was not sent: {e}");
            }
        })
        .await
        .map_err(|e| format!("serving the plan on {}: {e}", keys.plan()))
}

fn log_mismatch(offer: &PlanOffer, ask: &PlanAsk) {
    if let Some(message) = mismatch(offer, ask) {
        tracing::warn!(target: "baton::world", "refused {}: {message}", ask.part);
    } else {
        tracing::info!(target: "baton::world", "{} asked for the plan", ask.part);
    }
}

/// What differs between the world's plan and an asker's, if anything: a
/// sentence naming both sides' plan, hash and seed.
pub fn mismatch(offer: &PlanOffer, ask: &PlanAsk) -> Option<String> {
    let (Some(hash), Some(seed)) = (&ask.hash, ask.seed) else {
        return None;
    };
    if *hash == offer.hash && seed == offer.seed {
        return None;
    }
    let theirs = ask.scenario.as_deref().unwrap_or("?");
    Some(format!(
        "{} runs plan {theirs} (sha256 {}) with seed {seed}, the world runs plan {} (sha256 {}) with seed {}",
        ask.part,
        short(hash),
        offer.scenario,
        short(&offer.hash),
        offer.seed
    ))
}

/// The first 12 hex digits of a hash, as messages show it.
pub fn short(hash: &str) -> &str {
    hash.get(..12).unwrap_or(hash)
}

/// Asks for the world's plan until one answers or `within` passes.
///
/// With `keys` it asks that swarm's `baton/S/plan`; without, every swarm's
/// (`baton/*/plan`) and takes the one that answers (several: an error
/// listing them, to pick one with `--swarm`). Says once that it waits.
pub async fn fetch(
    session: &Session,
    keys: Option<&Keys>,
    ask: &PlanAsk,
    within: Duration,
    say: &(dyn Fn(&str) + Send + Sync),
) -> Result<(Keys, PlanOffer), String> {
    let selector = keys.map_or_else(Keys::any_plan, Keys::plan);
    let until = tokio::time::Instant::now() + within;
    let mut said = false;
    loop {
        let replies = session
            .get(&selector)
            .payload(ask.encode())
            .timeout(QUERY_TIMEOUT)
            .await
            .map_err(|e| format!("asking {selector} for the plan: {e}"))?;
        let mut offers: Vec<(Keys, PlanOffer)> = Vec::new();
        while let Ok(reply) = replies.recv_async().await {
            let Ok(sample) = reply.result() else { continue };
            let Some(swarm) = Keys::swarm_of_plan(sample.key_expr().as_str()) else {
                continue;
            };
            match PlanOffer::decode(&sample.payload().to_bytes()) {
                Ok(offer) if !offers.iter().any(|(k, _)| *k == swarm) => {
                    offers.push((swarm, offer))
                }
                Ok(_) => {}
                Err(e) => tracing::warn!(
                    target: "baton::plan",
                    "the plan served on {} did not decode: {e}",
                    sample.key_expr()
                ),
            }
        }
        match offers.len() {
            1 => return Ok(offers.remove(0)),
            0 => {}
            _ => {
                let names: Vec<String> = (offers.iter())
                    .map(|(k, o)| format!("{} ({}, seed {})", k.swarm(), o.scenario, o.seed))
                    .collect();
                return Err(format!(
                    "several swarms serve a plan here: {}; pick one with --swarm NAME",
                    names.join(", ")
                ));
            }
        }
        if tokio::time::Instant::now() >= until {
            return Err(format!(
                "no world answered {selector} within {} s (is `baton world` running, and do --connect/--swarm name its swarm?)",
                within.as_secs()
            ));
        }
        if !said {
            say(&format!("waiting for the world's plan on {selector}"));
            said = true;
        }
        tokio::time::sleep(Duration::from_millis(250)).await;
    }
}

/// Checks that the world's `offer` is `ours` (same hash and seed): `Err`
/// names both sides when not.
pub fn check(part: &str, ours: &Scenario, offer: &PlanOffer) -> Result<(), String> {
    match mismatch(offer, &ask_of(part, Some(ours))) {
        None => Ok(()),
        Some(message) => Err(format!(
            "refused: {message}; start it with the world's plan and --seed, or give no plan to take the world's"
        )),
    }
}

/// The scenario of the world's `offer`, compiled here with `compiler`
/// after checking its hash.
pub fn adopt(offer: PlanOffer, compiler: &Compiler) -> Result<Scenario, String> {
    let source = PlanSource {
        file: offer.file,
        text: offer.text,
        maps: offer.maps,
    };
    if source.hash() != offer.hash {
        return Err(format!(
            "the world's plan {} does not match its own hash {} (served {})",
            offer.scenario,
            short(&offer.hash),
            short(&source.hash())
        ));
    }
    from_source(source, offer.seed, compiler).map_err(|e| format!("the world's plan: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::build;

    #[test]
    fn another_plan_or_seed_is_refused_naming_both() {
        let world = build("robotarium-5", 3).unwrap();
        let offer = offer_of(&world);
        assert!(check("agents 1", &world, &offer).is_ok());
        let seed0 = build("robotarium-5", 0).unwrap();
        let e = check("agents 1", &seed0, &offer).unwrap_err();
        assert!(
            e.contains("with seed 0") && e.contains("with seed 3"),
            "{e}"
        );
        let other = build("securing-a-building", 3).unwrap();
        let e = check("agents 4, 5", &other, &offer).unwrap_err();
        assert!(
            e.contains("plan securing-a-building")
                && e.contains("plan robotarium-5")
                && e.contains(short(&other.plan_hash))
                && e.contains(short(&world.plan_hash)),
            "{e}"
        );
        // An asker without a plan is never refused.
        assert_eq!(mismatch(&offer, &ask_of("viz 0", None)), None);
    }

    #[test]
    fn an_offer_is_adopted_only_when_it_matches_its_hash() {
        let world = build("securing-a-building", 2).unwrap();
        let adopted = adopt(offer_of(&world), &Compiler::new()).unwrap();
        assert_eq!(adopted.plan_hash, world.plan_hash);
        assert_eq!(adopted.start, world.start);
        let mut tampered = offer_of(&world);
        tampered.text.push_str("\n# changed on the way\n");
        let e = adopt(tampered, &Compiler::new()).unwrap_err();
        assert!(e.contains("does not match its own hash"), "{e}");
    }
}
