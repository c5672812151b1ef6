//! The DEM spreading simulator ([`crate::spread`]) seen through the loop's [`Simulator`] trait.
//!
//! A [`ModelConfig`] becomes a spreading scenario: the preset of the powder's name (`ga`,
//! `prep`) at the chosen scale and seed, electrostatics off, and
//! * the declared cohesion: the engine has no van der Waals term, so the declared rough-vdW
//!   attraction enters as the lumped DMT γ that gives the same pull-off at the median particle
//!   ([`super::effect::declared_equivalent_surface_energy`]) — not the paper's calibrated γ;
//! * the declared friction of the powder model (sliding and rolling);
//! * `surface_energy` γ replaces that DMT γ; `friction` sets χs with χr scaled by the declared
//!   ratio;
//! * `electrostatic_charge` q/m: electrostatics on, every particle given q/m of random sign
//!   (a tribocharged powder of one material charges both ways) before settling, held on the
//!   cores — contact charging off (`charging_efficiency = 0`) and no leak through the films
//!   (`dc_resistivity_ohm_m = 1e14`, leak time π ε0 ρ ≈ 3e3 s) — so that the strength is the
//!   retained q/m the loop means; capped at air breakdown per particle; image charges in the
//!   grounded plate, field forces with the engine's cutoff;
//! * `capillary_bridges` RH: `[capillary] relative_humidity` (the engine's Willett bridge with
//!   the Kelvin volume), contact angle of the declared model, asperity gap = its rms roughness
//!   (as in the surrogate); the engine admits RH ≤ 0.95, higher strengths fail and are dropped;
//! * the declared shape, and `shape` f: the powder's own shape distribution (the preset's
//!   multi-sphere clump classes, `data/powders/<name>.toml`) with its elongated classes
//!   re-weighted to the number fraction f (`powder.elongated_fraction`); f = 0 runs spheres
//!   (the declared model of the paper's powders: a round powder).
//!
//! Observables: packing density (eq 3), Sa (eq 4), the avalanche angle of the pile during
//! spreading, mass flow through RoI-v (mean and sd per bin), contact force in RoI-f (mean and
//! F_c-90). A quick-scale run takes minutes on two cores: a loop over it is a batch job (few
//! grid points, one seed), not a test.

use super::effect::{declared_equivalent_surface_energy, Effect};
use super::model::ModelConfig;
use super::observable::{Observable, Observables};
use super::simulator::Simulator;
use crate::spread::config::{Electrostatics, Scale, SpreadSpec};

/// DC resistivity that holds an imposed charge on the cores for the whole run (leak time
/// π ε0 ρ ≈ 2.8e3 s), Ω·m; the engine's admissible maximum.
pub const HELD_CHARGE_RESISTIVITY_OHM_M: f64 = 1e14;

/// The spreading simulator at one scale.
#[derive(Clone, Debug)]
pub struct SpreadSimulator {
    pub scale: Scale,
    name: String,
}

impl SpreadSimulator {
    pub fn new(scale: Scale) -> Self {
        SpreadSimulator {
            scale,
            name: format!("spread (DEM, scale {})", scale.name()),
        }
    }

    /// The scenario a configuration runs as.
    pub fn scenario(&self, config: &ModelConfig, seed: u64) -> Result<SpreadSpec, String> {
        let p = &config.powder;
        let mut spec = SpreadSpec::preset(&p.name).map_err(|e| {
            format!(
                "spread simulator: no spreading preset for powder '{}': {}",
                p.name, e.0
            )
        })?;
        spec.scale = self.scale;
        spec.seed = seed;
        spec.electrostatics = Electrostatics::Off;
        spec.powder.density_kg_m3 = p.density_kg_m3;
        spec.powder.sliding_friction = p.sliding_friction;
        spec.powder.rolling_friction = p.rolling_friction;
        spec.powder.surface_energy_j_m2 = declared_equivalent_surface_energy(p);
        // the powder's own morphology (clump classes of the preset), re-weighted below
        let shape_distribution = spec.powder.shape.clone();
        let mut elongated = p.elongated_fraction;
        for e in &config.effects {
            match e.effect {
                Effect::SurfaceEnergy => spec.powder.surface_energy_j_m2 = e.strength,
                Effect::Friction => {
                    let ratio = if p.sliding_friction > 0.0 {
                        p.rolling_friction / p.sliding_friction
                    } else {
                        0.0
                    };
                    spec.powder.sliding_friction = e.strength;
                    spec.powder.rolling_friction = ratio * e.strength;
                }
                Effect::ElectrostaticCharge => {
                    if e.strength > 0.0 {
                        spec.electrostatics = Electrostatics::On;
                        spec.charge.charging_efficiency = Some(0.0);
                        spec.charge.dc_resistivity_ohm_m = Some(HELD_CHARGE_RESISTIVITY_OHM_M);
                        spec.charge.initial_q_per_m_c_kg = e.strength;
                        spec.charge.initial_bipolar = true;
                        spec.charge.breakdown = true;
                    }
                }
                Effect::CapillaryBridges => {
                    spec.capillary.relative_humidity = e.strength;
                    spec.capillary.contact_angle_deg = p.water_contact_angle_rad.to_degrees();
                    spec.capillary.asperity_m = p.roughness_rms_m;
                }
                Effect::Shape => elongated = e.strength,
            }
        }
        if elongated > 0.0 {
            if shape_distribution == "spheres" {
                return Err(format!(
                    "spread simulator: the preset of powder '{}' has no shape distribution to give an elongated fraction {elongated}",
                    p.name
                ));
            }
            spec.powder.shape = shape_distribution;
            spec.powder.elongated_fraction = Some(elongated);
        } else {
            spec.powder.shape = "spheres".into();
            spec.powder.elongated_fraction = None;
        }
        spec.validate()?;
        Ok(spec)
    }
}

