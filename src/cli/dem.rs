//! `tribospread dem run SCENARIO.toml [--out DIR] [--threads N] [--resume CHECKPOINT] [--json]`:
//! runs a DEM scenario (docs/dem.md), writing a CSV time series, VTK frames with a ParaView
//! collection, checkpoints and a JSON summary into the output folder, and, when the scenario's
//! `[output]` asks, the contacts' forces (pair_forces.csv) and a LAMMPS data file of the
//! particles (particles.data).

use super::{CliError, CliResult};
use ::dem::output::{write_pair_force_vtp, CsvSeries, PairForceCsv, VtkSeries};
use ::dem::world::World;
use clap::{Args as ClapArgs, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// `tribospread dem ...`
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: DemCommand,
}

#[derive(Subcommand, Debug)]
enum DemCommand {
    /// Run a DEM scenario file (TOML); see docs/dem.md for its keys.
    #[command(
        after_help = "Examples:\n  tribospread dem run data/scenarios/settle.toml --out settle-out\n  tribospread dem run bench/dem/peer_10k.toml --threads 1 --json\n  tribospread dem run data/scenarios/settle.toml --resume settle-out/checkpoint.bin"
    )]
    Run(RunArgs),
    /// Write a scenario as a LAMMPS (pair_style granular) or LIGGGHTS (pair_style gran) input
    /// deck with its particle file and a launcher for MPI; what the engine cannot express is
    /// refused, never dropped.
    #[command(
        after_help = "Examples:\n  tribospread dem export data/scenarios/settle.toml --engine lammps --out settle-lammps\n  bash settle-lammps/run.sh 2     # LAMMPS on 2 MPI ranks; writes final.data\n  tribospread dem export data/scenarios/settle.toml --engine liggghts --out settle-liggghts\n  bash settle-liggghts/run.sh 2   # LIGGGHTS on 2 MPI ranks; writes dump.final\n\nThe deck runs the scenario's steps and time step. The LAMMPS deck writes final.data (LAMMPS\nwrite_data), which `tribospread` reads like its own particles.data; the LIGGGHTS deck writes\ndump.final (a dump custom text snapshot: id type radius mass x y z vx vy vz omegax omegay omegaz)."
    )]
    Export(ExportArgs),
}

#[derive(ClapArgs, Debug)]
struct ExportArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Target engine: `lammps` or `liggghts`.
    #[arg(long, default_value = "lammps")]
    engine: String,
    /// Output folder for in.tribospread, particles.data and run.sh (created if missing).
    #[arg(long, default_value = "dem-lammps")]
    out: PathBuf,
    /// Particle dump interval in steps (default: the scenario's VTK interval; 0 = none).
    #[arg(long)]
    dump_every: Option<u64>,
}

#[derive(ClapArgs, Debug)]
struct RunArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Output folder (created if missing).
    #[arg(long, default_value = "dem-out")]
    out: PathBuf,
    /// Worker threads (results are bit-identical for any count); default: all cores.
    #[arg(long)]
    threads: Option<usize>,
    /// Continue from a checkpoint written by an earlier run of the same scenario.
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Print a JSON summary on stdout instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `dem` subcommands.
pub fn run(args: Args) -> CliResult {
    match args.command {
        DemCommand::Run(a) => run_scenario(a),
        DemCommand::Export(a) => export(a),
    }
}

