//! The pair-forces stage: every listed pair of the neighbour list, its geometry built once
//! ([`ContactGeometry::pair`]), its force from the contact model ([`crate::contact::evaluate`])
//! and, for a near pair of metal cores, the field stage's conductor force ([`NearSlot`]; in
//! contact or apart), summed to both particles in the order of the pair list; generic over a
//! [`PairHook`], the
//! per-pair pass of another stage (the charge stage's), which the loop calls without knowing
//! its types.
//!
//! Determinism: with one thread the loop scatters directly; with more threads the pairs are
//! evaluated in parallel, over fixed chunks of [`CHUNK`] pairs, into a buffer and gathered per
//! particle in the serial order, so 1 and N threads give bit-identical results.

use crate::contact::extra::PairBodies;
use crate::contact::extra::{ExtraTable, NoExtraTerms};
use crate::contact::hook::{PairAt, PairHook};
use crate::contact::{
    evaluate, ContactGeometry, ContactHistory, ContactModel, ExtraTerms, PairCoeffs, PairOut, Side,
};
use crate::field::NearSlot;
use crate::neighbor::{Domain, NeighborList};
use crate::particles::Spheres;
use crate::rigid::contact_mass::{pair_effective_mass, MemberArm};
use crate::vec3::{add, scale, sub, Vec3};
use rayon::prelude::*;

/// Pairs per chunk of the parallel loop (and of a hook's [`PairHook::Local`] there).
pub(crate) const CHUNK: usize = 1024;

/// Buffer entry of the parallel pair path.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PairBuf {
    f: Vec3,
    ti: Vec3,
    tj: Vec3,
    active: bool,
}

/// (contact count, largest overlap ratio, its particle) of a contact loop.
pub(crate) type Tally = (u64, f64, u32);

/// The empty tally (no contact: particle u32::MAX).
pub(crate) const NO_TALLY: Tally = (0, 0.0, u32::MAX);

/// Deterministic reduction of (count, max ratio, particle): counts add, the larger ratio wins,
/// ties go to the lower index — the result does not depend on how the work was split.
pub(crate) fn max_with_count(a: Tally, b: Tally) -> Tally {
    let c = a.0 + b.0;
    if b.1 > a.1 || (b.1 == a.1 && b.2 < a.2) {
        (c, b.1, b.2)
    } else {
        (c, a.1, a.2)
    }
}

/// A pair loop's contact count and largest overlap ratio, (count, ratio, particle): the
/// particle `p` is the smaller sphere of the pair (ties: the lower index), u32::MAX for none.
/// Folded with [`max_with_count`], so that serial and parallel loops report the same.
#[inline(always)]
fn tally_contact(t: &mut Tally, ratio: f64, p: u32) {
    t.0 += 1;
    if ratio > t.1 || (ratio == t.1 && p < t.2) {
        t.1 = ratio;
        t.2 = p;
    }
}

/// A pair in contact as the loop tallies it: its overlap over the smaller radius and that
/// sphere (the first on a tie).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Touch {
    ratio: f64,
    smaller: u32,
}

/// The [`PairCtx`] of world `$w` whose springs advance by `$dt` (borrowing the world's fields
/// one by one, so that its spheres and neighbour list can be borrowed mutably beside it).
macro_rules! pair_ctx {
    ($w:expr, $dt:expr) => {
        $crate::pipeline::pairs::PairCtx::new(
            &$w.domain,
            &$w.contact_mass,
            &$w.member_arms,
            &$w.coeffs,
            $w.materials.len(),
            &$w.model,
            $dt,
            $w.range,
        )
    };
}
pub(crate) use pair_ctx;

