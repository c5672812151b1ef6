//! The triboelectric charge stage: condenser charging per contact and relaxation through the
//! oxide films, once per step after the contact loop.
//!
//! **Charging** (Matsusaka & Masuda 2003, doi:10.1163/156855203763593958; the law is
//! [`crate::laws::charge::CondenserModel`]): per particle–particle and particle–wall contact,
//! Δq_i = k · ε0 A_c/z0 · (V_c − ΔV), ΔV = q_i/C_i − q_j/C_j (walls at V = 0), C = 4π ε0 R,
//! added as the contact area grows beyond the largest area reached so far in this contact
//! (so a contact charges once, by its peak area). The area uses the **physical** modulus
//! ([`crate::contact::PairCoeffs::e_star_physical`]), never the softened one:
//! A_c = max(A_load, A_impact) with
//! - A_load = π (3 F R*/(4 E*_phys))^(2/3), F the elastic Hertz force of the simulated contact
//!   (a load-controlled contact: the force, not the overlap, is what softening preserves);
//! - A_impact = π R* δ_max(v0, E*_phys), the peak area of a physical Hertz impact at the normal
//!   approach speed v0 recorded at first touch (an impact: the soft run's peak force is too low).
//!
//! V_c: `contact_potential_v` for particle–wall contacts (positive: charge flows onto the
//! particle), `particle_contact_potential_v` between particles of different materials (onto
//! the one with the lower material index); 0 between particles of one material.
//!
//! **Relaxation** ([`crate::laws::charge::relax`], backward Euler on the contact graph, stable at
//! any step): every touching particle pair conducts with G = g · R* (g = 4/ρ_DC, the
//! simple-cubic-chain contact conductance per unit effective radius, docs/electrostatics.md),
//! every contact with a grounded wall is a sink with G = g · R; insulating walls (glass) do not
//! conduct. With `impact_time = "physical"` (default) a contact that began as an impact conducts
//! at G · t_c,phys/t_c,sim for its first t_c,sim (the simulated Hertz duration at v0): a softened
//! contact lasts (E/E_sim)^(2/5) times longer than the real one, and without this rescaling a
//! bounce would leak that much more charge. Resting contacts (after t_c,sim) conduct at G.
//!
//! **Breakdown**: after relaxation every charge is clamped to ±4π R² ε0 E_b (air breakdown);
//! the excess is counted in [`ChargeStage::to_gas_c`].
//!
//! Per-contact state ([`ContactCharge`]: first-touch speed, largest area, time in contact) is
//! kept beside the neighbour list, re-keyed by particle ids when the list is rebuilt;
//! per-particle history (net charge gained by contact charging, contacts begun) appears in the
//! VTK frames as `charge_transferred_C` and `charge_contacts`.

use crate::laws::charge::{
    clamp_to_breakdown, hertz_contact_duration, hertz_impact_max_area, relax_to, self_capacitance,
    CondenserModel, Conductor, RelaxScratch, Sink,
};
use crate::vec3::{dot, sub};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Scenario `[charge]` (everything except `from_json`, which the scenario reader resolves).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChargeModel {
    /// Condenser model: efficiency k, contact potential V_c (particle–wall), gap z0.
    pub condenser: CondenserModel,
    /// V_c between particles of different materials, V (0 for one material).
    pub particle_contact_potential_v: f64,
    /// Contact conductance per unit effective radius g = 4/ρ_DC, S/m.
    pub conductance_per_reff_s_per_m: f64,
    /// Names of the grounded walls (sinks); every other wall is insulating.
    pub grounded: Vec<String>,
    /// Clamp charges at air breakdown.
    pub breakdown: bool,
    /// Rescale the conduction time of impacts to the physical contact duration.
    pub impact_time_physical: bool,
    /// Relative residual of the relaxation solve.
    pub tolerance: f64,
    /// Contact charging on (false: relaxation and breakdown only, e.g. to follow the decay
    /// of a given initial charge).
    pub charging: bool,
}

