//! [`Painter`]: the scene, frames and events as Rerun entities
//! (docs/design.md §8; entity paths in [`crate::style`]).
//!
//! Every layer is one entity with one instance per robot, link or cell
//! (the viewer slows with hundreds of entities). Each frame is logged on
//! two timelines, `tick` (the world's tick) and `sim_time` (its time in
//! seconds); events take the tick of the state their agent published at
//! the same time, or of the world tick at that time.

use crate::frame::Frame;
use crate::scene::{PhaseView, Polygon, Scene, ordered};
use crate::style::*;
use mission_kit::{AgentId, Vec2};
use rerun::{
    Color, GraphEdges, GraphNodes, LineStrips2D, Points2D, RecordingStream, Scalars, SeriesLines,
    TextLog,
};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use wire::{Event, EventKind, Mode};

/// A trail point is added every this much sim time (s) ...
pub const TRAIL_PERIOD: f64 = 0.1;
/// ... and a trail keeps this many points.
pub const TRAIL_POINTS: usize = 100;

/// What the painter logged.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PaintCounters {
    pub frames: u64,
    pub transitions: u64,
    pub detections: u64,
    pub notes: u64,
    /// Calls into the Rerun SDK that failed (the recording goes on).
    pub log_errors: u64,
}

/// Maps an event's time to a tick; see [`Painter::note_state`].
#[derive(Debug, Default)]
struct Clock {
    /// Per agent, the time and seq of its newest state.
    states: BTreeMap<AgentId, (f64, u64)>,
    /// Recent world ticks: (time, tick), oldest first.
    world: VecDeque<(f64, u64)>,
}

impl Clock {
    /// Whether an event of `agent` at `time` can be given its tick yet:
    /// its agent's state of that time, or a world tick at or after it,
    /// has arrived. Events travel on a priority of their own (docs/design.md
    /// §5), so one can overtake the state and the world tick of its step.
    fn dates(&self, agent: AgentId, time: f64) -> bool {
        self.states.get(&agent).is_some_and(|&(t, _)| t == time)
            || self.world.back().is_some_and(|&(t, _)| t >= time)
    }

    fn tick_of(&self, agent: AgentId, time: f64) -> Option<u64> {
        if let Some(&(t, seq)) = self.states.get(&agent)
            && t == time
        {
            return Some(seq);
        }
        (self.world.iter().rev())
            .find(|&&(t, _)| t <= time)
            .map(|&(_, tick)| tick)
    }
}

/// Logs a swarm into a Rerun recording; see the module docs.
pub struct Painter {
    rec: RecordingStream,
    scene: Scene,
    trails: BTreeMap<AgentId, VecDeque<Vec2>>,
    next_trail_time: f64,
    positions: BTreeMap<AgentId, Vec2>,
    phases: BTreeMap<AgentId, PhaseView>,
    /// The last cell each agent published (closed rings), while it runs
    /// a behavior that has one.
    cells: BTreeMap<AgentId, Vec<Polygon>>,
    /// Whether the last frame drew any cell (to clear the layer once).
    cells_drawn: bool,
    graph_edges: Option<BTreeSet<(AgentId, AgentId)>>,
    clock: Clock,
    /// Events that arrived before their tick could be told
    /// ([`Clock::dates`]), in arrival order.
    undated: VecDeque<Event>,
    pub counters: PaintCounters,
}

/// A world point in the 2-D view's frame.
///
/// Rerun's 2-D views draw y downwards (the image convention) and 0.36.3
/// has no y-up setting for them, while the world's y points up (north);
/// so y is negated here, the one place a world point becomes a view point,
/// or the map shows upside down (seen in the securing-a-building
/// screenshot: the north row drawn at the bottom). Distances are kept.
fn xy(p: Vec2) -> [f32; 2] {
    [p.x as f32, -p.y as f32]
}

fn closed(poly: &[Vec2]) -> Vec<[f32; 2]> {
    let mut strip: Vec<[f32; 2]> = poly.iter().copied().map(xy).collect();
    if poly.len() > 2 {
        strip.push(xy(poly[0]));
    }
    strip
}

