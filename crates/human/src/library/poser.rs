//! Turns high-level per-frame intentions (where to stand, where to face, where each hand
//! should be, gait phase, lean) into SMPL poses of the built-in body: analytic two-bone arm
//! IK with a pole vector, a sinusoidal gait, spine lean and exact ground contact.

use crate::body::{BodyModel, BodyPose};
use crate::builtin_body::BuiltinBody;
use crate::rotation::{about, axis_angle, rodrigues};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::f64::consts::FRAC_PI_2;

type V3 = Vector3<f64>;
type M3 = Matrix3<f64>;

/// Canonical (rest-frame) axes: x left, y up, z forward.
const X: V3 = V3::new(1.0, 0.0, 0.0);
const Z: V3 = V3::new(0.0, 0.0, 1.0);
/// Sideways offset of a relaxed hand beyond its shoulder, in the pelvis frame (m).
const HIP_CLEARANCE: f64 = 0.08;
/// Knee flexion of a standing or planted leg (rad).
const STAND_KNEE: f64 = 0.08;
/// Extra knee flexion at the top of a swing (rad).
const SWING_KNEE: f64 = 0.75;

/// A hand target: where the hand's centre should be and which way the elbow should point.
#[derive(Debug, Clone, Copy)]
pub struct HandGoal {
    /// Target of the hand centre (world, m).
    pub target: V3,
    /// Preferred elbow direction (world, need not be unit).
    pub pole: V3,
    /// Blend from the relaxed arm (0) to this goal (1).
    pub weight: f64,
}

/// What one person does in one frame.
#[derive(Debug, Clone, Copy)]
pub struct Intent {
    /// Pelvis position on the floor plane (world x, y).
    pub pos: [f64; 2],
    /// Facing direction (rad, 0 = +x).
    pub yaw: f64,
    /// Forward bend of the spine (rad, spread over the three spine joints).
    pub lean: f64,
    /// Sideways bend of the spine (rad; positive bends towards the person's left, as measured
    /// by the library tests).
    pub side_lean: f64,
    /// Head turn (rad, positive to the left) and tilt (rad, positive towards the right).
    pub head: [f64; 2],
    /// Gait phase (rad) and hip amplitude (rad); amplitude 0 = standing.
    pub gait: (f64, f64),
    /// Hand goals: left, right (`None` = arm hanging relaxed).
    pub hands: [Option<HandGoal>; 2],
    /// Footsteps: left, right (`None` = the sinusoidal gait of `gait`).
    pub feet: Option<[Foot; 2]>,
}

/// Where one foot is: its place along the facing direction and how high it is lifted.
#[derive(Debug, Clone, Copy)]
pub struct Foot {
    /// World floor point the foot is over, given as the pelvis position at which this foot would
    /// stand directly below its hip (m); only the component along the facing direction is used.
    pub at: [f64; 2],
    /// Swing lift, 0 (planted) to 1 (highest).
    pub lift: f64,
}

impl Intent {
    /// Standing still at `pos` facing `yaw`, arms relaxed.
    pub fn stand(pos: [f64; 2], yaw: f64) -> Self {
        Self {
            pos,
            yaw,
            lean: 0.0,
            side_lean: 0.0,
            head: [0.0; 2],
            gait: (0.0, 0.0),
            hands: [None, None],
            feet: None,
        }
    }
}

/// Poses one person of a given shape.
pub struct Poser {
    body: &'static BuiltinBody,
    /// Shape parameters.
    pub betas: Vec<f64>,
    rest: Vec<V3>,
    hand_center: [V3; 2],
    sole: Vec<(usize, V3)>,
    /// Chest surface in front of / behind the spine (m, rest pose).
    pub chest: [f64; 2],
}

impl Poser {
    /// A poser for the built-in body with shape `betas`.
    pub fn new(betas: Vec<f64>) -> Self {
        let body = BuiltinBody::shared();
        let shaped = body.shaped(&betas);
        let rest = shaped.joints.clone();
        let hand_center = [0, 1].map(|s| {
            (rest[20 + s] + rest[22 + s]) * 0.5 + (rest[22 + s] - rest[20 + s]).normalize() * 0.02
        });
        let dom = body.lbs().dominant_vertex_joints();
        let min_y = shaped
            .vertices
            .iter()
            .map(|v| v.y)
            .fold(f64::INFINITY, f64::min);
        let sole = shaped
            .vertices
            .iter()
            .zip(&dom)
            .filter(|(v, j)| [7, 8, 10, 11].contains(&(**j as usize)) && v.y < min_y + 0.03)
            .map(|(v, &j)| (j as usize, v - rest[j as usize]))
            .collect();
        let chest_band = |v: &&V3| v.y > rest[6].y && v.y < rest[9].y + 0.05 && v.x.abs() < 0.08;
        let front = shaped
            .vertices
            .iter()
            .filter(chest_band)
            .map(|v| v.z)
            .fold(0.0, f64::max);
        let back = shaped
            .vertices
            .iter()
            .filter(chest_band)
            .map(|v| -v.z)
            .fold(0.0, f64::max);
        Self {
            body,
            betas,
            rest,
            hand_center,
            sole,
            chest: [front, back],
        }
    }

