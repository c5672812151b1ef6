//! Bit-identical results for 1 and 2 threads, and checkpoint/restart that continues
//! bit-identically.

mod common;

use common::{assert_same_spheres, run_on_threads};
use dem::prelude::*;

fn bed(n_side: usize) -> World {
    let r = 40e-6;
    let l = 3.0 * r * n_side as f64;
    let mut b = WorldBuilder::new(Domain {
        lo: [0.0; 3],
        hi: [l, l, 10.0 * l],
        periodic: [true, true, false],
    });
    let p = b.material(Material::new("powder", 7970.0, 193e9, 0.265).softened(193e6));
    let steel = b.material(Material::new("steel", 8060.0, 203e9, 0.275).softened(203e6));
    let props = PairProps {
        restitution: 0.3,
        sliding_friction: 0.4,
        rolling_friction: 0.1,
        surface_energy: 0.013,
    };
    b.default_pair(props);
    b.model(ContactModel {
        twisting: true,
        ..ContactModel::default()
    });
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for k in 0..4 {
        for j in 0..n_side {
            for i in 0..n_side {
                let x = [
                    (i as f64 + 0.5) * 3.0 * r,
                    (j as f64 + 0.5) * 3.0 * r,
                    (k as f64 + 0.5) * 3.0 * r,
                ];
                b.sphere_with(
                    p,
                    x,
                    [0.02 * (rnd() - 0.5), 0.02 * (rnd() - 0.5), -0.05],
                    [0.0; 3],
                    r * (0.6 + 0.4 * rnd()),
                );
            }
        }
    }
    b.wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0], steel));
    b.wall(Wall::blade(
        "blade",
        [0.0, 0.0, 13.0 * r],
        [2.0 * r, l, 20.0 * r],
        [0.5, 0.0, -1.0],
        steel,
    ));
    b.sort_every(300);
    b.build().unwrap()
}

fn run_with(threads: usize, steps: u64) -> World {
    run_on_threads(threads, steps, || bed(12))
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    let a = run_with(1, 1500);
    let b = run_with(2, 1500);
    assert!(a.stats.contacts > 0, "the bed must be in contact");
    assert!(a.nlist.builds > 1, "the list must have been rebuilt");
    assert_same_spheres(&a, &b);
    assert_eq!(a.stats.contacts, b.stats.contacts);
}

#[test]
fn restart_continues_bit_identically() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut straight = bed(8);
        for _ in 0..600 {
            straight.step().unwrap();
        }
        let bytes = dem::checkpoint::to_bytes(&straight).unwrap();
        for _ in 0..700 {
            straight.step().unwrap();
        }
        let mut resumed = dem::checkpoint::from_bytes(&bytes).unwrap();
        assert_eq!(resumed.step, 600);
        for _ in 0..700 {
            resumed.step().unwrap();
        }
        assert_same_spheres(&straight, &resumed);
        assert_eq!(straight.time.to_bits(), resumed.time.to_bits());
    });
}

#[test]
fn corrupt_checkpoint_is_an_error_not_a_panic() {
    assert!(dem::checkpoint::from_bytes(b"garbage").is_err());
    let w = bed(4);
    let mut bytes = dem::checkpoint::to_bytes(&w).unwrap();
    bytes.truncate(bytes.len() / 2);
    assert!(dem::checkpoint::from_bytes(&bytes).is_err());
}

#[test]
fn contact_force_visitor_matches_the_step_forces_and_leaves_the_state() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut w = bed(6);
        for _ in 0..800 {
            w.step().unwrap();
        }
        // sum of visited forces + gravity + walls == the forces of the last evaluation
        let n = w.spheres.len();
        let mut f = vec![[0.0f64; 3]; n];
        for i in 0..n {
            for k in 0..3 {
                f[i][k] = w.spheres.mass[i] * w.gravity[k];
            }
        }
        let mut count = 0;
        w.for_each_contact_force(|i, j, fi, _| {
            count += 1;
            for k in 0..3 {
                f[i][k] += fi[k];
                f[j][k] -= fi[k];
            }
        });
        w.for_each_wall_contact_force(|i, _, fi, _| {
            for k in 0..3 {
                f[i][k] += fi[k];
            }
        });
        assert!(count > 0);
        // the visitor evaluates without advancing springs: compare with compute_forces on a copy
        let mut copy = w.clone();
        copy.prepare().unwrap();
        copy.compute_forces();
        for i in 0..n {
            for k in 0..3 {
                let a = f[i][k];
                let b = copy.spheres.force[i][k];
                assert!(
                    (a - b).abs() <= 1e-9 * (b.abs() + 1e-12),
                    "particle {i}: {a} vs {b}"
                );
            }
        }
        let before = dem::checkpoint::to_bytes(&w).unwrap();
        w.for_each_contact_force(|_, _, _, _| {});
        assert_eq!(
            before,
            dem::checkpoint::to_bytes(&w).unwrap(),
            "the visitor must not change the state"
        );
    });
}
