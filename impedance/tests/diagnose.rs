//! The diagnosis on generated spectra with one undeclared effect each (the paper's GA and
//! PREP values, seeded noise 0.3–0.5 % of |Z|), on controls with nothing missing, and on
//! the real files.

use impedance::diagnose::{diagnose, DiagnoseOptions, Diagnosis, Effect};
use impedance::read::read_path;
use impedance::synth::{add_noise, log_frequencies, Gauss};
use impedance::{Circuit, Spectrum, C64};
use std::path::PathBuf;

const GA: (f64, f64, f64) = (483.2, 90152.7, 3.28e-6);
const PREP: (f64, f64, f64) = (472.7, 569.2, 0.12e-6);

fn make(circuit: &str, p: &[f64], noise: f64, seed: u64) -> Spectrum {
    let c = Circuit::parse(circuit).unwrap();
    let f = log_frequencies(1.0, 2e6, 10);
    impedance::synth::spectrum(&c, p, &f, noise, seed, circuit)
}

/// One generated case: a spectrum, the effect the diagnosis must name first, and the truth.
struct Case {
    name: String,
    spectrum: Spectrum,
    want: Option<Effect>,
    ro: f64,
    tau: f64,
    /// What is asserted of R_o and τ of the final model.
    check: Check,
    /// The effect may be below the detection limit: when nothing is found, the declared
    /// model's R_o and τ must then be within this relative error of the truth (None: the
    /// effect must be named).
    unseen_tol: Option<f64>,
}

#[derive(Clone, Copy)]
enum Check {
    /// R_o and τ within this relative error (the 2 %).
    Within(f64),
    /// Within this relative error, unless the data cannot give it: a miss is allowed only
    /// where the larger reported relative standard error of R_o and τ is itself above a
    /// third of the tolerance (noise-limited) and below 1.5× the tolerance, and the truth
    /// lies within 3 reported standard errors.
    NoiseLimited(f64),
    /// Not identifiable on this grid: when the effect is named, R_o and τ are only required
    /// to lie within 3 reported standard errors of the truth (the report is honest about it).
    Honest,
}

/// Seeds per scenario in the default run (the ignored `margins_over_many_seeds` runs more).
const SEEDS: u64 = 4;

