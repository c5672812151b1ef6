//! The prediction as JSON, plain text and Markdown.

use super::model::*;
use crate::oxide::sig;

/// The prediction as a JSON value.
pub fn to_json(p: &OxidePrediction) -> serde_json::Value {
    serde_json::to_value(p).unwrap_or(serde_json::Value::Null)
}

/// A plain-text table of the prediction.
pub fn render_text(p: &OxidePrediction) -> String {
    let mut s = format!(
        "Oxide-thickness prediction for {} at D = {} um ({}); packing and Sa from: {}\n",
        p.powder.to_uppercase(),
        sig(p.diameter_um),
        p.diameter_source,
        p.simulator
    );
    s.push_str(&format!(
        "tau law: decay length {} ± {} nm; DC resistivity law: decay length {} ± {} nm (fitted over {}; {}–{} nm)\n",
        sig(p.tau_law.decay_length_nm),
        sig(p.tau_law.decay_length_stderr_nm),
        sig(p.resistivity_law.decay_length_nm),
        sig(p.resistivity_law.decay_length_stderr_nm),
        p.tau_law.fitted_over.join(", "),
        sig(p.tau_law.thickness_range_nm.0),
        sig(p.tau_law.thickness_range_nm.1),
    ));
    s.push_str(&format!(
        "{:>6} {:>22} {:>22} {:>11} {:>11} {:>22} {:>10} {:>20} {:>20} {:>20}\n",
        "d_nm",
        "tau_s [68%]",
        "R_contact_ohm [68%]",
        "q1_C/kg",
        "qrep_C/kg",
        "q_used_C/kg [68%]",
        "q_bd_C/kg",
        "F_es/F_vdW [68%]",
        "packing_% [68%]",
        "Sa_um [68%]"
    ));
    for r in &p.rows {
        let c = Cells::of(r);
        s.push_str(&format!(
            "{:>6} {:>22} {:>22} {:>11} {:>11} {:>22} {:>10} {:>20} {:>20} {:>20}{}\n",
            c.thickness,
            c.tau,
            c.resistance,
            c.one_contact,
            c.repeated,
            c.used,
            c.breakdown,
            c.strongest,
            c.packing,
            c.sa,
            if r.extrapolated {
                "  (extrapolated)"
            } else {
                ""
            }
        ));
        if let Some(e) = &r.spreading.error {
            s.push_str(&format!("       simulator: {e}\n"));
        }
    }
    s.push_str("(q1: one contact, larger of the two leak-time pictures; qrep: repeated contacts in those pictures; q_used: C_plate V_c/m, what a contact with the grounded steel leaves on the metal core with no leak after separation, the charge the forces and the simulator use; F_es: the stronger of point-charge Coulomb and conducting-core attraction)\n\n");
    s.push_str(&format!("Conclusion: {}\n", p.conclusion));
    s.push_str("Assumptions:\n");
    for a in &p.assumptions {
        s.push_str(&format!("  {a}\n"));
    }
    s
}

/// The cells of one row of the table, as both renderings print them.
struct Cells {
    thickness: String,
    tau: String,
    resistance: String,
    /// q/m of one contact: the larger of the two leak-time pictures.
    one_contact: String,
    /// q/m of repeated contacts in those pictures.
    repeated: String,
    used: String,
    breakdown: String,
    strongest: String,
    packing: String,
    sa: String,
}

impl Cells {
    fn of(r: &Row) -> Self {
        let (dc, paper) = (&r.charge_dc, &r.charge_paper);
        Cells {
            thickness: sig(r.thickness_nm),
            tau: band_sig(&r.tau),
            resistance: band_sig(&r.contact_resistance),
            one_contact: sig(dc.one_contact.value.max(paper.one_contact.value)),
            repeated: sig(dc.repeated.value.max(paper.repeated.value)),
            used: band_sig(&r.charge_used),
            breakdown: sig(r.breakdown_q_per_m),
            strongest: band_sig(&strongest(r)),
            packing: band_2dp(&r.spreading.packing_density_pct),
            sa: band_2dp(&r.spreading.sa_um),
        }
    }
}

/// A band as `value [low68, high68]`, three significant digits.
fn band_sig(x: &Band) -> String {
    format!("{} [{}, {}]", sig(x.value), sig(x.low68), sig(x.high68))
}

/// An optional band with two decimals (percent, µm), `–` where absent.
fn band_2dp(x: &Option<Band>) -> String {
    x.map_or("–".to_string(), |x| {
        format!("{:.2} [{:.2}, {:.2}]", x.value, x.low68, x.high68)
    })
}

/// A Markdown table of the prediction (for reports).
pub fn markdown(p: &OxidePrediction) -> String {
    let mut s = String::from(
        "| d (nm) | τ (s) [68 %] | contact R (Ω) [68 %] | q/m one contact (C/kg) | q/m used: C_plate V_c/m (C/kg) | q/m breakdown (C/kg) | F_es/F_vdW [68 %] | packing (%) [68 %] | Sa (µm) [68 %] |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &p.rows {
        let c = Cells::of(r);
        s.push_str(&format!(
            "| {}{} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            c.thickness,
            if r.extrapolated { "*" } else { "" },
            c.tau,
            c.resistance,
            c.one_contact,
            c.used,
            c.breakdown,
            c.strongest,
            c.packing,
            c.sa,
        ));
    }
    s.push_str(&format!(
        "\n\\* extrapolated beyond the fitted powders ({}–{} nm). Particle diameter {} µm ({}); packing and Sa from `{}`, {} seed(s).\n",
        sig(p.tau_law.thickness_range_nm.0),
        sig(p.tau_law.thickness_range_nm.1),
        sig(p.diameter_um),
        p.diameter_source,
        p.simulator,
        p.seeds
    ));
    s
}