/// Read-only data of the pair loop, generic over the table of extra terms: the model's own
/// [`crate::contact::ExtraTerms`] when one is on, [`crate::contact::extra::NoExtraTerms`]
/// otherwise, so that a run without extra terms compiles to a loop without their code.
pub(crate) struct PairCtx<'a, X: ExtraTable> {
    /// Periodic length per axis (0 = not periodic).
    period: Vec3,
    /// Contact mass of each sphere ([`crate::world::World::contact_mass`]).
    mass: &'a [f64],
    /// Members' levers for the exact effective mass (empty: none).
    arms: &'a [MemberArm],
    coeffs: &'a [PairCoeffs],
    nm: usize,
    model: &'a ContactModel,
    /// The extra terms evaluated for every visited pair.
    extra: &'a X,
    dt: f64,
    range: f64,
    /// The field stage's near conductor pairs per slot of the neighbour list
    /// ([`crate::field::FieldStage::prepare`]): their force is added in the pair's visit.
    near: Option<&'a [NearSlot]>,
}

impl<'a> PairCtx<'a, ExtraTerms> {
    /// The loop's constants: the model's extra terms; springs advance by `dt`; pairs are
    /// visited within `range` of touching.
    pub(crate) fn new(
        domain: &'a Domain,
        mass: &'a [f64],
        arms: &'a [MemberArm],
        coeffs: &'a [PairCoeffs],
        nm: usize,
        model: &'a ContactModel,
        dt: f64,
        range: f64,
    ) -> Self {
        let mut period = [0.0; 3];
        for k in 0..3 {
            if domain.periodic[k] {
                period[k] = domain.length(k);
            }
        }
        PairCtx {
            period,
            mass,
            arms,
            coeffs,
            nm,
            model,
            extra: &model.extra,
            dt,
            range,
            near: None,
        }
    }

    /// The same loop, which also adds the conductor force of the near pairs of `near` (one
    /// entry per slot of the neighbour list).
    pub(crate) fn with_near(self, near: Option<&'a [NearSlot]>) -> Self {
        PairCtx { near, ..self }
    }
}

impl<'a, X: ExtraTable> PairCtx<'a, X> {
    /// The same loop constants over the extra terms `extra`.
    fn with_extra<'b, Y: ExtraTable>(&self, extra: &'b Y) -> PairCtx<'b, Y>
    where
        'a: 'b,
    {
        PairCtx {
            period: self.period,
            mass: self.mass,
            arms: self.arms,
            coeffs: self.coeffs,
            nm: self.nm,
            model: self.model,
            extra,
            dt: self.dt,
            range: self.range,
            near: self.near,
        }
    }

    /// One pair: Some((force out, Some(touch) in contact, None beyond it)) when a force acts.
    /// The hook sees the pair in contact, or apart.
    ///
    /// `i` and `j` must be below `s.len()`; every array of `s` has that length (the builder
    /// and `permute` keep them equal, and the neighbour list only holds indices below it).
    /// The hot loop therefore reads `s` without bounds checks (checked in debug builds).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn pair<H: PairHook>(
        &self,
        s: &Spheres,
        i: usize,
        j: usize,
        k: usize,
        kk: usize,
        h: &mut ContactHistory,
        hook: &H,
        local: &mut H::Local,
    ) -> Option<(PairOut, Option<Touch>)> {
        macro_rules! at {
            ($v:expr, $k:expr) => {{
                debug_assert!($k < $v.len());
                // SAFETY: see the doc comment: i, j < s.len() == $v.len().
                unsafe { *$v.get_unchecked($k) }
            }};
        }
        let xi = at!(s.x, i);
        let xj = at!(s.x, j);
        let mut d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
        for k in 0..3 {
            let l = self.period[k];
            if l > 0.0 {
                if d[k] > 0.5 * l {
                    d[k] -= l;
                } else if d[k] < -0.5 * l {
                    d[k] += l;
                }
            }
        }
        let rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let ri = at!(s.radius, i);
        let rj = at!(s.radius, j);
        let ck = at!(s.material, i) as usize * self.nm + at!(s.material, j) as usize;
        // a near pair of conductors: the field stage's force of the pair, along d (on i)
        let near = match self.near {
            Some(t) if rsq > 0.0 => {
                let dist = rsq.sqrt();
                let f = t[k].pair_force(
                    at!(s.charge, i),
                    at!(s.charge, j),
                    dist,
                    self.coeffs[ck].cohesion_factor,
                );
                f.map(|f| scale(d, f / dist))
            }
            _ => None,
        };
        let with_near = |out: Option<PairOut>| match (out, near) {
            (Some(mut o), Some(f)) => {
                o.force = add(o.force, f);
                Some(o)
            }
            (None, Some(f)) => Some(PairOut {
                force: f,
                ..PairOut::default()
            }),
            (out, None) => out,
        };
        let reach = ri + rj + self.range;
        if rsq >= reach * reach || rsq == 0.0 {
            if h.is_active() {
                *h = ContactHistory::default();
            }
            hook.apart(local, kk);
            return with_near(None).map(|o| (o, None));
        }
        let side = |p: usize, radius: f64| Side {
            radius,
            mass: at!(self.mass, p),
            v: at!(s.v, p),
            omega: at!(s.omega, p),
        };
        let mut g = ContactGeometry::pair(d, rsq.sqrt(), side(i, ri), side(j, rj));
        if !self.arms.is_empty() {
            g.m_eff = pair_effective_mass(
                &at!(self.arms, i),
                &at!(self.arms, j),
                at!(self.mass, i),
                at!(self.mass, j),
                g.n,
                g.m_eff,
            );
        }
        let c = &self.coeffs[ck];
        let out = evaluate(self.model, Some(self.extra), c, &mut g, h, self.dt, || {
            PairBodies {
                charge: [at!(s.charge, i), at!(s.charge, j)],
                radius: [ri, rj],
            }
        });
        if g.delta > 0.0 {
            hook.contact(local, PairAt { i, j, k, kk, ck }, c, &g);
            let (r_min, smaller) = if ri <= rj { (ri, i) } else { (rj, j) };
            let touch = Touch {
                ratio: g.delta / r_min,
                smaller: smaller as u32,
            };
            with_near(out).map(|o| (o, Some(touch)))
        } else {
            hook.apart(local, kk);
            with_near(out).map(|o| (o, None))
        }
    }
}

