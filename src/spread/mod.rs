//! The `spread` scenario: the paper's powder-spreading experiment (its §2.3) on the DEM engine,
//! measured the way the paper measured it (`dem::measure`).
//!
//! **Set-up** (x = spreading direction, y across, z up; SI units):
//! - a stainless base plate z = 0 and a stainless blade (a box of thickness `blade_thickness_m`
//!   along x, across the whole width) whose lower edge sits at the layer thickness H (300 µm)
//!   and which moves at `blade_speed_m_s` (50 mm/s) toward +x;
//! - side walls of optical glass at y = 0 and y = W (the paper's set-up), periodic sides or
//!   none;
//! - temporary plane walls (`[[process.gates]]`: a gate holding the heap, a plug), each acting
//!   over its time window from the start of the run (the engine's wall window), and the
//!   blade's start and stop times (`process.blade_start_s`, `blade_stop_s`);
//! - the pile rained from the size and shape distributions, or read from a LAMMPS/LIGGGHTS
//!   data file (`powder.particles`); one cohesion law (`powder.cohesion`: DMT, SJKR or off)
//!   for every particle pair;
//! - every wall with its Table 2 friction (particle–steel, particle–glass); restitution, rolling
//!   friction and surface energy of the walls taken equal to the particle–particle values
//!   (the paper gives only the wall friction: stated in the output);
//! - the modulus is softened (`sim_youngs_modulus_pa`): the time step grows as E^(−1/2)
//!   (Rayleigh time) and contacts last longer (Hertz t_c ∝ E^(−2/5)) with larger overlaps
//!   (δ ∝ E^(−2/3) at a given force). A DMT bond at the physical γ would take far more work to
//!   break at the softened modulus (∝ E*^(−2/3)), so the surface energy is scaled per material
//!   pair, γ_sim = γ (E*_sim/E*)^(2/5) (`[domain] cohesion_scaling`, default `"washino"`;
//!   `dem::contact::dmt::CohesionScaling`), which keeps the separation work and the two-body
//!   capture and rebound speeds and lowers the pull-off force: the output states the values
//!   and these consequences.
//!
//! **The run: phases over one [`run::RunState`]**, in this order ([`run_with`] calls them):
//! 1. **insertion** ([`run::insertion`]): `pile_particles` diameters drawn from the size
//!    distribution (seeded), a shape class per body, the bodies rained without overlaps into
//!    the box in front of the blade (`powder`);
//! 2. **set-up** ([`run::set_up`]): the world built once from the scenario and the pile
//!    (materials, plate, the blade down to the plate so the gap is closed, glass sides,
//!    capillary bridges, the charge and field stages), or the checkpoint's state when resuming;
//!    the geometry and step counts resolved once ([`run::Layout`]);
//! 3. **settle** ([`run::RunState::settle`]): `settle_time_s` under gravity with the gap
//!    closed, then the settled pile's angle (edge tracing);
//! 4. **spread** ([`run::RunState::spread`]): the gap opens, the blade travels `travel_m` at the
//!    blade speed (the deposition zone); the recorders ([`recorders`]) are attached at its
//!    start and called after each of its steps: every `sample_interval_s` the mass flow and
//!    velocity profile through RoI-v, the contact forces in RoI-f with the time series, the
//!    parcel grid next to the glass wall at y = 0 and the camera frames; every frame
//!    (`frames` per travel, and at the last step) the avalanche angle, the side view and the
//!    VTK frames; at the last step the state at the end of the travel;
//! 5. **relax** ([`run::RunState::relax`]): the blade stops, the bed relaxes for
//!    max(√(2H/g), 2 ms);
//! 6. **measure** ([`run::RunState::measure`], [`measurements`]): the bed in a window that
//!    leaves out `window_start_frac` of the travel at the start and `window_end_frac` at the
//!    end (packing eq 3, its spread over sub-windows, height map, Sa, pores, orientation), the
//!    agglomerates at the end of the travel, the avalanche angle over the second half of the
//!    frames, regimes by `piv::regime`, the charge distribution, the mass balance;
//! 7. **report** ([`run::RunState::report`]): the [`SpreadResult`] with the statements about
//!    the softened modulus; `report` writes it out.
//!
//! The engine is stepped in one place ([`run::RunState::advance`]), which also writes the
//! checkpoints of [`resume`] (world, recorders, phase and step) and, when asked, the dumps of
//! [`dumps`]. [`export`] writes the scenario as a LAMMPS deck with the same dumps, and
//! [`measure_dumps`] measures any run's dumps through [`run::RunState::replay`]: the recorders
//! and the measure phase above, fed from the snapshots.

