//! Output: VTK XML PolyData frames (`.vtp`, one vertex per particle with radius, velocity,
//! angular velocity, force, charge, material, id, and `body`: the stable id of the rigid body
//! the sphere belongs to — its own id for a plain sphere, the clump's for every member of a
//! clump) collected by a ParaView `.pvd` file, and CSV
//! time series of global metrics with units in the header.

use crate::world::World;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray, DataSet, ElementType, IOBuffer, Piece,
    PolyDataPiece, Version, VertexNumbers, Vtk,
};

/// Writes one `.vtp` frame of the particles.
pub fn write_vtp(world: &World, path: &Path) -> Result<(), String> {
    let s = &world.spheres;
    let n = s.len();
    let mut pts = Vec::with_capacity(3 * n);
    for x in &s.x {
        pts.extend_from_slice(x);
    }
    let flat = |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flat_map(|a| a.iter().copied()).collect() };
    let mut point = vec![
        scalar_attr("radius_m", IOBuffer::F64(s.radius.clone())),
        vec_attr("velocity_m_per_s", flat(&s.v)),
        vec_attr("angular_velocity_rad_per_s", flat(&s.omega)),
        vec_attr("force_N", flat(&s.force)),
        scalar_attr("charge_C", IOBuffer::F64(s.charge.clone())),
        scalar_attr(
            "material",
            IOBuffer::I32(s.material.iter().map(|&m| m as i32).collect()),
        ),
        scalar_attr(
            "id",
            IOBuffer::I64(s.id.iter().map(|&i| i as i64).collect()),
        ),
        // stable body id: a plain sphere's own id, the clump's id for every member of a clump
        scalar_attr(
            "body",
            IOBuffer::I64(world.body_ids().iter().map(|&i| i as i64).collect()),
        ),
    ];
    if let Some(c) = world.charge.as_ref().filter(|c| c.transferred_c.len() == n) {
        // charge history of the charge stage (crate::charge)
        point.push(scalar_attr(
            "charge_transferred_C",
            IOBuffer::F64(c.transferred_c.clone()),
        ));
        point.push(scalar_attr(
            "charge_contacts",
            IOBuffer::I64(c.contacts.iter().map(|&k| k as i64).collect()),
        ));
        if c.grounded_c.len() == n {
            point.push(scalar_attr(
                "charge_to_ground_C",
                IOBuffer::F64(c.grounded_c.clone()),
            ));
        }
    }
    let title = format!(
        "tribospread DEM step {} t = {:.6e} s",
        world.step, world.time
    );
    write_points(path, title, pts, point)
}

/// Writes one `.vtp` frame of the contacts of `world` ([`World::for_each_contact_record`]): one
/// vertex per contact in touch at its contact point, with point data `normal_force_N`,
/// `tangential_force_N` (vectors, the force on particle i), `overlap_m`, `i_id`, `j_id` (−1 for
/// a wall) and `wall` (the wall index, −1 for a particle pair).
pub fn write_pair_force_vtp(world: &World, path: &Path) -> Result<(), String> {
    let (mut pts, mut fnv, mut ftv) = (Vec::new(), Vec::new(), Vec::new());
    let (mut overlap, mut ids_i, mut ids_j, mut walls) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let ids = &world.spheres.id;
    world.for_each_contact_record(|c| {
        pts.extend_from_slice(&c.point);
        fnv.extend_from_slice(&c.normal);
        ftv.extend_from_slice(&c.tangential);
        overlap.push(c.overlap);
        ids_i.push(ids[c.i] as i64);
        let (j, w) = match c.other {
            crate::world::Other::Particle(j) => (ids[j] as i64, -1),
            crate::world::Other::Wall(w) => (-1, w as i64),
        };
        ids_j.push(j);
        walls.push(w);
    });
    let point = vec![
        vec_attr("normal_force_N", fnv),
        vec_attr("tangential_force_N", ftv),
        scalar_attr("overlap_m", IOBuffer::F64(overlap)),
        scalar_attr("i_id", IOBuffer::I64(ids_i)),
        scalar_attr("j_id", IOBuffer::I64(ids_j)),
        scalar_attr("wall", IOBuffer::I64(walls)),
    ];
    let title = format!(
        "tribospread DEM contacts step {} t = {:.6e} s",
        world.step, world.time
    );
    write_points(path, title, pts, point)
}

/// A vector point attribute (three components per point).
fn vec_attr(name: &str, data: Vec<f64>) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Vectors,
        data: IOBuffer::F64(data),
    })
}

/// A scalar point attribute.
fn scalar_attr(name: &str, data: IOBuffer) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.into(),
        elem: ElementType::Scalars {
            num_comp: 1,
            lookup_table: None,
        },
        data,
    })
}

