//! The figures of one run, from its report and series (see the crate docs).

use crate::Figure;
use crate::canvas::{
    PlotError, category_chart, colour, draw, err, label, legend, padded, write_atomically,
};
use engine::report::{RunReport, Series};
use mission_kit::Mode;
use plotters::prelude::*;
use plotters::style::text_anchor::VPos;
use std::path::{Path, PathBuf};

/// The averaging rule's switching thresholds σ̄ and η̄ (Algorithm 1), drawn
/// on the consensus figure; `None` for the min-plus rule (its values are
/// counts, compared with n).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    pub sigma_bar: f64,
    pub eta_bar: f64,
}

/// The three figures of a run (consensus, control, transitions); the
/// report must carry its series (`RunOptions::series`).
pub fn run_figures(
    report: &RunReport,
    thresholds: Option<Thresholds>,
) -> Result<Vec<Figure>, PlotError> {
    let series = report.series.as_ref().ok_or_else(|| PlotError::NoData {
        figure: "the run's figures".into(),
        reason: "the run kept no series (run it with --plots)".into(),
    })?;
    if series.rows.is_empty() {
        return Err(PlotError::NoData {
            figure: "the run's figures".into(),
            reason: "no tick was counted".into(),
        });
    }
    let title = format!("{} (seed {})", report.scenario, report.seed);
    Ok(vec![
        consensus(&title, series, thresholds)?,
        control(&title, report, series)?,
        transitions(&title, report)?,
    ])
}

/// Writes the run's figures and `series.csv` (their numbers) into `dir`;
/// the paths written.
pub fn write_run_plots(
    report: &RunReport,
    thresholds: Option<Thresholds>,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let figures = run_figures(report, thresholds)?;
    let series = report.series.as_ref().expect("run_figures checked it");
    let csv = dir.join("series.csv");
    write_atomically(&csv, series.to_csv().as_bytes())?;
    let mut written = vec![csv];
    for f in figures {
        written.push(f.write(dir)?);
    }
    Ok(written)
}

/// Each agent's runs of consecutive ticks in `mode` (a line each).
fn runs_in(series: &Series, agent: usize, mode: Mode) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Option<(u32, Vec<(f64, f64)>)> = None;
    for row in &series.rows {
        match row.consensus[agent] {
            Some(c) if c.mode == mode => match &mut current {
                Some((k, points)) if *k == c.k => points.push((row.time, c.value)),
                _ => {
                    runs.extend(current.take().map(|(_, p)| p));
                    current = Some((c.k, vec![(row.time, c.value)]));
                }
            },
            _ => runs.extend(current.take().map(|(_, p)| p)),
        }
    }
    runs.extend(current.map(|(_, p)| p));
    runs
}

