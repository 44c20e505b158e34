//! The ray caster: solid bodies into a depth buffer (each body only inside its screen
//! rectangle), a shading pass (Lambert + ambient + camera fill, checker ground with hard
//! shadows, sky), then ghosts blended far to near, then optional supersampling reduction.

use crate::camera::Camera;
use crate::error::Result;
use crate::frame::Frame;
use crate::geometry::{Ray, Vec3};
use crate::prepare::{PixelRays, Prepared};
use crate::scene::{Ground, Light, Rgb, Scene};
use crate::shadow::ShadowGrid;

/// Hits closer than this view depth (m) are clipped.
const NEAR: f32 = 1e-3;
/// No body at this pixel.
const NO_BODY: u32 = u32::MAX;

/// Quality settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Rays per pixel side (1 = one ray per pixel; 2 = 4 rays averaged, smoother edges).
    pub supersample: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { supersample: 1 }
    }
}

/// A reusable renderer: keeps its buffers between frames.
#[derive(Debug, Default)]
pub struct Renderer {
    /// Quality settings.
    pub options: RenderOptions,
    width: usize,
    height: usize,
    depth: Vec<f32>,
    ids: Vec<u32>,
    normals: Vec<Vec3>,
    solids: Vec<Prepared>,
    ghosts: Vec<Prepared>,
    shadows: ShadowGrid,
    work: Option<Frame>,
}

impl Renderer {
    /// A renderer with the given options.
    pub fn new(options: RenderOptions) -> Self {
        Renderer {
            options,
            ..Renderer::default()
        }
    }

    /// Renders `scene` seen by `camera` into `frame` (its size is kept).
    pub fn render(&mut self, scene: &Scene, camera: &Camera, frame: &mut Frame) -> Result<()> {
        frame.validate()?;
        let s = self.options.supersample.clamp(1, 4);
        if s == 1 {
            return self.render_at(scene, camera, frame);
        }
        let mut work = self.work.take().unwrap_or(Frame {
            width: 0,
            height: 0,
            rgb: Vec::new(),
        });
        let result = work
            .resize(frame.width * s, frame.height * s)
            .and_then(|()| self.render_at(scene, camera, &mut work));
        if result.is_ok() {
            downsample(&work, s as usize, frame);
        }
        self.work = Some(work);
        result
    }