impl Simulator for SpreadSimulator {
    fn name(&self) -> &str {
        &self.name
    }

    fn observables(&self) -> Vec<Observable> {
        vec![
            Observable::PackingDensity,
            Observable::Sa,
            Observable::AvalancheAngle,
            Observable::MassFlowMean,
            Observable::MassFlowSd,
            Observable::ContactForceMean,
            Observable::Fc90,
        ]
    }

    fn observe(&self, config: &ModelConfig, seed: u64) -> Result<Observables, String> {
        let spec = self.scenario(config, seed)?;
        let (r, _) = crate::spread::run(&spec, None, &mut |_| {})?;
        let mut o = Observables::new();
        o.set(Observable::PackingDensity, r.packing.fraction);
        o.set(Observable::Sa, r.sa_m);
        if let Some(a) = r.avalanche_deg {
            o.set(Observable::AvalancheAngle, a.to_radians());
        }
        o.set(Observable::MassFlowMean, r.mass_flow.mean_kg);
        o.set(Observable::MassFlowSd, r.mass_flow.sd_kg);
        o.set(Observable::ContactForceMean, r.force.mean_n);
        o.set(Observable::Fc90, r.force.fc90_mean_n);
        Ok(o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::model::PowderModel;

    #[test]
    fn configurations_map_onto_scenarios() {
        let s = SpreadSimulator::new(Scale::Quick);
        let c = ModelConfig::declared(PowderModel::ga());
        let spec = s.scenario(&c, 9).unwrap();
        assert_eq!(spec.seed, 9);
        assert_eq!(spec.powder.shape, "spheres");
        // not the paper's calibrated 0.013 J/m²: the declared rough-vdW equivalent
        let g = declared_equivalent_surface_energy(&c.powder);
        assert_eq!(spec.powder.surface_energy_j_m2, g);
        assert!(g < 1e-3, "{g}");
        let spec = s.scenario(&c.with(Effect::Friction, 0.6), 1).unwrap();
        assert_eq!(spec.powder.sliding_friction, 0.6);
        assert!((spec.powder.rolling_friction - 0.6 * 0.36 / 0.43).abs() < 1e-12);
        let spec = s
            .scenario(&c.with(Effect::ElectrostaticCharge, 1e-5), 1)
            .unwrap();
        assert_eq!(spec.electrostatics, Electrostatics::On);
        assert_eq!(spec.charge.initial_q_per_m_c_kg, 1e-5);
        assert_eq!(spec.charge.charging_efficiency, Some(0.0));
        assert!(spec.charge.initial_bipolar);
        // the declared strength (0) leaves electrostatics off
        let spec = s
            .scenario(&c.with(Effect::ElectrostaticCharge, 0.0), 1)
            .unwrap();
        assert_eq!(spec.electrostatics, Electrostatics::Off);
        let spec = s
            .scenario(&c.with(Effect::CapillaryBridges, 0.5), 1)
            .unwrap();
        assert_eq!(spec.capillary.relative_humidity, 0.5);
        assert!((spec.capillary.contact_angle_deg - 40.0).abs() < 1e-9);
        assert_eq!(spec.capillary.asperity_m, c.powder.roughness_rms_m);
        // beyond the engine's RH limit: an error, not a panic
        assert!(s
            .scenario(&c.with(Effect::CapillaryBridges, 0.99), 1)
            .is_err());
        // shape: the powder's own clump classes re-weighted to the elongated fraction
        let spec = s.scenario(&c.with(Effect::Shape, 0.3), 1).unwrap();
        assert_ne!(spec.powder.shape, "spheres");
        assert_eq!(spec.powder.elongated_fraction, Some(0.3));
        let shapes =
            crate::spread::powder::shapes(&spec.powder.shape, spec.powder.elongated_fraction)
                .unwrap();
        assert!((shapes.elongated_fraction() - 0.3).abs() < 1e-12);
    }
}