impl Painter {
    /// Logs the static scene (walls, buildings, zones, series styles).
    pub fn new(rec: RecordingStream, scene: Scene) -> Self {
        let mut p = Painter {
            rec,
            trails: BTreeMap::new(),
            next_trail_time: f64::NEG_INFINITY,
            positions: BTreeMap::new(),
            phases: BTreeMap::new(),
            cells: BTreeMap::new(),
            cells_drawn: false,
            graph_edges: None,
            clock: Clock::default(),
            undated: VecDeque::new(),
            counters: PaintCounters::default(),
            scene,
        };
        p.log_scene();
        p
    }

    /// The recording stream (to flush it).
    pub fn recording(&self) -> &RecordingStream {
        &self.rec
    }

    fn check<E: std::fmt::Display>(&mut self, r: Result<(), E>) {
        if let Err(e) = r {
            if self.counters.log_errors == 0 {
                tracing::warn!(
                    target: "baton::viz",
                    "logging to Rerun failed: {e} (further failures only counted)"
                );
            }
            self.counters.log_errors += 1;
        }
    }

    fn log_scene(&mut self) {
        let s = &self.scene;
        let mut results = Vec::new();
        if !s.walls.is_empty() {
            let walls = LineStrips2D::new(s.walls.iter().map(|w| closed(w)))
                .with_colors([WALL_COLOR])
                .with_radii([WALL_WIDTH / 2.0]);
            results.push(self.rec.log_static(WALLS, &walls));
        }
        if !s.buildings.is_empty() {
            let b = LineStrips2D::new(s.buildings.iter().map(|b| closed(&b.outline)))
                .with_colors([BUILDING_COLOR])
                .with_radii([WALL_WIDTH / 2.0])
                .with_labels(s.buildings.iter().map(|b| b.name.clone()));
            results.push(self.rec.log_static(BUILDINGS, &b));
        }
        for (path, area, color) in [
            (BASE, &s.base, BASE_COLOR),
            (SAFE_ZONE, &s.safe_zone, SAFE_ZONE_COLOR),
        ] {
            if let Some(a) = area {
                let strips = LineStrips2D::new([closed(&a.outline)])
                    .with_colors([color])
                    .with_radii([WALL_WIDTH / 2.0])
                    .with_labels([a.name.clone()]);
                results.push(self.rec.log_static(path, &strips));
            }
        }
        let n = s.robots.len();
        let names: Vec<String> = s
            .robots
            .iter()
            .map(|id| format!("robot {}", id.0))
            .collect();
        let colors: Vec<Color> = (0..n).map(|i| series_color(i, n)).collect();
        for path in [SIGMA, ETA, CONTROL_NORM, QP_SOLVE_US] {
            let style = SeriesLines::new()
                .with_names(names.clone())
                .with_colors(colors.clone());
            results.push(self.rec.log_static(path, &style));
        }
        let nodes = GraphNodes::new(s.robots.iter().map(|id| id.0.to_string()))
            .with_labels(s.robots.iter().map(|id| id.0.to_string()))
            .with_colors(s.robots.iter().map(|&id| team_color(s.team_of(id))));
        results.push(self.rec.log_static(GRAPH, &nodes));
        for r in results {
            self.check(r);
        }
    }

    /// Notes that `agent` published a state at `time` for tick `seq`, so
    /// an event it publishes at that time gets that tick.
    pub fn note_state(&mut self, agent: AgentId, time: f64, seq: u64) {
        self.clock.states.insert(agent, (time, seq));
        self.log_dated();
    }

    /// Notes the world's tick `tick` at `time`.
    pub fn note_world(&mut self, time: f64, tick: u64) {
        let w = &mut self.clock.world;
        w.push_back((time, tick));
        if w.len() > 1024 {
            w.pop_front();
        }
        self.log_dated();
    }

    /// Logs the waiting events whose tick can now be told.
    fn log_dated(&mut self) {
        if self.undated.is_empty() {
            return;
        }
        let waiting = std::mem::take(&mut self.undated);
        for e in waiting {
            if self.clock.dates(e.agent, e.time) {
                self.log_event(&e);
            } else {
                self.undated.push_back(e);
            }
        }
    }

