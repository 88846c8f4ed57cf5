//! [`AgentHost`]: one Zenoh session, many agents.
//!
//! Start it inside a tokio runtime; it spawns one task (the engine) and
//! forwards every subscribed sample its gate trusts (`net::trust`) to it
//! through a bounded channel. Subscriptions
//! are declared before the liveliness tokens, so whoever sees a token can
//! count on the host already listening.

use super::HostConfig;
use super::engine::{AgentKeys, Engine, Input, Token};
use super::report::{HostReport, RunOutcome};
use crate::brain::{AgentBrain, BrainConfig};
use crate::hosted::HostedAgent;
use mission_kit::{AgentId, Plan};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{mpsc, oneshot, watch};
use tokio::task::JoinHandle;
use wire::Role;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Subscriber;
use zenoh::sample::{Sample, SampleKind};

/// Why a host could not start.
#[derive(Debug, thiserror::Error)]
pub enum HostError {
    #[error("a host needs at least one agent")]
    NoAgents,
    #[error("agent {0} is given twice")]
    Duplicate(AgentId),
    #[error("agent {id}: {reason}")]
    Radio { id: AgentId, reason: String },
    #[error("zenoh: {what}: {reason}")]
    Zenoh { what: String, reason: String },
    #[error(transparent)]
    KeyPair(#[from] net::trust::KeyPairError),
}

/// One Zenoh session hosting one or many agents (see the [module
/// docs](super)).
pub struct AgentHost {
    ids: Vec<AgentId>,
    reports: watch::Receiver<HostReport>,
    shutdown: Option<oneshot::Sender<()>>,
    task: Option<JoinHandle<HostReport>>,
    tokens: Vec<LivelinessToken>,
    subscribers: Vec<Subscriber<()>>,
}

impl std::fmt::Debug for AgentHost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AgentHost")
            .field("ids", &self.ids)
            .field("report", &*self.reports.borrow())
            .finish()
    }
}

impl AgentHost {
    /// Hosts agents `ids`, each with a brain built from `plan` and `brain`.
    pub async fn start(
        session: zenoh::Session,
        config: HostConfig,
        plan: Arc<Plan>,
        brain: BrainConfig,
        ids: &[AgentId],
    ) -> Result<AgentHost, HostError> {
        let brains = ids
            .iter()
            .map(|&id| AgentBrain::new(id, plan.clone(), brain.clone()))
            .collect();
        AgentHost::start_with_brains(session, config, brains).await
    }

    /// Hosts one agent per brain given.
    pub async fn start_with_brains(
        session: zenoh::Session,
        config: HostConfig,
        brains: Vec<AgentBrain>,
    ) -> Result<AgentHost, HostError> {
        if brains.is_empty() {
            return Err(HostError::NoAgents);
        }
        let mut agents = BTreeMap::new();
        for brain in brains {
            let id = brain.id();
            let agent = HostedAgent::new(
                brain,
                config.radio,
                config.estimate_max_age,
                config.estimate_max_extrapolation,
            )
            .map_err(|reason| HostError::Radio { id, reason })?;
            if agents.insert(id, agent).is_some() {
                return Err(HostError::Duplicate(id));
            }
        }
        let ids: Vec<AgentId> = agents.keys().copied().collect();
        let keys = config.keys.clone();
        // Checked in the callbacks, before the queue (net::trust::Gate).
        let gate = net::Gate::new(net::Trust::new(keys.clone())?);
        let token_keys: Vec<String> = ids.iter().map(|id| gate.claim(Role::Agent, id.0)).collect();
        let (tx, rx) = mpsc::channel(net::trust::gate::INBOX_CAPACITY);
        let (tokens_tx, tokens_rx) = mpsc::unbounded_channel();

        let zerr = |what: &str| {
            let what = what.to_owned();
            move |e: zenoh::Error| HostError::Zenoh {
                what,
                reason: e.to_string(),
            }
        };
        let mut subscribers = Vec::new();
        let (t, g) = (tx.clone(), gate.clone());
        subscribers.push(
            session
                .declare_subscriber(keys.world_tick())
                .callback(move |s: Sample| {
                    g.admit(&s, &t, |s| Input::Tick(s.payload().to_bytes().into_owned()));
                })
                .await
                .map_err(zerr("subscribing to world ticks"))?,
        );
        let (t, g) = (tx, gate.clone());
        subscribers.push(
            session
                .declare_subscriber(keys.all_agent_states())
                .callback(move |s: Sample| {
                    g.admit(&s, &t, |s| Input::State {
                        key: s.key_expr().as_str().to_owned(),
                        bytes: s.payload().to_bytes().into_owned(),
                    });
                })
                .await
                .map_err(zerr("subscribing to agent states"))?,
        );
        let (t, g) = (tokens_tx, gate.clone());
        subscribers.push(
            session
                .liveliness()
                .declare_subscriber(keys.all_alive())
                .history(true)
                .callback(move |s: Sample| {
                    if let Some((role, id)) = g.on_token(&s) {
                        let alive = s.kind() == SampleKind::Put;
                        let _ = t.send(Token { role, id, alive });
                    }
                })
                .await
                .map_err(zerr("subscribing to liveliness"))?,
        );

        let declare_keys = config.declare_keys;
        let declare = async |key: String| {
            let key = match declare_keys {
                true => net::declare_key(&session, key).await,
                false => zenoh::key_expr::KeyExpr::try_from(key).map_err(|e| e.to_string()),
            };
            key.map_err(|reason| HostError::Zenoh {
                what: "an agent's key".to_owned(),
                reason,
            })
        };
        let mut agent_keys = BTreeMap::new();
        for &id in &ids {
            let p = AgentKeys {
                state: declare(keys.agent_state(id)).await?,
                telemetry: declare(keys.agent_telemetry(id)).await?,
                command: declare(keys.agent_cmd(id)).await?,
            };
            agent_keys.insert(id, p);
        }
        let events = declare(keys.events()).await?;

        let (publish, reports) = watch::channel(HostReport::default());
        let (stop, shutdown) = oneshot::channel();
        let engine = Engine::new(
            config,
            session.clone(),
            gate,
            agents,
            (agent_keys, events),
            publish,
        );
        let task = tokio::spawn(engine.run(rx, tokens_rx, shutdown));

        let mut tokens = Vec::new();
        for key in token_keys {
            tokens.push(
                session
                    .liveliness()
                    .declare_token(key)
                    .await
                    .map_err(zerr("declaring a liveliness token"))?,
            );
        }
        Ok(AgentHost {
            ids,
            reports,
            shutdown: Some(stop),
            task: Some(task),
            tokens,
            subscribers,
        })
    }

