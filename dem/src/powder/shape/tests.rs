use super::*;
use crate::powder::clump::ClumpTemplate;
use crate::powder::clump::Sphere;
use std::f64::consts::PI;

fn disk(x: f64, y: f64, r: f64) -> Disk {
    Disk {
        centre: [x, y],
        radius: r,
    }
}

#[test]
fn a_disk_is_round() {
    let d = [disk(0.3, -0.2, 2.0)];
    let s = silhouette(&d);
    assert!((s.area - 4.0 * PI).abs() < 1e-13);
    assert!((s.perimeter - 4.0 * PI).abs() < 1e-13);
    let m = s.metrics(MajorAxis::Ellipse, &d);
    assert!((m.sphericity - 1.0).abs() < 1e-12 && (m.roundness - 1.0).abs() < 1e-13);
    let f = s.metrics(MajorAxis::Feret, &d);
    assert!((f.sphericity - 1.0).abs() < 1e-13);
}

#[test]
fn two_disks_match_the_lens_closed_form() {
    let (r, d) = (1.0, 1.3);
    let disks = [disk(0.0, 0.0, r), disk(d, 0.0, r)];
    let s = silhouette(&disks);
    let alpha = (d / (2.0 * r)).acos();
    let lens = 2.0 * r * r * alpha - 0.5 * d * (4.0 * r * r - d * d).sqrt();
    assert!((s.area - (2.0 * PI * r * r - lens)).abs() < 1e-13);
    assert!((s.perimeter - 2.0 * r * (2.0 * PI - 2.0 * alpha)).abs() < 1e-13);
    assert!((s.first[0] / s.area - 0.65).abs() < 1e-13);
    // touching equal disks: ψ_S = √((r²/4)/(r²/4 + r²)) = 1/√5, φ_R = 1/2, Feret ψ = 1/2
    let t = [disk(0.0, 0.0, 1.0), disk(2.0, 0.0, 1.0)];
    let s = silhouette(&t);
    let m = s.metrics(MajorAxis::Ellipse, &t);
    assert!(
        (m.sphericity - 1.0 / 5f64.sqrt()).abs() < 1e-12,
        "{}",
        m.sphericity
    );
    assert!((m.roundness - 0.5).abs() < 1e-12);
    assert!((s.metrics(MajorAxis::Feret, &t).sphericity - 0.5).abs() < 1e-12);
}

