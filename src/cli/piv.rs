//! `tribospread piv`: particle image velocimetry of frame pairs or sequences.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use ::piv::correlate::{piv_pair, GridOrigin, Normalisation, PivSettings};
use ::piv::field::VectorField;
use ::piv::image_io::{expand_sequence, read_image, Calibration, Image};
use ::piv::multipass::piv_multipass_with;
use ::piv::plot::{draw, Picture};
use ::piv::regime::{classify, RegimeMap, RegimeSettings};
use ::piv::render::ParticleTable;
use ::piv::truth::{self, Agreement, ReferenceField, RenderedCamera};
use ::piv::validate::{replace_outliers, validate, Mask, ValidationSettings, Validity};
use ::piv::SubpixelMethod;

use super::{CliError, CliResult};

/// Process PIV frames: FFT cross-correlation, sub-pixel peaks, validation, regimes.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:\n  tribospread piv a.png b.png --json\n  \
tribospread piv --sequence 'frames/*.png' --um-per-px 5 --dt 1e-4 --out piv-out --average\n  \
tribospread piv a.bmp b.bmp --window 32 --overlap 16 --search 64 --passes 3 --deform --regimes --out out\n  \
tribospread piv --sequence 'frames/*.png' --calibration frames/camera.toml --compare-sim frames --passes 3 --deform --average\n\n\
Coordinates: x, y are window centres in px, origin at the frame's top-left corner, y downward;\n\
u, v are px/frame (v positive downward) unless --um-per-px and/or --dt are given (then m/s,\n\
m/frame or px/s). --overlap is in px of the interrogation window: grid step = window - overlap.")]
pub struct Args {
    /// First frame of a pair.
    pub frame_a: Option<PathBuf>,
    /// Second frame of a pair.
    pub frame_b: Option<PathBuf>,
    /// Numbered sequence instead of a pair, e.g. 'DIR/*.png' (natural order).
    #[arg(long)]
    pub sequence: Option<String>,
    /// Pairs of a sequence: `sequential` (1+2, 2+3, ...) or `pairwise` (1+2, 3+4, ...).
    #[arg(long, default_value = "sequential")]
    pub pairing: String,
    /// Interrogation window [px] (even).
    #[arg(long, default_value_t = 32)]
    pub window: usize,
    /// Overlap of neighbouring windows [px]; grid step = window - overlap.
    #[arg(long, default_value_t = 16)]
    pub overlap: usize,
    /// Search area in frame B [px] (even, >= window; default = window).
    #[arg(long)]
    pub search: Option<usize>,
    /// Passes: 1 = single pass; N >= 2 = a first pass with doubled window, then N-1 passes at
    /// --window, each shifted by the previous (validated) field.
    #[arg(long, default_value_t = 1)]
    pub passes: usize,
    /// Deform the windows by the predictor in passes after the first (instead of shifting).
    #[arg(long)]
    pub deform: bool,
    /// Window pre-processing: raw, zero-mean or coefficient (normalised correlation).
    #[arg(long, default_value = "zero-mean")]
    pub normalisation: String,
    /// Sub-pixel peak fit: gaussian, parabolic or centroid.
    #[arg(long, default_value = "gaussian")]
    pub subpixel: String,
    /// OpenPIV's extended_search_area_piv grid: step = search - overlap, windows from the top-left
    /// pixel, raw grey values unless --normalisation coefficient.
    #[arg(long)]
    pub openpiv: bool,
    /// Image scale [um/px].
    #[arg(long)]
    pub um_per_px: Option<f64>,
    /// Time between the frames of a pair [s].
    #[arg(long)]
    pub dt: Option<f64>,
    /// Calibration TOML with `um_per_px` and/or `dt_s` (flags take precedence).
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    /// Mask: image (non-zero = ignore) or TOML with [[rect]] / [[polygon]] in px.
    #[arg(long)]
    pub mask: Option<PathBuf>,
    /// Mask windows whose frame-A grey-value standard deviation (over a window-sized box) is
    /// below this many grey levels: empty background (0 = off; rendered frames: 5).
    #[arg(long, default_value_t = 0.0)]
    pub min_contrast: f64,
    /// Minimum peak-to-peak signal-to-noise ratio (0 = no test).
    #[arg(long, default_value_t = 1.2)]
    pub s2n_threshold: f64,
    /// Normalised median test threshold r* (0 = no test).
    #[arg(long, default_value_t = 2.0)]
    pub median_threshold: f64,
    /// Normalised median test noise level epsilon [px/frame].
    #[arg(long, default_value_t = 0.1)]
    pub median_eps: f64,
    /// Global range of u, `MIN,MAX` [px/frame].
    #[arg(long, allow_hyphen_values = true)]
    pub range_u: Option<String>,
    /// Global range of v, `MIN,MAX` [px/frame].
    #[arg(long, allow_hyphen_values = true)]
    pub range_v: Option<String>,
    /// Keep invalid vectors as measured instead of replacing them by the local mean.
    #[arg(long)]
    pub no_replace: bool,
    /// Time-average the fields of a sequence (written to --out and summarised).
    #[arg(long)]
    pub average: bool,
    /// Classify alignment / rotation / deposition (x = image x, z = up).
    #[arg(long)]
    pub regimes: bool,
    /// Direction the blade moves in the image: +1 (rightward) or -1 (leftward).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub blade_direction: f64,
    /// One JSON object per frame pair on stdout (one line each).
    #[arg(long)]
    pub json: bool,
    /// Directory for CSV/JSON fields and PNG pictures (quiver, speed, regimes).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Compare with the simulation: the folder `tribospread spread --render-frames` wrote
    /// (camera.toml, and frame_NNNNN.csv beside each frame); needs a calibration in m/s.
    #[arg(long)]
    pub compare_sim: Option<PathBuf>,
    /// Windows with less than this fraction of pixels showing particles are not compared.
    #[arg(long, default_value_t = 0.5)]
    pub compare_min_coverage: f64,
}

