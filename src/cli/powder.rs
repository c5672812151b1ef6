//! `tribospread powder`: sample a powder (size × shape) and report what it achieves — D-values,
//! elongated fraction, ψ_S classes and the class clumps, target against achieved.

use std::io::Write;
use std::path::{Path, PathBuf};

use dem::powder::psd::Basis;
use dem::powder::shape::{class_index, CLASS_WIDTH};
use dem::powder::templates::{TemplateProperties, TemplateSet};
use dem::powder::{preset, Powder, SampleSummary, ShapeLibrary};

use super::{CliError, CliResult};

/// Sample a powder's size and shape distributions and report what the samples achieve.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  tribospread powder --preset ga\n  \
tribospread powder --preset prep --n 100000 --seed 7 --json\n  \
tribospread powder --preset my_powder.toml --plot powder.png\n  \
tribospread powder --preset ga --shape-file data/powders/templates-example.toml --json\n\n\
Sphericity ψ_S = (r_area/r_major)² and roundness φ_R = (r_area/r_perimeter)² are measured on the \
resting silhouette of each clump (projected along its axis of largest moment of inertia); the major \
axis is that of the equivalent-moment ellipse (ImageJ's convention) unless the file says major_axis = \"feret\".")]
pub struct Args {
    /// Powder: `ga`, `prep` (bundled presets, data/powders/) or a powder TOML file.
    #[arg(long, default_value = "ga")]
    pub preset: String,
    /// Number of particles to draw.
    #[arg(long, default_value_t = 10_000)]
    pub n: usize,
    /// Random seed (the same seed gives the same particles).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Write a figure (size distributions, ψ_S classes, class clumps) to this .png or .svg file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Clump templates from a TOML file (`[[template]]` with name, fraction, spheres =
    /// [[x, y, z, r], ...], unit = "um"|"m"): they replace the powder's shape distribution, the
    /// rest of the particles being spheres; each template is scaled to the drawn
    /// volume-equivalent diameter.
    #[arg(long)]
    pub shape_file: Option<PathBuf>,
}

/// A preset name, or a path to a powder file.
pub fn resolve(spec: &str) -> Result<(Powder, String), CliError> {
    let lower = spec.to_ascii_lowercase();
    if preset::bundled_names().contains(&lower.as_str()) {
        let p = Powder::preset(&lower).map_err(CliError::input)?;
        return Ok((p, format!("data/powders/{lower}.toml")));
    }
    let path = Path::new(spec);
    if !path.exists() {
        return Err(CliError::input(format!(
            "--preset {spec}: neither a bundled preset ({}) nor an existing powder file",
            preset::bundled_names().join(", ")
        )));
    }
    Ok((
        preset::load(path).map_err(CliError::input)?,
        spec.to_string(),
    ))
}

pub fn run(args: Args) -> CliResult {
    if args.n == 0 || args.n > 10_000_000 {
        return Err(CliError::input(format!(
            "--n {}: give a particle count from 1 to 10000000",
            args.n
        )));
    }
    if let Some(p) = &args.plot {
        figure::Format::from_path(p).map_err(CliError::input)?;
    }
    let (powder, source) = resolve(&args.preset)?;
    let templates = match &args.shape_file {
        Some(f) => Some(TemplateSet::read(f).map_err(CliError::input)?),
        None => None,
    };
    let powder = match &templates {
        Some(t) => powder.with_templates(t).map_err(CliError::input)?,
        None => powder,
    };
    let template_rows = match &templates {
        Some(t) => Some(template_report(&powder, t)?),
        None => None,
    };
    let library = powder
        .shape_library()
        .map_err(|e| CliError::input(format!("{source}: cannot build the class clumps: {e}")))?;
    let mut rng = dem::rng::seeded(args.seed);
    let draws = powder.draw_count(args.n, &mut rng);
    let summary = powder.summarise(&library, &draws);
    if let Some(p) = &args.plot {
        let ds: Vec<f64> = draws.iter().map(|d| d.diameter).collect();
        plot(&powder, &library, &summary, &ds, p).map_err(CliError::input)?;
    }
    let mut out = std::io::stdout().lock();
    let text = if args.json {
        let mut j = to_json(&powder, &source, &library, &summary, &args);
        if let (Some(t), Some(rows)) = (&templates, &template_rows) {
            j["templates"] = templates_json(t, rows, &library, &summary);
        }
        format!("{j}\n")
    } else {
        let mut text = render_text(&powder, &source, &library, &summary, &args);
        if let (Some(t), Some(rows)) = (&templates, &template_rows) {
            text.push_str(&templates_text(t, rows, &library, &summary));
        }
        text
    };
    out.write_all(text.as_bytes())
        .map_err(|e| CliError::io("stdout", e))?;
    Ok(0)
}

/// Mass, centre of mass, inertia and shape of every template at the file's size and the
/// powder's density.
fn template_report(p: &Powder, t: &TemplateSet) -> Result<Vec<TemplateProperties>, CliError> {
    t.properties(p.density, p.major_axis())
        .map_err(CliError::input)
}

/// Sampled count of the library class holding template `name`.
fn sampled(lib: &ShapeLibrary, s: &SampleSummary, name: &str) -> usize {
    lib.classes
        .iter()
        .position(|c| c.class.template.as_ref().is_some_and(|g| g.name == name))
        .and_then(|k| s.class_counts.get(k).copied())
        .unwrap_or(0)
}

fn disjoint_volume(t: &dem::powder::clump::ClumpTemplate) -> f64 {
    t.spheres
        .iter()
        .map(|sp| 4.0 / 3.0 * std::f64::consts::PI * sp.radius.powi(3))
        .sum()
}

/// The `templates` array of the JSON report.
fn templates_json(
    t: &TemplateSet,
    rows: &[TemplateProperties],
    lib: &ShapeLibrary,
    s: &SampleSummary,
) -> serde_json::Value {
    let n = s.count.max(1) as f64;
    let list: Vec<serde_json::Value> = t
        .templates
        .iter()
        .zip(rows)
        .map(|(ft, r)| {
            let c = &r.clump;
            let count = sampled(lib, s, &ft.name);
            serde_json::json!({
                "name": ft.name,
                "fraction": ft.fraction,
                "count_sample": count,
                "fraction_sample": count as f64 / n,
                "spheres": c.len(),
                "volume_m3": c.volume,
                "volume_over_disjoint_sum": c.volume / disjoint_volume(c),
                "volume_equivalent_diameter_um": c.volume_equivalent_diameter() * 1e6,
                "mass_kg": c.mass,
                "centre_of_mass_m": c.input_centre_of_mass,
                "principal_inertia_kg_m2": c.inertia,
                "inertia_over_m_d2": c.inertia.map(|i| i / (c.mass * c.volume_equivalent_diameter().powi(2))),
                "achieved_sphericity": r.achieved.sphericity,
                "achieved_roundness": r.achieved.roundness,
                "elongated": r.achieved.sphericity < dem::powder::shape::ELONGATED_BELOW,
            })
        })
        .collect();
    serde_json::json!({
        "file": t.source,
        "unit": t.unit,
        "fraction_templates": t.total_fraction(),
        "fraction_spheres": 1.0 - t.total_fraction(),
        "sizes": "relative: each body is scaled to the drawn volume-equivalent diameter",
        "list": list,
    })
}

/// The templates table of the text report.
fn templates_text(
    t: &TemplateSet,
    rows: &[TemplateProperties],
    lib: &ShapeLibrary,
    s: &SampleSummary,
) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let n = s.count.max(1) as f64;
    let _ = writeln!(
        o,
        "\nTemplates from {} (at the file's size, density of the powder; bodies are scaled to the drawn diameter; the rest {:.3} spheres)",
        t.source,
        1.0 - t.total_fraction()
    );
    let _ = writeln!(o, "name              fraction  sample  spheres  d_v (µm)  mass (kg)   I1, I2, I3 (kg m²)                 ψ_S    φ_R   V/ΣV_spheres");
    for (ft, r) in t.templates.iter().zip(rows) {
        let c = &r.clump;
        let _ = writeln!(
            o,
            "{:<16}  {:>8.3}  {:>6.3}  {:>7}  {:>8.2}  {:>9.3e}  {:.3e}, {:.3e}, {:.3e}  {:.3}  {:.3}  {:>12.3}",
            ft.name,
            ft.fraction,
            sampled(lib, s, &ft.name) as f64 / n,
            c.len(),
            c.volume_equivalent_diameter() * 1e6,
            c.mass,
            c.inertia[0],
            c.inertia[1],
            c.inertia[2],
            r.achieved.sphericity,
            r.achieved.roundness,
            c.volume / disjoint_volume(c)
        );
    }
    o
}

