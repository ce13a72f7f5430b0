//! `[[box]]` and `[[csg]]`: boxes, and POV-Ray's union, merge, intersection and difference of
//! closed solids (sphere, box, closed cylinder and cone, torus, closed mesh, isosurface, blob,
//! or a nested `csg`),
//! each operand with its own material (else the nearest enclosing `csg`'s, else the default)
//! and its own `translate`/`rotate`/`scale`, composed with every enclosing one. A box on its own
//! is a CSG tree of one leaf.

use std::sync::Arc;

use glam::{DAffine3, DVec3, Vec3};
use toml::Spanned;

use super::curved::{cone_shape, cylinder_shape, torus_shape};
use super::implicit::{blob_solid, isosurface_solid};
use super::mesh::{geometry, placement};
use super::schema::{BoxTable, CsgTable, MeshTable, OperandTable, vec3};
use super::{Builder, positive};
use crate::geometry::csg::{ClosedMesh, Csg, Node, Op, Solid, SolidKind};
use crate::scene::CsgObject;

/// The leaves of a tree being read: their solids and the names of their materials.
#[derive(Default)]
struct Leaves {
    solids: Vec<Solid>,
    materials: Vec<Option<String>>,
}

impl Builder<'_> {
    /// A `[[box]]` table: a CSG solid of one box.
    pub(super) fn cuboid(&mut self, index: usize, t: Spanned<BoxTable>) -> Result<(), String> {
        let what = self.label("box", index, None, t.span());
        let t = t.into_inner();
        let solid = box_solid(&what, &t, DAffine3::IDENTITY)?;
        let material = self.material_index(&what, t.material.as_deref())?;
        let csg = Csg::new(Node::Leaf(0), vec![solid]);
        self.push_csg(&what, format!("box {index}"), csg, vec![material])
    }

    /// A `[[csg]]` table.
    pub(super) fn csg(&mut self, index: usize, t: Spanned<CsgTable>) -> Result<(), String> {
        let what = self.label("csg", index, t.get_ref().name.as_deref(), t.span());
        let mut t = t.into_inner();
        let name = t.name.take().unwrap_or_else(|| format!("csg {index}"));
        let mut leaves = Leaves::default();
        let root = node(&what, t, DAffine3::IDENTITY, None, &mut leaves)?;
        let materials = leaves
            .materials
            .iter()
            .map(|m| self.material_index(&what, m.as_deref()))
            .collect::<Result<Vec<_>, _>>()?;
        self.push_csg(&what, name, Csg::new(root, leaves.solids), materials)
    }

    pub(super) fn push_csg(
        &mut self,
        what: &str,
        name: String,
        csg: Csg,
        materials: Vec<usize>,
    ) -> Result<(), String> {
        csg.check().map_err(|e| format!("{what}: {e}"))?;
        self.scene.csg.push(CsgObject {
            name,
            csg: Arc::new(csg),
            materials,
        });
        Ok(())
    }
}

/// The tree of a `csg` table under the transform `parent`, its leaves added to `leaves`; an
/// operation over n operands is folded from the left (A − B − C is (A − B) − C, as POV-Ray's).
fn node(
    what: &str,
    t: CsgTable,
    parent: DAffine3,
    inherited: Option<&str>,
    leaves: &mut Leaves,
) -> Result<Node, String> {
    let names = "union, merge, intersection or difference";
    let op_name = t
        .operation
        .as_deref()
        .ok_or_else(|| format!("{what}: needs an `operation` ({names})"))?;
    let op = Op::from_name(op_name)
        .ok_or_else(|| format!("{what}: unknown operation '{op_name}' (expected {names})"))?;
    if t.operand.len() < 2 {
        return Err(format!(
            "{what}: a {op_name} needs at least two operands ([[csg.operand]] tables), found {}",
            t.operand.len()
        ));
    }
    let here = parent * placement(what, (t.translate, t.rotate, t.scale))?;
    let material = t.material.as_deref().or(inherited);
    let mut result: Option<Node> = None;
    for (k, o) in t.operand.into_iter().enumerate() {
        let child = operand(
            &format!("{what}, operand {}", k + 1),
            o,
            here,
            material,
            leaves,
        )?;
        result = Some(match result {
            None => child,
            Some(left) => Node::Op(op, Box::new(left), Box::new(child)),
        });
    }
    result.ok_or_else(|| format!("{what}: it has no operands"))
}

