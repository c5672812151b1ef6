//! The `spread` scenario: the paper's powder-spreading experiment (its §2.3) on the DEM engine,
//! measured the way the paper measured it (`dem::measure`).
//!
//! **Set-up** (x = spreading direction, y across, z up; SI units):
//! - a stainless base plate z = 0 and a stainless blade (a box of thickness `blade_thickness_m`
//!   along x, across the whole width) whose lower edge sits at the layer thickness H (300 µm)
//!   and which moves at `blade_speed_m_s` (50 mm/s) toward +x;
//! - side walls of optical glass at y = 0 and y = W (the paper's set-up) or periodic sides;
//! - every wall with its Table 2 friction (particle–steel, particle–glass); restitution, rolling
//!   friction and surface energy of the walls taken equal to the particle–particle values
//!   (the paper gives only the wall friction: stated in the output);
//! - the pile: spheres inserted without overlaps in a box in front of the blade (random
//!   sequential addition, seeded) and settled under gravity with the gap closed (the blade
//!   reaching the plate), then the gap opens and the blade travels `travel_m`: the deposition
//!   zone; the bed is measured in a window that leaves out `window_start_frac` of the travel
//!   at the start and `window_end_frac` at the end;
//! - the modulus is softened (`sim_youngs_modulus_pa`): the time step grows as E^(−1/2)
//!   (Rayleigh time) and contacts last longer (Hertz t_c ∝ E^(−2/5)) with larger overlaps
//!   (δ ∝ E^(−2/3) at a given force); DMT pull-off does not depend on E, so cohesion is not
//!   softened, but a softer contact takes more elastic energy to break: the output states the
//!   values and these consequences.
//!
//! **Run**: settle → spread (sampling every `sample_interval_s`: RoI-v mass flow and velocity
//! profile, RoI-f contact forces, the PIV-like parcel grid next to the glass wall at y = 0,
//! side-view frames) → blade stops, the bed relaxes → bed measurements (packing eq 3, spread
//! over sub-windows, height map, Sa, pores), pile measurements (avalanche angle by edge
//! tracing), agglomerates, regime classification by `piv::regime`, mass balance.
//!
//! What the engine does not have yet is listed in [`SpreadResult::missing`] and in the JSON.

pub mod config;
pub mod electrostatics;
pub mod plot;
pub mod powder;
pub mod report;
pub mod resume;

use std::path::{Path, PathBuf};
use std::time::Instant;

use dem::measure::{self, Aabb, Contact, Snapshot};
use dem::prelude::*;
use serde::Serialize;

pub use config::{CapillarySpec, ChargeSpec, Electrostatics, Scale, Sides, SpreadSpec};
pub use resume::CheckpointPlan;

use resume::{Phase, Recorders, Saver};

/// Where a run is, for a progress display.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// "settle", "spread" or "relax".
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
    /// What the engine lacks for this scenario.
    pub missing: Vec<String>,
    /// Statements about the softened modulus.
    pub softening: Vec<String>,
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

/// Blade geometry: rear face x at t = 0 of the spreading phase, thickness, top.
#[derive(Debug, Clone, Copy)]
struct BladeGeom {
    x_rear0: f64,
    thickness: f64,
    top: f64,
    width: f64,
}

/// A particle state copied out of the engine for measurements.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct Frame {
    time: f64,
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    r: Vec<f64>,
    m: Vec<f64>,
    q: Vec<f64>,
    contacts: Vec<Contact>,
    /// Body index of each sphere (plain spheres first, then clumps).
    body: Vec<usize>,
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

/// Camera frames of the slab next to the glass wall, as `piv` reads them: fixed in the machine
/// frame, 5 µm/px, one frame per measurement sample (Δt = the sample interval).
struct Renderer {
    dir: PathBuf,
    camera: piv::render::Camera,
    first: u64,
    last: u64,
    written: usize,
    slab: f64,
}

