//! A cohesive heap under softening: the angle-of-repose heap of `tests/heap/mod.rs` (spheres,
//! sizes 60–100 µm, μ_s = 0.5, μ_r = 0.05, e = 0.3) with DMT cohesion at the GA surface energy,
//! poured at several softened moduli with the surface-energy scaling on (Washino's
//! γ_sim = γ (E*_sim/E*)^(2/5)), on with the physical pull-off in the Coulomb and rolling limits
//! (`washino_limits`), and off. With the scaling the angles should agree across the moduli
//! within the seed scatter; without it the softer heaps stand steeper. The non-cohesive heap at
//! 5 MPa gives the angle that cohesion adds to. Prints a Markdown table: per modulus and scaling,
//! the area, two-flank and summit angles, mean ± sample sd over the seeds, and the wall time.
//!
//! `--physical N` adds the heap at the physical modulus (193 GPa, where the scaling is 1) for the
//! first N seeds: the reference the softened heaps stand for (≈ 200× the steps of 5 MPa).
//!
//! `cargo run --release -p dem --example cohesion_heap -- [--bodies 800] [--seeds 11,12,13]
//! [--e-sim 5e6,2e7,5e7,2e8] [--scalings washino,washino_limits,off] [--surface-energy 0.013]
//! [--physical 1]` (`bash bench/cohesion_heap.sh`).

#[path = "../tests/heap/mod.rs"]
mod heap;

use dem::contact::dmt::CohesionScaling;
use heap::{heap_with, Heap, HeapSpec};

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}

fn list<T: std::str::FromStr>(flag: &str, v: &str) -> Vec<T> {
    let out: Vec<T> = v
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .unwrap_or_else(|_| fail(&format!("{flag} `{v}`: `{s}` is not a number")))
        })
        .collect();
    if out.is_empty() {
        fail(&format!("{flag}: an empty list"));
    }
    out
}

fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let sd = if x.len() > 1 {
        (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

fn main() {
    let mut bodies = 800usize;
    let mut seeds: Vec<u64> = vec![11, 12, 13];
    let mut moduli: Vec<f64> = vec![5e6, 2e7, 5e7, 2e8];
    let mut gamma = 0.013;
    let mut physical = 0usize;
    let mut scalings = vec![
        CohesionScaling::Washino,
        CohesionScaling::WashinoLimits,
        CohesionScaling::Off,
    ];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| fail(&format!("{a} needs a value")))
        };
        match a.as_str() {
            "--bodies" => {
                let v = value();
                bodies = v
                    .parse()
                    .ok()
                    .filter(|&n| n >= 100)
                    .unwrap_or_else(|| fail(&format!("--bodies `{v}`: a whole number ≥ 100")));
            }
            "--seeds" => seeds = list("--seeds", &value()),
            "--scalings" => {
                scalings = value()
                    .split(',')
                    .map(|k| {
                        CohesionScaling::parse(k.trim())
                            .unwrap_or_else(|e| fail(&format!("--scalings: {e}")))
                    })
                    .collect()
            }
            "--e-sim" => {
                moduli = list("--e-sim", &value());
                if moduli.iter().any(|&e| !(e.is_finite() && e > 0.0)) {
                    fail("--e-sim: every modulus must be positive (Pa)");
                }
            }
            "--surface-energy" => {
                let v = value();
                gamma = v
                    .parse()
                    .ok()
                    .filter(|g: &f64| g.is_finite() && *g > 0.0)
                    .unwrap_or_else(|| fail(&format!("--surface-energy `{v}`: a positive J/m²")));
            }
            "--physical" => {
                let v = value();
                physical = v
                    .parse()
                    .unwrap_or_else(|_| fail(&format!("--physical `{v}`: a number of seeds")));
            }
            other => fail(&format!(
                "unknown argument `{other}` (--bodies N, --seeds A,B, --e-sim E1,E2, --scalings S1,S2, --surface-energy G, --physical N)"
            )),
        }
    }
    let physical_e_star = {
        let e = 193e9;
        let nu: f64 = 0.265;
        e / (2.0 * (1.0 - nu * nu))
    };
    println!(
        "| E_sim (Pa) | scaling | γ_sim (J/m²) | area angle (°) | two-flank regression (°) | summit angle (°) | bodies on the table | steps | wall time per heap (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let all = seeds.len();
    let mut rows: Vec<(f64, Option<CohesionScaling>, usize)> = vec![(5e6, None, all)];
    for &e in &moduli {
        for &s in &scalings {
            rows.push((e, Some(s), all));
        }
    }
    if physical > 0 {
        rows.push((193e9, Some(CohesionScaling::Washino), physical.min(all)));
    }
    for (e_sim, scaling, n_seeds) in rows {
        let heaps: Vec<Heap> = seeds[..n_seeds]
            .iter()
            .map(|&seed| {
                let mut spec = HeapSpec::new(true, bodies, seed);
                spec.e_sim = e_sim;
                if let Some(s) = scaling {
                    spec.surface_energy = gamma;
                    spec.cohesion_scaling = s;
                }
                heap_with(&spec)
            })
            .collect();
        let stat = |f: &dyn Fn(&Heap) -> f64| {
            let v: Vec<f64> = heaps.iter().map(f).collect();
            let (m, sd) = mean_sd(&v);
            format!("{m:.1} ± {sd:.1}")
        };
        let e_star_sim = e_sim / (2.0 * (1.0 - 0.265f64 * 0.265));
        let (label, g) = match scaling {
            None => ("no cohesion".to_string(), 0.0),
            Some(_) if e_sim >= 193e9 => ("physical modulus".to_string(), gamma),
            Some(s) => (
                s.name().to_string(),
                gamma * s.factor(e_star_sim, physical_e_star),
            ),
        };
        let on_table: Vec<String> = heaps
            .iter()
            .map(|h| h.bodies_on_table.to_string())
            .collect();
        let steps = heaps.iter().map(|h| h.steps).max().unwrap_or(0);
        let wall = heaps.iter().map(|h| h.wall_s).sum::<f64>() / heaps.len() as f64;
        println!(
            "| {e_sim:.3e} | {label} | {g:.3e} | {} | {} | {} | {} | {steps} | {wall:.0} |",
            stat(&|h| h.angle_from_area_deg),
            stat(&|h| h.angle_two_flank_deg),
            stat(&|h| h.angle_from_height_deg),
            on_table.join(", "),
        );
    }
}
