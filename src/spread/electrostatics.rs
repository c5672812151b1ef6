//! Electrostatics of the spreading scenario: the engine's charge stage (`dem::charge`) and field
//! stage (`dem::field`) built from the powder's oxide data (`crate::oxide`, `data/oxide.toml`),
//! and what a run reports about them.
//!
//! **Charge stage.** By default the conductor model (`charge_model = "conductor"`,
//! [`dem::charge`]): metal cores under the powder's oxide film (thickness and permittivity from
//! the oxide data) relax to ΔV = V_c across each conducting contact through the film
//! conductance, with the two-conductor capacitance of the touching pair (or of the core against
//! the plate or blade) across the film, and keep the charge a contact holds when it opens. Every
//! touching pair conducts with G = 4 R*/ρ_DC (ρ_DC the powder's four-point-probe DC
//! resistivity, the paper's Fig. 18a; `conductance_law = "holm"` scales it to the contact's own
//! load); the stainless plate and blade are grounded sinks, the optical-glass walls insulate
//! (and, not conducting, neither charge nor drain a particle in the conductor model). V_c
//! between particles of the one powder is 0 (identical cores). With `charge_model =
//! "condenser"`: Δq = k ε0 A_c/z0 (V_c − ΔV) per contact (Matsusaka & Masuda 2003,
//! doi:10.1163/156855203763593958), k, V_c and z0 from the oxide data, one V_c for every wall.
//! Charges are clamped at air breakdown, q ≤ 4π R² ε0 E_c(R) with Peek's corona-onset field
//! of a sphere of the particle's radius (`dem::laws::charge::breakdown_charge`; 23.5 MV/m at
//! R = 50 µm, an extrapolation below the millimetre radii Peek measured).
//!
//! **Field stage.** Coulomb forces between charges within `cutoff_diameters` × D_max (with the
//! conductor model, the force of conducting cores across the films between near neighbours and
//! at the plate, [`dem::field::NearConductors`]), images in the grounded plate, the paper's eq 10 (Feng & Hays 2003, doi:10.1016/j.powtec.2003.08.005)
//! for particles touching it; the far field of the other charges is recomputed every
//! `update_every` steps (the engine's defaults unless `[electrostatics]` sets them).
//!
//! **Reported** (SI inside; the JSON carries units): q/m per particle at the end (mean, sd,
//! percentiles; bed and pile apart), the charge budget (on the particles, to ground, handed to
//! walls by contact, lost to the gas at breakdown), and in the pile at the end of the travel the
//! ratio of the field stage's whole force on a particle (point charges and images, and with the
//! conductor model the near field of the cores across the films and their induced dipoles) to
//! its DMT pull-off against an equal sphere, F_DMT = 4πγR* = 2πγR_i (γ the powder's surface
//! energy).

use dem::charge::{ChargeModel, ConductanceLaw, ConductorContacts};
use dem::field::{FieldSpec, NearConductors};
use dem::laws::EPSILON_0;
use dem::measure::stats;
use dem::prelude::World;
use serde::{Deserialize, Serialize};

use super::SpreadSpec;

/// What [`enable`] switched on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Setup {
    /// The charge model as resolved.
    pub model: ChargeModel,
    /// The field settings as resolved.
    pub field: FieldSpec,
    /// Field cutoff actually used (m).
    pub cutoff_m: f64,
    /// Initial q/m given to every particle (C/kg).
    pub initial_q_per_m_c_kg: f64,
    /// Net initial charge as given, before the breakdown cap (C).
    pub initial_c: f64,
    /// Contact leak time π ε0 ρ_DC (s).
    pub contact_leak_time_s: f64,
    /// DC resistivity of the powder (Ω m).
    pub dc_resistivity_ohm_m: f64,
    /// Where each constant came from, and what is approximated.
    pub notes: Vec<String>,
}