pub mod config;
pub mod data_files;
pub mod dumps;
pub mod electrostatics;
pub mod export;
pub mod export_liggghts;
pub mod measurements;
pub mod plot;
pub mod powder;
pub mod recorders;
pub mod report;
pub mod resume;
pub mod run;

use std::path::{Path, PathBuf};

use dem::measure::{self, Contact, Snapshot};
use dem::prelude::*;
use serde::Serialize;

pub use config::{CapillarySpec, ChargeSpec, Electrostatics, Scale, Sides, SpreadSpec};
pub use resume::CheckpointPlan;
pub use run::Phase;

/// Where a run is, for a progress display.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// The phase's name ([`Phase::name`]): "settle", "spread", "relax" or "measure".
    pub phase: &'static str,
    /// Simulated time so far (s).
    pub sim_time_s: f64,
    /// Simulated time of the whole run (s).
    pub sim_total_s: f64,
    /// Wall time so far (s).
    pub wall_s: f64,
}

/// Numbers of particles and masses in each part at the end.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MassBalance {
    /// Particles inserted.
    pub inserted: usize,
    /// Behind the blade's rear face, inside the domain: the bed.
    pub bed: usize,
    /// At or ahead of the blade's rear face (under it and in front): the pile.
    pub pile: usize,
    /// Outside the domain, non-finite, or missing from the engine's state.
    pub lost: usize,
    /// Mass inserted (kg).
    pub inserted_kg: f64,
    /// Bed mass (kg).
    pub bed_kg: f64,
    /// Pile mass (kg).
    pub pile_kg: f64,
    /// Lost mass (kg).
    pub lost_kg: f64,
}

/// Eigenvalue ratio λ₁/λ₂ of a clump's member-centre moment above which it counts as
/// elongated in the bed-orientation measurement (`dem::measure::orientation`).
pub const ORIENTATION_ANISOTROPY: f64 = 2.0;

/// The fraction of the bed window `window` (x, m) that lies over the initial pile's x-extent
/// `pile` (m): there the blade skims the settled pile's foot instead of laying powder on the
/// bare plate (0 for a window beyond the pile, 1 for one under it).
pub fn window_under_pile_fraction(window: [f64; 2], pile: [f64; 2]) -> f64 {
    let len = window[1] - window[0];
    if !(len > 0.0) {
        return 0.0;
    }
    let overlap = (window[1].min(pile[1]) - window[0].max(pile[0])).max(0.0);
    (overlap / len).clamp(0.0, 1.0)
}

