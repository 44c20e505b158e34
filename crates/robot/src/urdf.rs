//! URDF loading: a pre-scan that names bad elements, urdf-rs parsing, tree validation.
//!
//! urdf-rs reports bad numbers and unknown joint types as bare serde messages without
//! saying which joint or link they belong to, so [`scan`] first walks the raw XML tags and
//! checks every numeric attribute and joint type itself, naming the enclosing
//! `<link>`/`<joint>`, the element, the attribute and the line.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, Vector3};

use crate::error::{Result, RobotError};
use crate::model::{
    Collision, Inertial, Joint, JointDynamics, JointKind, JointLimit, Link, RobotModel, Shape,
    rotation_from_rpy,
};

impl RobotModel {
    /// Loads a URDF file. Errors name the file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text =
            interplay_core::io::read_to_string_limited(path, MAX_URDF_BYTES).map_err(|source| {
                RobotError::Io {
                    path: path.to_owned(),
                    source,
                }
            })?;
        Self::from_urdf_str(&text, &path.display().to_string())
    }

    /// Parses URDF text; `source_name` (e.g. a file name) is used in error messages.
    pub fn from_urdf_str(text: &str, source_name: &str) -> Result<Self> {
        scan(text, source_name)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::UrdfParse {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })?;
        build(&robot, source_name)
    }
}

/// The largest URDF file read (H1's is about 30 KiB).
pub const MAX_URDF_BYTES: u64 = 16 << 20;

/// The most links a model may have. Some tables of the kinematic tree grow with the square
/// of the link count (a 10k-link chain took 0.5 GB), and humanoids have a few dozen.
pub const MAX_LINKS: usize = 1024;

/// The deepest XML nesting accepted (URDF needs about 5 levels; the XML parser recurses per
/// level, so a 100k-deep document would overflow the stack).
pub const MAX_XML_DEPTH: usize = 64;

/// Attributes that must be positive or non-negative (beyond finite, which all must be).
const SIGNS: &[(&str, &str, Sign)] = &[
    ("mass", "value", Sign::Positive),
    ("inertia", "ixx", Sign::NonNegative),
    ("inertia", "iyy", Sign::NonNegative),
    ("inertia", "izz", Sign::NonNegative),
    ("limit", "effort", Sign::NonNegative),
    ("limit", "velocity", Sign::NonNegative),
    ("dynamics", "damping", Sign::NonNegative),
    ("dynamics", "friction", Sign::NonNegative),
];

#[derive(Clone, Copy)]
enum Sign {
    Positive,
    NonNegative,
}

/// Numeric attributes we check: (element, attribute, number of values).
const NUMERIC: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
];

/// Joint types we can model.
const JOINT_TYPES: &[&str] = &["fixed", "revolute", "continuous", "prismatic"];

/// One start tag: name, attributes, line, whether it closes itself.
struct Tag<'a> {
    name: &'a str,
    attrs: Vec<(&'a str, &'a str)>,
    line: usize,
    self_closing: bool,
}

/// An open `<link>` or `<joint>` during the scan.
struct Open {
    label: String,
    line: usize,
    is_joint: bool,
    has_parent: bool,
    has_child: bool,
}

/// Checks numeric attributes, joint types and joints' `<parent>`/`<child>` elements, naming
/// the enclosing element and line. Only `<link>`/`<joint>` directly under `<robot>` are model
/// elements (a `<joint>` inside a ROS `<transmission>` is not).
pub(crate) fn scan(text: &str, source_name: &str) -> Result<()> {
    let mut depth: Vec<&str> = Vec::new();
    let mut current: Option<(usize, Open)> = None;
    let mut links = 0;
    let limit = |line: usize, message: String| RobotError::UrdfElement {
        source_name: source_name.to_owned(),
        line,
        element: "robot".into(),
        message,
    };
    for item in tags(text) {
        if depth.len() > MAX_XML_DEPTH {
            let line = match &item {
                TagItem::Open(t) => t.line,
                TagItem::Close => 0,
            };
            return Err(limit(
                line,
                format!("XML nested deeper than {MAX_XML_DEPTH} levels"),
            ));
        }
        match item {
            TagItem::Close => {
                depth.pop();
                if let Some((_, open)) = current.take_if(|(d, _)| *d == depth.len()) {
                    check_closed_joint(&open, source_name)?;
                }
            }
            TagItem::Open(tag) => {
                let top_level = depth.as_slice() == ["robot"];
                let model_element = top_level && (tag.name == "link" || tag.name == "joint");
                if model_element && tag.name == "link" {
                    links += 1;
                    if links > MAX_LINKS {
                        return Err(limit(tag.line, format!("more than {MAX_LINKS} links")));
                    }
                }
                if model_element {
                    let open = Open {
                        label: format!("{} '{}'", tag.name, attr(&tag, "name").unwrap_or("?")),
                        line: tag.line,
                        is_joint: tag.name == "joint",
                        has_parent: false,
                        has_child: false,
                    };
                    check_tag(&tag, true, None, source_name)?;
                    if tag.self_closing {
                        check_closed_joint(&open, source_name)?;
                    } else {
                        current = Some((depth.len(), open));
                    }
                } else {
                    let owner = current.as_mut().map(|(_, o)| o);
                    check_tag(
                        &tag,
                        false,
                        owner.as_deref().map(|o| o.label.as_str()),
                        source_name,
                    )?;
                    if let Some(open) = owner {
                        open.has_parent |= tag.name == "parent";
                        open.has_child |= tag.name == "child";
                    }
                }
                if !tag.self_closing {
                    depth.push(tag.name);
                }
            }
        }
    }
    Ok(())
}

