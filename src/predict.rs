//! Prediction: how would spreading change if the powder's oxide film were thinner or thicker?
//!
//! The chain (`tribospread predict oxide`), per oxide thickness d and at one particle diameter D
//! (default the declared model's volume median d50):
//!
//! 1. **Thickness laws** fitted over the impedance data of the powders (GA, PREP or the user's,
//!    [`crate::oxide::fit_thickness_law`], exponential): the film relaxation time
//!    τ(d) = τ0 exp(d/λ_τ) and the bed's DC resistivity ρ(d) = ρ0 exp(d/λ_ρ), each with its
//!    68 % band from the fit covariance (the input uncertainties of τ, ρ and d, effective
//!    variance; Orear 1982, doi:10.1119/1.12972). Outside the thickness range of the fitted
//!    powders the laws are extrapolated, and every row says so.
//! 2. **Contact film resistance** R_c = ρ(d)/D (two equal spheres, simple-cubic chain of the
//!    bed) and the contact leak time τ_c = π ε0 ρ(d) ([`crate::oxide`]).
//! 3. **Charge** (condenser model on the grounded steel plate, Hertz area and duration t_c at
//!    the physical modulus): one contact separates q_c = k ε0 A_max V_c/z0 (independent of d;
//!    z0 is the condenser gap, not the film) and keeps q_1 = q_c f with
//!    f = exp(−t_c/(2τ)) (charge separated at peak compression leaks for the second half of
//!    the contact). Repeated impacts, each adding q_c(1 − q/q_s) (the condenser stops at
//!    q_s = C_s V_c, C_s = 4π ε0 R) and each followed by the leak f, converge to
//!    q_∞ = f q_c/(1 − f + f q_c/q_s): q_1 for a leaky film, q_s for one that never leaks —
//!    an upper bound (no leak between impacts, none through neighbours). Both are capped at
//!    the air-breakdown charge 4π ε0 R² E_b. Two pictures of τ: the oxide model's contact
//!    leak time π ε0 ρ(d) ("dc"), and the impedance τ(d) the paper uses ("paper").
//! 4. **Forces** on a touching pair (R* = D/4): rough van der Waals (Rabinovich, the
//!    `cohesion` command's law), Coulomb attraction of ±q at the centres q²/(4π ε0 D²)
//!    (the paper's point-charge picture), and the exact attraction of ±q on conducting cores
//!    separated by the two films, gap 2d ([`dem::laws::electrostatic::conducting_sphere_plane_attraction`]),
//!    which grows as the film thins. The ratios to van der Waals are evaluated at the larger
//!    of the two pictures' repeated-contact charge (the charge most favourable to the
//!    electrostatic hypothesis). The contact-potential force π ε0 R* U²/(2d/εr) across the
//!    films is reported beside them.
//! 5. **Packing density and Sa** from a [`Simulator`] (the closed-form surrogate by default, or
//!    the DEM spreading run) with the declared model plus `electrostatic_charge` at that
//!    charge's q/m; the band is the envelope of the runs at the charge's 68 % band, widened by
//!    the standard error of the seed mean.
//! 6. **Critical thickness**: the smallest d in a fine scan where the electrostatic force
//!    reaches van der Waals, or the statement that none exists, with the numbers that decide
//!    it (the q/m needed, the largest q/m any thickness gives, the breakdown q/m).

use crate::closure::{
    Effect, Executor, ModelConfig, Observable, Observables, PowderModel, RunRequest, Simulator,
};
use crate::cohesion::vdw_laws;
use crate::oxide::{self, sig, LawKind, Plate, Powder, ThicknessLaw};
use dem::laws::charge as ch;
use dem::laws::electrostatic as es;
use dem::laws::EPSILON_0;
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;

/// Air breakdown field, V/m (as in the closure's admissible range).
pub const AIR_BREAKDOWN_V_PER_M: f64 = crate::closure::effect::AIR_BREAKDOWN_V_PER_M;

/// A value with its 68 % band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    pub value: f64,
    pub low68: f64,
    pub high68: f64,
}

impl Band {
    fn map(&self, f: impl Fn(f64) -> f64) -> Band {
        let (a, b, c) = (f(self.low68), f(self.value), f(self.high68));
        Band {
            value: b,
            low68: a.min(b).min(c),
            high68: a.max(b).max(c),
        }
    }
}

/// The thickness laws the prediction uses.
#[derive(Debug, Clone, Serialize)]
pub struct Laws {
    /// τ(d), exponential.
    pub tau: ThicknessLaw,
    /// ρ_DC(d), exponential.
    pub resistivity: ThicknessLaw,
    /// keys of the powders the laws were fitted over.
    pub powders: Vec<String>,
    /// thickness range of those powders, m.
    pub range_m: (f64, f64),
}

impl Laws {
    /// Fits both laws over `powders` (at least two of different thickness).
    pub fn fit(powders: &[Powder]) -> Result<Laws, String> {
        let tau = oxide::fit_thickness_law(&oxide::tau_points(powders), LawKind::Exponential)
            .map_err(|e| format!("tau thickness law: {e}"))?;
        let resistivity =
            oxide::fit_thickness_law(&oxide::resistivity_points(powders), LawKind::Exponential)
                .map_err(|e| format!("DC resistivity thickness law: {e}"))?;
        let ts = powders.iter().map(|p| p.oxide_thickness_m.value);
        let lo = ts.clone().fold(f64::INFINITY, f64::min);
        let hi = ts.fold(f64::NEG_INFINITY, f64::max);
        Ok(Laws {
            tau,
            resistivity,
            powders: powders.iter().map(|p| p.key.clone()).collect(),
            range_m: (lo, hi),
        })
    }

    fn band(law: &ThicknessLaw, d: f64) -> Band {
        let p = law.predict(d);
        Band {
            value: p.value,
            low68: p.low,
            high68: p.high,
        }
    }
}

/// Options of the prediction.
#[derive(Debug, Clone)]
pub struct Options {
    /// Thicknesses to predict at, m.
    pub thicknesses_m: Vec<f64>,
    /// Particle diameter, m; `None`: the declared model's d50.
    pub diameter_m: Option<f64>,
    /// Seeds per simulator configuration.
    pub seeds: usize,
    /// Base seed.
    pub seed: u64,
}

/// Charge quantities of one picture of τ (C/kg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChargePicture {
    /// leak time used, s.
    #[serde(rename = "leak_time_s")]
    pub leak_time: Band,
    /// exp(−t_c/(2τ)).
    pub retained_fraction: Band,
    /// after one contact.
    #[serde(rename = "one_contact_q_per_m_C_per_kg")]
    pub one_contact: Band,
    /// steady state of repeated impacts (upper bound).
    #[serde(rename = "repeated_contacts_q_per_m_C_per_kg")]
    pub repeated: Band,
}

