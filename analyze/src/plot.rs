//! Figures (PNG or SVG, chosen by the file's extension) drawn with
//! plotters and the bundled DejaVu Sans font, so no system font is needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::combinators::{BindKeyPoints, LogCoord, WithKeyPoints};
use plotters::prelude::*;

static FONT: Once = Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // The font is bundled and valid; a failure here is a build defect.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// Draws with `$draw(root, args…)` on a PNG or SVG backend of `$size`
/// pixels, chosen by the extension of `$path`, after creating its folder.
macro_rules! on_backend {
    ($path:expr, $size:expr, $draw:ident ( $($arg:expr),* $(,)? )) => {{
        let path: &std::path::Path = $path;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
            "png" => $draw(BitMapBackend::new(path, $size).into_drawing_area(), $($arg),*),
            "svg" => $draw(SVGBackend::new(path, $size).into_drawing_area(), $($arg),*),
            other => anyhow::bail!("{}: figure type {other:?} unknown: use .png or .svg", path.display()),
        }
    }};
}
pub(crate) use on_backend;

/// One named curve.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// A line chart of `series` against a shared x axis, written to `path`
/// (`.png` or `.svg`).
pub fn line_chart(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    register_font();
    on_backend!(path, (1000, 650), draw(title, x_label, y_label, series))
}

fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let pts = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a { 0.05 * (b - a) } else { 0.5 };
        (a - d, b + d)
    };
    (pad(x0, x1), pad(y0, y1))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
    let ((x0, x1), (y0, mut y1)) = bounds(series);
    // Room above the curves for the legend in the upper right corner, as
    // in the scatter figures (rows of about 22 pixels and a margin).
    let plot = (root.dim_in_pixel().1 as f64 - 110.0).max(100.0);
    let legend = ((22 * series.len() + 24) as f64 / plot).min(0.6);
    y1 += (y1 - y0) * legend / (1.0 - legend);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}

/// (x0, x1, y0, y1) spanning the points with both coordinates positive and
/// finite; (`lo`, 10, `lo`, 10) when there are none.
fn log_bounds(points: impl Iterator<Item = (f64, f64)>, lo: f64) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in points.filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x0 > x1 {
        (lo, 10.0, lo, 10.0)
    } else {
        (x0, x1, y0, y1)
    }
}

/// A chart of named curves (points joined by lines) on log–log axes, to
/// `path` (`.png` or `.svg`); points with a non-positive coordinate are left
/// out. For work against precision: error against cost.
pub fn log_log_chart(path: &Path, title: &str, labels: (&str, &str), series: &[Series]) -> anyhow::Result<()> {
    register_font();
    on_backend!(path, (1000, 650), draw_log_log(title, labels, series))
}

fn draw_log_log<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    series: &[Series],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e}");
    root.fill(&WHITE).map_err(err)?;
    let positive = |p: &&(f64, f64)| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite();
    let (x0, x1, y0, y1) = log_bounds(series.iter().flat_map(|s| s.points.iter().copied()), 1.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(
            log_axis(decade_below(x0 / 1.3), x1 * 1.3),
            log_axis(decade_below(y0 / 1.5), y1 * 1.5),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .x_label_formatter(&|v| decade_label(*v))
        .y_label_formatter(&|v| decade_label(*v))
        .draw()
        .map_err(err)?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let mut points: Vec<(f64, f64)> = s.points.iter().filter(positive).copied().collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(points.iter().copied(), color.stroke_width(2)))
            .map_err(err)?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// A group of runs in a power-law figure, drawn in one colour.
#[derive(Clone, Debug, Default)]
pub struct PowerLawGroup {
    pub label: String,
    /// Every run (a, y), as small open circles.
    pub points: Vec<(f64, f64)>,
    /// Runs sharing a sweep point: (mean a, mean y, sd of y), as filled
    /// circles with error bars of ± one sd where the sd is not zero.
    pub means: Vec<(f64, f64, f64)>,
    /// Power laws y = c·a^p over [a_from, a_to]: (c, p, a_from, a_to), and
    /// whether the line is dashed (published laws).
    pub lines: Vec<(f64, f64, f64, f64, bool)>,
}

/// Just below the power of ten at or below `v`: a log axis starts there,
/// because the plotting library places its ticks from the first power of
/// ten inside the range on (found as ceil(ln v / ln 10), which rounding
/// puts one decade high at v = 0.1 exactly), leaving an axis that starts at
/// 0.2 unlabelled up to 1.
fn decade_below(v: f64) -> f64 {
    decade(v) * (1.0 - 1e-9)
}

/// A log axis over lo..hi (0 < lo < hi) with its ticks at exactly 1, 2 and
/// 5 times each power of ten (labelled by [`decade_label`]) and light lines
/// at the other multiples. Plotters' own log ticks put a light tick a
/// rounding error below each decade, which was labelled a second time.
fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    let (bold, light) = log_ticks(lo, hi);
    (lo..hi).log_scale().with_key_points(bold).with_light_points(light)
}

