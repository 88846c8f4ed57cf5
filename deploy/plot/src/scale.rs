//! `baton bench`'s figures: how the swarm's cost grows with N, one line
//! per transport and process count, both axes logarithmic where the
//! values span decades.
//!
//! - `scale-tick.png`: wall time per tick (mean, ms) against N, with the
//!   line of linear growth through the smallest N's point for reference;
//! - `scale-real-time.png`: simulated seconds per wall second against N,
//!   with 1× (real time) marked;
//! - `scale-memory.png`: peak resident memory per agent (KiB) against N.

use crate::Figure;
use crate::canvas::{FONT, PlotError, colour, draw, err, legend};
use engine::bench::BenchRow;
use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::*;

/// A line of the figures: its label and (N, value) points in N order.
type Line = (String, Vec<(f64, f64)>);

/// The three figures of `rows`.
pub fn scale_figures(rows: &[BenchRow]) -> Result<Vec<Figure>, PlotError> {
    Ok(vec![
        figure(
            "scale-tick.png",
            "Wall time per tick against N (swarm-N)",
            "ms per tick",
            rows,
            |r| r.tick_mean_ms,
            Reference::Linear,
            SeriesLabelPosition::LowerRight,
        )?,
        figure(
            "scale-real-time.png",
            "Real-time factor against N (swarm-N, dt = 0.01 s)",
            "simulated s per wall s",
            rows,
            |r| r.real_time_factor,
            Reference::At(1.0),
            SeriesLabelPosition::UpperRight,
        )?,
        figure(
            "scale-memory.png",
            "Peak resident memory per agent against N",
            "KiB per agent",
            rows,
            |r| r.memory_per_agent_kib,
            Reference::None,
            SeriesLabelPosition::UpperRight,
        )?,
    ])
}

/// A dashed line drawn behind the data.
enum Reference {
    None,
    /// Through each line's first point, growing as N.
    Linear,
    /// Horizontal, at this value.
    At(f64),
}

fn lines(rows: &[BenchRow], value: impl Fn(&BenchRow) -> f64) -> Vec<Line> {
    let mut out: Vec<Line> = Vec::new();
    for r in rows.iter().filter(|r| r.finished || r.ticks > 0) {
        let label = match r.processes {
            1 => r.transport.name().to_string(),
            k => format!("{}, {k} agent processes", r.transport.name()),
        };
        let v = value(r);
        if !(v.is_finite() && v > 0.0) {
            continue;
        }
        match out.iter_mut().find(|(l, _)| *l == label) {
            Some((_, points)) => points.push((r.n as f64, v)),
            None => out.push((label, vec![(r.n as f64, v)])),
        }
    }
    for (_, points) in &mut out {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

fn figure(
    name: &str,
    title: &str,
    y_desc: &str,
    rows: &[BenchRow],
    value: impl Fn(&BenchRow) -> f64,
    reference: Reference,
    legend_at: SeriesLabelPosition,
) -> Result<Figure, PlotError> {
    let lines = lines(rows, value);
    let points = || lines.iter().flat_map(|(_, p)| p.iter().copied());
    if points().next().is_none() {
        return Err(PlotError::NoData {
            figure: name.to_string(),
            reason: "no run measured a positive value".to_string(),
        });
    }
    let (n_lo, n_hi) = points().fold((f64::MAX, f64::MIN), |(a, b), (n, _)| (a.min(n), b.max(n)));
    let mut extra: Vec<f64> = Vec::new();
    if let Reference::At(y) = reference {
        extra.push(y);
    }
    let (v_lo, v_hi) = (points().map(|p| p.1).chain(extra.iter().copied()))
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let x = (n_lo / 1.5)..(n_hi * 1.5);
    let y = (v_lo / 2.0)..(v_hi * 2.0);
    draw(name, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x.clone().log_scale(), y.clone().log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("N (robots)")
            .y_desc(y_desc)
            .x_labels(8)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v}"))
            .label_style((FONT, 14))
            .draw()
            .map_err(err)?;
        match reference {
            Reference::None => {}
            Reference::At(v) => {
                let style = ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1);
                chart
                    .draw_series(DashedLineSeries::new(
                        [(x.start, v), (x.end, v)],
                        6,
                        4,
                        style,
                    ))
                    .map_err(err)?
                    .label(format!("{v}x (real time)"))
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.5)));
            }
            Reference::Linear => {
                if let Some((n0, v0)) = lines.first().and_then(|(_, p)| p.first().copied()) {
                    let style = ShapeStyle::from(&BLACK.mix(0.5)).stroke_width(1);
                    let at = |n: f64| (n, v0 * n / n0);
                    chart
                        .draw_series(DashedLineSeries::new([at(n0), at(n_hi)], 6, 4, style))
                        .map_err(err)?
                        .label("linear in N")
                        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.5)));
                }
            }
        }
        for (i, (label, points)) in lines.iter().enumerate() {
            let c = colour(i);
            chart
                .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
                .map_err(err)?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, c.filled())))
                .map_err(err)?;
        }
        legend(&mut chart, legend_at)
    })
}