/// Everything a run measured, in SI units (the JSON summary converts).
#[derive(Debug, Clone, Serialize)]
pub struct SpreadResult {
    /// The resolved scenario.
    pub spec: SpreadSpec,
    /// Geometry after the scale.
    pub domain: config::ResolvedDomain,
    /// Size distribution used.
    pub size_source: String,
    /// Particles (bodies: spheres and clumps) simulated.
    pub n_particles: usize,
    /// Spheres simulated (clump members counted one by one).
    pub n_spheres: usize,
    /// Bodies of an elongated shape class (target ψ_S < 0.9).
    pub n_elongated: usize,
    /// Shape distribution used.
    pub shape_source: String,
    /// Time step (s).
    pub dt_s: f64,
    /// Simulated time of each phase (s).
    pub settle_s: f64,
    /// Spreading time (s).
    pub spread_s: f64,
    /// Relaxation after the blade stopped (s).
    pub relax_s: f64,
    /// Bed window [x0, x1] (m).
    pub window_x_m: [f64; 2],
    /// The x-extent of the pile as inserted, before it settled (m).
    pub initial_pile_x_m: [f64; 2],
    /// Packing of the bed window (eq 3).
    pub packing: measure::packing::Packing,
    /// Packing over sub-windows.
    pub packing_spread: measure::packing::PackingSpread,
    /// Height map resolution (m) and roughness.
    pub height_cell_m: f64,
    /// Sa (m).
    pub sa_m: f64,
    /// Sq (m).
    pub sq_m: f64,
    /// Surface pores.
    pub pores: measure::surface::Pores,
    /// Mass flow through RoI-v.
    pub mass_flow: measure::flow::MassFlowSummary,
    /// Velocity against height in RoI-v.
    pub profile: Vec<measure::flow::ProfilePoint>,
    /// θ histogram in RoI-v (5° bins from −90°).
    pub theta_counts: Vec<f64>,
    /// Contact force in RoI-f.
    pub force: measure::force::ForceSummary,
    /// Pearson r of per-bin F_c-90 against per-bin mass flow.
    pub fc90_massflow_r: Option<f64>,
    /// Avalanche angle of the pile during spreading (mean over frames of the second half) (deg).
    pub avalanche_deg: Option<f64>,
    /// Avalanche angle of each frame measured (deg).
    pub avalanche_frames_deg: Vec<Option<f64>>,
    /// Angle of the settled pile before the blade moved (deg).
    pub settled_angle_deg: Option<f64>,
    /// Regime classification of the parcel grid.
    pub regimes: piv::regime::RegimeMap,
    /// Agglomerates at the end of the travel.
    pub agglomerates: measure::agglomerate::Agglomerates,
    /// Long axes of the elongated clumps in the bed window (order parameters).
    pub bed_orientation: measure::orientation::Orientation,
    /// Charge distribution at the end (q/m per body), when charge is simulated.
    pub charge: Option<measure::agglomerate::ChargeDistribution>,
    /// Charge and field stages: settings, charge budget, q/m percentiles, force ratio.
    pub electrostatics: Option<electrostatics::ElectrostaticsReport>,
    /// Mass balance at the end.
    pub mass_balance: MassBalance,
    /// Statements about the softened modulus.
    pub softening: Vec<String>,
    /// The surface energy's scaling for the softened modulus.
    pub cohesion_scaling: run::CohesionScalingReport,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// Time series: (t s, blade x m, kinetic energy J, contacts in RoI-f, F mean N, F_c-90 N).
    #[serde(skip)]
    pub series: Vec<[f64; 6]>,
    /// Mass flow per bin: (bin start s, kg, complete).
    #[serde(skip)]
    pub mass_flow_series: Vec<(f64, f64, bool)>,
    /// The parcel grid (time-averaged, machine frame, blade-front frame in x).
    #[serde(skip)]
    pub parcels: measure::parcels::VelocityGrid,
    /// The bed's height map.
    #[serde(skip)]
    pub height_map: measure::surface::HeightMap,
    /// (z, speed, θ) points of RoI-v.
    #[serde(skip)]
    pub theta_points: Vec<[f64; 3]>,
}

/// A particle state copied out of the engine for measurements.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Frame {
    time: f64,
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    r: Vec<f64>,
    m: Vec<f64>,
    q: Vec<f64>,
    contacts: Vec<Contact>,
    /// Body index of each sphere (plain spheres first, then clumps).
    body: Vec<usize>,
    /// Number of plain spheres (the bodies below this index).
    n_plain: usize,
    /// Number of bodies.
    n_bodies: usize,
    /// Some body is a clump.
    clumps: bool,
}

impl Frame {
    fn of(world: &World, with_contacts: bool) -> Frame {
        let s = &world.spheres;
        let mut contacts = Vec::new();
        if with_contacts {
            world.for_each_contact_force(|i, j, force, normal_force| {
                contacts.push(Contact {
                    i,
                    j: Some(j),
                    force,
                    normal_force,
                });
            });
            world.for_each_wall_contact_force(|i, _w, force, normal_force| {
                contacts.push(Contact {
                    i,
                    j: None,
                    force,
                    normal_force,
                });
            });
        }
        let (body, n_bodies) = world.body_indices();
        Frame {
            time: world.time,
            x: s.x.clone(),
            v: s.v.clone(),
            r: s.radius.clone(),
            m: s.mass.clone(),
            q: s.charge.clone(),
            contacts,
            clumps: n_bodies < s.len(),
            body,
            n_plain: n_bodies - world.clumps.len(),
            n_bodies,
        }
    }

    fn snapshot(&self, periodic_y: Option<[f64; 2]>, charges: bool) -> Snapshot<'_> {
        let mut s = Snapshot::spheres(self.time, &self.x, &self.v, &self.r, &self.m);
        s.contacts = &self.contacts;
        s.periodic[1] = periodic_y;
        if self.clumps {
            s.bodies = Some(&self.body);
        }
        if charges {
            s.charges = Some(&self.q);
        }
        s
    }
}

