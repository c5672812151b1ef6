//! `tribospread charge`: the oxide-film model's charging parameters for a powder, from an
//! impedance fit's JSON (`tribospread fit --json`) or from given film values.

use std::io::Write;
use std::path::PathBuf;

use serde_json::{json, Value};
use tribospread::oxide::{self, sig, LawKind, Powder};

use super::cohesion::{diameters_m, psd_diameters};
use super::{CliError, CliResult};

/// Derive per-contact charging parameters (film resistance, leak time, retained charge).
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  tribospread fit ga.csv --json > ga_fit.json && tribospread charge ga_fit.json\n  \
tribospread charge --tau 3.28e-6 --r-oxide 90152.7 --thickness 18.9\n  \
tribospread charge --powder prep --json"
)]
pub struct Args {
    /// JSON written by `tribospread fit --json` (one object per spectrum).
    pub fit: Option<PathBuf>,
    /// Film relaxation time τ (s), instead of a fit file.
    #[arg(long, allow_negative_numbers = true)]
    pub tau: Option<f64>,
    /// Oxide film resistance R_o (Ω), instead of a fit file.
    #[arg(long = "r-oxide", allow_negative_numbers = true)]
    pub r_oxide: Option<f64>,
    /// Film capacitance C (F); default τ/R_o.
    #[arg(long, allow_negative_numbers = true)]
    pub capacitance: Option<f64>,
    /// Metal resistance R_m (Ω); default the powder's.
    #[arg(long = "r-metal", allow_negative_numbers = true)]
    pub r_metal: Option<f64>,
    /// Oxide thickness (nm); default the powder's.
    #[arg(long, allow_negative_numbers = true)]
    pub thickness: Option<f64>,
    /// DC resistivity of the powder bed (Ω·m); default the powder's. It sets the per-contact
    /// film resistance ρ/D and leak time π ε0 ρ; `--thickness` alone does not change them (the
    /// thickness-law prediction at that thickness is printed beside them).
    #[arg(long = "dc-resistivity", allow_negative_numbers = true)]
    pub dc_resistivity: Option<f64>,
    /// Powder for DC resistivity, size, material and assumed constants: `ga`, `prep` or a TOML file.
    #[arg(long, default_value = "ga")]
    pub powder: String,
    /// Particle diameters in µm, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "25,50,100,180",
        allow_negative_numbers = true
    )]
    pub diameters: Vec<f64>,
    /// Fit the thickness laws over the powders of this TOML file (two or more tables in the
    /// format of data/oxide.toml) instead of the GA and PREP presets.
    #[arg(long = "law-powders")]
    pub law_powders: Option<PathBuf>,
    /// Use the D10, D50, D90 (volume basis) of a size distribution instead of --diameters:
    /// `ga`, `prep` (data/powders/) or a powder file in that format.
    #[arg(long)]
    pub psd: Option<String>,
    /// Print JSON (one object per fit) instead of text.
    #[arg(long)]
    pub json: bool,
}

fn positive(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "{flag}: must be a finite number > 0, got {v}"
        )))
    }
}

fn measured(value: f64, source: &str) -> oxide::Measured {
    oxide::Measured::given(value, source)
}