    /// Rest joint positions of this shape.
    pub fn rest_joints(&self) -> &[V3] {
        &self.rest
    }

    /// Shoulder height above the floor when standing (m).
    pub fn shoulder_height(&self) -> f64 {
        self.rest[16].y - self.rest[0].y + self.pelvis_height()
    }

    /// Standing height above the floor of rest joint `j` (m).
    pub fn height_of(&self, j: usize) -> f64 {
        self.rest[j].y - self.rest[0].y + self.pelvis_height()
    }

    /// Pelvis height above the floor in the rest pose (m).
    pub fn pelvis_height(&self) -> f64 {
        self.body.pelvis_height(&self.betas)
    }

    /// The SMPL pose realising `intent`.
    pub fn pose(&self, it: &Intent) -> BodyPose {
        let mut rots = [V3::zeros(); 24];
        let root = about(V3::z(), it.yaw + FRAC_PI_2) * about(X, FRAC_PI_2);
        rots[0] = axis_angle(&root);
        for j in [3, 6, 9] {
            rots[j] = axis_angle(&(about(X, it.lean / 3.0) * about(Z, it.side_lean / 3.0)));
        }
        rots[15] = axis_angle(&(about(V3::y(), it.head[0]) * about(Z, it.head[1])));
        match it.feet {
            Some(feet) => self.step_legs(it, &feet, &mut rots),
            None => self.legs(it.gait, &mut rots),
        }
        let mut trans = V3::new(it.pos[0], it.pos[1], 0.0) - self.rest[0];
        let (g_rot, g_t) = self.fk(&rots);
        trans.z = -self
            .sole
            .iter()
            .map(|(j, off)| (g_rot[*j] * off + g_t[*j]).z)
            .fold(f64::INFINITY, f64::min);
        for side in 0..2 {
            let relaxed = self.relaxed_hand(side, &g_rot, &g_t, &trans, it.gait);
            let goal = match it.hands[side] {
                Some(g) => HandGoal {
                    target: relaxed.target.lerp(&g.target, g.weight),
                    pole: relaxed.pole.normalize().lerp(&g.pole.normalize(), g.weight),
                    weight: 1.0,
                },
                None => relaxed,
            };
            let (sh, el) = self.arm_ik(side, &g_rot, &g_t, &trans, &goal);
            rots[16 + side] = sh;
            rots[18 + side] = el;
        }
        let mut body = [V3::zeros(); 21];
        body.copy_from_slice(&rots[1..22]);
        BodyPose {
            root_orient: rots[0],
            body,
            trans,
        }
    }

    fn fk(&self, rots: &[V3; 24]) -> (Vec<M3>, Vec<V3>) {
        let mats: Vec<M3> = rots.iter().map(rodrigues).collect();
        self.body.lbs().chain(&self.rest, &mats)
    }

    /// Hip flexion, knee flexion and a compensating ankle keep the feet level.
    fn legs(&self, (phase, amp): (f64, f64), rots: &mut [V3; 24]) {
        for (side, offset) in [(0usize, 0.0), (1, std::f64::consts::PI)] {
            let p = phase + offset;
            let hip = amp * p.sin() + STAND_KNEE / 2.0;
            let knee = STAND_KNEE + 2.2 * amp * p.cos().max(0.0).powi(2);
            let ankle = (hip - knee).clamp(-0.6, 0.6) * 0.8;
            rots[1 + side] = X * -hip;
            rots[4 + side] = X * knee;
            rots[7 + side] = X * ankle;
        }
    }

    /// Planted-foot legs: each hip angle is solved so that the foot lies at its footstep along
    /// the facing direction, the knee flexes with the swing lift and the ankle keeps the foot
    /// level, so a planted foot stays put while the pelvis moves over it.
    fn step_legs(&self, it: &Intent, feet: &[Foot; 2], rots: &mut [V3; 24]) {
        let fwd = [it.yaw.cos(), it.yaw.sin()];
        for (side, foot) in feet.iter().enumerate() {
            let knee = STAND_KNEE + SWING_KNEE * foot.lift;
            let ahead = (foot.at[0] - it.pos[0]) * fwd[0] + (foot.at[1] - it.pos[1]) * fwd[1];
            let want = self.foot_forward(side, STAND_KNEE / 2.0, STAND_KNEE) + ahead;
            let hip = self.solve_hip(side, knee, want);
            rots[1 + side] = X * -hip;
            rots[4 + side] = X * knee;
            rots[7 + side] = X * (hip - knee);
        }
    }