    /// The hosted agents' ids, in order.
    pub fn ids(&self) -> &[AgentId] {
        &self.ids
    }

    /// The latest report.
    pub fn report(&self) -> HostReport {
        self.reports.borrow().clone()
    }

    /// A receiver of the reports, changed on every publication (see
    /// [`HostReport`]).
    pub fn watch(&self) -> watch::Receiver<HostReport> {
        self.reports.clone()
    }

    /// Waits until `pred` holds of the report, at most `timeout`; returns
    /// the report that satisfied it, or `None`.
    pub async fn wait_for(
        &self,
        timeout: Duration,
        pred: impl FnMut(&HostReport) -> bool,
    ) -> Option<HostReport> {
        let mut rx = self.reports.clone();
        match tokio::time::timeout(timeout, rx.wait_for(pred)).await {
            Ok(Ok(r)) => Some(r.clone()),
            _ => None,
        }
    }

    /// Waits until the liveliness tokens of all `ids` are seen.
    pub async fn wait_for_peers(&self, ids: &[AgentId], timeout: Duration) -> bool {
        self.wait_for(timeout, |r| ids.iter().all(|id| r.alive.contains(id)))
            .await
            .is_some()
    }

    /// Runs until every hosted agent has finished its plan, the world
    /// stops ticking, or `timeout` passes. The host keeps stepping ticks
    /// afterwards (finished agents hold the last graph) until
    /// [`AgentHost::shutdown`].
    pub async fn run_until_finished(&self, timeout: Duration) -> RunOutcome {
        let mut rx = self.reports.clone();
        let waited = tokio::time::timeout(
            timeout,
            rx.wait_for(|r| r.all_finished() || r.world_stopped),
        )
        .await;
        match waited {
            Ok(Ok(r)) if r.all_finished() => RunOutcome::Finished(r.clone()),
            Ok(Ok(r)) => RunOutcome::WorldStopped(r.clone()),
            Ok(Err(_)) => RunOutcome::Stopped(self.report()),
            Err(_) => RunOutcome::TimedOut(self.report()),
        }
    }

    /// Stops the task, withdraws the tokens and subscriptions, and returns
    /// the final report.
    pub async fn shutdown(mut self) -> HostReport {
        if let Some(stop) = self.shutdown.take() {
            let _ = stop.send(());
        }
        let report = match self.task.take() {
            Some(task) => task.await.unwrap_or_else(|_| self.report()),
            None => self.report(),
        };
        for token in self.tokens.drain(..) {
            let _ = token.undeclare().await;
        }
        for sub in self.subscribers.drain(..) {
            let _ = sub.undeclare().await;
        }
        report
    }
}

impl Drop for AgentHost {
    fn drop(&mut self) {
        if let Some(stop) = self.shutdown.take() {
            let _ = stop.send(());
        }
    }
}
