//! The phases of a spreading run over one [`RunState`]: insertion → set-up → settle → spread →
//! relax → measure → report (the module doc of `spread` says what each does).
//!
//! The scenario crosses into the engine once, in [`set_up`]: the world is built from it there,
//! and every later phase works on the world and on the geometry resolved once ([`Layout`]).
//! The engine is stepped in one place, [`RunState::advance`], which the settle, spread and
//! relax phases call; after each step of the spread phase it lets the attached recorders
//! (`recorders`) record, and it checkpoints (`resume`) when one is due.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Instant;

use dem::measure::{self, Snapshot};
use dem::prelude::*;
use serde::{Deserialize, Serialize};

use super::config::{
    CohesionLaw, Electrostatics, ResolvedDomain, Sides, SizeBasis, SpreadSpec, Surface,
};
use super::electrostatics::{self, Setup};
use super::measurements::{self, Measured};
use super::plot::SideFrame;
use super::recorders::{self, Recorders, Sample};
use super::resume::{self, Saved, Saver};
use super::{data_files, dumps};
use super::{powder, Frame, Progress, RunOptions, SpreadResult};

/// Index of the blade among the world's walls (the plate is 0).
pub(crate) const BLADE: usize = 1;

/// Blade rear face x at the start of the spread phase (m).
pub const BLADE_REAR0_M: f64 = 0.5e-3;

/// The settle phase leaves the pile at rest: its translational kinetic energy below this fraction
/// of its potential energy above the plate (checked by a test on a small pile of spheres at the
/// physical surface energy settling for the quick scale's `settle_time_s`; with the cohesion
/// scaling on, that pile keeps about 3 % after the same time).
pub const SETTLED_KE_FRACTION: f64 = 1e-2;

/// The phases of a run, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Phase {
    /// Sizes and shapes drawn, bodies placed without overlaps in the box in front of the blade.
    Insertion,
    /// The world built: materials, walls, the inserted bodies, charge and field stages.
    SetUp,
    /// The pile settles under gravity with the gap closed.
    Settle,
    /// The gap opens and the blade travels; the recorders record.
    Spread,
    /// The blade has stopped; the bed relaxes.
    Relax,
    /// Bed, pile, flow and charge measured on the final state and the recorders.
    Measure,
    /// The result assembled with the statements about the run.
    Report,
}

impl Phase {
    /// Its name, as the progress display shows it.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Insertion => "insertion",
            Phase::SetUp => "set-up",
            Phase::Settle => "settle",
            Phase::Spread => "spread",
            Phase::Relax => "relax",
            Phase::Measure => "measure",
            Phase::Report => "report",
        }
    }
}

/// Blade geometry: rear face x at the start of the spread phase, thickness, top, width (m).
#[derive(Debug, Clone, Copy)]
pub struct BladeGeom {
    pub x_rear0: f64,
    pub thickness: f64,
    pub top: f64,
    pub width: f64,
}

/// The pile as the insertion phase placed it.
pub struct Pile {
    /// Bodies and their member spheres.
    pub insertion: dem::powder::insert::Insertion,
    /// Top of the insertion box used (m).
    pub top_m: f64,
    /// The shape classes.
    pub shapes: powder::Shapes,
    /// The size distribution used.
    pub size_source: String,
    /// Bodies of an elongated class.
    pub n_elongated: usize,
    /// The insertion box (m).
    pub box_lo: [f64; 3],
    /// The insertion box (m).
    pub box_hi: [f64; 3],
    /// Spheres read from `powder.particles` (placed as they are; empty for a rained pile).
    pub atoms: Vec<dem::lammps_data::DataAtom>,
}

/// Phase 1, insertion: `pile_particles` diameters drawn from the size distribution, a shape
/// class per body, the bodies rained without overlaps into the box in front of the blade.
///
/// With `powder.particles` the spheres of that file are the pile instead, as they are.
pub fn insertion(spec: &SpreadSpec) -> Result<Pile, String> {
    let g = spec.geometry();
    let p = &spec.powder;
    let x_front0 = BLADE_REAR0_M + spec.process.blade_thickness_m;
    if let Some(path) = &p.particles {
        return pile_from_file(path, spec, x_front0);
    }
    let basis = match p.size_basis {
        SizeBasis::Volume => dem::powder::psd::Basis::Volume,
        SizeBasis::Number => dem::powder::psd::Basis::Number,
    };
    let (diam, size_source) = powder::sample_sizes(
        &p.size,
        basis,
        g.pile_particles,
        g.min_diameter_m,
        spec.seed,
    )?;
    let box_lo = [x_front0 + 1e-6, 0.0, 0.0];
    let box_hi = [x_front0 + g.pile_length_m, g.width_m, g.pile_height_m];
    let shapes = powder::shapes(&p.shape, p.elongated_fraction)?;
    let (insertion, top_m) = powder::insert_bodies(&diam, &shapes, box_lo, box_hi, spec.seed)?;
    let n_elongated = insertion
        .bodies
        .iter()
        .filter(|b| shapes.elongated.get(b.template).copied().unwrap_or(false))
        .count();
    Ok(Pile {
        insertion,
        top_m,
        shapes,
        size_source,
        n_elongated,
        box_lo,
        box_hi,
        atoms: Vec::new(),
    })
}

/// The pile of a particle file (`powder.particles`): its spheres, checked against the set-up.
fn pile_from_file(path: &str, spec: &SpreadSpec, x_front0: f64) -> Result<Pile, String> {
    let g = spec.geometry();
    let atoms = powder::read_particles(
        path,
        spec.powder.density_kg_m3,
        x_front0,
        g.width_m,
        spec.process.sides,
    )?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let (mut d_lo, mut d_hi) = (f64::INFINITY, 0.0f64);
    for a in &atoms {
        for k in 0..3 {
            lo[k] = lo[k].min(a.x[k] - a.radius);
            hi[k] = hi[k].max(a.x[k] + a.radius);
        }
        d_lo = d_lo.min(2.0 * a.radius);
        d_hi = d_hi.max(2.0 * a.radius);
    }
    let region = dem::powder::insert::Region { min: lo, max: hi };
    Ok(Pile {
        insertion: dem::powder::insert::Insertion {
            bodies: Vec::new(),
            spheres: Vec::new(),
            region,
            not_placed: Vec::new(),
        },
        top_m: hi[2],
        shapes: powder::shapes("spheres", None)?,
        size_source: format!(
            "{path}: {} spheres read, diameters {:.1}-{:.1} um",
            atoms.len(),
            d_lo * 1e6,
            d_hi * 1e6
        ),
        n_elongated: 0,
        box_lo: lo,
        box_hi: hi,
        atoms,
    })
}