fn parse_range(flag: &str, s: &Option<String>) -> Result<Option<(f64, f64)>, CliError> {
    let Some(s) = s else { return Ok(None) };
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || {
        CliError::input(format!(
            "--{flag} {s}: expected MIN,MAX (two numbers, MIN < MAX)"
        ))
    };
    if parts.len() != 2 {
        return Err(bad());
    }
    let lo: f64 = parts[0].parse().map_err(|_| bad())?;
    let hi: f64 = parts[1].parse().map_err(|_| bad())?;
    if !(lo < hi) {
        return Err(bad());
    }
    Ok(Some((lo, hi)))
}

struct Plan {
    passes: Vec<PivSettings>,
    validation: ValidationSettings,
    calibration: Calibration,
    overlap: usize,
}

fn plan(a: &Args) -> Result<Plan, CliError> {
    let normalisation: Normalisation = a
        .normalisation
        .parse()
        .map_err(|e: String| CliError::input(format!("--normalisation: {e}")))?;
    let subpixel: SubpixelMethod = a
        .subpixel
        .parse()
        .map_err(|e: String| CliError::input(format!("--subpixel: {e}")))?;
    let search = a.search.unwrap_or(a.window);
    if a.overlap >= a.window {
        return Err(CliError::input(format!(
            "--overlap {}: must be smaller than --window {}",
            a.overlap, a.window
        )));
    }
    if a.passes == 0 || a.passes > 6 {
        return Err(CliError::input(format!(
            "--passes {}: must be 1 to 6",
            a.passes
        )));
    }
    let base = if a.openpiv {
        PivSettings {
            normalisation: if normalisation == Normalisation::Coefficient {
                normalisation
            } else {
                Normalisation::Raw
            },
            subpixel,
            ..PivSettings::openpiv(a.window, a.overlap, search, false)
        }
    } else {
        PivSettings {
            normalisation,
            subpixel,
            ..PivSettings::new(a.window, a.overlap, search)
        }
    };
    let mut passes = Vec::new();
    if a.passes > 1 {
        let w = 2 * a.window;
        passes.push(PivSettings {
            window: w,
            search: w.max(search),
            step: 2 * base.step,
            origin: GridOrigin::Centred,
            ..base
        });
        for _ in 1..a.passes {
            passes.push(PivSettings {
                search: a.window,
                origin: GridOrigin::Centred,
                ..base
            });
        }
    } else {
        passes.push(base);
    }
    let mut calibration = match &a.calibration {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| CliError::input(format!("{}: cannot read: {e}", p.display())))?;
            Calibration::from_toml_str(&text, &p.display().to_string())
                .map_err(|e| CliError::input(e.to_string()))?
        }
        None => Calibration::default(),
    };
    if let Some(x) = a.um_per_px {
        calibration.m_per_px = Some(x * 1e-6);
    }
    if let Some(dt) = a.dt {
        calibration.dt_s = Some(dt);
    }
    calibration
        .check("--um-per-px/--dt")
        .map_err(|e| CliError::input(e.to_string()))?;
    for (flag, v) in [
        ("min-contrast", a.min_contrast),
        ("s2n-threshold", a.s2n_threshold),
        ("median-threshold", a.median_threshold),
        ("median-eps", a.median_eps),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(CliError::input(format!(
                "--{flag} {v}: must be a number >= 0"
            )));
        }
    }
    if !(a.blade_direction == 1.0 || a.blade_direction == -1.0) {
        return Err(CliError::input(format!(
            "--blade-direction {}: must be 1 or -1",
            a.blade_direction
        )));
    }
    let validation = ValidationSettings {
        s2n_threshold: (a.s2n_threshold > 0.0).then_some(a.s2n_threshold),
        u_range: parse_range("range-u", &a.range_u)?,
        v_range: parse_range("range-v", &a.range_v)?,
        median: (a.median_threshold > 0.0).then_some((a.median_eps, a.median_threshold)),
        median_size: 1,
        median_includes_centre: false,
    };
    Ok(Plan {
        passes,
        validation,
        calibration,
        overlap: a.overlap,
    })
}

