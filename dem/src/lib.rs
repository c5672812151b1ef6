//! Discrete element engine for metal AM powders.
//!
//! Spheres with Hertz–Mindlin contacts, restitution damping, rolling and twisting resistance and
//! DMT cohesion, plus van der Waals, capillary and contact-potential terms — every term one row
//! of one registry ([`contact::terms`]) —, infinite planes and a moving blade with their motion
//! law and electrical condition ([`walls`]), a cell-list Verlet neighbour list with periodic
//! axes ([`neighbor`]), triboelectric charging and relaxation ([`charge`]) and electrostatic
//! field forces ([`field`]), VTK/CSV output and checkpoints ([`output`], [`checkpoint`]),
//! LAMMPS data files ([`lammps_data`]) and TOML scenarios ([`scenario`]).
//!
//! The state of a run is a [`world::World`]; [`pipeline`] advances it by velocity Verlet, one
//! step being the named stages integrate → neighbors → pairs → walls → field → clumps → charge →
//! integrate ([`pipeline::STEP`]; deterministic, bit-identical for any number of threads).
//!
//! ```
//! use dem::prelude::*;
//! use dem::charge::ChargeModel;
//! use dem::laws::charge::CondenserModel;
//! let domain = Domain { lo: [0.0; 3], hi: [1e-3; 3], periodic: [true, true, false] };
//! let mut b = WorldBuilder::new(domain);
//! let steel = b.material(Material::new("SUS304", 7970.0, 193e9, 0.265).softened(193e6));
//! b.default_pair(PairProps { restitution: 0.3, sliding_friction: 0.4, rolling_friction: 0.1, surface_energy: 0.013 });
//! b.sphere(steel, [5e-4, 5e-4, 4.9e-5], 50e-6);
//! b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], steel));
//! let mut world = b.build().unwrap();
//! // the charge stage (the floor grounded) and the field stage join the step
//! let mut charge = ChargeModel::new(CondenserModel { efficiency: 1.0, contact_potential_v: 0.5, gap_m: 300e-9 }, 5710.5);
//! charge.grounded = vec!["floor".into()];
//! world.enable_charge(charge).unwrap();
//! world.enable_field(dem::field::FieldSpec::default()).unwrap();
//! world.run(200, 100, |w| println!("t = {:.3e} s, KE = {:.3e} J", w.time, w.spheres.kinetic_energy())).unwrap();
//! assert_eq!(world.walls[0].electric, dem::walls::Electric::Grounded);
//! assert!(world.spheres.charge[0] != 0.0, "the contact with the floor charged the sphere");
//! ```

pub mod cells;
pub mod charge;
pub mod checkpoint;
pub mod contact;
pub mod export;
pub mod export_liggghts;
pub mod field;
pub mod lammps_data;
pub mod laws;
pub mod material;
pub mod measure;
pub mod neighbor;
pub mod output;
pub mod particles;
pub mod pipeline;
pub mod powder;
pub mod rigid;
pub mod rng;
pub mod scenario;
pub mod state;
pub mod vec3;
pub mod walls;
pub mod world;

/// The types needed to build and run a world.
pub mod prelude {
    pub use crate::contact::{ContactModel, DampingLaw, RollingLaw};
    pub use crate::material::{Material, PairProps};
    pub use crate::neighbor::Domain;
    pub use crate::particles::Spheres;
    pub use crate::walls::Wall;
    pub use crate::world::{StabilityError, World, WorldBuilder};
}
