//! Triboelectric charging per contact and charge relaxation through the oxide films.
//!
//! **Contact mechanics with the physical modulus.** A run may soften E to afford its time
//! step; charging must not change with it, so every function here takes the *physical*
//! effective modulus E* = [(1 − ν1²)/E1 + (1 − ν2²)/E2]⁻¹ (Hertz 1882; Johnson, *Contact
//! Mechanics*, 1985, §4):
//! * contact radius under a load F: a = (3 F R*/(4 E*))^(1/3), area A = π a² — invariant under
//!   softening when F is set by loads (weight, blade push);
//! * an impact at normal speed v: δ_max = (15 m* v²/(16 E* √R*))^(2/5), A_max = π R* δ_max,
//!   duration t_c = 2·I·δ_max/v with I = ∫₀¹ dx/√(1 − x^(5/2)) = √π Γ(7/5)/Γ(9/10) ≈ 1.4716
//!   (t_c ≈ 2.868 (m*²/(R* E*² v))^(1/5)) — invariant when v is the approach speed recorded
//!   at first touch (soft and physical runs share it), not the soft run's peak force.
//!
//! **Condenser model** (Matsusaka & Masuda 2003, Adv. Powder Technol. 14, 143–166,
//! doi:10.1163/156855203763593958): a contact of area A_c across the effective gap z0 is a
//! capacitor C_c = ε0 A_c/z0, and the charge gained by body i from body j is
//! Δq_i = k · C_c · (V_c − ΔV), ΔV = V_i − V_j the potential difference of their charges
//! (V = q/C with the self-capacitance C = 4π ε0 R), V_c the contact potential difference and
//! k ≤ 1 a charging efficiency; body j gets −Δq_i. In a DEM loop charge is separated as the
//! contact area grows: [`CondenserModel::incremental_transfer`] keeps the largest area reached
//! so far as the per-contact state, so repeated calls during one contact add up to the
//! one-shot transfer at the peak area.
//!
//! **Air breakdown** caps a particle's surface field at E_b ≈ 3 MV/m: σ_max = ε0 E_b,
//! q_max = 4π R² ε0 E_b, i.e. q/m ≤ 3 ε0 E_b/(ρ R) (≈ 2×10⁻⁴ C/kg at R = 50 µm, SUS304).
//!
//! **Relaxation.** While bodies touch, charge flows through the films. Each metal core is a
//! node with potential V_i = q_i/C_i; a contact is a conductance G_ij; a contact with a
//! grounded plate or blade is a sink G_i to V = 0. Then dq/dt = −(L + G_s) V with L the
//! weighted graph Laplacian. [`relax`] advances one step by backward Euler,
//! (C + Δt (L + G_s)) V⁺ = q, an SPD system solved by Jacobi-preconditioned conjugate
//! gradients over the edge list (no matrix is assembled, nothing is allocated once the scratch
//! has grown), and then updates the charges in flux form, q_i⁺ = q_i − Δt Σ_j G_ij (V_i⁺ − V_j⁺)
//! − Δt G_i V_i⁺, so that every edge moves the same charge out of one node and into the other:
//! without sinks the total is conserved to round-off whatever the solver tolerance. Backward
//! Euler is L-stable: at Δt ≫ the leak time a touching cluster reaches equal potentials in
//! one step, without overshoot. The two-body leak time is τ = C1 C2/((C1 + C2) G).

use super::{AIR_BREAKDOWN_FIELD, EPSILON_0};
use std::f64::consts::PI;

/// ∫₀¹ dx/√(1 − x^(5/2)) = √π Γ(7/5)/Γ(9/10), the Hertz impact-duration integral.
pub const HERTZ_DURATION_INTEGRAL: f64 = 1.471_630;

/// Effective modulus E* of two elastic bodies, Pa (pass E2 = ∞ for a rigid body).
#[inline]
pub fn effective_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    let c2 = if e2.is_infinite() {
        0.0
    } else {
        (1.0 - nu2 * nu2) / e2
    };
    1.0 / ((1.0 - nu1 * nu1) / e1 + c2)
}

/// Hertz contact radius under normal load `force` (N) with the physical E* (Pa), m.
#[inline]
pub fn hertz_contact_radius(force: f64, r_eff: f64, e_eff: f64) -> f64 {
    (3.0 * force.max(0.0) * r_eff / (4.0 * e_eff)).cbrt()
}

/// Hertz contact area π a² under normal load `force` with the physical E*, m².
#[inline]
pub fn hertz_contact_area(force: f64, r_eff: f64, e_eff: f64) -> f64 {
    let a = hertz_contact_radius(force, r_eff, e_eff);
    PI * a * a
}

/// Largest overlap of an elastic Hertz impact at normal speed `v` (m/s), effective mass
/// `m_eff` (kg), m: δ_max = (15 m* v²/(16 E* √R*))^(2/5).
#[inline]
pub fn hertz_impact_max_overlap(m_eff: f64, r_eff: f64, e_eff: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * e_eff * r_eff.sqrt())).powf(0.4)
}

/// Largest contact area of an elastic Hertz impact, π R* δ_max, m².
#[inline]
pub fn hertz_impact_max_area(m_eff: f64, r_eff: f64, e_eff: f64, v: f64) -> f64 {
    PI * r_eff * hertz_impact_max_overlap(m_eff, r_eff, e_eff, v)
}

/// Duration of an elastic Hertz impact at normal speed `v`, s (2·I·δ_max/v).
#[inline]
pub fn hertz_contact_duration(m_eff: f64, r_eff: f64, e_eff: f64, v: f64) -> f64 {
    2.0 * HERTZ_DURATION_INTEGRAL * hertz_impact_max_overlap(m_eff, r_eff, e_eff, v) / v
}

/// Self-capacitance of an isolated conducting sphere, 4π ε0 R, F.
#[inline]
pub fn self_capacitance(radius: f64) -> f64 {
    4.0 * PI * EPSILON_0 * radius
}

/// Capacitance of a contact of area `area` across the effective gap `z0`, ε0 A/z0, F.
#[inline]
pub fn contact_capacitance(area: f64, z0: f64) -> f64 {
    EPSILON_0 * area / z0
}

/// Largest charge a sphere of radius `radius` holds before its surface field reaches air
/// breakdown, 4π R² ε0 E_b, C.
#[inline]
pub fn breakdown_charge(radius: f64) -> f64 {
    4.0 * PI * radius * radius * EPSILON_0 * AIR_BREAKDOWN_FIELD
}

/// Breakdown-limited charge-to-mass ratio 3 ε0 E_b/(ρ R), C/kg.
#[inline]
pub fn breakdown_q_per_m(radius: f64, density: f64) -> f64 {
    3.0 * EPSILON_0 * AIR_BREAKDOWN_FIELD / (density * radius)
}

/// `q` clamped to ±[`breakdown_charge`] (the excess is lost to the gas discharge).
#[inline]
pub fn clamp_to_breakdown(q: f64, radius: f64) -> f64 {
    let m = breakdown_charge(radius);
    q.clamp(-m, m)
}

/// Potential difference V_i − V_j of two isolated charged conductors, V.
#[inline]
pub fn potential_difference(q_i: f64, c_i: f64, q_j: f64, c_j: f64) -> f64 {
    q_i / c_i - q_j / c_j
}

/// Parameters of the condenser model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CondenserModel {
    /// charging efficiency k (0..1).
    pub efficiency: f64,
    /// contact potential difference V_c driving charge onto body i, V.
    pub contact_potential_v: f64,
    /// effective gap z0 of the contact capacitor, m.
    pub gap_m: f64,
}

impl CondenserModel {
    /// Checks k in (0, 1], V_c finite, z0 > 0.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.efficiency > 0.0 && self.efficiency <= 1.0) {
            return Err(format!(
                "charging efficiency must be in (0, 1], got {}",
                self.efficiency
            ));
        }
        if !self.contact_potential_v.is_finite() {
            return Err(format!(
                "contact potential must be finite, got {}",
                self.contact_potential_v
            ));
        }
        if !(self.gap_m.is_finite() && self.gap_m > 0.0) {
            return Err(format!(
                "condenser gap z0 must be finite and > 0, got {}",
                self.gap_m
            ));
        }
        Ok(())
    }

    /// Charge gained by body i in one contact of area `area` (m²) at potential difference
    /// `delta_v` = V_i − V_j (V): k ε0 A/z0 (V_c − ΔV), C.
    #[inline]
    pub fn transfer(&self, area: f64, delta_v: f64) -> f64 {
        self.efficiency
            * contact_capacitance(area, self.gap_m)
            * (self.contact_potential_v - delta_v)
    }

    /// The per-step form: charge gained by body i as the contact area grows from the largest
    /// area reached so far in this contact (`max_area`, the per-contact state, 0 at first
    /// touch) to `area`. Returns (Δq_i, new max area).
    #[inline]
    pub fn incremental_transfer(&self, area: f64, max_area: f64, delta_v: f64) -> (f64, f64) {
        if area > max_area {
            (self.transfer(area - max_area, delta_v), area)
        } else {
            (0.0, max_area)
        }
    }
}

