//! Zenoh access control by certificate common name (docs/security.md).
//!
//! Every session of a secure swarm enforces the same rules on what it
//! receives from each link (Zenoh's `access_control`, matched on the
//! common name of the certificate the link's other end presented):
//!
//! | common name | may publish (put)                            | may declare / ask |
//! |-------------|----------------------------------------------|-------------------|
//! | `agent-K`   | `agent/K/state`, `agent/K/cmd`, `agent/K/telemetry`, `events` | tokens `alive/agent/K`, `ready/agent/K`; the plan query |
//! | `world`     | `world/**`, `events`                         | tokens `alive/world/*`, `ready/world/*`; the plan queryable and its reply |
//! | `viz`       | nothing                                      | tokens `alive/viz/*`, `ready/viz/*`; the plan query |
//! | `router`    | anything (it forwards what the others sent; its own ingress checked them) | anything |
//!
//! Everyone may subscribe (samples and liveliness) to `baton/**`, and
//! every session may send anything to anyone (egress is open: what a part
//! may *receive* is not secret within the swarm). A name not in the table
//! matches no subject and gets nothing in (`default_permission: deny`).
//! The keys are [`Keys::any_swarm`]'s: a certificate is not bound to one
//! swarm name.

use super::Identity;
use mission_kit::AgentId;
use serde_json::{Value, json};
use wire::{Keys, Role};

/// The `access_control` section for a swarm of agents `agents` (besides
/// the world, the viz bridges and the router).
pub fn rules(agents: &[AgentId]) -> Value {
    let k = Keys::any_swarm();
    let everything = "**";
    let mut rules = vec![
        rule("egress-open", &[everything], &ALL_MESSAGES, &["egress"]),
        rule(
            "subscribe",
            &[&k.everything()],
            &[
                "declare_subscriber",
                "declare_liveliness_subscriber",
                "liveliness_query",
            ],
            &["ingress"],
        ),
        rule("router", &[everything], &ALL_MESSAGES, &["ingress"]),
        rule(
            "world-put",
            &[&k.all_world(), &k.events()],
            &["put"],
            &["ingress"],
        ),
        rule(
            "world-tokens",
            &[&k.alive_of_role(Role::World), &k.ready_of_role(Role::World)],
            &["liveliness_token"],
            &["ingress"],
        ),
        rule(
            "world-plan",
            &[&k.plan()],
            &["declare_queryable", "reply"],
            &["ingress"],
        ),
        rule(
            "viz-tokens",
            &[&k.alive_of_role(Role::Viz), &k.ready_of_role(Role::Viz)],
            &["liveliness_token"],
            &["ingress"],
        ),
        rule("ask-plan", &[&k.plan()], &["query"], &["ingress"]),
    ];
    let mut subjects = vec![
        subject(&Identity::Router),
        subject(&Identity::World),
        subject(&Identity::Viz),
    ];
    let mut policies = vec![
        policy("router", &["router"], &[Identity::Router.name().as_str()]),
        policy(
            "world",
            &["world-put", "world-tokens", "world-plan", "subscribe"],
            &[Identity::World.name().as_str()],
        ),
        policy(
            "viz",
            &["viz-tokens", "ask-plan", "subscribe"],
            &[Identity::Viz.name().as_str()],
        ),
    ];
    let mut everyone: Vec<String> = subjects
        .iter()
        .map(|s| s["id"].as_str().unwrap_or_default().to_string())
        .collect();
    for &id in agents {
        let name = Identity::Agent(id).name();
        let own = format!("{name}-own");
        rules.push(rule(
            &format!("{own}-put"),
            &[
                &k.agent_state(id),
                &k.agent_cmd(id),
                &k.agent_telemetry(id),
                &k.events(),
            ],
            &["put"],
            &["ingress"],
        ));
        rules.push(rule(
            &format!("{own}-tokens"),
            &[&k.alive_of(Role::Agent, id.0), &k.ready(Role::Agent, id.0)],
            &["liveliness_token"],
            &["ingress"],
        ));
        subjects.push(subject(&Identity::Agent(id)));
        policies.push(policy(
            &name,
            &[
                &format!("{own}-put"),
                &format!("{own}-tokens"),
                "ask-plan",
                "subscribe",
            ],
            &[name.as_str()],
        ));
        everyone.push(name);
    }
    let everyone: Vec<&str> = everyone.iter().map(String::as_str).collect();
    policies.push(policy("egress", &["egress-open"], &everyone));
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

/// Every message kind Zenoh's access control knows (1.10).
const ALL_MESSAGES: [&str; 9] = [
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
];

fn rule(id: &str, keys: &[&str], messages: &[&str], flows: &[&str]) -> Value {
    json!({
        "id": id,
        "key_exprs": keys,
        "messages": messages,
        "flows": flows,
        "permission": "allow",
    })
}

fn subject(who: &Identity) -> Value {
    json!({ "id": who.name(), "cert_common_names": [who.name()] })
}

fn policy(id: &str, rules: &[&str], subjects: &[&str]) -> Value {
    json!({ "id": id, "rules": rules, "subjects": subjects })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zenoh_accepts_the_rules() {
        let acl = rules(&[AgentId(1), AgentId(2)]);
        let mut cfg = zenoh::Config::default();
        cfg.insert_json5("access_control", &acl.to_string())
            .unwrap();
        let text = acl.to_string();
        assert!(text.contains("baton/*/agent/2/cmd"), "{text}");
        assert!(text.contains("\"agent-2\""), "{text}");
        assert!(!text.contains("agent/3/"), "{text}");
    }
}
