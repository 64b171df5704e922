//! # tandem-plot
//!
//! What every plot of Tandem shares: the bundled font (DejaVu Sans, `assets/fonts`, with its
//! license), registered once as plotters' `"sans-serif"`; the colour palette; writing one figure
//! as PNG and SVG; axis ranges that ignore non-finite values; series split at gaps; and
//! [`atomic`], the atomic file writer every result file of Tandem goes through (a figure is
//! drawn in memory and written in one step, so an interrupted run leaves no truncated one).
//!
//! Plotters' bitmap and SVG backends are pure Rust, and with the font embedded no system
//! library (fontconfig, freetype) is needed on any machine.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub mod atomic;
pub use atomic::{write_atomically, write_bytes_atomically};

/// The bundled DejaVu Sans (see `assets/fonts/LICENSE-DejaVu.txt`).
pub static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the bundled font as plotters' `"sans-serif"` (once per process). Drawing text
/// before this fails with a font error.
pub fn register_font() {
    REGISTER.call_once(|| {
        // The font is bundled and valid; should registration fail, drawing reports an error
        // (font unavailable) instead of panicking.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Line colours for planners, joints and arms (colour-blind-safe, Tableau 10).
pub const COLORS: [RGBColor; 10] = [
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

/// A drawing error as text.
pub fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Result of drawing into an area.
pub type DrawResult = Result<(), String>;

/// Writes `<dir>/<stem>.png` and/or `<dir>/<stem>.svg` (for each of `formats`: `"png"`,
/// `"svg"`) of `size` pixels, on a white background, with the two drawing closures (one per
/// backend type); registers the font first. Each figure is drawn in memory and written
/// atomically ([`write_atomically`]): a failed or interrupted drawing leaves no file. Returns
/// the files written.
pub fn write_formats(
    dir: &Path,
    stem: &str,
    formats: &[String],
    size: (u32, u32),
    png: &dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> DrawResult,
    svg: &dyn Fn(&DrawingArea<SVGBackend, Shift>) -> DrawResult,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let mut out = Vec::new();
    for f in formats {
        let file = dir.join(format!("{stem}.{f}"));
        let write_err = |e: std::io::Error| format!("cannot write '{}': {e}", file.display());
        match f.as_str() {
            "png" => {
                let (w, h) = size;
                let mut pixels = vec![0u8; 3 * w as usize * h as usize];
                {
                    let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
                    root.fill(&WHITE).map_err(err)?;
                    png(&root)?;
                    root.present().map_err(err)?;
                }
                write_atomically(&file, |out| {
                    use image::ImageEncoder;
                    image::codecs::png::PngEncoder::new(out)
                        .write_image(&pixels, w, h, image::ColorType::Rgb8)
                        .map_err(std::io::Error::other)
                })
                .map_err(write_err)?;
            }
            "svg" => {
                let mut text = String::new();
                {
                    let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                    root.fill(&WHITE).map_err(err)?;
                    svg(&root)?;
                    root.present().map_err(err)?;
                }
                write_bytes_atomically(&file, text.as_bytes()).map_err(write_err)?;
            }
            other => return Err(format!("unknown plot format '{other}' (png or svg)")),
        }
        out.push(file);
    }
    Ok(out)
}

/// The range of the finite `values` (`(0, 1)` when there are none; widened when they are all
/// equal).
pub fn finite_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + hi.abs()) {
        return (lo - 0.5 - lo.abs() * 0.1, hi + 0.5 + hi.abs() * 0.1);
    }
    (lo, hi)
}

/// Largest magnitude of an axis end: beyond it plotters' tick arithmetic overflows.
pub const AXIS_LIMIT: f64 = 1e300;

/// The axis range `lo..hi` made drawable: plotters' tick computation loops forever on an
/// infinite or NaN end and on a range narrower than its floating-point resolution (such as
/// `1.0..1.0 + 1e-14`), so a non-finite end is replaced (`0..1` when both are), the ends are
/// clamped to `+-AXIS_LIMIT` and ordered, and a range narrower than `1e-9 (1 + |end|)` is
/// widened as [`finite_range`] widens equal values. Every chart of Tandem builds its axes
/// through it (or [`log_axis`]).
pub fn axis(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let (lo, hi) = match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo.min(hi), lo.max(hi)),
        (true, false) => (lo, lo + 1.0),
        (false, true) => (hi - 1.0, hi),
        (false, false) => (0.0, 1.0),
    };
    let (lo, hi) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    if hi - lo < 1e-9 * (1.0 + lo.abs().max(hi.abs())) {
        return (lo - 0.5 - lo.abs() * 0.1)..(hi + 0.5 + hi.abs() * 0.1);
    }
    lo..hi
}

/// A drawable range for a logarithmic axis: both ends positive and finite (a bad lower end
/// becomes a tenth of the upper one, a bad upper end 1), ordered, at least a factor 1.001 apart,
/// within `1/AXIS_LIMIT..AXIS_LIMIT`.
pub fn log_axis(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let ok = |v: f64| v.is_finite() && v > 0.0;
    let hi = if ok(hi) { hi.min(AXIS_LIMIT) } else { 1.0 };
    let lo = if ok(lo) {
        lo.min(AXIS_LIMIT)
    } else {
        hi / 10.0
    };
    let (lo, hi) = (lo.min(hi).max(1.0 / AXIS_LIMIT), hi.max(lo));
    if hi < 1.001 * lo {
        return (lo / 2.0)..(hi * 2.0);
    }
    lo..hi
}

