//! BioLogic EC-Lab text exports (`.mpt`): `EC-Lab ASCII FILE`, `Nb header lines : N`, then a
//! tab-separated header with `freq/Hz`, `Re(Z)/Ohm`, `-Im(Z)/Ohm` (already negated) and
//! usually `cycle number`. Rows with different cycle numbers become separate spectra.

use super::{cells, columns, rows, LineError, Row};

/// The rows of one cycle (None: the file has no cycle column).
type Cycle = (Option<usize>, Vec<Row>);

/// Parses an EC-Lab export; returns (cycle, rows) per cycle.
pub(crate) fn parse(lines: &[&str]) -> Result<Vec<Cycle>, LineError> {
    let h = lines
        .iter()
        .position(|l| l.trim_start().to_ascii_lowercase().starts_with("freq/hz"))
        .ok_or((None, "no 'freq/Hz' column header".to_string()))?;
    let header = cells(lines[h]);
    let cols = columns(&header).ok_or((
        Some(h + 1),
        "header does not name freq/Hz, Re(Z) and Im(Z)".to_string(),
    ))?;
    let cycle = header
        .iter()
        .position(|c| c.trim().eq_ignore_ascii_case("cycle number"));
    let all = rows(lines, h + 1, cols, cycle, |_| false)?;
    if cycle.is_none() {
        return Ok(vec![(None, all)]);
    }
    let mut groups: Vec<(Option<usize>, Vec<Row>)> = Vec::new();
    for r in all {
        let c = r.extra.map(|v| v.round().max(0.0) as usize);
        match groups.iter_mut().find(|g| g.0 == c) {
            Some(g) => g.1.push(r),
            None => groups.push((c, vec![r])),
        }
    }
    if groups.len() == 1 {
        groups[0].0 = None;
    }
    Ok(groups)
}
