//! The oxide-film model: from what the impedance fit and the DC resistivity say about a
//! powder's films to the charging parameters one contact needs — film resistance, self-
//! capacitance, charge-leak time, charge separated and kept — plus thickness laws fitted over
//! several powders and a consistency report of the inputs.
//!
//! **Per contact** (a powder of diameter D = 2R, bed resistivity ρ_DC):
//! * self-capacitance of the metal core C_s = 4π ε0 R;
//! * contact resistance from a simple-cubic chain of the bed: a column of cross-section D²
//!   and one contact per length D gives R_c = ρ_DC/D for two equal spheres; written per
//!   contact as R_c = ρ_DC/(4 R*) (R* = R1R2/(R1+R2); a contact with the grounded plate, one
//!   film instead of two, has R* = R and half the resistance). A DEM contact loop uses the
//!   conductance G = 4 R*/ρ_DC ([`Powder::contact_conductance`]).
//! * leak time of a contact, pair or plate: τ_c = R_c C_s/2 = R_wall C_s = π ε0 ρ_DC,
//!   independent of size in this picture (0.16 µs for GA, 0.65 ns for PREP);
//! * the impedance cell: a bed of mass M, packing φ in a cylinder of area A (assumed, the paper
//!   gives only M = 5 g under 10 N) has height H = M/(ρ φ A); R_o and C then give a film
//!   resistivity ρ_o = R_o A/H and a bed permittivity ε_bed = C H/A, i.e. per contact
//!   R_o,c = ρ_o/D and C_o,c = ε_bed D, whose product is the fitted τ whatever the assumed
//!   geometry;
//! * charging on impact with the grounded plate at speed v (condenser model, Hertz area and
//!   duration with the physical modulus, `dem::laws::charge`): q_c = k ε0 A_max V_c/z0,
//!   separated at peak compression and leaking through the film for the second half of the
//!   contact, so that q_kept = q_c exp(−t_c/(2 τ_c)); [`ContactElectrics`] also gives the
//!   same with the paper's impedance τ in place of τ_c (the paper's picture), the condenser
//!   saturation C_s V_c at which charging stops (ΔV = V_c) and the air-breakdown limit.
//!
//! **Thickness laws** ([`fit_thickness_law`]): τ(d) (or ρ(d)) as exponential
//! y = y0 exp(d/λ) (a fit of ln y, linear in d) or linear y = a + b d, by weighted least squares
//! with effective-variance weights 1/(σ_y² + b² σ_d²) (Orear 1982, Am. J. Phys. 50, 912,
//! doi:10.1119/1.12972). The covariance comes from the input uncertainties; with more than two
//! powders the reduced χ² is reported and scales it when above 1. Two powders determine a
//! two-parameter law exactly, so its uncertainty is only that of the inputs.
//!
//! **Consistency** ([`consistency`]): for a homogeneous film (same material, same contact
//! area, only the thickness differing) R_o ∝ d, C ∝ 1/d, τ = ε ρ_f independent of d, and the
//! DC resistivity ∝ d; the report sets the measured ratios beside these.

use dem::laws::charge as ch;
use dem::laws::EPSILON_0;
use serde::Serialize;
use std::f64::consts::PI;

/// The embedded preset file (`data/oxide.toml`).
pub const PRESET_TOML: &str = include_str!("../data/oxide.toml");

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.806_65;

/// A value with its uncertainty and source.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantity {
    pub value: f64,
    /// 1-sigma uncertainty, if known.
    pub stderr: Option<f64>,
    /// true where the paper does not report the value.
    pub assumed: bool,
    /// true where the uncertainty (not the value) is assumed.
    pub stderr_assumed: bool,
    pub source: String,
}

impl Quantity {
    /// A reported value without uncertainty.
    pub fn given(value: f64, source: &str) -> Self {
        Quantity {
            value,
            stderr: None,
            assumed: false,
            stderr_assumed: false,
            source: source.to_string(),
        }
    }

    /// Relative uncertainty (0 if none).
    pub fn rel(&self) -> f64 {
        self.stderr.map(|s| (s / self.value).abs()).unwrap_or(0.0)
    }
}

/// A powder's electrical, oxide, material and surface data (one table of `data/oxide.toml`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Powder {
    pub key: String,
    pub name: String,
    pub r_m_ohm: Quantity,
    pub r_o_ohm: Quantity,
    pub tau_s: Quantity,
    pub capacitance_f: Quantity,
    pub oxide_thickness_m: Quantity,
    pub dc_resistivity_ohm_m: Quantity,
    pub density_kg_m3: Quantity,
    pub youngs_modulus_pa: Quantity,
    pub poisson_ratio: Quantity,
    pub surface_energy_j_m2: Quantity,
    pub diameter_min_m: Quantity,
    pub diameter_max_m: Quantity,
    pub oxide_permittivity: Quantity,
    pub hamaker_j: Quantity,
    pub min_separation_m: Quantity,
    pub roughness_rms_m: Quantity,
    pub roughness_wavelength_m: Quantity,
    pub contact_potential_v: Quantity,
    pub condenser_gap_m: Quantity,
    pub charging_efficiency: Quantity,
    pub impact_speed_m_s: Quantity,
    pub cell_diameter_m: Quantity,
    pub cell_powder_mass_kg: Quantity,
    pub cell_packing_fraction: Quantity,
}

/// The grounded plate and blade.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Plate {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
}

impl Default for Plate {
    /// Stainless steel, the paper's Table 2.
    fn default() -> Self {
        Plate {
            youngs_modulus_pa: 203e9,
            poisson_ratio: 0.275,
        }
    }
}

/// Keys every powder table must define, with whether the value may be zero or negative.
const KEYS: &[&str] = &[
    "r_m_ohm",
    "r_o_ohm",
    "tau_s",
    "capacitance_f",
    "oxide_thickness_m",
    "dc_resistivity_ohm_m",
    "density_kg_m3",
    "youngs_modulus_pa",
    "poisson_ratio",
    "surface_energy_j_m2",
    "diameter_min_m",
    "diameter_max_m",
    "oxide_permittivity",
    "hamaker_j",
    "min_separation_m",
    "roughness_rms_m",
    "roughness_wavelength_m",
    "contact_potential_v",
    "condenser_gap_m",
    "charging_efficiency",
    "impact_speed_m_s",
    "cell_diameter_m",
    "cell_powder_mass_kg",
    "cell_packing_fraction",
];

