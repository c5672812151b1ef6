//! Charged particles beside a moving grounded blade: a small pile of held charge (no charging,
//! no relaxation) pushed by a blade over a grounded plate, with the field stage's terms
//! switched one at a time. Prints the largest particle speed of the run and where it was, or
//! the overlap guard's stop.
//!
//! `cargo run --release -p dem --example blade_charge -- [VARIANT] [Q_PER_M] [SEED]`
//! VARIANT: `nocharge`, `all` (plate and blade images, update_every 50, eq 10 at the plate),
//! `noblade` (image_blade = ""), `every1` (update_every = 1), `noeq10` (α = β = δ = 0),
//! `noplate` (no images at all), `cut2` (cutoff 2 diameters); `clumps` (PREP multi-sphere
//! clumps, every member its own random sign) or `clumps1` (one sign per clump) first, then
//! switches joined by `+`: e.g. `clumps+noblade`, `clumps+nocharge`.

use dem::field::FieldSpec;
use dem::laws::electrostatic::FengHays;
use dem::powder::Powder;
use dem::prelude::*;
use dem::rigid::quat::Quat;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let variant = args.get(1).cloned().unwrap_or_else(|| "all".into());
    let qm: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3e-4);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let (width, gap, vb) = (0.5e-3, 300e-6, 0.05);
    let (x_rear0, thick) = (0.5e-3, 0.5e-3);
    let x_front0 = x_rear0 + thick;
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0, 0.0, -1e-3],
        hi: [6e-3, width, 4e-3],
        periodic: [false, true, false],
    });
    let p = b.material(Material::new("SUS304", 7970.0, 193e9, 0.265).softened(5e6));
    let steel = b.material(Material::new("steel", 8060.0, 203e9, 0.275).softened(5e6));
    b.default_pair(PairProps {
        restitution: 0.25,
        sliding_friction: 0.23,
        rolling_friction: 0.12,
        surface_energy: 0.0,
    });
    b.gravity([0.0, 0.0, -9.81]);
    // a loose lattice of 300 spheres, diameters 40-60 um, in front of the blade
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    // clumps: the PREP shape classes (multi-sphere clumps), every member charged with its own
    // random sign (`clumps`, as dem::charge::set_initial_charge does) or one sign per clump
    // (`clumps1`)
    let clumps = variant.starts_with("clumps");
    let same_sign = variant.starts_with("clumps1");
    let templates = if clumps {
        let lib = Powder::preset("prep")
            .and_then(|p| p.shape_library().map_err(|e| e.to_string()))
            .unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(2)
            });
        Some(lib.templates())
    } else {
        None
    };
    let pitch = 70e-6;
    let (nx, ny) = (10, 7);
    let mut id = 0u64;
    'fill: for kz in 0.. {
        for ky in 0..ny {
            for kx in 0..nx {
                if id == 300 {
                    break 'fill;
                }
                let r = 0.5 * (40e-6 + 20e-6 * rnd());
                let x = [
                    x_front0 + 40e-6 + kx as f64 * pitch,
                    35e-6 + ky as f64 * pitch,
                    40e-6 + kz as f64 * pitch,
                ];
                if let Some(t) = &templates {
                    let k = ((rnd() * t.len() as f64) as usize).min(t.len() - 1);
                    let axis = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
                    let q = Quat::from_axis_angle(axis, 6.283 * rnd());
                    b.clump(p, x, q, &t[k].scaled_to_diameter(1.6 * r));
                } else {
                    b.sphere_full(id, p, x, [0.0; 3], [0.0; 3], r, 7970.0);
                }
                id += 1;
            }
        }
    }
    b.wall(Wall::plane("plate", [0.0; 3], [0.0, 0.0, 1.0], steel));
    b.wall(Wall::blade(
        "blade",
        [x_rear0, -1e-3, 0.0],
        [x_front0, width + 1e-3, 3e-3],
        [0.0; 3],
        steel,
    ));
    let mut w = b.build().unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let charged = !variant.contains("nocharge");
    if charged {
        let nb = w
            .spheres
            .body
            .iter()
            .map(|&b| b as usize + 1)
            .max()
            .unwrap_or(0);
        let body_sign: Vec<f64> = (0..nb)
            .map(|_| if rnd() < 0.5 { -1.0 } else { 1.0 })
            .collect();
        for i in 0..w.spheres.len() {
            let sign = if same_sign {
                body_sign[w.spheres.body[i] as usize]
            } else if rnd() < 0.5 {
                -1.0
            } else {
                1.0
            };
            w.spheres.charge[i] = sign * qm * w.spheres.mass[i];
        }
    }
    let mut spec = FieldSpec {
        image_plane: Some("plate".into()),
        image_blade: Some(String::new()),
        ..FieldSpec::default()
    };
    // switches, combinable: e.g. `clumps+noblade`
    let has = |k: &str| variant.split('+').any(|v| v == k);
    if has("every1") {
        spec.update_every = 1;
    }
    if has("noeq10") {
        spec.feng_hays = FengHays {
            alpha: 0.0,
            beta: 0.0,
            delta: 0.0,
        };
    }
    if has("noplate") {
        spec.image_plane = Some(String::new());
    }
    if has("cut2") {
        spec.cutoff_diameters = 2.0;
    }
    if charged {
        w.enable_field(spec.clone()).expect("field");
    }
    let dt = w.dt;
    // settle 10 ms with the gate closed
    let settle = (0.01 / dt) as u64;
    for _ in 0..settle {
        if let Err(e) = w.step() {
            println!("{variant}: stopped while settling: {e}");
            return;
        }
    }
    // open the gap, move the blade, blade images on (unless switched off)
    let t_s = w.time;
    if let dem::walls::WallShape::Blade(bl) = &mut w.walls[1].shape {
        bl.lo = [x_rear0 - vb * t_s, -1e-3, gap];
        bl.hi = [x_front0 - vb * t_s, width + 1e-3, 3e-3];
        bl.velocity = [vb, 0.0, 0.0];
    }
    if charged {
        let mut s2 = spec.clone();
        if !(has("noblade") || has("noplate")) {
            s2.image_blade = Some("blade".into());
        }
        w.enable_field(s2).expect("field");
    }
    let steps = (0.02 / dt) as u64;
    let (mut vmax, mut at, mut t_at) = (0.0f64, [0.0; 3], 0.0);
    let mut ke_max = 0.0f64;
    for _ in 0..steps {
        if let Err(e) = w.step() {
            println!(
                "{variant}: q/m {qm:e} C/kg: overlap guard at t = {:.2} ms after the start: {e}; max speed before {vmax:.3} m/s",
                (w.time - t_s) * 1e3
            );
            return;
        }
        let s = &w.spheres;
        let mut ke = 0.0;
        for i in 0..s.len() {
            let v2 = s.v[i][0] * s.v[i][0] + s.v[i][1] * s.v[i][1] + s.v[i][2] * s.v[i][2];
            ke += 0.5 * s.mass[i] * v2;
            if v2.sqrt() > vmax {
                vmax = v2.sqrt();
                at = s.x[i];
                t_at = w.time - t_s;
            }
        }
        ke_max = ke_max.max(ke);
    }
    let front = x_front0 + vb * (w.time - t_s);
    println!(
        "{variant}: q/m {qm:e} C/kg: max speed {vmax:.4} m/s at t = {:.2} ms, x = {:.1} um, z = {:.1} um (blade front now at {:.1} um), max kinetic energy {ke_max:.3e} J, no guard stop",
        t_at * 1e3,
        at[0] * 1e6,
        at[2] * 1e6,
        front * 1e6
    );
}
