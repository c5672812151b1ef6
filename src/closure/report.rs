//! The loop's report as Markdown (for people) and JSON (every number, for machines).

use super::close::{LoopReport, Status};
pub use super::report_figures::{figures, Figure};
use crate::sweep::store::unit_suffix;
use serde_json::{Map, Value};
use std::fmt::Write;

/// Formats a strength with its unit.
fn strength(v: f64, unit: &str) -> String {
    if unit == "1" {
        format!("{v:.4}")
    } else {
        format!("{v:.3e} {unit}")
    }
}

/// The report as Markdown.
pub fn markdown(r: &LoopReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Closed loop: powder `{}`\n", r.powder);
    let _ = writeln!(
        s,
        "Simulator: {}. Seeds per configuration: {} (base seed {}); {} runs in all.\n",
        r.simulator, r.seeds, r.seed, r.runs
    );
    if let Some(t) = &r.synthetic {
        let truth = match (t.hidden, t.strength) {
            (Some(e), Some(v)) => {
                format!("hidden effect `{e}` at {}", strength(v, e.strength_unit()))
            }
            _ => "no hidden effect (control)".into(),
        };
        let _ = writeln!(
            s,
            "Data: **synthetic**, {truth}. Named correctly: **{}**{}.\n",
            if t.named_correctly { "yes" } else { "no" },
            match t.within_ci95 {
                Some(true) => "; true strength inside the 95 % interval",
                Some(false) => "; true strength OUTSIDE the 95 % interval",
                None => "",
            }
        );
    }
    let _ = writeln!(s, "**Verdict:** {}\n", r.verdict);
    let _ = writeln!(s, "## Error before and after, per observable\n");
    let _ =
        writeln!(s, "| observable | unit | measured | 1σ used | declared model | z before | with effect | z after | source |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for o in &r.observables {
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {:.4}{} | {:.4} | {:+.2} | {:.4} | {:+.2} | {} |",
            o.observable,
            o.unit,
            o.measured,
            o.uncertainty,
            if o.uncertainty_assumed {
                " (assumed)"
            } else {
                ""
            },
            o.before,
            o.z_before,
            o.after,
            o.z_after,
            o.source
        );
    }
    let _ = writeln!(
        s,
        "\n1σ used = √(σ_meas² + s_sim²/{}), s_sim the seed-to-seed sd of one run pooled over every configuration of the loop ({} degrees of freedom{}).",
        r.seeds,
        r.seed_scatter_dof,
        if r.seed_scatter_dof == 0 {
            ": one seed, no simulator scatter in σ"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "\nχ² before {:.2} (p = {:.2e}), after {:.2} (p = {:.2e}) over {} observables; {} before {:.2}, after {:.2} (criterion: {}).\n",
        r.chi2_before,
        r.p_before,
        r.chi2_after,
        r.p_after,
        r.n_observables,
        r.criterion.name(),
        r.ic_before,
        r.ic_after,
        r.criterion_note
    );
    if let (Some(c), Some(margin)) = (r.rerun_chi2, r.rerun_margin) {
        let _ = writeln!(
            s,
            "Confirming rerun of the best candidate: χ² {:.2} against the declared {:.2} (it must drop by more than {:.2}, twice the seed scatter of the difference).\n",
            c, r.chi2_before, margin
        );
    }
    if let Some(e) = &r.emulator {
        emulator_section(&mut s, e);
    }
    if !r.not_simulated.is_empty() {
        let names: Vec<String> = r
            .not_simulated
            .iter()
            .map(
                |o| match r.not_simulated_reasons.iter().find(|n| n.observable == *o) {
                    Some(n) => format!("{o} ({})", n.reason),
                    None => o.key().to_string(),
                },
            )
            .collect();
        let _ = writeln!(
            s,
            "Not simulated (measured, but this simulator does not produce them on this set-up; not used): {}.\n",
            names.join("; ")
        );
    }
    let _ = writeln!(s, "## Candidates\n");
    let _ = writeln!(
        s,
        "| effect | strength | admissible | fitted ± 1σ | 95 % interval | χ² | Δ{} vs declared | status | reason |",
        r.criterion.name()
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for c in &r.candidates {
        let u = c.strength_unit.as_str();
        let _ = writeln!(
            s,
            "| {} | {} [{}] | {} … {} | {} ± {} | {} … {} | {:.2} | {:+.2} | {} | {} |",
            c.effect,
            c.strength_name,
            u,
            strength(c.admissible.lo, u),
            strength(c.admissible.hi, u),
            strength(c.fitted, u),
            strength(c.sigma, u),
            strength(c.ci95.0, u),
            strength(c.ci95.1, u),
            c.chi2,
            c.delta_ic,
            match c.status {
                Status::Chosen => "**chosen**",
                Status::NotChosen => "not chosen",
                Status::Rejected => "rejected",
                Status::Unavailable => "unavailable",
            },
            c.reason
        );
    }
    let _ = writeln!(s, "\nAdmissible bounds:\n");
    for c in &r.candidates {
        let _ = writeln!(
            s,
            "- `{}` ({}): upper bound — {}; lower bound — {}.",
            c.effect, c.meaning, c.admissible.hi_reason, c.admissible.lo_reason
        );
    }
    if !r.assumptions.is_empty() {
        let _ = writeln!(s, "\n## Assumptions of the declared model\n");
        for a in &r.assumptions {
            let _ = writeln!(s, "- {a}");
        }
    }
    s
}

/// The Markdown report with the figures written by [`figures`] (file names relative to the
/// report) after the error table.
pub fn markdown_with_figures(r: &LoopReport, figs: &[Figure]) -> String {
    let md = markdown(r);
    if figs.is_empty() {
        return md;
    }
    let mut block = String::from("## Figures\n\n");
    for f in figs {
        let _ = writeln!(block, "![{}]({})\n\n*{}*\n", f.file, f.file, f.caption);
    }
    match md.find("## Candidates") {
        Some(k) => format!("{}{}\n{}", &md[..k], block, &md[k..]),
        None => format!("{md}\n{block}"),
    }
}

/// The report as JSON with the unit in every key of a dimensioned number: observable rows
/// (`measured_pct`, `z_before_1`, ...), candidates (`fitted_C_per_kg`, ...) and response
/// curves.
pub fn json_with_units(r: &LoopReport) -> String {
    let mut v = serde_json::to_value(r).unwrap_or(Value::Null);
    let rename = |o: &mut Map<String, Value>, keys: &[&str], unit: &str| {
        for k in keys {
            if let Some(x) = o.remove(*k) {
                o.insert(format!("{k}_{}", unit_suffix(unit)), x);
            }
        }
    };
    if let Some(rows) = v.get_mut("observables").and_then(Value::as_array_mut) {
        for row in rows {
            let Some(o) = row.as_object_mut() else {
                continue;
            };
            let unit = o
                .get("unit")
                .and_then(Value::as_str)
                .unwrap_or("si")
                .to_string();
            rename(
                o,
                &[
                    "measured",
                    "uncertainty",
                    "measurement_uncertainty",
                    "simulator_scatter",
                    "before",
                    "after",
                ],
                &unit,
            );
            rename(o, &["z_before", "z_after"], "1");
        }
    }
    if let Some(rows) = v.get_mut("candidates").and_then(Value::as_array_mut) {
        for row in rows {
            let Some(o) = row.as_object_mut() else {
                continue;
            };
            let unit = o
                .get("strength_unit")
                .and_then(Value::as_str)
                .unwrap_or("si")
                .to_string();
            rename(
                o,
                &[
                    "declared_strength",
                    "search_domain",
                    "fitted",
                    "sigma",
                    "ci68",
                    "ci95",
                ],
                &unit,
            );
            if let Some(a) = o.get_mut("admissible").and_then(Value::as_object_mut) {
                rename(a, &["lo", "hi"], &unit);
            }
        }
    }
    if let Some(curves) = v.get_mut("responses").and_then(Value::as_array_mut) {
        for c in curves {
            let Some(o) = c.as_object_mut() else { continue };
            let unit = o
                .get("strength_unit")
                .and_then(Value::as_str)
                .unwrap_or("si")
                .to_string();
            let keys: Vec<String> = match (o.get("observables"), o.get("units")) {
                (Some(Value::Array(a)), Some(Value::Array(u))) => a
                    .iter()
                    .zip(u)
                    .map(|(a, u)| {
                        format!(
                            "{}_{}",
                            a.as_str().unwrap_or("?"),
                            unit_suffix(u.as_str().unwrap_or(""))
                        )
                    })
                    .collect(),
                _ => Vec::new(),
            };
            for list in ["points", "band"] {
                let Some(pts) = o.get_mut(list).and_then(Value::as_array_mut) else {
                    continue;
                };
                for p in pts {
                    let Some(p) = p.as_object_mut() else { continue };
                    rename(p, &["strength"], &unit);
                    for field in ["values", "mean", "sd"] {
                        if let Some(Value::Array(xs)) = p.remove(field) {
                            let m: Map<String, Value> = keys.iter().cloned().zip(xs).collect();
                            p.insert(field.into(), Value::Object(m));
                        }
                    }
                }
            }
        }
    }
    serde_json::to_string_pretty(&v).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// The report as pretty JSON.
pub fn json(r: &LoopReport) -> String {
    serde_json::to_string_pretty(r).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// The emulator's part of the Markdown report: training, hyperparameters, emulator against
/// base at the confirmation point.
fn emulator_section(s: &mut String, e: &super::emulated::EmulatorReport) {
    let _ = writeln!(s, "## Emulator\n");
    let _ = writeln!(
        s,
        "Searched on a Gaussian-process emulator ({} kernel) of **{}**: {}, {} seeds each. Base runs: {} declared + {} training + {} confirmation ({} read from {}, {} computed); hyperparameters {}.\n",
        e.kernel.key(),
        e.base_simulator,
        e.design,
        e.seeds_per_point,
        e.declared_runs,
        e.training_runs,
        e.confirmation_runs,
        e.runs_reused,
        e.dir.as_deref().unwrap_or("no folder"),
        e.runs_computed,
        if e.hyperparameters_reused {
            "read from the emulator folder (same training data)"
        } else {
            "fitted by maximum marginal likelihood"
        }
    );
    let _ = writeln!(
        s,
        "| effect | observable | unit | length scale (of the domain) | signal sd | noise sd | seed scatter sd | ln marginal likelihood |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for c in &e.candidates {
        for g in &c.gps {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.3} | {:.4} | {:.4} | {:.4} | {:.2} |",
                c.effect,
                g.observable,
                g.unit,
                g.length_scale_normalised,
                g.signal_sd,
                g.noise_sd,
                g.seed_scatter_sd,
                g.log_marginal_likelihood
            );
        }
    }
    if e.refinement.len() > 1 {
        let _ = writeln!(
            s,
            "\nSequential design: each round's confirming runs join the emulator's training of their candidate, which is refitted and confirmed again on fresh seeds; the report gives the confirmed round closest to the data on its base runs.\n"
        );
        let _ = writeln!(
            s,
            "| round | effect | design points | fitted ± 1σ | 95 % interval | χ² emulator | χ² base | confirmed |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for r in &e.refinement {
            let shown = if e.reported_round == Some(r.round) {
                " (reported)"
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "| {}{shown} | {} | {} | {} ± {} | {} – {} | {:.2} | {:.2} | {} |",
                r.round,
                r.effect,
                r.design_points,
                strength(r.strength, &r.strength_unit),
                strength(r.sigma, &r.strength_unit),
                strength(r.ci95.0, &r.strength_unit),
                strength(r.ci95.1, &r.strength_unit),
                r.chi2_emulator,
                r.chi2_base,
                if r.confirmed { "yes" } else { "no" },
            );
        }
    }
    match &e.check {
        Some(c) => {
            let _ = writeln!(
                s,
                "\nEmulator against base at the fitted point, {} = {}, {} fresh seeds: χ² {:.2} on the emulator, {:.2} on the base runs.\n",
                c.effect,
                strength(c.strength, &c.strength_unit),
                c.seeds.len(),
                c.chi2_emulator,
                c.chi2_base
            );
            let _ = writeln!(
                s,
                "| observable | unit | emulator | ± 1σ | base | ± 1σ of mean | z |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|");
            for o in &c.observables {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:+.2} |",
                    o.observable,
                    o.unit,
                    o.emulator_mean,
                    o.emulator_sd,
                    o.base_mean,
                    o.base_sd_of_mean,
                    o.z
                );
            }
            let _ = writeln!(s);
        }
        None => {
            let _ = writeln!(
                s,
                "\nNo candidate was chosen, so no base runs confirmed a fitted point.\n"
            );
        }
    }
}
