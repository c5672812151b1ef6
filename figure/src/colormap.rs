//! Colour maps shared by every tribospread picture.
//!
//! * [`viridis`] — sequential, perceptually uniform, colour-blind safe: the default colour map
//!   of matplotlib ≥ 2.0 by van der Walt & Smith (2015), here as its 10 published equally
//!   spaced colours (t = i/9) joined linearly in sRGB. For magnitudes: speed, height, force.
//! * [`diverging`] — Moreland's "cool to warm" diverging map (K. Moreland, *Diverging Color
//!   Maps for Scientific Visualization*, ISVC 2009, doi:10.1007/978-3-642-10520-3_9): blue
//!   (59, 76, 192) through a neutral grey (L* = 88) to red (180, 4, 38), interpolated in his
//!   Msh space (polar CIELAB: M = |Lab|, s = acos(L/M), h = atan2(b, a)), so that lightness
//!   rises to the midpoint and falls symmetrically. For signed quantities: differences,
//!   vertical velocity, charge.
//!
//! Both take any f64 and clamp it to their domain; NaN maps to the low end (viridis) or to
//! the neutral midpoint (diverging), so a picture never panics on missing data.

use plotters::style::RGBColor;

/// viridis(10): the published 10-colour sampling of the map, t = 0, 1/9, …, 1.
const VIRIDIS: [(f64, f64, f64); 10] = [
    (68.0, 1.0, 84.0),
    (72.0, 40.0, 120.0),
    (62.0, 74.0, 137.0),
    (49.0, 104.0, 142.0),
    (38.0, 130.0, 142.0),
    (31.0, 158.0, 137.0),
    (53.0, 183.0, 121.0),
    (109.0, 205.0, 89.0),
    (180.0, 222.0, 44.0),
    (253.0, 231.0, 37.0),
];

/// Sequential colour map (viridis), `t` ∈ [0, 1] (clamped; NaN → 0).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Ends of the cool-to-warm map (Moreland 2009).
const COOL: (u8, u8, u8) = (59, 76, 192);
const WARM: (u8, u8, u8) = (180, 4, 38);

/// Diverging colour map (cool to warm), `t` ∈ [−1, 1] (clamped; NaN → 0 = neutral):
/// −1 blue, 0 grey, +1 red.
pub fn diverging(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let s = 0.5 * (t + 1.0);
    let c1 = msh_of_srgb(COOL);
    let c2 = msh_of_srgb(WARM);
    srgb_of_msh(interpolate_msh(c1, c2, s))
}

/// CIELAB lightness L* of a colour (0 black … 100 white), D65 white.
pub fn lightness(c: RGBColor) -> f64 {
    lab_of_srgb((c.0, c.1, c.2)).0
}

// --- colour spaces: sRGB (IEC 61966-2-1) ↔ XYZ (D65) ↔ CIELAB ↔ Msh ---------------------

const WHITE: [f64; 3] = [0.950_47, 1.0, 1.088_83];

fn linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn gamma(c: f64) -> u8 {
    let c = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (c * 255.0).round().clamp(0.0, 255.0) as u8
}

fn lab_f(t: f64) -> f64 {
    const D: f64 = 6.0 / 29.0;
    if t > D * D * D {
        t.cbrt()
    } else {
        t / (3.0 * D * D) + 4.0 / 29.0
    }
}

fn lab_f_inv(t: f64) -> f64 {
    const D: f64 = 6.0 / 29.0;
    if t > D {
        t * t * t
    } else {
        3.0 * D * D * (t - 4.0 / 29.0)
    }
}