/// Writes a `.vtp` point cloud: one vertex per point of `pts` (x, y, z flattened), with the
/// point data `point`.
fn write_points(
    path: &Path,
    title: String,
    pts: Vec<f64>,
    point: Vec<Attribute>,
) -> Result<(), String> {
    let n = (pts.len() / 3) as u64;
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title,
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::PolyData {
            meta: None,
            pieces: vec![Piece::Inline(Box::new(PolyDataPiece {
                points: IOBuffer::F64(pts),
                verts: Some(VertexNumbers::XML {
                    connectivity: (0..n).collect(),
                    offsets: (1..=n).collect(),
                }),
                lines: None,
                polys: None,
                strips: None,
                data: Attributes {
                    point,
                    cell: vec![],
                },
            }))],
        },
    };
    vtk.export(path)
        .map_err(|e| format!("{}: cannot write VTK frame: {e}", path.display()))
}

/// A series of `.vtp` frames in a folder, indexed by a `.pvd` collection (serialisable, so
/// that a checkpointed run resumes its series).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct VtkSeries {
    dir: PathBuf,
    stem: String,
    frames: Vec<(f64, String)>,
}

impl VtkSeries {
    /// Frames go to `dir/stem_NNNNNN.vtp`, the collection to `dir/stem.pvd`.
    pub fn new(dir: &Path, stem: &str) -> Self {
        VtkSeries {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            frames: Vec::new(),
        }
    }

    /// Continues a series (after a restart) from the frames already in `dir/stem.pvd`.
    pub fn resume(dir: &Path, stem: &str) -> Self {
        let mut s = Self::new(dir, stem);
        if let Ok(text) = std::fs::read_to_string(dir.join(format!("{stem}.pvd"))) {
            for line in text.lines() {
                let t = line
                    .split("timestep=\"")
                    .nth(1)
                    .and_then(|r| r.split('"').next())
                    .and_then(|v| v.parse::<f64>().ok());
                let f = line
                    .split("file=\"")
                    .nth(1)
                    .and_then(|r| r.split('"').next());
                if let (Some(t), Some(f)) = (t, f) {
                    s.frames.push((t, f.to_string()));
                }
            }
        }
        s
    }

    /// Writes a frame of the particles of `world` and rewrites the collection.
    pub fn write(&mut self, world: &World) -> Result<PathBuf, String> {
        self.write_with(world, write_vtp)
    }

    /// Writes a frame of `world` with `frame` (e.g. [`write_pair_force_vtp`]) and rewrites the
    /// collection.
    pub fn write_with(
        &mut self,
        world: &World,
        frame: impl Fn(&World, &Path) -> Result<(), String>,
    ) -> Result<PathBuf, String> {
        let name = format!("{}_{:07}.vtp", self.stem, world.step);
        let path = self.dir.join(&name);
        frame(world, &path)?;
        self.frames.retain(|(_, f)| f != &name);
        self.frames.push((world.time, name));
        let mut pvd = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n");
        for (t, f) in &self.frames {
            let _ = writeln!(
                pvd,
                "    <DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
            );
        }
        pvd.push_str("  </Collection>\n</VTKFile>\n");
        let p = self.dir.join(format!("{}.pvd", self.stem));
        std::fs::write(&p, pvd).map_err(|e| format!("{}: {e}", p.display()))?;
        Ok(path)
    }
}

/// Columns (with units) the CSV time series can hold, in their default order.
pub const CSV_COLUMNS: [&str; 11] = [
    "step",
    "time_s",
    "kinetic_energy_J",
    "rotational_energy_J",
    "mean_coordination",
    "contacts",
    "wall_contacts",
    "max_overlap_ratio",
    "neighbor_builds",
    "momentum_x_kg_m_per_s",
    "total_charge_C",
];

/// The default header of the CSV time series (the first nine columns).
pub const CSV_HEADER: &str =
    "step,time_s,kinetic_energy_J,rotational_energy_J,mean_coordination,contacts,wall_contacts,max_overlap_ratio,neighbor_builds";

/// Checks a list of column names; returns their indices into [`CSV_COLUMNS`].
pub fn csv_column_indices(names: &[String]) -> Result<Vec<usize>, String> {
    names
        .iter()
        .map(|n| {
            CSV_COLUMNS.iter().position(|c| c == n).ok_or_else(|| {
                format!(
                    "unknown CSV column `{n}`; known: {}",
                    CSV_COLUMNS.join(", ")
                )
            })
        })
        .collect()
}

fn csv_value(w: &World, k: usize) -> String {
    match k {
        0 => w.step.to_string(),
        1 => format!("{:.9e}", w.time),
        2 => format!("{:.9e}", w.kinetic_energy().0),
        3 => format!("{:.9e}", w.kinetic_energy().1),
        4 => format!("{:.6}", w.coordination()),
        5 => w.stats.contacts.to_string(),
        6 => w.stats.wall_contacts.to_string(),
        7 => format!("{:.6e}", w.stats.max_overlap_ratio),
        8 => w.nlist.builds.to_string(),
        9 => format!("{:.9e}", w.momentum()[0]),
        _ => format!("{:.9e}", w.spheres.charge.iter().sum::<f64>()),
    }
}