fn um3(d: [f64; 3]) -> serde_json::Value {
    serde_json::json!({ "d10_um": d[0] * 1e6, "d50_um": d[1] * 1e6, "d90_um": d[2] * 1e6 })
}

fn basis_name(b: Basis) -> &'static str {
    match b {
        Basis::Number => "number",
        Basis::Volume => "volume",
    }
}

/// The JSON report (every key carries its unit).
pub fn to_json(
    p: &Powder,
    source: &str,
    lib: &ShapeLibrary,
    s: &SampleSummary,
    args: &Args,
) -> serde_json::Value {
    let (lo, hi) = p.size.range();
    let mean_mass = s.mass_kg / s.count.max(1) as f64;
    let classes: Vec<serde_json::Value> = (0..10)
        .filter(|&k| s.psi_class_counts[k] > 0 || s.psi_class_counts_target[k] > 0)
        .map(|k| {
            serde_json::json!({
                "psi_min": k as f64 * CLASS_WIDTH,
                "psi_max": (k + 1) as f64 * CLASS_WIDTH,
                "count": s.psi_class_counts[k],
                "fraction": s.psi_class_counts[k] as f64 / s.count.max(1) as f64,
                "count_target_class": s.psi_class_counts_target[k],
            })
        })
        .collect();
    let clumps: Vec<serde_json::Value> = lib
        .classes
        .iter()
        .map(|c| {
            let t = &c.template;
            let d = 1.0; // templates are at unit volume-equivalent diameter
            let m = t.mass;
            let disjoint: f64 = t.spheres.iter().map(|sp| 4.0 / 3.0 * std::f64::consts::PI * sp.radius.powi(3)).sum();
            let random = dem::powder::shape::orientation_averaged(&t.spheres, 400, p.major_axis());
            serde_json::json!({
                "class_psi": [c.class.psi_min, c.class.psi_max],
                "template": c.class.template.as_ref().map(|g| g.name.clone()),
                "weight": c.class.weight,
                "spheres": t.len(),
                "family": c.generated.family,
                "target_sphericity": c.class.target.sphericity,
                "achieved_sphericity": c.achieved.sphericity,
                "smooth": c.class.smooth,
                "target_roundness": if c.class.smooth { None } else { Some(c.class.target.roundness) },
                "achieved_roundness": c.achieved.roundness,
                "random_view": { "sphericity": random.sphericity, "roundness": random.roundness },
                "within_0_02": misses(c).is_none(),
                "volume_over_disjoint_sum": t.volume / disjoint,
                "inertia_over_m_d2": t.inertia.map(|i| i / (m * d * d)),
                "members_per_d_volume": t.spheres.iter().map(|sp| [sp.centre[0] / d, sp.centre[1] / d, sp.centre[2] / d, sp.radius / d]).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::json!({
        "powder": p.name,
        "source": source,
        "n": s.count,
        "seed": args.seed,
        "density_kg_m3": p.density,
        "size": {
            "defined_on": basis_name(p.size_basis),
            "range_um": [lo * 1e6, hi * 1e6],
            "model_volume": um3(s.model_d_volume_m),
            "sample_volume": um3(s.d_volume_m),
            "model_number": um3(s.model_d_number_m),
            "sample_number": um3(s.d_number_m),
        },
        "sample_mass_mg": s.mass_kg * 1e6,
        "mean_particle_mass_ug": mean_mass * 1e9,
        "particles_in_20_g": p.expected_count(0.02),
        "shape": {
            "major_axis": match p.major_axis() { dem::powder::shape::MajorAxis::Ellipse => "ellipse", dem::powder::shape::MajorAxis::Feret => "feret" },
            "elongated_fraction_stated": p.stated_elongated_fraction,
            "elongated_fraction_classes": p.shape.elongated_fraction(),
            "elongated_fraction_sample": s.elongated_fraction,
            "psi_classes": classes,
            "spheres_per_particle": s.spheres_per_particle,
        },
        "clumps": clumps,
        "assumptions": p.assumptions,
    })
}

/// How a class clump misses its target by more than 0.02, if it does.
fn misses(c: &dem::powder::ClassClump) -> Option<String> {
    let dpsi = c.achieved.sphericity - c.class.target.sphericity;
    let dphi = if c.class.smooth {
        0.0
    } else {
        c.achieved.roundness - c.class.target.roundness
    };
    if dpsi.abs() > 0.02 || dphi.abs() > 0.02 {
        Some(format!("Δψ_S {dpsi:+.3}, Δφ_R {dphi:+.3}"))
    } else {
        None
    }
}

/// The text report.
pub fn render_text(
    p: &Powder,
    source: &str,
    lib: &ShapeLibrary,
    s: &SampleSummary,
    args: &Args,
) -> String {
    let mut o = String::new();
    use std::fmt::Write as _;
    let (lo, hi) = p.size.range();
    let _ = writeln!(
        o,
        "Powder {} ({source}): {} particles drawn, seed {}",
        p.name, s.count, args.seed
    );
    let _ = writeln!(
        o,
        "density {} kg/m³, diameters {:.0}–{:.0} µm (volume-equivalent), size defined by {}",
        p.density,
        lo * 1e6,
        hi * 1e6,
        basis_name(p.size_basis)
    );
    let _ = writeln!(o, "\nSize                 D10 (µm)   D50 (µm)   D90 (µm)");
    for (name, d) in [
        ("model, by volume", s.model_d_volume_m),
        ("sample, by volume", s.d_volume_m),
        ("model, by number", s.model_d_number_m),
        ("sample, by number", s.d_number_m),
    ] {
        let _ = writeln!(
            o,
            "{name:<19} {:>9.1}  {:>9.1}  {:>9.1}",
            d[0] * 1e6,
            d[1] * 1e6,
            d[2] * 1e6
        );
    }
    let _ = writeln!(
        o,
        "sample mass {:.4} mg, mean particle mass {:.3} µg; 20 g holds about {:.3e} particles",
        s.mass_kg * 1e6,
        s.mass_kg / s.count.max(1) as f64 * 1e9,
        p.expected_count(0.02)
    );
    let stated = p
        .stated_elongated_fraction
        .map(|f| format!("{f:.3}"))
        .unwrap_or_else(|| "–".into());
    let _ = writeln!(
        o,
        "\nShape: elongated fraction (ψ_S < 0.9) stated {stated}, classes {:.3}, sample {:.3}; {:.2} spheres per particle",
        p.shape.elongated_fraction(),
        s.elongated_fraction,
        s.spheres_per_particle
    );
    let _ = writeln!(o, "ψ_S class     count   fraction");
    for k in 0..10 {
        if s.psi_class_counts[k] > 0 {
            let _ = writeln!(
                o,
                "[{:.1}, {:.1}{}  {:>7}   {:.4}",
                k as f64 * CLASS_WIDTH,
                (k + 1) as f64 * CLASS_WIDTH,
                if k == 9 { "]" } else { ")" },
                s.psi_class_counts[k],
                s.psi_class_counts[k] as f64 / s.count.max(1) as f64
            );
        }
    }
    let _ = writeln!(
        o,
        "\nClass clumps (resting silhouette; ψ_S, φ_R target → achieved)"
    );
    let _ = writeln!(o, "class ψ_S     weight  spheres  ψ_S target  achieved  φ_R target  achieved  V/ΣV_spheres  (smooth: equal-sphere chain from ψ_S alone)");
    for c in &lib.classes {
        let t = &c.template;
        let disjoint: f64 = t
            .spheres
            .iter()
            .map(|sp| 4.0 / 3.0 * std::f64::consts::PI * sp.radius.powi(3))
            .sum();
        let target_phi = if c.class.smooth {
            "smooth".to_string()
        } else {
            format!("{:.3}", c.class.target.roundness)
        };
        let _ = writeln!(
            o,
            "[{:.1}, {:.1}]  {:>7.3}  {:>7}  {:>10.3}  {:>8.3}  {:>10}  {:>8.3}  {:>12.3}",
            c.class.psi_min,
            c.class.psi_max,
            c.class.weight,
            t.len(),
            c.class.target.sphericity,
            c.achieved.sphericity,
            target_phi,
            c.achieved.roundness,
            t.volume / disjoint
        );
    }
    let missed: Vec<String> = lib
        .classes
        .iter()
        .filter_map(|c| {
            misses(c).map(|m| format!("[{:.1}, {:.1}] ({m})", c.class.psi_min, c.class.psi_max))
        })
        .collect();
    if !missed.is_empty() {
        let _ = writeln!(o, "note: classes {} miss their target by more than 0.02 (the closest a 1–{}-sphere clump gets)", missed.join(", "), p.generator.max_spheres);
    }
    if !p.assumptions.is_empty() {
        let _ = writeln!(o, "\nAssumed values ({}):", p.assumptions.len());
        for a in &p.assumptions {
            let _ = writeln!(o, "  {} = {}: {}", a.key, a.value, a.reason);
        }
    }
    o
}

/// Three panels: cumulative size distributions (model and sample, by number and volume), ψ_S
/// class fractions (asked and achieved), and the class clumps' resting silhouettes.
pub fn plot(
    p: &Powder,
    lib: &ShapeLibrary,
    s: &SampleSummary,
    ds: &[f64],
    path: &Path,
) -> Result<(), String> {
    use plotters::prelude::*;
    figure::init();
    let format = figure::Format::from_path(path)?;
    let size = (1500, 520);
    let res = match format {
        figure::Format::Svg => draw(
            SVGBackend::new(path, size).into_drawing_area(),
            p,
            lib,
            s,
            ds,
        ),
        figure::Format::Png => draw(
            BitMapBackend::new(path, size).into_drawing_area(),
            p,
            lib,
            s,
            ds,
        ),
    };
    res.map_err(|e| format!("{}: cannot draw the figure: {e}", path.display()))
}

fn draw<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    p: &Powder,
    lib: &ShapeLibrary,
    s: &SampleSummary,
    ds: &[f64],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| format!("{x:?}");
    root.fill(&WHITE).map_err(e)?;
    let panels = root.split_evenly((1, 3));
    let font = figure::FONT_FAMILY;
    // (a) cumulative size distributions
    let (lo, hi) = p.size.range();
    {
        let mut chart = ChartBuilder::on(&panels[0])
            .caption(
                format!("{}: cumulative size distribution", p.name),
                (font, 20),
            )
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..hi * 1e6 * 1.05, 0.0..1.0)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("volume-equivalent diameter (µm)")
            .y_desc("cumulative fraction (–)")
            .label_style((font, 13))
            .x_labels(8)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(e)?;
        let mut sorted = ds.to_vec();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let total_v: f64 = sorted.iter().map(|d| d * d * d).sum();
        for (i, basis, label) in [
            (0usize, Basis::Number, "by number"),
            (1, Basis::Volume, "by volume"),
        ] {
            let c = figure::colour(i);
            let grid: Vec<(f64, f64)> = (0..=200)
                .map(|k| {
                    let d = lo * (hi / lo).powf(k as f64 / 200.0);
                    (d * 1e6, p.size.cdf(d, basis))
                })
                .collect();
            chart
                .draw_series(LineSeries::new(grid, c.stroke_width(2)))
                .map_err(e)?
                .label(format!("model {label}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            // sample: every k-th point of the empirical CDF
            let step = (sorted.len() / 60).max(1);
            let mut acc_v = 0.0;
            let mut pts = Vec::new();
            for (j, d) in sorted.iter().enumerate() {
                acc_v += d * d * d;
                if j % step == 0 {
                    let f = if basis == Basis::Number {
                        (j + 1) as f64 / sorted.len() as f64
                    } else {
                        acc_v / total_v
                    };
                    pts.push((d * 1e6, f));
                }
            }
            chart
                .draw_series(pts.into_iter().map(|pt| Circle::new(pt, 3, c.filled())))
                .map_err(e)?
                .label(format!("sample {label}"))
                .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((font, 13))
            .draw()
            .map_err(e)?;
    }
    // (b) ψ_S class fractions
    {
        let n = s.count.max(1) as f64;
        let asked: Vec<f64> = {
            let mut a = [0.0; 10];
            for c in &p.shape.classes {
                a[class_index(c.target.sphericity)] += c.weight;
            }
            a.to_vec()
        };
        let got: Vec<f64> = s.psi_class_counts.iter().map(|&c| c as f64 / n).collect();
        let ymax = asked
            .iter()
            .chain(got.iter())
            .fold(0.0f64, |m, v| m.max(*v))
            * 1.15
            + 0.01;
        let mut chart = ChartBuilder::on(&panels[1])
            .caption(
                format!("ψ_S classes (elongated {:.2})", s.elongated_fraction),
                (font, 20),
            )
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(52)
            .build_cartesian_2d(0.3..1.0, 0.0..ymax)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("sphericity ψ_S (–)")
            .y_desc("number fraction (–)")
            .label_style((font, 13))
            .draw()
            .map_err(e)?;
        for (i, (values, label, shift)) in [
            (&asked, "shape distribution", 0.01),
            (&got, "sample (achieved ψ_S)", 0.05),
        ]
        .into_iter()
        .enumerate()
        {
            let c = figure::colour(i);
            chart
                .draw_series((0..10).filter(|&k| values[k] > 0.0).map(|k| {
                    let x = k as f64 * CLASS_WIDTH + shift;
                    Rectangle::new([(x, 0.0), (x + 0.04, values[k])], c.filled())
                }))
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((font, 13))
            .draw()
            .map_err(e)?;
    }
    // (c) class clumps, resting silhouettes side by side
    {
        let k = lib.classes.len().max(1);
        let cols = k.min(3);
        let rows = k.div_ceil(cols);
        let cell = 1.7;
        // equal scales on both axes: circles must stay round
        let (pw, ph) = panels[2].dim_in_pixel();
        let (w_px, h_px) = ((pw as f64 - 24.0).max(1.0), (ph as f64 - 54.0).max(1.0));
        let width = cell * cols as f64;
        let height = (width * h_px / w_px).max(cell * rows as f64);
        let width = height * w_px / h_px;
        let mut chart = ChartBuilder::on(&panels[2])
            .caption("class clumps (resting view): ψ_S / φ_R", (font, 20))
            .margin(12)
            .build_cartesian_2d(0.0..width, -height..0.0)
            .map_err(e)?;
        let x0 = 0.5 * (width - cell * cols as f64);
        for (i, c) in lib.classes.iter().enumerate() {
            let (cx, cy) = (
                x0 + (i % cols) as f64 * cell + 0.5 * cell,
                -((i / cols) as f64 * cell + 0.55 * cell),
            );
            let colour = figure::colour(i % 7);
            for sp in &c.template.spheres {
                let pts: Vec<(f64, f64)> = (0..64)
                    .map(|j| {
                        let a = std::f64::consts::TAU * j as f64 / 64.0;
                        (
                            cx + sp.centre[0] + sp.radius * a.cos(),
                            cy + sp.centre[1] + sp.radius * a.sin(),
                        )
                    })
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(pts, colour.mix(0.6).filled())))
                    .map_err(e)?;
            }
            let label = format!(
                "{:.2} / {:.2} ({})",
                c.achieved.sphericity,
                c.achieved.roundness,
                c.template.len()
            );
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (cx - 0.42 * cell, cy + 0.5 * cell),
                    (font, 13),
                )))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}
