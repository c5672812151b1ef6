//! Identifiability of a stray capacitance C_p across the cell against the oxide's C_o:
//! for each ratio C_p/C_o, the fit of the true circuit p(R0-p(R1,C1),C2) over several noise
//! seeds (what the diagnosis's final model reaches at best), its standard errors, the
//! C1–C2 correlation, the worst errors of R_o and τ, and how often the diagnosis names the
//! effect, how often its final model is the optimum of the true circuit (χ² within 1e-6 of the
//! fit started from the truth: then the error is the data's, not a local minimum or the warm
//! start), and how often R_o and τ come within 2 %.
//!
//! `cargo run --release -p impedance --example stray_c_scan [NOISE] [SEEDS] [F_MAX_HZ]`
use impedance::diagnose::{diagnose, DiagnoseOptions, Effect};
use impedance::fit::{fit, FitOptions};
use impedance::synth::log_frequencies;
use impedance::Circuit;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let noise: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.003);
    let nseeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(6);
    let fmax: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2e6);
    let base = Circuit::parse("R0-p(R1,C1)").unwrap();
    let truec = Circuit::parse("p(R0-p(R1,C1),C2)").unwrap();
    println!("noise {noise} of |Z|, {nseeds} seeds, 1 Hz to {fmax:.0} Hz, 10 points/decade\n");
    println!("| powder | C_p/C_o | σ(R_o) % | σ(C_o) % | σ(C_p) % | corr(C_o, C_p) | max abs R_o error % | max abs τ error % | named | final = optimum | within 2 % |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (pw, rm, ro, tau) in [
        ("GA", 483.2, 90152.7, 3.28e-6),
        ("PREP", 472.7, 569.2, 0.12e-6),
    ] {
        let c = tau / ro;
        for ratio in [0.25, 0.5, 1.0, 2.0, 4.0, 8.0] {
            let p = [rm, ro, c, ratio * c];
            let f = log_frequencies(1.0, fmax, 10);
            let (mut sr, mut sc, mut sp, mut cc) = (0.0, 0.0, 0.0, 0.0);
            let (mut er, mut et) = (0.0f64, 0.0f64);
            let (mut named, mut within, mut optimum) = (0, 0, 0);
            for k in 0..nseeds {
                let seed = 1000 + 17 * k;
                let s = impedance::synth::spectrum(&truec, &p, &f, noise, seed, "x");
                let o = fit(
                    &s,
                    &truec,
                    &FitOptions {
                        warm: Some(p.to_vec()),
                        multistart: false,
                        ..Default::default()
                    },
                )
                .unwrap();
                let n = 4;
                sr += o.stderr[1] / o.values[1];
                sc += o.stderr[2] / o.values[2];
                sp += o.stderr[3] / o.values[3];
                cc += o.correlation[2 * n + 3];
                er = er.max((o.values[1] / ro - 1.0).abs());
                et = et.max((o.values[1] * o.values[2] / tau - 1.0).abs());
                let d = diagnose(&s, &base, &DiagnoseOptions::default()).unwrap();
                if d.steps.first().map(|s| s.effect) == Some(Effect::ParallelCapacitance) {
                    named += 1;
                    let ff = &d.final_fit;
                    if ff.circuit.to_string() == "p(R0-p(R1,C1),C2)"
                        && (ff.chi2 / o.chi2 - 1.0).abs() < 1e-6
                    {
                        optimum += 1;
                    }
                    if let (Some(r1), Some(c1)) = (ff.value("R1"), ff.value("C1")) {
                        if (r1 / ro - 1.0).abs() < 0.02 && (r1 * c1 / tau - 1.0).abs() < 0.02 {
                            within += 1;
                        }
                    }
                }
            }
            let m = nseeds as f64;
            println!(
                "| {pw} | {ratio} | {:.2} | {:.2} | {:.2} | {:.3} | {:.2} | {:.2} | {named}/{nseeds} | {optimum}/{nseeds} | {within}/{nseeds} |",
                100.0 * sr / m, 100.0 * sc / m, 100.0 * sp / m, cc / m, 100.0 * er, 100.0 * et
            );
        }
    }
}