    /// Logs the events still waiting for their tick (at the end of a
    /// run), each at the newest tick at or before its time.
    pub fn flush_events(&mut self) {
        for e in std::mem::take(&mut self.undated) {
            self.log_event(&e);
        }
    }

    fn set_time(&self, tick: Option<u64>, time: f64) {
        match tick {
            Some(t) => self.rec.set_time_sequence(TICK, t as i64),
            None => self.rec.disable_timeline(TICK),
        }
        self.rec.set_duration_secs(SIM_TIME, time);
    }

    /// Logs one frame: robots, trails, links, cells, graph, series.
    pub fn frame(&mut self, f: &Frame) {
        let Some(time) = f.time() else { return };
        self.set_time(Some(f.tick), time);
        self.counters.frames += 1;
        if let Some(w) = &f.world {
            for p in &w.poses {
                self.positions.insert(p.id, p.pose.position);
            }
        } else {
            for s in f.states.values() {
                self.positions.insert(s.id, s.pose.position);
            }
        }
        for s in f.states.values() {
            self.phases.insert(
                s.id,
                PhaseView {
                    k: s.phase.k,
                    assembling: s.phase.mode == Mode::Assemble,
                },
            );
        }
        for t in f.telemetry.values() {
            match &t.cell {
                Some(cell) => {
                    self.cells.insert(t.id, cell.clone());
                }
                None => {
                    self.cells.remove(&t.id);
                }
            }
        }
        let mut results = Vec::new();
        results.push(self.log_robots());
        if time >= self.next_trail_time {
            self.next_trail_time = time + TRAIL_PERIOD;
            results.push(self.log_trails());
        }
        let links: BTreeSet<(AgentId, AgentId)> = f
            .world
            .iter()
            .flat_map(|w| w.links.iter().map(|&(a, b)| ordered(a, b)))
            .filter(|(a, b)| a != b)
            .collect();
        if f.world.is_some() {
            results.push(self.log_links(&links));
            if self.graph_edges.as_ref() != Some(&links) {
                let edges = GraphEdges::new(
                    links
                        .iter()
                        .map(|(a, b)| (a.0.to_string(), b.0.to_string())),
                );
                results.push(self.rec.log(GRAPH, &edges));
                self.graph_edges = Some(links);
            }
        }
        if !self.cells.is_empty() {
            // One strip per ring, labelled with its agent's id.
            let rings = || {
                self.cells
                    .iter()
                    .flat_map(|(id, c)| c.iter().map(move |r| (id, r)))
            };
            let cells = LineStrips2D::new(rings().map(|(_, r)| closed(r)))
                .with_labels(rings().map(|(id, _)| id.0.to_string()))
                .with_show_labels(false)
                .with_colors([VORONOI_COLOR])
                .with_radii([LINK_WIDTH / 2.0]);
            results.push(self.rec.log(VORONOI, &cells));
            self.cells_drawn = true;
        } else if self.cells_drawn {
            results.push(self.rec.log(VORONOI, &rerun::Clear::flat()));
            self.cells_drawn = false;
        }
        results.extend(self.log_series(f));
        for r in results {
            self.check(r);
        }
    }

    fn log_robots(&self) -> rerun::RecordingStreamResult<()> {
        let s = &self.scene;
        let here: Vec<AgentId> = (s.robots.iter())
            .copied()
            .filter(|id| self.positions.contains_key(id))
            .collect();
        let points = Points2D::new(here.iter().map(|id| xy(self.positions[id])))
            .with_radii([s.robot_radius as f32])
            .with_colors(here.iter().map(|&id| team_color(s.team_of(id))))
            .with_labels(here.iter().map(|id| id.0.to_string()))
            .with_show_labels(true);
        self.rec.log(ROBOTS, &points)
    }