fn frame_pairs(a: &Args) -> Result<Vec<(PathBuf, PathBuf)>, CliError> {
    match (&a.sequence, &a.frame_a, &a.frame_b) {
        (Some(pattern), None, None) => {
            let files =
                expand_sequence(pattern).map_err(|e| CliError::input(format!("--sequence {e}")))?;
            if files.len() < 2 {
                return Err(CliError::input(format!(
                    "--sequence {pattern}: needs at least 2 frames, found {}",
                    files.len()
                )));
            }
            match a.pairing.as_str() {
                "sequential" => Ok(files
                    .windows(2)
                    .map(|w| (w[0].clone(), w[1].clone()))
                    .collect()),
                "pairwise" => Ok(files
                    .chunks_exact(2)
                    .map(|w| (w[0].clone(), w[1].clone()))
                    .collect()),
                other => Err(CliError::input(format!(
                    "--pairing {other}: expected sequential or pairwise"
                ))),
            }
        }
        (None, Some(fa), Some(fb)) => Ok(vec![(fa.clone(), fb.clone())]),
        (Some(_), _, _) => Err(CliError::input(
            "give either FRAME_A FRAME_B or --sequence, not both",
        )),
        _ => Err(CliError::input(
            "give two frames FRAME_A FRAME_B, or --sequence 'DIR/*.png'",
        )),
    }
}

fn load(path: &Path) -> Result<Image, CliError> {
    read_image(path).map_err(|e| CliError::input(e.to_string()))
}

struct PairResult {
    a: PathBuf,
    b: PathBuf,
    field: VectorField,
    counts: Validity,
    regimes: Option<RegimeMap>,
    comparison: Option<Comparison>,
}

