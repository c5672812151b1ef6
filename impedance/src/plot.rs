//! Figures of spectra and fits (plotters, bundled font via the `figure` crate; SVG or PNG by
//! the file's extension). One figure has four panels: Nyquist (equal axes, −Z'' up), |Z| and
//! phase against frequency, and the relative residuals (Z − Ẑ)/|Z| (%) of each model against
//! frequency, real parts solid, imaginary dashed-looking (marker) lines. Data are markers,
//! models lines.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::C64;

/// A model curve to overlay on the data.
pub struct Model<'a> {
    /// Legend label, e.g. "fit R0-p(R1,C1)".
    pub label: &'a str,
    /// Model impedance at the data frequencies.
    pub z: &'a [C64],
}

/// Draws data and models to `path` (.svg or .png).
pub fn spectrum_figure(
    path: &Path,
    title: &str,
    freq: &[f64],
    data: &[C64],
    models: &[Model<'_>],
) -> Result<(), String> {
    figure::init();
    let format = figure::Format::from_path(path)?;
    let size = (1400, 1000);
    let res = match format {
        figure::Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw(&root, title, freq, data, models)
                .and_then(|_| root.present().map_err(|e| e.to_string()))
        }
        figure::Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw(&root, title, freq, data, models)
                .and_then(|_| root.present().map_err(|e| e.to_string()))
        }
    };
    res.map_err(|e| format!("{}: cannot draw the figure: {e}", path.display()))
}

/// Compact axis label: 1e5, 2.5e-3, 0.1, 12.
fn sci(v: f64) -> String {
    if v.abs() < 1e-15 {
        return "0".into();
    }
    let a = v.abs();
    if (0.01..1e4).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return s.to_string();
    }
    let s = format!("{v:.2e}");
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    let m = m.trim_end_matches('0').trim_end_matches('.');
    format!("{m}e{e}")
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 0.0 {
        let d = lo.abs().max(1e-300) * 0.1;
        return (lo - d, hi + d);
    }
    (lo, hi)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    freq: &[f64],
    data: &[C64],
    models: &[Model<'_>],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, ("sans-serif", 26)).map_err(e)?;
    let panels = root.split_evenly((2, 2));
    let font = ("sans-serif", 18);
    let data_col = figure::colour(7);
    let (fmin, fmax) = range(freq.iter().copied());
    let (fmin, fmax) = (fmin / 1.3, fmax * 1.3);

    // Nyquist with equal scales: widen the shorter range to the panel's aspect ratio.
    {
        let area = &panels[0];
        let all = data.iter().chain(models.iter().flat_map(|m| m.z.iter()));
        let (x0, x1) = range(all.clone().map(|z| z.re));
        let (y0, y1) = range(all.map(|z| -z.im));
        let (y0, y1) = (y0.min(0.0), y1.max(0.0));
        let (w, h) = area.dim_in_pixel();
        let (pw, ph) = ((w as f64 - 110.0).max(10.0), (h as f64 - 90.0).max(10.0));
        let (mut sx, mut sy) = ((x1 - x0) * 1.1, (y1 - y0) * 1.1);
        if sx / pw > sy / ph {
            sy = sx / pw * ph;
        } else {
            sx = sy / ph * pw;
        }
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let mut ch = ChartBuilder::on(area)
            .margin(10)
            .caption("Nyquist", font)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(cx - sx / 2.0..cx + sx / 2.0, cy - sy / 2.0..cy + sy / 2.0)
            .map_err(e)?;
        ch.configure_mesh()
            .x_desc("Z' (Ohm)")
            .y_desc("-Z'' (Ohm)")
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&|v| sci(*v))
            .y_label_formatter(&|v| sci(*v))
            .draw()
            .map_err(e)?;
        ch.draw_series(
            data.iter()
                .map(|z| Circle::new((z.re, -z.im), 3, data_col.filled())),
        )
        .map_err(e)?
        .label("data")
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, data_col.filled()));
        for (i, m) in models.iter().enumerate() {
            let col = figure::colour(i);
            ch.draw_series(LineSeries::new(
                m.z.iter().map(|z| (z.re, -z.im)),
                col.stroke_width(2),
            ))
            .map_err(e)?
            .label(m.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(e)?;
    }
    // |Z|
    {
        let all = data.iter().chain(models.iter().flat_map(|m| m.z.iter()));
        let (a, b) = range(all.map(|z| z.norm()).filter(|v| *v > 0.0));
        let mut ch = ChartBuilder::on(&panels[1])
            .margin(10)
            .caption("Bode: modulus", font)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d((fmin..fmax).log_scale(), (a / 1.5..b * 1.5).log_scale())
            .map_err(e)?;
        ch.configure_mesh()
            .x_desc("f (Hz)")
            .y_desc("|Z| (Ohm)")
            .x_label_formatter(&|v| sci(*v))
            .y_label_formatter(&|v| sci(*v))
            .draw()
            .map_err(e)?;
        ch.draw_series(
            freq.iter()
                .zip(data)
                .map(|(f, z)| Circle::new((*f, z.norm()), 3, data_col.filled())),
        )
        .map_err(e)?;
        for (i, m) in models.iter().enumerate() {
            ch.draw_series(LineSeries::new(
                freq.iter().zip(m.z).map(|(f, z)| (*f, z.norm())),
                figure::colour(i).stroke_width(2),
            ))
            .map_err(e)?;
        }
    }
    // phase
    {
        let deg = |z: &C64| z.arg().to_degrees();
        let all = data.iter().chain(models.iter().flat_map(|m| m.z.iter()));
        let (a, b) = range(all.map(deg));
        let mut ch = ChartBuilder::on(&panels[2])
            .margin(10)
            .caption("Bode: phase", font)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d((fmin..fmax).log_scale(), (a - 5.0)..(b + 5.0))
            .map_err(e)?;
        ch.configure_mesh()
            .x_desc("f (Hz)")
            .y_desc("phase of Z (deg)")
            .x_label_formatter(&|v| sci(*v))
            .draw()
            .map_err(e)?;
        ch.draw_series(
            freq.iter()
                .zip(data)
                .map(|(f, z)| Circle::new((*f, deg(z)), 3, data_col.filled())),
        )
        .map_err(e)?;
        for (i, m) in models.iter().enumerate() {
            ch.draw_series(LineSeries::new(
                freq.iter().zip(m.z).map(|(f, z)| (*f, deg(z))),
                figure::colour(i).stroke_width(2),
            ))
            .map_err(e)?;
        }
    }
    // residuals
    {
        let res: Vec<Vec<C64>> = models
            .iter()
            .map(|m| {
                data.iter()
                    .zip(m.z)
                    .map(|(d, z)| (d - z) / d.norm() * 100.0)
                    .collect()
            })
            .collect();
        let (a, b) = range(res.iter().flatten().flat_map(|r| [r.re, r.im]));
        let lim = a.abs().max(b.abs()).max(0.1) * 1.15;
        let mut ch = ChartBuilder::on(&panels[3])
            .margin(10)
            .caption(
                "Residuals (Z - model)/|Z|: real solid, imaginary with markers",
                ("sans-serif", 16),
            )
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d((fmin..fmax).log_scale(), -lim..lim)
            .map_err(e)?;
        ch.configure_mesh()
            .x_desc("f (Hz)")
            .y_desc("residual (%)")
            .x_label_formatter(&|v| sci(*v))
            .draw()
            .map_err(e)?;
        for (i, r) in res.iter().enumerate() {
            let col = figure::colour(i);
            ch.draw_series(LineSeries::new(
                freq.iter().zip(r).map(|(f, z)| (*f, z.re)),
                col.stroke_width(2),
            ))
            .map_err(e)?;
            ch.draw_series(LineSeries::new(
                freq.iter().zip(r).map(|(f, z)| (*f, z.im)),
                col.mix(0.6).stroke_width(1),
            ))
            .map_err(e)?;
            ch.draw_series(
                freq.iter()
                    .zip(r)
                    .map(|(f, z)| TriangleMarker::new((*f, z.im), 4, col.filled())),
            )
            .map_err(e)?;
        }
        ch.draw_series(LineSeries::new([(fmin, 0.0), (fmax, 0.0)], BLACK.mix(0.5)))
            .map_err(e)?;
    }
    Ok(())
}