/// One operand under `parent`: a leaf, or a nested tree.
fn operand(
    what: &str,
    mut o: OperandTable,
    parent: DAffine3,
    inherited: Option<&str>,
    leaves: &mut Leaves,
) -> Result<Node, String> {
    let given = [
        o.sphere.is_some(),
        o.cuboid.is_some(),
        o.cylinder.is_some(),
        o.cone.is_some(),
        o.torus.is_some(),
        o.mesh.is_some(),
        o.csg.is_some(),
        o.disk.is_some(),
        o.isosurface.is_some(),
        o.blob.is_some(),
    ];
    let count = given.iter().filter(|&&g| g).count();
    if count != 1 {
        return Err(format!(
            "{what}: an operand holds exactly one of sphere, box, cylinder, cone, torus, mesh, \
             isosurface, blob or csg, found {count}"
        ));
    }
    let arrayed = [
        o.csg.as_ref().is_some_and(|c| c.array.is_some()),
        o.isosurface.as_ref().is_some_and(|i| i.array.is_some()),
        o.blob.as_ref().is_some_and(|b| b.array.is_some()),
    ];
    if arrayed.contains(&true) {
        return Err(format!(
            "{what}: `array` copies a top-level table; an operand is one solid of its tree"
        ));
    }
    let here = parent * placement(what, (o.translate, o.rotate, o.scale))?;
    let material = o.material.as_deref().or(inherited).map(str::to_string);
    if let Some(c) = o.csg.take() {
        return node(what, *c, here, material.as_deref(), leaves);
    }
    let (solid, own) = leaf(what, o, here)?;
    solid.check().map_err(|e| format!("{what}: {e}"))?;
    leaves.solids.push(solid);
    leaves.materials.push(own.or(material));
    Ok(Node::Leaf(leaves.solids.len() as u32 - 1))
}

/// The solid of an operand that is not a `csg`, under `here`, and its own material's name.
fn leaf(what: &str, o: OperandTable, here: DAffine3) -> Result<(Solid, Option<String>), String> {
    if let Some(s) = o.sphere {
        let radius = positive(what, "radius", s.radius.map_or(1.0, |r| r.0))?;
        let center = s.center.map_or(Vec3::ZERO, vec3).as_dvec3();
        let kind = SolidKind::Sphere {
            center,
            radius: f64::from(radius),
        };
        return Ok((Solid::new(kind, here), s.material));
    }
    if let Some(b) = o.cuboid {
        return Ok((box_solid(what, &b, here)?, b.material));
    }
    let curved = |shape, material| Ok((Solid::new(SolidKind::Curved(shape), here), material));
    if let Some(c) = o.cylinder {
        return curved(cylinder_shape(what, &c)?, c.material);
    }
    if let Some(c) = o.cone {
        return curved(cone_shape(what, &c)?, c.material);
    }
    if let Some(t) = o.torus {
        return curved(torus_shape(what, &t)?, t.material);
    }
    if let Some(m) = o.mesh {
        return mesh_solid(what, m, here);
    }
    if let Some(i) = o.isosurface {
        let material = i.material.clone();
        return Ok((isosurface_solid(what, i, here)?, material));
    }
    if let Some(b) = o.blob {
        let material = b.material.clone();
        return Ok((blob_solid(what, b, here)?, material));
    }
    Err(format!(
        "{what}: a disk encloses no volume: a CSG operand must be a closed solid (sphere, box, \
         cylinder, cone, torus, closed mesh or csg)"
    ))
}

/// A box table's solid under `here`: `min` to `max` (default −1 to 1), then its own transform.
fn box_solid(what: &str, b: &BoxTable, here: DAffine3) -> Result<Solid, String> {
    let lo = b.min.map_or(Vec3::NEG_ONE, vec3).as_dvec3();
    let hi = b.max.map_or(Vec3::ONE, vec3).as_dvec3();
    if !lo.cmplt(hi).all() {
        return Err(format!(
            "{what}: `min` must be less than `max` on every axis (found {:?} and {:?})",
            lo.to_array(),
            hi.to_array()
        ));
    }
    let own = placement(what, (b.translate, b.rotate, b.scale))?;
    Ok(Solid::new(SolidKind::Box { lo, hi }, here * own))
}

/// A mesh operand's solid (its own transform applied to its vertices), refused with its name
/// when it is not closed.
fn mesh_solid(
    what: &str,
    mut m: MeshTable,
    here: DAffine3,
) -> Result<(Solid, Option<String>), String> {
    let name = m.name.clone().unwrap_or_else(|| "mesh".to_string());
    let g = geometry(what, &mut m)?;
    let own = placement(what, (m.translate, m.rotate, m.scale))?;
    let positions: Vec<DVec3> = g
        .positions
        .iter()
        .map(|p| own.transform_point3(p.as_dvec3()))
        .collect();
    let mirrored = own.matrix3.determinant() < 0.0;
    let triangles: Vec<[u32; 3]> = g
        .triangles
        .iter()
        .map(|&[a, b, c]| if mirrored { [a, c, b] } else { [a, b, c] })
        .collect();
    let mesh = ClosedMesh::new(&positions, &triangles)
        .map_err(|e| format!("{what}: mesh '{name}': {e}"))?;
    Ok((Solid::new(SolidKind::Mesh(mesh), here), m.material))
}
