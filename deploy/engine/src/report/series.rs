//! [`Series`]: a run's numbers tick by tick, behind its plots: each
//! robot's speed ‖uᵢ‖ and each agent's consensus value (σᵢ while it
//! executes a behavior, ηᵢ while it assembles the next graph, Algorithm 1).
//!
//! Kept only when asked for (`RunOptions::series`: a run of 10⁴ ticks and
//! 10³ agents would hold 10⁷ numbers) and not part of the JSON report; it
//! is written as CSV beside the plots (`baton run --plots DIR`,
//! [`Series::to_csv`]), so a figure's numbers can be read back.

use mission_kit::{Mode, Phase, Vec2};
use std::fmt::Write as _;

/// An agent's consensus value at a tick and what it measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsensusSample {
    /// `Execute`: the value is σᵢ; `Assemble`: ηᵢ.
    pub mode: Mode,
    /// The behavior it belongs to (0-based, as `Phase::k`).
    pub k: u32,
    pub value: f64,
}

/// The numbers of one counted tick.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesRow {
    pub tick: u64,
    /// The tick's time (s).
    pub time: f64,
    /// Per agent (the order of [`Series::ids`]): the speed its robot
    /// moved at over the tick, ‖x(t + dt) − x(t)‖ / dt (m/s), the velocity
    /// executed (after the world's clipping and contacts).
    pub speed: Vec<f64>,
    /// Per agent: where its robot was at the tick (m).
    pub position: Vec<Vec2>,
    /// Per agent: its consensus value after stepping the tick, `None`
    /// once past its plan or not heard.
    pub consensus: Vec<Option<ConsensusSample>>,
}

/// A run's series; see the module docs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// The agents, in the order of every row's columns.
    pub ids: Vec<u32>,
    pub rows: Vec<SeriesRow>,
}

/// Mean, smallest and largest of a tick's speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
}

impl SeriesRow {
    /// The tick's speeds across robots (mean over all, min, max).
    pub fn speed_spread(&self) -> Spread {
        let n = self.speed.len().max(1) as f64;
        Spread {
            mean: self.speed.iter().sum::<f64>() / n,
            min: self.speed.iter().copied().fold(f64::INFINITY, f64::min),
            max: self.speed.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

impl Series {
    /// An empty series for agents `ids`.
    pub fn new(ids: Vec<u32>) -> Self {
        Series {
            ids,
            rows: Vec::new(),
        }
    }

    /// Adds tick `tick` at `time`: the robots went from `now` to `after`
    /// in `dt`; `phases` are the agents' (phase, value) after the tick,
    /// `plan_len` the plan's number of behaviors (a phase past it has no
    /// value to show).
    pub fn push(
        &mut self,
        (tick, time, dt): (u64, f64, f64),
        now: &[Vec2],
        after: &[Vec2],
        phases: &[Option<(Phase, f64)>],
        plan_len: usize,
    ) {
        let speed = (now.iter().zip(after))
            .map(|(a, b)| {
                let v = (b - a).norm() / dt;
                if v.is_finite() { v } else { 0.0 }
            })
            .collect();
        let consensus = (phases.iter())
            .map(|p| {
                p.filter(|(phase, v)| (phase.k as usize) < plan_len && v.is_finite())
                    .map(|(phase, value)| ConsensusSample {
                        mode: phase.mode,
                        k: phase.k,
                        value,
                    })
            })
            .collect();
        self.rows.push(SeriesRow {
            tick,
            time,
            speed,
            position: now.to_vec(),
            consensus,
        });
    }

    /// The series as CSV: `tick,time_s,u_mean,u_min,u_max`, then per agent
    /// `u_<id>`, `sigma_<id>` and `eta_<id>` (empty when the agent is not
    /// executing, resp. assembling), then `x_<id>`, `y_<id>`.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("tick,time_s,u_mean,u_min,u_max");
        for prefix in ["u", "sigma", "eta", "x", "y"] {
            for id in &self.ids {
                let _ = write!(s, ",{prefix}_{id}");
            }
        }
        s.push('\n');
        for r in &self.rows {
            let spread = r.speed_spread();
            let _ = write!(
                s,
                "{},{},{},{},{}",
                r.tick, r.time, spread.mean, spread.min, spread.max
            );
            for v in &r.speed {
                let _ = write!(s, ",{v}");
            }
            for mode in [Mode::Execute, Mode::Assemble] {
                for c in &r.consensus {
                    match c {
                        Some(c) if c.mode == mode => {
                            let _ = write!(s, ",{}", c.value);
                        }
                        _ => s.push(','),
                    }
                }
            }
            for p in &r.position {
                let _ = write!(s, ",{}", p.x);
            }
            for p in &r.position {
                let _ = write!(s, ",{}", p.y);
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_keeps_speeds_and_the_value_of_the_running_mode() {
        let mut s = Series::new(vec![1, 2]);
        let now = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)];
        let after = [Vec2::new(0.003, 0.004), Vec2::new(1.0, 0.0)];
        let phases = [
            Some((Phase::new(0, Mode::Execute), 0.25)),
            Some((Phase::new(1, Mode::Assemble), 0.5)),
        ];
        s.push((7, 0.07, 0.01), &now, &after, &phases, 2);
        let r = &s.rows[0];
        assert!((r.speed[0] - 0.5).abs() < 1e-12 && r.speed[1] == 0.0);
        assert_eq!(r.speed_spread().min, 0.0);
        assert!((r.speed_spread().mean - 0.25).abs() < 1e-12);
        let csv = s.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "tick,time_s,u_mean,u_min,u_max,u_1,u_2,sigma_1,sigma_2,eta_1,eta_2,x_1,x_2,y_1,y_2"
        );
        let cells: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(cells.len(), 15);
        assert_eq!(&cells[7..11], ["0.25", "", "", "0.5"]);
        assert_eq!(&cells[11..], ["0", "1", "0", "0"]);
        // Past the plan: no value.
        s.push(
            (8, 0.08, 0.01),
            &after,
            &after,
            &[Some((Phase::new(2, Mode::Assemble), 1.0)), None],
            2,
        );
        assert_eq!(s.rows[1].consensus, vec![None, None]);
    }
}
