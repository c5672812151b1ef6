//! The prediction chain over oxide thickness (module doc of [`crate::predict`]).

use crate::closure::close::run_means;
use crate::closure::{Effect, Executor, ModelConfig, Observable, PowderModel, Simulator};
use crate::cohesion::vdw_laws;
use crate::oxide::{self, sig, LawKind, Plate, Powder, ThicknessLaw};
use dem::laws::charge as ch;
use dem::laws::electrostatic as es;
use dem::laws::EPSILON_0;
use serde::Serialize;
use std::f64::consts::PI;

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
    /// the charge a contact with the grounded plate leaves on the metal core,
    /// min(C_plate(d) |V_c|, q_b)/m (films touching, no leak after separation; no band: its
    /// inputs V_c and ε_r are assumed values). Drives the force ratios and the simulator.
    #[serde(rename = "charge_used_q_per_m_C_per_kg")]
    pub charge_used: Band,
    #[serde(rename = "breakdown_q_per_m_C_per_kg")]
    pub breakdown_q_per_m: f64,
    /// C_plate(d) |V_c|/m, the conductor saturation at this thickness, C/kg.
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
    /// how the force ratio meets 1 over the scan: `rises` (above the critical thickness),
    /// `falls` (below it), `everywhere` (at every thickness scanned) or `nowhere`.
    pub crossing: String,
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
    /// largest charge used over the scan (band high edge).
    #[serde(rename = "max_q_per_m_C_per_kg")]
    pub max_q_per_m: f64,
    /// conductor saturation C_plate |V_c|/m at the largest thickness of the scan.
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
pub(super) struct Contact {
    pub(super) radius: f64,
    pub(super) mass: f64,
    pub(super) t_c: f64,
    pub(super) q_c: f64,
    /// |V_c| against the plate, V.
    pub(super) v_c: f64,
    pub(super) q_b: f64,
    pub(super) vdw: f64,
}

pub(super) fn contact(p: &Powder, plate: &Plate, dia: f64) -> Contact {
    let r = 0.5 * dia;
    let m = p.mass(dia);
    let e_plate = p.e_eff_plate(plate);
    let v = p.impact_speed_m_s.value;
    let impact = dem::laws::hertz::HertzImpact {
        e_star: e_plate,
        r_eff: r,
        m_eff: m,
        speed: v,
    };
    let t_c = impact.duration();
    let area = impact.max_area();
    let q_c = p.condenser().transfer(area, 0.0).abs();
    let v_c = oxide::contact_potentials_of(p).plate.value.abs();
    let q_b = ch::breakdown_charge(r);
    let (_, rough) = vdw_laws(p);
    Contact {
        radius: r,
        mass: m,
        t_c,
        q_c,
        v_c,
        q_b,
        vdw: rough.pair_attraction(0.25 * dia, 0.0),
    }
}

