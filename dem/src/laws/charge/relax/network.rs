//! The conductor network of one step and its backward-Euler solve (the DEM charge stage's
//! solver).

use super::{
    check_conductor, check_network_shape, dot, norm, RelaxError, RelaxReport, RelaxScratch,
};

/// The conductor network of one relaxation step in the compact form a DEM stage builds once
/// per step (structure of arrays, 32-bit body indices): edges (`ei[k]`, `ej[k]`) with
/// conductance `eg[k]` (S), sinks `si[k]` with conductance `sg[k]` (S). The same network as
/// `&[Conductor]` and `&[Sink]`, read by [`relax_network`].
///
/// **Conductor contacts** ([`Network::conductor_edge`], [`Network::conductor_sink`]): a contact
/// may also carry the mutual capacitance of its two metal cores across the films (F) and a
/// contact potential V_c (V) that the flow drives the potential difference to, and a sink the
/// capacitance of its body to the wall, the wall's potential and a V_c. The node charges are
/// then q_i = C_i V_i + Σ_e C_m,e (V_i − V_j) + Σ_s C_s (V_i − V_wall), the flows
/// G (V_i − V_j − V_c) and G (V_i − V_wall − V_c), and the equilibrium of a contact is
/// ΔV = V_c, not 0 (module doc of [`crate::laws::charge`]). A network without them is the
/// plain one (bit for bit the same solve).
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
    /// Whether the conductor vectors below are filled (one entry per edge and per sink).
    conductor: bool,
    /// Mutual capacitance of each edge, F.
    em: Vec<f64>,
    /// Contact potential of each edge, V: the flow drives V_i − V_j to it.
    ev: Vec<f64>,
    /// Capacitance of each sink's body to its wall, F.
    sc: Vec<f64>,
    /// Potential of each sink's wall, V.
    sp: Vec<f64>,
    /// Contact potential of each sink, V: the flow drives V_i − V_wall to it.
    sv: Vec<f64>,
}

impl Network {
    /// Empties the network, keeping its storage.
    pub fn clear(&mut self) {
        self.ei.clear();
        self.ej.clear();
        self.eg.clear();
        self.si.clear();
        self.sg.clear();
        self.conductor = false;
        for v in [
            &mut self.em,
            &mut self.ev,
            &mut self.sc,
            &mut self.sp,
            &mut self.sv,
        ] {
            v.clear();
        }
    }

    /// Switches the conductor vectors on, with zeros for the entries added so far.
    fn make_conductor(&mut self) {
        if !self.conductor {
            self.conductor = true;
            self.em.resize(self.ei.len(), 0.0);
            self.ev.resize(self.ei.len(), 0.0);
            self.sc.resize(self.si.len(), 0.0);
            self.sp.resize(self.si.len(), 0.0);
            self.sv.resize(self.si.len(), 0.0);
        }
    }

    /// Adds a conducting contact between the metal cores `i` and `j`: conductance `g` (S),
    /// mutual capacitance `cm` (F) and contact potential `vc` (V; the equilibrium is
    /// V_i − V_j = `vc`).
    #[inline]
    pub fn conductor_edge(&mut self, i: usize, j: usize, g: f64, cm: f64, vc: f64) {
        self.make_conductor();
        self.ei.push(i as u32);
        self.ej.push(j as u32);
        self.eg.push(g);
        self.em.push(cm);
        self.ev.push(vc);
    }

    /// Adds a contact of body `i` with a conducting wall at potential `v_wall` (V):
    /// conductance `g` (S), the body's capacitance to the wall `cs` (F, besides its own) and
    /// contact potential `vc` (V; the equilibrium is V_i − V_wall = `vc`).
    #[inline]
    pub fn conductor_sink(&mut self, i: usize, g: f64, cs: f64, v_wall: f64, vc: f64) {
        self.make_conductor();
        self.si.push(i as u32);
        self.sg.push(g);
        self.sc.push(cs);
        self.sp.push(v_wall);
        self.sv.push(vc);
    }

    /// Whether any entry carries a capacitance, a contact potential or a wall potential.
    pub fn is_conductor(&self) -> bool {
        self.conductor
    }

    /// Adds an edge between bodies `i` and `j` of conductance `g` (S).
    #[inline]
    pub fn edge(&mut self, i: usize, j: usize, g: f64) {
        self.ei.push(i as u32);
        self.ej.push(j as u32);
        self.eg.push(g);
        if self.conductor && self.em.len() < self.ei.len() {
            self.em.push(0.0);
            self.ev.push(0.0);
        }
    }

