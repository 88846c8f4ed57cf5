//! # engine: Baton's run engine
//!
//! Everything `baton` runs, as a library with no command-line types in it,
//! so that a program of your own (with behaviors of your own, see
//! [`scenario::build_with`]) and the tests drive the same code as the
//! command line.
//!
//! ```no_run
//! use engine::{RunOptions, Transport, scenario};
//! let s = scenario::build("robotarium-5", 0).unwrap();
//! let options = RunOptions::for_scenario(&s).with_transport(Transport::Local);
//! let report = engine::run(&s, &options, &mut |_| {}).unwrap();
//! assert!(report.finished);
//! println!("{}", report.summary());
//! ```
//!
//! # Layout (each module uses only those above it)
//! - [`swarm`]: `swarm-N`, a plan generated from N (teams on a grid).
//! - [`scenario`]: [`Scenario`], built from a plan file (shipped or on
//!   disk) and a seed, and the world it runs in.
//! - [`interrupt`]: [`Interrupt`], a request to stop from outside.
//! - [`options`]: [`RunOptions`], [`Transport`], [`Clock`], [`RunError`].
//! - [`report`]: [`RunReport`] (terminal text and JSON) and [`RunEvent`].
//! - [`books`]: the run's bookkeeping: [`books::Tracker`] (phase events,
//!   transitions against the finite-time bound, distances, connectivity),
//!   [`books::Collector`] (the books of a run with a world, in tick
//!   order), the mission's outcome.
//! - [`plan`]: the world's plan served on the swarm's keys, fetched and
//!   checked by the parts that join (docs/deploy.md).
//! - [`recording`]: recording a run with the Rerun bridge (`viz`).
//! - [`transport`]: the three ways to run a scenario, and [`run`].
//! - [`parts`]: the swarm's parts as separate processes (world, agent,
//!   viz, router), for `baton world|agent|viz|router`.

pub mod bench;
pub mod books;
pub mod interrupt;
pub mod options;
pub mod parts;
pub mod plan;
pub mod plan_set;
pub mod recording;
pub mod report;
pub mod scenario;
pub mod swarm;
pub mod transport;

pub use interrupt::{Interrupt, InterruptTrigger};
pub use options::{Clock, RunError, RunOptions, Transport};
pub use plan_set::PlanSet;
pub use report::{LostAgent, RunEvent, RunReport, Stopped, SwitchSpread, TeamEvent};
pub use scenario::{SCENARIOS, Scenario, ScenarioError, build};
pub use transport::run;
