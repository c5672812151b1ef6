//! The conductor network of one step and its backward-Euler solve (the DEM charge stage's
//! solver).

use super::{
    check_conductor, check_network_shape, dot, norm, RelaxError, RelaxReport, RelaxScratch,
};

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

/// Advances the charges `q` (C) of bodies with capacitances `capacitance` (F) by one step
/// `dt` (s) of relaxation through the network `net` (backward Euler, module doc of
/// [`crate::laws::charge`]): (C + Δt (L + G_s)) V⁺ = q by Jacobi-preconditioned conjugate
/// gradients until ‖q − A V‖ ≤ `tolerance` ‖q‖ (> 0; [`super::RELAX_TOLERANCE`] is the
/// usual choice), the vector operations of an iteration fused into three passes over the
/// bodies and one over the edges, then the flux-form update. The charge moved between bodies
/// is exact in flux form whatever the tolerance; the tolerance bounds how far the potentials
/// are from the backward-Euler solution (q⁺ = C V⁺ + r with ‖r‖ ≤ tol·‖q‖; the dense solve
/// in the tests). Sequential and in edge order, so the result does not depend on the thread
/// count; cost O(iterations × (bodies + edges)), the iterations growing like √(Δt/τ). Sink
/// flows are left in `scratch` ([`RelaxScratch::sink_flows`]), in the order of `net.si`.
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