impl ChargeModel {
    /// A model from the condenser constants and the powder's DC resistivity (Ω·m); plate and
    /// blade grounded ("plate", "blade"), breakdown on, physical impact time, tolerance 1e-6.
    pub fn new(condenser: CondenserModel, dc_resistivity_ohm_m: f64) -> Self {
        ChargeModel {
            condenser,
            particle_contact_potential_v: 0.0,
            conductance_per_reff_s_per_m: 4.0 / dc_resistivity_ohm_m,
            grounded: vec!["plate".into(), "blade".into()],
            breakdown: true,
            impact_time_physical: true,
            tolerance: 1e-6,
            charging: true,
        }
    }

    /// Checks the ranges once.
    pub fn validate(&self) -> Result<(), String> {
        self.condenser
            .validate()
            .map_err(|e| format!("charge: {e}"))?;
        if !self.particle_contact_potential_v.is_finite() {
            return Err("charge.particle_contact_potential_v must be finite".into());
        }
        let g = self.conductance_per_reff_s_per_m;
        if !(g.is_finite() && g >= 0.0) {
            return Err(format!(
                "charge: contact conductance per R* must be finite and >= 0 S/m, got {g}"
            ));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(format!(
                "charge.tolerance must be in (0, 1), got {}",
                self.tolerance
            ));
        }
        Ok(())
    }
}

/// State of one contact for charging.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactCharge {
    /// In contact at the last charge step.
    pub active: bool,
    /// Normal approach speed at first touch, m/s.
    pub v0: f64,
    /// Largest contact area so far, m² (physical modulus).
    pub max_area: f64,
    /// Time in contact, s.
    pub age: f64,
    /// Simulated Hertz duration at v0, s (∞ for a contact that began at rest).
    pub t_sim: f64,
    /// t_c,phys / t_c,sim (1 for a contact that began at rest).
    pub time_scale: f64,
    /// Peak area of the physical Hertz impact at v0, π R* δ_max(v0, E*_phys), m² (0 at rest).
    pub impact_area: f64,
}

/// The charge stage of a world: model, per-contact state, per-particle history, totals.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChargeStage {
    /// The model.
    pub model: ChargeModel,
    /// Grounded flag per wall.
    grounded: Vec<bool>,
    /// Per neighbour-list pair.
    pairs: Vec<ContactCharge>,
    /// Ids (i, j) of each active pair.
    pair_ids: Vec<(u64, u64)>,
    /// Neighbour-list builds when `pairs` was aligned.
    builds: u64,
    /// Per (particle, wall): `walls[i * n_walls + w]`.
    walls: Vec<ContactCharge>,
    /// Particle ids the per-particle arrays are aligned with.
    ids: Vec<u64>,
    /// Net charge gained by contact charging, per particle, C.
    pub transferred_c: Vec<f64>,
    /// Contacts begun, per particle.
    pub contacts: Vec<u32>,
    /// Charge that left each particle through grounded walls, C.
    pub grounded_c: Vec<f64>,
    /// Charge that left through grounded walls, C.
    pub to_ground_c: f64,
    /// Charge handed to walls by contact charging (−Σ of what particles gained from walls), C.
    pub to_walls_c: f64,
    /// Charge removed by the breakdown cap, C (signed).
    pub to_gas_c: f64,
    /// Relaxation iterations of the last step.
    pub last_iterations: usize,
    /// Relaxation iterations of all steps.
    pub iterations: u64,
    /// Relaxation solves (steps with conducting contacts and charge to move).
    pub solves: u64,
    /// Wall-clock time in this stage, s (not part of the state).
    #[serde(skip)]
    pub time_s: f64,
    #[serde(skip)]
    scratch: Scratch,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    edges: Vec<Conductor>,
    sinks: Vec<Sink>,
    cap: Vec<f64>,
    relax: RelaxScratch,
}