/// The scenarios of the issue for noise-seed offset `k` (GA seeds 10 + 100k + j, PREP 20 + ...).
fn scenarios(k: u64) -> Vec<Case> {
    let mut v = Vec::new();
    for (pw, (rm, ro, tau), s0) in [("GA", GA, 10u64), ("PREP", PREP, 20u64)] {
        let seed = s0 + 100 * k;
        let c = tau / ro;
        // PREP's apex (1.3 MHz) sits at the top of the range: half its arc is above 2 MHz, and
        // with a CPE exponent or a lead L to fit as well, σ(R_o) ≈ 1.1–1.3 % and σ(τ) ≈ 1.4–2 %
        // at 0.4 % noise, so 2 % is 1.5–2σ there (misses in 2–3 of 12 seeds,
        // `margins_over_many_seeds`): noise-limited, not the method.
        let limited = |want: &Option<Effect>| {
            pw == "PREP"
                && matches!(
                    want,
                    Some(Effect::ConstantPhase) | Some(Effect::SeriesInductance)
                )
        };
        // the ranges of strength, one value per seed offset
        let n = [0.85, 0.8, 0.9][(k % 3) as usize];
        let lead = [5e-6, 1e-6, 3e-6][(k % 3) as usize];
        // Below 5 µH a lead L can hide in 0.4 % noise: ωL at 2 MHz is 0.6 % of |Z| for GA
        // (1 µH; |Z| ≈ 2.2 kΩ there) and 1.8 % for PREP, falling with f. Unseen, it is
        // harmless for GA (R_o, τ within 0.4 %), but PREP's declared fit absorbs a 1 µH lead
        // into the R_m/R_o split with random-looking residuals (ΔBIC of the L < 0, i.e.
        // Δχ² ≈ 2): R_o −2.6…−3.7 %, τ +2.8…+4.5 % in 4 of 4 seeds, 6σ biases the data cannot
        // reveal. The 2 % is not reached there; 5 % is asserted and the limit stated.
        let mut push = |name: String, spectrum, want: Option<Effect>| {
            let unseen_tol = (want == Some(Effect::SeriesInductance) && lead < 5e-6)
                .then_some(if pw == "PREP" { 0.05 } else { 0.02 });
            let check = if limited(&want) {
                Check::NoiseLimited(0.02)
            } else {
                Check::Within(0.02)
            };
            v.push(Case {
                name,
                spectrum,
                want,
                ro,
                tau,
                check,
                unseen_tol,
            })
        };
        push(
            format!("{pw} control"),
            make("R0-p(R1,C1)", &[rm, ro, c], 0.005, seed),
            None,
        );
        push(
            format!("{pw} control 0.3%"),
            make("R0-p(R1,C1)", &[rm, ro, c], 0.003, seed + 1),
            None,
        );
        push(
            format!("{pw} CPE n={n}"),
            make(
                "R0-p(R1,CPE1)",
                &[rm, ro, tau.powf(n) / ro, n],
                0.004,
                seed + 2,
            ),
            Some(Effect::ConstantPhase),
        );
        push(
            format!("{pw} lead L {}uH", lead * 1e6),
            make("L0-R0-p(R1,C1)", &[lead, rm, ro, c], 0.004, seed + 3),
            Some(Effect::SeriesInductance),
        );
        push(
            format!("{pw} moisture W"),
            make(
                "R0-p(R1-W1,C1)",
                &[rm, ro, 0.3 * ro * (2.0 * std::f64::consts::PI).sqrt(), c],
                0.004,
                seed + 4,
            ),
            Some(Effect::WarburgDiffusion),
        );
        push(
            format!("{pw} second arc"),
            make(
                "R0-p(R1,C1)-p(R2,C2)",
                &[rm, ro, c, 0.8 * ro, 30.0 * tau / (0.8 * ro)],
                0.004,
                seed + 5,
            ),
            Some(Effect::AdditionalArc),
        );
        // A stray C across the cell shows only where ω·R_m·C_p is not small. Up to 2 MHz
        // (the paper's range) that is never the case for GA (R_m·C_p = 18 ns at C_p = C_o:
        // f = 9 MHz): the arc sees C_o + C_p and the split is not identifiable at any strength
        // comparable with the oxide's (`examples/stray_c_scan.rs`: corr(C_o, C_p) = −1.000,
        // σ(C_o) 7–30 % for C_p/C_o = 0.25–4; PREP σ(R_o) 2.5–11 %). With the sweep to 10 MHz
        // and C_p = C_o/2 it is (σ(C_o) 0.4 % GA, σ(R_o) 0.4 % PREP), and the 2 % holds.
        let f10 = log_frequencies(1.0, 1e7, 10);
        let ct = Circuit::parse("p(R0-p(R1,C1),C2)").unwrap();
        push(
            format!("{pw} stray C = C_o/2, 1 Hz-10 MHz"),
            impedance::synth::spectrum(&ct, &[rm, ro, c, 0.5 * c], &f10, 0.003, seed + 6, "s"),
            Some(Effect::ParallelCapacitance),
        );
        // R_o drifts by 25 % during the sweep (high to low frequency)
        let cc = Circuit::parse("R0-p(R1,C1)").unwrap();
        let f = log_frequencies(1.0, 2e6, 10);
        let nf = f.len();
        let mut z: Vec<C64> = (0..nf)
            .map(|i| {
                cc.impedance(
                    2.0 * std::f64::consts::PI * f[i],
                    &[rm, ro * (1.0 + 0.25 * i as f64 / (nf - 1) as f64), c],
                )
            })
            .collect();
        add_noise(&mut z, 0.003, &mut Gauss::new(seed + 7));
        push(
            format!("{pw} drift 25%"),
            Spectrum::new(f, z, "drift").unwrap(),
            Some(Effect::NonStationary),
        );
        // the strength on the paper's range: named for PREP, not identifiable
        v.push(Case {
            name: format!("{pw} stray C = 2 C_o, 1 Hz-2 MHz"),
            spectrum: make("p(R0-p(R1,C1),C2)", &[rm, ro, c, 2.0 * c], 0.003, seed + 8),
            want: Some(Effect::ParallelCapacitance),
            ro,
            tau,
            check: Check::Honest,
            unseen_tol: Some(f64::INFINITY),
        });
    }
    v
}