/// The geometry and numbers of a run, resolved once from the scenario at set-up.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The scale's geometry with the overrides.
    pub g: ResolvedDomain,
    /// The blade.
    pub blade: BladeGeom,
    /// Blade front face x at the start (m).
    pub x_front0: f64,
    /// The simulation box.
    pub domain: Domain,
    /// Periodic sides in y, for the measurements.
    pub periodic_y: Option<[f64; 2]>,
    /// Electrostatics on.
    pub electrostatics: bool,
    /// Time step (s).
    pub dt: f64,
    /// Simulated time of the spread phase (s).
    pub spread_s: f64,
    /// Simulated time of the relax phase (s).
    pub relax_s: f64,
    /// Steps of the settle, spread and relax phases.
    pub settle_steps: u64,
    pub spread_steps: u64,
    pub relax_steps: u64,
    /// Steps between measurement samples, and its time (s).
    pub sample_every: u64,
    pub sample_dt: f64,
    /// Steps between frames (avalanche angle, side view, VTK).
    pub frame_every: u64,
}

/// What the set-up counted: bodies, spheres and mass inserted, and the distributions used.
#[derive(Debug, Clone)]
pub struct Inserted {
    pub bodies: usize,
    pub spheres: usize,
    pub kg: f64,
    pub elongated: usize,
    pub size_source: String,
    pub shape_source: String,
    /// The x-extent of the insertion box (a pile read from a file: its spheres' extent), m.
    pub pile_x_m: [f64; 2],
}

/// When the blade started and stopped, and the settled pile's angle (measured at the end of
/// the settle phase).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct BladeLog {
    /// Simulated time at which the blade started (s).
    pub started_s: Option<f64>,
    /// Simulated time at which the blade stopped (s).
    pub stopped_s: Option<f64>,
    /// Angle of the settled pile before the blade moved (deg).
    pub settled_angle_deg: Option<f64>,
}

/// Progress reports and wall time.
struct Clock {
    started: Instant,
    wall_before: f64,
    tick: f64,
    next_tick: f64,
    total_s: f64,
}

impl Clock {
    fn wall(&self) -> f64 {
        self.wall_before + self.started.elapsed().as_secs_f64()
    }
}

/// One spreading run: the scenario, the world, the recorders and the checkpoint bookkeeping.
pub struct RunState {
    /// The scenario.
    pub spec: SpreadSpec,
    /// Geometry and step counts.
    pub layout: Layout,
    /// The engine's state.
    pub world: World,
    /// Charge and field stages, when electrostatics is on.
    pub electro: Option<Setup>,
    /// What was inserted.
    pub inserted: Inserted,
    /// Blade start and stop.
    pub blade_log: BladeLog,
    /// The recorders, attached when the blade starts.
    pub recorders: Option<Recorders>,
    /// Optional outputs.
    vtk_dir: Option<PathBuf>,
    render: Option<(PathBuf, usize)>,
    /// Folder of the particle and pair-force dumps (`dumps`).
    dump_dir: Option<PathBuf>,
    /// Folder of the phase-end particle data files (`data_files`).
    data_dir: Option<PathBuf>,
    /// The phase and step the run is at: where a resumed run goes on from, then where the
    /// last [`RunState::advance`] left it.
    resume_at: Option<(Phase, u64)>,
    saver: Saver,
    clock: Clock,
}

