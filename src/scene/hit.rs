//! What a visibility query answers: the primitive a ray hits first, where on it, and what a
//! primitive id names in the scene. Every visibility method (BVH, f64 reference, z-buffer) speaks it.

/// What a primitive id refers to in the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrimRef {
    /// Triangle `triangle` of mesh `mesh`.
    Triangle { mesh: usize, triangle: usize },
    /// Triangle `triangle` of mesh `mesh` of the prototype of `Scene::instances[instance]`.
    Instanced {
        instance: usize,
        mesh: usize,
        triangle: usize,
    },
    /// Curved shape `curved` of the prototype of `Scene::instances[instance]`.
    InstancedCurved { instance: usize, curved: usize },
    /// The surface of leaf `leaf` of CSG solid `csg` of the prototype of
    /// `Scene::instances[instance]`.
    InstancedCsg {
        instance: usize,
        csg: usize,
        leaf: usize,
    },
    /// `Scene::spheres[i]`.
    Sphere(usize),
    /// `Scene::curved[i]`.
    Curved(usize),
    /// The surface of leaf `leaf` of `Scene::csg[csg]`.
    Csg { csg: usize, leaf: usize },
    /// `Scene::planes[i]`.
    Plane(usize),
}

/// A preliminary hit: enough to pick the closest one; the surface is computed later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter.
    pub t: f32,
    /// Primitive id (triangles first, in mesh order, then spheres, curved shapes, CSG leaves, instances'
    /// primitives instance by instance, planes).
    pub prim: u32,
    /// Barycentric weights of a triangle's vertices 0, 1, 2 (zero for other primitives).
    pub bary: [f32; 3],
}
