//! Geometry: the parametric ray R(t) = P0 + t·V, bounding boxes, floating-point error bounds and
//! robust ray offsets, the real-root solver, the curved analytic surfaces (cylinder, cone, disk,
//! torus, and the pieces of bicubic Bézier patches and of curves) and their tessellation into triangles for the
//! rasterizer, the implicit surfaces (isosurfaces and blobs) and the CSG solids.

pub mod bezier;
pub mod bounds;
pub mod csg;
pub mod curve;
pub mod curved;
pub mod implicit;
pub mod quartic;
pub mod ray;
pub mod robust;
pub mod tessellate;