pub fn run(args: Args) -> CliResult {
    let (base, plate) = oxide::resolve_powder(&args.powder).map_err(CliError::input)?;
    let ds = match &args.psd {
        Some(psd) => psd_diameters(psd)?,
        None => diameters_m(&args.diameters)?,
    };
    let given = args.tau.is_some() || args.r_oxide.is_some() || args.capacitance.is_some();
    let mut powders: Vec<(String, Powder)> = Vec::new();
    if let Some(path) = &args.fit {
        if given {
            return Err(CliError::input(
                "give an impedance fit file or --tau/--r-oxide/--capacitance, not both",
            ));
        }
        let text = std::fs::read_to_string(path).map_err(|e| {
            CliError::input(format!("{}: cannot read fit file: {e}", path.display()))
        })?;
        let fits =
            oxide::parse_fit_json(&text, &path.display().to_string()).map_err(CliError::input)?;
        for f in fits {
            powders.push((
                format!(
                    "impedance fit of {}",
                    if f.file.is_empty() {
                        path.display().to_string()
                    } else {
                        f.file.clone()
                    }
                ),
                base.with_fit(&f),
            ));
        }
    } else if given {
        let tau = args
            .tau
            .ok_or_else(|| CliError::input("--tau: missing (needed with --r-oxide)"))?;
        let r_o = args
            .r_oxide
            .ok_or_else(|| CliError::input("--r-oxide: missing (needed with --tau)"))?;
        let tau = positive("--tau", tau)?;
        let r_o = positive("--r-oxide", r_o)?;
        let c = match args.capacitance {
            Some(c) => positive("--capacitance", c)?,
            None => tau / r_o,
        };
        let mut p = base.clone();
        p.tau_s = measured(tau, "--tau");
        p.r_o_ohm = measured(r_o, "--r-oxide");
        p.capacitance_f = measured(
            c,
            if args.capacitance.is_some() {
                "--capacitance"
            } else {
                "tau / R_o"
            },
        );
        powders.push(("given film values".to_string(), p));
    } else {
        powders.push((format!("preset {}", base.key), base.clone()));
    }
    for (_, p) in powders.iter_mut() {
        if let Some(rm) = args.r_metal {
            p.r_m_ohm = measured(positive("--r-metal", rm)?, "--r-metal");
        }
        if let Some(rho) = args.dc_resistivity {
            p.dc_resistivity_ohm_m =
                measured(positive("--dc-resistivity", rho)?, "--dc-resistivity");
        }
        if let Some(t) = args.thickness {
            let t = positive("--thickness", t)?;
            p.oxide_thickness_m = measured(t * 1e-9, "--thickness");
        }
    }
    let (presets, _) = oxide::presets();
    let law_set = match &args.law_powders {
        Some(path) => super::predict::law_powders(path)?,
        None => presets.clone(),
    };
    let laws = [
        (
            "tau_exponential",
            oxide::fit_thickness_law(&oxide::tau_points(&law_set), LawKind::Exponential),
        ),
        (
            "tau_linear",
            oxide::fit_thickness_law(&oxide::tau_points(&law_set), LawKind::Linear),
        ),
        (
            "dc_resistivity_exponential",
            oxide::fit_thickness_law(&oxide::resistivity_points(&law_set), LawKind::Exponential),
        ),
    ];
    let mut out = std::io::stdout().lock();
    for (source, p) in &powders {
        let mut report = report(source, p, &plate, &ds, &laws);
        // consistency of this powder's inputs against the other preset
        let other_key = if p.key == "prep" { "ga" } else { "prep" };
        if let Some(other) = presets.iter().find(|x| x.key == other_key) {
            report["consistency"] =
                serde_json::to_value(oxide::consistency(p, other)).unwrap_or(Value::Null);
        }
        if args.json {
            writeln!(out, "{report}").map_err(|e| CliError::io("stdout", e))?;
        } else {
            write!(out, "{}", render(&report, p)).map_err(|e| CliError::io("stdout", e))?;
        }
    }
    Ok(0)
}

fn q(x: &oxide::Measured) -> Value {
    json!({"value": x.value, "stderr": x.stderr, "assumed": x.assumed, "source": x.source})
}

fn report(
    source: &str,
    p: &Powder,
    plate: &oxide::Plate,
    ds: &[f64],
    laws: &[(&str, Result<oxide::ThicknessLaw, String>)],
) -> Value {
    let contacts: Vec<Value> = ds
        .iter()
        .map(|&d| {
            let mut v =
                serde_json::to_value(oxide::contact_electrics(p, plate, d)).unwrap_or(Value::Null);
            if let Some(o) = v.as_object_mut() {
                o.insert("diameter_um".into(), json!((d * 1e15).round() / 1e9));
            }
            v
        })
        .collect();
    let d = p.oxide_thickness_m.value;
    let mut law_json = serde_json::Map::new();
    for (name, law) in laws {
        match law {
            Ok(l) => {
                let pr = l.predict(d);
                let unit = if name.starts_with("tau") {
                    "s"
                } else {
                    "ohm_m"
                };
                let mut o = json!({
                    "at_thickness_nm": d * 1e9,
                    (format!("value_{unit}")): pr.value,
                    (format!("low68_{unit}")): pr.low,
                    (format!("high68_{unit}")): pr.high,
                    "fitted_over": l.points,
                    "chi2": l.chi2,
                    "dof": l.dof,
                });
                if !name.starts_with("tau") {
                    let k = std::f64::consts::PI * dem::laws::EPSILON_0;
                    o["contact_leak_time_s"] =
                        json!({"value": k * pr.value, "low68": k * pr.low, "high68": k * pr.high});
                }
                if let Some((lam, s)) = l.decay_length_m() {
                    o["decay_length_nm"] = json!({"value": lam * 1e9, "stderr": s * 1e9});
                }
                if let Some(z) = l.zero_crossing_m() {
                    o["nonpositive_below_nm"] = json!(z * 1e9);
                }
                law_json.insert(name.to_string(), o);
            }
            Err(e) => {
                law_json.insert(name.to_string(), json!({"error": e}));
            }
        }
    }
    json!({
        "powder": p.key,
        "source": source,
        "inputs": {
            "R_m_ohm": q(&p.r_m_ohm),
            "R_o_ohm": q(&p.r_o_ohm),
            "C_F": q(&p.capacitance_f),
            "tau_s": q(&p.tau_s),
            "oxide_thickness_m": q(&p.oxide_thickness_m),
            "dc_resistivity_ohm_m": q(&p.dc_resistivity_ohm_m),
            "oxide_permittivity": q(&p.oxide_permittivity),
        },
        "f_apex_Hz": 1.0 / (2.0 * std::f64::consts::PI * p.tau_s.value),
        "bed": p.bed(),
        "contacts": contacts,
        "dem": {
            "contact_conductance_per_reff_S_per_m": 4.0 / p.dc_resistivity_ohm_m.value,
            "contact_leak_time_s": p.contact_leak_time(),
            "condenser": {
                "efficiency": p.charging_efficiency.value,
                "contact_potential_V": p.contact_potential_v.value,
                "gap_m": p.condenser_gap_m.value,
            },
        },
        "thickness_laws": Value::Object(law_json),
    })
}