/// Packing density and Sa from the simulator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spreading {
    #[serde(rename = "packing_density_pct")]
    pub packing_density_pct: Option<Band>,
    #[serde(rename = "sa_um")]
    pub sa_um: Option<Band>,
    /// the simulator's message when it could not run.
    pub error: Option<String>,
}

/// One thickness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    pub thickness_nm: f64,
    /// outside the thickness range of the powders the laws were fitted over.
    pub extrapolated: bool,
    #[serde(rename = "tau_s")]
    pub tau: Band,
    #[serde(rename = "dc_resistivity_ohm_m")]
    pub dc_resistivity: Band,
    /// ρ/D, two equal spheres.
    #[serde(rename = "contact_resistance_ohm")]
    pub contact_resistance: Band,
    /// π ε0 ρ.
    #[serde(rename = "contact_leak_time_s")]
    pub contact_leak_time: Band,
    /// charge pictures: τ_c = π ε0 ρ(d) and the impedance τ(d).
    pub charge_dc: ChargePicture,
    pub charge_paper: ChargePicture,
    /// the larger repeated-contact charge of the two pictures (drives the simulator).
    #[serde(rename = "charge_used_q_per_m_C_per_kg")]
    pub charge_used: Band,
    #[serde(rename = "breakdown_q_per_m_C_per_kg")]
    pub breakdown_q_per_m: f64,
    #[serde(rename = "saturation_q_per_m_C_per_kg")]
    pub saturation_q_per_m: f64,
    #[serde(rename = "vdw_rough_N")]
    pub vdw_rough_n: f64,
    /// ±q point charges at the centres, at `charge_used`.
    #[serde(rename = "coulomb_N")]
    pub coulomb_n: Band,
    /// ±q on conducting cores at gap 2d, at `charge_used`.
    #[serde(rename = "conducting_core_N")]
    pub conducting_core_n: Band,
    #[serde(rename = "contact_potential_N")]
    pub contact_potential_n: f64,
    /// coulomb / vdW.
    pub coulomb_to_vdw: Band,
    /// conducting core / vdW.
    pub conducting_core_to_vdw: Band,
    /// q/m at which the conducting-core attraction equals vdW.
    #[serde(rename = "needed_q_per_m_conducting_C_per_kg")]
    pub needed_q_per_m_conducting: f64,
    pub spreading: Spreading,
}

/// The critical-thickness search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Critical {
    /// a thickness where the electrostatic force reaches vdW exists in the scan.
    pub exists: bool,
    /// central, and from the band edges (an earlier crossing of the high edge first), nm.
    pub thickness_nm: Option<f64>,
    pub thickness_low_nm: Option<f64>,
    pub thickness_high_nm: Option<f64>,
    /// the scan, nm.
    pub scan_nm: (f64, f64),
    pub scan_points: usize,
    /// q/m at which Coulomb (point charges) equals vdW.
    #[serde(rename = "needed_q_per_m_point_C_per_kg")]
    pub needed_q_per_m_point: f64,
    /// smallest q/m at which the conducting-core attraction equals vdW over the scan.
    #[serde(rename = "needed_q_per_m_conducting_min_C_per_kg")]
    pub needed_q_per_m_conducting_min: f64,
    /// largest repeated-contact q/m over the scan (band high edge).
    #[serde(rename = "max_q_per_m_C_per_kg")]
    pub max_q_per_m: f64,
    #[serde(rename = "saturation_q_per_m_C_per_kg")]
    pub saturation_q_per_m: f64,
    #[serde(rename = "breakdown_q_per_m_C_per_kg")]
    pub breakdown_q_per_m: f64,
    /// largest force ratio (strongest picture, band high edge) over the scan.
    pub max_force_ratio: f64,
    pub max_force_ratio_at_nm: f64,
    /// force ratios with the charge at saturation and at breakdown, at the largest thickness.
    pub force_ratio_at_saturation: f64,
    pub force_ratio_at_breakdown: f64,
    pub statement: String,
}

/// The whole prediction.
#[derive(Debug, Clone, Serialize)]
pub struct OxidePrediction {
    pub powder: String,
    pub diameter_um: f64,
    pub diameter_source: String,
    /// the simulator that gave packing density and Sa.
    pub simulator: String,
    pub seeds: usize,
    pub seed: u64,
    #[serde(rename = "tau_law")]
    pub tau_law: LawSummary,
    #[serde(rename = "dc_resistivity_law")]
    pub resistivity_law: LawSummary,
    /// thickness-independent inputs of the charge model.
    #[serde(rename = "contact_duration_s")]
    pub contact_duration_s: f64,
    #[serde(rename = "charge_per_contact_C")]
    pub charge_per_contact_c: f64,
    pub rows: Vec<Row>,
    pub critical: Critical,
    /// the declared model at the powder's own charge (zero), for reference.
    #[serde(rename = "declared_packing_density_pct")]
    pub declared_packing_pct: Option<f64>,
    #[serde(rename = "declared_sa_um")]
    pub declared_sa_um: Option<f64>,
    /// measured powders (thickness nm, key) the laws were fitted over.
    pub law_powders: Vec<(String, f64)>,
    /// the paper's measured packing density and Sa of those powders (experiment, 1σ used).
    pub measured: Vec<MeasuredPoint>,
    pub conclusion: String,
    pub assumptions: Vec<String>,
}

/// A measured powder beside the prediction: its oxide thickness and the paper's experimental
/// packing density and Sa (with the 1σ used by the loop).
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredPoint {
    pub powder: String,
    pub thickness_nm: f64,
    pub packing_density_pct: Option<(f64, f64)>,
    pub sa_um: Option<(f64, f64)>,
}

/// The paper's experimental packing density and Sa of the law powders (`data/measured/paper.toml`).
pub fn measured_points(laws: &Laws) -> Vec<MeasuredPoint> {
    use crate::closure::measured::Kind;
    let set = crate::closure::MeasuredSet::paper();
    let (presets, _) = oxide::presets();
    laws.powders
        .iter()
        .filter_map(|k| {
            let t = presets
                .iter()
                .find(|x| &x.key == k)?
                .oxide_thickness_m
                .value;
            let vals = set.select(k, &[Kind::Experiment]);
            let get = |o: Observable| {
                vals.iter()
                    .find(|v| v.observable == o)
                    .map(|v| (o.to_display(v.value), o.to_display(v.uncertainty)))
            };
            Some(MeasuredPoint {
                powder: k.clone(),
                thickness_nm: t * 1e9,
                packing_density_pct: get(Observable::PackingDensity),
                sa_um: get(Observable::Sa),
            })
        })
        .collect()
}

/// A law in reporting units.
#[derive(Debug, Clone, Serialize)]
pub struct LawSummary {
    pub form: String,
    /// y at d = 0 and its 68 % band.
    pub at_zero_thickness: Band,
    pub decay_length_nm: f64,
    pub decay_length_stderr_nm: f64,
    pub fitted_over: Vec<String>,
    pub thickness_range_nm: (f64, f64),
}

