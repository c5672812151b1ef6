use super::*;
use crate::laws::COULOMB_K;

fn point(q: f64, xq: Vec3, x: Vec3) -> Vec3 {
    let d = sub(x, xq);
    let r2 = dot(d, d);
    let s = COULOMB_K * q / (r2 * r2.sqrt());
    [s * d[0], s * d[1], s * d[2]]
}

/// A near-field kernel's field from random sources with floor images at the first source
/// (masked out with its image) and a cutoff that drops some, against the point-charge sum, for
/// each source count in `sizes`: `kernel(sx, sy, sz, sq, sh, x0, rc2, nrm)`.
#[cfg(target_arch = "x86_64")]
#[allow(clippy::type_complexity)]
fn near_kernel_equals_the_point_charge_sum(
    seed: u64,
    sizes: &[usize],
    kernel: impl Fn(&[f64], &[f64], &[f64], &[f64], &[f64], Vec3, f64, Vec3) -> Vec3,
) {
    let mut rng = crate::rng::seeded(seed);
    let mut rnd = || rand::RngExt::random::<f64>(&mut rng);
    let nrm = [0.0, 0.0, 1.0];
    for &m in sizes {
        let src: Vec<(Vec3, f64)> = (0..m)
            .map(|_| {
                let x = [1e-4 * rnd(), 1e-4 * rnd(), 2e-5 + 1e-4 * rnd()];
                (x, (rnd() - 0.5) * 1e-14)
            })
            .collect();
        let col = |k: usize| src.iter().map(|(x, _)| x[k]).collect::<Vec<_>>();
        let (sx, sy, sz) = (col(0), col(1), col(2));
        let sq: Vec<f64> = src.iter().map(|s| s.1).collect();
        let sh = sz.clone(); // heights above the plane z = 0
        let x0 = src[0].0;
        let rc2 = 0.8e-4 * 0.8e-4;
        let got = kernel(&sx, &sy, &sz, &sq, &sh, x0, rc2, nrm);
        let mut e = [0.0; 3];
        for (x, q) in &src {
            let d = sub(x0, *x);
            let r2 = dot(d, d);
            if r2 == 0.0 || r2 > rc2 {
                continue;
            }
            let xm = [x[0], x[1], -x[2]];
            let (f, g) = (point(*q, *x, x0), point(-*q, xm, x0));
            e = [e[0] + f[0] + g[0], e[1] + f[1] + g[1], e[2] + f[2] + g[2]];
        }
        let scale = dot(e, e).sqrt().max(1e-30);
        for k in 0..3 {
            assert!(
                (got[k] - e[k]).abs() <= 1e-13 * scale,
                "m {m}: {got:?} vs {e:?}"
            );
        }
    }
}

/// The eight-wide near-field kernel (where the processor has it) equals the point-charge
/// sum with images and the cutoff to round-off, for every tail length.
#[test]
#[cfg(target_arch = "x86_64")]
fn wide_near_kernel_equals_the_point_charge_sum() {
    if !wide_kernel() {
        return;
    }
    near_kernel_equals_the_point_charge_sum(
        5,
        &[1, 7, 8, 9, 18, 33],
        |sx, sy, sz, sq, sh, x0, rc2, nrm| unsafe {
            super::kernels::avx512::near_sum::<true>(sx, sy, sz, sq, sh, x0, rc2, nrm)
        },
    );
}

/// The four-wide near-field kernel (where the processor has AVX2 and FMA) equals the
/// point-charge sum with images and the cutoff to round-off (a source and its image share
/// one division).
#[test]
#[cfg(target_arch = "x86_64")]
fn quad_near_kernel_equals_the_point_charge_sum() {
    if !super::kernels::quad_kernel() {
        return;
    }
    near_kernel_equals_the_point_charge_sum(
        7,
        &[4, 8, 12, 32],
        |sx, sy, sz, sq, sh, x0, rc2, nrm| unsafe {
            super::kernels::avx2::near_quads::<true>(sx, sy, sz, sq, sh, x0, rc2, nrm)
        },
    );
}