/// The field of a pair against the simulator's particle velocities.
struct Comparison {
    reference: ReferenceField,
    agreement: Agreement,
    matched: Option<(usize, usize)>,
}

/// The simulation's side of `--compare-sim`: camera and the particle table of each frame.
struct SimFrames {
    dir: PathBuf,
    camera: RenderedCamera,
    min_coverage: f64,
}

impl SimFrames {
    fn open(a: &Args, unit: &str) -> Result<Option<SimFrames>, CliError> {
        let Some(dir) = &a.compare_sim else {
            return Ok(None);
        };
        if unit != "m/s" {
            return Err(CliError::input(format!(
                "--compare-sim {}: needs the PIV field in m/s; give --calibration {}/camera.toml \
                 (or --um-per-px and --dt)",
                dir.display(),
                dir.display()
            )));
        }
        let c = a.compare_min_coverage;
        if !(c.is_finite() && (0.0..=1.0).contains(&c)) {
            return Err(CliError::input(format!(
                "--compare-min-coverage {c}: must be in [0, 1]"
            )));
        }
        let camera = RenderedCamera::read(&dir.join("camera.toml"))
            .map_err(|e| CliError::input(e.to_string()))?;
        Ok(Some(SimFrames {
            dir: dir.clone(),
            camera,
            min_coverage: c,
        }))
    }

    /// The particle table of a frame: `DIR/<frame stem>.csv`.
    fn table(&self, frame: &Path) -> Result<ParticleTable, CliError> {
        let stem = frame.file_stem().unwrap_or_default();
        let p = self.dir.join(format!("{}.csv", stem.to_string_lossy()));
        ParticleTable::read(&p).map_err(|e| CliError::input(format!("--compare-sim: {e}")))
    }

    fn compare(
        &self,
        pa: &Path,
        pb: &Path,
        field: &VectorField,
        scale: f64,
        frame_size: (usize, usize),
    ) -> Result<Comparison, CliError> {
        let cam = &self.camera.camera;
        if (cam.width, cam.height) != frame_size {
            return Err(CliError::input(format!(
                "{}: frame is {}x{} px but {}/camera.toml describes {}x{} px",
                pa.display(),
                frame_size.0,
                frame_size.1,
                self.dir.display(),
                cam.width,
                cam.height
            )));
        }
        let (ta, tb) = (self.table(pa)?, self.table(pb)?);
        let err = |e: ::piv::PivError| CliError::input(format!("--compare-sim: {e}"));
        let reference = truth::reference_field(
            &ta,
            Some(&tb),
            &self.camera,
            &field.x,
            &field.y,
            field.window,
        )
        .map_err(err)?;
        let (_, _, m) = truth::midpoint_velocities(&ta, Some(&tb), self.camera.dt_s);
        let agreement = truth::compare(field, scale, &reference, self.min_coverage).map_err(err)?;
        Ok(Comparison {
            reference,
            agreement,
            matched: Some((m, ta.len())),
        })
    }
}

fn comparison_json(c: &Comparison) -> Value {
    let mut o = serde_json::to_value(c.agreement).unwrap_or(Value::Null);
    if let Value::Object(m) = &mut o {
        for v in m.values_mut() {
            if v.as_f64().is_some_and(|x| !x.is_finite()) {
                *v = Value::Null;
            }
        }
        m.insert(
            "reference".into(),
            json!("pixel-weighted mean velocity of the visible simulated particles per window, lab frame, v downward"),
        );
        if let Some((matched, n)) = c.matched {
            m.insert("particles_matched".into(), json!(matched));
            m.insert("particles".into(), json!(n));
        }
    }
    o
}