/// Phase 2, set-up: the world built from the scenario and the pile — materials with the
/// softened modulus, the plate, the blade down to the plate (gap closed), the glass sides,
/// capillary bridges and the charge and field stages — or, resuming, the checkpoint's state.
pub fn set_up(spec: &SpreadSpec, pile: Pile, opts: &RunOptions) -> Result<RunState, String> {
    let started = Instant::now();
    let mut resumed: Option<Saved> = match &opts.checkpoint {
        Some(plan) if plan.resume => {
            let (saved, changed) = resume::load(&plan.path, spec)?;
            if !changed.is_empty() {
                eprintln!(
                    "note: {}: resuming with changed keys: {}",
                    plan.path.display(),
                    changed.join("; ")
                );
            }
            Some(saved)
        }
        _ => None,
    };
    let saver = Saver::new(opts.checkpoint.clone(), resume::fingerprint(spec)?);
    let g = spec.geometry();
    let p = &spec.powder;
    let q = &spec.process;
    let es_on = spec.electrostatics == Electrostatics::On;
    let x_front0 = BLADE_REAR0_M + q.blade_thickness_m;
    let blade = BladeGeom {
        x_rear0: BLADE_REAR0_M,
        thickness: q.blade_thickness_m,
        top: pile.top_m * 1.3 + 1e-3,
        width: g.width_m,
    };
    // (a pile read from a file may reach further than the insertion box would)
    let x_hi = (x_front0 + g.travel_m + 3.0 * g.pile_length_m + 2e-3).max(pile.box_hi[0] + 1e-3);
    let z_hi = (pile.top_m + 1e-3).max(blade.top + 1e-3);
    let periodic = q.sides == Sides::Periodic;
    // open sides: the box reaches one width beyond each side (what leaves it is lost)
    let (y_lo, y_hi) = match q.sides {
        Sides::None => (-g.width_m, 2.0 * g.width_m),
        _ => (0.0, g.width_m),
    };
    let domain = Domain {
        lo: [0.0, y_lo, -1e-3],
        hi: [x_hi, y_hi, z_hi],
        periodic: [false, periodic, false],
    };

    let mut b = WorldBuilder::new(domain.clone());
    b.local_damping(g.local_damping);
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
    // the cohesion of each material pair: DMT through γ, SJKR as the engine's extra term (γ =
    // 0 then, so that the adhesion is not counted twice), or none
    let coh_pp = p.pair_cohesion(None);
    let coh_steel = p.pair_cohesion(Some(Surface::Steel));
    let coh_glass = p.pair_cohesion(Some(Surface::Glass));
    let pp = PairProps {
        restitution: p.restitution,
        sliding_friction: p.sliding_friction,
        rolling_friction: p.rolling_friction,
        surface_energy: coh_pp.surface_energy_j_m2,
    };
    b.pair(particle, particle, pp);
    b.pair(
        particle,
        steel,
        PairProps {
            sliding_friction: p.friction_steel,
            surface_energy: coh_steel.surface_energy_j_m2,
            ..pp
        },
    );
    b.pair(
        particle,
        glass,
        PairProps {
            sliding_friction: p.friction_glass,
            surface_energy: coh_glass.surface_energy_j_m2,
            ..pp
        },
    );
    b.default_pair(pp);
    b.insertion(particle, &pile.insertion, &pile.shapes.templates);
    for a in &pile.atoms {
        b.sphere_with(particle, a.x, a.v, a.omega, a.radius);
    }
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    // Settling: the gate is closed (blade down to the plate), blade at rest.
    b.wall(Wall::blade(
        "blade",
        [blade.x_rear0, -1e-3, 0.0],
        [x_front0, blade.width + 1e-3, blade.top],
        [0.0; 3],
        steel,
    ));
    if q.sides == Sides::Glass {
        b.wall(Wall::plane("glass y=0", [0.0; 3], [0.0, 1.0, 0.0], glass));
        b.wall(Wall::plane(
            "glass y=W",
            [0.0, g.width_m, 0.0],
            [0.0, -1.0, 0.0],
            glass,
        ));
    }
    // the temporary walls, after the fixed ones, each acting over its window
    for (i, gate) in q.gates.iter().enumerate() {
        let name = gate
            .name
            .clone()
            .unwrap_or_else(|| format!("gate {}", i + 1));
        let mat = if gate.material == "glass" {
            glass
        } else {
            steel
        };
        let [on, off] = gate.active_s;
        b.wall(Wall::plane(&name, gate.point_m, gate.normal, mat).active_during(on, off));
    }
    let cap = &spec.capillary;
    let mut model = dem::contact::ContactModel {
        cohesion_scaling: g.cohesion_scaling,
        clump_mass: p.clump_mass,
        rolling: p.rolling(),
        ..dem::contact::ContactModel::default()
    };
    let cohesions = [coh_pp, coh_steel, coh_glass];
    // the per-pair tables span the set-up's three materials (powder, steel, glass)
    let n_materials = glass as usize + 1;
    if cohesions.iter().all(|c| c.law == CohesionLaw::Off) {
        model.cohesion = false;
    }
    if cohesions.iter().any(|c| c.law == CohesionLaw::Sjkr) {
        // k_c per material pair (0 where the pair's law is not SJKR); wall–wall pairs never
        // touch
        let mut sj = dem::contact::sjkr::Sjkr::new(coh_pp.energy_density_j_m3);
        if p.has_pair_cohesion() {
            let n = n_materials;
            sj.set_pair(n, particle, particle, coh_pp.energy_density_j_m3);
            sj.set_pair(n, particle, steel, coh_steel.energy_density_j_m3);
            sj.set_pair(n, particle, glass, coh_glass.energy_density_j_m3);
        }
        model.extra.sjkr = Some(sj);
    }
    if cap.relative_humidity > 0.0 {
        let mut c = dem::contact::capillary::Capillary {
            relative_humidity: cap.relative_humidity,
            contact_angle_rad: cap.contact_angle_deg.to_radians(),
            asperity_m: cap.asperity_m,
            ..dem::contact::capillary::Capillary::default()
        };
        if cap.has_pair_bridges() {
            use dem::contact::capillary::PairBridge;
            for (s, m) in [(Surface::Steel, steel), (Surface::Glass, glass)] {
                let bridge = match cap.angle_deg(s) {
                    Some(t) => PairBridge::Angle(t.to_radians()),
                    None => PairBridge::Off,
                };
                c.set_pair(n_materials, particle, m, bridge);
            }
        }
        model.extra.capillary = Some(c);
    }
    b.model(model);
    let mut world = b.build()?;
    let inserted = Inserted {
        bodies: world.body_count(),
        spheres: world.spheres.len(),
        kg: world.spheres.mass.iter().sum(),
        elongated: pile.n_elongated,
        size_source: pile.size_source,
        shape_source: pile.shapes.description.clone(),
        pile_x_m: [pile.box_lo[0], pile.box_hi[0]],
    };
    let (electro, resume_at, blade_log, recorders, wall_before) = match resumed.as_mut() {
        Some(r) => {
            world = dem::checkpoint::from_bytes(&r.world).map_err(|e| {
                let path = opts
                    .checkpoint
                    .as_ref()
                    .map(|p| p.path.display().to_string());
                format!("{}: {e}", path.unwrap_or_default())
            })?;
            (
                r.setup.take(),
                Some((r.phase, r.k)),
                r.blade_log,
                r.rec.take(),
                r.wall_s,
            )
        }
        None => {
            let electro = if es_on {
                Some(electrostatics::enable(&mut world, spec)?)
            } else {
                None
            };
            (electro, None, BladeLog::default(), None, 0.0)
        }
    };
    let dt = world.dt;
    let spread_s = g.travel_m / q.blade_speed_m_s;
    let relax_s = (2.0 * q.gap_m / 9.81).sqrt().max(2e-3);
    let total_s = g.settle_time_s + spread_s + relax_s;
    let spread_steps = (spread_s / dt).ceil() as u64;
    let sample_every = ((g.sample_interval_s / dt).round() as u64).max(1);
    let settle_steps = (g.settle_time_s / dt).ceil() as u64;
    if let Some((Phase::Settle, k)) = resume_at {
        if settle_steps < k {
            return Err(format!(
                "{}: the settle time {} s (the blade's start) ends before the checkpoint's step {k} of the settle phase ({} s); resume with a later one",
                opts.checkpoint.as_ref().map(|p| p.path.display().to_string()).unwrap_or_default(),
                g.settle_time_s,
                k as f64 * dt
            ));
        }
    }
    let layout = Layout {
        g,
        blade,
        x_front0,
        domain,
        periodic_y: periodic.then_some([0.0, g.width_m]),
        electrostatics: es_on,
        dt,
        spread_s,
        relax_s,
        settle_steps,
        spread_steps,
        relax_steps: (relax_s / dt).ceil() as u64,
        sample_every,
        sample_dt: sample_every as f64 * dt,
        frame_every: (spread_steps / g.frames.max(1) as u64).max(1),
    };
    Ok(RunState {
        spec: spec.clone(),
        layout,
        world,
        electro,
        inserted,
        blade_log,
        recorders,
        vtk_dir: opts.vtk_dir.clone(),
        dump_dir: opts.dump_dir.clone(),
        data_dir: opts.data_dir.clone(),
        render: opts
            .render_dir
            .clone()
            .map(|d| (d, opts.render_count.max(2))),
        resume_at,
        saver,
        clock: Clock {
            started,
            wall_before,
            tick: (total_s / 200.0).max(dt),
            next_tick: 0.0,
            total_s,
        },
    })
}

impl RunState {
    /// Wall time of the run so far, the time before a resume included (s).
    pub fn wall_s(&self) -> f64 {
        self.clock.wall()
    }

    /// Blade rear face x at time `t` (m): at rest before the blade starts.
    pub fn blade_rear(&self, t: f64) -> f64 {
        let t_s = self.blade_log.started_s.unwrap_or(t);
        let b = &self.layout.blade;
        b.x_rear0 + self.spec.process.blade_speed_m_s * (t - t_s).max(0.0)
    }

    /// The step of `phase` to go on from: 0, the checkpoint's step when the run resumed in this
    /// phase, all of it when it resumed in a later one.
    fn first_step(&self, phase: Phase, steps: u64) -> u64 {
        match self.resume_at {
            Some((p, k)) if p == phase => k,
            Some((p, _)) if p > phase => steps,
            _ => 0,
        }
    }

    /// Advances the world to step `steps` of `phase` (from where it is), reporting progress,
    /// letting the recorders record after each step of the spread phase, and checkpointing
    /// when due. The one place the engine is stepped.
    pub fn advance(
        &mut self,
        phase: Phase,
        steps: u64,
        progress: &mut dyn FnMut(Progress),
    ) -> Result<(), String> {
        for k in self.first_step(phase, steps) + 1..=steps {
            self.world
                .step()
                .map_err(|e| unstable(&self.world, e, BLADE))?;
            if self.world.time >= self.clock.next_tick {
                self.clock.next_tick = self.world.time + self.clock.tick;
                progress(self.progress(phase));
            }
            if phase == Phase::Spread {
                self.record(k, k == steps)?;
            }
            if self.saver.due() {
                self.checkpoint(phase, k)?;
            }
        }
        // a later call goes on from here (unless the run resumed in a later phase)
        if !matches!(self.resume_at, Some((p, _)) if p > phase) {
            self.resume_at = Some((phase, steps.max(self.first_step(phase, steps))));
        }
        Ok(())
    }

