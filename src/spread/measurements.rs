//! The measure phase of a spreading run: the bed in its window (packing eq 3, its spread over
//! sub-windows, height map, Sa, pores, orientation), the pile at the end of the travel
//! (agglomerates), the recorders' summaries (mass flow, contact force, the avalanche angle),
//! the parcel grid's regimes (`piv::regime`), the charge distribution and the mass balance.
//! Each part is a function of a state copied out of the engine, so it can be checked on a
//! configuration built by hand.

use dem::measure::{self, Snapshot};
use dem::prelude::Domain;

use super::config::MeasureSpec;
use super::electrostatics::{self, ElectrostaticsReport};
use super::plot::SideFrame;
use super::run::RunState;
use super::{Frame, MassBalance, ORIENTATION_ANISOTROPY};

/// The bed in its window.
pub struct Bed {
    /// Packing (eq 3).
    pub packing: measure::packing::Packing,
    /// Packing over sub-windows.
    pub packing_spread: measure::packing::PackingSpread,
    /// Height map (Sa, Sq).
    pub height_map: measure::surface::HeightMap,
    /// Surface pores.
    pub pores: measure::surface::Pores,
    /// Long axes of the elongated clumps.
    pub orientation: measure::orientation::Orientation,
}

/// Everything the measure phase found.
pub struct Measured {
    pub window_x_m: [f64; 2],
    pub bed: Bed,
    pub agglomerates: measure::agglomerate::Agglomerates,
    pub charge: Option<measure::agglomerate::ChargeDistribution>,
    pub mass_flow: measure::flow::MassFlowSummary,
    pub mass_flow_series: Vec<(f64, f64, bool)>,
    pub profile: Vec<measure::flow::ProfilePoint>,
    pub theta_counts: Vec<f64>,
    pub theta_points: Vec<[f64; 3]>,
    pub force: measure::force::ForceSummary,
    pub fc90_massflow_r: Option<f64>,
    pub series: Vec<[f64; 6]>,
    pub parcels: measure::parcels::VelocityGrid,
    pub regimes: piv::regime::RegimeMap,
    pub avalanche_deg: Option<f64>,
    pub avalanche_frames_deg: Vec<Option<f64>>,
    pub side_frames: Vec<SideFrame>,
    pub electrostatics: Option<ElectrostaticsReport>,
    pub mass_balance: MassBalance,
}

/// The bed window in x: the travel from `x_rear0` to `x_rear_end` less `window_start_frac` of
/// it at the start and `window_end_frac` at the end (m).
pub fn bed_window(x_rear0: f64, x_rear_end: f64, m: &MeasureSpec) -> [f64; 2] {
    let travel = x_rear_end - x_rear0;
    [
        x_rear0 + m.window_start_frac * travel,
        x_rear_end - m.window_end_frac * travel,
    ]
}

/// The bed between `wx` in x, 0 and `width` in y, of layer thickness `gap` (m), powder density
/// `density` (kg/m³).
pub fn bed(
    snap: &Snapshot,
    wx: [f64; 2],
    width: f64,
    gap: f64,
    density: f64,
    m: &MeasureSpec,
) -> Bed {
    let window = measure::packing::PackingWindow {
        x: wx,
        y: [0.0, width],
        floor_z: 0.0,
        layer_thickness: gap,
        top_z: None,
    };
    let packing = measure::packing::packing_density(snap, &window, density);
    let packing_spread = measure::packing::packing_spread(snap, &window, density, m.subwindows, 1);
    let height_map = measure::surface::height_map(snap, wx, [0.0, width], m.height_cell_m, 0.0);
    let pores = measure::surface::pores(&height_map, m.pore_depth_m, m.pore_min_cells);
    let orientation = measure::orientation::orientation(
        snap,
        &measure::Aabb {
            min: [wx[0], 0.0, f64::NEG_INFINITY],
            max: [wx[1], width, f64::INFINITY],
        },
        ORIENTATION_ANISOTROPY,
    );
    Bed {
        packing,
        packing_spread,
        height_map,
        pores,
        orientation,
    }
}