fn summary(law: &ThicknessLaw, unit: &str, laws: &Laws) -> LawSummary {
    let (lam, s) = law.decay_length_m().unwrap_or((f64::NAN, f64::NAN));
    LawSummary {
        form: format!("y = y0 exp(d/lambda), y in {unit}"),
        at_zero_thickness: Laws::band(law, 0.0),
        decay_length_nm: lam * 1e9,
        decay_length_stderr_nm: s * 1e9,
        fitted_over: laws.powders.clone(),
        thickness_range_nm: (laws.range_m.0 * 1e9, laws.range_m.1 * 1e9),
    }
}

/// Thickness-independent contact quantities at diameter `dia`.
struct Contact {
    radius: f64,
    mass: f64,
    t_c: f64,
    q_c: f64,
    q_s: f64,
    q_b: f64,
    vdw: f64,
}

fn contact(p: &Powder, plate: &Plate, dia: f64) -> Contact {
    let r = 0.5 * dia;
    let m = p.mass(dia);
    let e_plate = p.e_eff_plate(plate);
    let v = p.impact_speed_m_s.value;
    let t_c = ch::hertz_contact_duration(m, r, e_plate, v);
    let area = ch::hertz_impact_max_area(m, r, e_plate, v);
    let q_c = p.condenser().transfer(area, 0.0).abs();
    let q_s = ch::self_capacitance(r) * p.contact_potential_v.value.abs();
    let q_b = 4.0 * PI * EPSILON_0 * r * r * AIR_BREAKDOWN_V_PER_M;
    let (_, rough) = vdw_laws(p);
    Contact {
        radius: r,
        mass: m,
        t_c,
        q_c,
        q_s,
        q_b,
        vdw: rough.pair_attraction(0.25 * dia, 0.0),
    }
}

/// Charge kept after one contact and after repeated contacts, C, for leak time `tau` (s).
pub fn kept_charge(q_c: f64, q_s: f64, q_b: f64, t_c: f64, tau: f64) -> (f64, f64, f64) {
    let f = if tau > 0.0 {
        (-0.5 * t_c / tau).exp()
    } else {
        0.0
    };
    let one = (q_c * f).min(q_b);
    let denom = 1.0 - f + f * q_c / q_s;
    let rep = if denom > 0.0 { f * q_c / denom } else { q_s };
    (f, one, rep.min(q_s).min(q_b))
}

fn picture(c: &Contact, tau: Band) -> ChargePicture {
    let per = |t: f64| kept_charge(c.q_c, c.q_s, c.q_b, c.t_c, t);
    ChargePicture {
        leak_time: tau,
        retained_fraction: tau.map(|t| per(t).0),
        one_contact: tau.map(|t| per(t).1 / c.mass),
        repeated: tau.map(|t| per(t).2 / c.mass),
    }
}

/// Electrical and force quantities at thickness `d` (m) — everything but the simulator.
fn electrics(p: &Powder, plate: &Plate, laws: &Laws, dia: f64, d: f64) -> Row {
    let c = contact(p, plate, dia);
    let tau = Laws::band(&laws.tau, d);
    let rho = Laws::band(&laws.resistivity, d);
    let leak = rho.map(|r| PI * EPSILON_0 * r);
    let dc = picture(&c, leak);
    let paper = picture(&c, tau);
    let used = if paper.repeated.value >= dc.repeated.value {
        paper.repeated
    } else {
        dc.repeated
    };
    let unit_cond = es::conducting_sphere_plane_attraction(1.0, c.radius, d);
    let coulomb = used.map(|qm| {
        let q = qm * c.mass;
        es::coulomb_scalar(q, q, dia)
    });
    let cond = used.map(|qm| {
        let q = qm * c.mass;
        unit_cond * q * q
    });
    let eps_r = p.oxide_permittivity.value;
    let (lo, hi) = laws.range_m;
    let tol = 1e-12;
    Row {
        thickness_nm: d * 1e9,
        extrapolated: d < lo - tol || d > hi + tol,
        tau,
        dc_resistivity: rho,
        contact_resistance: rho.map(|r| r / dia),
        contact_leak_time: leak,
        charge_dc: dc,
        charge_paper: paper,
        charge_used: used,
        breakdown_q_per_m: c.q_b / c.mass,
        saturation_q_per_m: c.q_s / c.mass,
        vdw_rough_n: c.vdw,
        coulomb_n: coulomb,
        conducting_core_n: cond,
        contact_potential_n: es::contact_potential_attraction(
            0.25 * dia,
            p.contact_potential_v.value,
            2.0 * d / eps_r,
        ),
        coulomb_to_vdw: coulomb.map(|f| f / c.vdw),
        conducting_core_to_vdw: cond.map(|f| f / c.vdw),
        needed_q_per_m_conducting: (c.vdw / unit_cond).sqrt() / c.mass,
        spreading: Spreading {
            packing_density_pct: None,
            sa_um: None,
            error: None,
        },
    }
}

/// The strongest force ratio of a row (band edges), for the critical-thickness search.
fn strongest(r: &Row) -> Band {
    let a = r.coulomb_to_vdw;
    let b = r.conducting_core_to_vdw;
    Band {
        value: a.value.max(b.value),
        low68: a.low68.max(b.low68),
        high68: a.high68.max(b.high68),
    }
}

/// Scan range of the critical-thickness search, m, and its number of points.
pub const SCAN_M: (f64, f64, usize) = (1e-9, 100e-9, 991);

fn first_crossing(ds: &[f64], ratios: &[f64]) -> Option<f64> {
    for i in 0..ds.len() {
        if ratios[i] >= 1.0 {
            if i == 0 {
                return Some(ds[0]);
            }
            // linear interpolation of ln(ratio) between the bracketing points
            let (r0, r1) = (ratios[i - 1].max(1e-300).ln(), ratios[i].max(1e-300).ln());
            let t = if r1 > r0 { -r0 / (r1 - r0) } else { 1.0 };
            return Some(ds[i - 1] + t * (ds[i] - ds[i - 1]));
        }
    }
    None
}