/// Optional outputs of a run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Folder for VTK frames (`spread_*.vtp`, `spread.pvd`).
    pub vtk_dir: Option<PathBuf>,
    /// Folder for camera frames rendered by `piv::render` (PNG) with `camera.toml`.
    pub render_dir: Option<PathBuf>,
    /// Number of consecutive frames rendered around the middle of the travel.
    pub render_count: usize,
    /// Checkpoints of the run (and resuming from one): [`resume`].
    pub checkpoint: Option<CheckpointPlan>,
    /// Folder for the particle and pair-force dumps that `tribospread measure` reads
    /// ([`dumps`]).
    pub dump_dir: Option<PathBuf>,
    /// Folder for the particle data files at the end of each phase ([`data_files`]).
    pub data_dir: Option<PathBuf>,
}

/// Runs the scenario. `out` receives VTK frames when given; `progress` is called about every
/// 0.5 % of the simulated time.
pub fn run(
    spec: &SpreadSpec,
    out: Option<&Path>,
    progress: &mut dyn FnMut(Progress),
) -> Result<(SpreadResult, Vec<plot::SideFrame>), String> {
    let opts = RunOptions {
        vtk_dir: out.map(Path::to_path_buf),
        ..RunOptions::default()
    };
    run_with(spec, &opts, progress)
}

/// Runs the scenario with optional outputs (see [`RunOptions`]): the phases of [`run`] in
/// order over one [`run::RunState`].
pub fn run_with(
    spec: &SpreadSpec,
    opts: &RunOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<(SpreadResult, Vec<plot::SideFrame>), String> {
    spec.validate()?;
    let pile = run::insertion(spec)?;
    let mut state = run::set_up(spec, pile, opts)?;
    state.settle(progress)?;
    state.spread(progress)?;
    state.relax(progress)?;
    let measured = state.measure(progress)?;
    Ok(state.report(measured))
}

/// The measurements of a run of `spec` from its dumps in `dir` ([`dumps`]: this engine's
/// `spread --out DIR --dumps` or the LAMMPS run of `spread --export lammps DIR`), by the code a
/// run measures with: the scenario is set up again (the same layout and time step) and
/// [`run::RunState::replay`] feeds the snapshots to the recorders. Returns the result and the
/// observables the dumps cannot give.
pub fn measure_dumps(spec: &SpreadSpec, dir: &Path) -> Result<(SpreadResult, Vec<String>), String> {
    let d = dumps::read_dir(dir)?;
    let mut spec = spec.clone();
    let mut unavailable = Vec::new();
    if spec.electrostatics == Electrostatics::On {
        spec.electrostatics = Electrostatics::Off;
        unavailable.push(
            "charge distribution and electrostatics report: the dumps hold no charges".to_string(),
        );
    }
    spec.validate()?;
    let pile = run::insertion(&spec)?;
    let mut st = run::set_up(&spec, pile, &RunOptions::default())?;
    let bodies = st.world.body_count();
    if d.settled.mol.is_none() && bodies != st.world.spheres.len() {
        return Err(format!(
            "{}: key 'powder.shape' = \"{}\" builds multi-sphere clumps, but the dumps do not give each sphere's clump (column `mol`)",
            dir.join(dumps::SETTLED).display(),
            spec.powder.shape
        ));
    }
    let b = d.settled.bodies();
    if d.settled.mol.is_some() && b != bodies {
        return Err(format!(
            "{}: {b} bodies, but the scenario inserts {bodies} (dumps of another scenario or seed?)",
            dir.join(dumps::SETTLED).display()
        ));
    }
    let s0 = st.layout.settle_steps;
    if d.settled.step != s0 {
        return Err(format!(
            "{}: step {}, but the scenario's settle phase ends at step {s0} (dumps of another scenario or seed?)",
            dir.join(dumps::SETTLED).display(),
            d.settled.step
        ));
    }
    let (n, kg): (usize, f64) = (d.settled.m.len(), d.settled.m.iter().sum());
    let (n0, kg0) = (st.world.spheres.len(), st.inserted.kg);
    if n != n0 || (kg - kg0).abs() > 1e-9 * kg0 {
        return Err(format!(
            "{}: {n} spheres of {:.6e} kg, but the scenario inserts {n0} of {kg0:.6e} kg (dumps of another scenario or seed?)",
            dir.join(dumps::SETTLED).display(),
            kg
        ));
    }
    let (m, mut more) = st.replay(&d)?;
    unavailable.append(&mut more);
    let (r, _) = st.report(m);
    Ok((r, unavailable))
}
