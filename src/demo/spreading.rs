//! Demo stage: quick spreading runs of the GA and PREP presets (`tribospread spread --preset P
//! --scale quick`), their measurements beside the paper's values, and the figures of each run.
//! A run the engine stops (e.g. its overlap guard) is reported as such; the demo goes on.

use serde_json::Value;

use super::Demo;
use crate::spread::{self, Scale, SpreadSpec};

/// Paper values (BRIEF / the paper's §3.2 and §3.4): packing %, Sa µm, F_c-90 µN.
fn paper(name: &str) -> (f64, f64, f64) {
    match name {
        "ga" => (43.8, 22.3, 3.96),
        _ => (48.5, 18.1, 1.79),
    }
}

fn num(v: &Value, key: &str) -> String {
    v.get(key)
        .and_then(Value::as_f64)
        .map_or("–".to_string(), |x| format!("{x:.3}"))
}

/// Runs the stage.
pub fn run(d: &mut Demo) -> Result<(), String> {
    let mut md = String::from(
        "Quick-scale spreading runs (`tribospread spread --preset P --scale quick`): a pile in front of a \
         stainless blade at 50 mm/s with a 300 µm gap, glass side walls, softened modulus (stated in each \
         run's `summary.json`). The quick scale is meant to exercise every measurement in about a minute, \
         not to be held against the paper: the domain is only a few particles wide. Definitions of every \
         measurement are in docs/spreading.md. The demo runs spheres (`powder.shape = \"spheres\"`): \
         the presets' clump shapes cost 2-3x more and jam GA at this scale's softened modulus.\n\n\
         | powder | particles | packing ρ_PB (%) [paper exp.] | Sa (µm) [paper exp.] | mass flow mean ± sd (µg/bin) | \
         F_c-90 (µN) [paper sim.] | avalanche angle (°) | run time (s) | outputs |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut json = serde_json::Map::new();
    for name in ["prep", "ga"] {
        d.progress(&format!("spreading: {name}, quick scale (about a minute)"));
        let mut spec = SpreadSpec::preset(name).map_err(|e| e.0)?;
        spec.scale = Scale::Quick;
        // Spheres in the demo: multi-sphere clumps (the presets' default) make each run 2-3x
        // slower, and at the quick scale's 5 MPa a GA clump jams under the blade edge and trips
        // the engine's overlap guard (docs/spreading.md, "Measured").
        spec.powder.shape = "spheres".into();
        let dir = d.path(&format!("spread_{name}"));
        let outcome = spread::run_with(&spec, &spread::RunOptions::default(), &mut |_| {});
        let (pp, psa, pfc) = paper(name);
        match outcome {
            Ok((result, frames)) => {
                spread::report::write_all(&dir, &result, &frames)?;
                let s = spread::report::summary(&result);
                md.push_str(&format!(
                    "| {} | {} | {} [{pp}] | {} [{psa}] | {} ± {} | {} [{pfc}] | {} | {} | `spread_{name}/` |\n",
                    name.to_uppercase(),
                    s.get("n_particles").and_then(Value::as_u64).unwrap_or(0),
                    num(&s, "packing_density_pct"),
                    num(&s, "sa_um"),
                    num(&s, "mass_flow_mean_ug"),
                    num(&s, "mass_flow_sd_ug"),
                    num(&s, "fc90_uN"),
                    num(&s, "avalanche_angle_deg"),
                    num(&s, "wall_time_s"),
                ));
                json.insert(name.to_string(), s);
            }
            Err(e) => {
                md.push_str(&format!(
                    "| {} | – | run stopped: {} | | | | | | |\n",
                    name.to_uppercase(),
                    e.replace('|', "/")
                ));
                json.insert(name.to_string(), serde_json::json!({ "error": e }));
            }
        }
    }
    md.push_str(
        "\nEach run folder holds `summary.json`, CSV time series and PNG views (side view by speed, \
         contact forces, bed height map, velocity field with regimes). The standard-scale comparison with the \
         paper, and why it differs, is in docs/spreading.md.\n",
    );
    d.section("Spreading: GA and PREP at the quick scale", md);
    d.record("spreading", Value::Object(json));
    Ok(())
}
