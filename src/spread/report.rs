//! Reports of a spreading run: the JSON summary (units in every key), CSV time series and the
//! pictures, written to an output folder.

use std::io::Write;
use std::path::Path;

use serde_json::{json, Value};

use super::config::Surface;
use super::plot::{self, SideFrame};
use super::SpreadResult;

/// The paper's values for a preset (`data/spread/paper_values.toml`), as JSON.
pub fn paper_values(preset: Option<&str>) -> Value {
    let text = include_str!("../../data/spread/paper_values.toml");
    let Ok(table) = toml::from_str::<toml::Table>(text) else {
        return Value::Null;
    };
    match preset.and_then(|p| table.get(p)) {
        Some(v) => serde_json::to_value(v).unwrap_or(Value::Null),
        None => Value::Null,
    }
}

fn opt(x: Option<f64>) -> Value {
    match x {
        Some(v) if v.is_finite() => json!(v),
        _ => Value::Null,
    }
}

/// The JSON summary: the keys first, then the details.
pub fn summary(r: &SpreadResult) -> Value {
    let s = &r.spec;
    let g = &r.domain;
    let mb = &r.mass_balance;
    let ag = &r.agglomerates;
    let mut o = json!({
        "preset": s.preset.clone().unwrap_or_else(|| s.name.clone()),
        "name": s.name,
        "scale": s.scale.name(),
        "electrostatics": match s.electrostatics { super::Electrostatics::On => "on", super::Electrostatics::Off => "off" },
        "seed": s.seed,
        "n_particles": r.n_particles,
        "packing_density_pct": 100.0 * r.packing.fraction,
        "packing_density_sd_pct": 100.0 * r.packing_spread.sd,
        "sa_um": r.sa_m * 1e6,
        "pore_area_fraction": r.pores.area_fraction,
        "pore_count": r.pores.count,
        "pore_mean_area_um2": r.pores.mean_area_m2 * 1e12,
        "pore_mean_diameter_um": r.pores.mean_equivalent_diameter_m * 1e6,
        "mass_flow_mean_ug": r.mass_flow.mean_kg * 1e9,
        "mass_flow_sd_ug": r.mass_flow.sd_kg * 1e9,
        "contact_force_mean_uN": r.force.mean_n * 1e6,
        "fc90_uN": r.force.fc90_mean_n * 1e6,
        "fc90_sd_uN": r.force.fc90_sd_n * 1e6,
        "fc90_mass_flow_correlation": opt(r.fc90_massflow_r),
        "avalanche_angle_deg": opt(r.avalanche_deg),
        "settled_pile_angle_deg": opt(r.settled_angle_deg),
        "regime_fractions": {
            "alignment": r.regimes.fractions.alignment,
            "rotation": r.regimes.fractions.rotation,
            "deposition": r.regimes.fractions.deposition,
        },
        "agglomerates": ag.count,
        "agglomerate_mean_size_particles": ag.mean_size,
        "agglomerate_largest_particles": ag.largest,
        "agglomerate_mass_fraction": ag.mass_fraction,
        "agglomerate_size_histogram": ag.histogram,
        "charge_q_per_m": r.charge.as_ref().map(|c| json!({
            "mean_C_per_kg": c.mean_c_per_kg, "sd_C_per_kg": c.sd_c_per_kg,
            "min_C_per_kg": c.min_c_per_kg, "max_C_per_kg": c.max_c_per_kg,
            "histogram_lo_C_per_kg": c.histogram.lo, "histogram_hi_C_per_kg": c.histogram.hi,
            "histogram_counts": c.histogram.counts,
        })),
        "electrostatics_detail": r.electrostatics.as_ref().map(electro_json),
        "capillary": if s.capillary.relative_humidity > 0.0 { json!({
            "relative_humidity": s.capillary.relative_humidity,
            "contact_angle_deg": s.capillary.contact_angle_deg,
            "asperity_m": s.capillary.asperity_m,
            "contact_angle_particle_steel_deg": s.capillary.angle_deg(Surface::Steel),
            "contact_angle_particle_glass_deg": s.capillary.angle_deg(Surface::Glass),
            "law": "Willett et al. 2000 bridge force, volume from the Kelvin equation per contact (engine term contact.capillary)",
        }) } else { Value::Null },
        "wall_time_s": r.wall_time_s,
        "mass_balance": {
            "inserted": mb.inserted, "bed": mb.bed, "pile": mb.pile, "lost": mb.lost,
            "inserted_mg": mb.inserted_kg * 1e6, "bed_mg": mb.bed_kg * 1e6, "pile_mg": mb.pile_kg * 1e6, "lost_mg": mb.lost_kg * 1e6,
            "definition": "bed: centre behind the blade's rear face; pile: at or ahead of it; lost: outside the domain, non-finite or missing",
        },
    });
    o["bed_orientation"] = json!({
        "multi_sphere_bodies": r.bed_orientation.bodies,
        "elongated_bodies": r.bed_orientation.elongated,
        "order_z": opt(Some(r.bed_orientation.order_z)),
        "order_x": opt(Some(r.bed_orientation.order_x)),
        "order_y": opt(Some(r.bed_orientation.order_y)),
        "isotropic_sd": opt(Some(r.bed_orientation.isotropic_sd)),
    });
    o["n_spheres"] = json!(r.n_spheres);
    o["elongated_fraction"] = json!(if r.n_particles > 0 {
        r.n_elongated as f64 / r.n_particles as f64
    } else {
        0.0
    });
    o["definitions"] = json!({
            "packing_density_pct": "eq 3: bed mass above the window / (L W H rho_t) x 100, exact sphere-window volumes, H = gap",
            "packing_window_x_mm": [r.window_x_m[0] * 1e3, r.window_x_m[1] * 1e3],
            "initial_pile_x_mm": [r.initial_pile_x_m[0] * 1e3, r.initial_pile_x_m[1] * 1e3],
            "packing_window_under_initial_pile_fraction": super::window_under_pile_fraction(r.window_x_m, r.initial_pile_x_m),
            "packing_window_under_initial_pile": "fraction of the packing window's length over the x-extent of the pile as inserted: there the blade skims the settled pile's foot, elsewhere it lays powder on the bare plate",
            "packing_width_mm": g.width_m * 1e3,
            "packing_subwindows": r.packing_spread.nx,
            "packing_subwindow_pct": r.packing_spread.values.iter().map(|v| 100.0 * v).collect::<Vec<_>>(),
            "height_map_cell_um": r.height_cell_m * 1e6,
            "sq_um": r.sq_m * 1e6,
            "pore_depth_um": r.pores.depth_m * 1e6,
            "pore_min_cells": r.pores.min_cells,
            "mass_flow_bin_ms": r.mass_flow.bin_s * 1e3,
            "mass_flow_bins": r.mass_flow.mass_per_bin_kg.len(),
            "mass_flow_sample_interval_ms": r.mass_flow.sample_interval_s * 1e3,
            "roi_v": "x from the blade's rear to its front face, z from the plate to the gap, full width",
            "roi_f_mm": [s.measure.roi_f_length_m * 1e3, s.measure.roi_f_height_m * 1e3],
            "roi_f": "x from the blade's front face forward by roi_f_mm[0], z from the plate to roi_f_mm[1]; particle-particle contacts",
            "fc90": "90th percentile (type 7) of |F| per sample, averaged over samples",
            "avalanche": "edge tracing of the side view in front of the blade, regression between 20 % and 80 % of the summit height, mean over the frames of the second half of the travel",
            "avalanche_column_um": s.measure.avalanche_column_m * 1e6,
            "avalanche_frames_deg": r.avalanche_frames_deg.iter().map(|a| opt(*a)).collect::<Vec<_>>(),
            "piv_slab_um": s.measure.piv_slab_m * 1e6,
            "piv_cell_um": s.measure.piv_cell_m * 1e6,
            "piv_valid_fraction": r.parcels.valid_fraction(),
            "regime_settings": r.regimes.settings,
            "regime_determined_cells": r.regimes.determined,
            "bed_orientation": format!("clumps with their centre of mass in the packing window whose member-centre moment has lambda1 >= {} lambda2; order = <P2(n.e)> of the long axis n: 0 isotropic, 1 along e, -0.5 perpendicular (null without elongated bodies); isotropic_sd = sqrt(1/(5N))", super::ORIENTATION_ANISOTROPY),
            "agglomerate_bond": format!("particle-particle contact with normal force below {} N (tension: held by cohesion)", ag.bond_threshold_n),
    });
    o["velocity_profile_roi_v"] = json!(r.profile.iter().map(|p| json!({
            "z_um": p.z_m * 1e6, "vx_mm_s": p.vx_m_s * 1e3, "vz_mm_s": p.vz_m_s * 1e3, "samples": p.count
        })).collect::<Vec<_>>());
    o["theta_histogram_roi_v"] =
        json!({ "lo_deg": -90.0, "bin_deg": 5.0, "counts": r.theta_counts });
    o["setup"] = json!({
            "blade_speed_mm_s": s.process.blade_speed_m_s * 1e3,
            "gap_um": s.process.gap_m * 1e6,
            "blade_thickness_mm": s.process.blade_thickness_m * 1e3,
            "sides": match s.process.sides { super::Sides::Glass => "optical glass walls", super::Sides::Periodic => "periodic", super::Sides::None => "none (open)" },
            "width_mm": g.width_m * 1e3,
            "travel_mm": g.travel_m * 1e3,
            "pile_box_mm": [g.pile_length_m * 1e3, g.width_m * 1e3, g.pile_height_m * 1e3],
            "min_diameter_um": g.min_diameter_m * 1e6,
            "size_distribution": r.size_source,
            "shape_distribution": r.shape_source,
            "youngs_modulus_physical_Pa": s.powder.youngs_modulus_pa,
            "youngs_modulus_simulated_Pa": g.sim_youngs_modulus_pa,
            "dt_s": r.dt_s,
            "local_damping": g.local_damping,
            "settle_s": r.settle_s,
            "spread_s": r.spread_s,
            "relax_s": r.relax_s,
            "friction_particle_particle": s.powder.sliding_friction,
            "rolling_friction": s.powder.rolling_friction,
            "rolling_law": match s.powder.rolling_law {
                super::config::RollingLawKey::Epsd => "epsd (Ai et al. 2011: k_r = 2.25 mu_r^2 k_n R*^2, damping ratio 0.3)".to_string(),
                super::config::RollingLawKey::Sds => format!(
                    "sds (k_roll {:e} N/m, gamma_roll {:e} N s/m)",
                    s.powder.rolling_stiffness_n_m.unwrap_or(0.0),
                    s.powder.rolling_damping_n_s_m.unwrap_or(0.0)
                ),
            },
            "surface_energy_J_m2": s.powder.surface_energy_j_m2,
            "friction_particle_steel": s.powder.friction_steel,
            "friction_particle_glass": s.powder.friction_glass,
            "restitution": s.powder.restitution,
    });
    o["cohesion_pairs"] = json!([None, Some(Surface::Steel), Some(Surface::Glass)]
        .iter()
        .map(|w| {
            let c = s.powder.pair_cohesion(*w);
            json!({
                "pair": w.map_or("particle-particle".to_string(), |w| format!("particle-{}", w.name())),
                "law": c.law.name(),
                "surface_energy_J_m2": c.surface_energy_j_m2,
                "cohesion_energy_density_J_m3": c.energy_density_j_m3,
            })
        })
        .collect::<Vec<_>>());
    o["softening"] = json!(r.softening);
    o["cohesion_scaling"] = json!({
        "law": r.cohesion_scaling.law,
        "pairs": r.cohesion_scaling.pairs.iter().map(|p| json!({
            "pair": p.0, "e_star_simulated_Pa": p.1, "e_star_physical_Pa": p.2,
            "gamma_factor": p.3, "surface_energy_simulated_J_m2": p.4,
        })).collect::<Vec<_>>(),
        "separation_work_25um_J": {
            "physical": r.cohesion_scaling.separation_work_j[0],
            "simulated": r.cohesion_scaling.separation_work_j[1],
        },
    });
    o["paper"] = paper_values(s.preset.as_deref());
    o
}