/// The pair-forces stage over the listed pairs, serial or parallel: instantiated without the
/// extra terms' code when none is on. `locals` holds the hook's state, one per chunk of
/// [`CHUNK`] pairs for the parallel loop, at least one for the serial one.
pub(crate) fn pair_stage<H: PairHook>(
    ctx: &PairCtx<ExtraTerms>,
    nl: &mut NeighborList,
    s: &mut Spheres,
    buf: &mut Vec<PairBuf>,
    hook: &H,
    locals: &mut [H::Local],
    parallel: bool,
) -> Tally {
    if ExtraTable::is_empty(ctx.extra) {
        let ctx = ctx.with_extra(&NoExtraTerms {});
        if parallel {
            pairs_parallel(&ctx, nl, s, buf, hook, locals)
        } else {
            pairs_serial(&ctx, nl, s, hook, &mut locals[0])
        }
    } else if parallel {
        pairs_parallel(ctx, nl, s, buf, hook, locals)
    } else {
        pairs_serial(ctx, nl, s, hook, &mut locals[0])
    }
}

/// The serial pair loop: forces scattered directly, in pair order. `local` is the hook's state
/// over the whole list.
fn pairs_serial<H: PairHook, X: ExtraTable>(
    ctx: &PairCtx<X>,
    nl: &mut NeighborList,
    s: &mut Spheres,
    hook: &H,
    local: &mut H::Local,
) -> Tally {
    let n = s.len();
    let mut tally = NO_TALLY;
    for i in 0..n {
        let (a, b) = (nl.start[i] as usize, nl.start[i + 1] as usize);
        if a == b {
            continue;
        }
        // i's sums stay in registers over its row; j's are scattered. The order of the
        // additions into each particle is still that of the pair list: every contribution to
        // i from earlier rows (as j) is already in s.force[i].
        let mut fi = s.force[i];
        let mut ti = s.torque[i];
        for (kk, (&j, h)) in nl.j[a..b].iter().zip(nl.hist[a..b].iter_mut()).enumerate() {
            let j = j as usize;
            let k = a + kk;
            if let Some((out, touch)) = ctx.pair(s, i, j, k, k, h, hook, local) {
                if let Some(t) = touch.filter(|t| t.ratio > 0.0) {
                    tally_contact(&mut tally, t.ratio, t.smaller);
                }
                fi = add(fi, out.force);
                ti = add(ti, out.torque_i);
                debug_assert!(j < s.force.len() && j < s.torque.len());
                // SAFETY: j < s.len() (see PairCtx::pair), and force and torque have that length.
                let (fj, tj) =
                    unsafe { (s.force.get_unchecked_mut(j), s.torque.get_unchecked_mut(j)) };
                *fj = sub(*fj, out.force);
                *tj = add(*tj, out.torque_j);
            }
        }
        s.force[i] = fi;
        s.torque[i] = ti;
    }
    tally
}