fn critical(p: &Powder, plate: &Plate, laws: &Laws, dia: f64) -> Critical {
    let (lo, hi, n) = SCAN_M;
    let ds: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    let rows: Vec<Row> = ds
        .iter()
        .map(|&d| electrics(p, plate, laws, dia, d))
        .collect();
    let band: Vec<Band> = rows.iter().map(strongest).collect();
    let central = first_crossing(&ds, &band.iter().map(|b| b.value).collect::<Vec<_>>());
    let early = first_crossing(&ds, &band.iter().map(|b| b.high68).collect::<Vec<_>>());
    let late = first_crossing(&ds, &band.iter().map(|b| b.low68).collect::<Vec<_>>());
    let c = contact(p, plate, dia);
    let needed_point = dia * (4.0 * PI * EPSILON_0 * c.vdw).sqrt() / c.mass;
    let needed_cond = rows
        .iter()
        .map(|r| r.needed_q_per_m_conducting)
        .fold(f64::INFINITY, f64::min);
    let max_q = rows
        .iter()
        .map(|r| r.charge_used.high68)
        .fold(0.0, f64::max);
    let (imax, max_ratio) = band.iter().enumerate().fold((0, 0.0), |(bi, bv), (i, b)| {
        if b.high68 > bv {
            (i, b.high68)
        } else {
            (bi, bv)
        }
    });
    let unit_cond = es::conducting_sphere_plane_attraction(1.0, c.radius, hi);
    let ratio_at = |q: f64| {
        let point = es::coulomb_scalar(q, q, dia);
        point.max(unit_cond * q * q) / c.vdw
    };
    let sat_ratio = ratio_at(c.q_s);
    let bd_ratio = ratio_at(c.q_b);
    let qs_m = c.q_s / c.mass;
    let qb_m = c.q_b / c.mass;
    let statement = match central.or(early) {
        Some(_) => {
            let fmt = |x: Option<f64>| x.map_or("beyond the scan".to_string(), |v| sig(v * 1e9));
            format!(
                "electrostatic cohesion reaches van der Waals at D = {} um at an oxide thickness of {} nm \
                 (68 % band {}–{} nm), with the charge of repeated contacts ({} C/kg at that thickness, breakdown {} C/kg)",
                sig(dia * 1e6),
                fmt(central),
                fmt(early),
                fmt(late),
                sig(max_q),
                sig(qb_m)
            )
        }
        None => format!(
            "no oxide thickness between {} and {} nm makes electrostatic cohesion reach van der Waals at D = {} um: \
             the largest ratio is {} (at {} nm, band high edge); van der Waals ({} N) needs q/m = {} C/kg \
             (point charges) or {} C/kg (conducting cores behind the films) — below the air-breakdown limit \
             ({} C/kg), but a film that never leaks only lets repeated contacts charge a particle up to the \
             contact-potential saturation C_s V_c/m = {} C/kg (ratio {} at {} nm; at breakdown it would be {})",
            sig(lo * 1e9),
            sig(hi * 1e9),
            sig(dia * 1e6),
            sig(max_ratio),
            sig(ds[imax] * 1e9),
            sig(c.vdw),
            sig(needed_point),
            sig(needed_cond),
            sig(qb_m),
            sig(qs_m),
            sig(sat_ratio),
            sig(hi * 1e9),
            sig(bd_ratio)
        ),
    };
    Critical {
        exists: central.is_some() || early.is_some(),
        thickness_nm: central.map(|d| d * 1e9),
        thickness_low_nm: early.map(|d| d * 1e9),
        thickness_high_nm: late.map(|d| d * 1e9),
        scan_nm: (lo * 1e9, hi * 1e9),
        scan_points: n,
        needed_q_per_m_point: needed_point,
        needed_q_per_m_conducting_min: needed_cond,
        max_q_per_m: max_q,
        saturation_q_per_m: qs_m,
        breakdown_q_per_m: qb_m,
        max_force_ratio: max_ratio,
        max_force_ratio_at_nm: ds[imax] * 1e9,
        force_ratio_at_saturation: sat_ratio,
        force_ratio_at_breakdown: bd_ratio,
        statement,
    }
}

/// Packing density and Sa (display units) at q/m values, means and standard errors over seeds.
fn spreading_at(
    sim: &dyn Simulator,
    exec: &dyn Executor,
    model: &PowderModel,
    qms: &[f64],
    seeds: &[u64],
) -> Vec<Result<[(f64, f64); 2], String>> {
    let declared = ModelConfig::declared(model.clone());
    let runs: Vec<RunRequest> = qms
        .iter()
        .flat_map(|&q| {
            let config = if q > 0.0 {
                declared.with(Effect::ElectrostaticCharge, q)
            } else {
                declared.clone()
            };
            seeds.iter().map(move |&s| RunRequest {
                config: config.clone(),
                seed: s,
            })
        })
        .collect();
    let results = exec.run(sim, &runs);
    results
        .chunks(seeds.len().max(1))
        .map(|chunk| {
            let sets = chunk
                .iter()
                .cloned()
                .collect::<Result<Vec<Observables>, String>>()?;
            let mean = Observables::mean(&sets);
            let sd = Observables::sd(&sets);
            let n = sets.len() as f64;
            let mut out = [(0.0, 0.0); 2];
            for (k, o) in [Observable::PackingDensity, Observable::Sa]
                .into_iter()
                .enumerate()
            {
                let m = mean
                    .get(o)
                    .ok_or_else(|| format!("the simulator gave no {o}"))?;
                let s = sd.get(o).unwrap_or(0.0) / n.sqrt();
                out[k] = (o.to_display(m), o.to_display(m + s) - o.to_display(m));
            }
            Ok(out)
        })
        .collect()
}

