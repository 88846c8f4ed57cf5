//! The drawing surface of every figure: an RGB buffer plotters draws into
//! ([`draw`]), text in a font compiled in ([`FONT`]), encoded as PNG.

use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The font family every figure's text uses.
pub const FONT: &str = "sans-serif";

/// A figure's size in pixels.
pub const SIZE: (u32, u32) = (1000, 600);

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("drawing {figure}: {reason}")]
    Draw { figure: String, reason: String },
    #[error("{figure}: {reason}")]
    NoData { figure: String, reason: String },
    #[error("cannot write {path}: {reason}")]
    Write { path: PathBuf, reason: String },
}

/// A drawn figure: its file name and PNG bytes.
#[derive(Clone, Debug)]
pub struct Figure {
    pub name: String,
    pub png: Vec<u8>,
}

impl Figure {
    /// Writes the figure into `dir` (created if missing) without a
    /// half-written file: to a `.partial` file, then renamed.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, PlotError> {
        let path = dir.join(&self.name);
        write_atomically(&path, &self.png)?;
        Ok(path)
    }
}

/// Writes `bytes` to `path` through a `.partial` file and a rename.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    let fail = |e: std::io::Error| PlotError::Write {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    std::fs::write(&partial, bytes)
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(fail)
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font (egui ships and parses it);
        // a failure would leave text undrawn, which the figure tests see.
        let _ = plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// Draws figure `name` with `paint` on a white canvas of [`SIZE`] and
/// encodes it as PNG.
pub fn draw(
    name: &str,
    paint: impl FnOnce(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<Figure, PlotError> {
    register_font();
    let (w, h) = SIZE;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    let failed = |reason: String| PlotError::Draw {
        figure: name.to_string(),
        reason,
    };
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(e.to_string()))?;
        paint(&root).map_err(failed)?;
        root.present().map_err(|e| failed(e.to_string()))?;
    }
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = (encoder.write_header()).map_err(|e| failed(e.to_string()))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| failed(e.to_string()))?;
    }
    Ok(Figure {
        name: name.to_string(),
        png,
    })
}

/// A chart of every figure: f64 against f64, drawn in an RGB buffer.
pub type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws `chart`'s legend at `at`, in every figure's style (any axes:
/// linear, or logarithmic as in `scale`).
pub fn legend<'a, 'b: 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, BitMapBackend<'b>, Cartesian2d<X, Y>>,
    at: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 13))
        .draw()
        .map_err(err)
}

/// A bar chart's frame on `area`: categories at x = 0, 1, …, `n` − 1 (no
/// x labels: name them with [`label`]), values 0..`top` described by
/// `y_desc`.
pub fn category_chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    caption: &str,
    n: usize,
    top: f64,
    y_desc: &str,
) -> Result<Chart<'a, 'b>, String> {
    let n = n.max(1) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 22))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n - 0.5, 0.0..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_desc)
        .label_style((FONT, 13))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Writes `text` centred on `at`, its top (`VPos::Top`) or bottom
/// (`VPos::Bottom`) there.
pub fn label(
    chart: &Chart<'_, '_>,
    text: String,
    at: (f64, f64),
    anchor: plotters::style::text_anchor::VPos,
) -> Result<(), String> {
    use plotters::style::text_anchor::{HPos, Pos};
    let style = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Center, anchor));
    (chart.plotting_area())
        .draw(&Text::new(text, at, style))
        .map_err(err)
}

/// Turns a plotters error into the figure's message.
pub fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The colour of the i-th series (agent, policy).
pub fn colour(i: usize) -> RGBColor {
    const COLOURS: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    COLOURS[i % COLOURS.len()]
}

/// The range `lo..hi` padded by 5 % (and made non-empty).
pub fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad)..(hi + pad)
}