/// Draws a distribution of relaxation times γ(τ) (Ω) against τ (s, log axis) to `path`, with
/// a vertical line at each peak's τ.
pub fn drt_figure(
    path: &Path,
    title: &str,
    tau: &[f64],
    gamma: &[f64],
    peaks: &[f64],
) -> Result<(), String> {
    figure::init();
    let format = figure::Format::from_path(path)?;
    let size = (1000, 700);
    let res = match format {
        figure::Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw_drt(&root, title, tau, gamma, peaks)
                .and_then(|_| root.present().map_err(|e| e.to_string()))
        }
        figure::Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw_drt(&root, title, tau, gamma, peaks)
                .and_then(|_| root.present().map_err(|e| e.to_string()))
        }
    };
    res.map_err(|e| format!("{}: cannot draw the figure: {e}", path.display()))
}

fn draw_drt<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    tau: &[f64],
    gamma: &[f64],
    peaks: &[f64],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (t0, t1) = range(tau.iter().copied());
    let (_, g1) = range(gamma.iter().copied());
    let g1 = if g1 > 0.0 { g1 * 1.1 } else { 1.0 };
    let mut ch = ChartBuilder::on(root)
        .margin(15)
        .caption(title, ("sans-serif", 22))
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d((t0..t1).log_scale(), 0.0..g1)
        .map_err(e)?;
    ch.configure_mesh()
        .x_desc("tau (s)")
        .y_desc("gamma (Ohm per unit ln tau)")
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| sci(*v))
        .draw()
        .map_err(e)?;
    ch.draw_series(LineSeries::new(
        tau.iter().copied().zip(gamma.iter().copied()),
        figure::colour(0).stroke_width(2),
    ))
    .map_err(e)?;
    for &p in peaks {
        ch.draw_series(LineSeries::new(
            [(p, 0.0), (p, g1)],
            figure::colour(1).stroke_width(1),
        ))
        .map_err(e)?;
    }
    Ok(())
}