/// The oxide arc of the final model: (R, τ, σ(R), σ(τ)) of the R‖C or R‖Q block whose R and
/// τ are closest to the truth (arc names are arbitrary once a second arc is added).
fn oxide(d: &Diagnosis, ro: f64, tau: f64) -> Option<(f64, f64, f64, f64)> {
    let r = &d.final_fit;
    let der = impedance::derived::derive(r, None);
    let mut arcs: Vec<(f64, f64, f64, f64)> = der
        .iter()
        .filter(|x| x.key.starts_with("tau_R") && x.key.ends_with("_s"))
        .filter_map(|x| {
            let r_name = x.key.trim_start_matches("tau_").split('_').next()?;
            let i = r.circuit.index_of(r_name)?;
            Some((r.values[i], x.value, r.stderr[i], x.stderr))
        })
        .collect();
    // R1 with C1 or CPE1 also when the branch is not a plain R‖C (a Warburg in series with R1)
    if let Some(x) = impedance::diagnose::oxide(r) {
        arcs.push((x.r_ohm, x.tau_s, x.r_stderr_ohm, x.tau_stderr_s));
    }
    arcs.into_iter().min_by(|a, b| {
        let e = |x: &(f64, f64, f64, f64)| (x.0 / ro - 1.0).abs() + (x.1 / tau - 1.0).abs();
        e(a).total_cmp(&e(b))
    })
}

/// Checks one case; returns the final model's relative errors of R_o and τ when it has an
/// oxide arc, or the failure (with those errors where they exist).
type Outcome = Result<Option<(f64, f64)>, (String, Option<(f64, f64)>)>;

fn check(case: &Case) -> Outcome {
    check_inner(case)
}

fn check_inner(case: &Case) -> Outcome {
    let fail = |m: String| Err((m, None));
    let base = Circuit::parse("R0-p(R1,C1)").unwrap();
    let d = diagnose(&case.spectrum, &base, &DiagnoseOptions::default())
        .map_err(|e| (format!("{}: {e}", case.name), None))?;
    let got: Vec<&str> = d.steps.iter().map(|s| s.effect.name()).collect();
    let name = &case.name;
    // too weak to be seen at all (where the case allows it)
    let unseen = case.unseen_tol.is_some() && got.is_empty();
    match case.want {
        None if got.is_empty() => return Ok(None),
        None => return fail(format!("{name}: control got {got:?}")),
        Some(Effect::NonStationary) if got == ["non_stationary"] => {
            return if d.steps[0].circuit == "R0-p(R1,C1)" {
                Ok(None)
            } else {
                fail(format!("{name}: non_stationary changed the circuit"))
            }
        }
        Some(_) if unseen && matches!(case.check, Check::Honest) => return Ok(None),
        Some(e) if !unseen && got.first().copied() != Some(e.name()) => {
            return fail(format!("{name}: expected {} first, got {got:?}", e.name()));
        }
        Some(_) => {}
    }
    if !unseen && d.steps[0].rel_rmse_after >= d.steps[0].rel_rmse_before {
        return fail(format!("{name}: error did not drop"));
    }
    let Some((r, t, sr, st)) = oxide(&d, case.ro, case.tau) else {
        return fail(format!("{name}: no oxide arc in {}", d.final_fit.circuit));
    };
    let (er, et) = (r / case.ro - 1.0, t / case.tau - 1.0);
    let honest = (r - case.ro).abs() < 3.0 * sr && (t - case.tau).abs() < 3.0 * st;
    let ok = match (unseen, case.unseen_tol, case.check) {
        (true, Some(tol), _) => er.abs() < tol && et.abs() < tol,
        (_, _, check) => match check {
            Check::Within(tol) => er.abs() < tol && et.abs() < tol,
            Check::NoiseLimited(tol) => {
                (er.abs() < tol && et.abs() < tol)
                    || (honest
                        && (sr / r).max(st / t) > tol / 3.0
                        && (sr / r).max(st / t) < 1.5 * tol)
            }
            Check::Honest => honest,
        },
    };
    if ok {
        Ok(Some((er, et)))
    } else {
        Err((
            format!(
                "{name}: R_o {r:.5e} ± {sr:.2e} (err {:+.2} %), τ {t:.5e} ± {st:.2e} (err {:+.2} %) by {} (truth {}, {})",
                100.0 * er,
                100.0 * et,
                d.final_fit.circuit,
                case.ro,
                case.tau
            ),
            Some((er, et)),
        ))
    }
}