fn check_closed_joint(open: &Open, source_name: &str) -> Result<()> {
    let missing = match (open.has_parent, open.has_child) {
        _ if !open.is_joint => return Ok(()),
        (false, _) => "<parent>",
        (_, false) => "<child>",
        _ => return Ok(()),
    };
    Err(RobotError::UrdfElement {
        source_name: source_name.to_owned(),
        line: open.line,
        element: open.label.clone(),
        message: format!("missing {missing} element"),
    })
}

fn attr<'a>(tag: &Tag<'a>, key: &str) -> Option<&'a str> {
    tag.attrs.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
}

fn check_tag(
    tag: &Tag<'_>,
    model_element: bool,
    context: Option<&str>,
    source_name: &str,
) -> Result<()> {
    let err = |element: String, message: String| RobotError::UrdfElement {
        source_name: source_name.to_owned(),
        line: tag.line,
        element,
        message,
    };
    if model_element && tag.name == "joint" {
        let name = attr(tag, "name").unwrap_or("?");
        match attr(tag, "type") {
            Some(t) if JOINT_TYPES.contains(&t) => {}
            Some(t) => {
                return Err(err(
                    format!("joint '{name}'"),
                    format!("unsupported joint type '{t}' (expected one of {JOINT_TYPES:?})"),
                ));
            }
            None => return Err(err(format!("joint '{name}'"), "missing type".into())),
        }
    }
    for &(element, key, count) in NUMERIC.iter().filter(|(e, _, _)| *e == tag.name) {
        let Some(value) = attr(tag, key) else {
            continue;
        };
        let owner = context.map(|c| format!("{c} ")).unwrap_or_default();
        if !is_number_list(value, count) {
            return Err(err(
                format!("{owner}<{element}> attribute {key}"),
                format!("'{value}' is not {count} finite number(s)"),
            ));
        }
        let sign = SIGNS
            .iter()
            .find(|(e, k, _)| *e == element && *k == key)
            .map(|(_, _, s)| *s);
        let v: f64 = value.trim().parse().unwrap_or(0.0);
        let bad = match sign {
            Some(Sign::Positive) if v <= 0.0 => Some("must be > 0"),
            Some(Sign::NonNegative) if v < 0.0 => Some("must be >= 0"),
            _ => None,
        };
        if let Some(why) = bad {
            return Err(err(
                format!("{owner}<{element}> attribute {key}"),
                format!("'{value}' {why}"),
            ));
        }
    }
    Ok(())
}

fn is_number_list(value: &str, count: usize) -> bool {
    let parts: Vec<&str> = value.split_whitespace().collect();
    parts.len() == count
        && parts
            .iter()
            .all(|p| p.parse::<f64>().is_ok_and(f64::is_finite))
}

enum TagItem<'a> {
    Open(Tag<'a>),
    Close,
}

/// A minimal XML tag tokenizer (comments, declarations and text are skipped).
fn tags(text: &str) -> Vec<TagItem<'_>> {
    let mut out = Vec::new();
    let (mut pos, mut line, mut counted) = (0, 1, 0);
    while let Some(off) = text[pos..].find('<') {
        let start = pos + off;
        let rest = &text[start..];
        let skip_to = |end: &str| rest.find(end).map_or(text.len(), |e| start + e + end.len());
        if rest.starts_with("<!--") {
            pos = skip_to("-->");
        } else if rest.starts_with("<?") {
            pos = skip_to("?>");
        } else if rest.starts_with("<!") {
            pos = skip_to(">");
        } else {
            let end = tag_end(text, start);
            line += text[counted..start].matches('\n').count();
            counted = start;
            out.push(parse_tag(&text[start + 1..end], line));
            pos = (end + 1).min(text.len());
        }
    }
    out
}

