//! Building a [`World`] in code: materials, pair properties, spheres, clumps, insertions,
//! walls, the contact model and the time step, validated once by [`WorldBuilder::build`].

use super::World;
use crate::contact::{ContactHistory, ContactModel};
use crate::material::{rayleigh_time, Material, PairProps};
use crate::neighbor::{Domain, NeighborList};
use crate::particles::Spheres;
use crate::powder::clump::ClumpTemplate;
use crate::powder::insert::Insertion;
use crate::rigid::body::BodyState;
use crate::rigid::clumps::{member_label, Clumps};
use crate::rigid::quat::Quat;
use crate::vec3::{add, Vec3};
use crate::walls::Wall;

use super::{StageTimes, StepStats, DEFAULT_DT_FRACTION, MAX_DT_FRACTION};

/// What a body added by [`WorldBuilder::insertion`] became.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placed {
    /// A plain sphere (index into [`World::spheres`]).
    Sphere(usize),
    /// A clump (index into [`World::clumps`]).
    Clump(usize),
}

/// Builds a [`World`] in code.
#[derive(Debug, Clone)]
pub struct WorldBuilder {
    domain: Domain,
    spheres: Spheres,
    materials: Vec<Material>,
    pairs: Vec<((u16, u16), PairProps)>,
    default_pair: Option<PairProps>,
    model: ContactModel,
    walls: Vec<Wall>,
    gravity: Vec3,
    local_damping: f64,
    dt: Option<f64>,
    skin: Option<f64>,
    max_overlap_fraction: f64,
    sort_every: u64,
    clumps: Clumps,
}

impl WorldBuilder {
    /// A builder for the box `domain`; gravity −9.81 m/s² along z.
    pub fn new(domain: Domain) -> Self {
        WorldBuilder {
            domain,
            spheres: Spheres::default(),
            materials: Vec::new(),
            pairs: Vec::new(),
            default_pair: None,
            model: ContactModel::default(),
            walls: Vec::new(),
            gravity: [0.0, 0.0, -9.81],
            local_damping: 0.0,
            dt: None,
            skin: None,
            max_overlap_fraction: 0.2,
            sort_every: 1000,
            clumps: Clumps::default(),
        }
    }

    /// Adds a material; returns its index.
    pub fn material(&mut self, m: Material) -> u16 {
        self.materials.push(m);
        (self.materials.len() - 1) as u16
    }

    /// Sets the contact properties of materials `a` and `b` (symmetric).
    pub fn pair(&mut self, a: u16, b: u16, props: PairProps) -> &mut Self {
        self.pairs.push(((a, b), props));
        self
    }

    /// Contact properties for every pair not set with [`Self::pair`].
    pub fn default_pair(&mut self, props: PairProps) -> &mut Self {
        self.default_pair = Some(props);
        self
    }

    /// Adds a solid sphere at rest; returns its index.
    pub fn sphere(&mut self, material: u16, x: Vec3, radius: f64) -> usize {
        self.sphere_with(material, x, [0.0; 3], [0.0; 3], radius)
    }

    /// Adds a solid sphere with velocity and angular velocity; density from its material.
    pub fn sphere_with(
        &mut self,
        material: u16,
        x: Vec3,
        v: Vec3,
        omega: Vec3,
        radius: f64,
    ) -> usize {
        let density = self
            .materials
            .get(material as usize)
            .map(|m| m.density)
            .unwrap_or(f64::NAN);
        let id = self.spheres.len() as u64 + 1;
        self.spheres
            .push(id, material, x, v, omega, radius, density)
    }

    /// Adds a sphere with an explicit id and density (e.g. read from a data file).
    #[allow(clippy::too_many_arguments)]
    pub fn sphere_full(
        &mut self,
        id: u64,
        material: u16,
        x: Vec3,
        v: Vec3,
        omega: Vec3,
        radius: f64,
        density: f64,
    ) -> usize {
        self.spheres
            .push(id, material, x, v, omega, radius, density)
    }