#[test]
fn generated_effects_are_named_and_controls_left_alone() {
    let mut failures = Vec::new();
    for k in 0..SEEDS {
        for case in scenarios(k) {
            if let Err((e, _)) = check(&case) {
                failures.push(format!("seed offset {k}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The worst errors of R_o and τ per scenario over 12 seed offsets (4 per CPE exponent and lead L) (a measurement, not part of the
/// default run): `cargo test --release -p impedance --test diagnose -- --ignored --nocapture`.
#[test]
#[ignore]
fn margins_over_many_seeds() {
    // (scenario, max |R_o error|, max |τ error|, failed checks, seeds)
    let mut worst: Vec<(String, f64, f64, usize, usize)> = Vec::new();
    let mut failures = Vec::new();
    for k in 0..12 {
        for case in scenarios(k) {
            let i = match worst.iter().position(|w| w.0 == case.name) {
                Some(i) => i,
                None => {
                    worst.push((case.name.clone(), 0.0, 0.0, 0, 0));
                    worst.len() - 1
                }
            };
            worst[i].4 += 1;
            let errs = match check(&case) {
                Ok(x) => x,
                Err((e, x)) => {
                    worst[i].3 += 1;
                    failures.push(format!("seed offset {k}: {e}"));
                    x
                }
            };
            if let Some((er, et)) = errs {
                worst[i].1 = worst[i].1.max(er.abs());
                worst[i].2 = worst[i].2.max(et.abs());
            }
        }
    }
    println!(
        "| scenario | max abs R_o error (%) | max abs tau error (%) | failed checks | seeds |"
    );
    println!("|---|---|---|---|---|");
    for (n, er, et, f, m) in &worst {
        println!(
            "| {n} | {:.2} | {:.2} | {f} | {m} |",
            100.0 * er,
            100.0 * et
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn real(name: &str) -> Diagnosis {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/data/eis/"
    ))
    .join(name);
    let s = read_path(&p).unwrap().remove(0);
    diagnose(
        &s,
        &Circuit::parse("R0-p(R1,C1)").unwrap(),
        &DiagnoseOptions::default(),
    )
    .unwrap()
}

#[test]
fn real_files_get_the_expected_effects() {
    for name in [
        "impedancepy__Circuit1_EIS_1.z",
        "impedancepy__Circuit3_EIS_1.z",
    ] {
        let d = real(name);
        let got: Vec<&str> = d.steps.iter().map(|s| s.effect.name()).collect();
        assert!(
            got.iter().all(|e| *e == "series_inductance"),
            "{name}: {got:?}"
        );
    }
    let d = real("hybriddrt__EISGALV_EISTest3.DTA");
    assert!(
        d.steps.iter().any(|s| s.effect == Effect::SeriesInductance),
        "EISGALV"
    );
    let d = real("hybriddrt__PEIS_LPSCl_IonBlocking_-25C.mpt.txt");
    assert!(
        d.steps.iter().any(|s| s.effect == Effect::AdditionalArc),
        "LPSCl"
    );
    assert!(d.final_fit.rel_rmse < 0.25 * d.base.rel_rmse);
}

/// Parsimony: two spectra where a larger model gains a little more BIC than the true one
/// (ΔBIC < 10 between them, found by `margins_over_many_seeds`), so that the largest gain
/// alone picks the wrong edit. GA with a CPE (seed 412): a CPE arc plus a tiny extra R‖C
/// beat the CPE alone by 0.9; PREP with a second arc (seed 725): the slow arc as R‖Q
/// (n = 0.97) beat it as R‖C by 5.0.
#[test]
fn the_simpler_of_two_equally_good_edits_is_taken() {
    let base = Circuit::parse("R0-p(R1,C1)").unwrap();
    let (rm, ro, tau) = GA;
    let n = 0.85;
    let s = make("R0-p(R1,CPE1)", &[rm, ro, tau.powf(n) / ro, n], 0.004, 412);
    let d = diagnose(&s, &base, &DiagnoseOptions::default()).unwrap();
    assert_eq!(d.final_fit.circuit.to_string(), "R0-p(R1,CPE1)");
    assert!(d.rejected.iter().any(|r| r.step == 0
        && r.effect == Effect::AdditionalArc
        && r.reason.contains("more parameters")));
    let (rm, ro, tau) = PREP;
    let s = make(
        "R0-p(R1,C1)-p(R2,C2)",
        &[rm, ro, tau / ro, 0.8 * ro, 30.0 * tau / (0.8 * ro)],
        0.004,
        725,
    );
    let d = diagnose(&s, &base, &DiagnoseOptions::default()).unwrap();
    assert_eq!(d.final_fit.circuit.to_string(), "R0-p(R1,C1)-p(R2,C2)");
}