fn quantity(
    origin: &str,
    table: &str,
    key: &str,
    v: Option<&toml::Value>,
) -> Result<Quantity, String> {
    let place = format!("{origin}: [{table}].{key}");
    let v = v.ok_or_else(|| format!("{place}: missing"))?;
    let num = |x: &toml::Value, what: &str| -> Result<f64, String> {
        match x {
            toml::Value::Float(f) => Ok(*f),
            toml::Value::Integer(i) => Ok(*i as f64),
            _ => Err(format!(
                "{place}{what}: expected a number, found {}",
                x.type_str()
            )),
        }
    };
    let q = match v {
        toml::Value::Table(t) => {
            let value = num(
                t.get("value")
                    .ok_or_else(|| format!("{place}: missing `value`"))?,
                ".value",
            )?;
            let stderr = match t.get("stderr") {
                Some(s) => Some(num(s, ".stderr")?),
                None => None,
            };
            let flag = |k: &str| -> Result<bool, String> {
                match t.get(k) {
                    None => Ok(false),
                    Some(toml::Value::Boolean(b)) => Ok(*b),
                    Some(x) => Err(format!(
                        "{place}.{k}: expected true or false, found {}",
                        x.type_str()
                    )),
                }
            };
            let source = match t.get("source") {
                None => String::new(),
                Some(toml::Value::String(s)) => s.clone(),
                Some(x) => Err(format!(
                    "{place}.source: expected a string, found {}",
                    x.type_str()
                ))?,
            };
            Quantity {
                value,
                stderr,
                assumed: flag("assumed")?,
                stderr_assumed: flag("stderr_assumed")?,
                source,
            }
        }
        other => Quantity {
            value: num(other, "")?,
            stderr: None,
            assumed: false,
            stderr_assumed: false,
            source: String::new(),
        },
    };
    if !q.value.is_finite() {
        return Err(format!("{place}: value must be finite, got {}", q.value));
    }
    let may_be_nonpositive = matches!(key, "contact_potential_v" | "roughness_rms_m");
    if !may_be_nonpositive && q.value <= 0.0 {
        return Err(format!("{place}: value must be > 0, got {}", q.value));
    }
    if key == "roughness_rms_m" && q.value < 0.0 {
        return Err(format!("{place}: value must be >= 0, got {}", q.value));
    }
    if let Some(s) = q.stderr {
        if !(s.is_finite() && s >= 0.0) {
            return Err(format!("{place}.stderr: must be finite and >= 0, got {s}"));
        }
    }
    match key {
        "poisson_ratio" if q.value >= 0.5 => {
            return Err(format!("{place}: must be in (0, 0.5), got {}", q.value))
        }
        "charging_efficiency" if q.value > 1.0 => {
            return Err(format!("{place}: must be in (0, 1], got {}", q.value))
        }
        "cell_packing_fraction" if q.value >= 1.0 => {
            return Err(format!("{place}: must be in (0, 1), got {}", q.value))
        }
        _ => {}
    }
    Ok(q)
}