    fn progress(&self, phase: Phase) -> Progress {
        Progress {
            phase: phase.name(),
            sim_time_s: self.world.time,
            sim_total_s: self.clock.total_s,
            wall_s: self.clock.wall(),
        }
    }

    /// Lets the recorders due at step `k` of the spread phase record (one copy of the state).
    fn record(&mut self, k: u64, last: bool) -> Result<(), String> {
        let blade_rear_m = self.blade_rear(self.world.time);
        let t_s = self.blade_log.started_s.unwrap_or(self.world.time);
        let Some(rec) = self.recorders.as_mut() else {
            return Ok(());
        };
        if !rec.due(k, last) {
            return Ok(());
        }
        let frame = Frame::of(&self.world, true);
        let snap = frame.snapshot(self.layout.periodic_y, self.layout.electrostatics);
        if let Some(dir) = &self.dump_dir {
            let (step, ids) = (self.world.step, &self.world.spheres.id);
            dumps::append_particles(&dir.join(dumps::SPREAD), step, ids, &frame)?;
            dumps::append_pairs(&dir.join(dumps::PAIRS), step, ids, &frame)?;
        }
        rec.record(&Sample {
            k,
            last,
            world: Some(&self.world),
            frame: &frame,
            snap: &snap,
            blade_rear_m,
            blade_front_m: blade_rear_m + self.layout.blade.thickness,
            since_start_s: self.world.time - t_s,
        })
    }

    /// Writes the checkpoint of the run after step `k` of `phase` now (when the run has a
    /// checkpoint plan; [`RunState::advance`] calls it when one is due).
    pub fn checkpoint(&mut self, phase: Phase, k: u64) -> Result<(), String> {
        let wall_s = self.clock.wall();
        self.saver.save_run(
            phase,
            k,
            wall_s,
            &self.world,
            &self.electro,
            self.blade_log,
            self.recorders.as_ref(),
        )
    }

    /// Phase 3, settle: `settle_time_s` with the gap closed, then the settled pile's angle.
    pub fn settle(&mut self, progress: &mut dyn FnMut(Progress)) -> Result<(), String> {
        self.advance(Phase::Settle, self.layout.settle_steps, progress)?;
        if self.blade_log.started_s.is_none() {
            let settled = Frame::of(&self.world, false);
            let s = settled.snapshot(self.layout.periodic_y, false);
            self.blade_log.settled_angle_deg = pile_angle(
                &s,
                self.layout.x_front0,
                self.layout.domain.hi[0],
                self.spec.measure.avalanche_column_m,
            );
            if let Some(dir) = &self.dump_dir {
                let p = dir.join(dumps::SETTLED);
                if p.exists() {
                    std::fs::remove_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
                }
                dumps::append_particles(&p, self.world.step, &self.world.spheres.id, &settled)?;
            }
            if let Some(dir) = &self.data_dir {
                data_files::write(dir, data_files::SETTLED, &self.world)?;
            }
        }
        Ok(())
    }

    /// Phase 4, spread: the gap opens, the blade travels `travel_m` at the blade speed, and the
    /// recorders attached at its start record.
    pub fn spread(&mut self, progress: &mut dyn FnMut(Progress)) -> Result<(), String> {
        if self.recorders.is_none() {
            self.start_blade()?;
            self.recorders = Some(self.attach_recorders()?);
        }
        self.advance(Phase::Spread, self.layout.spread_steps, progress)?;
        // (a run resumed in the relax phase wrote it before the checkpoint)
        if let (Some(dir), None) = (&self.data_dir, self.blade_log.stopped_s) {
            data_files::write(dir, data_files::SPREAD, &self.world)?;
        }
        Ok(())
    }

    /// Opens the gap and starts the blade: rear face at `x_rear0` now.
    fn start_blade(&mut self) -> Result<(), String> {
        let t_s = self.world.time;
        let vb = self.spec.process.blade_speed_m_s;
        let (b, gap) = (self.layout.blade, self.spec.process.gap_m);
        if let dem::walls::WallShape::Blade(w) = &mut self.world.walls[BLADE].shape {
            // at rest with the gap open, moving from now on (the blade's motion law)
            w.lo = [b.x_rear0, -1e-3, gap];
            w.hi = [b.x_rear0 + b.thickness, b.width + 1e-3, b.top];
            w.velocity = [vb, 0.0, 0.0];
            w.start_s = t_s;
        }
        if let Some(setup) = self.electro.as_mut() {
            electrostatics::start_blade_images(&mut self.world, setup)?;
        }
        self.blade_log.started_s = Some(t_s);
        Ok(())
    }

    /// The recorders of the spread phase (`recorders`), for a blade that starts now.
    fn attach_recorders(&self) -> Result<Recorders, String> {
        let t_s = self.world.time;
        let (l, m, q) = (&self.layout, &self.spec.measure, &self.spec.process);
        let g = &l.g;
        let pile_extent = g.pile_length_m * 1.5;
        let piv_nx = (pile_extent / m.piv_cell_m).ceil() as usize;
        let piv_nz = ((g.pile_height_m * 1.2) / m.piv_cell_m).ceil() as usize;
        let camera = match &self.render {
            None => None,
            Some((dir, count)) => Some(self.camera_frames(dir, *count as u64)?),
        };
        Ok(Recorders {
            mass_flow: recorders::MassFlow {
                every: l.sample_every,
                gap_m: q.gap_m,
                blade_speed_m_s: q.blade_speed_m_s,
                flow: measure::flow::MassFlowRecorder::new(
                    t_s,
                    m.mass_flow_bin_s,
                    l.sample_dt,
                    m.profile_dz_m,
                    20_000,
                ),
            },
            blade_force: recorders::BladeForce {
                every: l.sample_every,
                roi_length_m: m.roi_f_length_m,
                roi_height_m: m.roi_f_height_m,
                force: measure::force::ContactForceRecorder::new(false),
                series: Vec::new(),
            },
            parcels: recorders::Parcels {
                every: l.sample_every,
                parcels: measure::parcels::ParcelRecorder::new(
                    [0.0, m.piv_slab_m],
                    [0.0, 0.0],
                    [m.piv_cell_m, m.piv_cell_m],
                    [piv_nx, piv_nz],
                    m.piv_min_samples,
                ),
            },
            camera,
            avalanche: recorders::Avalanche {
                every: l.frame_every,
                x_end_m: l.domain.hi[0],
                column_m: m.avalanche_column_m,
                frames: Vec::new(),
            },
            side_view: recorders::SideView {
                every: l.frame_every,
                blade_thickness_m: l.blade.thickness,
                gap_m: q.gap_m,
                blade_top_m: l.blade.top,
                frames: Vec::new(),
            },
            vtk: self.vtk_dir.as_ref().map(|d| recorders::VtkFrames {
                every: l.frame_every,
                series: dem::output::VtkSeries::new(d, "spread"),
            }),
            end_of_travel: recorders::EndOfTravel {
                electrostatics: l.electrostatics,
                surface_energy_j_m2: self.spec.powder.surface_energy_j_m2,
                frame: None,
                pile_force_ratio: None,
            },
        })
    }