impl Renderer {
    fn frame(&mut self, k_sample: u64, fr: &Frame) -> Result<(), String> {
        if k_sample < self.first || k_sample > self.last {
            return Ok(());
        }
        let sel: Vec<usize> = (0..fr.x.len())
            .filter(|&i| fr.x[i][1] < self.slab)
            .collect();
        let x: Vec<f64> = sel.iter().map(|&i| fr.x[i][0]).collect();
        let z: Vec<f64> = sel.iter().map(|&i| fr.x[i][2]).collect();
        let r: Vec<f64> = sel.iter().map(|&i| fr.r[i]).collect();
        let d: Vec<f64> = sel.iter().map(|&i| fr.x[i][1]).collect();
        let slice = piv::render::ParticleSlice {
            x: &x,
            z: &z,
            radius: &r,
            brightness: None,
            depth: Some(&d),
        };
        let mut cam = self.camera;
        cam.seed = self.camera.seed + self.written as u64;
        let img = piv::render::render_frame(&slice, &cam).map_err(|e| e.to_string())?;
        let path = self.dir.join(format!("frame_{:05}.png", self.written));
        img.save(&path, false).map_err(|e| e.to_string())?;
        // Hook for `tribospread piv --compare-sim` (owner of this hook: piv/): the rendered
        // particles with their velocities beside the frame (`frame_NNNNN.csv`).
        let vx: Vec<f64> = sel.iter().map(|&i| fr.v[i][0]).collect();
        let vz: Vec<f64> = sel.iter().map(|&i| fr.v[i][2]).collect();
        piv::render::write_particle_table(&path.with_extension("csv"), &slice, &vx, &vz)
            .map_err(|e| e.to_string())?;
        self.written += 1;
        Ok(())
    }
}

