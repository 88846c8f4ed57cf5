//! Figures that set runs side by side: the paper's comparison of
//! transition policies (`glue-7`, docs/glue.md).
//!
//! - [`control_by_policy`]: mean ‖u‖ across robots against time with its
//!   min–max band, one colour per run (one seed of each policy);
//! - [`transitions_by_policy`]: per transition, the mean over seeds of its
//!   duration and of its mean ‖u‖, a bar per policy with the seeds'
//!   min–max as a whisker.

use crate::Figure;
use crate::canvas::{FONT, PlotError, category_chart, colour, draw, err, label, legend};
use engine::report::{RunReport, Spread};
use plotters::prelude::*;
use plotters::style::text_anchor::VPos;

/// Mean ‖u‖ with its min–max band for each `(label, report)`; each report
/// must carry its series.
pub fn control_by_policy(
    name: &str,
    title: &str,
    runs: &[(&str, &RunReport)],
) -> Result<Figure, PlotError> {
    let mut lines: Vec<(&str, Vec<(f64, Spread)>)> = Vec::new();
    for (label, report) in runs {
        let series = report.series.as_ref().ok_or_else(|| PlotError::NoData {
            figure: name.to_string(),
            reason: format!("the {label} run kept no series"),
        })?;
        lines.push((
            label,
            series
                .rows
                .iter()
                .map(|r| (r.time, r.speed_spread()))
                .collect(),
        ));
    }
    let end = (lines.iter())
        .filter_map(|(_, l)| l.last().map(|p| p.0))
        .fold(1.0, f64::max);
    let top =
        (lines.iter().flat_map(|(_, l)| l.iter().map(|(_, s)| s.max))).fold(1e-3, f64::max) * 1.05;
    draw(name, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, (FONT, 22))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..end, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("|u| across robots (m/s)")
            .label_style((FONT, 14))
            .draw()
            .map_err(err)?;
        for (i, (label, line)) in lines.iter().enumerate() {
            let c = colour(i);
            let band: Vec<(f64, f64)> = (line.iter().map(|(t, s)| (*t, s.max)))
                .chain(line.iter().rev().map(|(t, s)| (*t, s.min)))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(
                    line.iter().map(|(t, s)| (*t, s.mean)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(format!("{label}: mean, min–max band"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// One policy's numbers for one transition over the seeds: (mean, min, max).
pub type OverSeeds = (f64, f64, f64);

/// Per policy, per transition (in order): its duration and its mean ‖u‖
/// over the seeds, as `(mean, min, max)`.
pub struct PolicyTransitions<'a> {
    pub label: &'a str,
    pub duration: Vec<OverSeeds>,
    pub mean_speed: Vec<OverSeeds>,
}

/// Two panels, duration (top) and mean ‖u‖ (bottom), a bar per policy
/// and transition with the seeds' range as a whisker; `names` labels the
/// transitions.
pub fn transitions_by_policy(
    name: &str,
    title: &str,
    names: &[String],
    policies: &[PolicyTransitions<'_>],
) -> Result<Figure, PlotError> {
    let groups = policies.len().max(1) as f64;
    let width = 0.8 / groups;
    draw(name, |root| {
        let panels = root.split_evenly((2, 1));
        let parts = [
            (
                "transition duration (s)",
                policies.iter().map(|p| &p.duration).collect::<Vec<_>>(),
            ),
            (
                "mean |u| in the transition (m/s)",
                policies.iter().map(|p| &p.mean_speed).collect::<Vec<_>>(),
            ),
        ];
        for (i, (panel, (axis, values))) in panels.iter().zip(parts).enumerate() {
            let top = (values.iter().flat_map(|v| v.iter().map(|v| v.2)))
                .filter(|v| v.is_finite())
                .fold(1e-3, f64::max)
                * 1.25;
            let caption = if i == 0 {
                title.to_string()
            } else {
                String::new()
            };
            let mut chart = category_chart(panel, &caption, names.len(), top, axis)?;
            for (j, (p, values)) in policies.iter().zip(&values).enumerate() {
                let c = colour(j);
                let x0 = |k: usize| k as f64 - 0.4 + width * j as f64;
                let bars = (values.iter().enumerate())
                    .filter(|(_, v)| v.0.is_finite())
                    .map(|(k, v)| {
                        Rectangle::new(
                            [(x0(k) + 0.1 * width, 0.0), (x0(k) + 0.9 * width, v.0)],
                            c.filled(),
                        )
                    });
                let drawn = chart.draw_series(bars).map_err(err)?;
                if i == 0 {
                    drawn.label(p.label).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 18, y + 5)], c.filled())
                    });
                }
                let whiskers = (values.iter().enumerate())
                    .filter(|(_, v)| v.1.is_finite() && v.2.is_finite())
                    .map(|(k, v)| {
                        let x = x0(k) + 0.5 * width;
                        PathElement::new(vec![(x, v.1), (x, v.2)], BLACK.stroke_width(1))
                    });
                chart.draw_series(whiskers).map_err(err)?;
            }
            for (k, name) in names.iter().enumerate() {
                label(&chart, name.clone(), (k as f64, top * 0.98), VPos::Top)?;
            }
            if i == 0 {
                legend(&mut chart, SeriesLabelPosition::MiddleRight)?;
            }
        }
        Ok(())
    })
}