    /// Adds a sink at body `i` of conductance `g` (S).
    #[inline]
    pub fn sink(&mut self, i: usize, g: f64) {
        self.si.push(i as u32);
        self.sg.push(g);
        if self.conductor && self.sc.len() < self.si.len() {
            self.sc.push(0.0);
            self.sp.push(0.0);
            self.sv.push(0.0);
        }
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
    let ns = net.si.len();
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
    // the weights of the system matrix A = C + L_w + diag(w_s): an edge's w = dt G (+ C_m), a
    // sink's dt G (+ C_s); the right-hand side q (+ the sources of the contact potentials and
    // wall potentials, conductor networks only)
    s.we.clear();
    s.ws.clear();
    for (index, (d, &c)) in s.diag.iter_mut().zip(capacitance).enumerate() {
        if !(c.is_finite() && c > 0.0) {
            return Err(RelaxError::Capacitance { index, value: c });
        }
        *d = c;
    }
    let conductor = net.conductor;
    if conductor {
        s.b.clear();
        s.b.extend_from_slice(q);
    }
    for k in 0..ne {
        let (i, j, g) = (net.ei[k] as usize, net.ej[k] as usize, net.eg[k]);
        check_conductor(k, i, Some(j), g, n)?;
        let mut w = dt * g;
        if conductor {
            let (cm, vc) = (net.em[k], net.ev[k]);
            check_conductor(k, i, Some(j), cm, n)?;
            if !vc.is_finite() {
                return Err(RelaxError::Conductance { edge: k, value: vc });
            }
            w += cm;
            let src = dt * g * vc;
            s.b[i] += src;
            s.b[j] -= src;
        }
        s.we.push(w);
        s.diag[i] += w;
        s.diag[j] += w;
    }
    for k in 0..ns {
        let (i, g) = (net.si[k] as usize, net.sg[k]);
        check_conductor(ne + k, i, None, g, n)?;
        let mut w = dt * g;
        if conductor {
            let (cs, vw, vc) = (net.sc[k], net.sp[k], net.sv[k]);
            check_conductor(ne + k, i, None, cs, n)?;
            if !(vw.is_finite() && vc.is_finite()) {
                return Err(RelaxError::Conductance {
                    edge: ne + k,
                    value: if vw.is_finite() { vc } else { vw },
                });
            }
            w += cs;
            s.b[i] += cs * vw + dt * g * (vw + vc);
        }
        s.ws.push(w);
        s.diag[i] += w;
    }
    let rhs: &[f64] = if conductor { &s.b } else { q };
    let qnorm = norm(rhs);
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
    // start at the present potentials (plus the previous correction); r = b − A v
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
    apply_weighted(&s.v, capacitance, net, &s.we, &s.ws, &mut s.ap);
    // the diagonal part of the first A p is formed in the same pass (p = z)
    let (mut rr, mut rz) = (0.0, 0.0);
    for i in 0..n {
        let r = rhs[i] - s.ap[i];
        let z = r * s.diag[i];
        s.r[i] = r;
        s.z[i] = z;
        s.p[i] = z;
        s.ap[i] = capacitance[i] * z;
        rr += r * r;
        rz += r * z;
    }
    let rel = rr.sqrt() / qnorm;
    // a conductor network (strongly coupled by the mutual capacitances: more iterations) sums
    // the iterations' reductions in four interleaved partial sums; the plain network in one
    let (it, rel) = if conductor {
        conjugate_gradients::<4>(s, capacitance, net, tolerance, qnorm, rz, rel)?
    } else {
        conjugate_gradients::<1>(s, capacitance, net, tolerance, qnorm, rz, rel)?
    };
    if let Some(d) = correction {
        d.resize(n, 0.0);
        for i in 0..n {
            d[i] = s.v[i] - q[i] / capacitance[i];
        }
    }
    // flux-form update: each edge moves the same charge out of i and into j
    for k in 0..ne {
        let (i, j) = (net.ei[k] as usize, net.ej[k] as usize);
        let mut dv = s.v[i] - s.v[j];
        if conductor {
            dv -= net.ev[k];
        }
        let flow = dt * net.eg[k] * dv;
        q[i] -= flow;
        q[j] += flow;
    }
    let mut to_ground = 0.0;
    for k in 0..ns {
        let i = net.si[k] as usize;
        let dv = if conductor {
            s.v[i] - net.sp[k] - net.sv[k]
        } else {
            s.v[i]
        };
        let flow = dt * net.sg[k] * dv;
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

/// The Jacobi-preconditioned CG iterations of [`relax_network`] from the state in `s` (v, r,
/// z = p, ap = C p, the inverse diagonal in `diag`, the weights `we`, `ws`), with r·z = `rz`
/// and the relative residual `rel` of the start, until `rel` ≤ `tolerance`: the iterations and
/// the final relative residual. The reductions of an iteration are summed in `L` interleaved
/// partial sums (element i in sum i mod L, the sums added in order at the end; `L` = 1 is the
/// sequential sum), which breaks the chain of dependent additions for `L` > 1.
fn conjugate_gradients<const L: usize>(
    s: &mut RelaxScratch,
    capacitance: &[f64],
    net: &Network,
    tolerance: f64,
    qnorm: f64,
    mut rz: f64,
    mut rel: f64,
) -> Result<(usize, f64), RelaxError> {
    let n = capacitance.len();
    let max_iter = 10 * n + 100;
    let mut it = 0;
    // the elements summed in full rounds of L, and the rest
    let full = n / L * L;
    while rel > tolerance {
        if it >= max_iter {
            return Err(RelaxError::NoConvergence {
                iterations: it,
                relative_residual: rel,
            });
        }
        // A p: its diagonal part C p is in ap already (formed with p)
        add_weighted(&s.p, net, &s.we, &s.ws, &mut s.ap);
        let pap = if L == 1 {
            dot(&s.p, &s.ap)
        } else {
            let (p, ap) = (&s.p[..n], &s.ap[..n]);
            let mut acc = [0.0; L];
            for c in (0..full).step_by(L) {
                for (l, a) in acc.iter_mut().enumerate() {
                    *a += p[c + l] * ap[c + l];
                }
            }
            for i in full..n {
                acc[i - full] += p[i] * ap[i];
            }
            lanes_sum(acc)
        };
        if pap <= 0.0 {
            break;
        }
        let alpha = rz / pap;
        let (mut rr_acc, mut rz_acc) = ([0.0; L], [0.0; L]);
        {
            let (v, r, z) = (&mut s.v[..n], &mut s.r[..n], &mut s.z[..n]);
            let (p, ap, diag) = (&s.p[..n], &s.ap[..n], &s.diag[..n]);
            let mut step = |i: usize, l: usize, rr: &mut [f64; L], rzs: &mut [f64; L]| {
                v[i] += alpha * p[i];
                let ri = r[i] - alpha * ap[i];
                let zi = ri * diag[i];
                r[i] = ri;
                z[i] = zi;
                rr[l] += ri * ri;
                rzs[l] += ri * zi;
            };
            for c in (0..full).step_by(L) {
                for l in 0..L {
                    step(c + l, l, &mut rr_acc, &mut rz_acc);
                }
            }
            for i in full..n {
                step(i, i - full, &mut rr_acc, &mut rz_acc);
            }
        }
        let (rr_new, rz_new) = (lanes_sum(rr_acc), lanes_sum(rz_acc));
        rel = rr_new.sqrt() / qnorm;
        it += 1;
        if rel <= tolerance {
            break;
        }
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            let p = s.z[i] + beta * s.p[i];
            s.p[i] = p;
            s.ap[i] = capacitance[i] * p;
        }
    }
    Ok((it, rel))
}

/// The partial sums of [`conjugate_gradients`] added in order.
#[inline(always)]
fn lanes_sum<const L: usize>(acc: [f64; L]) -> f64 {
    let mut t = acc[0];
    for a in &acc[1..] {
        t += *a;
    }
    t
}

/// out = (C + L_w + diag(w_s)) v on a [`Network`] with the edge weights `we` and sink weights
/// `ws` of the solve (indices checked by the caller).
fn apply_weighted(v: &[f64], c: &[f64], net: &Network, we: &[f64], ws: &[f64], out: &mut [f64]) {
    let n = v.len();
    let (v, c, out) = (&v[..n], &c[..n], &mut out[..n]);
    for i in 0..n {
        out[i] = c[i] * v[i];
    }
    add_weighted(v, net, we, ws, out);
}

/// out += (L_w + diag(w_s)) v: the off-diagonal and sink part of [`apply_weighted`], added to
/// the diagonal part C v already in `out`.
#[inline]
fn add_weighted(v: &[f64], net: &Network, we: &[f64], ws: &[f64], out: &mut [f64]) {
    let n = v.len();
    let (v, out) = (&v[..n], &mut out[..n]);
    for ((&i, &j), &w) in net.ei.iter().zip(&net.ej).zip(we) {
        let (i, j) = (i as usize, j as usize);
        let f = w * (v[i] - v[j]);
        out[i] += f;
        out[j] -= f;
    }
    for (&i, &w) in net.si.iter().zip(ws) {
        let i = i as usize;
        out[i] += w * v[i];
    }
}