    /// The camera recorder: `count` frames around the middle of the travel, 5 µm/px, with
    /// `camera.toml` written beside them.
    fn camera_frames(
        &self,
        dir: &std::path::Path,
        count: u64,
    ) -> Result<recorders::CameraFrames, String> {
        let (l, m) = (&self.layout, &self.spec.measure);
        let g = &l.g;
        let vb = self.spec.process.blade_speed_m_s;
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let t_s = self.world.time;
        let n_samples = l.spread_steps / l.sample_every;
        let first = (n_samples / 2).saturating_sub(count / 2).max(1);
        let last = first + count - 1;
        let t_mid = t_s + first as f64 * l.sample_dt;
        let xf_mid = l.blade.x_rear0 + vb * (t_mid - t_s).max(0.0) + l.blade.thickness;
        let s = 5e-6;
        let (x0, x1) = (xf_mid - 0.5e-3, xf_mid + g.pile_length_m * 1.5);
        let z1 = g.pile_height_m * 1.3;
        let cam = recorders::CameraFrames {
            every: l.sample_every,
            dir: dir.to_path_buf(),
            m_per_px: s,
            width_px: ((x1 - x0) / s).ceil() as usize,
            height_px: (z1 / s).ceil() as usize,
            origin_x_m: x0,
            origin_z_m: z1,
            seed: self.spec.seed,
            first,
            last,
            slab_m: m.piv_slab_m,
            written: 0,
        };
        let toml = format!(
            "# Camera of the frames rendered by `tribospread spread --render-frames` (piv::render).\n\
             um_per_px = {}\ndt_s = {:e}\norigin_x_m = {:e}\norigin_z_m = {:e}\nwidth_px = {}\nheight_px = {}\n\
             slab_m = {:e}   # spheres with centre y below this, seen through the glass at y = 0\n\
             blade_speed_m_s = {}\nfirst_frame_t_s = {:e}\n",
            s * 1e6, l.sample_dt, x0, z1, cam.width_px, cam.height_px, m.piv_slab_m, vb, t_mid
        );
        let p = dir.join("camera.toml");
        std::fs::write(&p, toml).map_err(|e| format!("{}: {e}", p.display()))?;
        Ok(cam)
    }

    /// Phase 5, relax: the blade stops where it is and the bed relaxes for max(√(2H/g), 2 ms).
    pub fn relax(&mut self, progress: &mut dyn FnMut(Progress)) -> Result<(), String> {
        if self.blade_log.stopped_s.is_none() {
            let t = self.world.time;
            let x_rear = self.blade_rear(t);
            let (b, gap) = (self.layout.blade, self.spec.process.gap_m);
            if let dem::walls::WallShape::Blade(w) = &mut self.world.walls[BLADE].shape {
                w.lo = [x_rear, -1e-3, gap];
                w.hi = [x_rear + b.thickness, b.width + 1e-3, b.top];
                w.velocity = [0.0; 3];
            }
            self.blade_log.stopped_s = Some(t);
        }
        self.advance(Phase::Relax, self.layout.relax_steps, progress)
    }

    /// Blade rear face x where it stopped (m).
    pub fn blade_rear_end(&self) -> f64 {
        self.blade_rear(self.blade_log.stopped_s.unwrap_or(self.world.time))
    }

