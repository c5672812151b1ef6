//! Demo stage: the oxide-thickness prediction (`tribospread predict oxide`) for PREP and GA
//! at 5–30 nm, with the τ law fitted over the demo's own impedance fits (the first stage)
//! when they are available, else over the paper's values; packing density and Sa from the
//! closed-form surrogate.

use serde_json::Value;

use super::Demo;
use crate::closure::{PowderModel, RayonExecutor, Surrogate};
use crate::oxide::{self, FilmFit, Powder};
use crate::predict::{self, Laws, Options};

/// Thicknesses of the demo's prediction, nm.
pub const THICKNESSES_NM: [f64; 6] = [5.0, 10.0, 15.0, 20.0, 25.0, 30.0];

/// The law powders: the presets with the film values of the demo's impedance fits, if any.
fn law_powders(d: &Demo) -> (Vec<Powder>, String) {
    let (mut ps, _) = oxide::presets();
    let Some(imp) = &d.impedance else {
        return (
            ps,
            "the paper's R_o and τ (data/oxide.toml; 10–20 % uncertainty assumed)".into(),
        );
    };
    let mut n = 0;
    for p in ps.iter_mut() {
        if let Some(f) = imp
            .powders
            .iter()
            .find(|f| f.powder.eq_ignore_ascii_case(&p.key))
        {
            let fit = FilmFit {
                file: format!("demo reconstruction {}", f.powder),
                r_m_ohm: (f.r_m.value, Some(f.r_m.stderr)),
                r_o_ohm: (f.r_o.value, Some(f.r_o.stderr)),
                capacitance_f: (f.c.value, Some(f.c.stderr)),
                tau_s: (f.tau.value, Some(f.tau.stderr)),
            };
            *p = p.with_fit(&fit);
            n += 1;
        }
    }
    (
        ps,
        format!(
            "the impedance stage's fits of {n} reconstructed spectra (τ with its fitted standard error; the 1 nm thickness uncertainty, assumed, dominates the band)"
        ),
    )
}

/// Runs the stage.
pub fn run(d: &mut Demo) -> Result<(), String> {
    let (ps, law_source) = law_powders(d);
    let laws = Laws::fit(&ps)?;
    let mut md = format!(
        "`tribospread predict oxide --powder P --thickness 5,10,15,20,25,30` (docs/predict.md): the thickness laws \
         τ(d) and ρ_DC(d) (exponential, fitted over GA and PREP; τ from {law_source}) give per thickness the film time \
         constant, the contact film resistance, the charge one contact and repeated contacts leave (condenser model, \
         capped by saturation and breakdown), the electrostatic-to-van der Waals force ratio at d50, and packing density \
         and Sa from the **surrogate** with that charge added. Rows marked * are extrapolated beyond 11.4–18.9 nm.\n\n"
    );
    let mut json = serde_json::Map::new();
    for name in ["prep", "ga"] {
        d.progress(&format!("predict: oxide thickness for {name}"));
        let p = ps
            .iter()
            .find(|p| p.key == name)
            .ok_or_else(|| format!("predict: no oxide preset {name}"))?
            .clone();
        let (_, plate) = oxide::presets();
        let model =
            PowderModel::preset(name).ok_or_else(|| format!("predict: no powder model {name}"))?;
        let opts = Options {
            thicknesses_m: THICKNESSES_NM.iter().map(|t| t * 1e-9).collect(),
            diameter_m: None,
            seeds: 3,
            seed: 1,
        };
        let pred = predict::predict_oxide(
            &p,
            &plate,
            &laws,
            &model,
            &Surrogate::default(),
            &RayonExecutor,
            &opts,
        )?;
        let figure = format!("predict_oxide_{name}.png");
        predict::plot(&pred, &p, &plate, &laws, &d.path(&figure))?;
        md.push_str(&format!(
            "### {}\n\n{}\n**Conclusion.** {}\n\n![oxide prediction {name}]({figure})\n\n",
            name.to_uppercase(),
            predict::markdown(&pred),
            pred.conclusion
        ));
        let mut v = predict::to_json(&pred);
        if let Some(o) = v.as_object_mut() {
            o.insert("figure".into(), Value::String(figure));
            o.insert("tau_law_source".into(), Value::String(law_source.clone()));
        }
        json.insert(name.to_string(), v);
    }
    d.section("Prediction: spreading against oxide thickness", md);
    d.record("predict_oxide", Value::Object(json));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_writes_figures_and_summary() {
        let dir =
            std::env::temp_dir().join(format!("tribospread-demo-predict-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut d = Demo::new(&dir);
        run(&mut d).unwrap();
        for name in ["prep", "ga"] {
            let s = &d.summary["predict_oxide"][name];
            let rows = s["rows"].as_array().unwrap();
            assert_eq!(rows.len(), THICKNESSES_NM.len());
            assert!(
                rows[0]["tau_s"]["value"].as_f64().unwrap()
                    < rows[5]["tau_s"]["value"].as_f64().unwrap()
            );
            assert!(rows[0]["spreading"]["packing_density_pct"]["value"].is_number());
            assert!(s["critical"]["statement"].is_string());
            let fig = dir.join(s["figure"].as_str().unwrap());
            assert!(
                std::fs::metadata(&fig).unwrap().len() > 20_000,
                "{}",
                fig.display()
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
