//! The body-mass approximation of clumps, measured on a settled spreading pile: with
//! `[contact] clump_mass = "body"` the damping of a contact sees each clump member with its whole
//! body mass M (LIGGGHTS `fix multisphere`, EDEM), while the exact effective mass of a body for a
//! normal impulse at an off-centre contact (the engine's default) is
//! 1/m = 1/M + (r × n)ᵀ I⁻¹ (r × n). Over every particle–particle and particle–wall contact
//! of the pile after the settle phase, prints the ratio m*_body/m*_exact (≥ 1: the damping
//! coefficient η ∝ √m* is √ratio too large) and what it does to the restitution of such a contact
//! (the Hertz–dashpot impact with ĉ √ratio, `dem::contact::damping::restitution_of`).
//!
//! ```text
//! cargo run --release --example clump_mass -- PRESET [SEED]     (quick scale, settle only)
//! ```

use dem::contact::damping::{damping_constant, restitution_of};
use tribospread::spread::{self, SpreadSpec};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map(String::as_str).unwrap_or("ga");
    let seed: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut spec = match SpreadSpec::preset(name) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("clump_mass: {e}");
            std::process::exit(2);
        }
    };
    spec.seed = seed;
    let run = || -> Result<spread::run::RunState, String> {
        let pile = spread::run::insertion(&spec)?;
        let mut st = spread::run::set_up(&spec, pile, &spread::RunOptions::default())?;
        st.settle(&mut |_| {})?;
        Ok(st)
    };
    let st = match run() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("clump_mass: {e}");
            std::process::exit(2);
        }
    };
    let w = &st.world;
    let cm = w.contact_mass();
    let mut ratios: Vec<f64> = Vec::new();
    w.for_each_contact(|i, j, _, g| {
        let used = cm[i] * cm[j] / (cm[i] + cm[j]);
        let exact =
            1.0 / (w.inverse_contact_mass_along(i, g.n) + w.inverse_contact_mass_along(j, g.n));
        ratios.push(used / exact);
    });
    let n_pairs = ratios.len();
    w.for_each_wall_contact_force(|i, k, _, _| {
        let c = w.walls[k].contact(w.spheres.x[i], w.spheres.radius[i], w.time, 0.0);
        if let Some(c) = c {
            ratios.push(cm[i] * w.inverse_contact_mass_along(i, c.n));
        }
    });
    ratios.sort_by(f64::total_cmp);
    let q = |p: f64| ratios[((ratios.len() - 1) as f64 * p).round() as usize];
    let e = spec.powder.restitution;
    let c_hat = damping_constant(Default::default(), e);
    let e_of = |r: f64| restitution_of(c_hat * r.sqrt());
    let over = |t: f64| ratios.iter().filter(|&&r| r > t).count() as f64 / ratios.len() as f64;
    println!(
        "| powder | contacts (pair + wall) | m*_used/m*_exact: median | p90 | max | share > 1.1 | share > 2 | restitution target → at the median / p90 ratio |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    println!(
        "| {} (seed {seed}) | {} + {} | {:.3} | {:.3} | {:.2} | {:.1} % | {:.1} % | {e} → {:.3} / {:.3} |",
        spec.name,
        n_pairs,
        ratios.len() - n_pairs,
        q(0.5),
        q(0.9),
        q(1.0),
        100.0 * over(1.1),
        100.0 * over(2.0),
        e_of(q(0.5)),
        e_of(q(0.9)),
    );
}