fn quantiles(q: &super::electrostatics::Quantiles, scale: f64) -> Value {
    json!({
        "n": q.n, "mean": q.mean * scale, "sd": q.sd * scale, "p10": q.p10 * scale,
        "p50": q.p50 * scale, "p90": q.p90 * scale, "max": q.max * scale,
    })
}

/// The electrostatics section of the summary (units in the keys).
fn electro_json(e: &super::electrostatics::ElectrostaticsReport) -> Value {
    let st = &e.setup;
    json!({
        "q_per_m_C_per_kg": quantiles(&e.q_per_m, 1.0),
        "abs_q_per_m_C_per_kg": quantiles(&e.abs_q_per_m, 1.0),
        "bed_q_per_m_C_per_kg": quantiles(&e.bed_q_per_m, 1.0),
        "pile_q_per_m_C_per_kg": quantiles(&e.pile_q_per_m, 1.0),
        "particles_charge_pC": e.particles_c * 1e12,
        "initial_charge_pC": e.initial_c * 1e12,
        "to_ground_pC": e.to_ground_c * 1e12,
        "to_ground_per_inserted_mass_C_per_kg": e.to_ground_per_mass_c_kg,
        "to_walls_by_contact_pC": e.to_walls_c * 1e12,
        "to_gas_at_breakdown_pC": e.to_gas_c * 1e12,
        "particles_at_breakdown": e.at_breakdown,
        "pile_force_ratio_es_over_dmt": quantiles(&e.pile_force_ratio.ratio, 1.0),
        "pile_electrostatic_force_uN": quantiles(&e.pile_force_ratio.electrostatic_n, 1e6),
        "pile_particles_es_above_dmt": e.pile_force_ratio.above_one,
        "force_ratio_definition": "pile particles (ahead of the blade's front face) at the end of the travel: |q (E_others + E_image)| / (2 pi gamma R), the DMT pull-off against an equal sphere",
        "charge_model": if st.model.conductor.is_some() { "conductor" } else { "condenser" },
        "film_thickness_m": st.model.conductor.map(|f| f.thickness_m),
        "film_permittivity": st.model.conductor.map(|f| f.permittivity),
        "conductance_law": match st.model.conductance_law {
            dem::charge::ConductanceLaw::Chain => "chain",
            dem::charge::ConductanceLaw::Holm { .. } => "holm",
        },
        "charging_efficiency": st.model.condenser.efficiency,
        "contact_charging": st.model.charging,
        "contact_potential_V": st.model.condenser.contact_potential_v,
        "condenser_gap_m": st.model.condenser.gap_m,
        "dc_resistivity_ohm_m": st.dc_resistivity_ohm_m,
        "contact_conductance_per_reff_S_per_m": st.model.conductance_per_reff_s_per_m,
        "contact_leak_time_s": st.contact_leak_time_s,
        "grounded_walls": st.model.grounded,
        "breakdown_cap": st.model.breakdown,
        "initial_q_per_m_C_per_kg": st.initial_q_per_m_c_kg,
        "field_cutoff_diameters": st.field.cutoff_diameters,
        "field_cutoff_m": st.cutoff_m,
        "field_update_every_steps": st.field.update_every,
        "field_kernel": st.field.kernel,
        "field_image_plane": st.field.image_plane,
        "field_image_blade": st.field.image_blade.clone().unwrap_or_else(|| "blade (while it moves)".into()),
        "field_updates": e.field_updates,
        "charge_stage_s": e.charge_stage_s,
        "field_stage_s": e.field_stage_s,
        "notes": st.notes,
    })
}

