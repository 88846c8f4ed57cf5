//! `baton certs DIR --agents 1..=8`: the swarm's CA and one certificate
//! per part, for secure mode (`--secure DIR`, docs/security.md).

use crate::agent::parse_range;
use clap::Args;
use mission_kit::AgentId;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Clone, Debug)]
pub struct CertsArgs {
    /// The folder to write (made if missing; an existing CA in it is
    /// reused, so agents can be added later).
    pub dir: PathBuf,
    /// The agents to make certificates for: A..B (B excluded) or A..=B.
    #[arg(long, value_name = "A..B")]
    pub agents: String,
    /// Replace the key pairs already in DIR (default: keep them).
    #[arg(long)]
    pub replace: bool,
}

/// Runs `baton certs`; exits 0 when everything is written, 2 otherwise.
pub fn main(args: CertsArgs) -> ExitCode {
    let ids = match parse_range(&args.agents) {
        Ok(ids) => ids.into_iter().map(AgentId).collect::<Vec<_>>(),
        Err(e) => {
            eprintln!("baton certs: {}", e.replace("--ids", "--agents"));
            return ExitCode::from(2);
        }
    };
    match net::secure::certs::issue(&args.dir, &ids, args.replace) {
        Ok(issued) => {
            let ca = if issued.new_ca {
                "a new CA"
            } else {
                "the CA already there"
            };
            println!(
                "{}: {} files written, {} key pairs kept, signed by {ca}",
                args.dir.display(),
                issued.written.len(),
                issued.kept.len()
            );
            println!(
                "copy ca.pem, access.json5 and each part's own <name>.pem/.key to its host; \
                 ca.key stays here"
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("baton certs: {e}");
            ExitCode::from(2)
        }
    }
}
