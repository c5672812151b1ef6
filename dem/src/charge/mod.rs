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
//! **Solving the relaxation** (`solver`, default `auto`; [`RelaxSolver`]). `pairwise`
//! ([`crate::laws::charge::relax_pairwise_sweep`]): every contact in pair-list order relaxes its
//! two bodies exactly for Δt/2, every grounded wall contact drains its body exactly for Δt, then
//! every contact again in reverse order for Δt/2 (Strang splitting: conserves charge, keeps the
//! potentials within their range, unconditionally stable, second order in Δt; no iteration).
//! Its coefficient C_eff (1 − e^(−Δt/(2τ))) is computed in the pair loop: in this model
//! τ = C_eff/G = 4π ε0 R*/(g R*) = π ε0 ρ_DC for every resting pair (and C/G for a wall contact),
//! whatever the radii, so one exponential per step serves every resting contact and one per
//! material pair every impact. `network`: backward Euler on the whole network, below. `auto`
//! relaxes pairwise while a resting contact's Δt/τ ≤ [`AUTO_PAIRWISE_LIMIT`] (GA powder at the
//! peer bed's Δt: 0.55), by the network solve above. Their errors, measured against the exact
//! network solution and a 4×/16× finer step (docs/charge-in-dem.md): pairwise is exact for an
//! isolated pair or a particle on a grounded wall (an impact), where backward Euler keeps
//! (1 + x)^(−n) instead of e^(−n x) of a potential difference (at Δt/τ = x = 0.55 after 5 steps:
//! 0.11 instead of 0.064); on the settled peer bed backward Euler is the closer one (charge
//! distribution 1.4e-5 against 2.0e-4 of the charge moved; drain to ground −0.09 % against
//! −1.25 %): the pairwise error there is what a ≈ 5 % change of the contact conductance does
//! (G = 4R*/ρ_DC from a chain model is known to a factor of order 2).
//!
//! **The network solve** ([`crate::laws::charge::relax_network_warm`]): conjugate
//! gradients to the relative residual `tolerance` (default [`DEFAULT_TOLERANCE`]), started
//! from V = q/C + (2 δ_n − δ_(n−1)), the linear extrapolation of the last two solves'
//! corrections δ = V⁺ − q/C (kept per particle, remapped by id when particles are re-ordered,
//! saved in checkpoints). On the 10,000-sphere peer bed this takes 3.7 iterations per step
//! against 6.9 from q/C at tolerance 1e-6, and 1.1 at 1e-4. The conductor model, whose
//! contacts relax over many steps (τ = C_m/G), starts from the quadratic extrapolation
//! V = q/C + (3 δ_n − 3 δ_(n−1) + δ_(n−2)) once three corrections are held.
//!
//! **Relaxation window** (`relax_every` = k > 1, default 1): the pair loop integrates each
//! contact's conductance, ∫G dt (kept in the contact's state when it ends, until used); the
//! charge step relaxes once per k steps, by one backward-Euler step of k·dt with the
//! time-averaged conductances ((C + L̄ k dt) V⁺ = q with L̄ k dt = ∫L dt), i.e. the network solve
//! with ∫G dt in place of G dt. Unconditionally stable; first order in k dt/τ. Charging in the
//! k − 1 steps in between sees potentials not yet relaxed. Its error, measured against k = 1
//! (docs/charge-in-dem.md): a settled bed ≈ 5e-4 of the charge moved at k = 10 (the effect
//! of a ≈ 3 % change of the contact conductance); impacts on a grounded plate up to 10 % of
//! the initial charge per particle at k = 10 (the charge a bouncing particle keeps depends on
//! the race between charging and draining within the impact). Not the default for that reason.
//!
//! **Breakdown**: after relaxation every charge is clamped to ±4π R² ε0 E_c(R), E_c Peek's
//! corona-onset field of a sphere of the particle's radius ([`crate::laws::charge::breakdown_charge`]);
//! the excess is counted in [`ChargeStage::to_gas_c`].
//!
//! Per-contact state ([`ContactCharge`], 24 bytes: largest area, end of the impact phase,
//! impact area; with an in-contact flag and, for `relax_every` > 1, the ∫G dt beside it) is
//! kept beside the neighbour list, re-keyed by particle ids when the list is rebuilt;
//! per-particle history (net charge gained by contact charging, contacts begun) appears in the
//! VTK frames as `charge_transferred_C` and `charge_contacts`.
//!
//! | file | concept |
//! |---|---|
//! | `mod.rs` | the stage: its state (per-contact, per-particle, totals) and the charge step |
//! | `model.rs` | the model a run holds ([`ChargeModel`], [`RelaxSolver`]) |
//! | `pass.rs` | the per-contact pass inside the pair loop (the [`crate::contact::hook::PairHook`]) and the contact-level laws |
//! | `initial.rs` | initial charges ([`set_initial_charge`]) |
//! | `spec.rs` | the scenario's `[charge]` table ([`ChargeSpec`]) |