/// Numbers and masses of the bed (centre of mass behind `x_rear_end`), the pile (at or ahead
/// of it) and the lost bodies (a member outside `domain` or non-finite, or missing from `fin`
/// against the `inserted` bodies of mass `inserted_kg`), per body.
pub fn mass_balance(
    fin: &Frame,
    domain: &Domain,
    x_rear_end: f64,
    inserted: usize,
    inserted_kg: f64,
) -> MassBalance {
    let nb = fin.n_bodies;
    let (mut b_m, mut b_x, mut b_in) = (vec![0.0; nb], vec![0.0; nb], vec![true; nb]);
    for i in 0..fin.x.len() {
        let x = fin.x[i];
        let inside = x.iter().all(|c| c.is_finite())
            && x[0] >= domain.lo[0]
            && x[0] <= domain.hi[0]
            && x[1] >= domain.lo[1] - 1e-9
            && x[1] <= domain.hi[1] + 1e-9
            && x[2] >= -fin.r[i]
            && x[2] <= domain.hi[2];
        let k = fin.body[i];
        b_m[k] += fin.m[i];
        b_x[k] += fin.m[i] * x[0];
        b_in[k] &= inside;
    }
    let (mut bed, mut pile, mut lost) = (0usize, 0usize, 0usize);
    let (mut bed_kg, mut pile_kg, mut lost_kg) = (0.0, 0.0, 0.0);
    for k in 0..nb {
        let xc = if b_m[k] > 0.0 {
            b_x[k] / b_m[k]
        } else {
            f64::NAN
        };
        if !b_in[k] || !xc.is_finite() {
            lost += 1;
            lost_kg += b_m[k];
        } else if xc < x_rear_end {
            bed += 1;
            bed_kg += b_m[k];
        } else {
            pile += 1;
            pile_kg += b_m[k];
        }
    }
    let present_kg: f64 = fin.m.iter().sum();
    lost += inserted.saturating_sub(nb);
    lost_kg += (inserted_kg - present_kg).max(0.0);
    MassBalance {
        inserted,
        bed,
        pile,
        lost,
        inserted_kg,
        bed_kg,
        pile_kg,
        lost_kg,
    }
}

