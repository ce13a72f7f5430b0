use glam::Vec3;
use raio::camera::{Camera, look_at};
use raio::projection::Projection;
use raio::scene::CameraSpec;
fn main() {
    let spec = CameraSpec { name: "t".into(), world_from_camera: look_at(Vec3::new(0.,0.,4.), Vec3::ZERO, Vec3::Y), projection: Projection::Perspective{yfov: 0.7}, aspect: None, znear: 0.01, zfar: None };
    let c = Camera::new(&spec, 96, 96);
    println!("{:?} {:?}", c.center_of_projection(), c.ray(48.0, 48.0));
    println!("{:?}", c.ray(0.5, 0.5));
}