fn export(a: ExportArgs) -> CliResult {
    if a.engine != "lammps" && a.engine != "liggghts" {
        return Err(CliError::input(format!(
            "--engine {}: only `lammps` and `liggghts` can be written",
            a.engine
        )));
    }
    let scenario = ::dem::scenario::load_with(&a.scenario, super::charge_json::resolve_from_json)
        .map_err(CliError::input)?;
    let opt = ::dem::export::DeckOptions {
        steps: scenario.steps,
        dump_every: a.dump_every.unwrap_or(scenario.vtk_every),
        thermo_every: scenario.csv_every.max(1),
    };
    let (input, data, run_sh, bodies) = if a.engine == "liggghts" {
        let d = ::dem::export_liggghts::liggghts_deck(&scenario.world, opt)
            .map_err(|e| CliError::input(format!("{}: {e}", a.scenario.display())))?;
        (d.input, d.data, d.run_sh, None)
    } else {
        let d = ::dem::export::lammps_deck(&scenario.world, opt)
            .map_err(|e| CliError::input(format!("{}: {e}", a.scenario.display())))?;
        (d.input, d.data, d.run_sh, d.bodies)
    };
    std::fs::create_dir_all(&a.out).map_err(|e| CliError::io(a.out.display(), e))?;
    let mut files = vec![
        ("in.tribospread", &input),
        ("particles.data", &data),
        ("run.sh", &run_sh),
    ];
    if let Some(b) = &bodies {
        files.push((::dem::export::BODIES_FILE, b));
    }
    for (name, text) in &files {
        let p = a.out.join(name);
        std::fs::write(&p, text).map_err(|e| CliError::io(p.display(), e))?;
    }
    let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
    println!(
        "wrote {} ({}): {} particles, {} steps of {:.4e} s; run it with `bash {}/run.sh [ranks]`",
        a.out.display(),
        names.join(", "),
        scenario.world.spheres.len(),
        scenario.steps,
        scenario.world.dt,
        a.out.display()
    );
    Ok(0)
}