    /// Adds a rigid clump at rest: `template` (at its real size, body frame = principal frame,
    /// e.g. from [`crate::powder::ShapeLibrary`] scaled with
    /// [`ClumpTemplate::scaled_to_diameter`]) with its centre of mass at `position` and
    /// orientation `orientation` (body → world). Mass and inertia are the template's, rescaled
    /// to the density of `material`. Returns the clump index (into [`World::clumps`]).
    pub fn clump(
        &mut self,
        material: u16,
        position: Vec3,
        orientation: Quat,
        template: &ClumpTemplate,
    ) -> usize {
        self.clump_with(
            material,
            position,
            orientation,
            [0.0; 3],
            [0.0; 3],
            template,
        )
    }

    /// Adds a rigid clump with a centre-of-mass velocity (m/s) and a world angular velocity
    /// (rad/s); see [`Self::clump`].
    pub fn clump_with(
        &mut self,
        material: u16,
        position: Vec3,
        orientation: Quat,
        velocity: Vec3,
        omega: Vec3,
        template: &ClumpTemplate,
    ) -> usize {
        let density = self
            .materials
            .get(material as usize)
            .map(|m| m.density)
            .unwrap_or(f64::NAN);
        let k = density / template.density;
        let mut b = BodyState::at_rest(
            position,
            orientation.normalized(),
            template.mass * k,
            template.inertia.map(|i| i * k),
        );
        b.velocity = velocity;
        b.set_angular_velocity(omega);
        let members: Vec<(Vec3, f64)> = template
            .spheres
            .iter()
            .map(|m| (m.centre, m.radius))
            .collect();
        self.push_clump(material, b, &members)
    }

    /// Adds every body of a rain insertion ([`crate::powder::insert::rain`]) of `material`:
    /// one-member bodies as plain spheres (the fast path), the others as clumps. `templates` are
    /// the templates the insertion was made from (their density is rescaled to the material's).
    /// Returns what each placed body became, in the order of `placed.bodies`.
    pub fn insertion(
        &mut self,
        material: u16,
        placed: &Insertion,
        templates: &[ClumpTemplate],
    ) -> Vec<Placed> {
        let density = self
            .materials
            .get(material as usize)
            .map(|m| m.density)
            .unwrap_or(f64::NAN);
        let mut out = Vec::with_capacity(placed.bodies.len());
        for b in &placed.bodies {
            let members = &placed.spheres[b.first_sphere..b.first_sphere + b.sphere_count];
            let t_density = templates
                .get(b.template)
                .map(|t| t.density)
                .unwrap_or(density);
            let k = density / t_density;
            if members.len() == 1 {
                let m = &members[0];
                out.push(Placed::Sphere(
                    self.sphere_with(material, m.centre, b.velocity, [0.0; 3], m.radius),
                ));
            } else {
                let mut st = BodyState::at_rest(
                    b.position,
                    b.orientation,
                    b.mass * k,
                    b.inertia.map(|i| i * k),
                );
                st.velocity = b.velocity;
                let mm: Vec<(Vec3, f64)> =
                    members.iter().map(|m| (m.body_offset, m.radius)).collect();
                out.push(Placed::Clump(self.push_clump(material, st, &mm)));
            }
        }
        out
    }

    /// Member spheres of a clump: (offset in the body frame, radius); mass shares by volume.
    fn push_clump(&mut self, material: u16, b: BodyState, members: &[(Vec3, f64)]) -> usize {
        let c = self.clumps.len();
        let vsum: f64 = members.iter().map(|m| m.1 * m.1 * m.1).sum();
        let w = b.angular_velocity();
        let mut entries = Vec::with_capacity(members.len());
        let first_id = self.spheres.len() as u64 + 1;
        for &(off, r) in members {
            let rw = crate::rigid::clumps::lever_arm(b.orientation, off);
            let x = add(b.position, rw);
            let v = add(b.velocity, crate::rigid::cross(w, rw));
            let id = self.spheres.len() as u64 + 1;
            let i = self.spheres.push(id, material, x, v, w, r, 1.0);
            let share = b.mass * r * r * r / vsum;
            self.spheres.mass[i] = share;
            self.spheres.inertia[i] = 0.4 * share * r * r;
            self.spheres.body[i] = member_label(c);
            entries.push((i as u32, off));
        }
        self.clumps.push(first_id, b, &entries)
    }

    /// The clumps added so far.
    pub fn clumps(&self) -> &Clumps {
        &self.clumps
    }

    /// Adds a wall.
    pub fn wall(&mut self, w: Wall) -> &mut Self {
        self.walls.push(w);
        self
    }