/// The measure phase on a run that has relaxed (`RunState::measure`), `fin` its final state
/// (`RunState::replay`: read from the dumps).
pub(crate) fn measure(st: &mut RunState, fin: Frame) -> Result<Measured, String> {
    let rec = st
        .recorders
        .take()
        .ok_or("measure: the spread phase has not run")?;
    let (spec, l) = (&st.spec, &st.layout);
    let (p, q, m) = (&spec.powder, &spec.process, &spec.measure);
    let t_s = st.blade_log.started_s.unwrap_or(0.0);
    let x_rear_end = st.blade_rear_end();
    let end_frame = rec.end_of_travel.frame.unwrap_or_else(|| fin.clone());
    let fsnap = fin.snapshot(l.periodic_y, l.electrostatics);

    // Bed measurements.
    let wx = bed_window(l.blade.x_rear0, x_rear_end, m);
    let bed = bed(&fsnap, wx, l.g.width_m, q.gap_m, p.density_kg_m3, m);

    // Pile and cohesion at the end of the travel.
    let esnap = end_frame.snapshot(l.periodic_y, false);
    let agglomerates = measure::agglomerate::agglomerates(&esnap, m.bond_threshold_n, 10);
    let charge = if l.electrostatics {
        let qmax = (0..fin.x.len())
            .map(|i| (fin.q[i] / fin.m[i]).abs())
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let h = if qmax > 0.0 { qmax * 1.0001 } else { 1e-9 };
        measure::agglomerate::charge_distribution(&fsnap, -h, h, 40)
    } else {
        None
    };

    // Flow, force, regimes.
    let flow = &rec.mass_flow.flow;
    let force = &rec.blade_force.force;
    let mass_flow = flow.summary();
    let fc90_bins = force.fc90_per_bin(t_s, m.mass_flow_bin_s, mass_flow.mass_per_bin_kg.len());
    let fc90_massflow_r = measure::force::correlation(&fc90_bins, &mass_flow.mass_per_bin_kg);
    let grid = rec.parcels.parcels.grid();
    let pg = piv::regime::VelocityGrid {
        nx: grid.nx,
        nz: grid.nz,
        x0: grid.x0 + 0.5 * grid.dx,
        z0: grid.z0 + 0.5 * grid.dz,
        dx: grid.dx,
        dz: grid.dz,
        vx: grid.vx.clone(),
        vz: grid.vz.clone(),
        valid: grid.valid.clone(),
    };
    let settings = piv::regime::RegimeSettings {
        blade_direction: 1.0,
        remove_mean_x: true,
        align_half_angle_deg: m.regime_align_half_angle_deg,
        deposition_half_angle_deg: m.regime_deposition_half_angle_deg,
        min_coherence: m.regime_min_coherence,
        still_fraction: m.regime_still_fraction,
    };
    let regimes = piv::regime::classify(&pg, &settings).map_err(|e| e.to_string())?;
    let frames = &rec.avalanche.frames;
    let late: Vec<f64> = frames[frames.len() / 2..]
        .iter()
        .filter_map(|(_, a)| *a)
        .collect();
    let avalanche_deg = measure::stats::mean(&late);

    let mass_balance = mass_balance(
        &fin,
        &l.domain,
        x_rear_end,
        st.inserted.bodies,
        st.inserted.kg,
    );
    let pile_force_ratio = rec.end_of_travel.pile_force_ratio;
    let electrostatics = st.electro.take().map(|setup| {
        electrostatics::report(
            setup,
            &st.world,
            &fin.q,
            &fin.m,
            &fin.x,
            &fin.body,
            x_rear_end,
            st.inserted.kg,
            pile_force_ratio.unwrap_or_default(),
        )
    });
    Ok(Measured {
        window_x_m: wx,
        bed,
        agglomerates,
        charge,
        profile: flow.profile(),
        theta_counts: flow.theta_histogram().counts.clone(),
        theta_points: flow.points().to_vec(),
        mass_flow_series: flow.series(),
        mass_flow,
        force: force.summary(),
        fc90_massflow_r,
        series: rec.blade_force.series,
        parcels: grid,
        regimes,
        avalanche_deg,
        avalanche_frames_deg: frames.iter().map(|(_, a)| *a).collect(),
        side_frames: rec.side_view.frames,
        electrostatics,
        mass_balance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spheres of radius `r` and density `rho` at the given centres, at rest, one body each.
    fn frame(centres: Vec<[f64; 3]>, r: f64, rho: f64) -> Frame {
        let n = centres.len();
        Frame {
            time: 0.0,
            v: vec![[0.0; 3]; n],
            r: vec![r; n],
            m: vec![rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3); n],
            q: vec![0.0; n],
            contacts: Vec::new(),
            body: (0..n).collect(),
            n_plain: n,
            n_bodies: n,
            clumps: false,
            x: centres,
        }
    }

    #[test]
    fn a_simple_cubic_bed_packs_at_pi_over_six() {
        // spheres of 25 um on a 50 um cubic lattice filling the window 1 mm x 0.5 mm x H = 300 um
        let (r, rho, gap, width) = (25e-6, 7970.0, 300e-6, 0.5e-3);
        let mut c = Vec::new();
        for ix in 0..20 {
            for iy in 0..10 {
                for iz in 0..6 {
                    let at = |i: usize| (2 * i + 1) as f64 * r;
                    c.push([1e-3 + at(ix), at(iy), at(iz)]);
                }
            }
        }
        let fr = frame(c, r, rho);
        let spec = crate::spread::SpreadSpec::preset("prep").unwrap();
        let b = bed(
            &fr.snapshot(None, false),
            [1e-3, 2e-3],
            width,
            gap,
            rho,
            &spec.measure,
        );
        let expect = std::f64::consts::PI / 6.0;
        assert!(
            (b.packing.fraction - expect).abs() < 1e-9,
            "{} vs pi/6",
            b.packing.fraction
        );
        // every sub-window holds the same lattice: no spread
        assert!(b.packing_spread.sd < 1e-9, "{:?}", b.packing_spread);
    }

    /// The window's share over the pile as inserted: all, none, part, and a degenerate window.
    #[test]
    fn the_window_under_the_initial_pile_is_the_overlap_over_the_window() {
        use crate::spread::window_under_pile_fraction as f;
        // the quick scale: window 1.1-2.75 mm, pile 1.0-2.6 mm
        assert!((f([1.1e-3, 2.75e-3], [1.0e-3, 2.6e-3]) - 1.5 / 1.65).abs() < 1e-12);
        assert_eq!(f([1.1e-3, 2.0e-3], [1.0e-3, 2.6e-3]), 1.0);
        assert_eq!(f([2.9e-3, 5.0e-3], [1.0e-3, 2.6e-3]), 0.0);
        assert_eq!(f([2.0e-3, 2.0e-3], [1.0e-3, 2.6e-3]), 0.0);
    }

    #[test]
    fn bed_window_leaves_out_the_fractions_of_the_travel() {
        let mut m = crate::spread::SpreadSpec::preset("prep").unwrap().measure;
        m.window_start_frac = 0.2;
        m.window_end_frac = 0.25;
        let w = bed_window(0.5e-3, 3.5e-3, &m);
        assert!(
            (w[0] - 1.1e-3).abs() < 1e-15 && (w[1] - 2.75e-3).abs() < 1e-15,
            "{w:?}"
        );
    }

    #[test]
    fn mass_balance_sorts_bodies_into_bed_pile_and_lost() {
        let r = 20e-6;
        let domain = Domain {
            lo: [0.0, 0.0, -1e-3],
            hi: [5e-3, 0.5e-3, 2e-3],
            periodic: [false; 3],
        };
        // behind the blade's rear face at 2 mm: bed; at or ahead: pile; outside or NaN: lost
        let fr = frame(
            vec![
                [0.5e-3, 0.1e-3, r],
                [1.9e-3, 0.2e-3, r],
                [2.0e-3, 0.2e-3, r],
                [3.0e-3, 0.2e-3, r],
                [3.0e-3, 0.2e-3, -1e-3],
                [f64::NAN, 0.2e-3, r],
            ],
            r,
            7970.0,
        );
        let m1 = fr.m[0];
        // one more body inserted than present: lost as well, with its mass
        let mb = mass_balance(&fr, &domain, 2.0e-3, 7, 7.0 * m1);
        assert_eq!((mb.bed, mb.pile, mb.lost, mb.inserted), (2, 2, 3, 7));
        assert!((mb.bed_kg - 2.0 * m1).abs() < 1e-24);
        assert!((mb.pile_kg - 2.0 * m1).abs() < 1e-24);
        assert!((mb.lost_kg - 3.0 * m1).abs() < 1e-24);
    }
}