mod initial;
mod model;
mod pass;
mod spec;

pub use initial::set_initial_charge;
pub use model::{
    ChargeModel, ConductanceLaw, ConductorContacts, RelaxSolver, AUTO_PAIRWISE_LIMIT,
    DEFAULT_TOLERANCE,
};
pub use pass::ContactCharge;
use pass::{begin, conduction_factor, contact_area, holm_radius};
pub(crate) use pass::{ChargeChunk, PairCharging, PairLists, PairState};
pub use spec::{ChargeSetup, ChargeSpec};

use crate::contact::hook::WallTouch;
use crate::laws::charge::{
    clamp_to_breakdown, one_minus_exp_neg, relax_network_warm, relax_pairwise,
    relax_pairwise_sweep, self_capacitance, CondenserModel, Network, RelaxScratch,
};
use crate::laws::conductors::{sphere_plane_capacitance, SpherePair};
use crate::laws::EPSILON_0;
use crate::particles::Spheres;
use crate::state::Env;
use crate::walls::{Electric, Wall};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The charge stage of a world: model, per-contact state, per-particle history, totals.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChargeStage {
    /// The model.
    pub model: ChargeModel,
    /// Per neighbour-list pair: the contact state, in contact, ∫G dt (`relax_every` > 1 only).
    pairs: Vec<ContactCharge>,
    pair_active: Vec<bool>,
    pair_g_dt: Vec<f64>,
    /// Ids (i, j) of each active pair.
    pair_ids: Vec<(u64, u64)>,
    /// Neighbour-list builds when `pairs` was aligned.
    builds: u64,
    /// Per (particle, wall): `walls[i * n_walls + w]`; in contact; ∫G dt (`relax_every` > 1).
    walls: Vec<ContactCharge>,
    wall_active: Vec<bool>,
    wall_g_dt: Vec<f64>,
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
    /// Warm start of the relaxation: δ = V⁺ − q/C of the last solve, per particle (V).
    correction: Vec<f64>,
    /// δ of the solve before the last (the extrapolation's second point).
    correction_prev: Vec<f64>,
    /// δ of the solve before that (the third point of the conductor model's quadratic
    /// extrapolation; empty otherwise).
    #[serde(default)]
    correction_prev2: Vec<f64>,
    /// Steps since the last relaxation (with `relax_every` > 1).
    window: u32,
    /// Charge each wall holds, C (what the particles left on a floating wall; 0 for the others).
    #[serde(default)]
    pub wall_charge_c: Vec<f64>,
    /// Mutual capacitance of each listed pair's touching cores across the films, F (conductor
    /// model; NaN until its contact is first relaxed — a function of the two radii, recomputed
    /// after a list rebuild or a resume).
    #[serde(skip)]
    pair_mutual: Vec<f64>,
    /// Capacitance of each (particle, wall) slot's core to the wall across the film beyond its
    /// own, F (conductor model; NaN until used).
    #[serde(skip)]
    wall_mutual: Vec<f64>,
    /// Wall-clock time in this stage, s (not part of the state).
    #[serde(skip)]
    pub time_s: f64,
    #[serde(skip)]
    scratch: Scratch,
    /// The charge events and edges the pair loop found this step, one list per pair chunk,
    /// in pair order.
    #[serde(skip)]
    events: Vec<PairLists>,
    /// Step whose pair loop filled `events` (None: none).
    #[serde(skip)]
    tap_step: Option<u64>,
    /// The wall loop's (particle, wall) slots of this step (`walls` order).
    #[serde(skip)]
    wall_tap: Vec<WallTouch>,
    /// Step whose wall loop filled `wall_tap`.
    #[serde(skip)]
    wall_tap_step: Option<u64>,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    net: Network,
    /// Self-capacitance per particle, F, and its inverse, 1/F: recomputed when the particles
    /// are re-ordered (at a neighbour-list rebuild, `cap_builds`) or their number changes.
    cap: Vec<f64>,
    inv_cap: Vec<f64>,
    cap_builds: u64,
    /// (particle, 1 − e^(−Δt G/C)) per grounded wall contact (pairwise solver).
    sinks: Vec<(u32, f64)>,
    /// Charge that left through each of `sinks`, C.
    sink_flow: Vec<f64>,
    relax: RelaxScratch,
    /// π (E*_sim/E*_phys)^(2/3) per material pair (see [`contact_area`]).
    load_area: Vec<f64>,
    /// (E*_sim, E*_phys) per material pair, Pa.
    moduli: Vec<(f64, f64)>,
    /// Pairwise coefficients of an impact's first t_c,sim per material pair (the impact-time
    /// factor t_c,phys/t_c,sim = (E*_sim/E*_phys)^(2/5) is one per material pair, whatever the
    /// masses, radii and speed): the half-step coefficient per unit R* of a particle pair,
    /// 4π ε0 (1 − e^(−f x/2)), F/m, and a wall contact's 1 − e^(−f x), x = Δt g/(4π ε0).
    a_impact: Vec<f64>,
    b_impact: Vec<f64>,
    /// t_c,phys/t_c,sim = (E*_sim/E*_phys)^(2/5) per material pair.
    impact_factor: Vec<f64>,
    /// Holm's conductance per unit contact radius per material pair, S/m (Holm law only).
    holm: Vec<f64>,
    /// Wall of each sink of the network, in sink order.
    sink_wall: Vec<u32>,
    /// Per wall: the contact potential of a particle on it, and its potential, V (conductor
    /// network).
    wall_vc: Vec<f64>,
    wall_v: Vec<f64>,
    /// Per wall: V_c of the condenser charging.
    wall_vc_condenser: Vec<f64>,
}

