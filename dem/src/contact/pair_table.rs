//! A dense table of one value per material pair, row-major `n × n` by material index and
//! symmetric, as the per-pair terms (SJKR, van der Waals, capillary) hold it beside their
//! default. The table is two plain fields of the term (its size and its entries), so that a
//! checkpoint's layout does not depend on this helper.

use super::PairCoeffs;

/// Sets the entry of material pair (a, b) and (b, a) to `v`; a table of another size is first
/// remade with `n_materials`² entries of `fill`.
pub(crate) fn set_symmetric<T: Clone>(
    n: &mut usize,
    table: &mut Vec<T>,
    n_materials: usize,
    fill: T,
    (a, b): (u16, u16),
    v: T,
) {
    if *n != n_materials {
        *n = n_materials;
        *table = vec![fill; n_materials * n_materials];
    }
    let (a, b) = (a as usize, b as usize);
    table[a * n_materials + b] = v.clone();
    table[b * n_materials + a] = v;
}

/// The entry of the material pair of `c`, or None when a material lies outside the table.
#[inline(always)]
pub(crate) fn entry<'a, T>(n: usize, table: &'a [T], c: &PairCoeffs) -> Option<&'a T> {
    let (a, b) = (c.mats[0] as usize, c.mats[1] as usize);
    if a < n && b < n {
        table.get(a * n + b)
    } else {
        None
    }
}