fn comparison_line(c: &Comparison) -> String {
    let a = &c.agreement;
    format!(
        "  vs simulation ({} windows with >= {:.0} % particle cover): valid {} ({:.1} %), \
         RMS du {:.2} mm/s, dv {:.2} mm/s, median du {:.2}, dv {:.2} mm/s, \
         correlation u {:.3}, v {:.3}, gain {:.3} (sim RMS u {:.2}, v {:.2} mm/s)\n",
        a.covered,
        100.0 * a.min_coverage,
        a.valid,
        100.0 * a.valid_fraction,
        a.rms_du_mm_s,
        a.rms_dv_mm_s,
        a.median_du_mm_s,
        a.median_dv_mm_s,
        a.correlation_u,
        a.correlation_v,
        a.gain,
        a.rms_u_sim_mm_s,
        a.rms_v_sim_mm_s
    )
}

fn process(
    a_img: &Image,
    b_img: &Image,
    plan: &Plan,
    mask: Option<&Mask>,
    replace: bool,
    deform: bool,
) -> Result<(VectorField, Validity), CliError> {
    let err = |e: ::piv::PivError| CliError::input(e.to_string());
    let mut field = if plan.passes.len() == 1 {
        piv_pair(a_img, b_img, &plan.passes[0], mask).map_err(err)?
    } else {
        piv_multipass_with(a_img, b_img, &plan.passes, mask, &plan.validation, deform)
            .map_err(err)?
    };
    let counts = validate(&mut field, &plan.validation);
    if replace {
        replace_outliers(&mut field, 10, 1e-3, 2);
    }
    Ok((field, counts))
}

fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn field_json(r: &PairResult, plan: &Plan, unit: &str, scale: f64) -> Value {
    let f = &r.field;
    let last = plan
        .passes
        .last()
        .copied()
        .unwrap_or_else(|| PivSettings::new(32, 16, 32));
    let mut vectors = Vec::with_capacity(f.len());
    for i in 0..f.rows {
        for j in 0..f.cols {
            let k = i * f.cols + j;
            vectors.push(json!({
                "x": f.x[j], "y": f.y[i],
                "u": num(f.u[k] * scale), "v": num(f.v[k] * scale),
                "s2n": num(f.s2n[k]), "valid": f.is_valid(k),
            }));
        }
    }
    let (mu, mv) = f.median_uv();
    let mut o = json!({
        "frame_a": r.a.display().to_string(),
        "frame_b": r.b.display().to_string(),
        "window": last.window,
        "overlap": plan.overlap,
        "search": last.search,
        "step": last.step,
        "passes": plan.passes.len(),
        "units": {"x": "px", "y": "px", "u": unit, "v": unit, "s2n": "1"},
        "grid": {"rows": f.rows, "cols": f.cols},
        "counts": r.counts,
        "median_u": num(mu * scale),
        "median_v": num(mv * scale),
        "vectors": vectors,
    });
    if let Some(c) = &r.comparison {
        o["comparison"] = comparison_json(c);
    }
    if let Some(m) = &r.regimes {
        o["regimes"] = json!({
            "fractions": m.fractions, "dominant": m.dominant, "determined": m.determined,
            "mean_vx_removed": num(m.mean_vx_removed), "mean_vx_removed_unit": unit,
            "settings": m.settings,
        });
    }
    o
}