/// A conducting contact between bodies `i` and `j` with conductance `conductance_s` (S).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conductor {
    pub i: usize,
    pub j: usize,
    pub conductance_s: f64,
}

/// A conducting contact of body `i` with a grounded body (plate, blade), conductance in S.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sink {
    pub i: usize,
    pub conductance_s: f64,
}

/// Caller-owned scratch for [`relax`]; grows once, then steps allocate nothing.
#[derive(Debug, Clone, Default)]
pub struct RelaxScratch {
    v: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    ap: Vec<f64>,
    diag: Vec<f64>,
    sink_flow: Vec<f64>,
}

impl RelaxScratch {
    /// Charge that left through each sink (in the order of the `sinks` slice) in the last
    /// step, C (empty when the step moved nothing).
    pub fn sink_flows(&self) -> &[f64] {
        &self.sink_flow
    }
}

/// What one relaxation step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxReport {
    /// conjugate-gradient iterations.
    pub iterations: usize,
    /// final ‖q − A V‖ / ‖q‖.
    pub relative_residual: f64,
    /// charge that left through the sinks in this step, C.
    pub to_ground_c: f64,
}

/// Why a relaxation step was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum RelaxError {
    /// slices of different lengths.
    Length { charges: usize, capacitances: usize },
    /// a capacitance that is not finite and > 0.
    Capacitance { index: usize, value: f64 },
    /// an edge or sink naming a body out of range, or an edge from a body to itself.
    Index { edge: usize },
    /// a conductance that is not finite and ≥ 0.
    Conductance { edge: usize, value: f64 },
    /// a time step that is not finite and ≥ 0.
    TimeStep(f64),
    /// no convergence (should not happen for valid input: the system is SPD).
    NoConvergence {
        iterations: usize,
        relative_residual: f64,
    },
}

impl std::fmt::Display for RelaxError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RelaxError::Length { charges, capacitances } => {
                write!(f, "{charges} charges but {capacitances} capacitances")
            }
            RelaxError::Capacitance { index, value } => {
                write!(f, "capacitance of body {index} must be finite and > 0, got {value}")
            }
            RelaxError::Index { edge } => write!(f, "conductor {edge} names a body out of range or itself"),
            RelaxError::Conductance { edge, value } => {
                write!(f, "conductance of conductor {edge} must be finite and >= 0, got {value}")
            }
            RelaxError::TimeStep(dt) => write!(f, "time step must be finite and >= 0, got {dt}"),
            RelaxError::NoConvergence { iterations, relative_residual } => write!(
                f,
                "charge relaxation did not converge in {iterations} iterations (residual {relative_residual:e})"
            ),
        }
    }
}

impl std::error::Error for RelaxError {}

/// Leak time of two touching bodies of capacitances `c1`, `c2` through conductance `g`:
/// C1 C2/((C1 + C2) G), s. For a body on a grounded sink use C/G.
#[inline]
pub fn pair_leak_time(c1: f64, c2: f64, g: f64) -> f64 {
    c1 * c2 / ((c1 + c2) * g)
}

/// Relative residual ‖q − A V‖/‖q‖ at which [`relax`] stops.
pub const RELAX_TOLERANCE: f64 = 1e-10;

/// Advances the charges `q` (C) of bodies with capacitances `capacitance` (F) by one step
/// `dt` (s) of relaxation through the conductors `edges` and the grounded `sinks`
/// (backward Euler, see the module doc), to the residual [`RELAX_TOLERANCE`]. Sequential and
/// in edge order, so the result does not depend on the thread count.
/// Cost: O(iterations × (bodies + edges)); the iterations grow like √(Δt/τ) (module doc).
pub fn relax(
    q: &mut [f64],
    capacitance: &[f64],
    edges: &[Conductor],
    sinks: &[Sink],
    dt: f64,
    scratch: &mut RelaxScratch,
) -> Result<RelaxReport, RelaxError> {
    relax_to(q, capacitance, edges, sinks, dt, scratch, RELAX_TOLERANCE)
}

/// [`relax`] with a chosen relative residual `tolerance` (> 0). The charge moved between
/// bodies is exact in flux form whatever the tolerance; the tolerance bounds how far the
/// potentials are from the backward-Euler solution: q⁺ = C V⁺ + r with ‖r‖ ≤ tol·‖q‖.
pub fn relax_to(
    q: &mut [f64],
    capacitance: &[f64],
    edges: &[Conductor],
    sinks: &[Sink],
    dt: f64,
    scratch: &mut RelaxScratch,
    tolerance: f64,
) -> Result<RelaxReport, RelaxError> {
    let n = q.len();
    if capacitance.len() != n {
        return Err(RelaxError::Length {
            charges: n,
            capacitances: capacitance.len(),
        });
    }
    if !(dt.is_finite() && dt >= 0.0) {
        return Err(RelaxError::TimeStep(dt));
    }
    for (index, &c) in capacitance.iter().enumerate() {
        if !(c.is_finite() && c > 0.0) {
            return Err(RelaxError::Capacitance { index, value: c });
        }
    }
    let s = scratch;
    for buf in [
        &mut s.v,
        &mut s.r,
        &mut s.z,
        &mut s.p,
        &mut s.ap,
        &mut s.diag,
    ] {
        buf.clear();
        buf.resize(n, 0.0);
    }
    s.diag.copy_from_slice(capacitance);
    for (k, e) in edges.iter().enumerate() {
        if e.i >= n || e.j >= n || e.i == e.j {
            return Err(RelaxError::Index { edge: k });
        }
        if !(e.conductance_s.is_finite() && e.conductance_s >= 0.0) {
            return Err(RelaxError::Conductance {
                edge: k,
                value: e.conductance_s,
            });
        }
        s.diag[e.i] += dt * e.conductance_s;
        s.diag[e.j] += dt * e.conductance_s;
    }
    for (k, g) in sinks.iter().enumerate() {
        if g.i >= n {
            return Err(RelaxError::Index {
                edge: edges.len() + k,
            });
        }
        if !(g.conductance_s.is_finite() && g.conductance_s >= 0.0) {
            return Err(RelaxError::Conductance {
                edge: edges.len() + k,
                value: g.conductance_s,
            });
        }
        s.diag[g.i] += dt * g.conductance_s;
    }
    s.sink_flow.clear();
    let qnorm = norm(q);
    if qnorm == 0.0 || dt == 0.0 || (edges.is_empty() && sinks.is_empty()) {
        return Ok(RelaxReport {
            iterations: 0,
            relative_residual: 0.0,
            to_ground_c: 0.0,
        });
    }
    // Warm start at the present potentials.
    for i in 0..n {
        s.v[i] = q[i] / capacitance[i];
    }
    apply(&s.v, capacitance, edges, sinks, dt, &mut s.ap);
    for i in 0..n {
        s.r[i] = q[i] - s.ap[i];
        s.z[i] = s.r[i] / s.diag[i];
    }
    s.p.copy_from_slice(&s.z);
    let mut rz = dot(&s.r, &s.z);
    let max_iter = 10 * n + 100;
    let mut it = 0;
    let mut rel = norm(&s.r) / qnorm;
    while rel > tolerance {
        if it >= max_iter {
            return Err(RelaxError::NoConvergence {
                iterations: it,
                relative_residual: rel,
            });
        }
        apply(&s.p, capacitance, edges, sinks, dt, &mut s.ap);
        let pap = dot(&s.p, &s.ap);
        if pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        for i in 0..n {
            s.v[i] += alpha * s.p[i];
            s.r[i] -= alpha * s.ap[i];
        }
        rel = norm(&s.r) / qnorm;
        it += 1;
        if rel <= tolerance {
            break;
        }
        for i in 0..n {
            s.z[i] = s.r[i] / s.diag[i];
        }
        let rz_new = dot(&s.r, &s.z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            s.p[i] = s.z[i] + beta * s.p[i];
        }
    }
    // Flux-form update: each edge moves the same charge out of i and into j.
    for e in edges {
        let flow = dt * e.conductance_s * (s.v[e.i] - s.v[e.j]);
        q[e.i] -= flow;
        q[e.j] += flow;
    }
    let mut to_ground = 0.0;
    for g in sinks {
        let flow = dt * g.conductance_s * s.v[g.i];
        q[g.i] -= flow;
        to_ground += flow;
        s.sink_flow.push(flow);
    }
    Ok(RelaxReport {
        iterations: it,
        relative_residual: rel,
        to_ground_c: to_ground,
    })
}