/// Runs the scenario with optional outputs (see [`RunOptions`]).
pub fn run_with(
    spec: &SpreadSpec,
    opts: &RunOptions,
    progress: &mut dyn FnMut(Progress),
) -> Result<(SpreadResult, Vec<plot::SideFrame>), String> {
    let out = opts.vtk_dir.as_deref();
    let started = Instant::now();
    spec.validate()?;
    let g = spec.geometry();
    let p = &spec.powder;
    let q = &spec.process;
    let m = &spec.measure;
    let missing: Vec<String> = Vec::new();
    let es_on = spec.electrostatics == Electrostatics::On;
    let mut resumed = match &opts.checkpoint {
        Some(plan) if plan.resume => Some(resume::load(&plan.path, spec)?),
        _ => None,
    };
    let mut saver = Saver::new(opts.checkpoint.clone(), resume::fingerprint(spec)?);
    let wall_before = resumed.as_ref().map_or(0.0, |r| r.wall_s);

    // Sizes and insertion.
    let (diam, size_source) =
        powder::sample_diameters(&p.size, g.pile_particles, g.min_diameter_m, spec.seed)?;
    let x_rear0 = 0.5e-3;
    let x_front0 = x_rear0 + q.blade_thickness_m;
    let ins_lo = [x_front0 + 1e-6, 0.0, 0.0];
    let ins_hi = [x_front0 + g.pile_length_m, g.width_m, g.pile_height_m];
    let shapes = powder::shapes(&p.shape, p.elongated_fraction)?;
    let (ins, ins_top) = powder::insert_bodies(&diam, &shapes, ins_lo, ins_hi, spec.seed)?;
    let n_elongated = ins
        .bodies
        .iter()
        .filter(|b| shapes.elongated.get(b.template).copied().unwrap_or(false))
        .count();
    let blade = BladeGeom {
        x_rear0,
        thickness: q.blade_thickness_m,
        top: ins_top * 1.3 + 1e-3,
        width: g.width_m,
    };
    let x_hi = x_front0 + g.travel_m + 3.0 * g.pile_length_m + 2e-3;
    let z_hi = (ins_top + 1e-3).max(blade.top + 1e-3);
    let periodic = q.sides == Sides::Periodic;
    let domain = Domain {
        lo: [0.0, 0.0, -1e-3],
        hi: [x_hi, g.width_m, z_hi],
        periodic: [false, periodic, false],
    };

    let mut b = WorldBuilder::new(domain.clone());
    let particle = b.material(
        Material::new("powder", p.density_kg_m3, p.youngs_modulus_pa, p.poisson)
            .softened(g.sim_youngs_modulus_pa),
    );
    // Walls get the particles' softened modulus: softening glass (5.3 GPa) by the particles'
    // factor would make it 36x softer than the powder and let spheres sink into it.
    let steel_soft = g.sim_youngs_modulus_pa;
    let glass_soft = g.sim_youngs_modulus_pa;
    let steel = b.material(
        Material::new(
            "stainless steel",
            q.steel_density_kg_m3,
            q.steel_youngs_modulus_pa,
            q.steel_poisson,
        )
        .softened(steel_soft),
    );
    let glass = b.material(
        Material::new(
            "optical glass",
            q.glass_density_kg_m3,
            q.glass_youngs_modulus_pa,
            q.glass_poisson,
        )
        .softened(glass_soft),
    );
    let pp = PairProps {
        restitution: p.restitution,
        sliding_friction: p.sliding_friction,
        rolling_friction: p.rolling_friction,
        surface_energy: p.surface_energy_j_m2,
    };
    b.pair(particle, particle, pp);
    b.pair(
        particle,
        steel,
        PairProps {
            sliding_friction: p.friction_steel,
            ..pp
        },
    );
    b.pair(
        particle,
        glass,
        PairProps {
            sliding_friction: p.friction_glass,
            ..pp
        },
    );
    b.default_pair(pp);
    b.insertion(particle, &ins, &shapes.templates);
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    // Settling: the gate is closed (blade down to the plate), blade at rest.
    b.wall(Wall::blade(
        "blade",
        [blade.x_rear0, -1e-3, 0.0],
        [x_front0, blade.width + 1e-3, blade.top],
        [0.0; 3],
        steel,
    ));
    if !periodic {
        b.wall(Wall::plane("glass y=0", [0.0; 3], [0.0, 1.0, 0.0], glass));
        b.wall(Wall::plane(
            "glass y=W",
            [0.0, g.width_m, 0.0],
            [0.0, -1.0, 0.0],
            glass,
        ));
    }
    let cap = &spec.capillary;
    if cap.relative_humidity > 0.0 {
        let mut model = dem::contact::ContactModel::default();
        model.extra.capillary = Some(dem::contact::capillary::Capillary {
            relative_humidity: cap.relative_humidity,
            contact_angle_rad: cap.contact_angle_deg.to_radians(),
            asperity_m: cap.asperity_m,
            ..dem::contact::capillary::Capillary::default()
        });
        b.model(model);
    }
    let mut world = b.build()?;
    let blade_index = 1;
    let n = world.body_count();
    let n_spheres = world.spheres.len();
    let inserted_kg: f64 = world.spheres.mass.iter().sum();
    let mut electro;
    let (phase0, k0) = match resumed.as_mut() {
        Some(r) => {
            world = dem::checkpoint::from_bytes(&r.world).map_err(|e| {
                let path = opts
                    .checkpoint
                    .as_ref()
                    .map(|p| p.path.display().to_string());
                format!("{}: {e}", path.unwrap_or_default())
            })?;
            electro = r.setup.take();
            (r.phase, r.k)
        }
        None => {
            electro = if es_on {
                Some(electrostatics::enable(&mut world, spec)?)
            } else {
                None
            };
            (Phase::Settle, 0)
        }
    };
    let dt = world.dt;

    let spread_s = g.travel_m / q.blade_speed_m_s;
    let relax_s = (2.0 * q.gap_m / 9.81).sqrt().max(2e-3);
    let total = g.settle_time_s + spread_s + relax_s;
    let tick = (total / 200.0).max(dt);
    let mut next_tick = 0.0;
    let mut report = |world: &World, phase: &'static str, progress: &mut dyn FnMut(Progress)| {
        if world.time >= next_tick {
            next_tick = world.time + tick;
            progress(Progress {
                phase,
                sim_time_s: world.time,
                sim_total_s: total,
                wall_s: wall_before + started.elapsed().as_secs_f64(),
            });
        }
    };
    let wall = || wall_before + started.elapsed().as_secs_f64();

    // Phase 1: settle.
    let settle_steps = (g.settle_time_s / dt).ceil() as u64;
    if phase0 == Phase::Settle {
        for k in k0 + 1..=settle_steps {
            world.step().map_err(|e| unstable(&world, e, blade_index))?;
            report(&world, "settle", progress);
            if saver.due() {
                saver.save_run(Phase::Settle, k, wall(), &world, &electro, None)?;
            }
        }
    }
    let periodic_y = if periodic {
        Some([0.0, g.width_m])
    } else {
        None
    };
    let vb = q.blade_speed_m_s;
    let sample_every = ((g.sample_interval_s / dt).round() as u64).max(1);
    let sample_dt = sample_every as f64 * dt;
    let mut rec = match resumed.as_mut().and_then(|r| r.rec.take()) {
        Some(r) => r,
        None => {
            let settled = Frame::of(&world, false);
            let settled_angle = {
                let s = settled.snapshot(periodic_y, false);
                let mut ap = measure::avalanche::AvalancheParams::new(
                    [x_front0, x_hi],
                    m.avalanche_column_m,
                    0.0,
                );
                ap.face = measure::avalanche::Face::PlusX;
                measure::avalanche::avalanche_angle(&s, &ap).angle_deg
            };
            // Phase 2: spread. Open the gap and move the blade from x_rear0 at time t_s.
            let t_s = world.time;
            set_blade(&mut world, blade_index, &blade, q.gap_m, vb, t_s);
            if let Some(setup) = electro.as_mut() {
                electrostatics::start_blade_images(&mut world, setup)?;
            }
            let pile_extent = g.pile_length_m * 1.5;
            let piv_nx = (pile_extent / m.piv_cell_m).ceil() as usize;
            let piv_nz = ((g.pile_height_m * 1.2) / m.piv_cell_m).ceil() as usize;
            Recorders {
                t_s,
                settled_angle,
                flow: measure::flow::MassFlowRecorder::new(
                    t_s,
                    m.mass_flow_bin_s,
                    sample_dt,
                    m.profile_dz_m,
                    20_000,
                ),
                force: measure::force::ContactForceRecorder::new(false),
                parcels: measure::parcels::ParcelRecorder::new(
                    [0.0, m.piv_slab_m],
                    [0.0, 0.0],
                    [m.piv_cell_m, m.piv_cell_m],
                    [piv_nx, piv_nz],
                    m.piv_min_samples,
                ),
                side_frames: Vec::new(),
                avalanche_frames: Vec::new(),
                series: Vec::new(),
                vtk: out.map(|d| dem::output::VtkSeries::new(d, "spread")),
                last_frame: None,
                pile_force_ratio: None,
                rendered: 0,
                t_end: None,
            }
        }
    };
    let t_s = rec.t_s;
    let blade_rear = |t: f64| blade.x_rear0 + vb * (t - t_s).max(0.0);
    let spread_steps = (spread_s / dt).ceil() as u64;
    let mut renderer = match &opts.render_dir {
        None => None,
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            let n_samples = spread_steps / sample_every;
            let count = opts.render_count.max(2) as u64;
            let first = (n_samples / 2).saturating_sub(count / 2).max(1);
            let last = first + count - 1;
            let t_mid = t_s + first as f64 * sample_dt;
            let xf_mid = blade_rear(t_mid) + blade.thickness;
            let s = 5e-6;
            let (x0, x1) = (xf_mid - 0.5e-3, xf_mid + g.pile_length_m * 1.5);
            let z1 = g.pile_height_m * 1.3;
            let mut camera = piv::render::Camera::new(
                s,
                ((x1 - x0) / s).ceil() as usize,
                (z1 / s).ceil() as usize,
            );
            camera.origin_x = x0;
            camera.origin_z = z1;
            camera.seed = spec.seed;
            let toml = format!(
                "# Camera of the frames rendered by `tribospread spread --render-frames` (piv::render).\n\
                 um_per_px = {}\ndt_s = {:e}\norigin_x_m = {:e}\norigin_z_m = {:e}\nwidth_px = {}\nheight_px = {}\n\
                 slab_m = {:e}   # spheres with centre y below this, seen through the glass at y = 0\n\
                 blade_speed_m_s = {}\nfirst_frame_t_s = {:e}\n",
                s * 1e6, sample_dt, x0, z1, camera.width, camera.height, m.piv_slab_m, vb, t_mid
            );
            let p = dir.join("camera.toml");
            std::fs::write(&p, toml).map_err(|e| format!("{}: {e}", p.display()))?;
            Some(Renderer {
                dir: dir.clone(),
                camera,
                first,
                last,
                written: rec.rendered,
                slab: m.piv_slab_m,
            })
        }
    };
    let n_frames = g.frames.max(1);
    let frame_every = (spread_steps / n_frames as u64).max(1);
    let k_spread0 = match phase0 {
        Phase::Settle => 0,
        Phase::Spread => k0,
        Phase::Relax => spread_steps,
    };
    for k in k_spread0 + 1..=spread_steps {
        world.step().map_err(|e| unstable(&world, e, blade_index))?;
        report(&world, "spread", progress);
        let is_frame = k % frame_every == 0 || k == spread_steps;
        if k % sample_every == 0 || is_frame {
            let fr = Frame::of(&world, true);
            let snap = fr.snapshot(periodic_y, es_on);
            let xr = blade_rear(world.time);
            let xf = xr + blade.thickness;
            let roi_v = Aabb::new([xr, -1.0, 0.0], [xf, 1.0, q.gap_m]);
            let roi_f = Aabb::new(
                [xf, -1.0, 0.0],
                [xf + m.roi_f_length_m, 1.0, m.roi_f_height_m],
            );
            if k % sample_every == 0 {
                rec.flow.record(&snap, &roi_v, vb, 0.0);
                let fs = rec.force.record(&snap, &roi_f);
                rec.parcels.record(&snap, xf, 0.0);
                let ke: f64 = (0..fr.x.len())
                    .map(|i| {
                        0.5 * fr.m[i]
                            * (fr.v[i][0].powi(2) + fr.v[i][1].powi(2) + fr.v[i][2].powi(2))
                    })
                    .sum();
                rec.series
                    .push([world.time, xf, ke, fs.n as f64, fs.mean_n, fs.p90_n]);
                if let Some(rd) = renderer.as_mut() {
                    rd.frame(k / sample_every, &fr)?;
                    rec.rendered = rd.written;
                }
            }
            if is_frame {
                let mut ap =
                    measure::avalanche::AvalancheParams::new([xf, x_hi], m.avalanche_column_m, 0.0);
                ap.face = measure::avalanche::Face::PlusX;
                let a = measure::avalanche::avalanche_angle(&snap, &ap);
                rec.avalanche_frames.push((world.time - t_s, a.angle_deg));
                rec.side_frames.push(plot::SideFrame::from_snapshot(
                    &snap,
                    xr,
                    blade.thickness,
                    q.gap_m,
                    blade.top,
                ));
                if let Some(v) = rec.vtk.as_mut() {
                    v.write(&world)?;
                }
                if k == spread_steps {
                    if es_on {
                        rec.pile_force_ratio = Some(electrostatics::force_ratio_in_pile(
                            &world,
                            xf,
                            p.surface_energy_j_m2,
                        ));
                    }
                    rec.last_frame = Some(fr);
                }
            }
        }
        if saver.due() {
            saver.save_run(Phase::Spread, k, wall(), &world, &electro, Some(&rec))?;
        }
    }

    // Phase 3: the blade stops; the bed relaxes.
    let t_end = match rec.t_end {
        Some(t) => t,
        None => {
            let t = world.time;
            stop_blade(&mut world, blade_index, blade_rear(t), &blade, q.gap_m);
            rec.t_end = Some(t);
            t
        }
    };
    let x_rear_end = blade_rear(t_end);
    let relax_steps = (relax_s / dt).ceil() as u64;
    let k_relax0 = if phase0 == Phase::Relax { k0 } else { 0 };
    for k in k_relax0 + 1..=relax_steps {
        world.step().map_err(|e| unstable(&world, e, blade_index))?;
        report(&world, "relax", progress);
        if saver.due() {
            saver.save_run(Phase::Relax, k, wall(), &world, &electro, Some(&rec))?;
        }
    }
    let Recorders {
        settled_angle,
        flow,
        force,
        parcels,
        side_frames,
        avalanche_frames,
        series,
        last_frame,
        pile_force_ratio,
        ..
    } = rec;
    let end_frame = last_frame.unwrap_or_else(|| Frame::of(&world, true));
    progress(Progress {
        phase: "measure",
        sim_time_s: world.time,
        sim_total_s: total,
        wall_s: wall(),
    });
    let fin = Frame::of(&world, true);
    let fsnap = fin.snapshot(periodic_y, spec.electrostatics == Electrostatics::On);

    // Bed measurements.
    let travel = x_rear_end - blade.x_rear0;
    let wx = [
        blade.x_rear0 + m.window_start_frac * travel,
        x_rear_end - m.window_end_frac * travel,
    ];
    let window = measure::packing::PackingWindow {
        x: wx,
        y: [0.0, g.width_m],
        floor_z: 0.0,
        layer_thickness: q.gap_m,
        top_z: None,
    };
    let packing = measure::packing::packing_density(&fsnap, &window, p.density_kg_m3);
    let packing_spread =
        measure::packing::packing_spread(&fsnap, &window, p.density_kg_m3, m.subwindows, 1);
    let hmap = measure::surface::height_map(&fsnap, wx, [0.0, g.width_m], m.height_cell_m, 0.0);
    let pores = measure::surface::pores(&hmap, m.pore_depth_m, m.pore_min_cells);
    let bed_orientation = measure::orientation::orientation(
        &fsnap,
        &measure::Aabb {
            min: [wx[0], 0.0, f64::NEG_INFINITY],
            max: [wx[1], g.width_m, f64::INFINITY],
        },
        ORIENTATION_ANISOTROPY,
    );

    // Pile and cohesion at the end of the travel.
    let esnap = end_frame.snapshot(periodic_y, false);
    let agglomerates = measure::agglomerate::agglomerates(&esnap, m.bond_threshold_n, 10);
    let charge = if es_on {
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
    let mass_flow = flow.summary();
    let fc90_bins = force.fc90_per_bin(t_s, m.mass_flow_bin_s, mass_flow.mass_per_bin_kg.len());
    let fc90_massflow_r = measure::force::correlation(&fc90_bins, &mass_flow.mass_per_bin_kg);
    let grid = parcels.grid();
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
    let half = avalanche_frames.len() / 2;
    let late: Vec<f64> = avalanche_frames[half..]
        .iter()
        .filter_map(|(_, a)| *a)
        .collect();
    let avalanche_deg = measure::stats::mean(&late);

    // Mass balance, per body (a clump by its centre of mass; lost when any member is out).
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
    let missing_n = n.saturating_sub(nb);
    lost += missing_n;
    lost_kg += (inserted_kg - present_kg).max(0.0);

    let electrostatics = electro.map(|setup| {
        electrostatics::report(
            setup,
            &world,
            &fin.q,
            &fin.m,
            &fin.x,
            &fin.body,
            x_rear_end,
            inserted_kg,
            pile_force_ratio.unwrap_or_default(),
        )
    });
    let e_sim = g.sim_youngs_modulus_pa;
    let softening = vec![
        format!(
            "Young's modulus softened from {:.3e} Pa (physical) to {:.3e} Pa (contacts), factor {:.0}; the steel and glass walls take the same softened modulus (their physical moduli 203 GPa and 5.3 GPa are kept for nothing else)",
            p.youngs_modulus_pa,
            e_sim,
            p.youngs_modulus_pa / e_sim
        ),
        format!("time step {:.3e} s (0.2 x the Rayleigh time of the smallest particle at the softened modulus)", dt),
        format!(
            "consequences: contacts last {:.1}x longer and overlap {:.1}x more at the same force than with the physical modulus; \
             DMT pull-off 4*pi*gamma*R* does not depend on E, so cohesion is not softened, but breaking a soft contact takes more \
             elastic work; impact-driven behaviour (free fall into the gap, force arches) is damped differently",
            (p.youngs_modulus_pa / e_sim).powf(0.4),
            (p.youngs_modulus_pa / e_sim).powf(2.0 / 3.0)
        ),
        "wall restitution, rolling friction and surface energy: equal to the particle-particle values (the paper's Table 2 gives wall friction only): assumed".into(),
    ];

    let result = SpreadResult {
        spec: spec.clone(),
        domain: g,
        size_source,
        n_particles: n,
        n_spheres,
        n_elongated,
        shape_source: shapes.description.clone(),
        dt_s: dt,
        settle_s: g.settle_time_s,
        spread_s,
        relax_s,
        window_x_m: wx,
        packing,
        packing_spread,
        height_cell_m: hmap.cell,
        sa_m: hmap.sa(),
        sq_m: hmap.sq(),
        pores,
        profile: flow.profile(),
        theta_counts: flow.theta_histogram().counts.clone(),
        theta_points: flow.points().to_vec(),
        mass_flow_series: flow.series(),
        mass_flow,
        force: force.summary(),
        fc90_massflow_r,
        avalanche_deg,
        avalanche_frames_deg: avalanche_frames.iter().map(|(_, a)| *a).collect(),
        settled_angle_deg: settled_angle,
        regimes,
        agglomerates,
        bed_orientation,
        charge,
        electrostatics,
        mass_balance: MassBalance {
            inserted: n,
            bed,
            pile,
            lost,
            inserted_kg,
            bed_kg,
            pile_kg,
            lost_kg,
        },
        missing,
        softening,
        wall_time_s: wall(),
        series,
        parcels: grid,
        height_map: hmap,
    };
    Ok((result, side_frames))
}