/// Builds the charge and field stages on `world` from the scenario's oxide data and knobs,
/// and gives the initial charge. Errors name the key.
pub fn enable(world: &mut World, spec: &SpreadSpec) -> Result<Setup, String> {
    let (ox, _plate) = crate::oxide::resolve_powder(&spec.powder.oxide)
        .map_err(|e| format!("powder.oxide: {e}"))?;
    let c = &spec.charge;
    let mut cond = ox.condenser();
    let mut notes = vec![format!(
        "oxide data: data/oxide.toml [{}] (k {}, V_c {} V, z0 {} m, rho_DC {} ohm m; k, V_c and z0 are assumed there)",
        ox.key,
        cond.efficiency,
        cond.contact_potential_v,
        cond.gap_m,
        ox.dc_resistivity_ohm_m.value
    )];
    let mut charging = true;
    if let Some(k) = c.charging_efficiency {
        if k > 0.0 {
            cond.efficiency = k;
        } else {
            charging = false;
        }
        notes.push(format!(
            "electrostatics.charging_efficiency = {k} (scenario)"
        ));
    }
    if let Some(v) = c.contact_potential_v {
        cond.contact_potential_v = v;
        notes.push(format!(
            "electrostatics.contact_potential_v = {v} V (scenario)"
        ));
    }
    if let Some(z) = c.condenser_gap_m {
        cond.gap_m = z;
        notes.push(format!("electrostatics.condenser_gap_m = {z} m (scenario)"));
    }
    let rho = match c.dc_resistivity_ohm_m {
        Some(r) => {
            notes.push(format!(
                "electrostatics.dc_resistivity_ohm_m = {r} ohm m (scenario; the oxide data's {})",
                ox.dc_resistivity_ohm_m.value
            ));
            r
        }
        None => ox.dc_resistivity_ohm_m.value,
    };
    let mut model = ChargeModel::new(cond, rho);
    model.grounded = vec!["plate".into(), "blade".into()];
    model.breakdown = c.breakdown;
    model.charging = charging;
    let film = (c.charge_model.as_deref() != Some("condenser")).then(|| ConductorContacts {
        thickness_m: ox.oxide_thickness_m.value,
        permittivity: ox.oxide_permittivity.value,
    });
    model.conductor = film;
    // V_c per surface (data/contact_potentials.toml) unless the scenario sets one for all walls
    let walls_vc: Vec<(String, f64)> = match c.contact_potential_v {
        Some(v) => ["plate", "blade", "glass y=0", "glass y=W"]
            .iter()
            .map(|w| (w.to_string(), v))
            .collect(),
        None => {
            let vc = crate::oxide::contact_potentials_of(&ox);
            notes.push(format!(
                "contact potentials: data/contact_potentials.toml [{}]: plate {} V, blade {} V, glass walls {} V, particle-particle {} V ({})",
                ox.key,
                vc.plate.value,
                vc.blade.value,
                vc.glass_wall.value,
                vc.particle.value,
                {
                    let assumed: Vec<&str> = vc
                        .entries()
                        .into_iter()
                        .filter(|(_, q)| q.assumed)
                        .map(|(k, _)| k)
                        .collect();
                    format!("assumed: {}", assumed.join(", "))
                }
            ));
            model.particle_contact_potential_v = 0.0;
            vec![
                ("plate".into(), vc.plate.value),
                ("blade".into(), vc.blade.value),
                ("glass y=0".into(), vc.glass_wall.value),
                ("glass y=W".into(), vc.glass_wall.value),
            ]
        }
    };
    let names: Vec<&str> = world.walls.iter().map(|w| w.name.as_str()).collect();
    model.wall_contact_potential_v = walls_vc
        .into_iter()
        .filter(|(w, _)| names.contains(&w.as_str()))
        .collect();
    if c.conductance_law.as_deref() == Some("holm") {
        // the pressed cell: 10 N on the powder in the measuring cylinder (paper §2.2)
        let d = ox.cell_diameter_m.value;
        let p_cell = 10.0 / (std::f64::consts::PI * 0.25 * d * d);
        model.conductance_law = ConductanceLaw::Holm {
            cell_pressure_pa: p_cell,
        };
        notes.push(format!(
            "contact conductance: Holm's constriction, G = (4/rho_DC) a (E*/(12 P))^(1/3) with a the Hertz contact radius at the contact's own load and P = {p_cell:.4e} Pa the pressed cell's (10 N, paper section 2.2, on a cylinder of diameter {d} m, assumed in the oxide data)"
        ));
    } else {
        notes.push("contact conductance: G = 4 R*/rho_DC, the simple-cubic chain at the pressed cell's load (not scaled to the contact's own load; `conductance_law = \"holm\"` scales it)".into());
    }
    match film {
        Some(f) => {
            notes.push(format!(
                "charge model: conductor. Metal cores under the oxide film (t = {} m, eps_r = {}, data/oxide.toml) relax to dV = V_c across each conducting contact through the film conductance, with the two-conductor capacitance of the touching pair (or of the core against the plate or blade) across the film; the charge a contact holds when it opens stays. 0 between particles of this one powder (identical cores); the glass walls do not conduct, so contacts with them neither charge nor drain (their V_c is not used)",
                f.thickness_m, f.permittivity
            ));
            notes.push("near field: between neighbours within half a radius, and for a particle on the plate, the force of conducting cores across the films replaces the point-charge force (refreshed with the held field)".into());
        }
        None => {
            notes.push(
                "charge model: condenser (dq = k eps0 A_c/z0 (V_c - dV) per contact, point charges), V_c per wall".into(),
            );
        }
    }
    notes.push(
        "grounded: the stainless plate and blade (charge sinks); the optical-glass walls insulate"
            .into(),
    );
    notes.push("images: in the grounded plate throughout, and in the grounded blade's leading face (a plane, the engine's corner images) while it moves; not modelled: polarisation of the glass walls, the far field beyond the cutoff (engine)".into());
    world
        .enable_charge(model.clone())
        .map_err(|e| format!("electrostatics: {e}"))?;
    // While the pile settles the blade is at rest and has no leading face for the engine's
    // blade images: none until the blade moves ([`start_blade_images`]).
    let mut field = FieldSpec {
        image_plane: Some("plate".into()),
        image_blade: Some(String::new()),
        conductors: film.map(|f| NearConductors::new(f.thickness_m, f.permittivity)),
        ..FieldSpec::default()
    };
    if let Some(k) = c.field_cutoff_diameters {
        field.cutoff_diameters = k;
    }
    if let Some(k) = c.field_update_every {
        field.update_every = k;
    }
    if let Some(k) = c.field_kernel {
        field.kernel = k;
    }
    if c.initial_q_per_m_c_kg != 0.0 {
        world.set_initial_charge(c.initial_q_per_m_c_kg, c.initial_bipolar, spec.seed);
        notes.push(format!(
            "initial charge: q/m = {} C/kg on every particle{}, capped at air breakdown (Peek's surface field of each particle's radius, extrapolated below millimetre radii) by the charge stage's first step (the excess counted as lost to the gas)",
            c.initial_q_per_m_c_kg,
            if c.initial_bipolar {
                " with random signs"
            } else {
                ""
            }
        ));
    }
    world
        .enable_field(field.clone())
        .map_err(|e| format!("electrostatics: {e}"))?;
    let cutoff_m = world.field.as_ref().map_or(0.0, |f| f.cutoff_m);
    let initial_c = world.spheres.charge.iter().sum();
    Ok(Setup {
        model,
        field,
        cutoff_m,
        initial_q_per_m_c_kg: c.initial_q_per_m_c_kg,
        initial_c,
        contact_leak_time_s: std::f64::consts::PI * EPSILON_0 * rho,
        dc_resistivity_ohm_m: rho,
        notes,
    })
}

