//! Clumps and spheres mixed (the GA shape mix, rain-inserted) in a periodic bed with a floor and
//! a moving blade, particles re-ordered every 200 steps: 1 and 2 threads are bit-identical, and
//! a run resumed from a checkpoint continues bit-identically.

use dem::powder::{insert, Powder};
mod common;

use common::{assert_same_spheres, run_on_threads};
use dem::prelude::*;
use dem::world::Placed;

fn bed() -> World {
    let powder = Powder::preset("ga").unwrap();
    let library = powder.shape_library().unwrap();
    let templates = library.templates();
    let mut rng = dem::rng::seeded(3);
    let mut draws = powder.draw_count(150, &mut rng);
    for d in draws.iter_mut() {
        d.diameter = d.diameter.clamp(40e-6, 90e-6);
    }
    let l = 0.6e-3;
    let region = insert::Region {
        min: [0.15e-3, 0.0, 0.0],
        max: [l, l, 0.4e-3],
    };
    let mut opts = insert::RainOptions::new(region);
    opts.velocity = [0.0, 0.0, -0.5];
    opts.fill_fraction = 0.25;
    let placed = insert::rain(&templates, &draws, &opts, &mut rng).unwrap();
    assert!(placed.not_placed.is_empty());
    let top = placed.region.max[2];
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [l, l, top + 1e-3],
        periodic: [true, true, false],
    });
    let p = b.material(Material::new("powder", 7970.0, 193e9, 0.265).softened(193e6));
    let steel = b.material(Material::new("steel", 8060.0, 203e9, 0.275).softened(203e6));
    b.default_pair(PairProps {
        restitution: 0.3,
        sliding_friction: 0.4,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    });
    b.model(ContactModel {
        twisting: true,
        ..ContactModel::default()
    });
    let what = b.insertion(p, &placed, &templates);
    let clumps = what
        .iter()
        .filter(|w| matches!(w, Placed::Clump(_)))
        .count();
    assert!(clumps > 50 && clumps < 150, "{clumps} clumps of 150");
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], steel));
    b.wall(Wall::blade(
        "blade",
        [0.0, 0.0, 0.05e-3],
        [0.1e-3, l, 0.6e-3],
        [0.3, 0.0, -0.1],
        steel,
    ));
    b.sort_every(200);
    b.build().unwrap()
}

fn run_with(threads: usize, steps: u64) -> World {
    run_on_threads(threads, steps, || bed())
}

fn same_bits(a: &World, b: &World) {
    assert_same_spheres(a, b);
    assert_eq!(a.clumps.len(), b.clumps.len());
    for (x, y) in a.clumps.state.iter().zip(b.clumps.state.iter()) {
        // bit equality of every field (PartialEq on f64 would pass −0.0 == 0.0)
        let bits = |s: &dem::rigid::body::BodyState| {
            let mut v: Vec<u64> = Vec::new();
            v.extend(s.position.iter().map(|c| c.to_bits()));
            v.extend(s.velocity.iter().map(|c| c.to_bits()));
            v.extend(s.angular_momentum.iter().map(|c| c.to_bits()));
            let q = s.orientation;
            v.extend([q.w, q.x, q.y, q.z].iter().map(|c| c.to_bits()));
            v
        };
        assert_eq!(bits(x), bits(y));
    }
    assert_eq!(a.clumps.member, b.clumps.member);
}

#[test]
fn clumps_one_and_two_threads_are_bit_identical() {
    let a = run_with(1, 3000);
    let b = run_with(2, 3000);
    assert!(a.stats.contacts > 0, "the bed must be in contact");
    assert!(a.last_sort > 0, "particles must have been re-ordered");
    same_bits(&a, &b);
    assert_eq!(a.stats.contacts, b.stats.contacts);
}

#[test]
fn clumps_restart_continues_bit_identically() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut straight = bed();
        for _ in 0..1500 {
            straight.step().unwrap();
        }
        let bytes = dem::checkpoint::to_bytes(&straight).unwrap();
        let contact_mass = straight.contact_mass().to_vec();
        for _ in 0..1500 {
            straight.step().unwrap();
        }
        let mut resumed = dem::checkpoint::from_bytes(&bytes).unwrap();
        assert_eq!(resumed.step, 1500);
        assert_eq!(resumed.contact_mass(), &contact_mass[..]);
        for _ in 0..1500 {
            resumed.step().unwrap();
        }
        same_bits(&straight, &resumed);
        assert!(straight.clumps.len() > 50);
    });
}
