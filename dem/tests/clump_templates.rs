//! Clump templates from a file: mass and inertia of a two-sphere template against the closed
//! form, one-line errors that name the place, and sampled template fractions against the file.

use dem::powder::shape::MajorAxis;
use dem::powder::templates::TemplateSet;
use dem::powder::Powder;
use std::f64::consts::PI;

/// ∫_a^b Σ c_k s^k ds for a polynomial with coefficients `c` (lowest power first).
fn poly_integral(c: &[f64], a: f64, b: f64) -> f64 {
    c.iter()
        .enumerate()
        .map(|(k, ck)| ck * (b.powi(k as i32 + 1) - a.powi(k as i32 + 1)) / (k as f64 + 1.0))
        .sum()
}

/// Union of two equal spheres (radius R, centres ±h on the axis, h < R): volume, axial and
/// transverse moments of inertia per unit density about the centre. By symmetry the union is
/// twice the half x ≥ 0, which is the sphere centred at h cut at s = x − h ≥ −h; its slices are
/// disks of radius² R² − s², so every integral is a polynomial in s.
fn equal_pair_closed_form(r: f64, h: f64) -> (f64, f64, f64) {
    let r2 = r * r;
    let a2 = [r2, 0.0, -1.0]; // R² − s²
    let a4 = [r2 * r2, 0.0, -2.0 * r2, 0.0, 1.0]; // (R² − s²)²
                                                  // (R² − s²)(s + h)² = (R² − s²)(h² + 2hs + s²)
    let h2 = h * h;
    let a2x2 = [r2 * h2, 2.0 * h * r2, r2 - h2, -2.0 * h, -1.0];
    let v = 2.0 * PI * poly_integral(&a2, -h, r);
    let axial = 2.0 * PI / 2.0 * poly_integral(&a4, -h, r);
    let transverse =
        2.0 * (PI / 4.0 * poly_integral(&a4, -h, r) + PI * poly_integral(&a2x2, -h, r));
    (v, axial, transverse)
}

#[test]
fn two_sphere_template_has_the_closed_form_mass_and_inertia() {
    // R = 20 µm at centre distance 30 µm, written off the origin and along a tilted axis
    let (r, d) = (20.0, 30.0);
    let dir = [1.0 / 3f64.sqrt(), 1.0 / 3f64.sqrt(), -1.0 / 3f64.sqrt()];
    let o = [5.0, -7.0, 11.0];
    let text = format!(
        "unit = \"um\"\n[[template]]\nname = \"pair\"\nfraction = 0.5\nspheres = [[{}, {}, {}, {r}], [{}, {}, {}, {r}]]\n",
        o[0], o[1], o[2],
        o[0] + d * dir[0], o[1] + d * dir[1], o[2] + d * dir[2],
    );
    let set = TemplateSet::parse(&text, "pair.toml").unwrap();
    let rho = 7970.0;
    let p = &set.properties(rho, MajorAxis::Ellipse).unwrap()[0];
    let (v, ia, it) = equal_pair_closed_form(r * 1e-6, 0.5 * d * 1e-6);
    // the lens formula independently: V = 2·(4/3 π R³) − π(4R + d)(2R − d)²/12
    let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0 * 1e-18;
    let v_lens = 2.0 * 4.0 / 3.0 * PI * (r * 1e-6).powi(3) - lens;
    assert!((v / v_lens - 1.0).abs() < 1e-12, "{v} vs {v_lens}");
    let c = &p.clump;
    assert!(
        (c.mass / (rho * v) - 1.0).abs() < 1e-10,
        "{} vs {}",
        c.mass,
        rho * v
    );
    // principal moments: the axis is the smallest, the two transverse equal
    assert!(
        (c.inertia[0] / (rho * ia) - 1.0).abs() < 1e-9,
        "{:?} {ia}",
        c.inertia
    );
    assert!((c.inertia[1] / (rho * it) - 1.0).abs() < 1e-9);
    assert!((c.inertia[2] / (rho * it) - 1.0).abs() < 1e-9);
    // not the disjoint sum
    let disjoint = 2.0 * rho * 4.0 / 3.0 * PI * (r * 1e-6).powi(3);
    assert!(c.mass < 0.97 * disjoint); // lens 4.3 % of the pair here
                                       // centre of mass at the midpoint, in the file's frame (m)
    for k in 0..3 {
        let mid = (o[k] + 0.5 * d * dir[k]) * 1e-6;
        assert!((c.input_centre_of_mass[k] - mid).abs() < 1e-15, "{k}");
    }
    // the resting silhouette of two equal overlapping disks: φ_R = 4πA/P² from the lens
    let alpha = (d / (2.0 * r)).acos();
    let area = 2.0 * PI * r * r - (2.0 * r * r * alpha - 0.5 * d * (4.0 * r * r - d * d).sqrt());
    let perim = 2.0 * r * (2.0 * PI - 2.0 * alpha);
    let phi = 4.0 * PI * area / (perim * perim);
    assert!(
        (p.achieved.roundness - phi).abs() < 1e-10,
        "{} vs {phi}",
        p.achieved.roundness
    );
    // metres give the same body
    let m_text = text
        .replace("unit = \"um\"", "unit = \"m\"")
        .replace("pair.toml", "x");
    let big = TemplateSet::parse(&m_text, "m.toml").unwrap();
    let pb = &big.properties(rho, MajorAxis::Ellipse).unwrap()[0];
    assert!((pb.clump.mass / (c.mass * 1e18) - 1.0).abs() < 1e-9);
}

