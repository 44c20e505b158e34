//! Marching tetrahedra on a regular grid: a watertight, consistently oriented triangle mesh
//! of the zero level set of a signed distance function (negative inside).

use nalgebra::Vector3;
use std::collections::HashMap;

/// The six tetrahedra of the Kuhn subdivision of a unit cube (corner bits x=1, y=2, z=4):
/// all share the diagonal 0→7, so neighbouring cubes triangulate shared faces identically.
const TETS: [[usize; 4]; 6] = [
    [0, 1, 3, 7],
    [0, 1, 5, 7],
    [0, 2, 3, 7],
    [0, 2, 6, 7],
    [0, 4, 5, 7],
    [0, 4, 6, 7],
];

/// A regular sampling grid.
pub struct Grid {
    /// Minimum corner.
    pub origin: Vector3<f64>,
    /// Spacing.
    pub h: f64,
    /// Samples per axis.
    pub n: [usize; 3],
}

impl Grid {
    fn point(&self, i: usize, j: usize, k: usize) -> Vector3<f64> {
        self.origin + Vector3::new(i as f64, j as f64, k as f64) * self.h
    }
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }
}

/// Extracts the zero level set of `sdf` sampled on `grid`.
pub fn mesh_level_set(
    grid: &Grid,
    sdf: impl Fn(&Vector3<f64>) -> f64,
) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let [nx, ny, nz] = grid.n;
    let mut values = vec![0.0; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let v = sdf(&grid.point(i, j, k));
                // Keep samples off the surface so every crossing is strict.
                values[grid.index(i, j, k)] = if v.abs() < 1e-9 { 1e-9 } else { v };
            }
        }
    }
    let mut mesh = Builder {
        grid,
        values: &values,
        verts: Vec::new(),
        faces: Vec::new(),
        edges: HashMap::new(),
    };
    for k in 0..nz - 1 {
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let corners: [usize; 8] = std::array::from_fn(|c| {
                    grid.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))
                });
                for tet in TETS {
                    mesh.tet([
                        corners[tet[0]],
                        corners[tet[1]],
                        corners[tet[2]],
                        corners[tet[3]],
                    ]);
                }
            }
        }
    }
    (mesh.verts, mesh.faces)
}

struct Builder<'a> {
    grid: &'a Grid,
    values: &'a [f64],
    verts: Vec<Vector3<f64>>,
    faces: Vec<[u32; 3]>,
    edges: HashMap<(usize, usize), u32>,
}

impl Builder<'_> {
    fn pos(&self, g: usize) -> Vector3<f64> {
        let [nx, ny, _] = self.grid.n;
        self.grid.point(g % nx, (g / nx) % ny, g / (nx * ny))
    }

    fn edge_vertex(&mut self, a: usize, b: usize) -> u32 {
        let key = (a.min(b), a.max(b));
        if let Some(&v) = self.edges.get(&key) {
            return v;
        }
        let (fa, fb) = (self.values[a], self.values[b]);
        let t = fa / (fa - fb);
        let p = self.pos(a) + (self.pos(b) - self.pos(a)) * t;
        let id = self.verts.len() as u32;
        self.verts.push(p);
        self.edges.insert(key, id);
        id
    }

    fn tet(&mut self, c: [usize; 4]) {
        let (inside, outside): (Vec<usize>, Vec<usize>) =
            c.iter().partition(|&&g| self.values[g] < 0.0);
        if inside.is_empty() || outside.is_empty() {
            return;
        }
        let centroid = |s: &Self, set: &[usize]| {
            set.iter().map(|&g| s.pos(g)).sum::<Vector3<f64>>() / set.len() as f64
        };
        let outward = centroid(self, &outside) - centroid(self, &inside);
        match (inside.len(), outside.len()) {
            (1, 3) | (3, 1) => {
                let (lone, others) = if inside.len() == 1 {
                    (inside[0], outside)
                } else {
                    (outside[0], inside)
                };
                let v: Vec<u32> = others.iter().map(|&o| self.edge_vertex(lone, o)).collect();
                self.push_tri([v[0], v[1], v[2]], &outward);
            }
            _ => {
                let (a, b) = (inside[0], inside[1]);
                let (p, q) = (outside[0], outside[1]);
                let (v0, v1, v2, v3) = (
                    self.edge_vertex(a, p),
                    self.edge_vertex(a, q),
                    self.edge_vertex(b, q),
                    self.edge_vertex(b, p),
                );
                self.push_tri([v0, v1, v2], &outward);
                self.push_tri([v0, v2, v3], &outward);
            }
        }
    }

    fn push_tri(&mut self, mut t: [u32; 3], outward: &Vector3<f64>) {
        let [a, b, c] = t.map(|i| self.verts[i as usize]);
        if (b - a).cross(&(c - a)).dot(outward) < 0.0 {
            t.swap(1, 2);
        }
        self.faces.push(t);
    }
}

/// Taubin smoothing (λ/μ steps): improves triangle quality without shrinking the shape much.
pub fn taubin_smooth(verts: &mut [Vector3<f64>], faces: &[[u32; 3]], iterations: usize) {
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); verts.len()];
    for f in faces {
        for e in 0..3 {
            let (a, b) = (f[e], f[(e + 1) % 3]);
            nbrs[a as usize].push(b);
            nbrs[b as usize].push(a);
        }
    }
    for n in &mut nbrs {
        n.sort_unstable();
        n.dedup();
    }
    for _ in 0..iterations {
        for factor in [0.5, -0.53] {
            let delta: Vec<Vector3<f64>> = (0..verts.len())
                .map(|i| {
                    let n = &nbrs[i];
                    let mean = n.iter().map(|&j| verts[j as usize]).sum::<Vector3<f64>>()
                        / n.len().max(1) as f64;
                    (mean - verts[i]) * factor
                })
                .collect();
            verts.iter_mut().zip(delta).for_each(|(v, d)| *v += d);
        }
    }
}