/// Index of the `>` that closes the tag starting at `start` (quotes respected).
fn tag_end(text: &str, start: usize) -> usize {
    let mut quote: Option<char> = None;
    for (i, c) in text[start..].char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '>') => return start + i,
            _ => {}
        }
    }
    text.len()
}

/// Parses the inside of `<...>` (without the brackets).
fn parse_tag(inner: &str, line: usize) -> TagItem<'_> {
    if inner.starts_with('/') {
        return TagItem::Close;
    }
    let self_closing = inner.ends_with('/');
    let body = inner.trim_end_matches('/');
    let name_end = body.find(|c: char| c.is_whitespace()).unwrap_or(body.len());
    let mut attrs = Vec::new();
    let mut rest = &body[name_end..];
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].trim();
        let after = rest[eq + 1..].trim_start();
        let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            break;
        };
        let Some(close) = after[1..].find(q) else {
            break;
        };
        attrs.push((key, &after[1..1 + close]));
        rest = &after[close + 2..];
    }
    TagItem::Open(Tag {
        name: &body[..name_end],
        attrs,
        line,
        self_closing,
    })
}

/// Converts a parsed urdf-rs robot into a validated [`RobotModel`].
fn build(robot: &urdf_rs::Robot, source_name: &str) -> Result<RobotModel> {
    let tree_err = |element: String, message: String| RobotError::UrdfTree {
        source_name: source_name.to_owned(),
        element,
        message,
    };
    if robot.links.is_empty() {
        return Err(tree_err(
            format!("robot '{}'", robot.name),
            "has no <link> elements".into(),
        ));
    }
    let link_names = unique_names(robot.links.iter().map(|l| l.name.as_str()), "link")
        .map_err(|(e, m)| tree_err(e, m))?;
    unique_names(robot.joints.iter().map(|j| j.name.as_str()), "joint")
        .map_err(|(e, m)| tree_err(e, m))?;
    let (parent_of, children) = connect(robot, &link_names).map_err(|(e, m)| tree_err(e, m))?;
    let order = topological_order(robot, &parent_of, &children).map_err(|(e, m)| tree_err(e, m))?;
    let mut new_index = vec![0; order.len()];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    let links = order
        .iter()
        .map(|&old| convert_link(&robot.links[old], parent_of[old]))
        .collect();
    let joints = robot
        .joints
        .iter()
        .map(|j| {
            let parent = new_index[link_names[j.parent.link.as_str()]];
            let child = new_index[link_names[j.child.link.as_str()]];
            convert_joint(j, parent, child).map_err(|m| tree_err(format!("joint '{}'", j.name), m))
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    Ok(RobotModel::assemble(robot.name.clone(), links, joints))
}

type TreeResult<T> = std::result::Result<T, (String, String)>;

/// Per link (URDF index): its parent joint, and its child links in URDF joint order.
type Connectivity = (Vec<Option<usize>>, Vec<Vec<usize>>);

fn unique_names<'a>(
    names: impl Iterator<Item = &'a str>,
    what: &str,
) -> TreeResult<HashMap<&'a str, usize>> {
    let mut map = HashMap::new();
    for (i, name) in names.enumerate() {
        if map.insert(name, i).is_some() {
            return Err((format!("{what} '{name}'"), "defined more than once".into()));
        }
    }
    Ok(map)
}

/// For each link (URDF index) its parent joint, and for each link its child links in URDF joint order.
fn connect(robot: &urdf_rs::Robot, link_names: &HashMap<&str, usize>) -> TreeResult<Connectivity> {
    let mut parent_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let element = || format!("joint '{}'", joint.name);
        let lookup = |role: &str, name: &str| {
            link_names
                .get(name)
                .copied()
                .ok_or_else(|| (element(), format!("{role} link '{name}' is not defined")))
        };
        let parent = lookup("parent", &joint.parent.link)?;
        let child = lookup("child", &joint.child.link)?;
        if let Some(other) = parent_of[child] {
            let other: &str = &robot.joints[other].name;
            let message = format!(
                "child link '{}' already has parent joint '{other}'",
                joint.child.link
            );
            return Err((element(), message));
        }
        parent_of[child] = Some(j);
        children[parent].push(child);
    }
    Ok((parent_of, children))
}

/// Depth-first preorder of links (URDF indices) from the single root.
fn topological_order(
    robot: &urdf_rs::Robot,
    parent_of: &[Option<usize>],
    children: &[Vec<usize>],
) -> TreeResult<Vec<usize>> {
    let roots: Vec<usize> = (0..parent_of.len())
        .filter(|&l| parent_of[l].is_none())
        .collect();
    if roots.len() > 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&l| robot.links[l].name.as_str())
            .collect();
        return Err((
            format!("robot '{}'", robot.name),
            format!("several root links {names:?}; a tree has exactly one"),
        ));
    }
    let mut order = Vec::with_capacity(parent_of.len());
    let mut stack: Vec<usize> = roots.clone();
    while let Some(link) = stack.pop() {
        order.push(link);
        stack.extend(children[link].iter().rev());
    }
    if order.len() < parent_of.len() {
        let mut seen = vec![false; parent_of.len()];
        order.iter().for_each(|&l| seen[l] = true);
        let start = (0..seen.len()).find(|&l| !seen[l]).unwrap_or(0);
        return Err(describe_cycle(robot, parent_of, start));
    }
    Ok(order)
}