/// A cell's expansion converges to the direct field of its charges like (a/r)³, and its
/// mirror equals the expansion of the mirrored charges.
#[test]
fn expansion_matches_point_charges_and_mirrors() {
    let c = [0.1, -0.2, 0.3];
    let src = [
        ([0.12, -0.21, 0.33], 1.0e-12),
        ([0.07, -0.18, 0.29], -2.0e-12),
        ([0.11, -0.24, 0.27], 0.5e-12),
    ];
    let mut m = Multipole {
        c,
        ..Default::default()
    };
    for (x, q) in src {
        m.add(q, sub(x, c));
    }
    let mut last = f64::INFINITY;
    for &dist in &[0.2, 0.4, 0.8, 1.6] {
        let x = [c[0] + dist * 0.6, c[1] + dist * 0.48, c[2] + dist * 0.64];
        let mut e = [0.0; 3];
        for (xs, q) in src {
            let f = point(q, xs, x);
            e = [e[0] + f[0], e[1] + f[1], e[2] + f[2]];
        }
        let a = m.field(sub(x, c));
        let err = dot(sub(a, e), sub(a, e)).sqrt() / dot(e, e).sqrt();
        // third order: the error falls ~8x per doubling of the distance
        assert!(err < last / 6.0, "dist {dist}: error {err} after {last}");
        last = err;
    }
    assert!(last < 5e-4, "{last}");
    // mirror in the plane through p0 with normal n
    let p0 = [0.0, 0.0, -0.1];
    let n = [0.0, 0.6, 0.8];
    let mi = m.mirrored(p0, n);
    let x = [0.9, 0.4, 1.2];
    let mut e = [0.0; 3];
    for (xs, q) in src {
        let h = dot(sub(xs, p0), n);
        let xm = [
            xs[0] - 2.0 * h * n[0],
            xs[1] - 2.0 * h * n[1],
            xs[2] - 2.0 * h * n[2],
        ];
        let f = point(-q, xm, x);
        e = [e[0] + f[0], e[1] + f[1], e[2] + f[2]];
    }
    let a = mi.field(sub(x, mi.c));
    let err = dot(sub(a, e), sub(a, e)).sqrt() / dot(e, e).sqrt();
    assert!(err < 1e-3, "mirror error {err}");
}

/// A random bed of `n` spheres in [0, l]² × [z0, z0 + hz], a fraction of them uncharged.
fn random_bed(n: usize, l: f64, hz: f64, seed: u64) -> (Vec<Vec3>, Vec<f64>) {
    let mut rng = crate::rng::seeded(seed);
    let mut rnd = || rand::RngExt::random::<f64>(&mut rng);
    let mut x = Vec::with_capacity(n);
    let mut q = Vec::with_capacity(n);
    for _ in 0..n {
        x.push([l * rnd(), l * rnd(), 2e-5 + hz * rnd()]);
        // one in eight uncharged (targets that are not sources: the one-sided sum)
        let c = if rnd() < 0.125 {
            0.0
        } else {
            (rnd() - 0.5) * 2e-14
        };
        q.push(c);
    }
    (x, q)
}

#[allow(clippy::too_many_arguments)]
fn evaluate(
    domain: &Domain,
    x: &[Vec3],
    q: &[f64],
    n_targets: usize,
    cutoff: f64,
    cells: f64,
    plane: Option<(Vec3, Vec3)>,
    k: Kernels,
) -> (Vec<Vec3>, u64) {
    let mut g = MultipoleGrid::default();
    g.build(domain, x, q, n_targets, cutoff, cells, plane);
    let mut out = Vec::new();
    g.fields(cutoff, 0.4, plane, n_targets, &mut out, k);
    (out, g.near_evals)
}

/// max over particles of |a − b| / |b| (particles with a nonzero field).
fn max_rel(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(_, y)| dot(**y, **y) > 0.0)
        .map(|(x, y)| {
            let d = sub(*x, *y);
            (dot(d, d) / dot(*y, *y)).sqrt()
        })
        .fold(0.0, f64::max)
}