/// The conductor network of one relaxation step in the compact form a DEM stage builds once
/// per step (structure of arrays, 32-bit body indices): edges (`ei[k]`, `ej[k]`) with
/// conductance `eg[k]` (S), sinks `si[k]` with conductance `sg[k]` (S). The same network as
/// `&[Conductor]` and `&[Sink]`, read by [`relax_network`].
#[derive(Debug, Clone, Default)]
pub struct Network {
    /// First body of each edge.
    pub ei: Vec<u32>,
    /// Second body of each edge.
    pub ej: Vec<u32>,
    /// Conductance of each edge, S.
    pub eg: Vec<f64>,
    /// Body of each sink.
    pub si: Vec<u32>,
    /// Conductance of each sink, S.
    pub sg: Vec<f64>,
}

impl Network {
    /// Empties the network, keeping its storage.
    pub fn clear(&mut self) {
        self.ei.clear();
        self.ej.clear();
        self.eg.clear();
        self.si.clear();
        self.sg.clear();
    }

    /// Adds an edge between bodies `i` and `j` of conductance `g` (S).
    #[inline]
    pub fn edge(&mut self, i: usize, j: usize, g: f64) {
        self.ei.push(i as u32);
        self.ej.push(j as u32);
        self.eg.push(g);
    }

    /// Adds a sink at body `i` of conductance `g` (S).
    #[inline]
    pub fn sink(&mut self, i: usize, g: f64) {
        self.si.push(i as u32);
        self.sg.push(g);
    }

    /// True without edges and sinks.
    pub fn is_empty(&self) -> bool {
        self.ei.is_empty() && self.si.is_empty()
    }
}

/// [`relax_to`] on a [`Network`]: the same backward-Euler step and flux-form update, the
/// same stopping rule (‖q − A V‖ ≤ `tolerance` ‖q‖), the same Jacobi-preconditioned conjugate
/// gradients, with the vector operations of an iteration fused into three passes over the
/// bodies and one over the edges (the DEM charge stage's solver; equal to [`relax_to`] to
/// round-off, tested). Sink flows are left in `scratch` ([`RelaxScratch::sink_flows`]), in
/// the order of `net.si`.
pub fn relax_network(
    q: &mut [f64],
    capacitance: &[f64],
    net: &Network,
    dt: f64,
    scratch: &mut RelaxScratch,
    tolerance: f64,
) -> Result<RelaxReport, RelaxError> {
    relax_network_from(q, capacitance, net, dt, scratch, tolerance, None)
}

/// The checks a [`Network`] solve makes before it starts: `n` charges and as many
/// capacitances, a finite step ≥ 0, the network's arrays of matching lengths.
fn check_network_shape(
    n: usize,
    capacitance: &[f64],
    net: &Network,
    dt: f64,
) -> Result<(), RelaxError> {
    if capacitance.len() != n {
        return Err(RelaxError::Length {
            charges: n,
            capacitances: capacitance.len(),
        });
    }
    if !(dt.is_finite() && dt >= 0.0) {
        return Err(RelaxError::TimeStep(dt));
    }
    let ne = net.ei.len();
    if net.ej.len() != ne || net.eg.len() != ne || net.sg.len() != net.si.len() {
        return Err(RelaxError::Index { edge: ne });
    }
    Ok(())
}

/// Conductor `k` of a network of `n` bodies: an edge i–j (`j` given) or a sink at i, of
/// conductance `g`: indices in range, no edge from a body to itself, g finite and ≥ 0.
#[inline]
fn check_conductor(
    k: usize,
    i: usize,
    j: Option<usize>,
    g: f64,
    n: usize,
) -> Result<(), RelaxError> {
    if i >= n || j.is_some_and(|j| j >= n || j == i) {
        return Err(RelaxError::Index { edge: k });
    }
    if !(g.is_finite() && g >= 0.0) {
        return Err(RelaxError::Conductance { edge: k, value: g });
    }
    Ok(())
}

/// [`relax_network`] started from the potentials V⁰ = q/C + δ instead of q/C, with the
/// correction δ (V) of a previous solve in `correction`; on return `correction` holds this
/// solve's δ = V⁺ − q/C (q the charges passed in), to start the next one. The same system,
/// stopping rule and flux-form update: only the number of iterations changes (a better start
/// leaves a smaller residual), and with it the solution within the tolerance. A `correction`
/// of another length is treated as zero (resized). The guess does not enter the charge
/// conservation (flux form).
///
/// Why δ: with V⁺ = (C + Δt L)⁻¹ q the correction δ = V⁺ − q/C = −(C + Δt L)⁻¹ Δt L q/C
/// follows the potential gradients over the contact network, which in a bed change little
/// from one step to the next, while the start q/C alone leaves the whole Δt L q/C as residual.
pub fn relax_network_warm(
    q: &mut [f64],
    capacitance: &[f64],
    net: &Network,
    dt: f64,
    scratch: &mut RelaxScratch,
    tolerance: f64,
    correction: &mut Vec<f64>,
) -> Result<RelaxReport, RelaxError> {
    relax_network_from(
        q,
        capacitance,
        net,
        dt,
        scratch,
        tolerance,
        Some(correction),
    )
}

fn relax_network_from(
    q: &mut [f64],
    capacitance: &[f64],
    net: &Network,
    dt: f64,
    scratch: &mut RelaxScratch,
    tolerance: f64,
    mut correction: Option<&mut Vec<f64>>,
) -> Result<RelaxReport, RelaxError> {
    let n = q.len();
    check_network_shape(n, capacitance, net, dt)?;
    let ne = net.ei.len();
    let s = scratch;
    for buf in [
        &mut s.v,
        &mut s.r,
        &mut s.z,
        &mut s.p,
        &mut s.ap,
        &mut s.diag,
    ] {
        buf.resize(n, 0.0);
    }
    s.sink_flow.clear();
    // diag = C + dt Σ G (kept as its inverse, the Jacobi preconditioner)
    for (index, (d, &c)) in s.diag.iter_mut().zip(capacitance).enumerate() {
        if !(c.is_finite() && c > 0.0) {
            return Err(RelaxError::Capacitance { index, value: c });
        }
        *d = c;
    }
    for k in 0..ne {
        let (i, j, g) = (net.ei[k] as usize, net.ej[k] as usize, net.eg[k]);
        check_conductor(k, i, Some(j), g, n)?;
        s.diag[i] += dt * g;
        s.diag[j] += dt * g;
    }
    for k in 0..net.si.len() {
        let (i, g) = (net.si[k] as usize, net.sg[k]);
        check_conductor(ne + k, i, None, g, n)?;
        s.diag[i] += dt * g;
    }
    let qnorm = norm(q);
    if qnorm == 0.0 || dt == 0.0 || net.is_empty() {
        if let Some(d) = correction {
            d.clear();
            d.resize(n, 0.0);
        }
        return Ok(RelaxReport {
            iterations: 0,
            relative_residual: 0.0,
            to_ground_c: 0.0,
        });
    }
    for d in s.diag.iter_mut() {
        *d = 1.0 / *d;
    }
    // start at the present potentials (plus the previous correction); r = q − A v
    match correction.as_deref_mut() {
        Some(d) if d.len() == n => {
            for i in 0..n {
                s.v[i] = q[i] / capacitance[i] + d[i];
            }
        }
        _ => {
            for i in 0..n {
                s.v[i] = q[i] / capacitance[i];
            }
        }
    }
    apply_network(&s.v, capacitance, net, dt, &mut s.ap);
    let (mut rr, mut rz) = (0.0, 0.0);
    for i in 0..n {
        let r = q[i] - s.ap[i];
        let z = r * s.diag[i];
        s.r[i] = r;
        s.z[i] = z;
        s.p[i] = z;
        rr += r * r;
        rz += r * z;
    }
    let max_iter = 10 * n + 100;
    let mut it = 0;
    let mut rel = rr.sqrt() / qnorm;
    while rel > tolerance {
        if it >= max_iter {
            return Err(RelaxError::NoConvergence {
                iterations: it,
                relative_residual: rel,
            });
        }
        apply_network(&s.p, capacitance, net, dt, &mut s.ap);
        let pap = dot(&s.p, &s.ap);
        if pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        let (mut rr_new, mut rz_new) = (0.0, 0.0);
        for i in 0..n {
            s.v[i] += alpha * s.p[i];
            let r = s.r[i] - alpha * s.ap[i];
            let z = r * s.diag[i];
            s.r[i] = r;
            s.z[i] = z;
            rr_new += r * r;
            rz_new += r * z;
        }
        rel = rr_new.sqrt() / qnorm;
        it += 1;
        if rel <= tolerance {
            break;
        }
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            s.p[i] = s.z[i] + beta * s.p[i];
        }
    }
    if let Some(d) = correction {
        d.resize(n, 0.0);
        for i in 0..n {
            d[i] = s.v[i] - q[i] / capacitance[i];
        }
    }
    // flux-form update: each edge moves the same charge out of i and into j
    for k in 0..ne {
        let (i, j) = (net.ei[k] as usize, net.ej[k] as usize);
        let flow = dt * net.eg[k] * (s.v[i] - s.v[j]);
        q[i] -= flow;
        q[j] += flow;
    }
    let mut to_ground = 0.0;
    for k in 0..net.si.len() {
        let i = net.si[k] as usize;
        let flow = dt * net.sg[k] * s.v[i];
        q[i] -= flow;
        to_ground += flow;
        s.sink_flow.push(flow);
    }
    Ok(RelaxReport {
        iterations: it,
        relative_residual: rel,
        to_ground_c: to_ground,
    })
}

