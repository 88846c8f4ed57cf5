//! `baton agent`: one Zenoh session hosting some of a scenario's agents.
//!
//! `--id N` (repeatable) or `--ids A..B` (A inclusive, B exclusive: `0..5`
//! is agents 0 to 4; `A..=B` includes B) pick the agents; ids the scenario
//! does not have are rejected (before anything runs when a scenario is
//! given, else once the world's plan arrived).

use crate::options::{JoinOpts, NetOpts, RadioOpts};
use crate::parts;
use clap::Args;
use engine::parts::PartError;
use engine::parts::agent::{self, AgentPart, agents_of};
use std::process::ExitCode;

#[derive(Args, Clone, Debug)]
pub struct AgentArgs {
    #[command(flatten)]
    pub plan: JoinOpts,
    #[command(flatten)]
    pub net: NetOpts,
    #[command(flatten)]
    pub radio: RadioOpts,
    /// An agent to host (repeatable).
    #[arg(long, value_name = "N", required_unless_present = "ids")]
    pub id: Vec<u32>,
    /// A range of agents to host: A..B (B excluded) or A..=B.
    #[arg(long, value_name = "A..B", conflicts_with = "id")]
    pub ids: Option<String>,
}

/// Parses `A..B` (B excluded) or `A..=B` (B included).
pub fn parse_range(text: &str) -> Result<Vec<u32>, String> {
    let span = crate::options::parse_span(text, "--ids")?;
    let end = u32::try_from(span.end)
        .map_err(|_| format!("--ids {text:?}: agent ids are below {}", u32::MAX))?;
    Ok((span.start as u32..end).collect())
}

/// Runs `baton agent`; returns the process's exit code.
pub fn main(args: AgentArgs) -> ExitCode {
    parts::block_on("agent", |interrupt| async move {
        let wanted = match &args.ids {
            Some(range) => parse_range(range).map_err(PartError::Setup)?,
            None => args.id.clone(),
        };
        let joining = args.plan.to_joining()?;
        if let Some(scenario) = &joining.scenario {
            // Checked before anything opens.
            agents_of(scenario, &wanted)?;
        }
        // The radio's seed is the scenario's, set once the plan is known.
        let radio = (args.radio.to_config(0)).map_err(PartError::Setup)?;
        let part = AgentPart {
            joining,
            // In secure mode the part opens one session per agent, each
            // with that agent's certificate (`AgentPart::run`).
            net: args.net.to_net(net::Identity::Agent(mission_kit::AgentId(
                wanted.first().copied().unwrap_or_default(),
            ))),
            radio,
            ids: wanted,
        };
        agent::run(part, &parts::stdout, interrupt).await
    })
}

#[cfg(test)]
mod tests {
    use super::parse_range;

    #[test]
    fn ranges_exclude_or_include_the_end() {
        assert_eq!(parse_range("0..3").unwrap(), vec![0, 1, 2]);
        assert_eq!(parse_range("2..=3").unwrap(), vec![2, 3]);
        assert!(parse_range("3..3").is_err());
        assert!(parse_range("a..3").is_err());
    }
}