/// The symmetric near sum (each source pair once, to both) equals the one-sided sum (every
/// target summing its sources) to round-off: with a grounded plane and without, bounded and
/// periodic axes, periodic axes of fewer than five cells (minimum image), targets without a
/// charge, on the wide and on the portable kernels. The blade-image case (sources that are
/// not targets) keeps the one-sided sum.
#[test]
fn symmetric_near_sum_equals_the_one_sided_sum() {
    let plane = Some(([0.0; 3], [0.0, 0.0, 1.0]));
    let cases = [
        // (period in x and y or bounded, cutoff, cells per cutoff, plane)
        ("bounded, plane", [false, false], 3e-4, 3.0, plane),
        ("periodic x y, plane", [true, true], 3e-4, 3.0, plane),
        ("periodic x, no plane", [true, false], 3e-4, 3.0, None),
        // 1.6 mm period, cells of 0.4 mm: four cells per period (minimum image)
        (
            "periodic, 4 cells (minimum image)",
            [true, true],
            6e-4,
            1.5,
            plane,
        ),
    ];
    let l = 1.6e-3;
    let (x, q) = random_bed(1500, l, 6e-4, 11);
    let n = x.len();
    for (name, per, cutoff, cells, plane) in cases {
        let domain = Domain {
            lo: [0.0; 3],
            hi: [l, l, 1e-3],
            periodic: [per[0], per[1], false],
        };
        for wide in [true, false] {
            let k = |symmetric| Kernels {
                wide,
                symmetric,
                eight_wide: true,
            };
            let (one, n1) = evaluate(&domain, &x, &q, n, cutoff, cells, plane, k(false));
            let (sym, n2) = evaluate(&domain, &x, &q, n, cutoff, cells, plane, k(true));
            let e = max_rel(&sym, &one);
            eprintln!("{name} wide {wide}: {e:.2e} visits {n1} -> {n2}");
            assert!(
                e <= 1e-12,
                "{name}, wide {wide}: max relative difference {e:.2e}"
            );
            assert!(n2 < n1, "{name}: pair visits {n2} vs {n1}");
            // the field is not trivially small: every charged target sees others
            assert!(sym.iter().filter(|v| dot(**v, **v) > 0.0).count() > n * 9 / 10);
        }
    }
    // sources that are not targets (the blade's images): one-sided, whatever is asked
    let domain = Domain {
        lo: [0.0; 3],
        hi: [l, l, 1e-3],
        periodic: [true, true, false],
    };
    let mut qs = vec![0.0; n];
    let mut xs = x.clone();
    for i in 0..n {
        xs.push([x[i][0], x[i][1], -x[i][2]]);
        qs.push(-q[i]);
    }
    let k = |symmetric| Kernels {
        wide: true,
        symmetric,
        eight_wide: true,
    };
    let (a, _) = evaluate(&domain, &xs, &qs, n, 3e-4, 3.0, None, k(true));
    let (b, _) = evaluate(&domain, &xs, &qs, n, 3e-4, 3.0, None, k(false));
    assert_eq!(a, b);
}

/// 1500 random charges (seed `seed`) in a 1.6 mm square bed, periodic in x and y, over the
/// plane z = 0 that holds their images.
#[allow(clippy::type_complexity)]
fn bed_over_a_plane(seed: u64) -> (Vec<Vec3>, Vec<f64>, Domain, Option<(Vec3, Vec3)>) {
    let l = 1.6e-3;
    let (x, q) = random_bed(1500, l, 6e-4, seed);
    let domain = Domain {
        lo: [0.0; 3],
        hi: [l, l, 1e-3],
        periodic: [true, true, false],
    };
    (x, q, domain, Some(([0.0; 3], [0.0, 0.0, 1.0])))
}

/// The wide (AVX-512) and the portable (SSE2 and scalar) kernels give the same field to
/// round-off, symmetric and one-sided.
#[test]
fn wide_and_portable_kernels_agree() {
    if !wide_kernel() && !super::kernels::quad_kernel() {
        return;
    }
    let (x, q, domain, plane) = bed_over_a_plane(5);
    // eight-wide where the processor has AVX-512F, and four-wide (AVX2) on it too
    for eight_wide in [true, false] {
        for symmetric in [true, false] {
            let k = |wide| Kernels {
                wide,
                symmetric,
                eight_wide,
            };
            let n = x.len();
            let (w, _) = evaluate(&domain, &x, &q, n, 3e-4, 3.0, plane, k(true));
            let (p, _) = evaluate(&domain, &x, &q, n, 3e-4, 3.0, plane, k(false));
            let e = max_rel(&w, &p);
            assert!(
                e <= 1e-12,
                "eight-wide {eight_wide}, symmetric {symmetric}: {e:.2e}"
            );
        }
    }
}

/// Every `[field] kernel` choice gives the portable kernel's field to round-off, through the
/// entry point the field stage calls; the names are the documented scenario keys.
#[test]
fn every_kernel_option_equals_the_portable_result() {
    let (x, q, domain, plane) = bed_over_a_plane(7);
    let n = x.len();
    let run = |kernel: FieldKernel| {
        let mut g = MultipoleGrid::default();
        g.build(&domain, &x, &q, n, 3e-4, 3.0, plane);
        let mut out = Vec::new();
        g.fields(3e-4, 0.4, plane, n, &mut out, kernel.kernels());
        out
    };
    let portable = run(FieldKernel::Portable);
    assert!(portable.iter().filter(|v| dot(**v, **v) > 0.0).count() > n * 9 / 10);
    for kernel in FieldKernel::ALL {
        let e = max_rel(&run(kernel), &portable);
        assert!(e <= 1e-12, "{kernel:?}: {e:.2e}");
    }
    #[derive(serde::Deserialize)]
    struct Table {
        kernel: FieldKernel,
    }
    let names = [
        "auto",
        "portable",
        "one-sided",
        "portable-one-sided",
        "four-wide",
    ];
    for (name, kernel) in names.iter().zip(FieldKernel::ALL) {
        let t: Table = toml::from_str(&format!("kernel = \"{name}\"")).unwrap();
        assert_eq!(t.kernel, kernel);
    }
    assert!(toml::from_str::<Table>("kernel = \"fast\"").is_err());
}