impl ChargeStage {
    /// Resolves `model` against a world's walls and particles; errors name an unknown wall.
    /// The walls named in `model.grounded` are grounded through their own
    /// [`crate::walls::Wall::electric`] by `World::enable_charge`; the stage reads the
    /// electrical condition from the walls, each step.
    pub fn new(model: ChargeModel, walls: &[Wall], spheres: &Spheres) -> Result<Self, String> {
        model.validate()?;
        let named = model
            .wall_conditions
            .iter()
            .map(|(w, _)| ("charge: wall condition", w))
            .chain(
                model
                    .wall_contact_potential_v
                    .iter()
                    .map(|(w, _)| ("charge.wall_contact_potential_v", w)),
            );
        for (key, g) in named {
            if !walls.iter().any(|w| &w.name == g) {
                let names: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
                return Err(format!(
                    "{key}: no wall named `{g}` (walls: {})",
                    names.join(", ")
                ));
            }
        }
        for g in &model.grounded {
            if !walls.iter().any(|w| &w.name == g) {
                let names: Vec<&str> = walls.iter().map(|w| w.name.as_str()).collect();
                return Err(format!(
                    "charge.grounded: no wall named `{g}` (walls: {})",
                    names.join(", ")
                ));
            }
        }
        let n = spheres.len();
        let nw = walls.len();
        Ok(ChargeStage {
            model,
            pairs: Vec::new(),
            pair_active: Vec::new(),
            pair_g_dt: Vec::new(),
            pair_ids: Vec::new(),
            builds: u64::MAX,
            walls: vec![ContactCharge::default(); n * nw],
            wall_active: vec![false; n * nw],
            wall_g_dt: Vec::new(),
            ids: spheres.id.clone(),
            transferred_c: vec![0.0; n],
            contacts: vec![0; n],
            grounded_c: vec![0.0; n],
            to_ground_c: 0.0,
            to_walls_c: 0.0,
            to_gas_c: 0.0,
            last_iterations: 0,
            iterations: 0,
            solves: 0,
            correction: Vec::new(),
            correction_prev: Vec::new(),
            correction_prev2: Vec::new(),
            window: 0,
            wall_charge_c: vec![0.0; nw],
            pair_mutual: Vec::new(),
            wall_mutual: Vec::new(),
            time_s: 0.0,
            scratch: Scratch::default(),
            events: Vec::new(),
            tap_step: None,
            wall_tap: Vec::new(),
            wall_tap_step: None,
        })
    }

