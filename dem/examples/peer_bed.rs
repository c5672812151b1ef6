//! The peer benchmark case (../shared/bench/dem-peer/) run directly through the library:
//! `cargo run --release -p dem --example peer_bed -- [STEPS] [DATA]`.
//! Prints particle-steps per second, the mean coordination number and the kinetic energy.

use dem::prelude::*;
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3000);
    let data = args.get(2).cloned().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shared/bench/dem-peer/settled_bed_10k.data"
        )
        .into()
    });
    let bed = dem::lammps_data::read(Path::new(&data)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let (e, nu, rho, rmin) = (193e6, 0.265, 7970.0, 12.5e-6);
    let e_star = e / (2.0 * (1.0 - nu * nu));
    let k_roll = 2.0 * e_star * 0.01 * rmin;
    let m_min = rho * 4.0 / 3.0 * std::f64::consts::PI * rmin * rmin * rmin;
    let gamma_roll = (k_roll * m_min).sqrt();
    let mut b = WorldBuilder::new(Domain {
        lo: bed.lo,
        hi: bed.hi,
        periodic: [true, true, false],
    });
    let m = b.material(Material::new("SUS304", rho, 193e9, nu).softened(e));
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.4,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    });
    b.model(ContactModel {
        damping: DampingLaw::Tsuji,
        tangential_damping_ratio: 1.0,
        tangential: true,
        rolling: RollingLaw::Sds { k_roll, gamma_roll },
        twisting: true,
        cohesion: true,
        // in.steel_dense: the physical γ at the softened modulus
        cohesion_scaling: dem::contact::dmt::CohesionScaling::Off,
        ..ContactModel::default()
    });
    b.dt(Some(8.7276e-8))
        .skin(Some(18e-6))
        .gravity([0.0, 0.0, -9.81]);
    for a in &bed.atoms {
        b.sphere_full(a.id, m, a.x, a.v, a.omega, a.radius, a.density);
    }
    // LAMMPS 29Sep2021 `fix wall/gran granular dmt` uses E/(2(1-nu)) for the wall contact, not
    // the pair mixing E/(2(1-nu^2)); a floor material of E_w = E(1-nu^2)/(1-nu)^2 reproduces it.
    let wall_e = e * (1.0 - nu * nu) / ((1.0 - nu) * (1.0 - nu));
    let floor = b.material(Material::new("floor", rho, 193e9, nu).softened(wall_e));
    b.wall(Wall::plane(
        "floor",
        [0.0; 3],
        [0.0, 0.0, 1.0],
        if std::env::var("SAME_WALL").is_ok() {
            m
        } else {
            floor
        },
    ));
    let mut w = b.build().unwrap();
    let n = w.spheres.len();
    // optional: DUMP=dir writes per-particle forces at steps 0 and 100 (LAMMPS dump layout)
    let dump = std::env::var("DUMP").ok();
    let write_dump = |w: &World, dir: &str| {
        let mut rows: Vec<String> = (0..w.spheres.len())
            .map(|i| {
                let s = &w.spheres;
                format!(
                    "{} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e} {:.12e}",
                    s.id[i],
                    s.force[i][0],
                    s.force[i][1],
                    s.force[i][2],
                    s.torque[i][0],
                    s.torque[i][1],
                    s.torque[i][2],
                    s.v[i][0],
                    s.v[i][1],
                    s.v[i][2]
                )
            })
            .collect();
        rows.sort();
        std::fs::write(format!("{dir}/ours_{}.dump", w.step), rows.join("\n")).unwrap();
    };
    if let Some(d) = &dump {
        w.compute_forces();
        w.forces_valid = true;
        write_dump(&w, d);
    }
    let t0 = std::time::Instant::now();
    let dump_steps: Vec<u64> = std::env::var("DUMP_STEPS")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.parse().ok()).collect())
        .unwrap_or(vec![100]);
    w.run(steps, 1, |w| {
        if let Some(d) = &dump {
            if dump_steps.contains(&w.step) {
                write_dump(w, d);
            }
        }
        if w.step % 1000 != 0 {
            return;
        }
        eprintln!(
            "step {} KE {:.6e} J Z {:.4} builds {}",
            w.step,
            w.spheres.kinetic_energy(),
            w.coordination(),
            w.nlist.builds
        )
    })
    .unwrap();
    let el = t0.elapsed().as_secs_f64();
    println!(
        "particles={n} steps={steps} wall_s={el:.3} particle_steps_per_s={:.4e} mean_coordination={:.4} kinetic_energy_J={:.6e} pairs={} builds={}",
        n as f64 * steps as f64 / el,
        w.coordination(),
        w.spheres.kinetic_energy(),
        w.nlist.len(),
        w.nlist.builds
    );
    eprintln!(
        "stages: {:?} wall_contacts {} contacts {}",
        w.times, w.stats.wall_contacts, w.stats.contacts
    );
}