    /// Sets the contact model.
    pub fn model(&mut self, m: ContactModel) -> &mut Self {
        self.model = m;
        self
    }

    /// Sets the local (non-viscous, Cundall) damping coefficient of the kicks, 0 ≤ d < 1
    /// (default 0): each component of a velocity change is scaled by 1 − d·sgn(Δv·(v + Δv)),
    /// gravity included (YADE's `NewtonIntegrator.damping`; see the integrate stage).
    pub fn local_damping(&mut self, d: f64) -> &mut Self {
        self.local_damping = d;
        self
    }

    /// Sets gravity, m/s².
    pub fn gravity(&mut self, g: Vec3) -> &mut Self {
        self.gravity = g;
        self
    }

    /// Sets the time step (None = 0.2 × Rayleigh time of the smallest particle).
    pub fn dt(&mut self, dt: Option<f64>) -> &mut Self {
        self.dt = dt;
        self
    }

    /// Sets the Verlet skin, m (None = 0.2 × largest radius).
    pub fn skin(&mut self, skin: Option<f64>) -> &mut Self {
        self.skin = skin;
        self
    }

    /// Stop when an overlap exceeds this fraction of the smaller radius (default 0.2).
    pub fn max_overlap_fraction(&mut self, f: f64) -> &mut Self {
        self.max_overlap_fraction = f;
        self
    }

    /// Re-order particles every this many steps (0 = never; default 1000).
    pub fn sort_every(&mut self, n: u64) -> &mut Self {
        self.sort_every = n;
        self
    }

    /// The spheres added so far.
    pub fn spheres(&self) -> &Spheres {
        &self.spheres
    }