/// The parallel pair loop: every pair in parallel over chunks of [`CHUNK`] pairs (no
/// allocation), into `buf`, then gathered per particle in the serial order. `locals` holds the
/// hook's state per chunk (at least `nl.len().div_ceil(CHUNK)` of them).
fn pairs_parallel<H: PairHook, X: ExtraTable>(
    ctx: &PairCtx<X>,
    nl: &mut NeighborList,
    s: &mut Spheres,
    buf: &mut Vec<PairBuf>,
    hook: &H,
    locals: &mut [H::Local],
) -> Tally {
    let np = nl.len();
    assert!(
        locals.len() >= np.div_ceil(CHUNK),
        "a pair hook needs one local state per chunk"
    );
    if buf.len() != np {
        buf.resize(np, PairBuf::default());
    }
    // 1. every pair in parallel, over fixed-size pair chunks
    let tally = {
        let s = &*s;
        let (pi, jv) = (&nl.pair_i, &nl.j);
        nl.hist
            .par_chunks_mut(CHUNK)
            .zip(buf.par_chunks_mut(CHUNK))
            .zip(locals.par_iter_mut())
            .enumerate()
            .map(|(c, ((h, b), local))| {
                let base = c * CHUNK;
                let mut tally = NO_TALLY;
                for (kk, (h, b)) in h.iter_mut().zip(b.iter_mut()).enumerate() {
                    let k = base + kk;
                    let i = pi[k] as usize;
                    let j = jv[k] as usize;
                    match ctx.pair(s, i, j, k, kk, h, hook, local) {
                        Some((out, touch)) => {
                            *b = PairBuf {
                                f: out.force,
                                ti: out.torque_i,
                                tj: out.torque_j,
                                active: true,
                            };
                            if let Some(t) = touch.filter(|t| t.ratio > 0.0) {
                                tally_contact(&mut tally, t.ratio, t.smaller);
                            }
                        }
                        None => b.active = false,
                    }
                }
                tally
            })
            .reduce(|| NO_TALLY, max_with_count)
    };
    // 2. gather in the serial order: first as j (ascending pair index), then as i
    {
        let nl = &*nl;
        let buf = &*buf;
        s.force
            .par_iter_mut()
            .zip(s.torque.par_iter_mut())
            .enumerate()
            .with_min_len(1024)
            .for_each(|(p, (f, t))| {
                let mut fp = *f;
                let mut tp = *t;
                for &k in &nl.rev_k[nl.rev_start[p] as usize..nl.rev_start[p + 1] as usize] {
                    let b = &buf[k as usize];
                    if b.active {
                        fp = sub(fp, b.f);
                        tp = add(tp, b.tj);
                    }
                }
                for b in &buf[nl.start[p] as usize..nl.start[p + 1] as usize] {
                    if b.active {
                        fp = add(fp, b.f);
                        tp = add(tp, b.ti);
                    }
                }
                *f = fp;
                *t = tp;
            });
    }
    tally
}