/// The change of every scalar measurement of `on` against `off` (two summaries of the same
/// scenario): `{key: {"off", "on", "change", "relative"}}`.
pub fn effect_vs_off(on: &Value, off: &Value) -> Value {
    let mut o = serde_json::Map::new();
    let keys = [
        "packing_density_pct",
        "packing_density_sd_pct",
        "sa_um",
        "pore_area_fraction",
        "pore_count",
        "pore_mean_diameter_um",
        "mass_flow_mean_ug",
        "mass_flow_sd_ug",
        "contact_force_mean_uN",
        "fc90_uN",
        "fc90_mass_flow_correlation",
        "avalanche_angle_deg",
        "settled_pile_angle_deg",
        "agglomerates",
        "agglomerate_largest_particles",
        "agglomerate_mass_fraction",
        "wall_time_s",
    ];
    let row = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => json!({
            "off": a, "on": b, "change": b - a,
            "relative": if a != 0.0 { json!((b - a) / a.abs()) } else { Value::Null },
        }),
        _ => json!({ "off": a, "on": b }),
    };
    for k in keys {
        o.insert(k.into(), row(off[k].as_f64(), on[k].as_f64()));
    }
    for k in ["alignment", "rotation", "deposition"] {
        o.insert(
            format!("regime_{k}"),
            row(
                off["regime_fractions"][k].as_f64(),
                on["regime_fractions"][k].as_f64(),
            ),
        );
    }
    Value::Object(o)
}