    /// A new frame of `width × height` with `scene` rendered into it.
    pub fn render_new(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Frame> {
        let mut frame = Frame::new(width, height)?;
        self.render(scene, camera, &mut frame)?;
        Ok(frame)
    }

    /// Index in `scene.bodies` of the solid body seen at pixel `(x, y)` of the last frame
    /// (at the pixel's centre sample), `None` for ground, sky or outside the frame.
    pub fn body_at(&self, x: u32, y: u32) -> Option<usize> {
        let i = self.buffer_index(x, y)?;
        let id = self.ids[i];
        (id != NO_BODY).then(|| self.solids[id as usize].index)
    }

    /// View depth (m) seen at pixel `(x, y)` of the last frame (bodies or ground;
    /// infinite for sky), `None` outside the frame.
    pub fn depth_at(&self, x: u32, y: u32) -> Option<f32> {
        self.buffer_index(x, y).map(|i| self.depth[i])
    }

    fn buffer_index(&self, x: u32, y: u32) -> Option<usize> {
        let s = self.options.supersample.clamp(1, 4) as usize;
        let (bx, by) = (x as usize * s + s / 2, y as usize * s + s / 2);
        (bx < self.width && by < self.height).then(|| by * self.width + bx)
    }

    fn render_at(&mut self, scene: &Scene, camera: &Camera, frame: &mut Frame) -> Result<()> {
        let (w, h) = (frame.width as usize, frame.height as usize);
        let rays = PixelRays::new(camera, frame.width, frame.height);
        self.prepare(scene, camera, &rays, (frame.width, frame.height))?;
        self.reset(w, h);
        self.cast_solids();
        if let Some(ground) = scene.ground.as_ref().filter(|g| g.shadows) {
            let light = scene.light.direction.cast::<f32>();
            self.shadows
                .rebuild(&self.solids, light, ground.height as f32);
        }
        self.shade(scene, &rays, frame);
        self.blend_ghosts(&scene.light, &rays, frame);
        Ok(())
    }

    fn prepare(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        rays: &PixelRays,
        size: (u32, u32),
    ) -> Result<()> {
        self.solids.clear();
        self.ghosts.clear();
        for (index, body) in scene.bodies.iter().enumerate() {
            let p = Prepared::new(index, body, camera, rays, size)?;
            if p.rect.is_empty() || p.alpha <= 0.0 {
                continue;
            }
            if body.is_ghost() {
                self.ghosts.push(p);
            } else {
                self.solids.push(p);
            }
        }
        // Solids near to far, so farther ones are mostly rejected by the depth test before
        // any intersection; ghosts far to near, so nearer ghosts blend over farther ones.
        self.solids.sort_by(|a, b| {
            a.depth
                .partial_cmp(&b.depth)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        self.ghosts.sort_by(|a, b| {
            b.depth
                .partial_cmp(&a.depth)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        Ok(())
    }

    fn reset(&mut self, w: usize, h: usize) {
        self.width = w;
        self.height = h;
        let n = w * h;
        self.depth.clear();
        self.depth.resize(n, f32::INFINITY);
        self.ids.clear();
        self.ids.resize(n, NO_BODY);
        self.normals.resize(n, Vec3::zeros());
    }

    fn cast_solids(&mut self) {
        let w = self.width;
        for (id, s) in self.solids.iter().enumerate() {
            // No point of the body is nearer than this view depth.
            let nearest = s.depth - s.prim.bounding_radius();
            for y in s.rect.y0..=s.rect.y1 {
                let row = y * w;
                for x in s.rect.x0..=s.rect.x1 {
                    if self.depth[row + x] <= nearest {
                        continue;
                    }
                    let ray = Ray {
                        origin: s.eye,
                        dir: s.dir(x, y),
                    };
                    let Some(hit) = s.prim.intersect(&ray, NEAR) else {
                        continue;
                    };
                    let i = row + x;
                    if hit.t < self.depth[i] {
                        self.depth[i] = hit.t;
                        self.ids[i] = id as u32;
                        self.normals[i] = s.to_world * hit.normal;
                    }
                }
            }
        }
    }

    fn shade(&mut self, scene: &Scene, rays: &PixelRays, frame: &mut Frame) {
        let light = LightTerms::new(&scene.light);
        let ground = scene.ground.as_ref().map(|g| GroundTerms::new(g, &light));
        let w = self.width;
        for y in 0..self.height {
            for x in 0..w {
                let i = y * w + x;
                let dir = rays.dir(x, y);
                let t_ground = ground
                    .as_ref()
                    .map_or(f32::INFINITY, |g| g.hit(rays.eye, dir));
                let color = if self.ids[i] != NO_BODY && self.depth[i] <= t_ground {
                    let s = &self.solids[self.ids[i] as usize];
                    light.surface(s.color, self.normals[i], dir)
                } else if let (Some(g), true) = (&ground, t_ground.is_finite()) {
                    self.ids[i] = NO_BODY;
                    self.depth[i] = t_ground;
                    let p = rays.eye + dir * t_ground;
                    let shadowed = g.shadows && self.shadows.occluded(p, &self.solids);
                    g.color(p, (dir * t_ground).norm(), shadowed, &light)
                } else {
                    light.sky(dir)
                };
                frame.rgb[3 * i..3 * i + 3].copy_from_slice(&to_u8(color));
            }
        }
    }

    fn blend_ghosts(&mut self, light: &Light, rays: &PixelRays, frame: &mut Frame) {
        let terms = LightTerms::new(light);
        let w = self.width;
        for g in &self.ghosts {
            for y in g.rect.y0..=g.rect.y1 {
                for x in g.rect.x0..=g.rect.x1 {
                    let ray = Ray {
                        origin: g.eye,
                        dir: g.dir(x, y),
                    };
                    let i = y * w + x;
                    let Some(hit) = g.prim.intersect(&ray, NEAR) else {
                        continue;
                    };
                    if hit.t >= self.depth[i] {
                        continue;
                    }
                    let c = terms.surface(g.color, g.to_world * hit.normal, rays.dir(x, y));
                    let px = &mut frame.rgb[3 * i..3 * i + 3];
                    let under = [px[0], px[1], px[2]].map(f32::from);
                    px.copy_from_slice(&to_u8(lerp(under, c, g.alpha)));
                }
            }
        }
    }
}

/// Ground parameters in `f32`, with the lighting folded into the checker colours.
struct GroundTerms {
    height: f32,
    inv_tile: f32,
    /// Lit and shadowed colours of the two checker squares.
    lit: [[f32; 3]; 2],
    dark: [[f32; 3]; 2],
    fade_start: f32,
    inv_fade_span: f32,
    shadows: bool,
}

impl GroundTerms {
    fn new(g: &Ground, light: &LightTerms) -> Self {
        let scaled = |k: f32| g.colors.map(|c| c.map(|v| f32::from(v) * k));
        GroundTerms {
            height: g.height as f32,
            inv_tile: 1.0 / (g.tile as f32).max(1e-3),
            lit: scaled(light.ground),
            dark: scaled(light.ground * light.shadow),
            fade_start: g.fade_start as f32,
            inv_fade_span: 1.0 / ((g.fade_end - g.fade_start) as f32).max(1e-3),
            shadows: g.shadows,
        }
    }

    /// Ray parameter where `eye + t * dir` meets the ground (∞ when it does not, going up).
    #[inline]
    fn hit(&self, eye: Vec3, dir: Vec3) -> f32 {
        let t = (self.height - eye.z) / dir.z;
        if dir.z < 0.0 && t > NEAR {
            t
        } else {
            f32::INFINITY
        }
    }

    /// The colour of ground point `p` seen from `distance` away.
    #[inline]
    fn color(&self, p: Vec3, distance: f32, shadowed: bool, light: &LightTerms) -> [f32; 3] {
        let parity =
            ((floor_i64(p.x * self.inv_tile) + floor_i64(p.y * self.inv_tile)) & 1) as usize;
        let base = if shadowed {
            self.dark[parity]
        } else {
            self.lit[parity]
        };
        let fade = ((distance - self.fade_start) * self.inv_fade_span).clamp(0.0, 1.0);
        lerp(base, light.horizon, fade)
    }
}

/// Light terms in `f32`.
struct LightTerms {
    to_light: Vec3,
    diffuse: f32,
    ambient: f32,
    fill: f32,
    /// Brightness of lit ground (normal +z).
    ground: f32,
    shadow: f32,
    horizon: [f32; 3],
    zenith: [f32; 3],
}

impl LightTerms {
    fn new(light: &Light) -> Self {
        let l = light.direction.cast::<f32>();
        let to_light = if l.norm() > 0.0 {
            -l.normalize()
        } else {
            Vec3::z()
        };
        LightTerms {
            to_light,
            diffuse: light.diffuse,
            ambient: light.ambient,
            fill: light.fill,
            ground: light.ambient + light.diffuse * to_light.z.max(0.0),
            shadow: light.shadow,
            horizon: light.horizon.map(f32::from),
            zenith: light.zenith.map(f32::from),
        }
    }

    /// A surface of colour `c` with world normal `n`, seen along `dir`.
    #[inline]
    fn surface(&self, c: [f32; 3], n: Vec3, dir: Vec3) -> [f32; 3] {
        let view = -dir / dir.norm();
        let k = self.ambient
            + self.diffuse * n.dot(&self.to_light).max(0.0)
            + self.fill * n.dot(&view).max(0.0);
        c.map(|v| v * k)
    }

    fn sky(&self, dir: Vec3) -> [f32; 3] {
        let up = (dir.z / dir.norm()).clamp(0.0, 1.0).sqrt();
        lerp(self.horizon, self.zenith, up)
    }
}

#[inline]
fn lerp(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// Rounds to the nearest level. `f32::round`/`floor` are library calls on baseline x86-64;
/// adding 0.5 and truncating (`as` saturates, NaN → 0) is one instruction.
#[inline]
fn to_u8(c: [f32; 3]) -> Rgb {
    c.map(|v| (v + 0.5) as u8)
}

/// `floor` as an integer, without the library call (exact for |x| < 2^31).
#[inline]
fn floor_i64(x: f32) -> i64 {
    let i = x as i64;
    if (i as f32) > x { i - 1 } else { i }
}

/// Box-filters `src` (s× larger on each side) into `dst`.
fn downsample(src: &Frame, s: usize, dst: &mut Frame) {
    let (w, sw) = (dst.width as usize, src.width as usize);
    let norm = 1.0 / (s * s) as f32;
    for y in 0..dst.height as usize {
        for x in 0..w {
            let mut acc = [0.0f32; 3];
            for sy in 0..s {
                let row = (y * s + sy) * sw;
                for sx in 0..s {
                    let j = 3 * (row + x * s + sx);
                    for (a, &v) in acc.iter_mut().zip(&src.rgb[j..j + 3]) {
                        *a += f32::from(v);
                    }
                }
            }
            let i = 3 * (y * w + x);
            dst.rgb[i..i + 3].copy_from_slice(&to_u8(acc.map(|a| a * norm)));
        }
    }
}