fn write_outputs(
    dir: &Path,
    stem: &str,
    r: &PairResult,
    frame: Option<&Image>,
    json_obj: &Value,
    unit: &str,
    scale: f64,
) -> Result<(), CliError> {
    let write = |name: String, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| CliError::io(p.display(), e))
    };
    write(format!("{stem}.csv"), r.field.to_csv(scale, unit))?;
    if let Some(c) = &r.comparison {
        write(
            format!("{stem}_vs_sim.csv"),
            truth::comparison_csv(&r.field, scale, &c.reference),
        )?;
    }
    write(
        format!("{stem}.json"),
        serde_json::to_string_pretty(json_obj).unwrap_or_default(),
    )?;
    let err = |e: ::piv::PivError| CliError::input(e.to_string());
    draw(
        &dir.join(format!("{stem}_quiver.png")),
        &Picture::Quiver {
            frame,
            field: &r.field,
            unit,
            scale,
        },
        900,
    )
    .map_err(err)?;
    draw(
        &dir.join(format!("{stem}_speed.png")),
        &Picture::Speed {
            field: &r.field,
            unit,
            scale,
        },
        900,
    )
    .map_err(err)?;
    // The paper's "fast Lagrangian" modified displacement: the mean u of the valid vectors
    // removed (its Figs. 4d-f, 6d-f).
    let mut modified = r.field.clone();
    let valid_u: Vec<f64> = (0..modified.len())
        .filter(|&k| modified.is_valid(k) && modified.u[k].is_finite())
        .map(|k| modified.u[k])
        .collect();
    if !valid_u.is_empty() {
        let mean = valid_u.iter().sum::<f64>() / valid_u.len() as f64;
        modified.u.iter_mut().for_each(|u| *u -= mean);
    }
    draw(
        &dir.join(format!("{stem}_modified.png")),
        &Picture::Quiver {
            frame,
            field: &modified,
            unit,
            scale,
        },
        900,
    )
    .map_err(err)?;
    if let Some(c) = &r.comparison {
        let rf = &c.reference;
        let to_px = |x: &f64| x / scale;
        let (su, sv): (Vec<f64>, Vec<f64>) = (
            rf.u.iter().map(to_px).collect(),
            rf.v.iter().map(to_px).collect(),
        );
        let compared: Vec<bool> = (0..rf.u.len())
            .map(|k| rf.coverage[k] >= c.agreement.min_coverage && rf.u[k].is_finite())
            .collect();
        draw(
            &dir.join(format!("{stem}_vs_sim.png")),
            &Picture::VersusSim {
                frame,
                field: &r.field,
                sim_u: &su,
                sim_v: &sv,
                compared: &compared,
                unit,
                scale,
            },
            900,
        )
        .map_err(err)?;
    }
    if let Some(m) = &r.regimes {
        draw(
            &dir.join(format!("{stem}_regimes.png")),
            &Picture::Regimes {
                field: &r.field,
                map: m,
            },
            900,
        )
        .map_err(err)?;
    }
    Ok(())
}

