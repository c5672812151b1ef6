//! The angle-of-repose heap: the GA shape mix (rigid multi-sphere clumps, data/powders/ga.toml)
//! against spheres of the same drawn sizes and the same friction, for several seeds (the heap is
//! described in `tests/heap/mod.rs`). Prints a Markdown table (bodies on the table, area, two-flank,
//! summit and single-face angles, wall time per heap), the mean differences over the seeds and
//! whether the criterion holds: the GA pile steeper than the sphere pile for every seed by the
//! area and summit angles, and on average by more than 2° in the area and two-flank angles.
//! With `--svg PATH` it draws the top profiles of every heap (spheres and GA) into an SVG file.
//!
//! `cargo run --release -p dem --example heap -- [--bodies 800] [--seeds 11,12,13,14,15,16] [--svg PATH]`
//! (≈ 2 × 10⁸ sphere-steps per GA heap of 800 bodies). `bash bench/dem_heap.sh` runs it and
//! redraws docs/img/heap_profiles.svg.

#[path = "../tests/heap/mod.rs"]
mod heap;

use heap::{heap, Heap, TABLE_HALF_WIDTH_M};
use std::fmt::Write as _;

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2)
}

fn main() {
    let mut bodies = 800usize;
    let mut seeds: Vec<u64> = vec![11, 12, 13, 14, 15, 16];
    let mut svg: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| fail(&format!("{a} needs a value")))
        };
        match a.as_str() {
            "--bodies" => {
                let v = value();
                bodies = v
                    .parse()
                    .ok()
                    .filter(|&n| n >= 100)
                    .unwrap_or_else(|| fail(&format!("--bodies `{v}`: a whole number ≥ 100")));
            }
            "--seeds" => {
                let v = value();
                seeds = v
                    .split(',')
                    .map(|s| {
                        s.trim().parse().unwrap_or_else(|_| {
                            fail(&format!("--seeds `{v}`: `{s}` is not a seed"))
                        })
                    })
                    .collect();
            }
            "--svg" => svg = Some(value()),
            other => fail(&format!(
                "unknown argument `{other}` (--bodies N, --seeds A,B,..., --svg PATH)"
            )),
        }
    }
    let f = |a: Option<f64>| a.map_or("–".to_string(), |a| format!("{a:.1}"));
    println!("| seed | bodies on table (spheres / GA) | area angle ° | two-flank ° | summit ° | faces −x, +x ° | wall s (spheres / GA) |");
    println!("|---|---|---|---|---|---|---|");
    let mut rows: Vec<(u64, Heap, Heap)> = Vec::new();
    for &seed in &seeds {
        let sp = heap(true, bodies, seed);
        let ga = heap(false, bodies, seed);
        println!(
            "| {seed} | {} / {} | {:.1} → {:.1} | {:.1} → {:.1} | {:.1} → {:.1} | {}, {} → {}, {} | {:.0} / {:.0} |",
            sp.bodies_on_table,
            ga.bodies_on_table,
            sp.angle_from_area_deg,
            ga.angle_from_area_deg,
            sp.angle_two_flank_deg,
            ga.angle_two_flank_deg,
            sp.angle_from_height_deg,
            ga.angle_from_height_deg,
            f(sp.faces_deg[0]),
            f(sp.faces_deg[1]),
            f(ga.faces_deg[0]),
            f(ga.faces_deg[1]),
            sp.wall_s,
            ga.wall_s,
        );
        rows.push((seed, sp, ga));
    }
    let k = rows.len() as f64;
    let mean = |g: &dyn Fn(&Heap) -> f64| rows.iter().map(|(_, s, c)| g(c) - g(s)).sum::<f64>() / k;
    let d_area = mean(&|h| h.angle_from_area_deg);
    let d_flank = mean(&|h| h.angle_two_flank_deg);
    let d_summit = mean(&|h| h.angle_from_height_deg);
    println!();
    println!(
        "Mean GA − spheres over {} seeds ({bodies} bodies each; arrows read spheres → GA): area angle {d_area:+.1}°, two-flank {d_flank:+.1}°, summit {d_summit:+.1}°.",
        rows.len()
    );
    let every = rows.iter().all(|(_, s, c)| {
        c.angle_from_area_deg > s.angle_from_area_deg
            && c.angle_from_height_deg > s.angle_from_height_deg
    });
    println!(
        "GA steeper than spheres at every seed by the area and summit angles: {}; mean area and two-flank differences above 2°: {}.",
        if every { "yes" } else { "no" },
        if d_area > 2.0 && d_flank > 2.0 { "yes" } else { "no" }
    );
    if let Some(path) = svg {
        if let Err(e) = std::fs::write(&path, profiles_svg(&rows)) {
            fail(&format!("{path}: {e}"));
        }
        eprintln!("wrote {path}");
    }
}

/// The top profiles of every heap, spheres in blue and GA in orange, x and height in µm.
fn profiles_svg(rows: &[(u64, Heap, Heap)]) -> String {
    let (w, h, m) = (720.0, 400.0, 60.0);
    let b = TABLE_HALF_WIDTH_M * 1e6;
    let hmax = rows
        .iter()
        .flat_map(|(_, s, c)| s.profile.iter().chain(&c.profile))
        .map(|p| p[1] * 1e6)
        .fold(100.0f64, f64::max)
        .ceil();
    let sx = |x: f64| m + (x + b) / (2.0 * b) * (w - 2.0 * m);
    let sy = |y: f64| h - m - y / hmax * (h - 2.0 * m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="24" text-anchor="middle">Heap top profiles: spheres (blue) and GA shape mix (orange), {} seeds</text>"#,
        w / 2.0,
        rows.len()
    );
    // axes with ticks
    let _ = writeln!(
        s,
        r#"<path d="M{m},{} L{},{} M{m},{} L{m},{m}" stroke="black" fill="none"/>"#,
        h - m,
        w - m,
        h - m,
        h - m
    );
    for i in 0..=4 {
        let x = -b + i as f64 * b / 2.0;
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{}" text-anchor="middle">{x:.0}</text>"#,
            sx(x),
            h - m + 18.0
        );
        let y = hmax * i as f64 / 4.0;
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{:.1}" text-anchor="end">{y:.0}</text>"#,
            m - 6.0,
            sy(y) + 4.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">x (µm)</text>"#,
        w / 2.0,
        h - 14.0
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">height above the table (µm)</text>"#,
        h / 2.0,
        h / 2.0
    );
    for (_, sp, ga) in rows {
        for (heap, colour) in [(sp, "#1f77b4"), (ga, "#ff7f0e")] {
            let pts: Vec<String> = heap
                .profile
                .iter()
                .filter(|p| p[0].abs() <= TABLE_HALF_WIDTH_M)
                .map(|p| format!("{:.1},{:.1}", sx(p[0] * 1e6), sy(p[1] * 1e6)))
                .collect();
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-opacity="0.7" stroke-width="1.5"/>"#,
                pts.join(" ")
            );
        }
    }
    s.push_str("</svg>\n");
    s
}