/// One edge of a pairwise relaxation sweep ([`relax_pairwise_sweep`]): bodies `i`, `j` and
/// the charge it moves per volt of potential difference in one half step,
/// `a` = C_eff (1 − e^(−Δt/(2τ))), F, with C_eff = C_i C_j/(C_i + C_j) and τ = C_eff/G the
/// pair's leak time ([`pairwise_edge_coefficient`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairEdge {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Charge moved per volt in a half step, F.
    pub a: f64,
}

/// 1 − e^(−y) for y ≥ 0 (the fraction a pairwise update moves), accurate to a few ulp: a
/// Taylor series (Horner, 16 terms) for y ≤ 1/2, where it is several times cheaper than the
/// library's `exp_m1` on this hot path, and `−expm1(−y)` above.
#[inline]
pub fn one_minus_exp_neg(y: f64) -> f64 {
    if y <= 0.5 && y >= 0.0 {
        // Σ_{k≥1} (−1)^(k+1) y^k/k!, truncated after y^16/16! (< 1e-18 relative at y = 1/2)
        let mut t = 1.0;
        for k in (2..=16).rev() {
            t = 1.0 - y / k as f64 * t;
        }
        y * t
    } else {
        -(-y).exp_m1()
    }
}

/// C_eff (1 − e^(−Δt G (1/C_i + 1/C_j)/2)): the half-step coefficient of an edge of
/// conductance `g` (S) between bodies of capacitances `c_i`, `c_j` (F) for a step `dt` (s)
/// (with `dt` = 1 and `g` = ∫G dt, the coefficient of a window).
#[inline]
pub fn pairwise_edge_coefficient(c_i: f64, c_j: f64, g: f64, dt: f64) -> f64 {
    let x = dt * g * (1.0 / c_i + 1.0 / c_j);
    c_i * c_j / (c_i + c_j) * one_minus_exp_neg(0.5 * x)
}

/// 1 − e^(−Δt G/C): the fraction of its charge a body of capacitance `c` (F) loses in a step
/// `dt` (s) through a grounded sink of conductance `g` (S).
#[inline]
pub fn pairwise_sink_coefficient(c: f64, g: f64, dt: f64) -> f64 {
    one_minus_exp_neg(dt * g / c)
}

/// One relaxation step by **exact pairwise updates in a symmetric sweep** (Strang splitting of
/// dq/dt = −(L + G_s) V into its contacts): every edge in list order relaxes its two bodies
/// exactly for half the step (their potential difference ΔV → ΔV e^(−Δt/(2τ)), the charge
/// C_eff (1 − e^(−Δt/(2τ))) ΔV moved from one to the other), then every sink drains its body
/// exactly for the whole step (q → q e^(−Δt G/C)), then every edge again in reverse order for
/// the other half. Each update is the exact solution of its two-capacitor (or
/// capacitor–ground) circuit, so
/// - **charge is conserved** by every edge update (what leaves one body enters the other);
/// - the **potentials obey the discrete maximum principle** and the electrostatic energy
///   Σ q²/2C never grows: every update is a contraction toward the pair's common potential,
///   whatever Δt/τ (**unconditionally stable**, no iteration, no tolerance);
/// - the symmetric product is **second order** in Δt for the network (Strang 1968,
///   doi:10.1137/0705041); its error against the exact network solution and against the
///   backward-Euler solve ([`relax_network`]) is measured in the tests below.
///
/// `inv_c` is 1/C per body (1/F); `edges` are visited chunk by chunk in order, each chunk in
/// order, then (after the sinks) backwards; `sinks` are (body, 1 − e^(−Δt G/C)). Cost: two
/// passes over the edges and one over the sinks. Sequential: the result does not depend on the
/// thread count. Indices must be in range (the DEM stage builds them so; the checked entry
/// point is [`relax_pairwise`]). The charge that left through each sink is appended to
/// `sink_flow` (in sink order); returns the total, C.
pub fn relax_pairwise_sweep<E: AsRef<[PairEdge]>>(
    q: &mut [f64],
    inv_c: &[f64],
    edges: &[E],
    sinks: &[(u32, f64)],
    sink_flow: &mut Vec<f64>,
) -> f64 {
    let n = q.len();
    let inv_c = &inv_c[..n];
    #[inline(always)]
    fn relax_edge(q: &mut [f64], inv_c: &[f64], e: &PairEdge) {
        let (i, j) = (e.i as usize, e.j as usize);
        let dq = e.a * (q[i] * inv_c[i] - q[j] * inv_c[j]);
        q[i] -= dq;
        q[j] += dq;
    }
    for chunk in edges {
        for e in chunk.as_ref() {
            relax_edge(q, inv_c, e);
        }
    }
    let mut to_ground = 0.0;
    for &(i, b) in sinks {
        let i = i as usize;
        let flow = b * q[i];
        q[i] -= flow;
        to_ground += flow;
        sink_flow.push(flow);
    }
    for chunk in edges.iter().rev() {
        for e in chunk.as_ref().iter().rev() {
            relax_edge(q, inv_c, e);
        }
    }
    to_ground
}

/// [`relax_pairwise_sweep`] on a [`Network`] of conductances (S) for a step `dt` (s), with
/// its input checked like [`relax_network`]'s. Sink flows are left in `scratch`
/// ([`RelaxScratch::sink_flows`]), in the order of `net.si`; `iterations` is 0 and
/// `relative_residual` 0 (no iteration: every update is exact for its contact).
pub fn relax_pairwise(
    q: &mut [f64],
    capacitance: &[f64],
    net: &Network,
    dt: f64,
    scratch: &mut RelaxScratch,
) -> Result<RelaxReport, RelaxError> {
    let n = q.len();
    check_network_shape(n, capacitance, net, dt)?;
    let ne = net.ei.len();
    let s = scratch;
    s.diag.clear();
    for (index, &c) in capacitance.iter().enumerate() {
        if !(c.is_finite() && c > 0.0) {
            return Err(RelaxError::Capacitance { index, value: c });
        }
        s.diag.push(1.0 / c);
    }
    let mut edges = Vec::with_capacity(ne);
    for k in 0..ne {
        let (i, j, g) = (net.ei[k] as usize, net.ej[k] as usize, net.eg[k]);
        check_conductor(k, i, Some(j), g, n)?;
        edges.push(PairEdge {
            i: i as u32,
            j: j as u32,
            a: pairwise_edge_coefficient(capacitance[i], capacitance[j], g, dt),
        });
    }
    let mut sinks = Vec::with_capacity(net.si.len());
    for k in 0..net.si.len() {
        let (i, g) = (net.si[k] as usize, net.sg[k]);
        check_conductor(ne + k, i, None, g, n)?;
        sinks.push((i as u32, pairwise_sink_coefficient(capacitance[i], g, dt)));
    }
    s.sink_flow.clear();
    let to_ground = relax_pairwise_sweep(q, &s.diag, &[edges], &sinks, &mut s.sink_flow);
    Ok(RelaxReport {
        iterations: 0,
        relative_residual: 0.0,
        to_ground_c: to_ground,
    })
}