    /// Phase 6, measure: the bed in its window, the pile at the end of the travel, the
    /// recorders' summaries, regimes, charge and the mass balance (`measurements`).
    pub fn measure(&mut self, progress: &mut dyn FnMut(Progress)) -> Result<Measured, String> {
        progress(self.progress(Phase::Measure));
        let fin = Frame::of(&self.world, true);
        if let Some(dir) = &self.dump_dir {
            let p = dir.join(dumps::FINAL);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            }
            dumps::append_particles(&p, self.world.step, &self.world.spheres.id, &fin)?;
        }
        if let Some(dir) = &self.data_dir {
            data_files::write(dir, data_files::FINAL, &self.world)?;
        }
        measurements::measure(self, fin)
    }

    /// The settle, spread and relax phases replayed from the dumps of a run of this scenario
    /// (`dumps`: this engine's or the exported LAMMPS deck's), then the measure phase on them:
    /// the recorders record the snapshots of the spread phase at the steps they sample, as they
    /// would in the run. Returns the measurements and what the dumps could not give.
    pub fn replay(&mut self, d: &dumps::RunDumps) -> Result<(Measured, Vec<String>), String> {
        let l = self.layout.clone();
        let mut unavailable = Vec::new();
        let file = |name: &str| d.dir.join(name).display().to_string();
        let s0 = d.settled.step;
        let time_of = |step: u64, t: Option<f64>| t.unwrap_or(step as f64 * l.dt);
        let t_s = time_of(s0, d.settled.time);
        let settled = d.settled.frame(t_s, Vec::new());
        self.blade_log.settled_angle_deg = pile_angle(
            &settled.snapshot(l.periodic_y, false),
            l.x_front0,
            l.domain.hi[0],
            self.spec.measure.avalanche_column_m,
        );
        self.world.time = t_s;
        self.blade_log.started_s = Some(t_s);
        self.blade_log.stopped_s = None;
        self.recorders = Some(self.attach_recorders()?);
        let pairs: HashMap<u64, &dumps::Pairs> = match &d.pairs {
            Some(p) => p.iter().map(|p| (p.step, p)).collect(),
            None => {
                unavailable.push(format!(
                    "contact forces (F_c-90, mean contact force, r(F_c-90, mass flow), agglomerates): no {}",
                    file(dumps::PAIRS)
                ));
                HashMap::new()
            }
        };
        let n = l.spread_steps;
        let mut end_seen = false;
        for p in &d.spread {
            let Some(k) = p.step.checked_sub(s0).filter(|&k| k >= 1 && k <= n) else {
                continue;
            };
            let last = k == n;
            let rec = self.recorders.as_mut().expect("attached above");
            if !rec.due(k, last) {
                continue;
            }
            let contacts = match pairs.get(&p.step) {
                Some(pp) => pp.contacts(p, &d.dir.join(dumps::PAIRS))?,
                None if d.pairs.is_some() => {
                    return Err(format!(
                        "{}: no snapshot at step {} of {}",
                        file(dumps::PAIRS),
                        p.step,
                        file(dumps::SPREAD)
                    ))
                }
                None => Vec::new(),
            };
            let t = time_of(p.step, p.time);
            let frame = p.frame(t, contacts);
            let snap = frame.snapshot(l.periodic_y, false);
            let blade_rear_m =
                l.blade.x_rear0 + self.spec.process.blade_speed_m_s * (t - t_s).max(0.0);
            rec.record(&Sample {
                k,
                last,
                world: None,
                frame: &frame,
                snap: &snap,
                blade_rear_m,
                blade_front_m: blade_rear_m + l.blade.thickness,
                since_start_s: t - t_s,
            })?;
            if last {
                self.blade_log.stopped_s = Some(t);
                end_seen = true;
            }
        }
        if !end_seen {
            return Err(format!(
                "{}: no snapshot at the end of the travel (step {} = settle {} + spread {} steps)",
                file(dumps::SPREAD),
                s0 + n,
                s0,
                n
            ));
        }
        let fin = d.fin.frame(time_of(d.fin.step, d.fin.time), Vec::new());
        let m = measurements::measure(self, fin)?;
        Ok((m, unavailable))
    }

    /// The run's statements about the softened modulus, the cohesion of each material pair,
    /// the bridges and the temporary walls (the summary's `softening`).
    pub fn notes(&self) -> Vec<String> {
        let (p, g) = (&self.spec.powder, &self.layout.g);
        let e_sim = g.sim_youngs_modulus_pa;
        let cohesion = CohesionScalingReport::of(&self.spec);
        let mut softening = vec![
            format!(
                "Young's modulus softened from {:.3e} Pa (physical) to {:.3e} Pa (contacts), factor {:.0}; the steel and glass walls take the same softened modulus (their physical moduli 203 GPa and 5.3 GPa are kept for nothing else)",
                p.youngs_modulus_pa,
                e_sim,
                p.youngs_modulus_pa / e_sim
            ),
            format!("time step {:.3e} s (0.2 x the Rayleigh time of the smallest particle at the softened modulus)", self.layout.dt),
            if g.local_damping > 0.0 {
                format!("local (Cundall) damping {} on every body's kicks, gravity included ([domain] local_damping; YADE's NewtonIntegrator damping, the paper's Table 2 'numerical damping coefficient')", g.local_damping)
            } else {
                "no local (Cundall) damping ([domain] local_damping = 0; the paper's Table 2 lists a 'numerical damping coefficient' of 0.02 (GA) and 0.03 (PREP), YADE's NewtonIntegrator damping)".to_string()
            },
            format!(
                "consequences: contacts last {:.1}x longer and overlap {:.1}x more at the same force than with the physical modulus; \
                 impact-driven behaviour (free fall into the gap, force arches) is damped differently",
                (p.youngs_modulus_pa / e_sim).powf(0.4),
                (p.youngs_modulus_pa / e_sim).powf(2.0 / 3.0)
            ),
            cohesion.statement(),
            if p.has_pair_cohesion() {
                "wall restitution and rolling friction: equal to the particle-particle values (the paper's Table 2 gives wall friction only): assumed".into()
            } else {
                "wall restitution, rolling friction and surface energy: equal to the particle-particle values (the paper's Table 2 gives wall friction only): assumed".into()
            },
        ];
        let law_line = |who: &str, c: crate::spread::config::PairCohesion| {
            match c.law {
            CohesionLaw::Dmt => format!(
                "cohesion law dmt on the {who} pairs: surface energy {:.3e} J/m2 (scaled as above)",
                c.surface_energy_j_m2
            ),
            CohesionLaw::Sjkr => format!(
                "cohesion law sjkr on the {who} pairs: k_c = {:.3e} J/m3, not scaled with the softened modulus; the DMT surface energy and its scaling do not act on them",
                c.energy_density_j_m3
            ),
            CohesionLaw::Off => format!("cohesion off on the {who} pairs: no DMT or SJKR attraction"),
        }
        };
        if p.has_pair_cohesion() {
            softening.push(law_line("particle-particle", p.pair_cohesion(None)));
            for s in Surface::ALL {
                softening.push(law_line(
                    &format!("particle-{}", s.name()),
                    p.pair_cohesion(Some(s)),
                ));
            }
        } else {
            match p.cohesion {
                CohesionLaw::Dmt => {}
                CohesionLaw::Sjkr => softening.push(format!(
                    "cohesion law sjkr on every particle pair and wall: k_c = {:.3e} J/m3, not scaled with the softened modulus; the DMT surface energy and its scaling above do not act",
                    p.cohesion_energy_density_j_m3.unwrap_or(0.0)
                )),
                CohesionLaw::Off => softening.push(
                    "cohesion off: no DMT or SJKR attraction on any pair; the surface energy and its scaling above do not act".into(),
                ),
            }
        }
        let cap = &self.spec.capillary;
        if cap.relative_humidity > 0.0 && cap.has_pair_bridges() {
            for s in Surface::ALL {
                softening.push(match cap.angle_deg(s) {
                    Some(t) => format!(
                        "capillary bridges between particles and {}: contact angle {t} deg",
                        s.name()
                    ),
                    None => format!("no capillary bridges between particles and {}", s.name()),
                });
            }
        }
        for (i, gate) in self.spec.process.gates.iter().enumerate() {
            softening.push(format!(
                "temporary wall '{}' ({}): plane through {:?} m, normal {:?}, active from {} s to {} s of the run",
                gate.name.clone().unwrap_or_else(|| format!("gate {}", i + 1)),
                gate.material,
                gate.point_m,
                gate.normal,
                gate.active_s[0],
                gate.active_s[1]
            ));
        }
        softening
    }

    /// Phase 7, report: the result with the set-up and the statements about the softened
    /// modulus; the side-view frames for the pictures.
    pub fn report(self, m: Measured) -> (SpreadResult, Vec<SideFrame>) {
        let cohesion = CohesionScalingReport::of(&self.spec);
        let softening = self.notes();
        let wall_time_s = self.wall_s();
        let RunState {
            spec,
            layout,
            inserted,
            blade_log,
            ..
        } = self;
        let result = SpreadResult {
            spec,
            domain: layout.g,
            size_source: inserted.size_source,
            n_particles: inserted.bodies,
            n_spheres: inserted.spheres,
            n_elongated: inserted.elongated,
            shape_source: inserted.shape_source,
            dt_s: layout.dt,
            settle_s: layout.g.settle_time_s,
            spread_s: layout.spread_s,
            relax_s: layout.relax_s,
            window_x_m: m.window_x_m,
            initial_pile_x_m: inserted.pile_x_m,
            packing: m.bed.packing,
            packing_spread: m.bed.packing_spread,
            height_cell_m: m.bed.height_map.cell,
            sa_m: m.bed.height_map.sa(),
            sq_m: m.bed.height_map.sq(),
            pores: m.bed.pores,
            profile: m.profile,
            theta_counts: m.theta_counts,
            theta_points: m.theta_points,
            mass_flow_series: m.mass_flow_series,
            mass_flow: m.mass_flow,
            force: m.force,
            fc90_massflow_r: m.fc90_massflow_r,
            avalanche_deg: m.avalanche_deg,
            avalanche_frames_deg: m.avalanche_frames_deg,
            settled_angle_deg: blade_log.settled_angle_deg,
            regimes: m.regimes,
            agglomerates: m.agglomerates,
            bed_orientation: m.bed.orientation,
            charge: m.charge,
            electrostatics: m.electrostatics,
            mass_balance: m.mass_balance,
            softening,
            cohesion_scaling: cohesion,
            wall_time_s,
            series: m.series,
            parcels: m.parcels,
            height_map: m.bed.height_map,
        };
        (result, m.side_frames)
    }
}