fn powder_from_table(origin: &str, key: &str, t: &toml::Table) -> Result<Powder, String> {
    for k in t.keys() {
        if k != "name" && !KEYS.contains(&k.as_str()) {
            return Err(format!(
                "{origin}: [{key}].{k}: unknown key (known: name, {})",
                KEYS.join(", ")
            ));
        }
    }
    let g = |k: &str| quantity(origin, key, k, t.get(k));
    let name = match t.get("name") {
        None => key.to_string(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(x) => {
            return Err(format!(
                "{origin}: [{key}].name: expected a string, found {}",
                x.type_str()
            ))
        }
    };
    let p = Powder {
        key: key.to_string(),
        name,
        r_m_ohm: g("r_m_ohm")?,
        r_o_ohm: g("r_o_ohm")?,
        tau_s: g("tau_s")?,
        capacitance_f: g("capacitance_f")?,
        oxide_thickness_m: g("oxide_thickness_m")?,
        dc_resistivity_ohm_m: g("dc_resistivity_ohm_m")?,
        density_kg_m3: g("density_kg_m3")?,
        youngs_modulus_pa: g("youngs_modulus_pa")?,
        poisson_ratio: g("poisson_ratio")?,
        surface_energy_j_m2: g("surface_energy_j_m2")?,
        diameter_min_m: g("diameter_min_m")?,
        diameter_max_m: g("diameter_max_m")?,
        oxide_permittivity: g("oxide_permittivity")?,
        hamaker_j: g("hamaker_j")?,
        min_separation_m: g("min_separation_m")?,
        roughness_rms_m: g("roughness_rms_m")?,
        roughness_wavelength_m: g("roughness_wavelength_m")?,
        contact_potential_v: g("contact_potential_v")?,
        condenser_gap_m: g("condenser_gap_m")?,
        charging_efficiency: g("charging_efficiency")?,
        impact_speed_m_s: g("impact_speed_m_s")?,
        cell_diameter_m: g("cell_diameter_m")?,
        cell_powder_mass_kg: g("cell_powder_mass_kg")?,
        cell_packing_fraction: g("cell_packing_fraction")?,
    };
    if p.diameter_max_m.value < p.diameter_min_m.value {
        return Err(format!(
            "{origin}: [{key}]: diameter_max_m is below diameter_min_m"
        ));
    }
    Ok(p)
}

/// Parses a powder file: tables of powders plus an optional `[steel]` table for the plate.
/// `origin` names the file in error messages.
pub fn parse_powders(text: &str, origin: &str) -> Result<(Vec<Powder>, Plate), String> {
    let table: toml::Table = toml::from_str(text).map_err(|e| format!("{origin}: {e}"))?;
    let mut powders = Vec::new();
    let mut plate = Plate::default();
    for (key, v) in &table {
        let t = v
            .as_table()
            .ok_or_else(|| format!("{origin}: `{key}` must be a table ([{key}])"))?;
        if key == "steel" {
            plate = Plate {
                youngs_modulus_pa: quantity(
                    origin,
                    key,
                    "youngs_modulus_pa",
                    t.get("youngs_modulus_pa"),
                )?
                .value,
                poisson_ratio: quantity(origin, key, "poisson_ratio", t.get("poisson_ratio"))?
                    .value,
            };
        } else {
            powders.push(powder_from_table(origin, key, t)?);
        }
    }
    if powders.is_empty() {
        return Err(format!("{origin}: no powder table found"));
    }
    Ok((powders, plate))
}

/// The embedded presets (`ga`, `prep`) and the plate.
pub fn presets() -> (Vec<Powder>, Plate) {
    // The embedded file is checked by a test; a failure here is a build defect, not user input.
    parse_powders(PRESET_TOML, "data/oxide.toml").expect("embedded data/oxide.toml is valid")
}

/// `ga`, `prep` (embedded presets) or the path of a TOML file holding one powder table.
pub fn resolve_powder(arg: &str) -> Result<(Powder, Plate), String> {
    let lower = arg.to_ascii_lowercase();
    if lower == "ga" || lower == "prep" {
        let (ps, plate) = presets();
        let p = ps
            .into_iter()
            .find(|p| p.key == lower)
            .ok_or("preset missing")?;
        return Ok((p, plate));
    }
    let text =
        std::fs::read_to_string(arg).map_err(|e| format!("{arg}: cannot read powder file: {e}"))?;
    let (mut ps, plate) = parse_powders(&text, arg)?;
    if ps.len() != 1 {
        let names: Vec<_> = ps.iter().map(|p| p.key.clone()).collect();
        return Err(format!(
            "{arg}: holds {} powder tables ({}); give a file with one",
            ps.len(),
            names.join(", ")
        ));
    }
    Ok((ps.remove(0), plate))
}

impl Powder {
    /// The cohesion and charging inputs that are assumed rather than measured, one line each
    /// (`key = value (source)`), for the `assumptions` of every report built on this powder.
    pub fn assumed_inputs(&self) -> Vec<String> {
        [
            ("hamaker_j", &self.hamaker_j),
            ("min_separation_m", &self.min_separation_m),
            ("roughness_rms_m", &self.roughness_rms_m),
            ("roughness_wavelength_m", &self.roughness_wavelength_m),
            ("oxide_permittivity", &self.oxide_permittivity),
            ("contact_potential_v", &self.contact_potential_v),
            ("condenser_gap_m", &self.condenser_gap_m),
            ("charging_efficiency", &self.charging_efficiency),
            ("impact_speed_m_s", &self.impact_speed_m_s),
        ]
        .into_iter()
        .filter(|(_, q)| q.assumed)
        .map(|(k, q)| format!("{k} = {} ({})", sig(q.value), q.source))
        .collect()
    }

    /// Effective modulus of two particles with the physical (unsoftened) modulus, Pa.
    pub fn e_eff_pair(&self) -> f64 {
        let (e, nu) = (self.youngs_modulus_pa.value, self.poisson_ratio.value);
        ch::effective_modulus(e, nu, e, nu)
    }

    /// Effective modulus of a particle on the plate, Pa.
    pub fn e_eff_plate(&self, plate: &Plate) -> f64 {
        ch::effective_modulus(
            self.youngs_modulus_pa.value,
            self.poisson_ratio.value,
            plate.youngs_modulus_pa,
            plate.poisson_ratio,
        )
    }

    /// Mass of a sphere of diameter `d`, kg.
    pub fn mass(&self, d: f64) -> f64 {
        PI / 6.0 * d * d * d * self.density_kg_m3.value
    }

    /// Conductance of a contact of effective radius `r_eff` through the films, 4R*/ρ_DC, S
    /// (pair: R* = R1R2/(R1+R2); grounded plate or blade: R* = R).
    pub fn contact_conductance(&self, r_eff: f64) -> f64 {
        4.0 * r_eff / self.dc_resistivity_ohm_m.value
    }

    /// Leak time of one contact, π ε0 ρ_DC, s (pair of equal spheres or sphere on the plate).
    pub fn contact_leak_time(&self) -> f64 {
        PI * EPSILON_0 * self.dc_resistivity_ohm_m.value
    }

    /// The condenser model with this powder's k, V_c, z0.
    pub fn condenser(&self) -> ch::CondenserModel {
        ch::CondenserModel {
            efficiency: self.charging_efficiency.value,
            contact_potential_v: self.contact_potential_v.value,
            gap_m: self.condenser_gap_m.value,
        }
    }

    /// The bed of the impedance cell.
    pub fn bed(&self) -> BedElectrics {
        let a = PI / 4.0 * self.cell_diameter_m.value.powi(2);
        let h = self.cell_powder_mass_kg.value
            / (self.density_kg_m3.value * self.cell_packing_fraction.value * a);
        let rho_o = self.r_o_ohm.value * a / h;
        let eps = self.capacitance_f.value * h / a;
        let film_resistivity = self.tau_s.value / (EPSILON_0 * self.oxide_permittivity.value);
        BedElectrics {
            cell_area_m2: a,
            bed_height_m: h,
            film_bed_resistivity_ohm_m: rho_o,
            film_bed_resistivity_stderr_ohm_m: rho_o * self.r_o_ohm.rel(),
            bed_relative_permittivity: eps / EPSILON_0,
            dc_over_impedance_resistivity: self.dc_resistivity_ohm_m.value / rho_o,
            film_resistivity_from_tau_ohm_m: film_resistivity,
            dielectric_relaxation_time_bed_s: self.contact_leak_time(),
        }
    }
}

/// What the impedance cell says about the bed (cell geometry partly assumed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BedElectrics {
    pub cell_area_m2: f64,
    pub bed_height_m: f64,
    /// R_o A/H, Ω·m.
    pub film_bed_resistivity_ohm_m: f64,
    pub film_bed_resistivity_stderr_ohm_m: f64,
    /// C H/(A ε0).
    pub bed_relative_permittivity: f64,
    /// ρ_DC/(R_o A/H): 1 if the DC measurement and R_o describe the same films.
    pub dc_over_impedance_resistivity: f64,
    /// τ/(ε0 εr): the film material's resistivity if τ is its dielectric relaxation time, Ω·m.
    pub film_resistivity_from_tau_ohm_m: f64,
    /// π ε0 ρ_DC, s.
    pub dielectric_relaxation_time_bed_s: f64,
}