/// A CSV time series of global metrics.
pub struct CsvSeries {
    out: std::io::BufWriter<std::fs::File>,
    columns: Vec<usize>,
    line: String,
}

impl CsvSeries {
    /// Creates (or, with `append`, continues) the file at `path` with the default columns.
    pub fn create(path: &Path, append: bool) -> Result<Self, String> {
        Self::with_columns(path, append, &(0..9).collect::<Vec<_>>())
    }

    /// Creates the file with the given columns (indices into [`CSV_COLUMNS`]).
    pub fn with_columns(path: &Path, append: bool, columns: &[usize]) -> Result<Self, String> {
        let exists = path.exists();
        let f = std::fs::OpenOptions::new()
            .create(true)
            .write(true)
            .append(append)
            .truncate(!append)
            .open(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let mut out = std::io::BufWriter::new(f);
        if !(append && exists) {
            let header: Vec<&str> = columns.iter().map(|&k| CSV_COLUMNS[k]).collect();
            writeln!(out, "{}", header.join(","))
                .map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(CsvSeries {
            out,
            columns: columns.to_vec(),
            line: String::new(),
        })
    }

    /// Appends one row for the current state.
    pub fn write(&mut self, w: &World) -> Result<(), String> {
        self.line.clear();
        for (n, &k) in self.columns.iter().enumerate() {
            if n > 0 {
                self.line.push(',');
            }
            self.line.push_str(&csv_value(w, k));
        }
        writeln!(self.out, "{}", self.line).map_err(|e| e.to_string())
    }

    /// Flushes the file.
    pub fn flush(&mut self) -> Result<(), String> {
        self.out.flush().map_err(|e| e.to_string())
    }
}

/// Header of the pair-force file (units in the names): one row per contact in touch at the
/// written step; `j_id` is the other particle's id (empty for a wall), `j_wall` the wall's name
/// (empty for a particle); the contact point, overlap and the force on particle i, split into
/// its normal part (every normal term: Hertz, damping, cohesion, extra terms) and its
/// tangential (friction) part.
pub const PAIR_FORCE_HEADER: &str = "step,time_s,i_id,j_id,j_wall,contact_x_m,contact_y_m,contact_z_m,overlap_m,normal_x_N,normal_y_N,normal_z_N,tangential_x_N,tangential_y_N,tangential_z_N";

/// The pair-force output: every contact's forces at chosen steps, appended to one CSV file
/// ([`PAIR_FORCE_HEADER`]), written from [`World::for_each_contact_record`] after a step.
pub struct PairForceCsv {
    out: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
}

impl PairForceCsv {
    /// Creates the file at `path` (or, with `append`, continues it).
    pub fn create(path: &Path, append: bool) -> Result<Self, String> {
        let exists = path.exists();
        let f = std::fs::OpenOptions::new()
            .create(true)
            .write(true)
            .append(append)
            .truncate(!append)
            .open(path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let mut out = std::io::BufWriter::new(f);
        if !(append && exists) {
            writeln!(out, "{PAIR_FORCE_HEADER}").map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(PairForceCsv {
            out,
            path: path.to_path_buf(),
        })
    }

    /// Appends one row per contact of `w` now; returns the number of rows.
    pub fn write(&mut self, w: &World) -> Result<usize, String> {
        let (step, time) = (w.step, w.time);
        let ids = &w.spheres.id;
        let mut rows = 0usize;
        let mut err: Option<std::io::Error> = None;
        let out = &mut self.out;
        w.for_each_contact_record(|c| {
            if err.is_some() {
                return;
            }
            let (j_id, j_wall) = match c.other {
                crate::world::Other::Particle(j) => (ids[j].to_string(), ""),
                crate::world::Other::Wall(k) => (String::new(), w.walls[k].name.as_str()),
            };
            let (p, fnv, ft) = (c.point, c.normal, c.tangential);
            let r = writeln!(
                out,
                "{step},{time:e},{},{j_id},{j_wall},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                ids[c.i], p[0], p[1], p[2], c.overlap, fnv[0], fnv[1], fnv[2], ft[0], ft[1], ft[2]
            );
            match r {
                Ok(()) => rows += 1,
                Err(e) => err = Some(e),
            }
        });
        match err {
            Some(e) => Err(format!("{}: {e}", self.path.display())),
            None => Ok(rows),
        }
    }

    /// Flushes the file.
    pub fn flush(&mut self) -> Result<(), String> {
        self.out
            .flush()
            .map_err(|e| format!("{}: {e}", self.path.display()))
    }
}
