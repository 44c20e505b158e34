//! The standard scenes of both built-in robots: each runs a second on both backends, and the
//! touching layouts really start in contact.

use interplay_sim::scenes::{Layout, StandardScene};
use interplay_sim::{Backend, BackendKind, Scene, SimConfig};

fn first_step_error(s: StandardScene, config: SimConfig) -> Option<String> {
    let spec = s.spec(config).expect("spec");
    let mut scene = Scene::new(&spec).expect("scene");
    scene.reset();
    scene.step().err().map(|e| e.to_string())
}

#[test]
fn every_standard_scene_runs_a_second_on_both_backends() {
    for s in StandardScene::ALL {
        for backend in [BackendKind::Articulated, BackendKind::Rapier] {
            let config = SimConfig {
                backend,
                ..SimConfig::default()
            };
            let spec = s.spec(config).expect("spec");
            let mut scene = Scene::new(&spec).expect("scene");
            scene.reset();
            for step in 0..50 {
                if let Err(e) = scene.step() {
                    panic!("{} on {backend:?}, step {step}: {e}", s.name());
                }
            }
        }
    }
}

/// With a health limit of 0.1 mm, a scene whose robots start overlapping fails at its first
/// step, and one whose robots start apart (feet resting on the floor) does not.
#[test]
fn the_touching_layouts_start_in_contact_and_the_apart_ones_do_not() {
    let mut strict = SimConfig::default();
    strict.health.max_penetration = 1e-4;
    for s in StandardScene::ALL {
        let err = first_step_error(s, strict.clone());
        match s.layout {
            Layout::TwoTouching => assert!(
                err.as_deref().is_some_and(|e| e.contains("Penetration")),
                "{}: {err:?}",
                s.name()
            ),
            _ => assert_eq!(err, None, "{}", s.name()),
        }
    }
}