/// The charging parameters of one contact of a particle of one diameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactElectrics {
    pub diameter_m: f64,
    pub mass_kg: f64,
    /// 4π ε0 R, F.
    #[serde(rename = "self_capacitance_F")]
    pub self_capacitance_f: f64,
    /// ρ_DC/D for two equal spheres, Ω.
    pub contact_resistance_ohm: f64,
    pub contact_resistance_stderr_ohm: f64,
    /// ρ_DC/(2D), one film, Ω.
    pub plate_contact_resistance_ohm: f64,
    /// (R_o A/H)/D from the impedance cell, Ω.
    pub contact_resistance_from_impedance_ohm: f64,
    /// from the stderr of R_o only (the cell geometry is assumed, not uncertain here), Ω.
    pub contact_resistance_from_impedance_stderr_ohm: f64,
    /// ε_bed D from the impedance cell, F.
    #[serde(rename = "film_capacitance_from_impedance_F")]
    pub film_capacitance_from_impedance_f: f64,
    /// R_c C_s/2 = π ε0 ρ_DC, s.
    pub leak_time_s: f64,
    pub leak_time_stderr_s: f64,
    /// the fitted τ (film R_o C), s.
    pub impedance_tau_s: f64,
    /// Hertz impact on the plate at the powder's impact speed, physical modulus.
    pub contact_duration_s: f64,
    pub contact_area_m2: f64,
    /// ε0 A/z0, F.
    #[serde(rename = "contact_capacitance_F")]
    pub contact_capacitance_f: f64,
    /// k C_c V_c, C.
    #[serde(rename = "charge_per_contact_C")]
    pub charge_per_contact_c: f64,
    /// exp(−t_c/(2 τ_c)).
    pub retained_fraction: f64,
    #[serde(rename = "retained_q_per_m_C_per_kg")]
    pub retained_q_per_m_c_per_kg: f64,
    /// exp(−t_c/(2 τ_impedance)) — the paper's picture.
    pub retained_fraction_paper_tau: f64,
    #[serde(rename = "retained_q_per_m_paper_tau_C_per_kg")]
    pub retained_q_per_m_paper_tau_c_per_kg: f64,
    /// C_s V_c / m: where repeated contacts stop charging (ΔV = V_c).
    #[serde(rename = "saturation_q_per_m_C_per_kg")]
    pub saturation_q_per_m_c_per_kg: f64,
    /// 3 ε0 E_b/(ρ R).
    #[serde(rename = "breakdown_q_per_m_C_per_kg")]
    pub breakdown_q_per_m_c_per_kg: f64,
}

/// Charging parameters of one contact for diameter `d` (m).
pub fn contact_electrics(p: &Powder, plate: &Plate, d: f64) -> ContactElectrics {
    let r = 0.5 * d;
    let m = p.mass(d);
    let cs = ch::self_capacitance(r);
    let rho = p.dc_resistivity_ohm_m.value;
    let rc = rho / d;
    let tau_c = p.contact_leak_time();
    let bed = p.bed();
    let e_plate = p.e_eff_plate(plate);
    let v = p.impact_speed_m_s.value;
    let tc = ch::hertz_contact_duration(m, r, e_plate, v);
    let area = ch::hertz_impact_max_area(m, r, e_plate, v);
    let cc = ch::contact_capacitance(area, p.condenser_gap_m.value);
    let qc = p.condenser().transfer(area, 0.0).abs();
    let kept = (-0.5 * tc / tau_c).exp();
    let kept_paper = (-0.5 * tc / p.tau_s.value).exp();
    ContactElectrics {
        diameter_m: d,
        mass_kg: m,
        self_capacitance_f: cs,
        contact_resistance_ohm: rc,
        contact_resistance_stderr_ohm: rc * p.dc_resistivity_ohm_m.rel(),
        plate_contact_resistance_ohm: 0.5 * rc,
        contact_resistance_from_impedance_ohm: bed.film_bed_resistivity_ohm_m / d,
        contact_resistance_from_impedance_stderr_ohm: bed.film_bed_resistivity_stderr_ohm_m / d,
        film_capacitance_from_impedance_f: bed.bed_relative_permittivity * EPSILON_0 * d,
        leak_time_s: tau_c,
        leak_time_stderr_s: tau_c * p.dc_resistivity_ohm_m.rel(),
        impedance_tau_s: p.tau_s.value,
        contact_duration_s: tc,
        contact_area_m2: area,
        contact_capacitance_f: cc,
        charge_per_contact_c: qc,
        retained_fraction: kept,
        retained_q_per_m_c_per_kg: qc * kept / m,
        retained_fraction_paper_tau: kept_paper,
        retained_q_per_m_paper_tau_c_per_kg: qc * kept_paper / m,
        saturation_q_per_m_c_per_kg: cs * p.contact_potential_v.value.abs() / m,
        breakdown_q_per_m_c_per_kg: ch::breakdown_q_per_m(r, p.density_kg_m3.value),
    }
}

/// Exponential y = y0 exp(d/λ) or linear y = a + b d.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    Exponential,
    Linear,
}

/// One powder's point for a thickness law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThicknessPoint {
    pub thickness_m: f64,
    pub thickness_stderr_m: f64,
    pub value: f64,
    pub value_stderr: f64,
}

/// A fitted thickness law (parameters of the linear model in d: ln y for exponential, y for
/// linear).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThicknessLaw {
    pub kind: LawKind,
    pub intercept: f64,
    pub slope_per_m: f64,
    /// covariance of (intercept, slope).
    pub covariance: [[f64; 2]; 2],
    pub points: usize,
    pub chi2: f64,
    pub dof: usize,
}

/// A prediction with its 68 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Prediction {
    pub thickness_m: f64,
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

impl ThicknessLaw {
    /// The law's value at thickness `d` (m) with the 68 % interval from the covariance.
    pub fn predict(&self, d: f64) -> Prediction {
        let y = self.intercept + self.slope_per_m * d;
        let c = &self.covariance;
        let var = c[0][0] + 2.0 * d * c[0][1] + d * d * c[1][1];
        let s = var.max(0.0).sqrt();
        match self.kind {
            LawKind::Exponential => Prediction {
                thickness_m: d,
                value: y.exp(),
                low: (y - s).exp(),
                high: (y + s).exp(),
            },
            LawKind::Linear => Prediction {
                thickness_m: d,
                value: y,
                low: y - s,
                high: y + s,
            },
        }
    }

    /// Exponential: the decay length λ = 1/b and its uncertainty, m.
    pub fn decay_length_m(&self) -> Option<(f64, f64)> {
        match self.kind {
            LawKind::Exponential => {
                let b = self.slope_per_m;
                Some((1.0 / b, self.covariance[1][1].sqrt() / (b * b)))
            }
            LawKind::Linear => None,
        }
    }

    /// Linear: the thickness below which the law predicts a value ≤ 0, m.
    pub fn zero_crossing_m(&self) -> Option<f64> {
        match self.kind {
            LawKind::Linear if self.slope_per_m != 0.0 => Some(-self.intercept / self.slope_per_m),
            _ => None,
        }
    }
}

