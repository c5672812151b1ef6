//! `tribospread electrostatics pair`: two conducting spheres at a gap — force, capacitance
//! matrix, potentials and energy from the bispherical image series.

use dem::laws::conductors::{Film, SpherePair};
use dem::laws::paschen::GasBreakdown;
use dem::laws::COULOMB_K;

use super::{CliError, CliResult};

/// Electrostatics of conducting particles.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: Sub,
}

#[derive(clap::Subcommand, Debug)]
pub enum Sub {
    /// Two conducting spheres at a surface gap: force at fixed charges, capacitance matrix,
    /// potentials, energy.
    Pair(PairArgs),
}

/// Two conducting spheres at a surface gap (metal cores; optional dielectric film on each).
#[derive(clap::Args, Debug)]
#[command(
    after_help = "The force is along the line of centres, positive = repulsive, at fixed \
charges, from the energy ½ qᵀC⁻¹q with the capacitance matrix of the bispherical image series \
(Smythe §5.08). A film of thickness t and permittivity ε_r on each sphere adds t/ε_r per surface \
to the gap between the metal cores (films in series).\n\n\
Examples:\n  tribospread electrostatics pair --radius-a 50e-6 --radius-b 50e-6 --gap 20e-9 \
--charge-a 1e-14 --charge-b 0\n  \
tribospread electrostatics pair --radius-a 12.5e-6 --radius-b 90e-6 --gap 1e-6 --charge-a 1e-14 \
--charge-b 1e-15 --film-thickness 18.9e-9 --film-permittivity 10 --json"
)]
pub struct PairArgs {
    /// Radius of sphere a, m.
    #[arg(long, allow_hyphen_values = true)]
    pub radius_a: f64,
    /// Radius of sphere b, m.
    #[arg(long, allow_hyphen_values = true)]
    pub radius_b: f64,
    /// Vacuum surface-to-surface gap between the outer surfaces, m (> 0, or 0 with a film).
    #[arg(long, allow_hyphen_values = true)]
    pub gap: f64,
    /// Charge of sphere a, C.
    #[arg(long, allow_hyphen_values = true)]
    pub charge_a: f64,
    /// Charge of sphere b, C.
    #[arg(long, allow_hyphen_values = true)]
    pub charge_b: f64,
    /// Thickness of the dielectric film on each sphere, m (inside the radius).
    #[arg(long, allow_hyphen_values = true)]
    pub film_thickness: Option<f64>,
    /// Relative permittivity of the film (default 10 when a thickness is given).
    #[arg(long, allow_hyphen_values = true)]
    pub film_permittivity: Option<f64>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> CliResult {
    match args.command {
        Sub::Pair(a) => pair(a),
    }
}

fn finite(name: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CliError::input(format!(
            "--{name}: {v} is not a finite number"
        )))
    }
}

fn positive(name: &str, v: f64) -> Result<f64, CliError> {
    finite(name, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::input(format!("--{name}: {v} must be positive")))
    }
}

fn pair(a: PairArgs) -> CliResult {
    let ra = positive("radius-a", a.radius_a)?;
    let rb = positive("radius-b", a.radius_b)?;
    let gap = finite("gap", a.gap)?;
    if gap < 0.0 {
        return Err(CliError::input(format!(
            "--gap: {gap} must not be negative (it is the vacuum gap between the surfaces)"
        )));
    }
    let qa = finite("charge-a", a.charge_a)?;
    let qb = finite("charge-b", a.charge_b)?;
    let film = match (a.film_thickness, a.film_permittivity) {
        (None, Some(_)) => {
            return Err(CliError::input(
                "--film-permittivity: give --film-thickness too",
            ))
        }
        (None, None) => None,
        (Some(t), eps) => {
            let t = finite("film-thickness", t)?;
            if t < 0.0 || t >= ra.min(rb) {
                return Err(CliError::input(format!(
                    "--film-thickness: {t} must be in [0, the smaller radius)"
                )));
            }
            let eps = finite("film-permittivity", eps.unwrap_or(10.0))?;
            if eps < 1.0 {
                return Err(CliError::input(format!(
                    "--film-permittivity: {eps} must be at least 1"
                )));
            }
            Some(Film {
                thickness: t,
                permittivity: eps,
            })
        }
    };
    let pair = match film {
        Some(f) => SpherePair::with_films(ra, rb, gap, f),
        None => SpherePair {
            radius_a: ra,
            radius_b: rb,
            gap,
        },
    };
    if pair.gap <= 0.0 {
        return Err(CliError::input(
            "--gap: 0 needs a film (--film-thickness > 0): two bare conductors in contact are one conductor",
        ));
    }
    if pair.gap < 1e-12 * ra.max(rb) {
        return Err(CliError::input(format!(
            "--gap: {gap} is below 1e-12 of the radius; the series is not evaluated there"
        )));
    }
    let cap = pair.capacitance();
    let q = [qa, qb];
    let v = cap.potentials(q);
    let energy = cap.energy(q);
    let force = pair.force(q);
    let d = ra + rb + gap;
    let point = COULOMB_K * qa * qb / (d * d);
    let air = GasBreakdown::air();
    let dv = (v[0] - v[1]).abs();
    // the gas gap breaks down, not the films: only a vacuum (air) gap has a Paschen limit
    let breakdown = (gap > 0.0).then(|| air.breakdown_voltage(gap));
    if a.json {
        let out = serde_json::json!({
            "radius_a_m": ra,
            "radius_b_m": rb,
            "gap_m": gap,
            "core_gap_equivalent_m": pair.gap,
            "film": film.map(|f| serde_json::json!({"thickness_m": f.thickness, "permittivity": f.permittivity})),
            "charge_C": q,
            "force_N": force,
            "force_sign": "positive = repulsive, along the line of centres",
            "point_charge_force_N": point,
            "capacitance_matrix_F": cap.c,
            "potential_V": v,
            "energy_J": energy,
            "potential_difference_V": dv,
            "gap_breakdown_voltage_V": breakdown,
            "gap_breakdown_model": "the air gap only (null when the films touch): Paschen (air, 1 atm; A = 15 /(Torr cm), B = 365 V/(Torr cm), gamma = 0.01) with field emission at 75 V/um (assumed)",
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?
        );
    } else {
        println!("two conducting spheres: a {ra:.4e} m, b {rb:.4e} m, vacuum gap {gap:.4e} m");
        if let Some(f) = film {
            println!(
                "  film {:.3e} m, eps_r {}: equivalent core gap {:.4e} m",
                f.thickness, f.permittivity, pair.gap
            );
        }
        println!("  charges            {qa:.4e} C, {qb:.4e} C");
        println!(
            "  force              {force:.6e} N ({})",
            if force > 0.0 {
                "repulsive"
            } else {
                "attractive"
            }
        );
        println!("  point-charge force {point:.6e} N (Coulomb between the centres)");
        println!(
            "  capacitance matrix [[{:.6e}, {:.6e}], [{:.6e}, {:.6e}]] F",
            cap.c[0][0], cap.c[0][1], cap.c[1][0], cap.c[1][1]
        );
        println!("  potentials         {:.6e} V, {:.6e} V", v[0], v[1]);
        println!("  energy             {energy:.6e} J");
        match breakdown {
            Some(b) => println!(
                "  |dV| {dv:.4e} V against the air gap's breakdown voltage {b:.4e} V (Paschen with field emission at 75 V/um, assumed){}",
                if dv > b { ": ABOVE breakdown, the gap would discharge" } else { "" }
            ),
            None => println!("  |dV| {dv:.4e} V across touching films (no air gap to break down)"),
        }
    }
    Ok(0)
}