fn lab_of_srgb((r, g, b): (u8, u8, u8)) -> (f64, f64, f64) {
    let (r, g, b) = (linear(r), linear(g), linear(b));
    let x = 0.412_456_4 * r + 0.357_576_1 * g + 0.180_437_5 * b;
    let y = 0.212_672_9 * r + 0.715_152_2 * g + 0.072_175_0 * b;
    let z = 0.019_333_9 * r + 0.119_192_0 * g + 0.950_304_1 * b;
    let (fx, fy, fz) = (
        lab_f(x / WHITE[0]),
        lab_f(y / WHITE[1]),
        lab_f(z / WHITE[2]),
    );
    (116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

fn srgb_of_lab((l, a, b): (f64, f64, f64)) -> RGBColor {
    let fy = (l + 16.0) / 116.0;
    let (x, y, z) = (
        WHITE[0] * lab_f_inv(fy + a / 500.0),
        WHITE[1] * lab_f_inv(fy),
        WHITE[2] * lab_f_inv(fy - b / 200.0),
    );
    let r = 3.240_454_2 * x - 1.537_138_5 * y - 0.498_531_4 * z;
    let g = -0.969_266_0 * x + 1.876_010_8 * y + 0.041_556_0 * z;
    let bl = 0.055_643_4 * x - 0.204_025_9 * y + 1.057_225_2 * z;
    RGBColor(gamma(r), gamma(g), gamma(bl))
}

fn msh_of_srgb(c: (u8, u8, u8)) -> (f64, f64, f64) {
    let (l, a, b) = lab_of_srgb(c);
    let m = (l * l + a * a + b * b).sqrt();
    (m, (l / m).clamp(-1.0, 1.0).acos(), b.atan2(a))
}

fn srgb_of_msh((m, s, h): (f64, f64, f64)) -> RGBColor {
    srgb_of_lab((m * s.cos(), m * s.sin() * h.cos(), m * s.sin() * h.sin()))
}

/// Moreland's hue adjustment when interpolating from a saturated to an unsaturated colour.
fn adjust_hue((m, s, h): (f64, f64, f64), m_unsat: f64) -> f64 {
    if m >= m_unsat {
        return h;
    }
    let spin = s * (m_unsat * m_unsat - m * m).sqrt() / (m * s.sin());
    if h > -std::f64::consts::FRAC_PI_3 {
        h + spin
    } else {
        h - spin
    }
}

/// Moreland's interpolation between two Msh colours, `t` ∈ [0, 1].
fn interpolate_msh(
    mut c1: (f64, f64, f64),
    mut c2: (f64, f64, f64),
    mut t: f64,
) -> (f64, f64, f64) {
    let pi = std::f64::consts::PI;
    let mut dh = (c1.2 - c2.2).abs();
    if dh > pi {
        dh = 2.0 * pi - dh;
    }
    if c1.1 > 0.05 && c2.1 > 0.05 && dh > pi / 3.0 {
        let m_mid = c1.0.max(c2.0).max(88.0);
        if t < 0.5 {
            c2 = (m_mid, 0.0, 0.0);
            t *= 2.0;
        } else {
            c1 = (m_mid, 0.0, 0.0);
            t = 2.0 * t - 1.0;
        }
    }
    if c1.1 < 0.05 && c2.1 > 0.05 {
        c1.2 = adjust_hue(c2, c1.0);
    } else if c2.1 < 0.05 && c1.1 > 0.05 {
        c2.2 = adjust_hue(c1, c2.0);
    }
    (
        (1.0 - t) * c1.0 + t * c2.0,
        (1.0 - t) * c1.1 + t * c2.1,
        (1.0 - t) * c1.2 + t * c2.2,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(c: RGBColor, e: (u8, u8, u8), tol: i32) -> bool {
        (c.0 as i32 - e.0 as i32).abs() <= tol
            && (c.1 as i32 - e.1 as i32).abs() <= tol
            && (c.2 as i32 - e.2 as i32).abs() <= tol
    }

    #[test]
    fn viridis_matches_its_independent_six_colour_sampling() {
        // viridis(6), the published sampling at t = i/5 (#440154 #414487 #2A788E #22A884
        // #7AD151 #FDE725), not among our 10 anchors except the ends.
        let six = [
            (0x44, 0x01, 0x54),
            (0x41, 0x44, 0x87),
            (0x2a, 0x78, 0x8e),
            (0x22, 0xa8, 0x84),
            (0x7a, 0xd1, 0x51),
            (0xfd, 0xe7, 0x25),
        ];
        for (i, &e) in six.iter().enumerate() {
            let c = viridis(i as f64 / 5.0);
            assert!(close(c, e, 6), "t = {}: {:?} vs {:?}", i as f64 / 5.0, c, e);
        }
        // Lightness rises monotonically (the point of a sequential map).
        let mut last = -1.0;
        for k in 0..=50 {
            let l = lightness(viridis(k as f64 / 50.0));
            assert!(l > last, "{k}: {l} <= {last}");
            last = l;
        }
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
    }

    #[test]
    fn lab_round_trip_and_white() {
        let (l, a, b) = lab_of_srgb((255, 255, 255));
        assert!((l - 100.0).abs() < 0.01 && a.abs() < 0.01 && b.abs() < 0.01);
        for c in [(59, 76, 192), (180, 4, 38), (10, 200, 90), (128, 128, 128)] {
            let back = srgb_of_lab(lab_of_srgb(c));
            assert!(close(back, c, 0), "{c:?} -> {back:?}");
        }
    }

    #[test]
    fn diverging_ends_grey_middle_and_symmetric_lightness() {
        assert!(close(diverging(-1.0), COOL, 1), "{:?}", diverging(-1.0));
        assert!(close(diverging(1.0), WARM, 1), "{:?}", diverging(1.0));
        // Midpoint: neutral grey of L* = 88 (sRGB ≈ 221).
        let mid = diverging(0.0);
        assert!(close(mid, (221, 221, 221), 1), "{mid:?}");
        assert!((lightness(mid) - 88.0).abs() < 0.5);
        assert_eq!(diverging(f64::NAN), mid);
        // Blue side bluish, red side reddish; lightness rises to the middle on both sides.
        for k in 1..10 {
            let t = k as f64 / 10.0;
            let (lo, hi) = (diverging(-t), diverging(t));
            assert!(lo.2 > lo.0 && hi.0 > hi.2, "{t}: {lo:?} {hi:?}");
            assert!(lightness(diverging(-t)) > lightness(diverging(-t - 0.1)) - 1e-9);
            assert!(lightness(diverging(t)) > lightness(diverging(t + 0.1)) - 1e-9);
        }
    }
}