/// The ticks of [`log_axis`]: (1, 2 and 5 times each power of ten, the
/// other multiples) inside lo..=hi; over more than three decades, where
/// those labels would crowd, only the powers of ten are labelled.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let labelled: &[i32] = if hi / lo > 2e3 { &[1] } else { &[1, 2, 5] };
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    for k in lo.log10().floor() as i32..=hi.log10().ceil() as i32 {
        for m in 1..10 {
            let v = m as f64 * 10f64.powi(k);
            if (lo..=hi).contains(&v) {
                if labelled.contains(&m) { &mut bold } else { &mut light }.push(v);
            }
        }
    }
    (bold, light)
}

/// The power of ten at or below `v` (v > 0).
fn decade(v: f64) -> f64 {
    10f64.powf(v.log10().floor())
}

/// A log axis label: only at 1, 2 and 5 times a power of ten (the others
/// crowd each other), to two significant figures.
fn decade_label(v: f64) -> String {
    if v.is_nan() || v <= 0.0 {
        return String::new();
    }
    let mantissa = v / decade(v);
    if [1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-6 * m) {
        crate::table::significant(v, 2)
    } else {
        String::new()
    }
}

/// A log–log figure of runs (points, one colour per group) and their
/// fitted power laws (lines over each group's range of a), to `path`.
pub fn power_law_chart(path: &Path, title: &str, y_label: &str, groups: &[PowerLawGroup]) -> anyhow::Result<()> {
    register_font();
    on_backend!(path, (900, 700), draw_log(title, y_label, groups))
}

