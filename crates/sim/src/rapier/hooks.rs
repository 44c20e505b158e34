//! Physics hooks: the model's contact excludes (used only when self-collision is on).

use rapier3d::prelude::*;

use super::ColliderTag;
use crate::spec::ArticulationSpec;

/// Filters contact pairs listed in each robot's `contact_excludes`.
#[derive(Clone, Debug, Default)]
pub struct ExcludeHooks {
    /// `excluded[robot][link]`: bit mask of the links of the same robot it never touches.
    excluded: Vec<Vec<u128>>,
}

impl ExcludeHooks {
    /// Builds the exclusion masks of every robot (links beyond 128 cannot be excluded).
    pub fn new<'a>(models: impl Iterator<Item = &'a ArticulationSpec>) -> Self {
        let excluded = models
            .map(|m| {
                let mut masks = vec![0u128; m.links.len()];
                for &(a, b) in m
                    .contact_excludes
                    .iter()
                    .filter(|(a, b)| *a < 128 && *b < 128)
                {
                    masks[a] |= 1 << b;
                    masks[b] |= 1 << a;
                }
                masks
            })
            .collect();
        ExcludeHooks { excluded }
    }

    pub(crate) fn is_excluded(&self, a: ColliderTag, b: ColliderTag) -> bool {
        match (a, b) {
            (
                ColliderTag::Link {
                    robot: r1,
                    link: l1,
                },
                ColliderTag::Link {
                    robot: r2,
                    link: l2,
                },
            ) if r1 == r2 && l2 < 128 => self
                .excluded
                .get(r1)
                .and_then(|m| m.get(l1))
                .is_some_and(|mask| mask & (1 << l2) != 0),
            _ => false,
        }
    }
}

impl PhysicsHooks for ExcludeHooks {
    fn filter_contact_pair(&self, context: &PairFilterContext) -> Option<SolverFlags> {
        let tag = |h| {
            context
                .colliders
                .get(h)
                .map_or(ColliderTag::Ground, |c| ColliderTag::decode(c.user_data))
        };
        if self.is_excluded(tag(context.collider1), tag(context.collider2)) {
            None
        } else {
            Some(SolverFlags::COMPUTE_RIGID_IMPULSES)
        }
    }
}
