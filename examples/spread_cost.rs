//! The cost of the paper's whole spreading experiment (20 g of powder) as a DEM run, and its
//! wall time projected for engines at measured per-core rates: docs/spreading.md, "The whole
//! experiment on a cluster".
//!
//! ```text
//! cargo run --release --example spread_cost -- --rate tribospread=3.48e6 --rate lammps=1.87e6 \
//!     [--bytes tribospread=2200] [--threads-speedup 1.39] [--efficiency 0.8] [--travel-m 0.1] \
//!     [--mass-kg 0.02]
//! ```
//!
//! `--bytes ENGINE=B`: peak memory per sphere (bytes; measured on the peer bed), for the memory
//! the whole experiment needs.
//!
//! `--rate ENGINE=R`: particle-steps per second per core of that engine (measured on the peer
//! bed). Per powder preset (GA, PREP): bodies and spheres of 20 g (the number distribution of the
//! preset's size distribution above the full scale's smallest diameter, its clumps' member
//! spheres counted), the time step (0.2 × the Rayleigh time of the smallest sphere) at the full
//! scale's softened modulus and at the physical one, the steps of settling, the blade's travel
//! at 50 mm/s and the relax, and the particle-steps; then the wall time on N cores at the
//! parallel efficiency `--efficiency` (assumed), and on one machine with this engine's measured
//! two-thread speed-up.

use dem::material::rayleigh_time;
use tribospread::spread::config::Scale;
use tribospread::spread::{powder, SpreadSpec};

fn fail(msg: &str) -> ! {
    eprintln!("spread_cost: {msg}");
    std::process::exit(2);
}

fn number(flag: &str, v: Option<&String>) -> f64 {
    let v = v.unwrap_or_else(|| fail(&format!("{flag} needs a value")));
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => x,
        _ => fail(&format!("{flag}: '{v}' is not a positive number")),
    }
}