    /// Re-aligns the per-particle and per-pair state after re-ordering or a list rebuild.
    fn sync(&mut self, env: &Env, s: &Spheres) {
        let n = s.len();
        let nw = env.walls.len();
        // particles are re-ordered only when the list is rebuilt
        let moved = self.builds != env.nlist.builds || self.ids.len() != n;
        if moved && self.ids != s.id {
            let old: HashMap<u64, usize> = self
                .ids
                .iter()
                .enumerate()
                .map(|(k, &id)| (id, k))
                .collect();
            let mut tr = vec![0.0; n];
            let mut gr = vec![0.0; n];
            let mut ct = vec![0; n];
            let mut dv = vec![0.0; if self.correction.is_empty() { 0 } else { n }];
            let mut dp = vec![
                0.0;
                if self.correction_prev.is_empty() {
                    0
                } else {
                    n
                }
            ];
            let mut dp2 = vec![
                0.0;
                if self.correction_prev2.is_empty() {
                    0
                } else {
                    n
                }
            ];
            let mut ws = vec![ContactCharge::default(); n * nw];
            let mut wa = vec![false; n * nw];
            let mut wg = vec![0.0; if self.wall_g_dt.is_empty() { 0 } else { n * nw }];
            for (i, id) in s.id.iter().enumerate() {
                if let Some(&o) = old.get(id) {
                    tr[i] = self.transferred_c.get(o).copied().unwrap_or(0.0);
                    gr[i] = self.grounded_c.get(o).copied().unwrap_or(0.0);
                    ct[i] = self.contacts.get(o).copied().unwrap_or(0);
                    if let Some(d) = dv.get_mut(i) {
                        *d = self.correction.get(o).copied().unwrap_or(0.0);
                    }
                    if let Some(d) = dp.get_mut(i) {
                        *d = self.correction_prev.get(o).copied().unwrap_or(0.0);
                    }
                    if let Some(d) = dp2.get_mut(i) {
                        *d = self.correction_prev2.get(o).copied().unwrap_or(0.0);
                    }
                    if (o + 1) * nw <= self.walls.len() {
                        ws[i * nw..(i + 1) * nw].copy_from_slice(&self.walls[o * nw..(o + 1) * nw]);
                        wa[i * nw..(i + 1) * nw]
                            .copy_from_slice(&self.wall_active[o * nw..(o + 1) * nw]);
                        if !wg.is_empty() {
                            wg[i * nw..(i + 1) * nw]
                                .copy_from_slice(&self.wall_g_dt[o * nw..(o + 1) * nw]);
                        }
                    }
                }
            }
            self.transferred_c = tr;
            self.grounded_c = gr;
            self.contacts = ct;
            self.correction = dv;
            self.correction_prev = dp;
            self.correction_prev2 = dp2;
            self.walls = ws;
            self.wall_active = wa;
            self.wall_g_dt = wg;
            self.wall_mutual.clear();
            self.ids.clone_from(&s.id);
        }
        let windowed = self.model.relax_every > 1;
        if windowed && self.wall_g_dt.len() != n * nw {
            self.wall_g_dt.resize(n * nw, 0.0);
        }
        if self.wall_active.len() != n * nw {
            self.walls.resize(n * nw, ContactCharge::default());
            self.wall_active.resize(n * nw, false);
        }
        let nl = env.nlist;
        if self.builds != nl.builds
            || self.pairs.len() != nl.j.len()
            || (windowed && self.pair_g_dt.len() != nl.j.len())
        {
            let mut old: HashMap<(u64, u64), (ContactCharge, bool, f64)> = HashMap::new();
            // active contacts, and ended ones whose ∫G dt the next relaxation has not used yet
            for (k, (st, key)) in self.pairs.iter().zip(&self.pair_ids).enumerate() {
                let active = self.pair_active.get(k).copied().unwrap_or(false);
                let g_dt = self.pair_g_dt.get(k).copied().unwrap_or(0.0);
                if active || g_dt > 0.0 {
                    old.insert(*key, (*st, active, g_dt));
                }
            }
            let np = nl.j.len();
            self.pairs.clear();
            self.pairs.resize(np, ContactCharge::default());
            self.pair_active.clear();
            self.pair_active.resize(np, false);
            self.pair_g_dt.clear();
            if windowed {
                self.pair_g_dt.resize(np, 0.0);
            }
            self.pair_ids.clear();
            self.pair_ids.resize(np, (0, 0));
            self.pair_mutual.clear();
            if !old.is_empty() {
                for i in 0..n {
                    for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                        let j = nl.j[k] as usize;
                        let key = (s.id[i], s.id[j]);
                        let st = old.get(&key).or_else(|| old.get(&(key.1, key.0)));
                        if let Some(&(st, active, g_dt)) = st {
                            self.pairs[k] = st;
                            self.pair_active[k] = active;
                            if let Some(g) = self.pair_g_dt.get_mut(k) {
                                *g = g_dt;
                            }
                            self.pair_ids[k] = key;
                        }
                    }
                }
            }
            // a pair with ∫G dt no longer listed (apart by more than the skin within the
            // window) loses it: the charge it would have moved stays (conserved)
            self.builds = nl.builds;
        }
    }

    /// Aligns the per-pair state with the neighbour list and returns the charge pass that runs
    /// inside the pair loop of this step as its [`PairHook`] — the constants, and the per-pair
    /// state and event lists in chunks of `chunk` pairs (the pair loop's chunks; `usize::MAX`
    /// for the serial loop). The pipeline calls it before the pair loop, and
    /// [`ChargeStage::apply`] after it.
    pub(crate) fn pair_pass(
        &mut self,
        env: &Env,
        s: &Spheres,
        dt: f64,
        chunk: usize,
    ) -> (PairCharging<'_>, Vec<ChargeChunk<'_>>) {
        self.sync(env, s);
        let nm = env.n_materials;
        let la = &mut self.scratch.load_area;
        la.clear();
        // A_load = π (3 F R*/(4 E*_phys))^(2/3) with F = 4/3 E*_sim √R* δ^(3/2) is
        // π (E*_sim/E*_phys)^(2/3) R* δ: one factor per material pair, no root per contact
        la.extend((0..nm * nm).map(|k| {
            let c = env.coeffs((k / nm) as u16, (k % nm) as u16);
            std::f64::consts::PI * (c.e_star / c.e_star_physical).powf(2.0 / 3.0)
        }));
        self.scratch.moduli.clear();
        self.scratch.moduli.extend((0..nm * nm).map(|k| {
            let c = env.coeffs((k / nm) as u16, (k % nm) as u16);
            (c.e_star, c.e_star_physical)
        }));
        let np = env.nlist.len();
        if self.model.conductor.is_some() && self.pair_mutual.len() != np {
            self.pair_mutual.clear();
            self.pair_mutual.resize(np, f64::NAN);
        }
        self.scratch.holm.clear();
        if let ConductanceLaw::Holm { cell_pressure_pa } = self.model.conductance_law {
            let g = self.model.conductance_per_reff_s_per_m;
            self.scratch.holm.extend(
                self.scratch
                    .moduli
                    .iter()
                    .map(|&(_, e_phys)| g * (e_phys / (12.0 * cell_pressure_pa)).cbrt()),
            );
        }
        let n_chunks = if chunk >= np { 1 } else { np.div_ceil(chunk) };
        self.events.resize_with(n_chunks, PairLists::default);
        for e in self.events.iter_mut() {
            e.clear();
        }
        self.tap_step = Some(env.step);
        let g_per = self.model.conductance_per_reff_s_per_m;
        let x_rest = dt * g_per / (4.0 * std::f64::consts::PI * EPSILON_0);
        let four_pi_eps = 4.0 * std::f64::consts::PI * EPSILON_0;
        let sc = &mut self.scratch;
        sc.a_impact.clear();
        sc.b_impact.clear();
        sc.impact_factor.clear();
        for &(e_sim, e_phys) in &sc.moduli {
            let f = (e_sim / e_phys).powf(0.4);
            sc.impact_factor.push(f);
            sc.a_impact
                .push(four_pi_eps * one_minus_exp_neg(0.5 * f * x_rest));
            sc.b_impact.push(one_minus_exp_neg(f * x_rest));
        }
        let pass = PairCharging {
            load_area: &self.scratch.load_area,
            g_per,
            physical: self.model.impact_time_physical,
            dt,
            windowed: self.model.relax_every > 1,
            pairwise: self.pairwise(dt),
            a_rest: four_pi_eps * one_minus_exp_neg(0.5 * x_rest),
            a_impact: &self.scratch.a_impact,
            impact_factor: &self.scratch.impact_factor,
            now: env.time,
            holm: &self.scratch.holm,
            conductor: self.model.needs_conductor_network(),
        };
        let state = PairState {
            st: &mut self.pairs,
            active: &mut self.pair_active,
            g_dt: &mut self.pair_g_dt,
        };
        let chunks = state
            .chunks(chunk.min(np.max(1)))
            .into_iter()
            .chain(std::iter::repeat_with(PairState::empty))
            .zip(self.events.iter_mut())
            .map(|(state, lists)| ChargeChunk { state, lists })
            .collect();
        (pass, chunks)
    }

    /// Whether the relaxation of a step `dt` is pairwise: the `solver` setting, with `auto`
    /// resolved by a resting contact's Δt/τ = k Δt g/(4π ε0) over the relaxation step
    /// (k = `relax_every`) against [`AUTO_PAIRWISE_LIMIT`].
    pub fn pairwise(&self, dt: f64) -> bool {
        match self.model.solver {
            _ if self.model.needs_conductor_network() => false,
            RelaxSolver::Pairwise => true,
            RelaxSolver::Network => false,
            RelaxSolver::Auto => {
                let x =
                    self.model.relax_every as f64 * dt * self.model.conductance_per_reff_s_per_m
                        / (4.0 * std::f64::consts::PI * EPSILON_0);
                x <= AUTO_PAIRWISE_LIMIT
            }
        }
    }

    /// The slots the wall loop of step `step` fills for the charge step, `slots` = particles ×
    /// walls long (`walls[i * n_walls + w]`).
    pub(crate) fn wall_slots(&mut self, slots: usize, step: u64) -> &mut [WallTouch] {
        self.wall_tap.resize(slots, WallTouch::default());
        self.wall_tap_step = Some(step);
        &mut self.wall_tap
    }

    /// One charge step of length `dt` on the current contacts: charging, relaxation, breakdown.
    /// The particle–particle contacts were visited by the pair loop of this step
    /// ([`ChargeStage::pair_pass`]); their charge transfers are applied here in pair-list
    /// order, so the result is that of a separate pass over the contacts.
    pub(crate) fn apply(&mut self, env: &Env, s: &mut Spheres, dt: f64) -> Result<(), String> {
        let t0 = std::time::Instant::now();
        if self.tap_step != Some(env.step) || self.pairs.len() != env.nlist.j.len() {
            return Err(format!(
                "charge stage: the pair loop of step {} did not visit the contacts",
                env.step
            ));
        }
        self.tap_step = None;
        let nm = env.n_materials;
        let model = ModelConsts {
            condenser: self.model.condenser,
            particle_contact_potential_v: self.model.particle_contact_potential_v,
            charging: self.model.charging,
            impact_time_physical: self.model.impact_time_physical,
            tolerance: self.model.tolerance,
            breakdown: self.model.breakdown,
        };
        let cond = model.condenser;
        let conductor = self.model.conductor;
        let cnet = self.model.needs_conductor_network();
        let g_per = self.model.conductance_per_reff_s_per_m;
        // with relax_every = k > 1 the contacts' conductances are integrated (∫G dt) and the
        // network relaxes once per k steps; k = 1 builds the network of this step directly
        let windowed = self.model.relax_every > 1;
        let pairwise = self.pairwise(dt);
        let n = s.len();
        let sc = &mut self.scratch;
        sc.net.clear();
        sc.sinks.clear();
        sc.sink_wall.clear();
        let nl = env.nlist;
        if sc.cap.len() != n || sc.cap_builds != nl.builds {
            sc.cap.clear();
            sc.cap.extend(s.radius.iter().map(|&r| self_capacitance(r)));
            sc.inv_cap.clear();
            sc.inv_cap.extend(sc.cap.iter().map(|&c| 1.0 / c));
            sc.cap_builds = nl.builds;
        }
        // particle–particle contacts, in pair-list order: the events the pair loop listed
        for e in self.events.iter().flat_map(|l| &l.events) {
            let (i, j, k, t) = (e.i as usize, e.j as usize, e.k as usize, e.tap);
            if t.began {
                self.pair_ids[k] = (s.id[i], s.id[j]);
                self.contacts[i] += 1;
                self.contacts[j] += 1;
            }
            if t.darea > 0.0 && model.charging && conductor.is_none() {
                let (mi, mj) = (s.material[i], s.material[j]);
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
                let dq = cm.transfer(t.darea, dv);
                if dq != 0.0 {
                    s.charge[i] += dq;
                    s.charge[j] -= dq;
                    self.transferred_c[i] += dq;
                    self.transferred_c[j] -= dq;
                }
            }
        }
        // particle–wall contacts: overlap and approach speed from the wall loop of this step
        let nw = env.walls.len();
        if nw > 0
            && n > 0
            && (self.wall_tap_step != Some(env.step) || self.wall_tap.len() != n * nw)
        {
            return Err(format!(
                "charge stage: the wall loop of step {} did not visit the wall contacts",
                env.step
            ));
        }
        // a resting contact's Δt/τ for a grounded wall: G/C = g R/(4π ε0 R)
        let x_rest = dt * g_per / (4.0 * std::f64::consts::PI * EPSILON_0);
        let b_rest = one_minus_exp_neg(x_rest);
        // per wall: its contact potential (one lookup by name per wall and step)
        sc.wall_vc_condenser.clear();
        for wall in env.walls {
            sc.wall_vc_condenser
                .push(self.model.wall_contact_potential(&wall.name));
        }
        if cnet {
            // per wall: the contact potential of a particle on it, and its potential
            sc.wall_vc.clear();
            sc.wall_v.clear();
            for (w, wall) in env.walls.iter().enumerate() {
                let vc = if conductor.is_some() && model.charging {
                    sc.wall_vc_condenser[w]
                } else {
                    0.0
                };
                sc.wall_vc.push(vc);
                sc.wall_v.push(match wall.electric {
                    Electric::Potential(v) => v,
                    Electric::Floating { capacitance_f } => {
                        self.wall_charge_c.get(w).copied().unwrap_or(0.0) / capacitance_f
                    }
                    _ => 0.0,
                });
            }
            if conductor.is_some() && self.wall_mutual.len() != n * nw {
                self.wall_mutual.clear();
                self.wall_mutual.resize(n * nw, f64::NAN);
            }
        }
        // one flat pass over the (particle, wall) slots: most are apart, and skip at once
        for slot in 0..n * nw {
            let wc = self.wall_tap[slot];
            if wc.delta <= 0.0 {
                if self.wall_active[slot] {
                    self.wall_active[slot] = false;
                }
                continue;
            }
            let (i, w) = (slot / nw, slot % nw);
            let wall = &env.walls[w];
            {
                let st = &mut self.walls[slot];
                let ck = s.material[i] as usize * nm + wall.material as usize;
                let (e_sim, e_phys) = sc.moduli[ck];
                let (r_eff, m_eff) = (s.radius[i], s.mass[i]);
                if !self.wall_active[slot] {
                    *st = begin(wc.vn, m_eff, r_eff, e_sim, e_phys, env.time);
                    self.wall_active[slot] = true;
                    self.contacts[i] += 1;
                }
                let area = contact_area(st, wc.delta, r_eff, sc.load_area[ck]);
                let dv = s.charge[i] / sc.cap[i];
                let (dq, max_area) = CondenserModel {
                    contact_potential_v: sc.wall_vc_condenser[w],
                    ..cond
                }
                .incremental_transfer(area, st.max_area, dv);
                let dq = if model.charging && conductor.is_none() {
                    dq
                } else {
                    0.0
                };
                st.max_area = max_area;
                if dq != 0.0 {
                    s.charge[i] += dq;
                    self.transferred_c[i] += dq;
                    self.to_walls_c -= dq;
                }
                let factor = conduction_factor(
                    st,
                    model.impact_time_physical,
                    sc.impact_factor[ck],
                    env.time,
                );
                let g = if sc.holm.is_empty() {
                    g_per * r_eff * factor
                } else {
                    sc.holm[ck]
                        * holm_radius(st, wc.delta, r_eff, sc.load_area[ck], env.time)
                        * factor
                };
                if wall.electric.is_conductor() && g > 0.0 {
                    if cnet {
                        let cs = match conductor {
                            Some(cc) => {
                                let m = &mut self.wall_mutual[slot];
                                if m.is_nan() {
                                    *m = wall_capacitance(s.radius[i], cc);
                                }
                                *m
                            }
                            None => 0.0,
                        };
                        sc.net.conductor_sink(i, g, cs, sc.wall_v[w], sc.wall_vc[w]);
                        sc.sink_wall.push(w as u32);
                    } else if windowed {
                        self.wall_g_dt[slot] += g * dt;
                    } else if pairwise {
                        let b = if factor == 1.0 {
                            b_rest
                        } else {
                            sc.b_impact[ck]
                        };
                        sc.sinks.push((i as u32, b));
                    } else {
                        sc.net.sink(i, g);
                    }
                }
            }
        }
        // the step of the relaxation: dt, or (windowed) 1 with the conductances as ∫G dt
        let mut h = dt;
        let mut relax_now = !windowed;
        if windowed {
            self.window += 1;
            if self.window >= self.model.relax_every {
                self.window = 0;
                h = 1.0;
                relax_now = true;
                // every pair and wall slot that conducted in the window, in list order
                for i in 0..n {
                    for k in nl.start[i] as usize..nl.start[i + 1] as usize {
                        let g = &mut self.pair_g_dt[k];
                        if *g > 0.0 {
                            sc.net.edge(i, nl.j[k] as usize, *g);
                            *g = 0.0;
                        }
                    }
                }
                for (k, g) in self.wall_g_dt.iter_mut().enumerate() {
                    if *g > 0.0 {
                        sc.net.sink(k / nw, *g);
                        *g = 0.0;
                    }
                }
            }
        } else if cnet {
            // conductor contacts: conductance, mutual capacitance of the touching cores and
            // the contact potential between their materials
            for l in &self.events {
                for (e, &k) in l.edges.iter().zip(&l.edge_k) {
                    let (i, j) = (e.i as usize, e.j as usize);
                    let (cm, vc) = match conductor {
                        Some(cc) => {
                            let m = &mut self.pair_mutual[k as usize];
                            if m.is_nan() {
                                *m = pair_mutual_capacitance(s.radius[i], s.radius[j], cc);
                            }
                            let (mi, mj) = (s.material[i], s.material[j]);
                            let vc = if !model.charging || mi == mj {
                                0.0
                            } else if mi < mj {
                                model.particle_contact_potential_v
                            } else {
                                -model.particle_contact_potential_v
                            };
                            (*m, vc)
                        }
                        None => (0.0, 0.0),
                    };
                    sc.net.conductor_edge(i, j, e.a, cm, vc);
                }
            }
        } else if !pairwise {
            // the network solver: the pair loop's edges carry conductances
            for e in self.events.iter().flat_map(|l| &l.edges) {
                sc.net.edge(e.i as usize, e.j as usize, e.a);
            }
        }
        self.last_iterations = 0;
        if relax_now && pairwise && !windowed {
            // exact pairwise updates on the pair loop's edges (coefficients), in pair order
            let any = !sc.sinks.is_empty() || self.events.iter().any(|l| !l.edges.is_empty());
            if any {
                sc.sink_flow.clear();
                let edges: &[PairLists] = &self.events;
                self.to_ground_c += relax_pairwise_sweep(
                    &mut s.charge,
                    &sc.inv_cap,
                    edges,
                    &sc.sinks,
                    &mut sc.sink_flow,
                );
                for (&(i, _), &f) in sc.sinks.iter().zip(&sc.sink_flow) {
                    self.grounded_c[i as usize] += f;
                }
                self.solves += 1;
            }
        } else if relax_now && !sc.net.is_empty() {
            let rep = if pairwise {
                // a window's ∫G dt: the pairwise coefficients of each edge computed here
                relax_pairwise(&mut s.charge, &sc.cap, &sc.net, h, &mut sc.relax)
            } else {
                // start from the linear extrapolation 2 δ_n − δ_(n−1) of the last two corrections;
                // the conductor model (its contacts relax over many steps, τ = C_m/G, so that
                // δ changes smoothly) from the quadratic 3 δ_n − 3 δ_(n−1) + δ_(n−2) once
                // three are held
                let (d, p, p2) = (
                    &mut self.correction,
                    &mut self.correction_prev,
                    &mut self.correction_prev2,
                );
                let quadratic = conductor.is_some();
                if quadratic && p.len() == d.len() && p2.len() == d.len() {
                    for ((d, p), p2) in d.iter_mut().zip(p.iter_mut()).zip(p2.iter_mut()) {
                        let g = 3.0 * (*d - *p) + *p2;
                        *p2 = *p;
                        *p = *d;
                        *d = g;
                    }
                } else if p.len() == d.len() {
                    if quadratic {
                        p2.clone_from(p);
                    }
                    for (d, p) in d.iter_mut().zip(p.iter_mut()) {
                        let g = 2.0 * *d - *p;
                        *p = *d;
                        *d = g;
                    }
                } else {
                    p.clone_from(d);
                }
                relax_network_warm(
                    &mut s.charge,
                    &sc.cap,
                    &sc.net,
                    h,
                    &mut sc.relax,
                    model.tolerance,
                    &mut self.correction,
                )
            }
            .map_err(|e| format!("charge relaxation at step {}: {e}", env.step))?;
            self.to_ground_c += rep.to_ground_c;
            self.last_iterations = rep.iterations;
            self.iterations += rep.iterations as u64;
            if rep.iterations > 0 || pairwise {
                self.solves += 1;
            }
            for (&i, &f) in sc.net.si.iter().zip(sc.relax.sink_flows()) {
                self.grounded_c[i as usize] += f;
            }
            if cnet {
                for (&w, &f) in sc.sink_wall.iter().zip(sc.relax.sink_flows()) {
                    if let Electric::Floating { .. } = env.walls[w as usize].electric {
                        if let Some(q) = self.wall_charge_c.get_mut(w as usize) {
                            *q += f;
                        }
                    }
                }
            }
        }
        // a clump is one rigid metal body, one conductor (its core conducts far faster than any
        // step): its members at one potential, the body's charge shared in proportion to their
        // self-capacitances 4π ε0 R (exactly conserved: the last member takes the remainder)
        let cl = env.clumps;
        for k in 0..cl.len() {
            let members = &cl.member[cl.members(k)];
            if members.len() < 2 {
                continue;
            }
            let (mut qsum, mut rsum) = (0.0, 0.0);
            for &m in members {
                qsum += s.charge[m as usize];
                rsum += s.radius[m as usize];
            }
            let mut left = qsum;
            for (idx, &m) in members.iter().enumerate() {
                let m = m as usize;
                let q = if idx + 1 == members.len() {
                    left
                } else {
                    qsum * s.radius[m] / rsum
                };
                left -= q;
                s.charge[m] = q;
            }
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
    pub fn total_charge(spheres: &Spheres) -> f64 {
        spheres.charge.iter().sum()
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

/// The mutual capacitance the node model gives a touching pair of metal cores of radii `ri`,
/// `rj` under `film`, F: the pair's exact differential capacitance across the two films,
/// C_eff = 1/(P_ii + P_jj − 2 P_ij) (P the elastance of [`crate::laws::conductors`]' matrix at
/// zero vacuum gap), less the series self-capacitances C_i C_j/(C_i + C_j) that the node model
/// already holds, so that an isolated touching pair separates exactly C_eff V_c.
pub fn pair_mutual_capacitance(ri: f64, rj: f64, film: ConductorContacts) -> f64 {
    let p = SpherePair::with_films(ri, rj, 0.0, film.film())
        .capacitance()
        .elastance();
    let c_eff = 1.0 / (p[0][0] + p[1][1] - 2.0 * p[0][1]);
    let (ci, cj) = (self_capacitance(ri), self_capacitance(rj));
    (c_eff - ci * cj / (ci + cj)).max(0.0)
}

/// The capacitance of a metal core of outer radius `r` under `film` touching a conducting wall,
/// beyond its own self-capacitance, F: the sphere–plane capacitance of the core at the film's
/// equivalent gap t/ε_r (the wall's own oxide neglected) less 4π ε0 r.
pub fn wall_capacitance(r: f64, film: ConductorContacts) -> f64 {
    let f = film.film();
    let c = sphere_plane_capacitance(r - f.thickness, f.thickness / f.permittivity);
    (c - self_capacitance(r)).max(0.0)
}