    /// Validates everything, mixes the pair coefficients, sets the time step and builds the
    /// neighbour list. Errors are one-line messages naming the bad item.
    pub fn build(self) -> Result<World, String> {
        let nm = self.materials.len();
        if nm == 0 {
            return Err("no material defined".into());
        }
        for m in &self.materials {
            m.validate()?;
        }
        // every switched-on contact term checks its parameters once
        self.model.validate()?;
        for k in 0..3 {
            if !(self.domain.hi[k] > self.domain.lo[k]) {
                return Err(format!(
                    "domain: hi must exceed lo along {}",
                    ["x", "y", "z"][k]
                ));
            }
        }
        let mut props: Vec<Option<PairProps>> = vec![None; nm * nm];
        for &((a, b), p) in &self.pairs {
            if a as usize >= nm || b as usize >= nm {
                return Err(format!("pair ({a}, {b}): unknown material index"));
            }
            p.validate(&format!(
                "pair {}–{}",
                self.materials[a as usize].name, self.materials[b as usize].name
            ))?;
            props[a as usize * nm + b as usize] = Some(p);
            props[b as usize * nm + a as usize] = Some(p);
        }
        let mut pair_props = Vec::with_capacity(nm * nm);
        for a in 0..nm {
            for b in 0..nm {
                match props[a * nm + b].or(self.default_pair) {
                    Some(p) => pair_props.push(p),
                    None => {
                        // only an error if the pair can meet
                        pair_props.push(PairProps::default());
                    }
                }
            }
        }
        let s = &self.spheres;
        let mut used = vec![false; nm];
        for i in 0..s.len() {
            let m = s.material[i] as usize;
            if m >= nm {
                return Err(format!("particle {}: unknown material index {m}", s.id[i]));
            }
            used[m] = true;
            let r = s.radius[i];
            if !(r.is_finite() && r > 0.0) {
                return Err(format!(
                    "particle {}: radius must be > 0 m, got {r}",
                    s.id[i]
                ));
            }
            if !s.x[i].iter().all(|c| c.is_finite()) || !s.v[i].iter().all(|c| c.is_finite()) {
                return Err(format!(
                    "particle {}: non-finite position or velocity",
                    s.id[i]
                ));
            }
        }
        for (c, b) in self.clumps.state.iter().enumerate() {
            let ok = b.mass.is_finite()
                && b.mass > 0.0
                && b.inertia.iter().all(|&i| i.is_finite() && i > 0.0)
                && b.position
                    .iter()
                    .chain(b.velocity.iter())
                    .all(|x| x.is_finite())
                && b.angular_momentum.iter().all(|x| x.is_finite());
            if !ok {
                return Err(format!(
                    "clump {} (id {}): mass, inertia, position and velocity must be finite, mass and inertia > 0 (mass {:e} kg, inertia {:?} kg·m²)",
                    c, self.clumps.id[c], b.mass, b.inertia
                ));
            }
        }
        for w in &self.walls {
            if w.material as usize >= nm {
                return Err(format!(
                    "wall {}: unknown material index {}",
                    w.name, w.material
                ));
            }
            if let crate::walls::WallShape::Cone(c) = &w.shape {
                c.validate().map_err(|e| format!("wall {}: {e}", w.name))?;
            }
        }
        // every pair of materials that can meet needs properties
        let mut meets: Vec<(usize, usize)> = Vec::new();
        for a in 0..nm {
            for b in a..nm {
                if used[a] && used[b] {
                    meets.push((a, b));
                }
            }
            if used[a] {
                for w in &self.walls {
                    let b = w.material as usize;
                    meets.push((a.min(b), a.max(b)));
                }
            }
        }
        for (a, b) in meets {
            if props[a * nm + b].is_none() && self.default_pair.is_none() {
                return Err(format!(
                    "no contact properties for the material pair {} – {}",
                    self.materials[a].name, self.materials[b].name
                ));
            }
        }
        // time step
        let mut t_r = f64::INFINITY;
        let mut smallest = 0usize;
        for i in 0..s.len() {
            let m = &self.materials[s.material[i] as usize];
            let t = rayleigh_time(s.radius[i], m.density, m.sim_youngs_modulus, m.poisson);
            if t < t_r {
                t_r = t;
                smallest = i;
            }
        }
        let dt = match self.dt {
            None => {
                if t_r.is_finite() {
                    DEFAULT_DT_FRACTION * t_r
                } else {
                    1e-6
                }
            }
            Some(dt) => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(format!("dt must be > 0 s, got {dt}"));
                }
                if t_r.is_finite() && dt > MAX_DT_FRACTION * t_r {
                    return Err(format!(
                        "unsafe time step: dt = {dt:.4e} s exceeds {MAX_DT_FRACTION} × the Rayleigh time {t_r:.4e} s of the smallest particle (id {}, radius {:.3e} m, E = {:.3e} Pa); use dt <= {:.4e} s (default {:.4e} s) or soften the modulus",
                        s.id[smallest],
                        s.radius[smallest],
                        self.materials[s.material[smallest] as usize].sim_youngs_modulus,
                        MAX_DT_FRACTION * t_r,
                        DEFAULT_DT_FRACTION * t_r
                    ));
                }
                dt
            }
        };
        let rmax = s.radius.iter().cloned().fold(0.0, f64::max);
        let skin = self.skin.unwrap_or(0.2 * rmax.max(1e-12));
        if !(skin.is_finite() && skin > 0.0) {
            return Err(format!("skin must be > 0 m, got {skin}"));
        }
        if !(self.local_damping >= 0.0 && self.local_damping < 1.0) {
            return Err(format!(
                "local_damping must be in [0, 1), got {}",
                self.local_damping
            ));
        }
        let n = s.len();
        let nw = self.walls.len();
        let mut world = World {
            domain: self.domain,
            spheres: self.spheres,
            materials: self.materials,
            pair_props,
            model: self.model,
            walls: self.walls,
            gravity: self.gravity,
            local_damping: self.local_damping,
            dt,
            skin,
            time: 0.0,
            step: 0,
            max_overlap_fraction: self.max_overlap_fraction,
            sort_every: self.sort_every,
            last_sort: 0,
            nlist: NeighborList::default(),
            wall_hist: vec![ContactHistory::default(); n * nw],
            stats: StepStats::default(),
            forces_valid: false,
            coeffs: Vec::new(),
            range: 0.0,
            scratch: Default::default(),
            times: StageTimes::default(),
            field: None,
            charge: None,
            clumps: self.clumps,
            contact_mass: Vec::new(),
            member_arms: Vec::new(),
        };
        world.prepare()?;
        let sort = world.sort_every > 0;
        crate::pipeline::neighbors::rebuild(&mut world, sort)?;
        Ok(world)
    }
}