fn run_scenario(a: RunArgs) -> CliResult {
    let threads = match a.threads {
        Some(0) => return Err(CliError::input("--threads must be >= 1")),
        Some(n) => n,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::input(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| run_in_pool(&a, threads))
}

fn run_in_pool(a: &RunArgs, threads: usize) -> CliResult {
    let scenario = ::dem::scenario::load_with(&a.scenario, super::charge_json::resolve_from_json)
        .map_err(CliError::input)?;
    let mut world = match &a.resume {
        Some(p) => {
            let w = ::dem::checkpoint::load(p).map_err(CliError::input)?;
            if w.spheres.len() != scenario.world.spheres.len() {
                return Err(CliError::input(format!(
                    "{}: the checkpoint holds {} particles, the scenario {} has {}",
                    p.display(),
                    w.spheres.len(),
                    a.scenario.display(),
                    scenario.world.spheres.len()
                )));
            }
            w
        }
        None => scenario.world,
    };
    let total = scenario.steps;
    if world.step >= total {
        return Err(CliError::input(format!(
            "the checkpoint is at step {}, the scenario runs {} steps: nothing left to do",
            world.step, total
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| CliError::io(a.out.display(), e))?;
    let frames_dir = a.out.join("frames");
    std::fs::create_dir_all(&frames_dir).map_err(|e| CliError::io(frames_dir.display(), e))?;
    let resumed = a.resume.is_some();
    let mut csv =
        CsvSeries::with_columns(&a.out.join("series.csv"), resumed, &scenario.csv_columns)
            .map_err(CliError::input)?;
    let mut vtk = if resumed {
        VtkSeries::resume(&frames_dir, "particles")
    } else {
        VtkSeries::new(&frames_dir, "particles")
    };
    let ckpt_path = a.out.join("checkpoint.bin");
    let mut pair_forces = match scenario.pair_forces_every {
        0 => None,
        _ => Some(
            PairForceCsv::create(&a.out.join("pair_forces.csv"), resumed)
                .map_err(CliError::input)?,
        ),
    };
    let mut pair_vtk = scenario.pair_forces_vtk.then(|| {
        if resumed {
            VtkSeries::resume(&frames_dir, "pair_forces")
        } else {
            VtkSeries::new(&frames_dir, "pair_forces")
        }
    });
    // the pair-force outputs of the current state (CSV rows, and a VTK frame when asked)
    let mut write_pairs = |w: &World, pf: &mut PairForceCsv| -> CliResult {
        pf.write(w).map_err(CliError::input)?;
        if let Some(v) = pair_vtk.as_mut() {
            v.write_with(w, write_pair_force_vtp)
                .map_err(CliError::input)?;
        }
        Ok(0)
    };

    let bar = if std::io::stderr().is_terminal() && !a.json {
        let pb = indicatif::ProgressBar::new(total);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps  {msg}  eta {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb.set_position(world.step);
        Some(pb)
    } else {
        None
    };
    if !resumed {
        csv.write(&world).map_err(CliError::input)?;
        if let Some(pf) = pair_forces.as_mut() {
            write_pairs(&world, pf)?;
        }
    }
    let start_step = world.step;
    let t0 = std::time::Instant::now();
    let mut failure: Option<String> = None;
    while world.step < total {
        if let Err(e) = world.step() {
            let p = a.out.join("failed_checkpoint.bin");
            let saved = ::dem::checkpoint::save(&world, &p)
                .map(|_| format!("state written to {}", p.display()));
            failure = Some(format!(
                "{e}; {}",
                saved.unwrap_or_else(|e| format!("could not write a checkpoint: {e}"))
            ));
            break;
        }
        let s = world.step;
        if scenario.csv_every > 0 && s % scenario.csv_every == 0 {
            csv.write(&world).map_err(CliError::input)?;
        }
        if scenario.vtk_every > 0 && s % scenario.vtk_every == 0 {
            vtk.write(&world).map_err(CliError::input)?;
        }
        if let Some(pf) = pair_forces.as_mut() {
            if s % scenario.pair_forces_every == 0 {
                write_pairs(&world, pf)?;
            }
        }
        if scenario.checkpoint_every > 0 && s % scenario.checkpoint_every == 0 {
            ::dem::checkpoint::save(&world, &ckpt_path).map_err(CliError::input)?;
        }
        if let Some(pb) = &bar {
            if s % 50 == 0 || s == total {
                pb.set_position(s);
                pb.set_message(format!(
                    "t = {:.3e} s  Z = {:.2}",
                    world.time,
                    world.coordination()
                ));
            }
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    csv.flush().map_err(CliError::input)?;
    if let Some(msg) = failure {
        return Err(CliError::input(msg));
    }
    if scenario.csv_every == 0 || total % scenario.csv_every != 0 {
        csv.write(&world).map_err(CliError::input)?;
        csv.flush().map_err(CliError::input)?;
    }
    vtk.write(&world).map_err(CliError::input)?;
    if let Some(pf) = pair_forces.as_mut() {
        if total % scenario.pair_forces_every != 0 {
            write_pairs(&world, pf)?;
        }
        pf.flush().map_err(CliError::input)?;
    }
    if scenario.data_file {
        let d = ::dem::lammps_data::from_world(&world);
        ::dem::lammps_data::write(&a.out.join("particles.data"), d.lo, d.hi, &d.atoms)
            .map_err(CliError::input)?;
    }
    ::dem::checkpoint::save(&world, &ckpt_path).map_err(CliError::input)?;
    let summary = summary_json(&world, world.step - start_step, wall, threads, &a.out);
    std::fs::write(
        a.out.join("summary.json"),
        serde_json::to_string_pretty(&summary).unwrap_or_default(),
    )
    .map_err(|e| CliError::io(a.out.join("summary.json").display(), e))?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).unwrap_or_default()
        );
    } else {
        print_text(&world, &summary, &a.out);
    }
    Ok(0)
}

fn summary_json(
    w: &World,
    steps_run: u64,
    wall: f64,
    threads: usize,
    out: &Path,
) -> serde_json::Value {
    let n = w.spheres.len();
    let t = &w.times;
    // bodies: plain spheres and clumps (translation of the centre of mass, rotation by L)
    let (ke, ke_rot) = w.kinetic_energy();
    serde_json::json!({
        "steps": w.step,
        "steps_this_run": steps_run,
        "simulated_time_s": w.time,
        "dt_s": w.dt,
        "particles": n,
        "threads": threads,
        "wall_time_s": wall,
        "particle_steps_per_s": if wall > 0.0 { n as f64 * steps_run as f64 / wall } else { 0.0 },
        "bodies": w.body_count(),
        "clumps": w.clumps.len(),
        "mean_coordination": w.coordination(),
        "mean_coordination_per_body": w.body_coordination(),
        "contacts": w.stats.contacts,
        "wall_contacts": w.stats.wall_contacts,
        "kinetic_energy_J": ke,
        "rotational_energy_J": ke_rot,
        "max_overlap_ratio": w.stats.max_overlap_ratio,
        "neighbor_builds": w.nlist.builds,
        "neighbor_pairs": w.nlist.len(),
        "stage_time_s": {
            "integrate": t.integrate,
            "neighbor": t.neighbor,
            "contact": t.pairs + t.walls,
            "pairs": t.pairs,
            "walls": t.walls,
            "field": w.field.as_ref().map(|f| f.time_s).unwrap_or(0.0),
            "charge": w.charge.as_ref().map(|c| c.time_s).unwrap_or(0.0),
        },
        "field": w.field.as_ref().map(|f| serde_json::json!({
            "method": f.spec.method,
            "cutoff_m": f.cutoff_m,
            "update_every": f.spec.update_every,
            "evaluations": f.updates,
            "near_conductor_pairs_last_step": f.spec.conductors.map(|_| f.near_pairs),
            "dipole_charge_pairs_last_evaluation": f.spec.conductors.map(|_| f.dipole_pairs),
        })),
        "charge": w.charge.as_ref().map(|c| serde_json::json!({
            "total_charge_C": w.spheres.charge.iter().sum::<f64>(),
            "to_ground_C": c.to_ground_c,
            "to_walls_C": c.to_walls_c,
            "to_gas_C": c.to_gas_c,
            "relaxation_solver": if c.pairwise(w.dt) { "pairwise" } else { "network" },
            "relaxation_iterations": c.iterations,
            "relaxation_solves": c.solves,
        })),
        "cohesion_scaling": cohesion_scaling_json(w),
        "out_dir": out.display().to_string(),
    })
}

/// The law that scales the DMT surface energy for the softened modulus and its factor per
/// material pair with a surface energy (`dem::contact::dmt::CohesionScaling`).
fn cohesion_scaling_json(w: &World) -> serde_json::Value {
    let nm = w.materials.len() as u16;
    let mut pairs = Vec::new();
    for a in 0..nm {
        for b in a..nm {
            let c = w.coeffs(a, b);
            if c.props.surface_energy > 0.0 {
                pairs.push(serde_json::json!({
                    "pair": format!("{} – {}", w.materials[a as usize].name, w.materials[b as usize].name),
                    "surface_energy_J_m2": c.props.surface_energy,
                    "surface_energy_simulated_J_m2": c.surface_energy,
                    "factor": c.surface_energy / c.props.surface_energy,
                }));
            }
        }
    }
    serde_json::json!({ "law": w.model.cohesion_scaling.name(), "pairs": pairs })
}

fn print_text(w: &World, s: &serde_json::Value, out: &Path) {
    let g = |k: &str| s.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
    println!("steps                 {}", w.step);
    println!("simulated time        {:.6e} s (dt {:.4e} s)", w.time, w.dt);
    println!("particles             {}", w.spheres.len());
    if !w.clumps.is_empty() {
        println!(
            "bodies                {} ({} clumps)",
            w.body_count(),
            w.clumps.len()
        );
    }
    println!("wall time             {:.3} s", g("wall_time_s"));
    println!("particle-steps/s      {:.4e}", g("particle_steps_per_s"));
    println!("mean coordination     {:.4}", w.coordination());
    if !w.clumps.is_empty() {
        println!(
            "  per body            {:.4}",
            g("mean_coordination_per_body")
        );
    }
    println!(
        "kinetic energy        {:.6e} J (rotational {:.6e} J)",
        g("kinetic_energy_J"),
        g("rotational_energy_J")
    );
    if let Some(pairs) = s["cohesion_scaling"]["pairs"].as_array() {
        for p in pairs {
            println!(
                "cohesion scaling      {} ({}): gamma {:.4e} -> {:.4e} J/m2 (factor {:.4})",
                s["cohesion_scaling"]["law"].as_str().unwrap_or(""),
                p["pair"].as_str().unwrap_or(""),
                p["surface_energy_J_m2"].as_f64().unwrap_or(f64::NAN),
                p["surface_energy_simulated_J_m2"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                p["factor"].as_f64().unwrap_or(f64::NAN)
            );
        }
    }
    println!("output                {}/ (series.csv, frames/particles.pvd, checkpoint.bin, summary.json)", out.display());
}