/// `(lo, hi)` widened by `fraction` of its span on each side, the ends first clamped to
/// `+-AXIS_LIMIT` so that the span and the padding stay finite.
pub fn padded(lo: f64, hi: f64, fraction: f64) -> (f64, f64) {
    let (lo, hi) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    let pad = fraction * (0.5 * hi - 0.5 * lo) * 2.0;
    (lo - pad, hi + pad)
}

/// A point moved to within ten spans of the chart's ranges `x` and `y` (a point inside stays
/// where it is). plotters maps a coordinate far off the chart to a pixel with an integer
/// overflow; drawing is clipped to the chart, so only lines to such points change, and those
/// leave the chart almost vertically anyway.
pub fn on_chart(
    x: &std::ops::Range<f64>,
    y: &std::ops::Range<f64>,
    (a, b): (f64, f64),
) -> (f64, f64) {
    let near = |v: f64, r: &std::ops::Range<f64>| {
        let span = r.end - r.start;
        v.clamp(r.start - 10.0 * span, r.end + 10.0 * span)
    };
    (near(a, x), near(b, y))
}

/// The points `(x, y)` split at non-finite values into drawable runs.
pub fn runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (a, b) in x.iter().zip(y) {
        if a.is_finite() && b.is_finite() {
            cur.push((*a, *b));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_and_points_stay_drawable_at_extreme_values() {
        let (lo, hi) = padded(-f64::MAX, 60.0, 0.08);
        assert!(lo.is_finite() && hi.is_finite() && lo < -AXIS_LIMIT && hi > 60.0);
        let (lo, hi) = padded(1.0, 3.0, 0.5);
        assert_eq!((lo, hi), (0.0, 4.0));
        let (x, y) = (0.0..1.0, -1.0..1.0);
        assert_eq!(on_chart(&x, &y, (0.5, 0.25)), (0.5, 0.25));
        assert_eq!(on_chart(&x, &y, (0.5, -f64::MAX)), (0.5, -21.0));
    }

    #[test]
    fn ranges_and_runs_skip_non_finite_values() {
        assert_eq!(finite_range([1.0, f64::NAN, 3.0].into_iter()), (1.0, 3.0));
        assert_eq!(finite_range([f64::NAN].into_iter()), (0.0, 1.0));
        let (lo, hi) = finite_range([2.0, 2.0].into_iter());
        assert!(lo < 2.0 && hi > 2.0);
        let r = runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]);
        assert_eq!(r, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    fn frame<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, caption: &str) -> DrawResult {
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 20))
            .x_label_area_size(30)
            .y_label_area_size(30)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(err)?;
        chart.configure_mesh().draw().map_err(err)?;
        Ok(())
    }

    #[test]
    fn axes_are_always_drawable() {
        let cases = [
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::NAN, 1.0),
            (2.0, 2.0 + 1e-13),
            (-1e308, 1e308),
            (5.0, f64::INFINITY),
            (3.0, 1.0),
            (0.0, 0.0),
        ];
        for (lo, hi) in cases {
            let r = axis(lo, hi);
            assert!(
                r.start.is_finite() && r.end.is_finite() && r.end > r.start,
                "{lo}..{hi} -> {r:?}"
            );
            assert!(r.end - r.start >= 1e-9 * (1.0 + r.start.abs().max(r.end.abs())));
            // plotters computes its ticks on it (this looped forever on the raw ranges).
            let frame = |root: &DrawingArea<SVGBackend, Shift>| -> DrawResult {
                let mut chart = ChartBuilder::on(root)
                    .x_label_area_size(30)
                    .y_label_area_size(30)
                    .build_cartesian_2d(axis(0.0, 1.0), r.clone())
                    .map_err(err)?;
                chart.configure_mesh().draw().map_err(err)?;
                Ok(())
            };
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, (200, 150)).into_drawing_area();
                frame(&root).unwrap();
            }
            assert!(text.contains("<svg"));
        }
        assert_eq!(axis(0.0, 2.0), 0.0..2.0);
        for (lo, hi) in [
            (-1.0, 10.0),
            (0.0, 0.0),
            (f64::NAN, f64::INFINITY),
            (1e-3, 1e-3),
        ] {
            let r = log_axis(lo, hi);
            assert!(
                r.start > 0.0 && r.end > r.start && r.end.is_finite(),
                "{r:?}"
            );
        }
    }

    #[test]
    fn a_figure_is_written_in_both_formats() {
        let dir = std::env::temp_dir().join(format!("tandem-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let formats = vec!["png".to_string(), "svg".to_string()];
        let files = write_formats(
            &dir,
            "t",
            &formats,
            (200, 150),
            &|r| frame(r, "png"),
            &|r| frame(r, "svg"),
        )
        .unwrap();
        assert_eq!(files.len(), 2);
        assert!(files.iter().all(|f| f.is_file()));
        let png = std::fs::read(&files[0]).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        let gif = ["gif".to_string()];
        assert!(
            write_formats(&dir, "t", &gif, (10, 10), &|r| frame(r, "a"), &|r| frame(
                r, "b"
            ))
            .is_err()
        );
    }
}