#[test]
fn bad_files_give_one_line_naming_the_place() {
    let cases: [(&str, &[&str]); 8] = [
        (
            "[[template]]\nname = \"a\"\nfraction = 0.2\nspheres = []\n",
            &["bad.toml", "template[1] \"a\"", "line 4", "no sphere"],
        ),
        (
            "[[template]]\nname = \"a\"\nfraction = 0.2\nspheres = [[0, 0, 0, 1],\n [1, 0, 0, -1]]\n",
            &["template[1] \"a\"", "line 5", "spheres[2]", "radius"],
        ),
        (
            "[[template]]\nname = \"a\"\nfraction = 1.5\nspheres = [[0, 0, 0, 1]]\n",
            &["template[1] \"a\"", "line 3", "fraction", "[0, 1]"],
        ),
        (
            "[[template]]\nname = \"a\"\nfraction = 0.6\nspheres = [[0, 0, 0, 1]]\n[[template]]\nname = \"b\"\nfraction = 0.6\nspheres = [[0, 0, 0, 1]]\n",
            &["bad.toml", "sum to 1.2"],
        ),
        (
            "[[template]]\nname = \"a\"\nfraction = 0.2\nspheres = [[0, 0, 0, 1], [1, 0, 0, 1],\n  [2, 0, 0, 1], [9, 0, 0, 1]]\n",
            &["template[1] \"a\"", "line 5", "spheres[4]", "overlap"],
        ),
        (
            // two overlapping pairs that do not touch each other: not one piece
            "[[template]]\nname = \"two\"\nfraction = 0.2\nspheres = [[0, 0, 0, 1], [1, 0, 0, 1], [5, 0, 0, 1], [6, 0, 0, 1]]\n",
            &["template[1] \"two\"", "line 4", "spheres[3]", "overlap"],
        ),
        (
            "[[template]]\nname = \"a\"\nfraction = 0.2\nradius = 3\nspheres = [[0, 0, 0, 1]]\n",
            &["bad.toml", "line 4", "radius"],
        ),
        (
            "unit = \"mm\"\n[[template]]\nname = \"a\"\nfraction = 0.2\nspheres = [[0, 0, 0, 1]]\n",
            &["bad.toml", "line 1", "unit"],
        ),
    ];
    for (text, needles) in cases {
        let e = TemplateSet::parse(text, "bad.toml").unwrap_err();
        assert!(!e.contains('\n'), "one line: {e}");
        for n in needles {
            assert!(e.contains(n), "{n:?} not in {e:?}");
        }
    }
    // a missing sphere list and touching-only members
    let e =
        TemplateSet::parse("[[template]]\nname = \"a\"\nfraction = 0.1\n", "bad.toml").unwrap_err();
    assert!(
        e.contains("template[1] \"a\"") && e.contains("spheres"),
        "{e}"
    );
    let e = TemplateSet::parse(
        "[[template]]\nname = \"t\"\nfraction = 0.1\nspheres = [[0, 0, 0, 1], [2, 0, 0, 1]]\n",
        "bad.toml",
    )
    .unwrap_err();
    assert!(e.contains("spheres[1]"), "touching is not overlapping: {e}");
}

#[test]
fn sampled_template_fractions_match_the_file_within_binomial_error() {
    let text = "[[template]]\nname = \"peanut\"\nfraction = 0.3\nspheres = [[0, 0, 0, 20], [25, 0, 0, 18]]\n\
                [[template]]\nname = \"triplet\"\nfraction = 0.15\nspheres = [[0, 0, 0, 15], [20, 0, 0, 15], [10, 15, 0, 12]]\n\
                [[template]]\nname = \"satellite\"\nfraction = 0.05\nspheres = [[0, 0, 0, 30], [32, 0, 0, 8]]\n";
    let set = TemplateSet::parse(text, "mix.toml").unwrap();
    let powder = Powder::preset("prep")
        .unwrap()
        .with_templates(&set)
        .unwrap();
    let lib = powder.shape_library().unwrap();
    assert_eq!(lib.classes.len(), 4, "three templates and the sphere rest");
    let n = 40_000;
    let mut rng = dem::rng::seeded(5);
    let draws = powder.draw_count(n, &mut rng);
    let s = powder.summarise(&lib, &draws);
    let expected = [0.3, 0.15, 0.05, 0.5];
    for (k, f) in expected.iter().enumerate() {
        let got = s.class_counts[k] as f64 / n as f64;
        let sigma = (f * (1.0 - f) / n as f64).sqrt();
        assert!(
            (got - f).abs() < 4.0 * sigma,
            "class {k}: {got} vs {f} (σ {sigma})"
        );
    }
    // each class clump is its template, scaled to unit volume-equivalent diameter
    assert_eq!(lib.classes[1].template.len(), 3);
    assert!((lib.classes[1].template.volume_equivalent_diameter() - 1.0).abs() < 1e-12);
    assert!(lib.classes[3].template.is_sphere());
    // and the bodies are inserted at the drawn diameters
    let region = dem::powder::insert::Region {
        min: [0.0; 3],
        max: [2e-3, 1e-3, 1e-3],
    };
    let few = &draws[..100];
    let bodies = dem::powder::insert::rain(
        &lib.templates(),
        few,
        &dem::powder::insert::RainOptions::new(region),
        &mut rng,
    )
    .unwrap();
    assert_eq!(bodies.bodies.len(), 100);
}