impl ChargeStage {
    /// Resolves `model` against a world's walls; errors name an unknown wall.
    pub fn new(model: ChargeModel, world: &World) -> Result<Self, String> {
        model.validate()?;
        for g in &model.grounded {
            if !world.walls.iter().any(|w| &w.name == g) {
                let names: Vec<&str> = world.walls.iter().map(|w| w.name.as_str()).collect();
                return Err(format!(
                    "charge.grounded: no wall named `{g}` (walls: {})",
                    names.join(", ")
                ));
            }
        }
        let grounded = world
            .walls
            .iter()
            .map(|w| model.grounded.iter().any(|g| g == &w.name))
            .collect();
        let n = world.spheres.len();
        Ok(ChargeStage {
            model,
            grounded,
            pairs: Vec::new(),
            pair_ids: Vec::new(),
            builds: u64::MAX,
            walls: vec![ContactCharge::default(); n * world.walls.len()],
            ids: world.spheres.id.clone(),
            transferred_c: vec![0.0; n],
            contacts: vec![0; n],
            grounded_c: vec![0.0; n],
            to_ground_c: 0.0,
            to_walls_c: 0.0,
            to_gas_c: 0.0,
            last_iterations: 0,
            iterations: 0,
            solves: 0,
            time_s: 0.0,
            scratch: Scratch::default(),
        })
    }