/// Once the blade moves: the field stage again with images in the grounded blade's leading
/// face (the engine's default for a grounded, moving blade named "blade").
pub fn start_blade_images(world: &mut World, setup: &mut Setup) -> Result<(), String> {
    let field = FieldSpec {
        image_blade: None,
        ..setup.field.clone()
    };
    world
        .enable_field(field.clone())
        .map_err(|e| format!("electrostatics (blade images): {e}"))?;
    setup.field = field;
    Ok(())
}

/// Quantiles of a sample.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct Quantiles {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// 10th percentile.
    pub p10: f64,
    /// Median.
    pub p50: f64,
    /// 90th percentile.
    pub p90: f64,
    /// Largest value.
    pub max: f64,
}

impl Quantiles {
    /// Of `x` (zeros for an empty sample).
    pub fn of(x: &[f64]) -> Quantiles {
        let q = |p| stats::quantile(x, p).unwrap_or(0.0);
        Quantiles {
            n: x.len(),
            mean: stats::mean(x).unwrap_or(0.0),
            sd: stats::sd(x).unwrap_or(0.0),
            p10: q(0.1),
            p50: q(0.5),
            p90: q(0.9),
            max: x.iter().copied().fold(f64::NEG_INFINITY, f64::max).max(0.0),
        }
    }
}

/// Electrostatic force over DMT pull-off, per pile particle at the end of the travel.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct ForceRatio {
    /// F_es/F_DMT over the charged pile particles.
    pub ratio: Quantiles,
    /// |F_es| (N) over the same particles.
    pub electrostatic_n: Quantiles,
    /// Pile particles with F_es > F_DMT.
    pub above_one: usize,
}

/// The ratio of the electrostatic force to the DMT pull-off for the particles ahead of the
/// blade's front face `x_front` (the pile): the field stage's whole force on each charged
/// particle ([`World::field_forces`]: the held field of the other charges, the own image in the
/// plate, and with the conductor model the near field of the cores and their induced dipoles).
pub fn force_ratio_in_pile(world: &World, x_front: f64, surface_energy: f64) -> ForceRatio {
    let s = &world.spheres;
    let Some(forces) = world.field_forces() else {
        return ForceRatio::default();
    };
    let (mut ratio, mut fes) = (Vec::new(), Vec::new());
    for i in 0..s.len() {
        if s.x[i][0] < x_front || s.charge[i] == 0.0 {
            continue;
        }
        let force = forces[i];
        let fm = (force[0].powi(2) + force[1].powi(2) + force[2].powi(2)).sqrt();
        let dmt = 2.0 * std::f64::consts::PI * surface_energy * s.radius[i];
        fes.push(fm);
        if dmt > 0.0 {
            ratio.push(fm / dmt);
        }
    }
    ForceRatio {
        above_one: ratio.iter().filter(|&&r| r > 1.0).count(),
        ratio: Quantiles::of(&ratio),
        electrostatic_n: Quantiles::of(&fes),
    }
}