fn render(r: &Value, p: &Powder) -> String {
    let f = |v: &Value| v.as_f64().map(sig).unwrap_or_else(|| "-".into());
    let mut s = String::new();
    s.push_str(&format!(
        "Oxide-film charging parameters: {} ({})\n",
        p.name,
        r["source"].as_str().unwrap_or("")
    ));
    s.push_str(&format!(
        "  R_m {} ohm, R_o {} ohm, C {} F, tau {} s, apex {} Hz, oxide {} nm, rho_DC {} ohm m\n",
        sig(p.r_m_ohm.value),
        sig(p.r_o_ohm.value),
        sig(p.capacitance_f.value),
        sig(p.tau_s.value),
        f(&r["f_apex_Hz"]),
        sig(p.oxide_thickness_m.value * 1e9),
        sig(p.dc_resistivity_ohm_m.value)
    ));
    let bed = &r["bed"];
    s.push_str(&format!(
        "  impedance cell (assumed geometry): film bed resistivity {} ohm m (rho_DC is {}x that), bed permittivity {} eps0, film resistivity tau/(eps0 eps_r) {} ohm m\n",
        f(&bed["film_bed_resistivity_ohm_m"]),
        f(&bed["dc_over_impedance_resistivity"]),
        f(&bed["bed_relative_permittivity"]),
        f(&bed["film_resistivity_from_tau_ohm_m"])
    ));
    s.push_str(&format!(
        "  per-contact leak time pi eps0 rho_DC = {} s (tau of the fit: {} s)\n",
        f(&r["dem"]["contact_leak_time_s"]),
        sig(p.tau_s.value)
    ));
    s.push_str(&format!(
        "{:>7} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>10} {:>12} {:>12} {:>12}\n",
        "D_um",
        "C_self_F",
        "R_c_ohm",
        "R_c_imp_ohm",
        "t_leak_s",
        "t_contact_s",
        "q_contact_C",
        "kept",
        "q/m_kept",
        "q/m_sat",
        "q/m_break"
    ));
    for c in r["contacts"].as_array().into_iter().flatten() {
        s.push_str(&format!(
            "{:>7} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11} {:>10} {:>12} {:>12} {:>12}\n",
            f(&c["diameter_um"]),
            f(&c["self_capacitance_F"]),
            f(&c["contact_resistance_ohm"]),
            f(&c["contact_resistance_from_impedance_ohm"]),
            f(&c["leak_time_s"]),
            f(&c["contact_duration_s"]),
            f(&c["charge_per_contact_C"]),
            f(&c["retained_fraction"]),
            f(&c["retained_q_per_m_C_per_kg"]),
            f(&c["saturation_q_per_m_C_per_kg"]),
            f(&c["breakdown_q_per_m_C_per_kg"])
        ));
    }
    s.push_str("  (q/m in C/kg; kept = fraction of the contact charge left after the impact with the grounded plate)\n");
    let laws = &r["thickness_laws"];
    let t = &laws["tau_exponential"];
    if t.get("value_s").is_some() {
        s.push_str(&format!(
            "  tau at {} nm from the thickness laws: exponential {} s (68 %: {}–{}), decay length {} ± {} nm; linear {} s (<= 0 below {} nm)\n",
            f(&t["at_thickness_nm"]),
            f(&t["value_s"]),
            f(&t["low68_s"]),
            f(&t["high68_s"]),
            f(&t["decay_length_nm"]["value"]),
            f(&t["decay_length_nm"]["stderr"]),
            f(&laws["tau_linear"]["value_s"]),
            f(&laws["tau_linear"]["nonpositive_below_nm"])
        ));
    }
    let rl = &laws["dc_resistivity_exponential"];
    if rl.get("value_ohm_m").is_some() {
        s.push_str(&format!(
            "  DC resistivity at {} nm from the exponential thickness law: {} ohm m (68 %: {}–{}), per-contact leak time {} s; R_c = rho/D\n",
            f(&rl["at_thickness_nm"]),
            f(&rl["value_ohm_m"]),
            f(&rl["low68_ohm_m"]),
            f(&rl["high68_ohm_m"]),
            f(&rl["contact_leak_time_s"]["value"])
        ));
    }
    if let Some(findings) = r["consistency"]["findings"].as_array() {
        s.push_str(&format!(
            "  consistency of the inputs ({} vs {}) with a homogeneous film:\n",
            r["consistency"]["thick"].as_str().unwrap_or(""),
            r["consistency"]["thin"].as_str().unwrap_or("")
        ));
        for f in findings {
            s.push_str(&format!("  - {}\n", f.as_str().unwrap_or("")));
        }
    }
    s.push('\n');
    s
}