/// Follows parent joints from `start` until a link repeats and names the joints of the loop.
fn describe_cycle(
    robot: &urdf_rs::Robot,
    parent_of: &[Option<usize>],
    start: usize,
) -> (String, String) {
    let link_of = |name: &str| robot.links.iter().position(|l| l.name == name);
    let mut visited = vec![false; parent_of.len()];
    let mut link = start;
    while !visited[link] {
        visited[link] = true;
        match parent_of[link].and_then(|j| link_of(&robot.joints[j].parent.link)) {
            Some(parent) => link = parent,
            None => break,
        }
    }
    let mut cycle = Vec::new();
    let first = link;
    while let Some(j) = parent_of[link] {
        cycle.push(robot.joints[j].name.clone());
        match link_of(&robot.joints[j].parent.link) {
            Some(p) if p != first => link = p,
            _ => break,
        }
    }
    (
        format!("joint '{}'", cycle.first().map_or("?", String::as_str)),
        format!(
            "joints {cycle:?} form a cycle (no path from link '{}' to a root)",
            robot.links[first].name
        ),
    )
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        rotation_from_rpy(p.rpy.0),
    )
}

fn convert_link(link: &urdf_rs::Link, parent_joint: Option<usize>) -> Link {
    let i = &link.inertial;
    let t = &i.inertia;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let frame = pose(&i.origin);
    let r = frame.rotation.to_rotation_matrix();
    let inertial = Inertial {
        mass: i.mass.value,
        com: frame.translation.vector,
        inertia: r.matrix() * local * r.matrix().transpose(),
    };
    let collisions = link
        .collision
        .iter()
        .filter_map(|c| {
            convert_shape(&c.geometry).map(|shape| Collision {
                origin: pose(&c.origin),
                shape,
            })
        })
        .collect();
    Link {
        name: link.name.clone(),
        parent_joint,
        inertial,
        collisions,
    }
}

/// Primitive shapes; meshes are skipped (interplay uses primitive collision sets).
fn convert_shape(geometry: &urdf_rs::Geometry) -> Option<Shape> {
    use urdf_rs::Geometry as G;
    match geometry {
        G::Sphere { radius } => Some(Shape::Sphere { radius: *radius }),
        G::Capsule { radius, length } => Some(Shape::Capsule {
            radius: *radius,
            half_height: length / 2.0,
        }),
        G::Cylinder { radius, length } => Some(Shape::Cylinder {
            radius: *radius,
            half_height: length / 2.0,
        }),
        G::Box { size } => Some(Shape::Box {
            half_extents: Vector3::new(size[0], size[1], size[2]) / 2.0,
        }),
        G::Mesh { .. } => None,
    }
}

fn convert_joint(
    joint: &urdf_rs::Joint,
    parent_link: usize,
    child_link: usize,
) -> std::result::Result<Joint, String> {
    use urdf_rs::JointType as T;
    let kind = match joint.joint_type {
        T::Fixed => JointKind::Fixed,
        T::Revolute => JointKind::Revolute,
        T::Continuous => JointKind::Continuous,
        T::Prismatic => JointKind::Prismatic,
        ref other => return Err(format!("unsupported joint type {other:?}")),
    };
    let a = joint.axis.xyz;
    let axis = Unit::try_new(Vector3::new(a[0], a[1], a[2]), 1e-12)
        .ok_or_else(|| format!("axis {:?} has zero length", a.0))?;
    let l = &joint.limit;
    let limit = match kind {
        JointKind::Continuous => JointLimit {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            effort: l.effort,
            velocity: l.velocity,
        },
        _ => JointLimit {
            lower: l.lower,
            upper: l.upper,
            effort: l.effort,
            velocity: l.velocity,
        },
    };
    if limit.lower > limit.upper {
        return Err(format!(
            "lower limit {} is above upper limit {}",
            limit.lower, limit.upper
        ));
    }
    let dynamics = joint
        .dynamics
        .as_ref()
        .map_or_else(JointDynamics::default, |d| JointDynamics {
            damping: d.damping,
            friction: d.friction,
        });
    Ok(Joint {
        name: joint.name.clone(),
        kind,
        parent_link,
        child_link,
        origin: pose(&joint.origin),
        axis,
        limit,
        dynamics,
    })
}