/// Seconds as the largest sensible unit.
fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 3.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s < 730.0 * 86400.0 {
        format!("{:.0} d", s / 86400.0)
    } else {
        format!("{:.0} years", s / (365.25 * 86400.0))
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut rates: Vec<(String, f64)> = Vec::new();
    let mut bytes: Vec<(String, f64)> = Vec::new();
    let (mut speedup, mut eff, mut travel, mut mass) = (1.0, 0.8, 0.1, 0.02);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--rate" => {
                let v = it
                    .next()
                    .unwrap_or_else(|| fail("--rate needs ENGINE=RATE"));
                let (name, r) = v
                    .split_once('=')
                    .unwrap_or_else(|| fail(&format!("--rate: '{v}' is not ENGINE=RATE")));
                rates.push((name.to_string(), number("--rate", Some(&r.to_string()))));
            }
            "--bytes" => {
                let v = it
                    .next()
                    .unwrap_or_else(|| fail("--bytes needs ENGINE=BYTES_PER_SPHERE"));
                let (name, b) = v.split_once('=').unwrap_or_else(|| {
                    fail(&format!("--bytes: '{v}' is not ENGINE=BYTES_PER_SPHERE"))
                });
                bytes.push((name.to_string(), number("--bytes", Some(&b.to_string()))));
            }
            "--threads-speedup" => speedup = number(a, it.next()),
            "--efficiency" => {
                eff = number(a, it.next());
                if eff > 1.0 {
                    fail("--efficiency: at most 1");
                }
            }
            "--travel-m" => travel = number(a, it.next()),
            "--mass-kg" => mass = number(a, it.next()),
            other => fail(&format!("unknown option '{other}'")),
        }
    }
    if rates.is_empty() {
        fail("give at least one --rate ENGINE=PARTICLE_STEPS_PER_CORE_S");
    }
    let full = Scale::Full.geometry();
    let d_cut = full.min_diameter_m.unwrap_or(25e-6);
    let e_full = full.sim_youngs_modulus_pa.unwrap_or(50e6);
    let settle = full.settle_time_s.unwrap_or(0.06);
    let speed = SpreadSpec::default().process.blade_speed_m_s;
    // the relax phase as long as the settling (the engine's own is shorter)
    let sim_time = settle + travel / speed + settle;

    println!(
        "Assumed: {:.0} g of powder, a blade travel of {:.0} mm at {:.0} mm/s (the paper gives neither the travel nor the bed width), settling and relaxing {:.0} ms each: {:.2} s of simulated time; parallel efficiency {eff} on every core count (assumed).\n",
        mass * 1e3,
        travel * 1e3,
        speed * 1e3,
        settle * 1e3,
        sim_time
    );
    println!("| powder | smallest sphere | bodies in 20 g | spheres | modulus | time step | steps | particle-steps |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut rows: Vec<(String, f64, f64)> = Vec::new();
    for name in ["ga", "prep"] {
        let spec = SpreadSpec::preset(name).unwrap_or_else(|e| fail(&e.to_string()));
        let p = &spec.powder;
        let sh = powder::shapes(&p.shape, p.elongated_fraction).unwrap_or_else(|e| fail(&e));
        // clump members are smaller than their body: the member scale of the preset's
        // templates sets the smallest sphere (unit-diameter templates)
        let r_member = sh
            .templates
            .iter()
            .flat_map(|t| t.spheres.iter().map(|s| s.radius))
            .fold(f64::INFINITY, f64::min)
            .min(0.5);
        let members: f64 = sh
            .weights
            .iter()
            .zip(&sh.templates)
            .map(|(w, t)| w * t.spheres.len() as f64)
            .sum();
        let psd = dem::powder::Powder::preset(name)
            .unwrap_or_else(|e| fail(&e))
            .size;
        // the preset's distribution from its own smallest diameter or the full scale's cut,
        // whichever is larger
        let (lo, _) = psd.range();
        {
            let d_min = lo.max(d_cut);
            // the mean body volume by number above d_min, from a seeded sample
            let (d, _) =
                powder::sample_diameters(name, 200_000, d_min, 1).unwrap_or_else(|e| fail(&e));
            let v_mean = d
                .iter()
                .map(|d| std::f64::consts::PI / 6.0 * d * d * d)
                .sum::<f64>()
                / d.len() as f64;
            let bodies = mass / (p.density_kg_m3 * v_mean);
            let spheres = bodies * members;
            let d_small = d.iter().cloned().fold(f64::INFINITY, f64::min);
            let r_small = d_small * r_member;
            for (mod_label, e) in [
                (format!("{:.0} MPa (full scale)", e_full / 1e6), e_full),
                (
                    format!("{:.0} GPa (physical)", p.youngs_modulus_pa / 1e9),
                    p.youngs_modulus_pa,
                ),
            ] {
                let dt = 0.2 * rayleigh_time(r_small, p.density_kg_m3, e, p.poisson);
                let steps = (sim_time / dt).ceil();
                let ps = spheres * steps;
                println!(
                    "| {} | {:.1} µm body, {:.1} µm member | {:.2e} | {:.2e} | {mod_label} | {:.2e} s | {:.2e} | {:.2e} |",
                    name.to_uppercase(),
                    d_small * 1e6,
                    2.0 * r_small * 1e6,
                    bodies,
                    spheres,
                    dt,
                    steps,
                    ps
                );
                rows.push((
                    format!("{} at {mod_label}", name.to_uppercase()),
                    ps,
                    spheres,
                ));
            }
        }
    }
    let cores = [1.0, 16.0, 128.0, 1024.0];
    println!(
        "\nProjected wall time = particle-steps / (rate per core × cores × efficiency); the first column is one core, the last is this engine on one machine with two threads (measured speed-up {speedup:.2}); memory for all the spheres at the measured bytes per sphere:\n"
    );
    let mut head = "| run | engine |".to_string();
    let mut rule = "|---|---|".to_string();
    for c in cores {
        head += &format!(" {c:.0} cores |");
        rule += "---|";
    }
    println!("{head} one machine, 2 threads | memory |\n{rule}---|---|");
    for (run, ps, spheres) in &rows {
        for (engine, r) in &rates {
            let mut line = format!("| {run} | {engine} |");
            for c in cores {
                let e = if c == 1.0 { 1.0 } else { eff };
                if c > 1.0 && engine == "tribospread" {
                    // one run does not go over MPI
                    line += " |";
                } else {
                    line += &format!(" {} |", duration(ps / (r * c * e)));
                }
            }
            if engine == "tribospread" {
                line += &format!(" {} |", duration(ps / (r * speedup)));
            } else {
                line += " |";
            }
            match bytes.iter().find(|(e, _)| e == engine) {
                Some((_, b)) => line += &format!(" {:.0} GB |", spheres * b / 1e9),
                None => line += " |",
            }
            println!("{line}");
        }
    }
}