/// Runs `piv`.
pub fn run(a: Args) -> CliResult {
    let plan = plan(&a)?;
    let pairs = frame_pairs(&a)?;
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| CliError::io(dir.display(), e))?;
    }
    let (scale, unit) = plan.calibration.velocity_scale();
    let regime_settings = RegimeSettings {
        blade_direction: a.blade_direction,
        ..Default::default()
    };
    let sim = SimFrames::open(&a, unit)?;
    let mut references = Vec::new();
    let mut mask: Option<Mask> = None;
    let mut fields = Vec::new();
    let mut stdout = String::new();
    for (n, (pa, pb)) in pairs.iter().enumerate() {
        let (ia, ib) = (load(pa)?, load(pb)?);
        if (ia.width, ia.height) != (ib.width, ib.height) {
            return Err(CliError::input(format!(
                "{}: frame is {}x{} px but {} is {}x{} px",
                pb.display(),
                ib.width,
                ib.height,
                pa.display(),
                ia.width,
                ia.height
            )));
        }
        if let (None, Some(mp)) = (&mask, &a.mask) {
            mask = Some(
                Mask::read(mp, ia.width, ia.height).map_err(|e| CliError::input(e.to_string()))?,
            );
        }
        let contrast_mask;
        let pair_mask = if a.min_contrast > 0.0 {
            let window = plan.passes.last().map_or(a.window, |p| p.window);
            let mut m = Mask::low_contrast(&ia, window, a.min_contrast);
            if let Some(user) = &mask {
                m.union(user);
            }
            contrast_mask = m;
            Some(&contrast_mask)
        } else {
            mask.as_ref()
        };
        let (field, counts) = process(&ia, &ib, &plan, pair_mask, !a.no_replace, a.deform)
            .map_err(|e| CliError::input(format!("{}: {e}", pa.display())))?;
        let regimes = if a.regimes {
            Some(
                classify(&field.to_velocity_grid(&plan.calibration), &regime_settings)
                    .map_err(|e| CliError::input(e.to_string()))?,
            )
        } else {
            None
        };
        let comparison = match &sim {
            Some(sf) => Some(sf.compare(pa, pb, &field, scale, (ia.width, ia.height))?),
            None => None,
        };
        let r = PairResult {
            a: pa.clone(),
            b: pb.clone(),
            field,
            counts,
            regimes,
            comparison,
        };
        let obj = field_json(&r, &plan, unit, scale);
        if a.json {
            stdout.push_str(&serde_json::to_string(&obj).unwrap_or_default());
            stdout.push('\n');
        } else {
            let (mu, mv) = r.field.median_uv();
            stdout.push_str(&format!(
                "{} -> {}: {}x{} vectors, valid {} (s2n {}, median {}, range {}, nan {}, masked {}), median u {:.4} {unit}, v {:.4} {unit}\n",
                pa.display(), pb.display(), r.field.rows, r.field.cols, counts.valid, counts.s2n, counts.median, counts.global, counts.nan, counts.masked, mu * scale, mv * scale
            ));
            if let Some(m) = &r.regimes {
                stdout.push_str(&format!(
                    "  regimes: alignment {:.1} %, rotation {:.1} %, deposition {:.1} % of {} determined; dominant {:?}\n",
                    100.0 * m.fractions.alignment, 100.0 * m.fractions.rotation, 100.0 * m.fractions.deposition, m.determined, m.dominant
                ));
            }
            if let Some(c) = &r.comparison {
                stdout.push_str(&comparison_line(c));
            }
        }
        if let Some(dir) = &a.out {
            write_outputs(
                dir,
                &format!("pair{:04}", n + 1),
                &r,
                Some(&ia),
                &obj,
                unit,
                scale,
            )?;
        }
        fields.push(r.field);
        if let Some(c) = r.comparison {
            references.push(c.reference);
        }
    }
    if a.average && fields.len() > 1 {
        let avg = VectorField::time_average(&fields).ok_or_else(|| {
            CliError::input("fields of the sequence differ in grid; cannot average")
        })?;
        let counts = Validity {
            valid: avg.valid_count(),
            ..Default::default()
        };
        let regimes = if a.regimes {
            classify(&avg.to_velocity_grid(&plan.calibration), &regime_settings).ok()
        } else {
            None
        };
        let comparison = match &sim {
            Some(sf) => {
                let reference = ReferenceField::time_average(&references, sf.min_coverage)
                    .ok_or_else(|| CliError::input("--compare-sim: reference grids differ"))?;
                let agreement = truth::compare(&avg, scale, &reference, sf.min_coverage)
                    .map_err(|e| CliError::input(format!("--compare-sim: {e}")))?;
                Some(Comparison {
                    reference,
                    agreement,
                    matched: None,
                })
            }
            None => None,
        };
        let r = PairResult {
            a: PathBuf::from("average"),
            b: PathBuf::from(format!("{} pairs", fields.len())),
            field: avg,
            counts,
            regimes,
            comparison,
        };
        let mut obj = field_json(&r, &plan, unit, scale);
        obj["average_of_pairs"] = json!(fields.len());
        let (mu, mv) = r.field.median_uv();
        if a.json {
            stdout.push_str(&serde_json::to_string(&obj).unwrap_or_default());
            stdout.push('\n');
        } else {
            stdout.push_str(&format!(
                "average of {} pairs: valid {}, median u {:.4} {unit}, v {:.4} {unit}\n",
                fields.len(),
                counts.valid,
                mu * scale,
                mv * scale
            ));
            if let Some(c) = &r.comparison {
                stdout.push_str(&comparison_line(c));
            }
        }
        if let Some(dir) = &a.out {
            write_outputs(dir, "average", &r, None, &obj, unit, scale)?;
        }
    }
    use std::io::Write;
    std::io::stdout()
        .write_all(stdout.as_bytes())
        .map_err(|e| CliError::io("stdout", e))?;
    Ok(0)
}