/// Fits a thickness law over two or more powders (see the module doc).
pub fn fit_thickness_law(points: &[ThicknessPoint], kind: LawKind) -> Result<ThicknessLaw, String> {
    if points.len() < 2 {
        return Err(format!(
            "a thickness law needs at least 2 powders, got {}",
            points.len()
        ));
    }
    let mut xs = Vec::with_capacity(points.len());
    let mut ys = Vec::with_capacity(points.len());
    let mut sy = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        if !(p.thickness_m.is_finite()
            && p.value.is_finite()
            && p.value_stderr.is_finite()
            && p.thickness_stderr_m.is_finite())
        {
            return Err(format!("thickness point {i}: values must be finite"));
        }
        let (y, s) = match kind {
            LawKind::Exponential => {
                if p.value <= 0.0 {
                    return Err(format!(
                        "thickness point {i}: an exponential law needs values > 0, got {}",
                        p.value
                    ));
                }
                (p.value.ln(), p.value_stderr / p.value)
            }
            LawKind::Linear => (p.value, p.value_stderr),
        };
        xs.push(p.thickness_m);
        ys.push(y);
        sy.push(s);
    }
    let xmin = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let xmax = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !(xmax > xmin) {
        return Err("a thickness law needs powders of different thickness".into());
    }
    let unweighted = sy.iter().all(|&s| s == 0.0);
    let mut b = 0.0;
    let mut result = None;
    for _ in 0..50 {
        let w: Vec<f64> = (0..xs.len())
            .map(|i| {
                if unweighted {
                    1.0
                } else {
                    let v = sy[i] * sy[i] + (b * points[i].thickness_stderr_m).powi(2);
                    if v > 0.0 {
                        1.0 / v
                    } else {
                        1e300
                    }
                }
            })
            .collect();
        let (mut s, mut sx, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..xs.len() {
            s += w[i];
            sx += w[i] * xs[i];
            sxx += w[i] * xs[i] * xs[i];
            syy += w[i] * ys[i];
            sxy += w[i] * xs[i] * ys[i];
        }
        let det = s * sxx - sx * sx;
        let b_new = (s * sxy - sx * syy) / det;
        let a = (sxx * syy - sx * sxy) / det;
        let chi2: f64 = (0..xs.len())
            .map(|i| w[i] * (ys[i] - a - b_new * xs[i]).powi(2))
            .sum();
        let cov = [[sxx / det, -sx / det], [-sx / det, s / det]];
        let converged = (b_new - b).abs() <= 1e-12 * b_new.abs();
        b = b_new;
        result = Some((a, b_new, cov, chi2));
        if converged {
            break;
        }
    }
    let (a, b, mut cov, chi2) = result.ok_or("thickness law fit failed")?;
    let dof = xs.len() - 2;
    if dof > 0 {
        let red = chi2 / dof as f64;
        if red > 1.0 || unweighted {
            for row in cov.iter_mut() {
                for c in row.iter_mut() {
                    *c *= red;
                }
            }
        }
    }
    Ok(ThicknessLaw {
        kind,
        intercept: a,
        slope_per_m: b,
        covariance: cov,
        points: xs.len(),
        chi2,
        dof,
    })
}

/// The thickness points of τ over `powders`.
pub fn tau_points(powders: &[Powder]) -> Vec<ThicknessPoint> {
    powders
        .iter()
        .map(|p| ThicknessPoint {
            thickness_m: p.oxide_thickness_m.value,
            thickness_stderr_m: p.oxide_thickness_m.stderr.unwrap_or(0.0),
            value: p.tau_s.value,
            value_stderr: p.tau_s.stderr.unwrap_or(0.0),
        })
        .collect()
}

/// The thickness points of the DC resistivity over `powders`.
pub fn resistivity_points(powders: &[Powder]) -> Vec<ThicknessPoint> {
    powders
        .iter()
        .map(|p| ThicknessPoint {
            thickness_m: p.oxide_thickness_m.value,
            thickness_stderr_m: p.oxide_thickness_m.stderr.unwrap_or(0.0),
            value: p.dc_resistivity_ohm_m.value,
            value_stderr: p.dc_resistivity_ohm_m.stderr.unwrap_or(0.0),
        })
        .collect()
}

/// One line of the consistency report: the ratio of a quantity between two powders, measured
/// and as a homogeneous film would give it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConsistencyRow {
    pub quantity: String,
    pub measured_ratio: f64,
    /// 1-sigma uncertainty of ln(measured ratio).
    pub ln_ratio_stderr: f64,
    pub homogeneous_ratio: f64,
    /// measured / homogeneous.
    pub factor: f64,
    /// |ln factor| ≤ 2 sigma.
    pub consistent: bool,
    pub note: String,
}

/// The consistency report of two powders' inputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Consistency {
    pub thick: String,
    pub thin: String,
    pub thickness_ratio: f64,
    pub rows: Vec<ConsistencyRow>,
    /// decay length λ = Δd/ln(ratio) implied by each ratio for an exponential law, m.
    pub implied_decay_length_m: Vec<(String, f64)>,
    /// plain statements of where the inputs disagree with a homogeneous film.
    pub findings: Vec<String>,
}