    /// Re-aligns the per-particle and per-pair state after re-ordering or a list rebuild.
    fn sync(&mut self, world: &World) {
        let s = &world.spheres;
        let n = s.len();
        let nw = world.walls.len();
        if self.ids != s.id {
            let old: HashMap<u64, usize> = self
                .ids
                .iter()
                .enumerate()
                .map(|(k, &id)| (id, k))
                .collect();
            let mut tr = vec![0.0; n];
            let mut gr = vec![0.0; n];
            let mut ct = vec![0; n];
            let mut ws = vec![ContactCharge::default(); n * nw];
            for (i, id) in s.id.iter().enumerate() {
                if let Some(&o) = old.get(id) {
                    tr[i] = self.transferred_c.get(o).copied().unwrap_or(0.0);
                    gr[i] = self.grounded_c.get(o).copied().unwrap_or(0.0);
                    ct[i] = self.contacts.get(o).copied().unwrap_or(0);
                    if (o + 1) * nw <= self.walls.len() {
                        ws[i * nw..(i + 1) * nw].copy_from_slice(&self.walls[o * nw..(o + 1) * nw]);
                    }
                }
            }
            self.transferred_c = tr;
            self.grounded_c = gr;
            self.contacts = ct;
            self.walls = ws;
            self.ids.clone_from(&s.id);
        }
        let nl = &world.nlist;
        if self.builds != nl.builds || self.pairs.len() != nl.j.len() {
            let mut old: HashMap<(u64, u64), ContactCharge> = HashMap::new();
            for (st, key) in self.pairs.iter().zip(&self.pair_ids) {
                if st.active {
                    old.insert(*key, *st);
                }
            }
            self.pairs.clear();
            self.pairs.resize(nl.j.len(), ContactCharge::default());
            self.pair_ids.clear();
            self.pair_ids.resize(nl.j.len(), (0, 0));
            if !old.is_empty() {
                for i in 0..n {
                    for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                        let j = nl.j[k] as usize;
                        let key = (s.id[i], s.id[j]);
                        let st = old.get(&key).or_else(|| old.get(&(key.1, key.0)));
                        if let Some(st) = st {
                            self.pairs[k] = *st;
                            self.pair_ids[k] = key;
                        }
                    }
                }
            }
            self.builds = nl.builds;
        }
    }

    /// One charge step of length `dt` on the current contacts: charging, relaxation, breakdown.
    pub fn apply(&mut self, world: &mut World, dt: f64) -> Result<(), String> {
        let t0 = std::time::Instant::now();
        self.sync(world);
        let nm = world.materials.len();
        let coeffs: Vec<_> = (0..nm * nm)
            .map(|k| *world.coeffs((k / nm) as u16, (k % nm) as u16))
            .collect();
        // A_load = π (3 F R*/(4 E*_phys))^(2/3) with F = 4/3 E*_sim √R* δ^(3/2) is
        // π (E*_sim/E*_phys)^(2/3) R* δ: one factor per material pair, no root per contact
        let load_area: Vec<f64> = coeffs
            .iter()
            .map(|c| std::f64::consts::PI * (c.e_star / c.e_star_physical).powf(2.0 / 3.0))
            .collect();
        let model = ModelConsts {
            condenser: self.model.condenser,
            particle_contact_potential_v: self.model.particle_contact_potential_v,
            charging: self.model.charging,
            impact_time_physical: self.model.impact_time_physical,
            tolerance: self.model.tolerance,
            breakdown: self.model.breakdown,
        };
        let cond = model.condenser;
        let g_per = self.model.conductance_per_reff_s_per_m;
        let n = world.spheres.len();
        let sc = &mut self.scratch;
        sc.edges.clear();
        sc.sinks.clear();
        sc.cap.clear();
        sc.cap
            .extend(world.spheres.radius.iter().map(|&r| self_capacitance(r)));
        let domain = world.domain.clone();
        let nl = &world.nlist;
        let s = &mut world.spheres;
        // particle–particle contacts, in pair-list order
        for i in 0..n {
            for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                let j = nl.j[k] as usize;
                let mut d = sub(s.x[i], s.x[j]);
                domain.min_image(&mut d);
                let (ri, rj) = (s.radius[i], s.radius[j]);
                let r2 = dot(d, d);
                let st = &mut self.pairs[k];
                if r2 >= (ri + rj) * (ri + rj) || r2 == 0.0 {
                    st.active = false;
                    continue;
                }
                let r = r2.sqrt();
                let delta = ri + rj - r;
                let nrm = [d[0] / r, d[1] / r, d[2] / r];
                let (mi, mj) = (s.material[i] as usize, s.material[j] as usize);
                let c = &coeffs[mi * nm + mj];
                let area_factor = load_area[mi * nm + mj];
                let r_eff = ri * rj / (ri + rj);
                let m_eff = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);
                if !st.active {
                    let vn = -dot(sub(s.v[i], s.v[j]), nrm);
                    *st = begin(vn, m_eff, r_eff, c.e_star, c.e_star_physical);
                    self.pair_ids[k] = (s.id[i], s.id[j]);
                    self.contacts[i] += 1;
                    self.contacts[j] += 1;
                }
                let area = contact_area(st, delta, r_eff, area_factor);
                let vc = if mi == mj {
                    0.0
                } else if mi < mj {
                    model.particle_contact_potential_v
                } else {
                    -model.particle_contact_potential_v
                };
                let dv = s.charge[i] / sc.cap[i] - s.charge[j] / sc.cap[j];
                let cm = CondenserModel {
                    contact_potential_v: vc,
                    ..cond
                };
                let (dq, max_area) = cm.incremental_transfer(area, st.max_area, dv);
                let dq = if model.charging { dq } else { 0.0 };
                st.max_area = max_area;
                if dq != 0.0 {
                    s.charge[i] += dq;
                    s.charge[j] -= dq;
                    self.transferred_c[i] += dq;
                    self.transferred_c[j] -= dq;
                }
                let g = g_per * r_eff * conduction_factor(st, model.impact_time_physical);
                st.age += dt;
                if g > 0.0 {
                    sc.edges.push(Conductor {
                        i,
                        j,
                        conductance_s: g,
                    });
                }
            }
        }
        // particle–wall contacts
        let nw = world.walls.len();
        for i in 0..n {
            for (w, wall) in world.walls.iter().enumerate() {
                let st = &mut self.walls[i * nw + w];
                let Some(wc) = wall.contact(s.x[i], s.radius[i], world.time, 0.0) else {
                    st.active = false;
                    continue;
                };
                if wc.delta <= 0.0 {
                    st.active = false;
                    continue;
                }
                let ck = s.material[i] as usize * nm + wall.material as usize;
                let c = &coeffs[ck];
                let (r_eff, m_eff) = (s.radius[i], s.mass[i]);
                if !st.active {
                    let vn = -dot(sub(s.v[i], wc.velocity), wc.n);
                    *st = begin(vn, m_eff, r_eff, c.e_star, c.e_star_physical);
                    self.contacts[i] += 1;
                }
                let area = contact_area(st, wc.delta, r_eff, load_area[ck]);
                let dv = s.charge[i] / sc.cap[i];
                let (dq, max_area) = cond.incremental_transfer(area, st.max_area, dv);
                let dq = if model.charging { dq } else { 0.0 };
                st.max_area = max_area;
                if dq != 0.0 {
                    s.charge[i] += dq;
                    self.transferred_c[i] += dq;
                    self.to_walls_c -= dq;
                }
                let g = g_per * r_eff * conduction_factor(st, model.impact_time_physical);
                st.age += dt;
                if self.grounded[w] && g > 0.0 {
                    sc.sinks.push(Sink {
                        i,
                        conductance_s: g,
                    });
                }
            }
        }
        if !(sc.edges.is_empty() && sc.sinks.is_empty()) {
            let rep = relax_to(
                &mut s.charge,
                &sc.cap,
                &sc.edges,
                &sc.sinks,
                dt,
                &mut sc.relax,
                model.tolerance,
            )
            .map_err(|e| format!("charge relaxation at step {}: {e}", world.step))?;
            self.to_ground_c += rep.to_ground_c;
            self.last_iterations = rep.iterations;
            self.iterations += rep.iterations as u64;
            if rep.iterations > 0 {
                self.solves += 1;
            }
            for (g, &f) in sc.sinks.iter().zip(sc.relax.sink_flows()) {
                self.grounded_c[g.i] += f;
            }
        } else {
            self.last_iterations = 0;
        }
        if model.breakdown {
            for i in 0..n {
                let q = s.charge[i];
                let qc = clamp_to_breakdown(q, s.radius[i]);
                if qc != q {
                    self.to_gas_c += q - qc;
                    s.charge[i] = qc;
                }
            }
        }
        self.time_s += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Total charge of the particles, C (fixed-order sum).
    pub fn total_charge(world: &World) -> f64 {
        world.spheres.charge.iter().sum()
    }
}