    /// Forward (rest-frame z) offset of foot joint 10/11 from the pelvis for a level foot.
    fn foot_forward(&self, side: usize, hip: f64, knee: f64) -> f64 {
        let r = &self.rest;
        let (h, k, a, f) = (1 + side, 4 + side, 7 + side, 10 + side);
        let thigh = about(X, -hip);
        let shin = thigh * about(X, knee);
        (r[h] - r[0] + thigh * (r[k] - r[h]) + shin * (r[a] - r[k]) + (r[f] - r[a])).z
    }

    /// Hip flexion putting the foot `want` metres forward of the pelvis (bisection; the offset
    /// grows monotonically with flexion over the clamped range).
    fn solve_hip(&self, side: usize, knee: f64, want: f64) -> f64 {
        let (mut lo, mut hi) = (-1.0_f64, 1.0_f64);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if self.foot_forward(side, mid, knee) < want {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    fn relaxed_hand(
        &self,
        side: usize,
        g_rot: &[M3],
        g_t: &[V3],
        trans: &V3,
        gait: (f64, f64),
    ) -> HandGoal {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let swing =
            -gait.1 * 0.5 * (gait.0 + if side == 0 { 0.0 } else { std::f64::consts::PI }).sin();
        let local = V3::new(0.075 * sign, -0.52, 0.03 + swing * 0.35);
        let r = g_rot[9];
        let hung = g_t[16 + side] + trans + r * local;
        HandGoal {
            target: self.clear_of_hip(side, g_rot, g_t, trans, hung),
            pole: r * V3::new(0.4 * sign, -0.2, -1.0),
            weight: 1.0,
        }
    }

    /// Keeps a hanging hand out of the own hip: a side lean carries a chest-frame hand on the
    /// convex side inwards over the hip, so the hand's sideways offset in the pelvis frame is held
    /// at least at the standing offset plus a margin (smooth maximum, so the path stays C¹).
    fn clear_of_hip(&self, side: usize, g_rot: &[M3], g_t: &[V3], trans: &V3, hand: V3) -> V3 {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let pelvis = g_rot[0];
        let origin = g_t[0] + trans;
        let mut local = pelvis.transpose() * (hand - origin);
        let min_out = (self.rest[16 + side].x - self.rest[0].x) * sign + HIP_CLEARANCE;
        let out = local.x * sign;
        let soft = 0.5 * (out + min_out + ((out - min_out).powi(2) + 1e-4).sqrt());
        local.x = soft * sign;
        origin + pelvis * local
    }

    /// Two-bone IK: shoulder and elbow rotations that put the hand centre on the target
    /// (clamped to reach) with the elbow turned towards the pole.
    fn arm_ik(
        &self,
        side: usize,
        g_rot: &[M3],
        g_t: &[V3],
        trans: &V3,
        goal: &HandGoal,
    ) -> (V3, V3) {
        let (collar, sh, el) = (13 + side, 16 + side, 18 + side);
        let parent = g_rot[collar];
        let t = parent.transpose() * (goal.target - (g_t[sh] + trans));
        let du = self.rest[el] - self.rest[sh];
        let df = self.hand_center[side] - self.rest[el];
        let (lu, lf) = (du.norm(), df.norm());
        let d = t.norm().clamp((lu - lf).abs() + 1e-3, (lu + lf) * 0.999);
        let phi = ((d * d - lu * lu - lf * lf) / (2.0 * lu * lf))
            .clamp(-1.0, 1.0)
            .acos();
        let axis = du.cross(&Z).normalize();
        let elbow = axis * phi;
        let v = du + rodrigues(&elbow) * df;
        let th = t.try_normalize(1e-9).unwrap_or(-V3::y());
        let align = Rotation3::rotation_between(&v, &th)
            .unwrap_or_else(|| Rotation3::from_axis_angle(&V3::y_axis(), std::f64::consts::PI));
        let e0 = align * du;
        let pole = parent.transpose() * goal.pole;
        let flat = |x: V3| x - th * th.dot(&x);
        let (a, b) = (flat(e0), flat(pole));
        let psi = if a.norm() > 1e-9 && b.norm() > 1e-9 {
            a.cross(&b).dot(&th).atan2(a.dot(&b))
        } else {
            0.0
        };
        let shoulder = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(th), psi) * align;
        (shoulder.scaled_axis(), elbow)
    }
}