/// Predicts at `opts.thicknesses_m` for powder `p` (electrics) and declared model `model`
/// (spreading), with thickness laws `laws`.
pub fn predict_oxide(
    p: &Powder,
    plate: &Plate,
    laws: &Laws,
    model: &PowderModel,
    sim: &dyn Simulator,
    exec: &dyn Executor,
    opts: &Options,
) -> Result<OxidePrediction, String> {
    if opts.thicknesses_m.is_empty() {
        return Err("no thickness given".into());
    }
    if opts.seeds == 0 {
        return Err("seeds must be at least 1".into());
    }
    let (dia, dia_source) = match opts.diameter_m {
        Some(d) => (d, "given".to_string()),
        None => (
            model.size.d50_m,
            format!("d50 of the declared model `{}`", model.name),
        ),
    };
    if !(dia.is_finite() && dia > 0.0) {
        return Err(format!("particle diameter must be > 0, got {dia}"));
    }
    let mut rows: Vec<Row> = opts
        .thicknesses_m
        .iter()
        .map(|&d| electrics(p, plate, laws, dia, d))
        .collect();
    // the simulator: declared (q = 0) first, then (low, value, high) per thickness
    let mut qms = vec![0.0];
    for r in &rows {
        qms.extend([
            r.charge_used.low68,
            r.charge_used.value,
            r.charge_used.high68,
        ]);
    }
    let seeds: Vec<u64> = (0..opts.seeds as u64).map(|k| opts.seed + k).collect();
    let res = spreading_at(sim, exec, model, &qms, &seeds);
    let declared = res[0].as_ref().ok().copied();
    for (i, r) in rows.iter_mut().enumerate() {
        let trio = &res[1 + 3 * i..4 + 3 * i];
        match trio.iter().cloned().collect::<Result<Vec<_>, String>>() {
            Ok(v) => {
                let band = |k: usize| {
                    let (m, se) = v[1][k];
                    let lo = v.iter().map(|x| x[k].0).fold(f64::INFINITY, f64::min);
                    let hi = v.iter().map(|x| x[k].0).fold(f64::NEG_INFINITY, f64::max);
                    Band {
                        value: m,
                        low68: lo - se,
                        high68: hi + se,
                    }
                };
                r.spreading.packing_density_pct = Some(band(0));
                r.spreading.sa_um = Some(band(1));
            }
            Err(e) => r.spreading.error = Some(e),
        }
    }
    let crit = critical(p, plate, laws, dia);
    let c = contact(p, plate, dia);
    let mut assumptions = vec![
        format!(
            "charge per contact q_c = k eps0 A V_c/z0 does not depend on the film thickness (z0 = {} nm is the condenser gap of the charging model, not the oxide)",
            sig(p.condenser_gap_m.value * 1e9)
        ),
        "repeated-contact charge: impacts on the grounded steel with no leak between them and none through neighbours (an upper bound)".into(),
        "roughness, Hamaker constant and contact potential do not change with the film thickness".into(),
        format!(
            "the thickness laws are exponential through {} powders; outside {}–{} nm they are extrapolated",
            laws.powders.len(),
            sig(laws.range_m.0 * 1e9),
            sig(laws.range_m.1 * 1e9)
        ),
        format!(
            "packing density and Sa from the simulator `{}` with a uniform q/m equal to the charge at D = {} um",
            sim.name(),
            sig(dia * 1e6)
        ),
    ];
    assumptions.extend(p.assumed_inputs());
    let conclusion = conclude(p, &rows, &crit, declared);
    let (presets, _) = oxide::presets();
    let law_powders = laws
        .powders
        .iter()
        .filter_map(|k| {
            presets
                .iter()
                .find(|x| &x.key == k)
                .map(|x| (k.clone(), x.oxide_thickness_m.value * 1e9))
        })
        .collect();
    Ok(OxidePrediction {
        powder: p.key.clone(),
        diameter_um: dia * 1e6,
        diameter_source: dia_source,
        simulator: sim.name().to_string(),
        seeds: opts.seeds,
        seed: opts.seed,
        tau_law: summary(&laws.tau, "s", laws),
        resistivity_law: summary(&laws.resistivity, "ohm m", laws),
        contact_duration_s: c.t_c,
        charge_per_contact_c: c.q_c,
        rows,
        critical: crit,
        declared_packing_pct: declared.map(|d| d[0].0),
        declared_sa_um: declared.map(|d| d[1].0),
        law_powders,
        measured: measured_points(laws),
        conclusion,
        assumptions,
    })
}

fn conclude(
    p: &Powder,
    rows: &[Row],
    crit: &Critical,
    declared: Option<[(f64, f64); 2]>,
) -> String {
    let first = &rows[0];
    let last = &rows[rows.len() - 1];
    let mut s = format!(
        "{}: from {} to {} nm the film time constant tau rises from {} to {} s and the contact leak time pi eps0 rho from {} to {} s; \
         the charge repeated contacts can leave rises from {} to {} C/kg (saturation {} C/kg, breakdown {} C/kg), \
         and its attraction stays at {}–{} of van der Waals. ",
        p.key.to_uppercase(),
        sig(first.thickness_nm),
        sig(last.thickness_nm),
        sig(first.tau.value),
        sig(last.tau.value),
        sig(first.contact_leak_time.value),
        sig(last.contact_leak_time.value),
        sig(first.charge_used.value),
        sig(last.charge_used.value),
        sig(last.saturation_q_per_m),
        sig(last.breakdown_q_per_m),
        sig(strongest(first).value),
        sig(strongest(last).value),
    );
    let pk: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.spreading.packing_density_pct.map(|b| b.value))
        .collect();
    let sa: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.spreading.sa_um.map(|b| b.value))
        .collect();
    if pk.len() == rows.len() && !pk.is_empty() {
        let span = |v: &[f64]| {
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        };
        let (a, b) = span(&pk);
        let (c, d) = span(&sa);
        s.push_str(&format!(
            "Packing density {:.2}–{:.2} % and Sa {:.2}–{:.2} um over the thicknesses",
            a, b, c, d
        ));
        if let Some(dec) = declared {
            s.push_str(&format!(
                " (declared model without charge: {:.2} %, {:.2} um)",
                dec[0].0, dec[1].0
            ));
        }
        s.push_str(". ");
    }
    let (cp0, cp1) = (first.contact_potential_n, last.contact_potential_n);
    s.push_str(&format!(
        "The contact-potential force across the two films at U = V_c = {} V (assumed; zero between particles of one material,          acting where a particle touches the steel) is {}–{} N, {}–{}x van der Waals, and falls as 1/d: if it acts,          thinner films are the more cohesive ones. ",
        sig(p.contact_potential_v.value),
        sig(cp0),
        sig(cp1),
        sig(cp0 / first.vdw_rough_n),
        sig(cp1 / last.vdw_rough_n)
    ));
    s.push_str(if crit.exists {
        "Critical thickness: "
    } else {
        "No critical thickness: "
    });
    s.push_str(&crit.statement);
    s.push('.');
    s
}

/// The prediction as a JSON value.
pub fn to_json(p: &OxidePrediction) -> serde_json::Value {
    serde_json::to_value(p).unwrap_or(serde_json::Value::Null)
}

/// A plain-text table of the prediction.
pub fn render_text(p: &OxidePrediction) -> String {
    let mut s = format!(
        "Oxide-thickness prediction for {} at D = {} um ({}); packing and Sa from: {}\n",
        p.powder.to_uppercase(),
        sig(p.diameter_um),
        p.diameter_source,
        p.simulator
    );
    s.push_str(&format!(
        "tau law: decay length {} ± {} nm; DC resistivity law: decay length {} ± {} nm (fitted over {}; {}–{} nm)\n",
        sig(p.tau_law.decay_length_nm),
        sig(p.tau_law.decay_length_stderr_nm),
        sig(p.resistivity_law.decay_length_nm),
        sig(p.resistivity_law.decay_length_stderr_nm),
        p.tau_law.fitted_over.join(", "),
        sig(p.tau_law.thickness_range_nm.0),
        sig(p.tau_law.thickness_range_nm.1),
    ));
    s.push_str(&format!(
        "{:>6} {:>22} {:>22} {:>11} {:>11} {:>22} {:>10} {:>20} {:>20} {:>20}\n",
        "d_nm",
        "tau_s [68%]",
        "R_contact_ohm [68%]",
        "q1_C/kg",
        "qrep_C/kg",
        "q_used_C/kg [68%]",
        "q_bd_C/kg",
        "F_es/F_vdW [68%]",
        "packing_% [68%]",
        "Sa_um [68%]"
    ));
    let (b, f2) = (band_sig, band_2dp);
    for r in &p.rows {
        s.push_str(&format!(
            "{:>6} {:>22} {:>22} {:>11} {:>11} {:>22} {:>10} {:>20} {:>20} {:>20}{}\n",
            sig(r.thickness_nm),
            b(&r.tau),
            b(&r.contact_resistance),
            sig(r
                .charge_dc
                .one_contact
                .value
                .max(r.charge_paper.one_contact.value)),
            sig(r.charge_used.value),
            b(&r.charge_used),
            sig(r.breakdown_q_per_m),
            b(&strongest(r)),
            f2(&r.spreading.packing_density_pct),
            f2(&r.spreading.sa_um),
            if r.extrapolated {
                "  (extrapolated)"
            } else {
                ""
            }
        ));
        if let Some(e) = &r.spreading.error {
            s.push_str(&format!("       simulator: {e}\n"));
        }
    }
    s.push_str("(q1: one contact, larger of the two leak-time pictures; qrep/q_used: repeated contacts, the charge the forces and the simulator use; F_es: the stronger of point-charge Coulomb and conducting-core attraction)\n\n");
    s.push_str(&format!("Conclusion: {}\n", p.conclusion));
    s.push_str("Assumptions:\n");
    for a in &p.assumptions {
        s.push_str(&format!("  {a}\n"));
    }
    s
}