/// out = (C + dt (L + G_s)) v on a [`Network`] (indices checked by the caller).
fn apply_network(v: &[f64], c: &[f64], net: &Network, dt: f64, out: &mut [f64]) {
    let n = v.len();
    let (v, c, out) = (&v[..n], &c[..n], &mut out[..n]);
    for i in 0..n {
        out[i] = c[i] * v[i];
    }
    for ((&i, &j), &g) in net.ei.iter().zip(&net.ej).zip(&net.eg) {
        let (i, j) = (i as usize, j as usize);
        let f = dt * g * (v[i] - v[j]);
        out[i] += f;
        out[j] -= f;
    }
    for (&i, &g) in net.si.iter().zip(&net.sg) {
        let i = i as usize;
        out[i] += dt * g * v[i];
    }
}

/// out = (C + dt (L + G_s)) v
fn apply(v: &[f64], c: &[f64], edges: &[Conductor], sinks: &[Sink], dt: f64, out: &mut [f64]) {
    for i in 0..v.len() {
        out[i] = c[i] * v[i];
    }
    for e in edges {
        let f = dt * e.conductance_s * (v[e.i] - v[e.j]);
        out[e.i] += f;
        out[e.j] -= f;
    }
    for g in sinks {
        out[g.i] += dt * g.conductance_s * v[g.i];
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 50e-6;
    const RHO: f64 = 7970.0;
    const E: f64 = 193e9;
    const NU: f64 = 0.265;

    fn mass(r: f64) -> f64 {
        4.0 / 3.0 * PI * r * r * r * RHO
    }

    #[test]
    fn breakdown_and_self_capacitance_match_brief() {
        let qm = breakdown_q_per_m(R, RHO);
        assert!((qm - 2.0e-4).abs() < 0.05e-4, "breakdown q/m {qm}");
        assert!((breakdown_charge(R) / mass(R) - qm).abs() < 1e-12 * qm);
        assert!((self_capacitance(R) - 5.56e-15).abs() < 0.01e-15);
        assert_eq!(clamp_to_breakdown(1.0, R), breakdown_charge(R));
        assert_eq!(clamp_to_breakdown(-1.0, R), -breakdown_charge(R));
        // sigma_max = eps0 E_b = 2.66e-5 C/m^2
        let sigma = breakdown_charge(R) / (4.0 * PI * R * R);
        assert!((sigma - 2.656e-5).abs() < 0.01e-5);
    }

    /// Integrates a head-on Hertz impact (velocity Verlet, no damping) and returns
    /// (first-touch speed, peak force, peak overlap, duration).
    fn simulate_impact(e_eff: f64, r_eff: f64, m_eff: f64, v0: f64) -> (f64, f64, f64, f64) {
        let k = 4.0 / 3.0 * e_eff * r_eff.sqrt();
        let t_est = hertz_contact_duration(m_eff, r_eff, e_eff, v0);
        let dt = t_est / 20000.0;
        let (mut x, mut v) = (0.0f64, v0); // x = overlap, approaching at v0
        let force = |x: f64| if x > 0.0 { k * x.powf(1.5) } else { 0.0 };
        let mut a = -force(x) / m_eff;
        let (mut t, mut fmax, mut xmax) = (0.0, 0.0f64, 0.0f64);
        loop {
            x += v * dt + 0.5 * a * dt * dt;
            let a_new = -force(x) / m_eff;
            v += 0.5 * (a + a_new) * dt;
            a = a_new;
            t += dt;
            fmax = fmax.max(force(x));
            xmax = xmax.max(x);
            if x <= 0.0 {
                break;
            }
        }
        (v0, fmax, xmax, t)
    }

    #[test]
    fn hertz_impact_formulas_match_integration() {
        let e_eff = effective_modulus(E, NU, E, NU);
        let r_eff = R / 2.0;
        let m_eff = mass(R) / 2.0;
        let v = 0.05;
        let (_, fmax, xmax, t) = simulate_impact(e_eff, r_eff, m_eff, v);
        let dmax = hertz_impact_max_overlap(m_eff, r_eff, e_eff, v);
        assert!((xmax / dmax - 1.0).abs() < 1e-3, "{xmax} vs {dmax}");
        let tc = hertz_contact_duration(m_eff, r_eff, e_eff, v);
        assert!((t / tc - 1.0).abs() < 1e-3, "{t} vs {tc}");
        // peak force gives the peak area through the load formula
        let a_load = hertz_contact_area(fmax, r_eff, e_eff);
        let a_imp = hertz_impact_max_area(m_eff, r_eff, e_eff, v);
        assert!((a_load / a_imp - 1.0).abs() < 2e-3);
        // the brief: a Hertz contact lasts ~0.4-0.8 µs at spreading speeds
        assert!(tc > 0.2e-6 && tc < 1.5e-6, "tc {tc}");
        // closed-form constant 2.868 (m*^2/(R* E*^2 v))^(1/5)
        let alt = 2.868 * (m_eff * m_eff / (r_eff * e_eff * e_eff * v)).powf(0.2);
        assert!((alt / tc - 1.0).abs() < 1e-3);
    }

    #[test]
    fn charging_is_unchanged_when_the_run_softens_e_1000x() {
        let e_phys = effective_modulus(E, NU, E, NU);
        let e_soft = e_phys / 1000.0;
        let r_eff = R / 2.0;
        let m_eff = mass(R) / 2.0;
        let model = CondenserModel {
            efficiency: 1.0,
            contact_potential_v: 0.5,
            gap_m: 300e-9,
        };
        // what the charge law sees: the approach speed at first touch (same in both runs)
        let (v_soft, f_soft, _, _) = simulate_impact(e_soft, r_eff, m_eff, 0.05);
        let (v_phys, f_phys, _, _) = simulate_impact(e_phys, r_eff, m_eff, 0.05);
        let q_soft = model.transfer(hertz_impact_max_area(m_eff, r_eff, e_phys, v_soft), 0.0);
        let q_phys = model.transfer(hertz_impact_max_area(m_eff, r_eff, e_phys, v_phys), 0.0);
        assert_eq!(q_soft, q_phys);
        // and it equals the charge from the physical run's own peak force
        let q_force = model.transfer(hertz_contact_area(f_phys, r_eff, e_phys), 0.0);
        assert!((q_force / q_phys - 1.0).abs() < 3e-3);
        // negative control: the soft run's peak force would under-charge ~6x
        let q_wrong = model.transfer(hertz_contact_area(f_soft, r_eff, e_phys), 0.0);
        assert!(q_phys / q_wrong > 5.0);
        // a load-controlled contact (a particle resting under its weight) has the same force
        // in both runs, and the area uses the physical modulus
        let w = mass(R) * 9.81;
        let a = hertz_contact_area(w, R, effective_modulus(E, NU, 203e9, 0.275));
        let hand =
            PI * (3.0 * w * R / (4.0 * effective_modulus(E, NU, 203e9, 0.275))).powf(2.0 / 3.0);
        assert!((a / hand - 1.0).abs() < 1e-12);
    }

    #[test]
    fn condenser_stops_at_contact_potential_and_increments_add_up() {
        let m = CondenserModel {
            efficiency: 0.5,
            contact_potential_v: 0.3,
            gap_m: 200e-9,
        };
        assert!(m.validate().is_ok());
        let area = 1e-12;
        let cc = contact_capacitance(area, 200e-9);
        assert!((cc - 8.8541878128e-12 * 1e-12 / 200e-9).abs() < 1e-30);
        assert!((m.transfer(area, 0.0) - 0.5 * cc * 0.3).abs() < 1e-35);
        assert_eq!(m.transfer(area, 0.3), 0.0);
        assert!(m.transfer(area, 0.5) < 0.0);
        // growing area in steps then shrinking: the sum equals the one-shot transfer at the peak
        let mut max = 0.0;
        let mut total = 0.0;
        for k in (1..=10).chain((1..10).rev()) {
            let (dq, nm) = m.incremental_transfer(area * k as f64 / 10.0, max, 0.0);
            total += dq;
            max = nm;
        }
        assert!((total - m.transfer(area, 0.0)).abs() < 1e-12 * total.abs());
        assert!(CondenserModel {
            efficiency: 2.0,
            ..m
        }
        .validate()
        .is_err());
    }

    fn two_body(dt: f64, steps: usize) -> (Vec<f64>, f64) {
        let c = [self_capacitance(R), self_capacitance(2.0 * R)];
        let g = 1.0 / 5.7e7;
        let edges = [Conductor {
            i: 0,
            j: 1,
            conductance_s: g,
        }];
        let mut q = vec![1e-14, -3e-15];
        let mut s = RelaxScratch::default();
        for _ in 0..steps {
            relax(&mut q, &c, &edges, &[], dt, &mut s).unwrap();
        }
        (q, pair_leak_time(c[0], c[1], g))
    }

    #[test]
    fn two_touching_bodies_reach_equal_potential_with_the_pair_time_constant() {
        let c = [self_capacitance(R), self_capacitance(2.0 * R)];
        let (_, tau) = two_body(1.0, 0);
        let steps = 2000;
        let dt = tau / 1000.0;
        let (q, _) = two_body(dt, steps);
        // exact: V1 - V2 decays as exp(-t/tau), total charge conserved
        let dv0 = 1e-14 / c[0] + 3e-15 / c[1];
        let dv = q[0] / c[0] - q[1] / c[1];
        let exact = dv0 * (-(steps as f64) * dt / tau).exp();
        assert!((dv / exact - 1.0).abs() < 2e-3, "{dv} vs {exact}");
        assert!(((q[0] + q[1]) - 7e-15).abs() < 1e-27);
    }

    #[test]
    fn stable_at_time_steps_1000x_the_leak_time() {
        let (_, tau) = two_body(1.0, 0);
        let c = [self_capacitance(R), self_capacitance(2.0 * R)];
        for steps in [1, 100] {
            let (q, _) = two_body(1000.0 * tau, steps);
            let dv = q[0] / c[0] - q[1] / c[1];
            let dv0 = 1e-14 / c[0] + 3e-15 / c[1];
            // backward Euler: dv shrinks by 1/(1+1000) per step and never overshoots beyond
            // the solver's residual (relative 1e-10 of the charges)
            let expect = dv0 / 1001f64.powi(steps as i32);
            let floor = 1e-8 * dv0;
            assert!(
                (dv - expect).abs() <= 1e-6 * expect + floor,
                "steps {steps}: {dv} vs {expect}"
            );
            assert!(((q[0] + q[1]) - 7e-15).abs() < 1e-27);
        }
    }

    #[test]
    fn drains_to_a_grounded_wall() {
        let c = vec![self_capacitance(R); 3];
        let g = 1.0 / 5.7e7;
        // chain 0-1-2, body 2 touches the plate
        let edges = chain3(g);
        let sinks = [Sink {
            i: 2,
            conductance_s: 2.0 * g,
        }];
        let tau = c[0] / g;
        let mut q = vec![1e-14, 0.0, 0.0];
        let mut s = RelaxScratch::default();
        let mut drained = 0.0;
        let mut last = f64::INFINITY;
        for _ in 0..50 {
            let rep = relax(&mut q, &c, &edges, &sinks, 1000.0 * tau, &mut s).unwrap();
            drained += rep.to_ground_c;
            let total: f64 = q.iter().sum();
            assert!(total <= last && total >= 0.0);
            last = total;
        }
        assert!(q.iter().all(|x| x.abs() < 1e-20), "{q:?}");
        assert!((drained - 1e-14).abs() < 1e-24);
        // an isolated body keeps its charge
        let mut q = vec![1e-14, 0.0, 5e-15];
        relax(&mut q, &c, &[], &sinks[..0], 1.0, &mut s).unwrap();
        assert_eq!(q, vec![1e-14, 0.0, 5e-15]);
    }

    /// Dense Gaussian elimination of (C + dt(L + Gs)) V = q, an independent reference.
    fn dense_solve(q: &[f64], c: &[f64], edges: &[Conductor], sinks: &[Sink], dt: f64) -> Vec<f64> {
        let n = q.len();
        let mut a = vec![vec![0.0; n + 1]; n];
        for i in 0..n {
            a[i][i] = c[i];
            a[i][n] = q[i];
        }
        for e in edges {
            let g = dt * e.conductance_s;
            a[e.i][e.i] += g;
            a[e.j][e.j] += g;
            a[e.i][e.j] -= g;
            a[e.j][e.i] -= g;
        }
        for s in sinks {
            a[s.i][s.i] += dt * s.conductance_s;
        }
        for k in 0..n {
            let p = (k..n)
                .max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs()))
                .unwrap();
            a.swap(k, p);
            for i in k + 1..n {
                let f = a[i][k] / a[k][k];
                for j in k..=n {
                    a[i][j] -= f * a[k][j];
                }
            }
        }
        let mut v = vec![0.0; n];
        for i in (0..n).rev() {
            let mut s = a[i][n];
            for j in i + 1..n {
                s -= a[i][j] * v[j];
            }
            v[i] = s / a[i][i];
        }
        v
    }

    fn random_network(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<Conductor>) {
        let mut state = seed;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let c: Vec<f64> = (0..n)
            .map(|_| self_capacitance(12.5e-6 + 77.5e-6 * next()))
            .collect();
        let q: Vec<f64> = (0..n).map(|_| (next() - 0.5) * 2e-14).collect();
        let mut edges = Vec::new();
        for i in 1..n {
            // a spanning tree plus extra random contacts
            let j = (next() * i as f64) as usize;
            edges.push(Conductor {
                i,
                j,
                conductance_s: 1.0 / (1e7 + 1e8 * next()),
            });
            if next() < 0.8 {
                let k = (next() * n as f64) as usize;
                if k != i {
                    edges.push(Conductor {
                        i,
                        j: k,
                        conductance_s: 1.0 / (1e7 + 1e8 * next()),
                    });
                }
            }
        }
        (c, q, edges)
    }

    #[test]
    fn conserves_charge_to_round_off_without_sinks_and_matches_dense_solve() {
        let (c, q0, edges) = random_network(300, 42);
        let tau = c.iter().cloned().fold(0.0, f64::max) * 1.1e8;
        let dt = 1000.0 * tau;
        let mut q = q0.clone();
        let mut s = RelaxScratch::default();
        let rep = relax(&mut q, &c, &edges, &[], dt, &mut s).unwrap();
        let sum0: f64 = q0.iter().sum();
        let sum1: f64 = q.iter().sum();
        let scale: f64 = q0.iter().map(|x| x.abs()).sum();
        assert!((sum1 - sum0).abs() < 1e-13 * scale, "drift {}", sum1 - sum0);
        assert!(rep.relative_residual <= RELAX_TOLERANCE);
        let v = dense_solve(&q0, &c, &edges, &[], dt);
        for i in 0..q.len() {
            assert!(
                (q[i] - c[i] * v[i]).abs() < 1e-9 * scale / q.len() as f64,
                "body {i}"
            );
        }
        // one connected network at dt >> tau: potentials nearly equal
        let vmean = sum0 / c.iter().sum::<f64>();
        for i in 0..q.len() {
            assert!(
                (q[i] / c[i] - vmean).abs() < 0.05 * vmean.abs().max(1e-3),
                "body {i}"
            );
        }
    }

    /// The compact network solver is the reference CG to round-off, and both are the dense
    /// backward-Euler solve, with sinks, at a time step near and far above the leak time.
    #[test]
    fn network_solver_equals_the_reference_and_the_dense_solve() {
        let (c, q0, edges) = random_network(300, 7);
        let sinks: Vec<Sink> = (0..300)
            .step_by(37)
            .map(|i| Sink {
                i,
                conductance_s: 2e-9,
            })
            .collect();
        let mut net = Network::default();
        for e in &edges {
            net.edge(e.i, e.j, e.conductance_s);
        }
        for g in &sinks {
            net.sink(g.i, g.conductance_s);
        }
        let tau = c.iter().cloned().fold(0.0, f64::max) * 1.1e8;
        let scale: f64 = q0.iter().map(|x| x.abs()).sum();
        for &dt in &[0.3 * tau, 1000.0 * tau] {
            let (mut qa, mut qb) = (q0.clone(), q0.clone());
            let (mut sa, mut sb) = (RelaxScratch::default(), RelaxScratch::default());
            let ra = relax_to(&mut qa, &c, &edges, &sinks, dt, &mut sa, 1e-12).unwrap();
            let rb = relax_network(&mut qb, &c, &net, dt, &mut sb, 1e-12).unwrap();
            let v = dense_solve(&q0, &c, &edges, &sinks, dt);
            let mut qd = q0.clone();
            for e in &edges {
                let f = dt * e.conductance_s * (v[e.i] - v[e.j]);
                qd[e.i] -= f;
                qd[e.j] += f;
            }
            for g in &sinks {
                qd[g.i] -= dt * g.conductance_s * v[g.i];
            }
            for i in 0..q0.len() {
                // both stop at the same residual; at dt >> tau the flows amplify it
                assert!(
                    (qa[i] - qb[i]).abs() < 1e-9 * scale / 300.0,
                    "dt {dt} body {i}: {} vs {}",
                    qa[i],
                    qb[i]
                );
                assert!(
                    (qb[i] - qd[i]).abs() < 1e-9 * scale / 300.0,
                    "dt {dt} body {i}"
                );
            }
            assert!((ra.to_ground_c - rb.to_ground_c).abs() < 1e-11 * scale);
            assert_eq!(sa.sink_flows().len(), sb.sink_flows().len());
            assert!(rb.relative_residual <= 1e-12 && rb.iterations > 0);
        }
        // a body out of range is refused, not a panic
        net.ei.push(5000);
        net.ej.push(0);
        net.eg.push(1e-9);
        let mut q = q0.clone();
        let e = relax_network(&mut q, &c, &net, tau, &mut RelaxScratch::default(), 1e-6);
        assert!(matches!(e, Err(RelaxError::Index { .. })), "{e:?}");
    }

    #[test]
    fn potentials_obey_the_discrete_maximum_principle_and_energy_falls() {
        // Backward Euler on an M-matrix: new potentials stay within the old range (and 0 with
        // sinks), and the electrostatic energy sum q^2/(2C) never grows.
        for seed in 1..20u64 {
            let (c, q0, edges) = random_network(60, seed);
            let sinks = [Sink {
                i: (seed as usize * 7) % 60,
                conductance_s: 1e-8,
            }];
            for ratio in [1e-2, 1.0, 1e3] {
                let mut q = q0.clone();
                let dt = ratio * 5e-15 * 1e8;
                let mut s = RelaxScratch::default();
                relax(&mut q, &c, &edges, &sinks, dt, &mut s).unwrap();
                let v0: Vec<f64> = (0..60).map(|i| q0[i] / c[i]).collect();
                let hi = v0.iter().cloned().fold(0.0, f64::max);
                let lo = v0.iter().cloned().fold(0.0, f64::min);
                let tol = 1e-8 * (hi - lo);
                for i in 0..60 {
                    let v = q[i] / c[i];
                    assert!(
                        v <= hi + tol && v >= lo - tol,
                        "seed {seed} body {i}: {v} outside [{lo}, {hi}]"
                    );
                }
                let e0: f64 = (0..60).map(|i| q0[i] * q0[i] / c[i]).sum();
                let e1: f64 = (0..60).map(|i| q[i] * q[i] / c[i]).sum();
                assert!(e1 <= e0 * (1.0 + 1e-9), "seed {seed}: energy grew");
            }
        }
    }

    /// exp(−t M) q0 with M = (L + G_s) C⁻¹ (the exact solution of dq/dt = −(L + G_s) q/C),
    /// by scaling and squaring of a Taylor series: an independent reference.
    fn exact_relaxation(q0: &[f64], c: &[f64], net: &Network, t: f64) -> Vec<f64> {
        let n = q0.len();
        let mut m = vec![vec![0.0; n]; n];
        for k in 0..net.ei.len() {
            let (i, j, g) = (net.ei[k] as usize, net.ej[k] as usize, net.eg[k]);
            // row i of (L + G_s) times C⁻¹ (column scaling)
            m[i][i] += g / c[i];
            m[j][j] += g / c[j];
            m[i][j] -= g / c[j];
            m[j][i] -= g / c[i];
        }
        for k in 0..net.si.len() {
            let i = net.si[k] as usize;
            m[i][i] += net.sg[k] / c[i];
        }
        let norm: f64 = m
            .iter()
            .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max)
            * t;
        let squarings = (norm / 0.25).log2().ceil().max(0.0) as i32;
        let h = t / 2f64.powi(squarings);
        // E = exp(−h M) by Taylor to 30 terms (‖h M‖ ≤ 1/4)
        let mut e = vec![vec![0.0; n]; n];
        let mut term = vec![vec![0.0; n]; n];
        for i in 0..n {
            e[i][i] = 1.0;
            term[i][i] = 1.0;
        }
        for k in 1..30 {
            let mut next = vec![vec![0.0; n]; n];
            for i in 0..n {
                for l in 0..n {
                    let a = term[i][l];
                    if a != 0.0 {
                        for j in 0..n {
                            next[i][j] -= a * m[l][j] * h / k as f64;
                        }
                    }
                }
            }
            term = next;
            for i in 0..n {
                for j in 0..n {
                    e[i][j] += term[i][j];
                }
            }
        }
        for _ in 0..squarings {
            let mut sq = vec![vec![0.0; n]; n];
            for i in 0..n {
                for l in 0..n {
                    for j in 0..n {
                        sq[i][j] += e[i][l] * e[l][j];
                    }
                }
            }
            e = sq;
        }
        (0..n)
            .map(|i| (0..n).map(|j| e[i][j] * q0[j]).sum())
            .collect()
    }

    /// The chain 0–1–2 of two equal conductances `g` (S).
    fn chain3(g: f64) -> [Conductor; 2] {
        [
            Conductor {
                i: 0,
                j: 1,
                conductance_s: g,
            },
            Conductor {
                i: 1,
                j: 2,
                conductance_s: g,
            },
        ]
    }

    fn network_of(edges: &[Conductor], sinks: &[Sink]) -> Network {
        let mut net = Network::default();
        for e in edges {
            net.edge(e.i, e.j, e.conductance_s);
        }
        for g in sinks {
            net.sink(g.i, g.conductance_s);
        }
        net
    }

    #[test]
    fn one_minus_exp_neg_equals_the_library_to_a_few_ulp() {
        let mut y = 1e-300;
        while y < 800.0 {
            let a = one_minus_exp_neg(y);
            let b = -(-y).exp_m1();
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "y {y}: {a} vs {b}");
            y *= 1.37;
        }
        for k in 0..=1000 {
            let y = 0.5 * k as f64 / 1000.0;
            let (a, b) = (one_minus_exp_neg(y), -(-y).exp_m1());
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "y {y}: {a} vs {b}");
        }
    }

    #[test]
    fn pairwise_relaxation_of_two_bodies_is_exact_at_any_step() {
        let c = [self_capacitance(R), self_capacitance(2.0 * R)];
        let g = 1.0 / 5.7e7;
        let tau = pair_leak_time(c[0], c[1], g);
        let net = network_of(
            &[Conductor {
                i: 0,
                j: 1,
                conductance_s: g,
            }],
            &[],
        );
        let dv0 = 1e-14 / c[0] + 3e-15 / c[1];
        for (dt, steps) in [(tau / 1000.0, 2000), (0.7 * tau, 5), (1000.0 * tau, 3)] {
            let mut q = vec![1e-14, -3e-15];
            let mut s = RelaxScratch::default();
            for _ in 0..steps {
                relax_pairwise(&mut q, &c, &net, dt, &mut s).unwrap();
            }
            let dv = q[0] / c[0] - q[1] / c[1];
            let exact = dv0 * (-(steps as f64) * dt / tau).exp();
            assert!(
                (dv - exact).abs() <= 1e-12 * dv0,
                "dt/tau {}: {dv} vs {exact}",
                dt / tau
            );
            assert!(((q[0] + q[1]) - 7e-15).abs() < 1e-27);
        }
    }

    #[test]
    fn pairwise_relaxation_drains_to_a_grounded_wall_exactly_and_stably() {
        let c = vec![self_capacitance(R); 3];
        let g = 1.0 / 5.7e7;
        let tau = c[0] / g;
        // one body on the plate: q e^(−t G/C), exactly
        let net1 = network_of(
            &[],
            &[Sink {
                i: 0,
                conductance_s: g,
            }],
        );
        let mut q = vec![1e-14, 0.0, 0.0];
        let rep =
            relax_pairwise(&mut q, &c, &net1, 0.3 * tau, &mut RelaxScratch::default()).unwrap();
        assert!((q[0] - 1e-14 * (-0.3f64).exp()).abs() < 1e-28);
        assert!((rep.to_ground_c - 1e-14 * (1.0 - (-0.3f64).exp())).abs() < 1e-28);
        // chain 0-1-2, body 2 on the plate, steps of 1000 τ: no overshoot, all drained
        let net = network_of(
            &chain3(g),
            &[Sink {
                i: 2,
                conductance_s: 2.0 * g,
            }],
        );
        let mut q = vec![1e-14, 0.0, 0.0];
        let mut s = RelaxScratch::default();
        let (mut drained, mut last) = (0.0, f64::INFINITY);
        for _ in 0..60 {
            let rep = relax_pairwise(&mut q, &c, &net, 1000.0 * tau, &mut s).unwrap();
            drained += rep.to_ground_c;
            let total: f64 = q.iter().sum();
            assert!(total <= last && total >= 0.0 && q.iter().all(|&x| x >= 0.0));
            last = total;
        }
        assert!(q.iter().all(|x| x.abs() < 1e-20), "{q:?}");
        assert!((drained + q.iter().sum::<f64>() - 1e-14).abs() < 1e-27);
        assert_eq!(s.sink_flows().len(), 1);
    }

    #[test]
    fn pairwise_relaxation_conserves_charge_and_obeys_the_maximum_principle() {
        for seed in 1..12u64 {
            let (c, q0, edges) = random_network(200, seed);
            let net = network_of(&edges, &[]);
            for ratio in [1e-2, 1.0, 1e3] {
                let dt = ratio * 5e-15 * 1e8;
                let mut q = q0.clone();
                relax_pairwise(&mut q, &c, &net, dt, &mut RelaxScratch::default()).unwrap();
                let (t0, t1): (f64, f64) = (q0.iter().sum(), q.iter().sum());
                let scale: f64 = q0.iter().map(|x| x.abs()).sum();
                assert!((t1 - t0).abs() < 1e-14 * scale, "seed {seed}: {t0} -> {t1}");
                let v0: Vec<f64> = (0..200).map(|i| q0[i] / c[i]).collect();
                let hi = v0.iter().cloned().fold(f64::MIN, f64::max);
                let lo = v0.iter().cloned().fold(f64::MAX, f64::min);
                let tol = 1e-12 * (hi - lo);
                assert!((0..200).all(|i| {
                    let v = q[i] / c[i];
                    v <= hi + tol && v >= lo - tol
                }));
                let e0: f64 = (0..200).map(|i| q0[i] * q0[i] / c[i]).sum();
                let e1: f64 = (0..200).map(|i| q[i] * q[i] / c[i]).sum();
                assert!(e1 <= e0 * (1.0 + 1e-12), "seed {seed}: energy grew");
            }
        }
    }

    /// The error of one time span of relaxation, pairwise sweeps against the exact solution,
    /// beside the backward-Euler network solve's error (both relative to the charge moved):
    /// `cargo test -p dem --lib pairwise_relaxation_error -- --nocapture` prints the table of
    /// docs/charge-in-dem.md.
    #[test]
    fn pairwise_relaxation_error_against_the_exact_network_solution() {
        let n = 40;
        let mut worst = Vec::new();
        for seed in [3u64, 11, 29] {
            let (c, q0, edges) = random_network(n, seed);
            let sinks: Vec<Sink> = (0..n)
                .step_by(9)
                .map(|i| Sink {
                    i,
                    conductance_s: 1.0 / (5e7 + 1e7 * i as f64),
                })
                .collect();
            let net = network_of(&edges, &sinks);
            // the fastest pair leak time of the network
            let tau = edges
                .iter()
                .map(|e| pair_leak_time(c[e.i], c[e.j], e.conductance_s))
                .fold(f64::INFINITY, f64::min);
            for ratio in [0.1, 0.3, 1.0, 3.0, 10.0] {
                let (dt, steps) = (ratio * tau, 20usize);
                let exact = exact_relaxation(&q0, &c, &net, dt * steps as f64);
                let moved: f64 = (0..n).map(|i| (exact[i] - q0[i]).abs()).sum();
                let (mut qp, mut qb) = (q0.clone(), q0.clone());
                let mut s = RelaxScratch::default();
                for _ in 0..steps {
                    relax_pairwise(&mut qp, &c, &net, dt, &mut s).unwrap();
                    relax_network(&mut qb, &c, &net, dt, &mut s, 1e-13).unwrap();
                }
                let ep: f64 = (0..n).map(|i| (qp[i] - exact[i]).abs()).sum::<f64>() / moved;
                let eb: f64 = (0..n).map(|i| (qb[i] - exact[i]).abs()).sum::<f64>() / moved;
                println!(
                    "seed {seed} dt/tau_min {ratio:5.1}: pairwise {ep:.2e}, backward Euler {eb:.2e}"
                );
                worst.push((ratio, ep, eb));
            }
        }
        for &(ratio, ep, eb) in &worst {
            // second order: small steps are accurate; up to the fastest pair's leak time
            // (the DEM stage's `auto` limit) more accurate than backward Euler
            if ratio <= 1.0 {
                assert!(
                    ep <= eb,
                    "dt/tau {ratio}: pairwise {ep:e} vs backward Euler {eb:e}"
                );
            }
            if ratio <= 0.1 {
                assert!(ep < 1e-3, "dt/tau {ratio}: {ep:e}");
            }
        }
    }

    /// Cost of one relaxation step on a bed-like network (quoted in docs/electrostatics.md):
    /// `cargo test -p dem --release --lib relax_timing -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn relax_timing() {
        // a 22 x 22 x 22 simple-cubic bed (10 648 bodies, 3 contacts per body), bottom layer on
        // the grounded plate, GA films (pi eps0 rho = 0.16 µs), dt from 1e-3 to 1e3 leak times
        let n1 = 22;
        let idx = |x: usize, y: usize, z: usize| (z * n1 + y) * n1 + x;
        let n = n1 * n1 * n1;
        let c = vec![self_capacitance(R); n];
        let g = 1.0 / (5710.5 / (2.0 * R));
        let mut edges = Vec::new();
        let mut sinks = Vec::new();
        for z in 0..n1 {
            for y in 0..n1 {
                for x in 0..n1 {
                    let i = idx(x, y, z);
                    if x + 1 < n1 {
                        edges.push(Conductor {
                            i,
                            j: idx(x + 1, y, z),
                            conductance_s: g,
                        });
                    }
                    if y + 1 < n1 {
                        edges.push(Conductor {
                            i,
                            j: idx(x, y + 1, z),
                            conductance_s: g,
                        });
                    }
                    if z + 1 < n1 {
                        edges.push(Conductor {
                            i,
                            j: idx(x, y, z + 1),
                            conductance_s: g,
                        });
                    }
                    if z == 0 {
                        sinks.push(Sink {
                            i,
                            conductance_s: 2.0 * g,
                        });
                    }
                }
            }
        }
        let tau = c[0] / (2.0 * g);
        let mut s = RelaxScratch::default();
        println!("bodies {n} contacts {} sinks {}", edges.len(), sinks.len());
        println!("dt/tau iterations ms_per_step (tolerance 1e-10) | same at tolerance 1e-6");
        for ratio in [1e-3, 1.0, 1e3] {
            let mut q: Vec<f64> = (0..n).map(|i| 1e-15 * ((i * 7919) % 13) as f64).collect();
            let t0 = std::time::Instant::now();
            let mut its = 0;
            for _ in 0..10 {
                its += relax(&mut q, &c, &edges, &sinks, ratio * tau, &mut s)
                    .unwrap()
                    .iterations;
            }
            let ms10 = t0.elapsed().as_secs_f64() * 1e3 / 10.0;
            let mut q: Vec<f64> = (0..n).map(|i| 1e-15 * ((i * 7919) % 13) as f64).collect();
            let t0 = std::time::Instant::now();
            let mut its6 = 0;
            for _ in 0..10 {
                its6 += relax_to(&mut q, &c, &edges, &sinks, ratio * tau, &mut s, 1e-6)
                    .unwrap()
                    .iterations;
            }
            let ms6 = t0.elapsed().as_secs_f64() * 1e3 / 10.0;
            println!(
                "{ratio:e} {} {ms10:.3} | tolerance 1e-6: {} {ms6:.3}",
                its / 10,
                its6 / 10
            );
        }
    }

    #[test]
    fn refuses_bad_input_without_panicking() {
        let mut s = RelaxScratch::default();
        let mut q = vec![1.0, 2.0];
        let e = relax(&mut q, &[1.0], &[], &[], 1.0, &mut s).unwrap_err();
        assert!(matches!(e, RelaxError::Length { .. }));
        let edges = [Conductor {
            i: 0,
            j: 5,
            conductance_s: 1.0,
        }];
        let e = relax(&mut q, &[1.0, 1.0], &edges, &[], 1.0, &mut s).unwrap_err();
        assert_eq!(e, RelaxError::Index { edge: 0 });
        let edges = [Conductor {
            i: 0,
            j: 1,
            conductance_s: f64::NAN,
        }];
        assert!(relax(&mut q, &[1.0, 1.0], &edges, &[], 1.0, &mut s).is_err());
        assert!(relax(&mut q, &[1.0, 0.0], &[], &[], 1.0, &mut s).is_err());
        assert!(relax(&mut q, &[1.0, 1.0], &[], &[], -1.0, &mut s).is_err());
        assert!(!e.to_string().is_empty());
    }
}