fn draw_log<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    groups: &[PowerLawGroup],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e}");
    root.fill(&WHITE).map_err(err)?;
    // Bounds over the runs and the ends of the lines.
    let mut pts: Vec<(f64, f64)> = groups.iter().flat_map(|g| g.points.iter().copied()).collect();
    for &(c, p, lo, hi, _) in groups.iter().flat_map(|g| g.lines.iter()) {
        pts.extend([(lo, c * lo.powf(p)), (hi, c * hi.powf(p))]);
    }
    let (x0, x1, y0, y1) = log_bounds(pts.into_iter(), 0.1);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            log_axis(decade_below(x0 / 1.3), x1 * 1.3),
            log_axis(decade_below(y0 / 1.3), y1 * 1.3),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("a = H0/R0")
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .x_label_formatter(&|v| decade_label(*v))
        .y_label_formatter(&|v| decade_label(*v))
        .draw()
        .map_err(err)?;
    for (k, g) in groups.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        // The legend shows the group's marker: filled where runs are drawn
        // as means over seeds, open where only single runs are.
        let marker = if g.means.is_empty() {
            color.stroke_width(1)
        } else {
            color.filled()
        };
        chart
            .draw_series(g.points.iter().map(|&p| Circle::new(p, 3, color.stroke_width(1))))
            .map_err(err)?
            .label(g.label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, marker));
        chart
            .draw_series(g.means.iter().map(|&(a, y, _)| Circle::new((a, y), 5, color.filled())))
            .map_err(err)?;
        chart
            .draw_series(
                g.means
                    .iter()
                    .filter(|m| m.2 > 0.0 && m.1 - m.2 > 0.0)
                    .map(|&(a, y, sd)| ErrorBar::new_vertical(a, y - sd, y, y + sd, color.stroke_width(2), 8)),
            )
            .map_err(err)?;
        for &(c, p, lo, hi, dashed) in &g.lines {
            let line: Vec<(f64, f64)> = (0..=50)
                .map(|i| {
                    let a = lo * (hi / lo).powf(i as f64 / 50.0);
                    (a, c * a.powf(p))
                })
                .collect();
            if dashed {
                chart
                    .draw_series(DashedLineSeries::new(line, 8, 6, color.stroke_width(2)))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(line, color.stroke_width(2)))
                    .map_err(err)?;
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// A scatter figure of named point sets (one colour each), linear y, x on
/// a log axis when `log_x`, to `path` (`.png` or `.svg`).
pub fn scatter_chart(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    log_x: bool,
    series: &[Series],
) -> anyhow::Result<()> {
    register_font();
    on_backend!(path, (900, 600), draw_scatter(title, labels, log_x, series, None))
}

/// A vertical bar at x from lo to hi through mid.
pub type Bar = (f64, f64, f64, f64);

/// As [`scatter_chart`], with named black bars (x, lo, mid, hi) over the points.
pub fn scatter_chart_with_bars(
    path: &Path,
    title: &str,
    labels: (&str, &str),
    log_x: bool,
    series: &[Series],
    bars: (&str, &[Bar]),
) -> anyhow::Result<()> {
    register_font();
    on_backend!(path, (900, 600), draw_scatter(title, labels, log_x, series, Some(bars)))
}

fn draw_scatter<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    log_x: bool,
    series: &[Series],
    bars: Option<(&str, &[Bar])>,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e}");
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, mut y1)) = bounds(series);
    if bars.is_none() {
        // Room above the points for the legend in the upper right corner:
        // its rows (about 22 pixels each and a margin) out of the plot's
        // height (the picture's less caption and axis labels, about 110).
        let plot = (root.dim_in_pixel().1 as f64 - 110.0).max(100.0);
        let legend = ((22 * series.len() + 24) as f64 / plot).min(0.5);
        y1 += (y1 - y0) * legend / (1.0 - legend);
    }
    let caption = |b: &mut ChartBuilder<DB>| {
        b.caption(title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70);
    };
    let mut builder = ChartBuilder::on(&root);
    caption(&mut builder);
    macro_rules! body {
        ($chart:expr $(, $x_format:expr)?) => {{
            let mut chart = $chart;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(x_label).y_desc(y_label).label_style(("sans-serif", 15));
            $(mesh.x_label_formatter($x_format);)?
            mesh.draw().map_err(err)?;
            for (k, s) in series.iter().enumerate() {
                let color = Palette99::pick(k).to_rgba();
                chart
                    .draw_series(
                        s.points
                            .iter()
                            .filter(|p| p.0.is_finite() && p.1.is_finite())
                            .map(|&p| Circle::new(p, 4, color.filled())),
                    )
                    .map_err(err)?
                    .label(s.name.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
            }
            if let Some((name, bars)) = bars {
                chart
                    .draw_series(
                        bars.iter()
                            .map(|&(x, lo, mid, hi)| ErrorBar::new_vertical(x, lo, mid, hi, BLACK.stroke_width(2), 8)),
                    )
                    .map_err(err)?
                    .label(name)
                    .legend(|(x, y)| PathElement::new(vec![(x + 10, y - 6), (x + 10, y + 6)], BLACK.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .position(if bars.is_some() {
                    SeriesLabelPosition::LowerRight
                } else {
                    SeriesLabelPosition::UpperRight
                })
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()
                .map_err(err)?;
        }};
    }
    if log_x {
        let lo = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .filter(|&x| x > 0.0)
            .fold(f64::MAX, f64::min);
        let lo = if lo == f64::MAX { 0.1 } else { lo };
        body!(
            builder
                .build_cartesian_2d(log_axis(decade_below(lo / 1.2), x1.max(lo) * 1.2), y0..y1)
                .map_err(err)?,
            // 1, 2 and 5 of each decade, as the log–log figures label them.
            &|v| decade_label(*v)
        );
    } else {
        body!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?);
    }
    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every labelled tick of a log axis is a distinct 1, 2 or 5 times a
    /// power of ten, each labelled once; the rest are light lines.
    #[test]
    fn log_ticks_label_each_decade_step_once() {
        let (bold, light) = log_ticks(decade_below(0.15), 25.0);
        let labels: Vec<String> = bold.iter().map(|v| decade_label(*v)).collect();
        assert_eq!(labels, ["0.10", "0.20", "0.50", "1.0", "2.0", "5.0", "10", "20"]);
        assert_eq!(
            light.len(),
            12,
            "3, 4, 6, 7, 8 and 9 of two decades (30 is out): {light:?}"
        );
        assert!(light.iter().all(|v| decade_label(*v).is_empty()));
        // Over six decades only the decades are labelled.
        let (bold, _) = log_ticks(decade_below(1e-5), 2.0);
        let labels: Vec<String> = bold.iter().map(|v| decade_label(*v)).collect();
        assert_eq!(labels.len(), 6, "{labels:?}");
    }
}