/// Compares two powders' electrical data with a homogeneous-film picture (module doc).
pub fn consistency(a: &Powder, b: &Powder) -> Consistency {
    let (thick, thin) = if a.oxide_thickness_m.value >= b.oxide_thickness_m.value {
        (a, b)
    } else {
        (b, a)
    };
    let dr = thick.oxide_thickness_m.value / thin.oxide_thickness_m.value;
    let dd = thick.oxide_thickness_m.value - thin.oxide_thickness_m.value;
    let ln_err = |x: &Quantity, y: &Quantity| (x.rel().powi(2) + y.rel().powi(2)).sqrt();
    let sd = ln_err(&thick.oxide_thickness_m, &thin.oxide_thickness_m);
    let mut rows = Vec::new();
    let mut row = |name: &str, x: &Quantity, y: &Quantity, hom: f64, hom_err: f64, note: &str| {
        let m = x.value / y.value;
        let s = (ln_err(x, y).powi(2) + hom_err.powi(2)).sqrt();
        let f = m / hom;
        rows.push(ConsistencyRow {
            quantity: name.to_string(),
            measured_ratio: m,
            ln_ratio_stderr: ln_err(x, y),
            homogeneous_ratio: hom,
            factor: f,
            consistent: f.ln().abs() <= 2.0 * s.max(1e-12),
            note: note.to_string(),
        });
        m
    };
    let r_ro = row(
        "R_o (oxide resistance)",
        &thick.r_o_ohm,
        &thin.r_o_ohm,
        dr,
        sd,
        "homogeneous film: R_o = rho_f d / A grows like d",
    );
    let r_c = row(
        "C (film capacitance)",
        &thick.capacitance_f,
        &thin.capacitance_f,
        1.0 / dr,
        sd,
        "homogeneous film: C = eps A / d falls like 1/d",
    );
    let r_tau = row(
        "tau = R_o C",
        &thick.tau_s,
        &thin.tau_s,
        1.0,
        0.0,
        "homogeneous film: tau = eps rho_f does not depend on d",
    );
    let r_rho = row(
        "DC resistivity",
        &thick.dc_resistivity_ohm_m,
        &thin.dc_resistivity_ohm_m,
        dr,
        sd,
        "film-dominated bed: rho_DC grows like d",
    );
    let dc_thick = Quantity::given(thick.r_m_ohm.value + thick.r_o_ohm.value, "R_m + R_o");
    let dc_thin = Quantity::given(thin.r_m_ohm.value + thin.r_o_ohm.value, "R_m + R_o");
    let r_dc_cell = dc_thick.value / dc_thin.value;
    row(
        "DC resistivity vs impedance DC resistance R_m + R_o",
        &thick.dc_resistivity_ohm_m,
        &thin.dc_resistivity_ohm_m,
        r_dc_cell,
        0.0,
        "two DC measurements of the same powders: the ratios should agree",
    );
    let implied = vec![
        ("R_o".to_string(), dd / r_ro.ln()),
        ("tau".to_string(), dd / r_tau.ln()),
        ("DC resistivity".to_string(), dd / r_rho.ln()),
    ];
    let fmt_rows = |r: &ConsistencyRow| {
        format!(
            "{} (homogeneous film: {}, off by {}x)",
            sig(r.measured_ratio),
            sig(r.homogeneous_ratio),
            sig(r.factor)
        )
    };
    let mut findings = vec![
        format!(
            "{}/{} thickness ratio {:.3}; R_o ratio {}; C ratio {}; tau ratio {}; DC resistivity ratio {}.",
            thick.key, thin.key, dr, fmt_rows(&rows[0]), fmt_rows(&rows[1]), fmt_rows(&rows[2]), fmt_rows(&rows[3])
        ),
        format!(
            "A homogeneous film that differs only in thickness cannot explain these: its tau = eps*rho_f is independent of thickness, yet tau differs {}x, so the films must differ in resistivity (composition, defects, crystallinity) or in contact area, not only in thickness.",
            sig(r_tau)),
        format!(
            "C is {}x larger for the thinner film where 1/d predicts {}x: the capacitive area (or permittivity) of the {} bed is {}x that of the {} bed.",
            sig(1.0 / r_c),
            sig(dr),
            thin.key,
            sig(1.0 / (r_c * dr)),
            thick.key
        ),
        format!(
            "An exponential law (tunnelling or hopping through the film) y = y0 exp(d/lambda) needs lambda = {:.2} nm (R_o), {:.2} nm (tau), {:.2} nm (DC resistivity): the three disagree by {:.2}x, and with C ~ 1/d an exponential R_o would give a tau ratio of {}, not {}.",
            implied[0].1 * 1e9,
            implied[1].1 * 1e9,
            implied[2].1 * 1e9,
            implied.iter().map(|x| x.1).fold(0.0, f64::max) / implied.iter().map(|x| x.1).fold(f64::INFINITY, f64::min),
            sig(r_ro / dr),
            sig(r_tau)),
        format!(
            "The two DC measurements disagree: the DC resistivity ratio is {}, the impedance DC resistance (R_m + R_o) ratio {} ({:.2}x apart).",
            sig(r_rho),
            sig(r_dc_cell),
            r_rho / r_dc_cell
        ),
        format!(
            "The per-contact leak time pi*eps0*rho_DC ({} s {}, {} s {}) is {}x and {}x shorter than the impedance tau: the impedance tau is the film's R_o*C in the pressed cell, not the time a particle's charge takes to leak through one contact.",
            sig(thick.contact_leak_time()),
            thick.key,
            sig(thin.contact_leak_time()),
            thin.key,
            sig(thick.tau_s.value / thick.contact_leak_time()),
            sig(thin.tau_s.value / thin.contact_leak_time())),
    ];
    let apex = 1.0 / (2.0 * PI * thin.tau_s.value);
    if apex > 1e6 {
        findings.push(format!(
            "The {} apex frequency 1/(2 pi tau) = {} MHz lies at the top of the 2 MHz measuring range, where lead inductance distorts spectra: its tau is poorly constrained.",
            thin.key,
            sig(apex / 1e6)));
    }
    Consistency {
        thick: thick.key.clone(),
        thin: thin.key.clone(),
        thickness_ratio: dr,
        rows,
        implied_decay_length_m: implied,
        findings,
    }
}

/// `x` with three significant digits (1.23e-7, 0.0456, 158).
pub fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let decimals = (2 - e).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}

/// One impedance fit read from `tribospread fit --json`: the film's R_m, R_o, C, τ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FilmFit {
    pub file: String,
    pub r_m_ohm: (f64, Option<f64>),
    pub r_o_ohm: (f64, Option<f64>),
    pub capacitance_f: (f64, Option<f64>),
    pub tau_s: (f64, Option<f64>),
}

/// Reads the JSON of `tribospread fit --json` (one object per spectrum, one per line, or an
/// array): for each object the "derived" keys R_m_ohm, R_o_ohm, C_F, tau_s ({"value",
/// "stderr"}), falling back to the parameters R0, R1, C1 (τ = R1 C1, stderr propagated without
/// covariance). `origin` names the file in errors.
pub fn parse_fit_json(text: &str, origin: &str) -> Result<Vec<FilmFit>, String> {
    let mut values = Vec::new();
    for (k, v) in serde_json::Deserializer::from_str(text)
        .into_iter::<serde_json::Value>()
        .enumerate()
    {
        let v = v.map_err(|e| format!("{origin}: JSON object {}: {e}", k + 1))?;
        match v {
            serde_json::Value::Array(a) => values.extend(a),
            other => values.push(other),
        }
    }
    if values.is_empty() {
        return Err(format!("{origin}: no JSON object found"));
    }
    values
        .iter()
        .enumerate()
        .map(|(k, v)| film_from_value(v, &format!("{origin}: fit {}", k + 1)))
        .collect()
}

