// The implicit-surface comparison scene for POV-Ray 3.7 (written by
// benches/isosurface_scene.py; raio's twin is scenes/isosurface.toml). Rendered by
// benches/peers.sh isosurface with
//   povray +Ibenches/isosurface.pov +W640 +H360 +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB
// POV-Ray term -> raio term (the same numbers in both files; as in benches/glass_scene.py):
//   isosurface { function { F } contained_by { box { A, B } } max_gradient G }
//                                                      -> [[isosurface]] function = "F",
//                                                         contained_by = { min = A, max = B },
//                                                         max_gradient = G (accuracy: POV-Ray only)
//   blob { threshold T sphere { C, R, strength S } }   -> [[blob]] threshold = T,
//                                                         [[blob.component]] center, radius, strength
//   finish ambient a, diffuse d, pigment c, phong p, phong_size s
//                                                      -> k_a = a*c, k_d = d*c, k_s = p, n = s
//   pigment rgbf <r,g,b,1>, interior ior n, reflection { 0, 1 fresnel on }, conserve_energy
//                                                      -> transmission = [r,g,b], ior = n
//   max_trace_level N+1, adc_bailout 1e-3              -> max_depth = N
//   +AM1 +A0.0 +R2 -J                                  -> spp = 5, pattern = "center-grid"
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 11 adc_bailout 0.001 ambient_light rgb 1 }
background { rgb <0.35, 0.45, 0.6> }
camera { perspective
  location <0, 2.4, 6.5>
  up y  right -x*image_width/image_height  sky y
  angle 65.810435   // horizontal; = vertical 40 deg at 640:360
  look_at <0, 0.7, 0>
}
light_source { <-4, 7, 5> color rgb <1, 1, 1> }
plane { y, 0
  clipped_by { box { <-10, -1, -12>, <10, 1, 14> } }
  texture { pigment { checker rgb <0.85, 0.85, 0.8>, rgb <0.12, 0.16, 0.3> translate <0, -0.5, 0> }
    finish { ambient 0.1 diffuse 0.7 } }
}
#include "functions.inc"
isosurface { // wobbly ball
  function { f_sphere(x, y, z, 0.75) + 0.06*sin(9*x)*sin(9*y)*sin(9*z) }
  contained_by { box { <-1, -1, -1>, <1, 1, 1> } }
  threshold 0 max_gradient 2 accuracy 1e-05
  texture { pigment { rgb <0.85, 0.45, 0.25> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } }
  translate <-1.35, 0.85, 0>
}
isosurface { // ring
  function { f_torus(x, y, z, 0.55, 0.18) }
  contained_by { box { <-0.8, -0.25, -0.8>, <0.8, 0.25, 0.8> } }
  threshold 0 max_gradient 1.1 accuracy 1e-05
  texture { pigment { rgb <0.95, 0.75, 0.2> } finish { ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40 } }
  translate <0.2, 0.18, -1.6>
}
blob { // glass blob
  threshold 0.5
  sphere { <0, 0, 0>, 0.8, strength 1 }
  sphere { <0.5, 0.3, 0>, 0.6, strength 1 }
  sphere { <-0.25, 0.45, 0.35>, 0.5, strength 1 }
  texture { pigment { rgbf <0.85, 0.95, 1, 1> } finish { ambient 0 diffuse 0 phong 0.8 phong_size 200 reflection { 0, 1 fresnel on } conserve_energy } } interior { ior 1.5 }
  translate <1.3, 0.62, 0.3>
}