/// The engine's stability message, with where the particle is relative to the blade.
fn unstable(world: &World, e: StabilityError, blade_index: usize) -> String {
    let s = &world.spheres;
    let Some(i) = s.id.iter().position(|&id| id == e.particle_id) else {
        return e.to_string();
    };
    let x = s.x[i];
    let mut msg = format!(
        "{e} (at x = {:.3} mm, y = {:.3} mm, z = {:.3} mm",
        x[0] * 1e3,
        x[1] * 1e3,
        x[2] * 1e3
    );
    if let Some(dem::walls::WallShape::Blade(b)) = world.walls.get(blade_index).map(|w| &w.shape) {
        let (lo, _) = b.box_at(world.time);
        msg.push_str(&format!(
            "; blade rear face at x = {:.3} mm, lower edge z = {:.3} mm",
            lo[0] * 1e3,
            lo[2] * 1e3
        ));
    }
    msg.push_str(&format!(", t = {:.2} ms)", world.time * 1e3));
    msg
}

/// Opens the gap and starts the blade: rear face at `blade.x_rear0` at time `t_s`.
fn set_blade(world: &mut World, k: usize, blade: &BladeGeom, gap: f64, vb: f64, t_s: f64) {
    if let dem::walls::WallShape::Blade(b) = &mut world.walls[k].shape {
        // The engine moves a blade as lo + v t from t = 0.
        b.lo = [blade.x_rear0 - vb * t_s, -1e-3, gap];
        b.hi = [
            blade.x_rear0 + blade.thickness - vb * t_s,
            blade.width + 1e-3,
            blade.top,
        ];
        b.velocity = [vb, 0.0, 0.0];
    }
}

/// Stops the blade with its rear face at `x_rear`.
fn stop_blade(world: &mut World, k: usize, x_rear: f64, blade: &BladeGeom, gap: f64) {
    if let dem::walls::WallShape::Blade(b) = &mut world.walls[k].shape {
        b.lo = [x_rear, -1e-3, gap];
        b.hi = [x_rear + blade.thickness, blade.width + 1e-3, blade.top];
        b.velocity = [0.0; 3];
    }
}
