//! Hard ground shadows: each solid body's shadow footprint on the ground (its bounding
//! sphere swept along the light) is binned into a uniform grid, so a ground point casts its
//! shadow ray only against the few bodies whose footprint covers it.

use crate::geometry::{Ray, Vec3};
use crate::prepare::Prepared;

/// Cells per side of the footprint grid.
const CELLS: usize = 24;

/// Footprints of the shadow casters, binned on the ground plane.
#[derive(Debug, Default)]
pub(crate) struct ShadowGrid {
    /// Shadow-ray direction (towards the light, unit), world.
    to_light: Vec3,
    lo: [f32; 2],
    inv_cell: [f32; 2],
    /// Per caster: index into the prepared solids and its footprint box `[x0, y0, x1, y1]`.
    casters: Vec<(usize, [f32; 4])>,
    /// CSR layout: caster ids of cell `c` are `items[offsets[c]..offsets[c + 1]]`.
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl ShadowGrid {
    /// Rebuilds the grid for `solids` on the plane `z = height` under light direction
    /// `light` (the way the light travels); no shadows when the light is not from above.
    pub fn rebuild(&mut self, solids: &[Prepared], light: Vec3, height: f32) {
        self.casters.clear();
        self.items.clear();
        self.offsets.clear();
        let l = light.normalize();
        // Also false for NaN.
        if l.z.is_nan() || l.z >= -1e-3 {
            return;
        }
        self.to_light = -l;
        let (kx, ky) = (l.x / l.z, l.y / l.z);
        let (gx, gy) = ((1.0 + kx * kx).sqrt(), (1.0 + ky * ky).sqrt());
        for (i, s) in solids.iter().enumerate() {
            let r = s.prim.bounding_radius();
            if s.centre.z + r < height {
                continue;
            }
            // Centre projected along the light onto the plane; the swept sphere's extent is
            // r * sqrt(1 + (l_x / l_z)^2) in x (likewise y).
            let along = (height - s.centre.z) / l.z;
            let (px, py) = (s.centre.x + along * l.x, s.centre.y + along * l.y);
            let (ex, ey) = (r * gx, r * gy);
            self.casters.push((i, [px - ex, py - ey, px + ex, py + ey]));
        }
        self.bin();
    }

    fn bin(&mut self) {
        if self.casters.is_empty() {
            return;
        }
        let mut lo = [f32::INFINITY; 2];
        let mut hi = [f32::NEG_INFINITY; 2];
        for (_, b) in &self.casters {
            lo = [lo[0].min(b[0]), lo[1].min(b[1])];
            hi = [hi[0].max(b[2]), hi[1].max(b[3])];
        }
        self.lo = lo;
        let n = CELLS as f32;
        self.inv_cell = [n / (hi[0] - lo[0]).max(1e-6), n / (hi[1] - lo[1]).max(1e-6)];
        let mut counts = vec![0u32; CELLS * CELLS + 1];
        self.for_each_cell_pair(|cell, _| counts[cell + 1] += 1);
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        self.offsets = counts.clone();
        self.items = vec![0; counts[CELLS * CELLS] as usize];
        let mut fill = counts;
        let mut pairs = Vec::new();
        self.for_each_cell_pair(|cell, caster| pairs.push((cell, caster)));
        for (cell, caster) in pairs {
            self.items[fill[cell] as usize] = caster as u32;
            fill[cell] += 1;
        }
    }

    fn for_each_cell_pair(&self, mut f: impl FnMut(usize, usize)) {
        for (k, (_, b)) in self.casters.iter().enumerate() {
            let (cx0, cy0) = self.cell_of(b[0], b[1]);
            let (cx1, cy1) = self.cell_of(b[2], b[3]);
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    f(cy * CELLS + cx, k);
                }
            }
        }
    }

    fn cell_of(&self, x: f32, y: f32) -> (usize, usize) {
        let cx = ((x - self.lo[0]) * self.inv_cell[0]).clamp(0.0, CELLS as f32 - 1.0);
        let cy = ((y - self.lo[1]) * self.inv_cell[1]).clamp(0.0, CELLS as f32 - 1.0);
        (cx as usize, cy as usize)
    }

    /// Whether ground point `p` is shadowed by one of `solids`.
    pub fn occluded(&self, p: Vec3, solids: &[Prepared]) -> bool {
        if self.offsets.is_empty() {
            return false;
        }
        let (fx, fy) = (
            (p.x - self.lo[0]) * self.inv_cell[0],
            (p.y - self.lo[1]) * self.inv_cell[1],
        );
        let n = CELLS as f32;
        if !(fx >= 0.0 && fy >= 0.0 && fx < n && fy < n) {
            return false;
        }
        let cell = fy as usize * CELLS + fx as usize;
        let range = self.offsets[cell] as usize..self.offsets[cell + 1] as usize;
        self.items[range].iter().any(|&k| {
            let (i, b) = self.casters[k as usize];
            if p.x < b[0] || p.x > b[2] || p.y < b[1] || p.y > b[3] {
                return false;
            }
            let s = &solids[i];
            let ray = Ray {
                origin: s.to_local * (p - s.centre),
                dir: s.to_local * self.to_light,
            };
            s.prim.intersect(&ray, 1e-4).is_some()
        })
    }
}