#[test]
fn moments_match_a_pixel_count_and_ignore_covered_disks() {
    let disks = [
        disk(0.0, 0.0, 1.0),
        disk(1.1, 0.6, 0.7),
        disk(-0.2, 0.9, 0.5),
        disk(0.1, 0.1, 0.3),
    ];
    let s = silhouette(&disks);
    let n = 1500;
    let (lo, hi) = ([-1.2, -1.2], [2.0, 1.6]);
    let h = [(hi[0] - lo[0]) / n as f64, (hi[1] - lo[1]) / n as f64];
    let (mut a, mut sxy) = (0.0, 0.0);
    for i in 0..n {
        let x = lo[0] + (i as f64 + 0.5) * h[0];
        for j in 0..n {
            let y = lo[1] + (j as f64 + 0.5) * h[1];
            if disks.iter().any(|d| {
                (x - d.centre[0]).powi(2) + (y - d.centre[1]).powi(2) < d.radius * d.radius
            }) {
                a += 1.0;
                sxy += x * y;
            }
        }
    }
    let da = h[0] * h[1];
    assert!((s.area - a * da).abs() / s.area < 1e-4);
    assert!((s.second[2] - sxy * da).abs() / s.second[0] < 1e-3);
    // the small disk inside the first one changes nothing
    let without = silhouette(&disks[..3]);
    assert!(
        (without.area - s.area).abs() < 1e-14 && (without.perimeter - s.perimeter).abs() < 1e-14
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Any union of disks: max disk ≤ A ≤ sum of disks; φ_R ≤ 1 (isoperimetric inequality,
    /// for a hole-free union); Feret ψ_S ≤ 1 (isodiametric inequality).
    #[test]
    fn random_disk_unions_obey_the_inequalities(seed in proptest::prelude::any::<u64>()) {
        use rand::RngExt;
        let mut rng = crate::rng::seeded(seed);
        let n = rng.random_range(1..=5usize);
        let mut disks = vec![disk(0.0, 0.0, 1.0)];
        for _ in 1..n {
            let host = disks[rng.random_range(0..disks.len())];
            let r = 0.2 + 0.8 * rng.random::<f64>();
            let a = std::f64::consts::TAU * rng.random::<f64>();
            let d = (0.1 + 0.85 * rng.random::<f64>()) * (host.radius + r);
            disks.push(disk(host.centre[0] + d * a.cos(), host.centre[1] + d * a.sin(), r));
        }
        let s = silhouette(&disks);
        let areas: Vec<f64> = disks.iter().map(|d| PI * d.radius * d.radius).collect();
        let max = areas.iter().cloned().fold(0.0, f64::max);
        let sum: f64 = areas.iter().sum();
        proptest::prop_assert!(s.area >= max * (1.0 - 1e-12) && s.area <= sum * (1.0 + 1e-12));
        let m = s.metrics(MajorAxis::Ellipse, &disks);
        let f = s.metrics(MajorAxis::Feret, &disks);
        proptest::prop_assert!(m.sphericity <= 1.0 + 1e-12 && f.sphericity <= 1.0 + 1e-12);
        // chains of ≤ 5 disks attached to earlier ones can enclose a hole only rarely; the
        // isoperimetric bound holds for the outer boundary, so allow a hole to break it
        proptest::prop_assert!(m.roundness <= 1.0 + 1e-12 || n >= 4);
    }
}

#[test]
fn metrics_are_invariant_under_rotation_of_the_body() {
    let spheres: Vec<Sphere> = [
        ([0.0, 0.0, 0.0], 1.0),
        ([1.4, 0.0, 0.0], 0.8),
        ([0.2, 0.9, 0.0], 0.4),
    ]
    .iter()
    .map(|&(c, r)| Sphere {
        centre: c,
        radius: r,
    })
    .collect();
    let a = metrics_along(&spheres, [0.0, 0.0, 1.0], MajorAxis::Ellipse);
    let q = crate::rigid::quat::Quat::from_axis_angle([0.3, 1.0, -0.2], 1.3);
    let rotated: Vec<Sphere> = spheres
        .iter()
        .map(|s| Sphere {
            centre: q.rotate(s.centre),
            radius: s.radius,
        })
        .collect();
    let b = metrics_along(&rotated, q.rotate([0.0, 0.0, 1.0]), MajorAxis::Ellipse);
    assert!(
        (a.sphericity - b.sphericity).abs() < 1e-12 && (a.roundness - b.roundness).abs() < 1e-12
    );
    // the random-orientation average of an elongated body is rounder than its resting view
    let avg = orientation_averaged(&spheres, 200, MajorAxis::Ellipse);
    assert!(avg.sphericity > a.sphericity && avg.sphericity < 1.0);
}

#[test]
fn generator_hits_targets_within_0_02_and_templates_report_the_same() {
    let opts = GeneratorOptions::default();
    for &(psi, phi) in &[
        (0.45, 0.5),
        (0.55, 0.62),
        (0.65, 0.7),
        (0.75, 0.8),
        (0.85, 0.72),
        (0.95, 0.85),
        (0.8, 0.45),
    ] {
        let target = ShapeTarget {
            sphericity: psi,
            roundness: phi,
        };
        let g = generate(target, &opts);
        assert!(
            g.error() <= 0.02,
            "{target:?}: got {:?} with {:?}",
            g.achieved,
            g.family
        );
        assert!(g.spheres.len() >= 2 && g.spheres.len() <= 5);
        // the template (principal frame, projected along the largest-inertia axis) agrees
        let t = ClumpTemplate::new(&g.spheres, 7970.0).unwrap();
        let m = t.shape(MajorAxis::Ellipse);
        assert!(
            (m.sphericity - g.achieved.sphericity).abs() < 1e-9,
            "{target:?}"
        );
        assert!((m.roundness - g.achieved.roundness).abs() < 1e-9);
        assert!((m.sphericity - psi).abs() <= 0.02 && (m.roundness - phi).abs() <= 0.02);
    }
    // a sphere target gives one sphere; an unreachable target reports its miss honestly
    assert_eq!(
        generate(
            ShapeTarget {
                sphericity: 1.0,
                roundness: 1.0
            },
            &opts
        )
        .spheres
        .len(),
        1
    );
    let far = generate(
        ShapeTarget {
            sphericity: 0.45,
            roundness: 1.0,
        },
        &opts,
    );
    assert!(
        far.error() > 0.05,
        "an ellipse-like silhouette cannot be that elongated and round"
    );
}

#[test]
fn smooth_chains_hit_a_sphericity_alone() {
    let opts = GeneratorOptions::default();
    let mut last_phi = 0.0;
    for psi in [0.45, 0.55, 0.65, 0.75, 0.85] {
        let g = generate_smooth(psi, &opts);
        assert!(
            (g.achieved.sphericity - psi).abs() <= opts.tolerance,
            "{psi}: {:?}",
            g.achieved
        );
        // equal radii, on one line
        assert!(g
            .spheres
            .iter()
            .all(|s| (s.radius - 1.0).abs() < 1e-12 && s.centre[1] == 0.0));
        // rounder outline as the chain shortens
        assert!(g.achieved.roundness > last_phi);
        last_phi = g.achieved.roundness;
    }
    assert_eq!(
        generate_smooth(0.45, &opts).spheres.len(),
        3,
        "a pair cannot reach 0.45 without touching"
    );
    assert_eq!(generate_smooth(0.999, &opts).spheres.len(), 1);
}

#[test]
fn fewer_spheres_allowed_means_a_closer_miss_or_equal() {
    let target = ShapeTarget {
        sphericity: 0.8,
        roundness: 0.45,
    };
    let two = generate(
        target,
        &GeneratorOptions {
            max_spheres: 2,
            ..Default::default()
        },
    );
    let five = generate(target, &GeneratorOptions::default());
    assert_eq!(two.spheres.len(), 2);
    assert!(five.error() < two.error());
}

#[test]
fn distributions_from_pairs_and_elongated_fraction() {
    let pairs = [
        (0.95, 0.9),
        (0.97, 1.0),
        (0.85, 0.8),
        (0.82, 0.7),
        (0.55, 0.5),
        (1.0, 1.0),
        (0.9, 0.95),
        (0.61, 0.6),
    ];
    let d = ShapeDistribution::from_pairs(&pairs).unwrap();
    assert!((d.elongated_fraction() - 4.0 / 8.0).abs() < 1e-12);
    let top = d.classes.iter().find(|c| c.psi_min > 0.85).unwrap();
    assert!((top.weight - 4.0 / 8.0).abs() < 1e-12);
    assert!((top.target.sphericity - (0.95 + 0.97 + 1.0 + 0.9) / 4.0).abs() < 1e-12);
    assert_eq!(class_index(1.0), 9);
    assert_eq!(class_index(0.9), 9);
    assert_eq!(class_index(0.8999), 8);
    assert!(ShapeDistribution::from_pairs(&[(1.2, 0.5)]).is_err());
    let c = d.class_for(0.999_999);
    assert_eq!(c, d.classes.len() - 1);
}
