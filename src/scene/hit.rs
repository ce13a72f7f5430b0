//! What a visibility query answers: the primitive a ray hits first, where on it, and what a
//! primitive id names in the scene (and its material). Every visibility method (BVH, f64
//! reference, z-buffer) speaks it.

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

impl PrimRef {
    /// The surface the primitive is part of: its mesh for a triangle, else itself.
    pub fn surface(self) -> PrimRef {
        match self {
            PrimRef::Triangle { mesh, .. } => PrimRef::Triangle { mesh, triangle: 0 },
            PrimRef::Instanced { instance, mesh, .. } => PrimRef::Instanced {
                instance,
                mesh,
                triangle: 0,
            },
            other => other,
        }
    }
}

impl super::Scene {
    /// The index into `Scene::materials` of the surface of `prim`, without its surface point.
    pub fn material_of(&self, prim: PrimRef) -> usize {
        match prim {
            PrimRef::Triangle { mesh, .. } => self.meshes[mesh].material,
            PrimRef::Instanced { instance, mesh, .. } => {
                let prototype = self.instances[instance].prototype;
                self.prototypes[prototype].meshes[mesh].material
            }
            PrimRef::Sphere(i) => self.spheres[i].material,
            PrimRef::Curved(i) => self.curved[i].material,
            PrimRef::Csg { csg, leaf } => self.csg[csg].materials[leaf],
            PrimRef::InstancedCurved { instance, curved } => {
                let prototype = self.instances[instance].prototype;
                self.prototypes[prototype].curved[curved].material
            }
            PrimRef::InstancedCsg {
                instance,
                csg,
                leaf,
            } => {
                let prototype = self.instances[instance].prototype;
                self.prototypes[prototype].csg[csg].materials[leaf]
            }
            PrimRef::Plane(i) => self.planes[i].material,
        }
    }
}