fn io(path: &Path, e: std::io::Error) -> String {
    format!("{}: {e}", path.display())
}

/// Writes `summary.json`, the CSV series and the pictures into `dir`.
pub fn write_all(
    dir: &Path,
    r: &SpreadResult,
    frames: &[SideFrame],
) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let mut written = Vec::new();
    let mut put = |name: &str, text: String| -> Result<(), String> {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| io(&p, e))?;
        written.push(p.display().to_string());
        Ok(())
    };
    let js = serde_json::to_string_pretty(&summary(r)).map_err(|e| e.to_string())?;
    put("summary.json", js + "\n")?;
    let mut ts = String::from(
        "t_s,blade_front_x_m,kinetic_energy_J,contacts_roi_f,contact_force_mean_N,fc90_N\n",
    );
    for row in &r.series {
        ts.push_str(&format!(
            "{:.6e},{:.6e},{:.6e},{},{:.6e},{:.6e}\n",
            row[0], row[1], row[2], row[3] as u64, row[4], row[5]
        ));
    }
    put("timeseries.csv", ts)?;
    let mut mf = String::from("bin_start_s,mass_ug,complete\n");
    for (t, m, c) in &r.mass_flow_series {
        mf.push_str(&format!("{:.6e},{:.6e},{}\n", t, m * 1e9, c));
    }
    put("mass_flow.csv", mf)?;
    let mut pr = String::from("z_um,vx_mm_s,vz_mm_s,samples\n");
    for p in &r.profile {
        pr.push_str(&format!(
            "{:.3},{:.6},{:.6},{}\n",
            p.z_m * 1e6,
            p.vx_m_s * 1e3,
            p.vz_m_s * 1e3,
            p.count
        ));
    }
    put("velocity_profile.csv", pr)?;
    let mut th = String::from("z_um,speed_mm_s,theta_deg\n");
    for p in &r.theta_points {
        th.push_str(&format!(
            "{:.3},{:.6},{:.4}\n",
            p[0] * 1e6,
            p[1] * 1e3,
            p[2]
        ));
    }
    put("theta_roi_v.csv", th)?;
    let g = &r.parcels;
    let md = g.modified();
    let mut pf = String::from(
        "x_rel_blade_front_m,z_m,vx_m_s,vz_m_s,modified_vx_m_s,valid,samples,regime\n",
    );
    for iz in 0..g.nz {
        for ix in 0..g.nx {
            let k = iz * g.nx + ix;
            let (x, z) = g.centre(ix, iz);
            let reg = serde_json::to_value(r.regimes.regimes.get(k))
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default();
            pf.push_str(&format!(
                "{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{},{}\n",
                x, z, g.vx[k], g.vz[k], md.vx[k], g.valid[k], g.samples[k], reg
            ));
        }
    }
    put("velocity_field.csv", pf)?;
    let vmax = 2.0 * r.spec.process.blade_speed_m_s;
    if let Some(mid) = frames.get(frames.len() / 2) {
        let p = dir.join("side_view.png");
        plot::side_view(&p, mid, vmax, false)?;
        written.push(p.display().to_string());
    }
    if let Some(last) = frames.last() {
        let p = dir.join("contact_forces.png");
        plot::side_view(&p, last, vmax, true)?;
        written.push(p.display().to_string());
    }
    if let Some(last) = frames.last().filter(|f| f.q_per_m.is_some()) {
        let p = dir.join("charge_view.png");
        plot::charge_view(&p, last)?;
        written.push(p.display().to_string());
    }
    let p = dir.join("height_map.png");
    plot::height_map(&p, &r.height_map)?;
    written.push(p.display().to_string());
    let p = dir.join("velocity_field.png");
    plot::velocity_field(&p, &r.parcels, &r.regimes)?;
    written.push(p.display().to_string());
    let mut f = std::fs::File::create(dir.join("README.txt")).map_err(|e| io(dir, e))?;
    let _ = writeln!(
        f,
        "tribospread spread output: summary.json (every number, units in the keys), timeseries.csv, mass_flow.csv, \
         velocity_profile.csv, theta_roi_v.csv, velocity_field.csv, side_view.png, contact_forces.png, height_map.png, \
         velocity_field.png, charge_view.png (electrostatics on), and spread_*.vtp frames with spread.pvd for ParaView."
    );
    Ok(written)
}