/// The state of a contact at first touch with normal approach speed `vn` (m/s, > 0 approaching).
fn begin(vn: f64, m_eff: f64, r_eff: f64, e_sim: f64, e_phys: f64) -> ContactCharge {
    let v0 = vn.max(0.0);
    let (t_sim, time_scale) = if v0 > 0.0 {
        let ts = hertz_contact_duration(m_eff, r_eff, e_sim, v0);
        let tp = hertz_contact_duration(m_eff, r_eff, e_phys, v0);
        (ts, tp / ts)
    } else {
        (f64::INFINITY, 1.0)
    };
    let impact_area = if v0 > 0.0 {
        hertz_impact_max_area(m_eff, r_eff, e_phys, v0)
    } else {
        0.0
    };
    ContactCharge {
        active: true,
        v0,
        max_area: 0.0,
        age: 0.0,
        t_sim,
        time_scale,
        impact_area,
    }
}

/// The constants of the model a charge step reads (copied once per step).
#[derive(Clone, Copy)]
struct ModelConsts {
    condenser: CondenserModel,
    particle_contact_potential_v: f64,
    charging: bool,
    impact_time_physical: bool,
    tolerance: f64,
    breakdown: bool,
}

/// Contact area with the physical modulus: the larger of the load-controlled area of the
/// simulated contact's elastic force, π (E*_sim/E*_phys)^(2/3) R* δ (= `area_factor` R* δ,
/// equal to [`crate::laws::charge::hertz_contact_area`] of
/// [`crate::contact::hertz::hertz_normal_force`]), and the peak area of a physical
/// impact at v0 (computed at first touch), m².
#[inline]
fn contact_area(st: &ContactCharge, delta: f64, r_eff: f64, area_factor: f64) -> f64 {
    (area_factor * r_eff * delta).max(st.impact_area)
}

/// The conductance factor of a contact at its present age.
#[inline]
fn conduction_factor(st: &ContactCharge, physical: bool) -> f64 {
    if physical && st.age < st.t_sim {
        st.time_scale
    } else {
        1.0
    }
}