/// How the surface energy was scaled for the softened modulus, per material pair
/// (`dem::contact::dmt::CohesionScaling`).
#[derive(Debug, Clone, Serialize)]
pub struct CohesionScalingReport {
    /// The law: "washino" or "off".
    pub law: &'static str,
    /// (pair, E*_sim Pa, E* Pa, γ_sim/γ, γ_sim J/m²) for particle–particle, –steel, –glass.
    pub pairs: Vec<(&'static str, f64, f64, f64, f64)>,
    /// Work to separate a bond of two spheres of the median radius 25 µm from zero load, at
    /// the physical modulus and as simulated (particle–particle), J.
    pub separation_work_j: [f64; 2],
}

impl CohesionScalingReport {
    /// The factors of the scenario's three material pairs.
    pub fn of(spec: &SpreadSpec) -> Self {
        use dem::contact::dmt;
        use dem::material::effective_modulus;
        let (p, q, g) = (&spec.powder, &spec.process, spec.geometry());
        let law = g.cohesion_scaling;
        let e_sim = g.sim_youngs_modulus_pa;
        let pair = |name, surface: Option<Surface>, e_other: f64, nu_other: f64| {
            let es = effective_modulus(e_sim, p.poisson, e_sim, nu_other);
            let e = effective_modulus(p.youngs_modulus_pa, p.poisson, e_other, nu_other);
            let f = law.factor(es, e);
            let gamma = match p.pair_cohesion(surface) {
                c if c.law == CohesionLaw::Dmt => c.surface_energy_j_m2,
                // a pair of another law: the scaling of the powder's γ, as if it were DMT
                _ => p.surface_energy_j_m2,
            };
            (name, es, e, f, gamma * f)
        };
        let pairs = vec![
            pair("particle-particle", None, p.youngs_modulus_pa, p.poisson),
            pair(
                "particle-steel",
                Some(Surface::Steel),
                q.steel_youngs_modulus_pa,
                q.steel_poisson,
            ),
            pair(
                "particle-glass",
                Some(Surface::Glass),
                q.glass_youngs_modulus_pa,
                q.glass_poisson,
            ),
        ];
        let r_eff = 12.5e-6;
        let (_, es, e, _, gs) = pairs[0];
        CohesionScalingReport {
            law: law.name(),
            separation_work_j: [
                dmt::separation_work(p.surface_energy_j_m2, r_eff, e),
                dmt::separation_work(gs, r_eff, es),
            ],
            pairs,
        }
    }

