//! Discrete element engine for metal AM powders.
//!
//! Spheres with Hertz–Mindlin contacts, restitution damping, rolling and twisting resistance and
//! DMT cohesion ([`contact`]), infinite planes and a moving blade ([`walls`]), a cell-list Verlet
//! neighbour list with periodic axes ([`neighbor`]), velocity-Verlet integration in a
//! deterministic, rayon-parallel step ([`world`]), VTK/CSV output and checkpoints ([`output`],
//! [`checkpoint`]), LAMMPS data files ([`lammps_data`]) and TOML scenarios ([`scenario`]).
//!
//! ```no_run
//! use dem::prelude::*;
//! let domain = Domain { lo: [0.0; 3], hi: [1e-3; 3], periodic: [true, true, false] };
//! let mut b = WorldBuilder::new(domain);
//! let steel = b.material(Material::new("SUS304", 7970.0, 193e9, 0.265).softened(193e6));
//! b.default_pair(PairProps { restitution: 0.3, sliding_friction: 0.4, rolling_friction: 0.1, surface_energy: 0.013 });
//! b.sphere(steel, [5e-4, 5e-4, 1e-4], 50e-6);
//! b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], steel));
//! let mut world = b.build().unwrap();
//! world.run(1000, 100, |w| println!("t = {:.3e} s, KE = {:.3e} J", w.time, w.spheres.kinetic_energy())).unwrap();
//! ```

pub mod cells;
pub mod charge;
pub mod checkpoint;
pub mod contact;
pub mod field;
pub mod lammps_data;
pub mod laws;
pub mod material;
pub mod measure;
pub mod neighbor;
pub mod output;
pub mod particles;
pub mod powder;
pub mod rigid;
pub mod rng;
pub mod scenario;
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