/// Initial charges: every particle at `q_per_m` (C/kg) times its mass, with random signs
/// (a function of `seed` and the particle id only) when `bipolar`.
pub fn set_initial_charge(world: &mut World, q_per_m: f64, bipolar: bool, seed: u64) {
    let s = &mut world.spheres;
    for i in 0..s.len() {
        let sign = if bipolar {
            // SplitMix64 finaliser of (seed, id)
            let mut z = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ s.id[i].wrapping_add(0x9E37_79B9_7F4A_7C15);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            if (z ^ (z >> 31)) & 1 == 0 {
                1.0
            } else {
                -1.0
            }
        } else {
            1.0
        };
        s.charge[i] = sign * q_per_m * s.mass[i];
    }
}

/// Scenario `[charge]` as written in the file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChargeSpec {
    /// Output of `tribospread charge --json` (relative to the scenario): its `dem` section gives
    /// the condenser constants and the contact conductance; keys below override it.
    pub from_json: Option<std::path::PathBuf>,
    /// Charging efficiency k (default 1, assumed).
    pub efficiency: Option<f64>,
    /// Contact potential difference V_c of particle–wall contacts, V (default 0.5, assumed).
    pub contact_potential_v: Option<f64>,
    /// V_c between particles of different materials, V (default 0).
    pub particle_contact_potential_v: Option<f64>,
    /// Condenser gap z0, m (default 300e-9, assumed).
    pub gap_m: Option<f64>,
    /// DC resistivity of the powder bed, Ω·m (g = 4/ρ_DC).
    pub dc_resistivity_ohm_m: Option<f64>,
    /// Or the contact conductance per unit effective radius directly, S/m.
    pub conductance_per_reff_s_per_m: Option<f64>,
    /// Grounded walls by name (default: those named "plate", "floor" or "blade").
    pub grounded: Option<Vec<String>>,
    /// Air-breakdown cap (default true).
    pub breakdown: Option<bool>,
    /// "physical" (default) or "simulated" conduction time of impacts.
    pub impact_time: Option<String>,
    /// Relative residual of the relaxation solve (default 1e-6; charge is conserved exactly whatever it is).
    pub tolerance: Option<f64>,
    /// Initial charge-to-mass ratio of every particle, C/kg (default 0).
    pub initial_q_per_m: Option<f64>,
    /// Random initial signs (default false).
    pub initial_bipolar: Option<bool>,
    /// Seed of the initial signs (default 1).
    pub initial_seed: Option<u64>,
    /// Contact charging (default true; false = relaxation and breakdown only).
    pub charging: Option<bool>,
}

/// A resolved `[charge]`: the model and the initial charge.
#[derive(Debug, Clone)]
pub struct ChargeSetup {
    /// The model.
    pub model: ChargeModel,
    /// Initial q/m, C/kg.
    pub initial_q_per_m: f64,
    /// Random initial signs.
    pub initial_bipolar: bool,
    /// Seed of the signs.
    pub initial_seed: u64,
}