fn film_from_value(v: &serde_json::Value, place: &str) -> Result<FilmFit, String> {
    let obj = v
        .as_object()
        .ok_or_else(|| format!("{place}: expected a JSON object"))?;
    let file = obj
        .get("file")
        .and_then(|f| f.as_str())
        .unwrap_or("")
        .to_string();
    let entry = |x: &serde_json::Value, key: &str| -> Result<(f64, Option<f64>), String> {
        let value = x
            .get("value")
            .and_then(|v| v.as_f64())
            .ok_or_else(|| format!("{place}: {key}.value missing or not a number"))?;
        let stderr = x
            .get("stderr")
            .and_then(|v| v.as_f64())
            .filter(|s| s.is_finite());
        if !(value.is_finite() && value > 0.0) {
            return Err(format!(
                "{place}: {key}.value must be finite and > 0, got {value}"
            ));
        }
        Ok((value, stderr))
    };
    let derived = obj.get("derived").and_then(|d| d.as_object());
    let params = obj.get("parameters").and_then(|d| d.as_object());
    let get = |dkey: &str, pkey: &str| -> Result<Option<(f64, Option<f64>)>, String> {
        if let Some(x) = derived.and_then(|d| d.get(dkey)) {
            return entry(x, &format!("derived.{dkey}")).map(Some);
        }
        if let Some(x) = params.and_then(|p| p.get(pkey)) {
            return entry(x, &format!("parameters.{pkey}")).map(Some);
        }
        Ok(None)
    };
    let missing = |what: &str| {
        format!(
            "{place}: no derived.{what} and no matching parameter (is the circuit R0-p(R1,C1)?)"
        )
    };
    let r_m = get("R_m_ohm", "R0")?.ok_or_else(|| missing("R_m_ohm"))?;
    let r_o = get("R_o_ohm", "R1")?.ok_or_else(|| missing("R_o_ohm"))?;
    let c = get("C_F", "C1")?.ok_or_else(|| missing("C_F"))?;
    let tau = match derived.and_then(|d| d.get("tau_s")) {
        Some(x) => entry(x, "derived.tau_s")?,
        None => {
            let t = r_o.0 * c.0;
            let rel = match (r_o.1, c.1) {
                (Some(a), Some(b)) => Some(t * ((a / r_o.0).powi(2) + (b / c.0).powi(2)).sqrt()),
                _ => None,
            };
            (t, rel)
        }
    };
    Ok(FilmFit {
        file,
        r_m_ohm: r_m,
        r_o_ohm: r_o,
        capacitance_f: c,
        tau_s: tau,
    })
}