/// σᵢ (top) and ηᵢ (bottom) of every agent against time.
fn consensus(
    title: &str,
    series: &Series,
    thresholds: Option<Thresholds>,
) -> Result<Figure, PlotError> {
    let end = series.rows.last().map_or(1.0, |r| r.time);
    let values = (series.rows.iter()).flat_map(|r| r.consensus.iter().flatten().map(|c| c.value));
    let (lo, hi) = values.fold((0.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    draw("consensus.png", |root| {
        let panels = root.split_evenly((2, 1));
        let parts = [
            (
                Mode::Execute,
                "σ (executing)",
                thresholds.map(|t| t.sigma_bar),
            ),
            (
                Mode::Assemble,
                "η (assembling)",
                thresholds.map(|t| t.eta_bar),
            ),
        ];
        for (i, (panel, (mode, name, bar))) in panels.iter().zip(parts).enumerate() {
            let caption = if i == 0 {
                format!("{title}: consensus values")
            } else {
                String::new()
            };
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (crate::canvas::FONT, 22))
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(55)
                .build_cartesian_2d(0.0..end, padded(lo, hi))
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(name)
                .label_style((crate::canvas::FONT, 14))
                .draw()
                .map_err(err)?;
            for (a, id) in series.ids.iter().enumerate() {
                let c = colour(a);
                for (j, run) in runs_in(series, a, mode).into_iter().enumerate() {
                    let drawn = chart
                        .draw_series(LineSeries::new(run, c.stroke_width(2)))
                        .map_err(err)?;
                    if j == 0 && i == 0 {
                        drawn.label(format!("agent {id}")).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                    }
                }
            }
            if let Some(bar) = bar {
                let line = vec![(0.0, bar), (end, bar)];
                chart
                    .draw_series(DashedLineSeries::new(line, 6, 4, BLACK.stroke_width(1)))
                    .map_err(err)?
                    .label(format!("threshold {bar}"))
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
            }
            if i == 0 || bar.is_some() {
                legend(&mut chart, SeriesLabelPosition::LowerRight)?;
            }
        }
        Ok(())
    })
}

/// The assembly windows of `report`'s transitions: from a transition's
/// start to its graph's assembly (or its end, or the run's end).
fn assembly_windows(report: &RunReport) -> Vec<(f64, f64)> {
    (report.transitions.iter())
        .map(|t| {
            let until = t.assembled_at.or(t.end).unwrap_or(report.sim_time);
            (t.start, until.max(t.start))
        })
        .collect()
}

/// Mean ‖u‖ across robots with its min–max band; transitions shaded.
fn control(title: &str, report: &RunReport, series: &Series) -> Result<Figure, PlotError> {
    let spreads: Vec<(f64, engine::report::Spread)> = (series.rows.iter())
        .map(|r| (r.time, r.speed_spread()))
        .collect();
    let end = spreads.last().map_or(1.0, |r| r.0);
    let top = spreads.iter().map(|(_, s)| s.max).fold(0.0, f64::max);
    draw("control.png", |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("{title}: |u| across robots"),
                (crate::canvas::FONT, 22),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..end, 0.0..top.max(1e-3) * 1.05)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("|u| (m/s)")
            .label_style((crate::canvas::FONT, 14))
            .draw()
            .map_err(err)?;
        let windows = assembly_windows(report);
        let shade = RGBColor(200, 200, 200).mix(0.5).filled();
        for (i, &(a, b)) in windows.iter().enumerate() {
            let r = chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, 0.0), (b, top * 1.05)],
                    shade,
                )))
                .map_err(err)?;
            if i == 0 {
                r.label("assembling the next graph")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], shade));
            }
        }
        let band: Vec<(f64, f64)> = (spreads.iter().map(|(t, s)| (*t, s.max)))
            .chain(spreads.iter().rev().map(|(t, s)| (*t, s.min)))
            .collect();
        let blue = colour(0);
        chart
            .draw_series(std::iter::once(Polygon::new(band, blue.mix(0.25).filled())))
            .map_err(err)?
            .label("min–max")
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 18, y + 5)], blue.mix(0.25).filled())
            });
        chart
            .draw_series(LineSeries::new(
                spreads.iter().map(|(t, s)| (*t, s.mean)),
                blue.stroke_width(2),
            ))
            .map_err(err)?
            .label("mean")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2))
            });
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}

/// Per transition: the time its new edges took to assemble, the
/// finite-time bound and the input-limited time (d − Δ)/(2·u_max).
fn transitions(title: &str, report: &RunReport) -> Result<Figure, PlotError> {
    let rows: Vec<(String, Option<f64>, f64, f64)> = (report.transitions.iter())
        .map(|t| {
            let took = t.assembled_at.map(|a| a - t.start);
            (
                format!("to {} {}", t.k, t.behavior),
                took,
                t.bound,
                t.input_limited_time,
            )
        })
        .collect();
    let top = (rows.iter())
        .flat_map(|(_, took, bound, limited)| [took.unwrap_or(0.0), *bound, *limited])
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-3)
        * 1.3;
    draw("transitions.png", |root| {
        let caption = format!("{title}: transitions against their bound");
        let mut chart = category_chart(root, &caption, rows.len(), top, "time (s)")?;
        let kinds = [
            "edges assembled after",
            "finite-time bound",
            "input-limited time",
        ];
        for (j, kind) in kinds.iter().enumerate() {
            let c = colour(j);
            let bars = rows
                .iter()
                .enumerate()
                .filter_map(|(i, (_, took, bound, limited))| {
                    let v = [*took, Some(*bound), Some(*limited)][j]?;
                    let x = i as f64 - 0.3 + 0.2 * j as f64;
                    v.is_finite()
                        .then(|| Rectangle::new([(x - 0.09, 0.0), (x + 0.09, v)], c.filled()))
                });
            chart
                .draw_series(bars)
                .map_err(err)?
                .label(*kind)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], c.filled()));
        }
        // Each group's name just above its tallest bar.
        for (i, (name, took, bound, limited)) in rows.iter().enumerate() {
            let text = match took {
                None => format!("{name} (never assembled)"),
                Some(_) => name.clone(),
            };
            let tallest = [took.unwrap_or(0.0), *bound, *limited]
                .into_iter()
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            label(&chart, text, (i as f64, tallest + top * 0.02), VPos::Bottom)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}