impl ChargeSpec {
    /// Resolves the spec: reads `from_json` relative to `base`, applies defaults and overrides.
    /// `walls` are the wall names of the world. Errors name the key (and the file).
    pub fn resolve(&self, base: &std::path::Path, walls: &[String]) -> Result<ChargeSetup, String> {
        let (mut k, mut vc, mut z0, mut g) = (1.0, 0.5, 300e-9, None);
        if let Some(f) = &self.from_json {
            let path = base.join(f);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("charge.from_json: {}: {e}", path.display()))?;
            let v: serde_json::Value = serde_json::from_str(text.trim())
                .or_else(|_| {
                    // one object per line: take the first
                    text.lines()
                        .find(|l| !l.trim().is_empty())
                        .map(serde_json::from_str)
                        .unwrap_or(Ok(serde_json::Value::Null))
                })
                .map_err(|e| format!("charge.from_json: {}: {e}", path.display()))?;
            let v = if let Some(a) = v.as_array() {
                a.first().cloned().unwrap_or_default()
            } else {
                v
            };
            let num = |ptr: &str| -> Result<f64, String> {
                v.pointer(ptr)
                    .and_then(|x| x.as_f64())
                    .ok_or_else(|| format!("charge.from_json: {}: missing number at `{ptr}` (expected the output of `tribospread charge --json`)", path.display()))
            };
            g = Some(num("/dem/contact_conductance_per_reff_S_per_m")?);
            k = num("/dem/condenser/efficiency")?;
            vc = num("/dem/condenser/contact_potential_V")?;
            z0 = num("/dem/condenser/gap_m")?;
        }
        if let Some(x) = self.efficiency {
            k = x;
        }
        if let Some(x) = self.contact_potential_v {
            vc = x;
        }
        if let Some(x) = self.gap_m {
            z0 = x;
        }
        if let Some(r) = self.dc_resistivity_ohm_m {
            if !(r.is_finite() && r > 0.0) {
                return Err(format!("charge.dc_resistivity_ohm_m must be > 0, got {r}"));
            }
            g = Some(4.0 / r);
        }
        if let Some(x) = self.conductance_per_reff_s_per_m {
            g = Some(x);
        }
        let g = g.ok_or("charge: give dc_resistivity_ohm_m, conductance_per_reff_s_per_m or from_json (the contact conductance)")?;
        let grounded = match &self.grounded {
            Some(v) => v.clone(),
            None => walls
                .iter()
                .filter(|w| ["plate", "floor", "blade"].contains(&w.as_str()))
                .cloned()
                .collect(),
        };
        let impact_time_physical = match self.impact_time.as_deref() {
            None | Some("physical") => true,
            Some("simulated") => false,
            Some(o) => {
                return Err(format!(
                    "charge.impact_time: \"{o}\" is not one of \"physical\", \"simulated\""
                ))
            }
        };
        let model = ChargeModel {
            condenser: CondenserModel {
                efficiency: k,
                contact_potential_v: vc,
                gap_m: z0,
            },
            particle_contact_potential_v: self.particle_contact_potential_v.unwrap_or(0.0),
            conductance_per_reff_s_per_m: g,
            grounded,
            breakdown: self.breakdown.unwrap_or(true),
            impact_time_physical,
            tolerance: self.tolerance.unwrap_or(1e-6),
            charging: self.charging.unwrap_or(true),
        };
        model.validate()?;
        let q0 = self.initial_q_per_m.unwrap_or(0.0);
        if !q0.is_finite() {
            return Err("charge.initial_q_per_m must be finite".into());
        }
        Ok(ChargeSetup {
            model,
            initial_q_per_m: q0,
            initial_bipolar: self.initial_bipolar.unwrap_or(false),
            initial_seed: self.initial_seed.unwrap_or(1),
        })
    }
}

impl World {
    /// Switches the charge stage on (charging and relaxation once per step).
    pub fn enable_charge(&mut self, model: ChargeModel) -> Result<(), String> {
        self.charge = Some(ChargeStage::new(model, self)?);
        Ok(())
    }

    /// Switches the electrostatic field stage on; forces are recomputed before the next step.
    pub fn enable_field(&mut self, spec: crate::field::FieldSpec) -> Result<(), String> {
        self.field = Some(crate::field::FieldStage::new(spec, self)?);
        self.forces_valid = false;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::hertz::hertz_normal_force;
    use crate::laws::charge::hertz_contact_area;

    /// The per-pair area factor equals the load-controlled area of the Hertz force.
    #[test]
    fn load_area_factor_equals_hertz_area_of_the_elastic_force() {
        let (e_sim, e_phys, r): (f64, f64, f64) = (1.1e8, 1.05e11, 23e-6);
        let st = ContactCharge::default();
        let f = std::f64::consts::PI * (e_sim / e_phys).powf(2.0 / 3.0);
        for &delta in &[1e-9, 3e-8, 2e-7] {
            let a = contact_area(&st, delta, r, f);
            let b = hertz_contact_area(hertz_normal_force(e_sim, r, delta), r, e_phys);
            assert!(((a - b) / b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