/// A band as `value [low68, high68]`, three significant digits.
fn band_sig(x: &Band) -> String {
    format!("{} [{}, {}]", sig(x.value), sig(x.low68), sig(x.high68))
}

/// An optional band with two decimals (percent, µm), `–` where absent.
fn band_2dp(x: &Option<Band>) -> String {
    x.map_or("–".to_string(), |x| {
        format!("{:.2} [{:.2}, {:.2}]", x.value, x.low68, x.high68)
    })
}

/// A Markdown table of the prediction (for reports).
pub fn markdown(p: &OxidePrediction) -> String {
    let mut s = String::from(
        "| d (nm) | τ (s) [68 %] | contact R (Ω) [68 %] | q/m one contact (C/kg) | q/m repeated (C/kg) [68 %] | q/m breakdown (C/kg) | F_es/F_vdW [68 %] | packing (%) [68 %] | Sa (µm) [68 %] |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let (b, f2) = (band_sig, band_2dp);
    for r in &p.rows {
        s.push_str(&format!(
            "| {}{} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            sig(r.thickness_nm),
            if r.extrapolated { "*" } else { "" },
            b(&r.tau),
            b(&r.contact_resistance),
            sig(r
                .charge_dc
                .one_contact
                .value
                .max(r.charge_paper.one_contact.value)),
            b(&r.charge_used),
            sig(r.breakdown_q_per_m),
            b(&strongest(r)),
            f2(&r.spreading.packing_density_pct),
            f2(&r.spreading.sa_um),
        ));
    }
    s.push_str(&format!(
        "\n\\* extrapolated beyond the fitted powders ({}–{} nm). Particle diameter {} µm ({}); packing and Sa from `{}`, {} seed(s).\n",
        sig(p.tau_law.thickness_range_nm.0),
        sig(p.tau_law.thickness_range_nm.1),
        sig(p.diameter_um),
        p.diameter_source,
        p.simulator,
        p.seeds
    ));
    s
}

// ---------------------------------------------------------------- plot

/// Draws the prediction (six panels with 68 % bands) to `path` (.png or .svg). The curves of
/// the electrical panels are evaluated on a fine grid; packing density and Sa at the predicted
/// thicknesses only (each is a simulator run).
pub fn plot(
    pred: &OxidePrediction,
    p: &Powder,
    plate: &Plate,
    laws: &Laws,
    path: &Path,
) -> Result<(), String> {
    use plotters::prelude::*;
    figure::init();
    let format = figure::Format::from_path(path)?;
    let size = (1500, 900);
    let r = match format {
        figure::Format::Svg => draw(
            SVGBackend::new(path, size).into_drawing_area(),
            pred,
            p,
            plate,
            laws,
        ),
        figure::Format::Png => draw(
            BitMapBackend::new(path, size).into_drawing_area(),
            pred,
            p,
            plate,
            laws,
        ),
    };
    r.map_err(|e| format!("{}: cannot draw the plot: {e}", path.display()))
}

struct Series {
    label: String,
    colour: usize,
    pts: Vec<(f64, Band)>,
    dashed: bool,
    /// isolated points with 68 % error bars (measured values), no line.
    markers: bool,
}

fn draw<DB: plotters::prelude::DrawingBackend>(
    root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    pred: &OxidePrediction,
    p: &Powder,
    plate: &Plate,
    laws: &Laws,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
    let root = root
        .titled(
            &format!(
                "{}: predicted effect of oxide thickness (D = {} µm; bands 68 %; packing and Sa: {})",
                pred.powder.to_uppercase(),
                sig(pred.diameter_um),
                pred.simulator
            ),
            (figure::FONT_FAMILY, 20),
        )
        .map_err(|e| format!("{e:?}"))?;
    let panels = root.split_evenly((2, 3));
    let dmin = pred
        .rows
        .iter()
        .map(|r| r.thickness_nm)
        .fold(laws.range_m.0 * 1e9, f64::min);
    let dmax = pred
        .rows
        .iter()
        .map(|r| r.thickness_nm)
        .fold(laws.range_m.1 * 1e9, f64::max);
    let (x0, x1) = (dmin.min(dmax - 1.0).max(0.0), dmax.max(dmin + 1.0));
    let n = 120;
    let dia = pred.diameter_um * 1e-6;
    let grid: Vec<Row> = (0..=n)
        .map(|i| {
            let d = (x0 + (x1 - x0) * i as f64 / n as f64) * 1e-9;
            electrics(p, plate, laws, dia, d)
        })
        .collect();
    let line = |label: &str, colour: usize, get: &dyn Fn(&Row) -> Band, dashed: bool| Series {
        label: label.to_string(),
        colour,
        pts: grid.iter().map(|r| (r.thickness_nm, get(r))).collect(),
        dashed,
        markers: false,
    };
    let flat = |v: f64| Band {
        value: v,
        low68: v,
        high68: v,
    };
    let measured: Vec<(String, f64)> = pred.law_powders.clone();
    let panels_def: Vec<(String, bool, Vec<Series>)> = vec![
        (
            "time constants (s)".into(),
            true,
            vec![
                line("film τ (impedance law)", 0, &|r| r.tau, false),
                line("contact leak π ε0 ρ_DC", 1, &|r| r.contact_leak_time, false),
                line(
                    "Hertz impact duration",
                    7,
                    &|_| flat(pred.contact_duration_s),
                    true,
                ),
            ],
        ),
        (
            "contact film resistance ρ_DC/D (Ω)".into(),
            true,
            vec![line("R_c", 2, &|r| r.contact_resistance, false)],
        ),
        (
            "retained q/m (C/kg)".into(),
            true,
            vec![
                line(
                    "one contact (paper τ)",
                    0,
                    &|r| r.charge_paper.one_contact,
                    false,
                ),
                line(
                    "one contact (π ε0 ρ)",
                    1,
                    &|r| r.charge_dc.one_contact,
                    false,
                ),
                line("repeated contacts (used)", 2, &|r| r.charge_used, false),
                line(
                    "saturation C_s V_c/m",
                    4,
                    &|r| flat(r.saturation_q_per_m),
                    true,
                ),
                line("air breakdown", 7, &|r| flat(r.breakdown_q_per_m), true),
                line(
                    "needed for vdW (cond. cores)",
                    3,
                    &|r| flat(r.needed_q_per_m_conducting),
                    true,
                ),
            ],
        ),
        (
            "electrostatic / van der Waals".into(),
            true,
            vec![
                line("Coulomb ±q / vdW", 0, &|r| r.coulomb_to_vdw, false),
                line(
                    "conducting cores / vdW",
                    1,
                    &|r| r.conducting_core_to_vdw,
                    false,
                ),
                line("equal (ratio 1)", 7, &|_| flat(1.0), true),
            ],
        ),
        (
            "packing density ρ_PB (%)".into(),
            false,
            vec![
                Series {
                    label: "prediction".into(),
                    colour: 0,
                    pts: pred
                        .rows
                        .iter()
                        .filter_map(|r| {
                            r.spreading.packing_density_pct.map(|b| (r.thickness_nm, b))
                        })
                        .collect(),
                    dashed: false,
                    markers: false,
                },
                measured_series(pred, 7, |m| m.packing_density_pct),
            ],
        ),
        (
            "Sa (µm)".into(),
            false,
            vec![
                Series {
                    label: "prediction".into(),
                    colour: 1,
                    pts: pred
                        .rows
                        .iter()
                        .filter_map(|r| r.spreading.sa_um.map(|b| (r.thickness_nm, b)))
                        .collect(),
                    dashed: false,
                    markers: false,
                },
                measured_series(pred, 7, |m| m.sa_um),
            ],
        ),
    ];
    for (area, (title, log, series)) in panels.iter().zip(panels_def.iter()) {
        draw_panel(area, title, *log, series, (x0, x1), &measured)?;
    }
    root.present().map_err(|e| format!("{e:?}"))?;
    Ok(())
}

fn measured_series(
    pred: &OxidePrediction,
    colour: usize,
    get: impl Fn(&MeasuredPoint) -> Option<(f64, f64)>,
) -> Series {
    Series {
        label: format!(
            "paper exp. ({}), ±1σ",
            pred.measured
                .iter()
                .map(|m| m.powder.to_uppercase())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        colour,
        pts: pred
            .measured
            .iter()
            .filter_map(|m| {
                get(m).map(|(v, s)| {
                    (
                        m.thickness_nm,
                        Band {
                            value: v,
                            low68: v - s,
                            high68: v + s,
                        },
                    )
                })
            })
            .collect(),
        dashed: false,
        markers: true,
    }
}

fn draw_panel<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    log: bool,
    series: &[Series],
    (x0, x1): (f64, f64),
    measured: &[(String, f64)],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let vals: Vec<f64> = series
        .iter()
        .flat_map(|s| s.pts.iter().flat_map(|(_, b)| [b.low68, b.value, b.high68]))
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .collect();
    if vals.is_empty() {
        area.draw(&Text::new(
            format!("{title}: no values"),
            (20, 40),
            (figure::FONT_FAMILY, 16),
        ))
        .map_err(|e| format!("{e:?}"))?;
        return Ok(());
    }
    let mut lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if log {
        // keep at most 14 decades so that a vanishing band edge does not flatten the rest
        lo = lo.max(hi * 1e-14);
        lo /= 3.0;
        hi *= 3.0;
    } else {
        let pad = ((hi - lo) * 0.15).max(1e-3 * hi.abs().max(1.0));
        lo -= pad;
        hi += pad;
    }
    let mut b = ChartBuilder::on(area);
    b.caption(title, (figure::FONT_FAMILY, 16))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(62);
    let style = (figure::FONT_FAMILY, 12);
    if log {
        let mut chart = b
            .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
            .map_err(|e| format!("{e:?}"))?;
        chart
            .configure_mesh()
            .x_desc("oxide thickness (nm)")
            .label_style(style)
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()
            .map_err(|e| format!("{e:?}"))?;
        draw_series(&mut chart, series, lo, hi, measured)?;
    } else {
        let mut chart = b
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(|e| format!("{e:?}"))?;
        chart
            .configure_mesh()
            .x_desc("oxide thickness (nm)")
            .label_style(style)
            .y_label_formatter(&|v| format!("{v:.2}"))
            .draw()
            .map_err(|e| format!("{e:?}"))?;
        draw_series(&mut chart, series, lo, hi, measured)?;
    }
    Ok(())
}

fn draw_series<'a, DB, Y>(
    chart: &mut plotters::prelude::ChartContext<
        'a,
        DB,
        plotters::prelude::Cartesian2d<plotters::coord::types::RangedCoordf64, Y>,
    >,
    series: &[Series],
    lo: f64,
    hi: f64,
    measured: &[(String, f64)],
) -> Result<(), String>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    DB::ErrorType: 'static,
    Y: plotters::prelude::Ranged<ValueType = f64>,
{
    use plotters::prelude::*;
    let clamp = |v: f64| v.max(lo).min(hi);
    for (name, d) in measured {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(*d, lo), (*d, hi)],
                4,
                4,
                RGBColor(170, 170, 170).stroke_width(1),
            ))
            .map_err(|e| format!("{e:?}"))?;
        chart
            .draw_series(std::iter::once(Text::new(
                name.to_uppercase(),
                (*d, clamp(hi)),
                (figure::FONT_FAMILY, 11),
            )))
            .map_err(|e| format!("{e:?}"))?;
    }
    for s in series {
        let c = figure::colour(s.colour);
        if s.markers {
            for (x, b) in &s.pts {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(*x, clamp(b.low68)), (*x, clamp(b.high68))],
                        c.stroke_width(2),
                    )))
                    .map_err(|e| format!("{e:?}"))?;
            }
            chart
                .draw_series(
                    s.pts
                        .iter()
                        .map(|(x, b)| TriangleMarker::new((*x, clamp(b.value)), 7, c.filled())),
                )
                .map_err(|e| format!("{e:?}"))?
                .label(s.label.clone())
                .legend(move |(x, y)| TriangleMarker::new((x + 8, y), 6, c.filled()));
            continue;
        }
        if s.pts.iter().any(|(_, b)| b.high68 > b.low68) {
            let mut poly: Vec<(f64, f64)> =
                s.pts.iter().map(|(x, b)| (*x, clamp(b.high68))).collect();
            poly.extend(s.pts.iter().rev().map(|(x, b)| (*x, clamp(b.low68))));
            chart
                .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.18).filled())))
                .map_err(|e| format!("{e:?}"))?;
        }
        let pts: Vec<(f64, f64)> = s.pts.iter().map(|(x, b)| (*x, clamp(b.value))).collect();
        let label = s.label.clone();
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                .map_err(|e| format!("{e:?}"))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                });
        } else {
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(|e| format!("{e:?}"))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2))
                });
            if pts.len() < 30 {
                chart
                    .draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled())))
                    .map_err(|e| format!("{e:?}"))?;
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font((figure::FONT_FAMILY, 11))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| format!("{e:?}"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::{SerialExecutor, Surrogate};

    fn setup(key: &str) -> (Powder, Plate, Laws, PowderModel) {
        let (ps, plate) = oxide::presets();
        let laws = Laws::fit(&ps).unwrap();
        let p = ps.iter().find(|p| p.key == key).unwrap().clone();
        (p, plate, laws, PowderModel::preset(key).unwrap())
    }

    #[test]
    fn at_a_measured_thickness_the_oxide_model_is_reproduced() {
        // two powders fix a two-parameter law exactly: at GA's and PREP's own thickness the
        // prediction must give the oxide model's contact electrics of that powder
        let (ps, plate) = oxide::presets();
        let laws = Laws::fit(&ps).unwrap();
        for p in &ps {
            let d = 100e-6;
            let row = electrics(p, &plate, &laws, d, p.oxide_thickness_m.value);
            let ce = oxide::contact_electrics(p, &plate, d);
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(rel(row.tau.value, p.tau_s.value) < 1e-9, "{}", p.key);
            assert!(rel(row.contact_resistance.value, ce.contact_resistance_ohm) < 1e-9);
            assert!(rel(row.contact_leak_time.value, ce.leak_time_s) < 1e-9);
            assert!(
                rel(
                    row.charge_dc.one_contact.value,
                    ce.retained_q_per_m_c_per_kg
                ) < 1e-6
                    || ce.retained_q_per_m_c_per_kg < 1e-200,
                "{} {} {}",
                p.key,
                row.charge_dc.one_contact.value,
                ce.retained_q_per_m_c_per_kg
            );
            assert!(
                rel(
                    row.charge_paper.one_contact.value,
                    ce.retained_q_per_m_paper_tau_c_per_kg
                ) < 1e-6
            );
            assert!(rel(row.breakdown_q_per_m, ce.breakdown_q_per_m_c_per_kg) < 1e-9);
            assert!(rel(row.saturation_q_per_m, ce.saturation_q_per_m_c_per_kg) < 1e-9);
            assert!(!row.extrapolated);
        }
    }

    #[test]
    fn repeated_contacts_fixed_point() {
        // iterate the recursion q <- (q + q_c (1 - q/q_s)) f and compare with the closed form
        let (q_c, q_s, t_c): (f64, f64, f64) = (1e-16, 3e-15, 6.5e-7);
        for tau in [1e-9, 1e-7, 1e-6, 1e-5, 1e-3] {
            let f: f64 = (-0.5 * t_c / tau).exp();
            let mut q = 0.0;
            for _ in 0..200_000 {
                q = (q + q_c * (1.0 - q / q_s)) * f;
            }
            let (_, one, rep) = kept_charge(q_c, q_s, 1.0, t_c, tau);
            assert!((one - q_c * f).abs() <= 1e-12 * q_c);
            assert!(
                (rep - q).abs() <= 1e-6 * q.max(1e-300),
                "tau {tau}: {rep} vs {q}"
            );
        }
        // a film that never leaks saturates at q_s; a capped charge stops at breakdown
        let (_, _, rep) = kept_charge(q_c, q_s, 1.0, t_c, f64::INFINITY);
        assert!((rep - q_s).abs() < 1e-9 * q_s);
        let (_, _, rep) = kept_charge(q_c, q_s, 1e-15, t_c, f64::INFINITY);
        assert_eq!(rep, 1e-15);
    }

    #[test]
    fn tau_and_charge_rise_with_thickness_and_bands_enclose() {
        let (p, plate, laws, _) = setup("prep");
        let mut prev: Option<Row> = None;
        for d in [5e-9, 10e-9, 15e-9, 20e-9, 25e-9, 30e-9] {
            let r = electrics(&p, &plate, &laws, 67e-6, d);
            for b in [r.tau, r.contact_resistance, r.charge_used, r.coulomb_to_vdw] {
                assert!(b.low68 <= b.value && b.value <= b.high68, "{b:?}");
            }
            if let Some(q) = &prev {
                assert!(r.tau.value > q.tau.value);
                assert!(r.contact_resistance.value > q.contact_resistance.value);
                assert!(r.charge_used.value >= q.charge_used.value);
            }
            assert!(r.charge_used.high68 <= r.saturation_q_per_m * (1.0 + 1e-12));
            prev = Some(r);
        }
        // decay length of tau: (18.9 - 11.4) nm / ln(3.28/0.12)
        let lam = laws.tau.decay_length_m().unwrap().0;
        assert!((lam - 7.5e-9 / (3.28f64 / 0.12).ln()).abs() < 1e-12);
    }

    #[test]
    fn needed_charge_matches_coulomb_closed_form() {
        // point charges: q²/(4π ε0 D²) = F_vdW  <=>  q = D √(4π ε0 F_vdW)
        let (p, plate, laws, _) = setup("ga");
        let c = critical(&p, &plate, &laws, 100e-6);
        let ct = contact(&p, &plate, 100e-6);
        let q = c.needed_q_per_m_point * ct.mass;
        let f = q * q / (4.0 * PI * EPSILON_0 * 1e-8);
        assert!((f / ct.vdw - 1.0).abs() < 1e-9);
        // breakdown q/m at D = 100 µm ≈ 2e-4 C/kg (BRIEF)
        assert!((c.breakdown_q_per_m - 2.0e-4).abs() < 0.1e-4);
        // with the paper's data the charge saturates far below what vdW needs
        assert!(!c.exists, "{}", c.statement);
        assert!(c.statement.contains("no oxide thickness"));
    }

    #[test]
    fn prediction_runs_the_surrogate() {
        let (p, plate, laws, model) = setup("prep");
        let opts = Options {
            thicknesses_m: vec![5e-9, 20e-9],
            diameter_m: None,
            seeds: 2,
            seed: 1,
        };
        let pred = predict_oxide(
            &p,
            &plate,
            &laws,
            &model,
            &Surrogate::default(),
            &SerialExecutor,
            &opts,
        )
        .unwrap();
        assert_eq!(pred.rows.len(), 2);
        for r in &pred.rows {
            let pk = r.spreading.packing_density_pct.unwrap();
            assert!(pk.value > 30.0 && pk.value < 70.0, "{pk:?}");
            assert!(pk.low68 <= pk.value && pk.value <= pk.high68);
        }
        assert!((pred.diameter_um - 67.08).abs() < 0.01);
        assert!(pred.rows[0].extrapolated && pred.rows[1].extrapolated);
    }
}