    fn log_trails(&mut self) -> rerun::RecordingStreamResult<()> {
        for (&id, &p) in &self.positions {
            let trail = self.trails.entry(id).or_default();
            trail.push_back(p);
            if trail.len() > TRAIL_POINTS {
                trail.pop_front();
            }
        }
        let s = &self.scene;
        let strips = LineStrips2D::new(
            self.trails
                .values()
                .map(|t| t.iter().copied().map(xy).collect::<Vec<_>>()),
        )
        .with_colors(self.trails.keys().map(|&id| {
            let [r, g, b, _] = team_color(s.team_of(id)).to_array();
            Color::from_unmultiplied_rgba(r, g, b, TRAIL_ALPHA)
        }))
        .with_radii([TRAIL_WIDTH / 2.0]);
        self.rec.log(TRAILS, &strips)
    }

    fn segment(&self, (a, b): (AgentId, AgentId)) -> Option<[[f32; 2]; 2]> {
        Some([xy(*self.positions.get(&a)?), xy(*self.positions.get(&b)?)])
    }

    fn log_links(&self, links: &BTreeSet<(AgentId, AgentId)>) -> rerun::RecordingStreamResult<()> {
        let available: Vec<[[f32; 2]; 2]> = links.iter().filter_map(|&e| self.segment(e)).collect();
        let strips = LineStrips2D::new(available)
            .with_colors([LINK_COLOR])
            .with_radii([LINK_WIDTH / 2.0]);
        self.rec.log(LINKS_AVAILABLE, &strips)?;
        // An edge is needed while either end runs a behavior that needs it.
        let mut required = BTreeSet::new();
        for (&id, &phase) in &self.phases {
            let mine = self.scene.required_in(phase).into_iter();
            required.extend(mine.filter(|&(a, b)| a == id || b == id));
        }
        let missing: Vec<[[f32; 2]; 2]> = (required.difference(links))
            .filter_map(|&e| self.segment(e))
            .collect();
        let strips = LineStrips2D::new(missing)
            .with_colors([MISSING_COLOR])
            .with_radii([MISSING_WIDTH / 2.0]);
        self.rec.log(LINKS_MISSING, &strips)
    }

    fn log_series(&self, f: &Frame) -> Vec<rerun::RecordingStreamResult<()>> {
        let robots = &self.scene.robots;
        let state = |id: &AgentId| f.states.get(id);
        let sigma = robots
            .iter()
            .map(|id| state(id).and_then(|s| s.sigma()).unwrap_or(f64::NAN));
        let eta = robots
            .iter()
            .map(|id| state(id).and_then(|s| s.eta()).unwrap_or(f64::NAN));
        let norm = robots
            .iter()
            .map(|id| state(id).map_or(f64::NAN, |s| s.velocity.norm()));
        let solve = robots.iter().map(|id| {
            f.telemetry
                .get(id)
                .map_or(f64::NAN, |t| t.solve_ns as f64 / 1000.0)
        });
        let mut out = Vec::new();
        if !f.states.is_empty() {
            out.push(self.rec.log(SIGMA, &Scalars::new(sigma)));
            out.push(self.rec.log(ETA, &Scalars::new(eta)));
            out.push(self.rec.log(CONTROL_NORM, &Scalars::new(norm)));
        }
        if !f.telemetry.is_empty() {
            out.push(self.rec.log(QP_SOLVE_US, &Scalars::new(solve)));
        }
        out
    }

    /// Logs one event as a line of the text log at its tick: transitions
    /// under `events/transitions`, detections under `events/detections`,
    /// the rest under `events/notes`. An event that overtook its tick's
    /// state and world tick waits for one of them.
    pub fn event(&mut self, e: &Event) {
        if self.clock.dates(e.agent, e.time) {
            self.log_event(e);
        } else {
            self.undated.push_back(e.clone());
        }
    }