/// What a run with electrostatics reports (SI units; the JSON summary converts).
#[derive(Debug, Clone, Serialize)]
pub struct ElectrostaticsReport {
    /// The stages as switched on.
    pub setup: Setup,
    /// q/m of every particle (body) at the end (C/kg).
    pub q_per_m: Quantiles,
    /// |q/m| of every particle at the end (C/kg).
    pub abs_q_per_m: Quantiles,
    /// q/m of the bed particles (behind the blade) at the end (C/kg).
    pub bed_q_per_m: Quantiles,
    /// q/m of the pile particles (at or ahead of the blade) at the end (C/kg).
    pub pile_q_per_m: Quantiles,
    /// Net charge on the particles at the end (C).
    pub particles_c: f64,
    /// Charge that left through the grounded plate and blade (C, signed: what the particles lost).
    pub to_ground_c: f64,
    /// Charge handed to walls by contact charging (C).
    pub to_walls_c: f64,
    /// Charge removed by the breakdown cap (C).
    pub to_gas_c: f64,
    /// Net charge given at the start (C). Budget: particles = initial − to_walls − to_ground − to_gas.
    pub initial_c: f64,
    /// Charge lost to ground per inserted mass (C/kg).
    pub to_ground_per_mass_c_kg: f64,
    /// Spheres (clump members one by one) whose charge is at the breakdown cap.
    pub at_breakdown: usize,
    /// Electrostatic force over DMT pull-off in the pile at the end of the travel.
    pub pile_force_ratio: ForceRatio,
    /// Full field evaluations.
    pub field_updates: u64,
    /// Wall time in the charge stage (s).
    pub charge_stage_s: f64,
    /// Wall time in the field stage (s).
    pub field_stage_s: f64,
}

/// The report at the end of a run.
#[allow(clippy::too_many_arguments)]
pub fn report(
    setup: Setup,
    world: &World,
    q: &[f64],
    m: &[f64],
    x: &[[f64; 3]],
    body: &[usize],
    x_rear_end: f64,
    inserted_kg: f64,
    pile_force_ratio: ForceRatio,
) -> ElectrostaticsReport {
    let n = q.len().min(m.len()).min(x.len()).min(body.len());
    // per body: a clump's charge is the sum over its members
    let nb = body.iter().take(n).map(|&b| b + 1).max().unwrap_or(0);
    let (mut bq, mut bm, mut bx) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
    for i in 0..n {
        bq[body[i]] += q[i];
        bm[body[i]] += m[i];
        bx[body[i]] += m[i] * x[i][0];
    }
    let (mut all, mut abs, mut bed, mut pile) = (vec![], vec![], vec![], vec![]);
    for k in 0..nb {
        let v = bq[k] / bm[k];
        if !v.is_finite() {
            continue;
        }
        all.push(v);
        abs.push(v.abs());
        if bx[k] / bm[k] < x_rear_end {
            bed.push(v);
        } else {
            pile.push(v);
        }
    }
    let mut at_breakdown = 0;
    for i in 0..n {
        let r = world.spheres.radius.get(i).copied().unwrap_or(0.0);
        let cap = dem::laws::charge::breakdown_charge(r);
        if q[i].abs() >= cap * (1.0 - 1e-9) {
            at_breakdown += 1;
        }
    }
    let st = world.charge.as_ref();
    let initial_c = setup.initial_c;
    let to_ground_c = st.map_or(0.0, |c| c.to_ground_c);
    ElectrostaticsReport {
        q_per_m: Quantiles::of(&all),
        abs_q_per_m: Quantiles::of(&abs),
        bed_q_per_m: Quantiles::of(&bed),
        pile_q_per_m: Quantiles::of(&pile),
        particles_c: q.iter().sum(),
        to_ground_c,
        to_walls_c: st.map_or(0.0, |c| c.to_walls_c),
        to_gas_c: st.map_or(0.0, |c| c.to_gas_c),
        initial_c,
        to_ground_per_mass_c_kg: if inserted_kg > 0.0 {
            to_ground_c / inserted_kg
        } else {
            0.0
        },
        at_breakdown,
        pile_force_ratio,
        field_updates: world.field.as_ref().map_or(0, |f| f.updates),
        charge_stage_s: st.map_or(0.0, |c| c.time_s),
        field_stage_s: world.field.as_ref().map_or(0.0, |f| f.time_s),
        setup,
    }
}