    /// One line for the run's notes.
    pub fn statement(&self) -> String {
        let pp = self.pairs[0];
        let [w, ws] = self.separation_work_j;
        match self.law {
            "off" => format!(
                "cohesion scaling off ([domain] cohesion_scaling = \"off\"): the physical surface energy {:.3e} J/m2 acts at the softened modulus, so a bond of two 25 um spheres takes {:.0}x the separation work of the real one ({:.3e} J against {:.3e} J): the powder is more cohesive than the real one",
                pp.4, ws / w, ws, w
            ),
            "washino_limits" => format!(
                "cohesion scaling washino_limits: the normal DMT attraction with gamma_sim = gamma (E*_sim/E*)^(2/5) (Washino et al. 2018; {:.3e} -> {:.3e} J/m2 particle-particle, factor {:.4}; steel {:.4}, glass {:.4}), keeping a bond's separation work ({:.3e} J as simulated against {:.3e} J physical, two 25 um spheres); the Coulomb and rolling limits count the physical pull-off force",
                pp.4 / pp.3.max(f64::MIN_POSITIVE),
                pp.4,
                pp.3,
                self.pairs[1].3,
                self.pairs[2].3,
                ws,
                w
            ),
            _ => format!(
                "cohesion scaling washino (gamma_sim = gamma (E*_sim/E*)^(2/5), Washino et al. 2018; [domain] cohesion_scaling = \"off\" to switch off): gamma {:.3e} -> {:.3e} J/m2 particle-particle (factor {:.4}), steel {:.4}, glass {:.4}; it keeps the separation work of a bond ({:.3e} J as simulated against {:.3e} J physical, two 25 um spheres) and the two-body capture and rebound speeds, and lowers the pull-off force by the same factor",
                pp.4 / pp.3.max(f64::MIN_POSITIVE),
                pp.4,
                pp.3,
                self.pairs[1].3,
                self.pairs[2].3,
                ws,
                w
            ),
        }
    }
}

/// The angle of the pile's +x face between `x0` and `x1` by edge tracing (deg).
pub(crate) fn pile_angle(s: &Snapshot, x0: f64, x1: f64, column_m: f64) -> Option<f64> {
    let mut ap = measure::avalanche::AvalancheParams::new([x0, x1], column_m, 0.0);
    ap.face = measure::avalanche::Face::PlusX;
    measure::avalanche::avalanche_angle(s, &ap).angle_deg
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A pile small enough for a unit test: 60 spheres, 0.4 mm of travel.
    fn tiny() -> SpreadSpec {
        SpreadSpec::from_toml(
            "preset = \"prep\"\nseed = 4\n[powder]\nshape = \"spheres\"\n[domain]\n\
             pile_particles = 60\ntravel_m = 0.4e-3\npile_length_m = 0.6e-3\n\
             pile_height_m = 0.6e-3\nsettle_time_s = 0.004\nframes = 2\n\
             [measure]\nmass_flow_bin_s = 1e-3\n",
            "tiny",
        )
        .unwrap()
    }

    fn state(spec: &SpreadSpec) -> RunState {
        set_up(spec, insertion(spec).unwrap(), &RunOptions::default()).unwrap()
    }

    /// The blade wall: (lo, velocity).
    fn blade(st: &RunState) -> ([f64; 3], [f64; 3]) {
        match &st.world.walls[BLADE].shape {
            dem::walls::WallShape::Blade(b) => (b.lo, b.velocity),
            other => panic!("wall {BLADE} is not the blade: {other:?}"),
        }
    }

    /// (translational kinetic energy, potential energy above the plate) (J).
    fn energies(w: &World) -> (f64, f64) {
        let s = &w.spheres;
        let ke = (0..s.len())
            .map(|i| 0.5 * s.mass[i] * (0..3).map(|k| s.v[i][k].powi(2)).sum::<f64>())
            .sum();
        let pe = (0..s.len()).map(|i| s.mass[i] * 9.81 * s.x[i][2]).sum();
        (ke, pe)
    }

    #[test]
    fn insertion_places_the_requested_bodies_in_the_box_without_overlap() {
        // PREP's clumps, so that bodies of several spheres are checked too.
        let mut spec = tiny();
        spec.powder.shape = "prep".into();
        let pile = insertion(&spec).unwrap();
        let ins = &pile.insertion;
        assert_eq!(ins.bodies.len(), spec.geometry().pile_particles);
        assert!(ins.spheres.len() >= ins.bodies.len());
        let s = &ins.spheres;
        for a in 0..s.len() {
            let (c, r) = (s[a].centre, s[a].radius);
            for (x, (lo, hi)) in c.iter().zip(pile.box_lo.iter().zip(&pile.box_hi)).take(2) {
                assert!(
                    *x >= lo - 1e-12 && *x <= hi + 1e-12,
                    "{c:?} outside the box"
                );
            }
            assert!(c[2] - r >= -1e-12 && c[2] + r <= pile.top_m + 1e-12);
            for b in 0..a {
                if s[a].body == s[b].body {
                    continue;
                }
                let d = (0..3)
                    .map(|k| (c[k] - s[b].centre[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    d >= r + s[b].radius - 1e-12,
                    "bodies overlap by {}",
                    r + s[b].radius - d
                );
            }
        }
    }

    #[test]
    fn set_up_builds_the_world_with_the_gap_closed() {
        let spec = tiny();
        let st = state(&spec);
        assert_eq!(st.world.body_count(), 60);
        assert_eq!(st.inserted.bodies, 60);
        let (lo, v) = blade(&st);
        assert_eq!(
            lo,
            [BLADE_REAR0_M, -1e-3, 0.0],
            "the blade reaches the plate"
        );
        assert_eq!(v, [0.0; 3]);
        let l = &st.layout;
        assert!(l.settle_steps as f64 * l.dt >= spec.geometry().settle_time_s);
        assert!((l.settle_steps - 1) as f64 * l.dt < spec.geometry().settle_time_s);
        assert!(st.recorders.is_none() && st.blade_log.started_s.is_none());
    }

    #[test]
    fn settle_brings_the_pile_to_rest() {
        // the quick scale's settle_time_s (20 ms), at the physical surface energy: with the
        // cohesion scaling on (γ_sim = 0.0146 γ at 5 MPa) this 60-sphere pile still holds 3 % of
        // its potential energy as kinetic energy after 20 ms (SETTLED_KE_FRACTION is 1 %), so
        // the check states what the settle time gives at the physical γ
        let mut spec = tiny();
        spec.domain.settle_time_s = None;
        spec.domain.cohesion_scaling = Some(dem::contact::dmt::CohesionScaling::Off);
        assert_eq!(spec.geometry().settle_time_s, 0.02);
        let mut st = state(&spec);
        let (_, pe0) = energies(&st.world);
        st.settle(&mut |_| {}).unwrap();
        let (ke, pe) = energies(&st.world);
        // the pile fell (rained at 30 % solid fraction) and is at rest: docs/spreading.md
        assert!(pe < pe0, "potential energy {pe0} -> {pe} J");
        assert!(
            ke < SETTLED_KE_FRACTION * pe,
            "kinetic {ke} J against potential {pe} J"
        );
        assert!((st.world.time - st.layout.settle_steps as f64 * st.layout.dt).abs() < 1e-12);
        let a = st.blade_log.settled_angle_deg.expect("a settled angle");
        assert!((0.0..=90.0).contains(&a), "{a}");
    }

    #[test]
    fn spread_moves_the_blade_by_speed_times_time_and_records() {
        let spec = tiny();
        let mut st = state(&spec);
        st.settle(&mut |_| {}).unwrap();
        let t_s = st.world.time;
        st.spread(&mut |_| {}).unwrap();
        let l = st.layout.clone();
        let vb = spec.process.blade_speed_m_s;
        let elapsed = st.world.time - t_s;
        assert!((elapsed - l.spread_steps as f64 * l.dt).abs() < 1e-12);
        let (lo, v) = blade(&st);
        assert_eq!(v, [vb, 0.0, 0.0]);
        assert_eq!(
            lo,
            [BLADE_REAR0_M, -1e-3, spec.process.gap_m],
            "at rest, the gap open"
        );
        let dem::walls::WallShape::Blade(b) = &st.world.walls[BLADE].shape else {
            panic!("wall {BLADE} is not the blade");
        };
        assert_eq!(
            b.start_s, t_s,
            "the blade's motion starts when the spread does"
        );
        // the blade's motion law: its rear face has moved by vb x the elapsed time
        let moved = b.box_at(st.world.time).0[0] - BLADE_REAR0_M;
        assert!(
            (moved - vb * elapsed).abs() < 1e-12,
            "{moved} vs {}",
            vb * elapsed
        );
        let travel = spec.geometry().travel_m;
        assert!(moved >= travel - 1e-12 && moved < travel + vb * l.dt + 1e-12);
        // every recorder recorded at its cadence
        let rec = st.recorders.as_ref().unwrap();
        let n = l.spread_steps;
        assert_eq!(rec.blade_force.series.len() as u64, n / l.sample_every);
        let frames = (1..=n)
            .filter(|&k| k % l.frame_every == 0 || k == n)
            .count();
        assert_eq!(rec.avalanche.frames.len(), frames);
        assert_eq!(rec.side_view.frames.len(), frames);
        assert!(rec.end_of_travel.frame.is_some());
        let last = rec.blade_force.series.last().unwrap();
        assert!((last[1] - st.blade_rear(last[0]) - l.blade.thickness).abs() < 1e-15);
    }

    #[test]
    fn relax_stops_the_blade_where_it_is() {
        let spec = tiny();
        let mut st = state(&spec);
        st.settle(&mut |_| {}).unwrap();
        st.spread(&mut |_| {}).unwrap();
        let t_end = st.world.time;
        let x_end = st.blade_rear(t_end);
        st.relax(&mut |_| {}).unwrap();
        let (lo, v) = blade(&st);
        assert_eq!(v, [0.0; 3]);
        assert_eq!(lo[0], x_end);
        assert_eq!(st.blade_rear_end(), x_end);
        let relaxed = st.world.time - t_end;
        assert!((relaxed - st.layout.relax_steps as f64 * st.layout.dt).abs() < 1e-12);
        assert!(relaxed >= st.layout.relax_s);
    }

    #[test]
    fn measure_and_report_close_the_mass_balance() {
        let spec = tiny();
        let mut st = state(&spec);
        st.settle(&mut |_| {}).unwrap();
        st.spread(&mut |_| {}).unwrap();
        st.relax(&mut |_| {}).unwrap();
        let mut phases = Vec::new();
        let m = st.measure(&mut |p| phases.push(p.phase)).unwrap();
        assert_eq!(phases, ["measure"]);
        let mb = m.mass_balance;
        assert_eq!(mb.bed + mb.pile + mb.lost, 60);
        assert!(
            (mb.bed_kg + mb.pile_kg + mb.lost_kg - mb.inserted_kg).abs() < 1e-9 * mb.inserted_kg
        );
        let (r, frames) = st.report(m);
        assert_eq!(r.n_particles, 60);
        assert_eq!(frames.len(), r.avalanche_frames_deg.len());
        assert!(r.window_x_m[0] > BLADE_REAR0_M && r.window_x_m[1] > r.window_x_m[0]);
        let v = super::super::report::summary(&r);
        assert_eq!(v["mass_balance"]["inserted"], 60);
    }
}
