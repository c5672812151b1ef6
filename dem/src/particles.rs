//! Particle state in struct-of-arrays form.
//!
//! The contact SPHERES carry the geometry the contact loop needs (position, velocity, angular
//! velocity, radius, material); each sphere names the rigid BODY it belongs to in `body`. For a
//! plain sphere `body[i] == i` and the sphere is its own body: it is integrated by the sphere
//! integrator with its own mass and inertia. The members of a multi-sphere clump carry the label
//! `MEMBER | c` of clump c ([`crate::rigid::clumps`]); the world sums their forces and torques to
//! the clump and moves them rigidly; the contact loop does not change.

use crate::vec3::Vec3;
use serde::{Deserialize, Serialize};

/// Spheres, SoA. All vectors have the same length.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Spheres {
    /// Stable identifier (from the input; survives re-ordering).
    pub id: Vec<u64>,
    /// Body index (== own index for a plain sphere).
    pub body: Vec<u32>,
    /// Material index into the world's material table.
    pub material: Vec<u16>,
    /// Centre position, m.
    pub x: Vec<Vec3>,
    /// Centre velocity, m/s.
    pub v: Vec<Vec3>,
    /// Angular velocity, rad/s.
    pub omega: Vec<Vec3>,
    /// Radius, m.
    pub radius: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Moment of inertia about the centre, kg·m² (2/5 m r² for a solid sphere).
    pub inertia: Vec<f64>,
    /// Electric charge, C (carried now, used by the charge model).
    pub charge: Vec<f64>,
    /// Force of the last step, N.
    pub force: Vec<Vec3>,
    /// Torque of the last step, N·m.
    pub torque: Vec<Vec3>,
}

impl Spheres {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Appends a solid sphere of density `density`; returns its index.
    pub fn push(
        &mut self,
        id: u64,
        material: u16,
        x: Vec3,
        v: Vec3,
        omega: Vec3,
        radius: f64,
        density: f64,
    ) -> usize {
        let i = self.x.len();
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius;
        self.id.push(id);
        self.body.push(i as u32);
        self.material.push(material);
        self.x.push(x);
        self.v.push(v);
        self.omega.push(omega);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(0.4 * mass * radius * radius);
        self.charge.push(0.0);
        self.force.push([0.0; 3]);
        self.torque.push([0.0; 3]);
        i
    }

    /// Re-orders every array by `order` (new index k takes old index `order[k]`).
    pub fn permute(&mut self, order: &[u32]) {
        fn p<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let old = std::mem::take(v);
            v.extend(order.iter().map(|&o| old[o as usize]));
        }
        p(&mut self.id, order);
        p(&mut self.material, order);
        p(&mut self.x, order);
        p(&mut self.v, order);
        p(&mut self.omega, order);
        p(&mut self.radius, order);
        p(&mut self.mass, order);
        p(&mut self.inertia, order);
        p(&mut self.charge, order);
        p(&mut self.force, order);
        p(&mut self.torque, order);
        p(&mut self.body, order);
        // plain spheres stay their own bodies; clump members keep their clump label
        for (k, b) in self.body.iter_mut().enumerate() {
            if *b & crate::rigid::clumps::MEMBER == 0 {
                *b = k as u32;
            }
        }
    }

    /// Translational kinetic energy Σ ½ m v², J (fixed-order sum).
    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for i in 0..self.len() {
            let v = self.v[i];
            e += 0.5 * self.mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        }
        e
    }

    /// Rotational kinetic energy Σ ½ I ω², J.
    pub fn rotational_energy(&self) -> f64 {
        let mut e = 0.0;
        for i in 0..self.len() {
            let w = self.omega[i];
            e += 0.5 * self.inertia[i] * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        }
        e
    }

    /// Total linear momentum Σ m v, kg·m/s.
    pub fn momentum(&self) -> Vec3 {
        let mut p = [0.0; 3];
        for i in 0..self.len() {
            for k in 0..3 {
                p[k] += self.mass[i] * self.v[i][k];
            }
        }
        p
    }
}