impl Powder {
    /// This powder with its film data replaced by an impedance fit's.
    pub fn with_fit(&self, fit: &FilmFit) -> Powder {
        let q = |(v, s): (f64, Option<f64>), src: &str| Quantity {
            value: v,
            stderr: s,
            assumed: false,
            stderr_assumed: false,
            source: format!("{src} of the impedance fit {}", fit.file),
        };
        Powder {
            r_m_ohm: q(fit.r_m_ohm, "R_m"),
            r_o_ohm: q(fit.r_o_ohm, "R_o"),
            capacitance_f: q(fit.capacitance_f, "C"),
            tau_s: q(fit.tau_s, "tau"),
            ..self.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ga_prep() -> (Powder, Powder, Plate) {
        let (ps, plate) = presets();
        let ga = ps.iter().find(|p| p.key == "ga").unwrap().clone();
        let prep = ps.iter().find(|p| p.key == "prep").unwrap().clone();
        (ga, prep, plate)
    }

    #[test]
    fn presets_load_and_flag_assumptions() {
        let (ga, prep, plate) = ga_prep();
        assert_eq!(ga.r_o_ohm.value, 90152.7);
        assert!(!ga.r_o_ohm.assumed && ga.r_o_ohm.stderr_assumed);
        assert!(
            ga.hamaker_j.assumed && ga.oxide_permittivity.assumed && ga.condenser_gap_m.assumed
        );
        assert!(
            (ga.dc_resistivity_ohm_m.value / prep.dc_resistivity_ohm_m.value - 246.0).abs() < 0.1
        );
        assert!(
            (ga.capacitance_f.value - ga.tau_s.value / ga.r_o_ohm.value).abs()
                < 1e-3 * ga.capacitance_f.value
        );
        assert!(
            (prep.capacitance_f.value - prep.tau_s.value / prep.r_o_ohm.value).abs()
                < 1e-3 * prep.capacitance_f.value
        );
        assert_eq!(plate.youngs_modulus_pa, 203e9);
    }

    #[test]
    fn per_contact_values_match_hand_calculation() {
        let (ga, prep, plate) = ga_prep();
        let c = contact_electrics(&ga, &plate, 100e-6);
        // BRIEF: simple-cubic chain R_c = rho/D: GA 5.7e7 ohm at 100 µm; C_s = 4 pi eps0 R = 5.56 fF
        assert!((c.contact_resistance_ohm - 5.7105e7).abs() < 1e3);
        assert!((c.self_capacitance_f - 5.563e-15).abs() < 0.01e-15);
        // leak time R_c C_s / 2 = pi eps0 rho
        assert!(
            (c.leak_time_s - c.contact_resistance_ohm * c.self_capacitance_f / 2.0).abs()
                < 1e-6 * c.leak_time_s
        );
        assert!((c.leak_time_s - PI * 8.8541878128e-12 * 5710.5).abs() < 1e-12);
        // the same through the plate conductance 4R/rho with C_s
        let g = ga.contact_conductance(50e-6);
        assert!((c.self_capacitance_f / g - c.leak_time_s).abs() < 1e-6 * c.leak_time_s);
        // Hertz contact lasts 0.4-0.8 µs (BRIEF), between tau_PREP and tau_GA
        assert!(
            c.contact_duration_s > 0.4e-6 && c.contact_duration_s < 0.8e-6,
            "{}",
            c.contact_duration_s
        );
        assert!(c.contact_duration_s > prep.tau_s.value && c.contact_duration_s < ga.tau_s.value);
        // breakdown 2e-4 C/kg at 50 µm radius
        assert!((c.breakdown_q_per_m_c_per_kg - 2.0e-4).abs() < 0.05e-4);
        // PREP leaks 246x faster and keeps nothing
        let cp = contact_electrics(&prep, &plate, 100e-6);
        assert!((c.leak_time_s / cp.leak_time_s - 246.0).abs() < 0.1);
        assert!(cp.retained_fraction < 1e-100 && c.retained_fraction > 0.05);
        // the impedance-cell route: per-contact R_o,c C_o,c equals the fitted tau
        let tau = c.contact_resistance_from_impedance_ohm * c.film_capacitance_from_impedance_f;
        assert!((tau / ga.tau_s.value - 1.0).abs() < 2e-3);
    }

    #[test]
    fn two_point_exponential_law_is_exact_with_input_uncertainty() {
        let pts = [
            ThicknessPoint {
                thickness_m: 10e-9,
                thickness_stderr_m: 0.0,
                value: 1e-7,
                value_stderr: 1e-8,
            },
            ThicknessPoint {
                thickness_m: 20e-9,
                thickness_stderr_m: 0.0,
                value: 4e-6,
                value_stderr: 4e-7,
            },
        ];
        let law = fit_thickness_law(&pts, LawKind::Exponential).unwrap();
        assert!((law.predict(10e-9).value / 1e-7 - 1.0).abs() < 1e-10);
        assert!((law.predict(20e-9).value / 4e-6 - 1.0).abs() < 1e-10);
        let (lam, slam) = law.decay_length_m().unwrap();
        assert!((lam - 10e-9 / 40f64.ln()).abs() < 1e-15);
        // closed form: sigma_b = sqrt(s1^2 + s2^2)/dx with s = 0.1 in ln y
        let sb = (0.01f64 + 0.01).sqrt() / 10e-9;
        assert!((slam - sb * lam * lam).abs() < 1e-6 * slam);
        // interpolation at the midpoint: geometric mean
        assert!((law.predict(15e-9).value - (1e-7f64 * 4e-6).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn linear_law_recovers_a_line_and_its_zero() {
        let pts: Vec<ThicknessPoint> = (0..5)
            .map(|i| {
                let d = (10.0 + 3.0 * i as f64) * 1e-9;
                ThicknessPoint {
                    thickness_m: d,
                    thickness_stderr_m: 0.5e-9,
                    value: 2e-7 * (d * 1e9) - 1e-6,
                    value_stderr: 1e-8,
                }
            })
            .collect();
        let law = fit_thickness_law(&pts, LawKind::Linear).unwrap();
        assert!((law.slope_per_m - 2e-7 * 1e9).abs() < 1e-6 * 2e2);
        assert!((law.zero_crossing_m().unwrap() - 5e-9).abs() < 1e-12);
        assert_eq!(law.dof, 3);
        assert!(law.chi2 < 1e-10);
        assert!(fit_thickness_law(&pts[..1], LawKind::Linear).is_err());
    }

    #[test]
    fn consistency_flags_the_papers_ratios() {
        let (ga, prep, _) = ga_prep();
        let c = consistency(&prep, &ga);
        assert_eq!(c.thick, "ga");
        assert!((c.thickness_ratio - 1.658).abs() < 0.01);
        let ratio = |name: &str| {
            c.rows
                .iter()
                .find(|r| r.quantity.starts_with(name))
                .unwrap()
                .clone()
        };
        assert!((ratio("R_o").measured_ratio - 158.4).abs() < 0.5);
        assert!((ratio("tau").measured_ratio - 27.33).abs() < 0.1);
        assert!((ratio("DC resistivity").measured_ratio - 246.0).abs() < 0.1);
        assert!(!ratio("R_o").consistent && !ratio("tau").consistent && !ratio("C ").consistent);
        assert!(c.findings.iter().any(|f| f.contains("cannot explain")));
    }

    #[test]
    fn fit_json_reads_derived_and_falls_back_to_parameters() {
        let text = r#"{"file":"ga.csv","circuit":"R0-p(R1,C1)","parameters":{"R0":{"value":483.2,"stderr":1.0,"ci95":[481,485],"unit":"Ohm"}},"derived":{"R_m_ohm":{"value":483.2,"stderr":1.0},"R_o_ohm":{"value":90152.7,"stderr":900.0},"C_F":{"value":3.638e-11,"stderr":1e-13},"tau_s":{"value":3.28e-6,"stderr":3e-8},"f_apex_Hz":{"value":48524.0,"stderr":400.0}}}
{"file":"p.csv","circuit":"R0-p(R1,C1)","parameters":{"R0":{"value":472.7,"stderr":2.0,"ci95":[1,2],"unit":"Ohm"},"R1":{"value":569.2,"stderr":5.0,"ci95":[1,2],"unit":"Ohm"},"C1":{"value":2.108e-10,"stderr":2e-12,"ci95":[1,2],"unit":"F"}}}"#;
        let fits = parse_fit_json(text, "fit.json").unwrap();
        assert_eq!(fits.len(), 2);
        assert_eq!(fits[0].tau_s, (3.28e-6, Some(3e-8)));
        assert!((fits[1].tau_s.0 - 569.2 * 2.108e-10).abs() < 1e-15);
        let rel = fits[1].tau_s.1.unwrap() / fits[1].tau_s.0;
        assert!(
            (rel - ((5.0f64 / 569.2).powi(2) + (2e-12f64 / 2.108e-10).powi(2)).sqrt()).abs()
                < 1e-12
        );
        let err = parse_fit_json("{\"file\": 1", "bad.json").unwrap_err();
        assert!(err.starts_with("bad.json: JSON object 1"), "{err}");
        let err = parse_fit_json(r#"{"file":"x","parameters":{}}"#, "x.json").unwrap_err();
        assert!(err.contains("R_m_ohm"), "{err}");
    }

    #[test]
    fn bad_powder_files_name_the_key() {
        let text = PRESET_TOML.replace("tau_s = { value = 3.28e-6", "tau_s = { value = -3.28e-6");
        let err = parse_powders(&text, "p.toml").unwrap_err();
        assert!(err.starts_with("p.toml: [ga].tau_s"), "{err}");
        let err = parse_powders("[x]\nname = \"x\"\n", "p.toml").unwrap_err();
        assert!(err.contains("[x].r_m_ohm: missing"), "{err}");
        let err = parse_powders("[x\n", "p.toml").unwrap_err();
        assert!(err.starts_with("p.toml:") && err.contains("line"), "{err}");
        let text = PRESET_TOML.replace(
            "hamaker_j = { value = 1.0e-19",
            "hamaker_jj = { value = 1.0e-19",
        );
        assert!(parse_powders(&text, "p.toml")
            .unwrap_err()
            .contains("unknown key"));
    }
}