/// The conductor saturation at film thickness `d`: C_plate(d) |V_c|, C.
pub(super) fn saturation(p: &Powder, c: &Contact, d: f64) -> f64 {
    p.plate_contact_capacitance(2.0 * c.radius, d) * c.v_c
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

fn picture(c: &Contact, q_s: f64, tau: Band) -> ChargePicture {
    let per = |t: f64| kept_charge(c.q_c, q_s, c.q_b, c.t_c, t);
    ChargePicture {
        leak_time: tau,
        retained_fraction: tau.map(|t| per(t).0),
        one_contact: tau.map(|t| per(t).1 / c.mass),
        repeated: tau.map(|t| per(t).2 / c.mass),
    }
}

/// Electrical and force quantities at thickness `d` (m) — everything but the simulator.
pub(super) fn electrics(p: &Powder, plate: &Plate, laws: &Laws, dia: f64, d: f64) -> Row {
    let c = contact(p, plate, dia);
    let tau = Laws::band(&laws.tau, d);
    let rho = Laws::band(&laws.resistivity, d);
    let leak = rho.map(|r| PI * EPSILON_0 * r);
    let q_s = saturation(p, &c, d);
    let dc = picture(&c, q_s, leak);
    let paper = picture(&c, q_s, tau);
    let q_used = q_s.min(c.q_b) / c.mass;
    let used = Band {
        value: q_used,
        low68: q_used,
        high68: q_used,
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
        saturation_q_per_m: q_s / c.mass,
        vdw_rough_n: c.vdw,
        coulomb_n: coulomb,
        conducting_core_n: cond,
        contact_potential_n: es::contact_potential_attraction(0.25 * dia, c.v_c, 2.0 * d / eps_r),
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
pub(super) fn strongest(r: &Row) -> Band {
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

/// Where a force ratio meets 1 over the scan.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reach {
    /// below 1 at every thickness
    Nowhere,
    /// at or above 1 at every thickness
    Everywhere,
    /// below 1 at the thin end, reaches 1 at this thickness
    Rises(f64),
    /// at or above 1 at the thin end, falls below 1 at this thickness
    Falls(f64),
}

impl Reach {
    fn thickness(self) -> Option<f64> {
        match self {
            Reach::Rises(d) | Reach::Falls(d) => Some(d),
            _ => None,
        }
    }
}

fn first_crossing(ds: &[f64], ratios: &[f64]) -> Reach {
    let start_above = ratios[0] >= 1.0;
    for i in 1..ds.len() {
        if (ratios[i] >= 1.0) != start_above {
            // linear interpolation of ln(ratio) between the bracketing points
            let (r0, r1) = (ratios[i - 1].max(1e-300).ln(), ratios[i].max(1e-300).ln());
            let t = if r1 != r0 { -r0 / (r1 - r0) } else { 1.0 };
            let d = ds[i - 1] + t.clamp(0.0, 1.0) * (ds[i] - ds[i - 1]);
            return if start_above {
                Reach::Falls(d)
            } else {
                Reach::Rises(d)
            };
        }
    }
    if start_above {
        Reach::Everywhere
    } else {
        Reach::Nowhere
    }
}

pub(super) fn critical(p: &Powder, plate: &Plate, laws: &Laws, dia: f64) -> Critical {
    let (lo, hi, n) = SCAN_M;
    let ds: Vec<f64> = (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect();
    let rows: Vec<Row> = ds
        .iter()
        .map(|&d| electrics(p, plate, laws, dia, d))
        .collect();
    let band: Vec<Band> = rows.iter().map(strongest).collect();
    let reach = first_crossing(&ds, &band.iter().map(|b| b.value).collect::<Vec<_>>());
    let central = reach.thickness();
    let early = first_crossing(&ds, &band.iter().map(|b| b.high68).collect::<Vec<_>>()).thickness();
    let late = first_crossing(&ds, &band.iter().map(|b| b.low68).collect::<Vec<_>>()).thickness();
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
    let q_s_hi = saturation(p, &c, hi);
    let sat_ratio = ratio_at(q_s_hi.min(c.q_b));
    let bd_ratio = ratio_at(c.q_b);
    let qs_m = q_s_hi / c.mass;
    let qb_m = c.q_b / c.mass;
    let (q_lo, q_hi) = (
        rows.last().map_or(0.0, |r| r.charge_used.value),
        rows.first().map_or(0.0, |r| r.charge_used.value),
    );
    let (min_ratio, imin) = band
        .iter()
        .enumerate()
        .fold((f64::INFINITY, 0), |(bv, bi), (i, b)| {
            if b.value < bv {
                (b.value, i)
            } else {
                (bv, bi)
            }
        });
    // the assumptions that decide the verdict, stated with it
    let deciding = format!(
        "the charge is what a contact with the grounded steel leaves on the metal core, C_plate V_c/m = {}–{} C/kg \
         over the scan (V_c = {} V, assumed; films touching at separation; no leak after separation; \
         capped by Peek's surface field, {} C/kg, extrapolated below millimetre radii), acting as a ±q pair on a \
         touching neighbour",
        sig(q_lo),
        sig(q_hi),
        sig(c.v_c),
        sig(qb_m)
    );
    let fmt = |x: Option<f64>| x.map_or("beyond the scan".to_string(), |v| sig(v * 1e9));
    let statement = match reach {
        Reach::Rises(_) => format!(
            "electrostatic cohesion reaches van der Waals at D = {} um above an oxide thickness of {} nm \
             (68 % band {}–{} nm); {}",
            sig(dia * 1e6),
            fmt(central),
            fmt(early),
            fmt(late),
            deciding
        ),
        Reach::Falls(_) => format!(
            "electrostatic attraction exceeds van der Waals at D = {} um for films thinner than {} nm and falls \
             below it above (ratio {} at {} nm, {} at {} nm): the critical thickness is an upper bound, thinner films \
             are the more cohesive; {}",
            sig(dia * 1e6),
            fmt(central),
            sig(max_ratio),
            sig(ds[imax] * 1e9),
            sig(min_ratio),
            sig(ds[imin] * 1e9),
            deciding
        ),
        Reach::Everywhere => format!(
            "electrostatic attraction exceeds van der Waals at D = {} um at every thickness from {} to {} nm \
             (ratio {} at {} nm down to {} at {} nm), so no thickness separates cohesive from non-cohesive films and \
             the attraction weakens as the film thickens; van der Waals ({} N) needs q/m = {} C/kg (point charges) \
             or {} C/kg (conducting cores behind the films); {}",
            sig(dia * 1e6),
            sig(lo * 1e9),
            sig(hi * 1e9),
            sig(max_ratio),
            sig(ds[imax] * 1e9),
            sig(min_ratio),
            sig(ds[imin] * 1e9),
            sig(c.vdw),
            sig(needed_point),
            sig(needed_cond),
            deciding
        ),
        Reach::Nowhere => format!(
            "no oxide thickness between {} and {} nm makes electrostatic cohesion reach van der Waals at D = {} um: \
             the largest ratio is {} (at {} nm); van der Waals ({} N) needs q/m = {} C/kg \
             (point charges) or {} C/kg (conducting cores behind the films), below the air-breakdown limit \
             ({} C/kg), but {} (ratio {} at {} nm; at breakdown it would be {})",
            sig(lo * 1e9),
            sig(hi * 1e9),
            sig(dia * 1e6),
            sig(max_ratio),
            sig(ds[imax] * 1e9),
            sig(c.vdw),
            sig(needed_point),
            sig(needed_cond),
            sig(qb_m),
            deciding,
            sig(sat_ratio),
            sig(hi * 1e9),
            sig(bd_ratio)
        ),
    };
    Critical {
        exists: reach != Reach::Nowhere,
        crossing: match reach {
            Reach::Nowhere => "nowhere",
            Reach::Everywhere => "everywhere",
            Reach::Rises(_) => "rises",
            Reach::Falls(_) => "falls",
        }
        .into(),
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
    let configs: Vec<ModelConfig> = qms
        .iter()
        .map(|&q| {
            if q > 0.0 {
                declared.with(Effect::ElectrostaticCharge, q)
            } else {
                declared.clone()
            }
        })
        .collect();
    let obs = [Observable::PackingDensity, Observable::Sa];
    let n = seeds.len() as f64;
    run_means(sim, exec, &configs, seeds, &obs)
        .into_iter()
        .map(|r| {
            let (mean, sd) = r?;
            let mut out = [(0.0, 0.0); 2];
            for (k, o) in obs.into_iter().enumerate() {
                let (m, s) = (mean[k], sd[k] / n.sqrt());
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
    let vc = oxide::contact_potentials_of(p);
    let mut assumptions = vec![
        format!(
            "the charge used is C_plate(d) |V_c| of the metal core against the grounded plate at the film gap \
             (sphere–plane capacitance, the film in series, the plate's own passive film left out), V_c = {} V \
             against the plate ({}): the charge a conductor holds at Delta V = V_c, kept whole after \
             separation (no leak), capped by Peek's surface field (extrapolated below millimetre radii)",
            sig(vc.plate.value),
            vc.plate.source
        ),
        "the force ratios take that charge as a ±q pair on touching neighbours; two particles of one powder have no contact potential (symmetry), so such a pair needs particles charged with opposite signs elsewhere".into(),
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
    assumptions.extend(vc.assumed_lines());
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
    let leaking = rows
        .iter()
        .map(|r| {
            r.charge_dc
                .repeated
                .value
                .max(r.charge_paper.repeated.value)
        })
        .fold(0.0, f64::max);
    let mut s = format!(
        "{}: from {} to {} nm the film time constant tau rises from {} to {} s and the contact leak time pi eps0 rho from {} to {} s; \
         the charge a contact with the grounded steel leaves on the metal core (C_plate V_c/m at the film gap, V_c = {} V assumed, \
         films touching, no leak after separation) goes from {} to {} C/kg (breakdown {} C/kg, Peek), \
         and its attraction as a ±q pair is {}–{} of van der Waals; the insulator-style condenser pictures with the film's leak \
         leave at most {} C/kg. ",
        p.key.to_uppercase(),
        sig(first.thickness_nm),
        sig(last.thickness_nm),
        sig(first.tau.value),
        sig(last.tau.value),
        sig(first.contact_leak_time.value),
        sig(last.contact_leak_time.value),
        sig(oxide::contact_potentials_of(p).plate.value),
        sig(first.charge_used.value),
        sig(last.charge_used.value),
        sig(last.breakdown_q_per_m),
        sig(strongest(first).value),
        sig(strongest(last).value),
        sig(leaking),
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
        "The contact-potential force across the two films at U = V_c = {} V (assumed; zero between particles of one material, \
         acting where a particle touches the steel) is {}–{} N, {}–{}x van der Waals, and falls as 1/d: if it acts, \
         thinner films are the more cohesive ones. ",
        sig(oxide::contact_potentials_of(p).plate.value),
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