    fn log_event(&mut self, e: &Event) {
        let tick = self.clock.tick_of(e.agent, e.time);
        self.set_time(tick, e.time);
        let who = if e.agent.0 == u32::MAX {
            "world".to_string()
        } else {
            format!("agent {}", e.agent.0)
        };
        let (path, level, text) = match &e.kind {
            EventKind::PhaseEntered { k, mode, behavior } => {
                self.counters.transitions += 1;
                let label = match (mode, self.scene.stages.len() as u32 <= *k) {
                    (_, true) => "finished the plan".to_string(),
                    (Mode::Assemble, _) => format!("assembles the graph of {k} ({behavior})"),
                    (Mode::Execute, _) => format!("executes {k} ({behavior})"),
                };
                (
                    TRANSITIONS,
                    TextLogLevelName::Info,
                    format!("{who} {label}"),
                )
            }
            EventKind::Detection { what, position } => {
                self.counters.detections += 1;
                let text = format!(
                    "{who} detected {what} at ({:.2}, {:.2})",
                    position.x, position.y
                );
                (DETECTIONS, TextLogLevelName::Warn, text)
            }
            EventKind::AgentLost { id } => {
                self.counters.notes += 1;
                (
                    NOTES,
                    TextLogLevelName::Error,
                    format!("{who}: agent {} lost", id.0),
                )
            }
            EventKind::Note { text } => {
                self.counters.notes += 1;
                (NOTES, TextLogLevelName::Debug, format!("{who}: {text}"))
            }
        };
        let r = self
            .rec
            .log(path, &TextLog::new(text).with_level(level.as_str()));
        self.check(r);
    }
}

/// The text log levels the painter uses.
#[derive(Clone, Copy, Debug)]
enum TextLogLevelName {
    Error,
    Warn,
    Info,
    Debug,
}

impl TextLogLevelName {
    fn as_str(self) -> &'static str {
        use rerun::TextLogLevel as L;
        match self {
            TextLogLevelName::Error => L::ERROR,
            TextLogLevelName::Warn => L::WARN,
            TextLogLevelName::Info => L::INFO,
            TextLogLevelName::Debug => L::DEBUG,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_take_the_tick_of_their_agents_state() {
        let mut c = Clock::default();
        c.world.extend([(0.0, 0), (0.1, 1), (0.2, 2)]);
        c.states.insert(AgentId(3), (0.1, 1));
        assert_eq!(c.tick_of(AgentId(3), 0.1), Some(1));
        // No state at that time: the world's tick at or before it.
        assert_eq!(c.tick_of(AgentId(3), 0.25), Some(2));
        assert_eq!(c.tick_of(AgentId(9), 0.15), Some(1));
        assert_eq!(c.tick_of(AgentId(9), -1.0), None);
    }

    #[test]
    fn an_event_waits_for_its_tick_to_arrive() {
        let mut c = Clock::default();
        c.world.extend([(0.0, 0), (0.1, 1)]);
        // Agent 3's event of tick 2 came before tick 2 and its state.
        assert!(!c.dates(AgentId(3), 0.2));
        c.states.insert(AgentId(3), (0.2, 2));
        assert!(c.dates(AgentId(3), 0.2));
        assert_eq!(c.tick_of(AgentId(3), 0.2), Some(2));
        // Another agent's, and the world's, wait for the world's tick.
        assert!(!c.dates(AgentId(4), 0.2));
        c.world.push_back((0.2, 2));
        assert!(c.dates(AgentId(4), 0.2) && c.dates(AgentId(u32::MAX), 0.15));
        assert_eq!(c.tick_of(AgentId(4), 0.2), Some(2));
    }

    #[test]
    fn the_painter_logs_an_early_event_once_its_tick_arrives() {
        let (rec, _storage) = rerun::RecordingStreamBuilder::new("t").memory().unwrap();
        let mut p = Painter::new(rec, Scene::bare("t", &[AgentId(1)], 0.5));
        p.note_world(0.0, 0);
        let note = |time| Event {
            time,
            agent: AgentId(1),
            kind: EventKind::Note { text: "n".into() },
            ..Event::default()
        };
        p.event(&note(0.1));
        assert_eq!(p.counters.notes, 0, "logged before its tick was known");
        p.note_state(AgentId(1), 0.1, 1);
        assert_eq!(p.counters.notes, 1);
        // One whose tick never comes is logged at the end.
        p.event(&note(0.3));
        p.note_world(0.1, 1);
        assert_eq!(p.counters.notes, 1);
        p.flush_events();
        assert_eq!(p.counters.notes, 2);
    }

    #[test]
    fn polygons_close_and_segments_stay_open() {
        let tri = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        assert_eq!(closed(&tri).len(), 4);
        assert_eq!(closed(&tri[..2]).len(), 2);
    }
}
