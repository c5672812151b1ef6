//! `[charge] from_json` of a DEM scenario: the output of `tribospread charge --json`, read here
//! (the CLI owns its JSON) into the scenario's explicit `[charge]` keys before the scenario is
//! built. Its `dem` section gives the contact conductance per unit effective radius and the
//! condenser constants; keys written in the scenario override it.

use ::dem::scenario::ScenarioFile;
use std::path::Path;

/// Fills `spec.charge`'s efficiency, contact potential, gap and (unless the scenario gives a
/// resistivity or a conductance) conductance from the file `from_json` (relative to `base`),
/// then clears `from_json`. Errors name the key and the file.
pub fn resolve_from_json(spec: &mut ScenarioFile, base: &Path) -> Result<(), String> {
    let Some(c) = spec.charge.as_mut() else {
        return Ok(());
    };
    let Some(f) = c.from_json.take() else {
        return Ok(());
    };
    let path = base.join(f);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("charge.from_json: {}: {e}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(text.trim())
        .or_else(|_| {
            // one object per line: take the first
            text.lines()
                .find(|l| !l.trim().is_empty())
                .map(serde_json::from_str)
                .unwrap_or(Ok(serde_json::Value::Null))
        })
        .map_err(|e| format!("charge.from_json: {}: {e}", path.display()))?;
    let v = if let Some(a) = v.as_array() {
        a.first().cloned().unwrap_or_default()
    } else {
        v
    };
    let num = |ptr: &str| -> Result<f64, String> {
        v.pointer(ptr).and_then(|x| x.as_f64()).ok_or_else(|| {
            format!(
                "charge.from_json: {}: missing number at `{ptr}` (expected the output of `tribospread charge --json`)",
                path.display()
            )
        })
    };
    let g = num("/dem/contact_conductance_per_reff_S_per_m")?;
    let k = num("/dem/condenser/efficiency")?;
    let vc = num("/dem/condenser/contact_potential_V")?;
    let z0 = num("/dem/condenser/gap_m")?;
    c.efficiency = c.efficiency.or(Some(k));
    c.contact_potential_v = c.contact_potential_v.or(Some(vc));
    c.gap_m = c.gap_m.or(Some(z0));
    if c.dc_resistivity_ohm_m.is_none() && c.conductance_per_reff_s_per_m.is_none() {
        c.conductance_per_reff_s_per_m = Some(g);
    }
    Ok(())
}
